# Plane VF (§4.1.5, Eq. 13). First "on": the tip stays on the plane through its start point
# with normal z while the operator asks for [1, 1, 1] mm/s (the paper's test asks for [1, 1, 0]
# across a tilted plane): the motion along the normal is removed. Then "below": a stand-off
# plane 1 mm under the tip; the operator moves down and the tip stops at the plane.
#   vfix run data/scenarios/plane.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
  solver: qp
phases:
  - name: on_plane
    duration: 2.0
    fixtures:
      - {type: plane, label: surface, point: [0.12, -0.659, -0.015], normal: [0, 0, 1], side: on,
         epsilon: 1.0e-6}
    input: {kind: velocity, linear: [0.001, 0.001, 0.001]}
  - name: stand_off             # forbidden beyond z = −0.016 (normal points into it)
    duration: 2.0
    fixtures:
      - {type: plane, label: floor, point: [0.12, -0.659, -0.016], normal: [0, 0, -1], side: below,
         epsilon: 1.0e-6}
    input: {kind: velocity, linear: [0, 0, -0.001]}
