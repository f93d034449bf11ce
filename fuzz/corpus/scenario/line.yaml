# Line VF (§4.1.3, Eqs. 7–10) on the planar three-link arm of the paper's simulation: the tip
# stays on a line while the operator's wanted motion has a component across it; the tip slides
# along the line. Objective min ‖JΔq − Δx_d‖² (orientation weight 0: only the tip matters).
#   vfix run data/scenarios/line.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/three_link.urdf # links 0.30, 0.25, 0.15 m, joints about z
  tip: tip
  tool_axis: [1, 0, 0]          # along the last link
  q0: {j1: 0.3, j2: 0.6, j3: 0.4}   # tip at (0.482128, 0.429022, 0)
control:
  rate_hz: 1000
  solver: qp
  input_weights: {position: 1.0, orientation: 0.0}
phases:
  - name: slide                 # line through the start tip along (1, −1, 0)/√2
    duration: 2.0
    fixtures:
      - {type: line, label: guide, point: [0.482128263, 0.429021517, 0],
         direction: [0.707106781, -0.707106781, 0], epsilon: 1.0e-5, facets: [12]}
    input: {kind: velocity, linear: [0.02, 0.0, 0]}   # 20 mm/s along x: half of it is across
  - name: back
    duration: 1.0
    fixtures:
      - {type: line, label: guide, point: [0.482128263, 0.429021517, 0],
         direction: [0.707106781, -0.707106781, 0], epsilon: 1.0e-5, facets: [12]}
    input: {kind: velocity, linear: [0, 0.03, 0]}
