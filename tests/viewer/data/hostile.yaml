# The line scenario (data/scenarios/line.yaml) on the arm with hostile joint and link names
# (a comma and quotes, markup, ä, a 200-character name).
vfix_scenario: 1
robot:
  urdf: hostile_names.urdf
  tip: tip
  tool_axis: [1, 0, 0]
  q0: {'j1,"el"': 0.3}
control:
  rate_hz: 1000
  solver: qp
  input_weights: {position: 1.0, orientation: 0.0}
phases:
  - name: slide
    duration: 0.5
    fixtures:
      - {type: line, label: guide, point: [0.7, 0.0, 0], direction: [0.707106781, -0.707106781, 0],
         epsilon: 1.0e-5, facets: [12]}
    input: {kind: velocity, linear: [0.02, 0.0, 0]}
