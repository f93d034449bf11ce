# Retinal vein cannulation on the 6-DOF retinal robot in a 24 mm eye: the whole workflow of
# the paper's experiments (§5, Fig. 18), one phase per surgical step.
#
#   vfix run data/scenarios/retinal_vein_cannulation.yaml --out traj.csv
#
# Each figure below names its source; "*" marks an assumption made for vfix. The geometry is
# derived in docs/scenario-format.md ("The demo").
#
# Geometry (base frame of data/urdf/retinal_robot.urdf, metres):
#   start      q0 = j1 asin 0.6, j2 −j1, j4 −20°: tip (0.125130, −0.659, −0.014095), shaft d = (sin 20°, 0, −cos 20°)
#   port P     (0.1262, −0.658, −0.0170): the sclerotomy, 3.3 mm from the start tip. The port
#              axis is d; it enters the eye 30° from the inward normal at P (a pars-plana
#              trocar is angled, not radial).
#   eye C      P + 12 mm·(sin 50°, 0, −cos 50°) = (0.135393, −0.658, −0.024713); radius 12 mm
#              (24 mm eye model, ROBOMECH 2016; axial length ≈ 23.5 mm, PMC4276342). The
#              retina is taken at the 12 mm radius (wall thickness ignored).
#   vein V     where the port axis meets the retina: P + 20.78 mm·d = (0.133309, −0.658, −0.036531)
#              (retinal veins are 100–200 µm across; the paper's bypass puts a 66 µm catheter
#              into a ~100 µm vein).
#   stand-off  V_s = V − 200 µm·n̂ (n̂ = (V − C)/12 mm, outward) = (0.1333435, −0.658, −0.0363342):
#              200 µm above the retina (* in the notes), 11.8 mm from C.
vfix_scenario: 1
robot:
  urdf: ../urdf/retinal_robot.urdf
  tip: tool_tip
  tool_axis: [0, 0, 1]          # the shaft is +z of tool_tip, pointing deeper
  q0: {j1: 0.643501109, j2: -0.643501109, j4: -0.3490658503988659}   # bent (sin j1 = 0.6); RCM pitch −20°: the shaft along the port axis
control:
  rate_hz: 1000                 # 1 kHz control cycle
  solver: exact                 # QP + cutting planes: the nonlinear tolerances hold
  input_weights: {position: 1.0, orientation: 1.0e-5}   # [1/m², 1/rad²]: pivoting about the port
                                # needs rotation; a small weight lets the tip follow the hand
driver:
  kind: loopback                # ideal: each command is the next state
  seed: 1
# The eye, which the surgeon turns through the ports to see the periphery: ±5° (0.087 rad) at
# 0.25 Hz* about the y axis through the eye centre C. The phase puts θ = 0 at t = 49.5 s, the
# start of eye_turn (2π·0.25·49.5 + π/4 = 25π), so there the eye frame coincides with the
# base and the fixtures' coordinates read as base coordinates; it is back at θ = 0 when
# eye_turn ends 4 s later.
frames:
  - name: eye
    motion: {kind: rotate, center: [0.135393, -0.658, -0.024713], axis: [0, 1, 0],
             amplitude: 0.0872664626, frequency: 0.25, phase: 0.785398163}
