# Sphere VF (§4.1.6, Eqs. 14–15). "inside": the tip stays inside a sphere of radius 12 mm (the
# eye; tolerance 10 µm) while the operator pushes outward; exact mode, so that the true sphere
# and not its polyhedron is the limit. "surface": the tip moves parallel to the wall on the
# sphere itself (ε₆ = offset = 0, as the paper's Fig. 15 test) while the operator pushes
# sideways.
#   vfix run data/scenarios/sphere.yaml
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  q0: {j1: 0.643501109, j2: -0.643501109}   # bent (sin j1 = 0.6): tip (0.12, −0.659, −0.015), shaft −z
control:
  rate_hz: 1000
  solver: exact
phases:
  - name: inside                # the eye centre 6 mm below the tip; push up at 2 mm/s
    duration: 4.0
    fixtures:
      - {type: sphere, label: eye, center: [0.12, -0.659, -0.021], radius: 0.012, mode: inside,
         epsilon: 1.0e-5}
    input: {kind: velocity, linear: [0, 0, 0.002]}
  - name: surface               # on the wall (ε₆ = 0, as the paper), slide sideways
    duration: 3.0
    fixtures:
      - {type: sphere, label: retina_band, center: [0.12, -0.659, -0.021], radius: 0.012,
         mode: surface, offset: 0.0, epsilon: 1.0e-5}
    input: {kind: velocity, linear: [0.001, 0, 0]}
