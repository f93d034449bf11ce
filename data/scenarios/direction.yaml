# Direction VF (§4.1.2, Eqs. 5–6): keep the tool axis along a direction; the tip moves freely.
# The shaft starts vertical (−z); the target axis is tilted 10° about y (the paper's test turns
# 6 start axes onto the 45° line; this robot's pitch range is ±30°). Then the operator moves
# the tip and asks for a rotation about x, which the fixture refuses.
#   vfix run data/scenarios/direction.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
  solver: qp
phases:
  - name: align                 # −z turned by 10° about y: (−sin 10°, 0, −cos 10°)
    duration: 1.5
    fixtures:
      - {type: direction, label: axis, direction: [-0.173648178, 0, -0.984807753],
         epsilon: 0.001, facets: [12]}
    input: {kind: hold}
  - name: move                  # translate in x-z and ask for 0.05 rad/s about x
    duration: 2.0
    fixtures:
      - {type: direction, label: axis, direction: [-0.173648178, 0, -0.984807753],
         epsilon: 0.001, facets: [12]}
    input: {kind: velocity, linear: [0.001, 0, 0.0005], angular: [0.05, 0, 0]}
