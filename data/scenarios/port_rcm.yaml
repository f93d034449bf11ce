# Port RCM: the shaft passes through a port point (the scleral incision) while the tip moves
# inside the eye; the clinical remote centre of motion (the paper's note in §4.2). The port is
# 10 mm up the shaft from the tip; the operator draws a 2 mm circle with the tip (1.6 mm/s).
#   vfix run data/scenarios/port_rcm.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
  solver: exact
  input_weights: {position: 1.0, orientation: 1.0e-5}   # pivoting needs rotation: let it
phases:
  - name: pivot
    duration: 8.0
    fixtures:
      - {type: port_rcm, label: port, point: [0.12, -0.659, -0.005], epsilon: 1.0e-5}
    input: {kind: circle, center: [0.122, -0.659, -0.015], normal: [0, 0, 1], radius: 0.002,
            period: 8.0}
