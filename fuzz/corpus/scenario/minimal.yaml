vfix_scenario: 1
robot:
  urdf: ../urdf/three_link.urdf
  tip: tip
phases:
  - name: p
    duration: 0.005
