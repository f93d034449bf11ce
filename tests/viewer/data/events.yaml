# Every kind of status mark of the viewer in one short run on the retinal robot: a conflict
# (a dot and a plane that cannot both hold: infeasible), a watchdog hold (a driver stall) and
# a fault (a read error), so the page's jumps can be checked against the CSV.
vfix_scenario: 1
robot:
  urdf: ../../../data/urdf/retinal_robot.urdf
  tip: tool_tip
control:
  rate_hz: 1000
  solver: qp
driver:
  kind: loopback
  faults:
    - {at: 0.6, kind: stall, duration: 0.05}
    - {at: 1.2, kind: read_error}
phases:
  - name: free
    duration: 0.2
    input: {kind: velocity, linear: [0.001, 0, 0]}
  - name: conflict
    duration: 0.2
    fixtures:
      - {type: dot, label: target, point: [0.003, -0.699, -0.015], epsilon: 1.0e-5}
      - {type: plane, label: wall, point: [0.0, -0.699, -0.015], normal: [1, 0, 0], epsilon: 1.0e-6}
    input: {kind: velocity, linear: [0.001, 0, 0]}
  - name: after
    duration: 1.0
    input: {kind: velocity, linear: [0, 0.001, 0]}
