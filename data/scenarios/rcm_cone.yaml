# RCM VF of the paper (§4.2, Eq. 16): the tip stays at a point (the apex) while the tool axis
# turns on a cone about the vertical with half-angle 10°. The shaft starts on the cone (pitch
# −10°); the operator turns the tool about the vertical through the tip (the paper's test
# turns 2° per cycle; here 0.2 rad/s within the joints' speed).
#   vfix run data/scenarios/rcm_cone.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109, j4: -0.174532925}   # −10°: tip (0.1226047, −0.659, −0.0147721), axis (sin 10°, 0, −cos 10°)
control:
  rate_hz: 1000
  solver: exact
phases:
  - name: precess
    duration: 4.0
    fixtures:
      - {type: rcm_cone, label: cone, apex: [0.12260472, -0.659, -0.01477212], axis: [0, 0, -1],
         half_angle: 0.174532925, epsilon: 1.0e-5, angle_epsilon: 0.002, facets: [12, 12]}
    input: {kind: velocity, angular: [0, 0, 0.2]}
