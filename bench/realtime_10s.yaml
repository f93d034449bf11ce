# 10 s of the retinal robot for the wall-clock measurements of docs/performance.md
# (bench/realtime_rates.sh runs it at 1, 2 and 4 kHz with `vfix run --realtime`): a dot pulls
# the tip in while the operator pushes, then a plane under the tip while the hand trembles.
vfix_scenario: 1
robot:
  urdf: ../data/urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
phases:
  - name: approach
    duration: 4.0
    fixtures:
      - {type: dot, label: target, point: [0.1205, -0.659, -0.015], epsilon: 1.0e-5}
    input: {kind: velocity, linear: [0, 0.001, 0]}
  - name: tremor
    duration: 6.0
    fixtures:
      - {type: plane, label: floor, point: [0.12, 0.04, -0.0152], normal: [0, 0, 1], epsilon: 1.0e-6}
    input: {kind: hold, tremor: {amplitude: 1.0e-4, frequency: 9.0, seed: 3}}
