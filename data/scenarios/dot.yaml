# Dot VF (§4.1.1, Eqs. 2–4): keep the tool tip at a point.
# As the paper's test (Figs. 6–7), the tip starts away from the target (here 2 mm) and is
# brought to it; then the operator pushes away at 1 mm/s and the tip stays; then hand tremor
# (150 µm RMS at 10 Hz) is added and the tip does not follow it.
#   vfix run data/scenarios/dot.yaml --out dot.csv
# Linear form with the paper's n = m = 12 (see docs/fixtures.md for the facet counts): the
# polyhedron reaches ε/cos θ, so the residual may be slightly positive; `conservative: true`
# or control.solver: exact remove that.
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
  solver: qp
phases:
  - name: converge              # from 2 mm away, at 2 mm/s
    duration: 1.5
    fixtures:
      - {type: dot, label: target, point: [0.122, -0.659, -0.015], epsilon: 1.0e-5,
         facets: [12, 12], recovery_step: 2.0e-6}
    input: {kind: hold}
  - name: push_away             # the operator pushes along +y; the fixture refuses
    duration: 1.0
    fixtures:
      - {type: dot, label: target, point: [0.122, -0.659, -0.015], epsilon: 1.0e-5, facets: [12, 12]}
    input: {kind: velocity, linear: [0, 0.001, 0]}
  - name: tremor                # hold under hand tremor
    duration: 2.0
    fixtures:
      - {type: dot, label: target, point: [0.122, -0.659, -0.015], epsilon: 1.0e-5, facets: [12, 12]}
    input: {kind: hold, tremor: {amplitude: 1.5e-4, frequency: 10.0, seed: 7}}
