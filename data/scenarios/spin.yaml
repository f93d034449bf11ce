# Spin VF (§4.1.4, Eqs. 11–12): the tool axis stays perpendicular to a line (here the base y
# axis) while it turns about it. The shaft starts 3° off-perpendicular (roll j5); the operator
# turns the tool about y (allowed) and about x (refused).
#   vfix run data/scenarios/spin.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109, j5: 0.05236}   # 3° roll: the shaft leans toward y
control:
  rate_hz: 1000
  solver: qp
phases:
  - name: settle
    duration: 1.0
    fixtures:
      - {type: spin, label: perpendicular, direction: [0, 1, 0], epsilon: 0.001}
    input: {kind: hold}
  - name: turn                  # 0.1 rad/s about y (the fixture's line) and 0.05 rad/s about x
    duration: 3.0
    fixtures:
      - {type: spin, label: perpendicular, direction: [0, 1, 0], epsilon: 0.001}
    input: {kind: velocity, angular: [0.05, 0.1, 0]}
