vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  tool_axis: [0, 0, 1]
  q0: {j1: 0.1, j3: 0.01}
control:
  rate_hz: 500
  solver: exact
  input_weights: {position: 2.0, orientation: 0.1}
driver:
  kind: loopback
  latency_cycles: 1
  lag_s: 0.001
  noise: 1.0e-7
  seed: 5
  faults:
    - {at: 0.002, kind: drop}
    - {at: 0.004, kind: stall, duration: 0.002}
    - {at: 0.02, kind: write_error}
phases:
  - name: a
    duration: 0.01
    fixtures:
      - {type: sphere, label: eye, center: [0, -0.699, -0.012], radius: 0.012, mode: inside, epsilon: 1.0e-5}
      - {type: port_rcm, label: port, point: [0, -0.699, 0], epsilon: 1.0e-4, form: nonlinear}
      - {type: plane, point: [0, 0, -0.02], normal: [0, 0, -1], side: below, epsilon: 1.0e-5, role: soft, weight: 3}
    input: {kind: toward, target: [0.001, -0.699, -0.016], speed: 0.001}
  - name: b
    duration: 0.01
    fixtures:
      - {type: rcm_cone, apex: [0, -0.699, -0.015], axis: [0, 0, -1], half_angle: 0.3, angle_epsilon: 0.01, epsilon: 1.0e-4, facets: [8, 8]}
      - {type: spin, direction: [1, 0, 0], epsilon: 0.01}
      - {type: direction, direction: [0, 0, -1], epsilon: 0.05, facets: [16]}
    input: {kind: circle, center: [0, -0.699, -0.015], normal: [0, 0, 1], radius: 0.001, period: 1.0, tremor: {amplitude: 1.0e-5, frequency: 9.0, seed: 2}}
  - name: c
    duration: 0.004
    fixtures:
      - {type: line, point: [0, -0.699, 0], direction: [0, 0, 1], epsilon: 2.0e-5, conservative: true}
      - {type: plane, point: [0, -0.699, -0.015], normal: [1, 0, 0], side: on, epsilon: 1.0e-5}
    input: {kind: velocity, linear: [0, 0, -0.001], angular: [0, 0, 0.1]}