phases:
  # 1. Approach the sclerotomy: the tip is drawn to the port (dot VF, arrival tolerance 0.1 mm*)
  #    at 2 mm/s (≤ 3 mm/s in the notes) with the shaft kept along the port axis.
  - name: approach
    duration: 2.5
    fixtures:
      - {type: dot, label: port_dot, point: [0.1262, -0.658, -0.017], epsilon: 1.0e-4,
         recovery_step: 2.0e-6}                                   # 2 µm per cycle = 2 mm/s
      - {type: direction, label: shaft_dir, direction: [0.342020143, 0, -0.939692621],
         epsilon: 0.00873}                                        # 0.5°
    input: {kind: toward, target: [0.1262, -0.658, -0.017], speed: 0.002}
  # 2. Insertion along the port axis to 14 mm: line VF with ±25 µm radial clearance (0.6 mm
  #    tool in a 0.65 mm 23G cannula) and the port RCM; 1 mm/s (≤ 1 mm/s*).
  - name: insert
    duration: 14.0
    fixtures:
      - {type: line, label: port_axis, point: [0.1262, -0.658, -0.017],
         direction: [0.342020143, 0, -0.939692621], epsilon: 2.5e-5}
      - {type: port_rcm, label: port, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
    input: {kind: velocity, linear: [0.000342020143, 0, -0.000939692621]}
  # 3. Pivot about the port inside the eye: port RCM (≤ 0.1 mm*, here 25 µm) and the sphere VF
  #    11 mm about the eye centre (12 mm less a 1 mm margin*); the operator draws a 1.5 mm
  #    circle (1.6 mm/s, ≤ 2 mm/s in the vitreous*).
  - name: pivot
    duration: 6.0
    fixtures:
      - {type: port_rcm, label: port, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
      - {type: sphere, label: eye, center: [0.135393, -0.658, -0.024713], radius: 0.012,
         mode: inside, offset: 0.001, epsilon: 1.0e-5}
    input: {kind: circle, center: [0.130988, -0.6565, -0.030156],
            normal: [0.342020143, 0, -0.939692621], radius: 0.0015, period: 6.0}
  # 4. Approach the vein at a stand-off: the operator pushes toward the vein on the retina at
  #    0.5 mm/s (≤ 0.5 mm/s near the retina*); the plane VF 200 µm above the retina stops the
  #    tip and it slides to the stand-off point. Sphere margin 0.1 mm here.
  - name: approach_vein
    duration: 17.0
    fixtures:
      - {type: port_rcm, label: port, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
      - {type: sphere, label: eye, center: [0.135393, -0.658, -0.024713], radius: 0.012,
         mode: inside, offset: 0.0001, epsilon: 1.0e-5}
      - {type: plane, label: standoff, point: [0.1333435, -0.658, -0.0363342],
         normal: [-0.173648178, 0, -0.984807753], side: below, epsilon: 1.0e-6}
    input: {kind: toward, target: [0.133309, -0.658, -0.036531], speed: 0.0005}
  # 5. Hold at the vein for 10 s (the clinical hold is 180–600 s) with 150 µm RMS hand tremor
  #    at 10 Hz (physiological tremor 50–200 µm RMS, peak 6–12 Hz, PMC3989364) in the input:
  #    dot VF of 5 µm (drift ≤ 10 µm*), with the port, eye and stand-off kept.
  - name: hold
    duration: 10.0
    fixtures:
      - {type: dot, label: vein, point: [0.1333435, -0.658, -0.0363342], epsilon: 5.0e-6}
      - {type: port_rcm, label: port, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
      - {type: sphere, label: eye, center: [0.135393, -0.658, -0.024713], radius: 0.012,
         mode: inside, offset: 0.0001, epsilon: 1.0e-5}
      - {type: plane, label: standoff, point: [0.1333435, -0.658, -0.0363342],
         normal: [-0.173648178, 0, -0.984807753], side: below, epsilon: 1.0e-6}
    input:
      kind: hold
      tremor: {amplitude: 1.5e-4, frequency: 10.0, seed: 1}
  # 6. Withdraw back out through the port along the shaft's line with the port RCM kept,
  #    1 mm/s (≤ 1 mm/s*).
  # The eye turns ±5° while the tip holds at the stand-off point: the port RCM, the eye sphere,
  # the stand-off plane and the hold on the vein are in the eye's frame and follow it, and the
  # still hand (input in the eye frame) keeps the tip still relative to the retina.
  - name: eye_turn
    duration: 4.0
    fixtures:
      - {type: dot, label: vein, frame: eye, point: [0.1333435, -0.658, -0.0363342], epsilon: 5.0e-6}
      - {type: port_rcm, label: port, frame: eye, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
      - {type: sphere, label: eye, frame: eye, center: [0.135393, -0.658, -0.024713], radius: 0.012,
         mode: inside, offset: 0.0001, epsilon: 1.0e-5}
      - {type: plane, label: standoff, frame: eye, point: [0.1333435, -0.658, -0.0363342],
         normal: [-0.173648178, 0, -0.984807753], side: below, epsilon: 1.0e-6}
    input: {kind: hold, frame: eye}
  - name: withdraw
    duration: 22.0
    fixtures:
      - {type: line, label: withdraw_axis, point: [0.1262, -0.658, -0.017],
         direction: [0.346575155, 0, -0.938022208], epsilon: 2.5e-5}
      - {type: port_rcm, label: port, point: [0.1262, -0.658, -0.017], epsilon: 2.5e-5}
    input: {kind: toward, target: [0.1262, -0.658, -0.017], speed: 0.001}
