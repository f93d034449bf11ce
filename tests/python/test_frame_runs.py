"""Runs with moving frames from numpy: CycleSolver.run and Controller.run given each frame's pose
per cycle (`frame_poses`, optional `frame_twists`). Oracles: a Python loop of step(frames=) with
the same states (bit for bit), forward kinematics at the reached joints against the frame's
closed-form pose (test_frames.Eye), and the closed-form twist of the turning eye."""
import ast
import math

import numpy as np
import pytest

import vfix
from conftest import ROOT
from test_frames import AMPLITUDE, DT, EPS, FREQUENCY, Eye, shaft_distance


@pytest.fixture(scope="module")
def eye(retinal):
    return Eye(retinal)


def solver(eye, mode="exact"):
    return vfix.CycleSolver(eye.robot, eye.fixtures(), vfix.CycleConfig(mode=mode, dt=DT),
                            frames=vfix.FrameSetup(frames=1, fixture_frames=[0, 0]))


def eye_series(eye, cycles, start=0.0):
    """Closed form per cycle k, at t_k + dt = start + (k + 1) dt: poses (cycles, 1, 4, 4) and twists
    (cycles, 1, 6)."""
    poses = np.tile(np.eye(4), (cycles, 1, 1, 1))
    twists = np.zeros((cycles, 1, 6))
    for k in range(cycles):
        r, origin, linear, angular = eye.pose(start + (k + 1) * DT)
        poses[k, 0, :3, :3], poses[k, 0, :3, 3] = r, origin
        twists[k, 0] = np.concatenate([linear, angular])
    return poses, twists


def step_loop(cycle, q, poses, twists, **input):
    """The oracle of run(): one step(frames=) per cycle with the same states, q <- q + dq."""
    out = {"q": [], "tip": [], "axis": [], "status": [], "residuals": {label: [] for label in cycle.labels}}
    for k in range(poses.shape[0]):
        states = [vfix.FrameState(pose=poses[k, i], linear=twists[k, i, :3], angular=twists[k, i, 3:])
                  for i in range(poses.shape[1])]
        r = cycle.step(q, frames=states, **input)
        q = q + r.dq
        out["q"].append(q)
        out["tip"].append(r.after.tip)
        out["axis"].append(r.after.axis)
        out["status"].append(r.status)
        for label, value in r.residuals.items():
            out["residuals"][label].append(value)
    return out


def assert_same_run(run, loop):
    assert run["status"] == loop["status"]
    for key in ("q", "tip", "axis"):
        np.testing.assert_array_equal(run[key], np.array(loop[key]))
    assert set(run["residuals"]) == set(loop["residuals"])
    for label, values in loop["residuals"].items():
        np.testing.assert_array_equal(run["residuals"][label], np.array(values))


@pytest.mark.parametrize("mode", ["exact", "linear"])
def test_run_with_frame_poses_is_a_loop_of_steps_bit_for_bit(eye, mode):
    poses, twists = eye_series(eye, 300, start=0.3)
    ask = dict(linear=3e-7 * np.cross(eye.axis0, eye.turn_axis), frame=0)
    run = solver(eye, mode).run(eye.q0, 300, frame_poses=poses, frame_twists=twists, **ask)
    assert run["status"].count("ok") == 300
    assert_same_run(run, step_loop(solver(eye, mode), eye.q0.copy(), poses, twists, **ask))
    np.testing.assert_array_equal(run["frame_poses"], poses)
    np.testing.assert_array_equal(run["frame_twists"], twists)


def test_twists_left_out_are_the_differences_of_the_poses(eye):
    cycles = 200
    poses, _ = eye_series(eye, cycles, start=0.1)
    run = solver(eye).run(eye.q0, cycles, frame=0, frame_poses=poses)
    got = run["frame_twists"]
    assert got.shape == (cycles, 1, 6)
    # The eye turns about the fixed line (centre, y): R_k R_{k-1}^T is the turn by
    # theta_k - theta_{k-1} about y, the origin moves by o_k - o_{k-1}; cycle 0 takes cycle 1's.
    theta = [AMPLITUDE * math.sin(2 * math.pi * FREQUENCY * (0.1 + (k + 1) * DT)) for k in range(cycles)]
    for k in range(cycles):
        a = max(k, 1)
        angular = (theta[a] - theta[a - 1]) / DT * eye.turn_axis
        linear = (poses[a, 0, :3, 3] - poses[a - 1, 0, :3, 3]) / DT
        np.testing.assert_allclose(got[k, 0, 3:], angular, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got[k, 0, :3], linear, rtol=0, atol=1e-12)
    # and they are what the run used
    assert_same_run(run, step_loop(solver(eye), eye.q0.copy(), poses, got, frame=0))


def port_distances(eye, q, poses):
    """Per cycle: the shaft's distance from the port carried by that cycle's frame pose, the shaft by
    forward kinematics at the reached joints (independent of the cycle's tool state)."""
    out = []
    for k in range(q.shape[0]):
        tip, rot = eye.robot.fk(q[k])
        pose = poses[k, 0]
        out.append(shaft_distance(pose[:3, :3] @ eye.port + pose[:3, 3], tip, rot[:, 2]))
    return np.array(out)


@pytest.mark.parametrize("mode,with_twists", [("exact", True), ("exact", False), ("nonlinear", False)])
def test_port_rcm_follows_an_eye_turning_a_full_period(eye, mode, with_twists):
    cycles = 4000  # one period of the 0.25 Hz turn: +-5 deg
    poses, twists = eye_series(eye, cycles)
    run = solver(eye, mode).run(eye.q0, cycles, frame=0, frame_poses=poses,
                                frame_twists=twists if with_twists else None)
    assert run["status"] == ["ok"] * cycles
    distance = port_distances(eye, run["q"], poses)
    assert distance.max() <= EPS + 1e-7
    np.testing.assert_allclose(run["residuals"]["port"], distance - EPS, rtol=0, atol=1e-9)
    # The oracle can fail: the frames left where set_frames put them (the identity), the shaft
    # stays on the port of the base and leaves the moving one.
    still = solver(eye).run(eye.q0, cycles, frame=0)
    assert "frame_poses" not in still
    assert port_distances(eye, still["q"], poses).max() > 50e-6


def test_controller_run_moves_the_frames_as_the_solver_run(eye):
    cycles = 500
    poses, twists = eye_series(eye, cycles)
    cycle = solver(eye)
    driver = vfix.LoopbackDriver(eye.q0)
    ctl = vfix.Controller(driver, cycle)
    ctl.start()
    rec = ctl.run(cycles, frame=0, frame_poses=poses, frame_twists=twists)
    assert rec["status"] == ["ok"] * cycles
    # The ideal loopback sends q + dq: the same joints as the solver's own loop.
    alone = solver(eye).run(eye.q0, cycles, frame=0, frame_poses=poses, frame_twists=twists)
    np.testing.assert_array_equal(rec["command"], alone["q"])
    assert port_distances(eye, rec["command"], poses).max() <= EPS + 1e-7
    np.testing.assert_array_equal(rec["frame_poses"], poses)
    np.testing.assert_array_equal(cycle.frame_pose(0), poses[-1, 0])  # the last cycle's frames stay set


@pytest.mark.parametrize("call", ["solver", "controller"])
def test_bad_frame_arrays_are_named_with_the_expected_shape(eye, call):
    cycle = solver(eye)
    if call == "solver":
        def run(**kw):
            return cycle.run(eye.q0, 5, **kw)
    else:
        ctl = vfix.Controller(vfix.LoopbackDriver(eye.q0), cycle)
        ctl.start()

        def run(**kw):
            return ctl.run(5, **kw)
    poses, twists = eye_series(eye, 5)
    shape = r"\(cycles, frame_count, 4, 4\) = \(5, 1, 4, 4\)"
    with pytest.raises(ValueError, match=rf"frame_poses: expected an array of shape {shape}, got shape \(5, 4, 4\)"):
        run(frame_poses=poses[:, 0])
    with pytest.raises(ValueError, match=rf"frame_poses: .*{shape}, got shape \(4, 1, 4, 4\)"):
        run(frame_poses=poses[:4])
    with pytest.raises(ValueError, match=r"frame_twists: .*\(cycles, frame_count, 6\) = \(5, 1, 6\), got shape \(5, 6\)"):
        run(frame_poses=poses, frame_twists=twists[:, 0])
    bad = poses.copy()
    bad[3, 0, 1, 2] = np.nan
    with pytest.raises(ValueError, match=r"frame_poses\[3, 0, 1, 2\]: expected a finite number, got nan"):
        run(frame_poses=bad)
    bad = twists.copy()
    bad[2, 0, 4] = np.inf
    with pytest.raises(ValueError, match=r"frame_twists\[2, 0, 4\]: expected a finite number, got inf"):
        run(frame_poses=poses, frame_twists=bad)
    bad = poses.copy()
    bad[1, 0, 3, 0] = 1.0
    with pytest.raises(ValueError, match=r"frame_poses\[1, 0\]: expected a homogeneous 4x4 matrix"):
        run(frame_poses=bad)
    with pytest.raises(ValueError, match="frame_twists: given without frame_poses"):
        run(frame_twists=twists)
    with pytest.raises(ValueError, match="frame_poses: expected real numbers"):
        run(frame_poses=poses.astype(complex))
    # A pose that is not a rotation is the cycle's to judge, as in step(): a hold, not an exception.
    turned = poses.copy()
    turned[2, 0, :3, :3] *= 2.0
    assert run(frame_poses=turned)["status"][2] == "invalid_input"
    assert run(frame_poses=poses.tolist())["status"] == ["ok"] * 5  # nested lists are arrays too


def test_every_settings_class_binds_the_fields_the_stub_declares():
    tree = ast.parse((ROOT / "python" / "vfix" / "__init__.pyi").read_text())
    checked = []
    for stub in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        declared = [n.target.id for n in stub.body if isinstance(n, ast.AnnAssign)]
        if "fields" not in declared:
            continue
        declared.remove("fields")
        assert declared == getattr(vfix, stub.name).fields, stub.name
        checked.append(stub.name)
    assert {"CycleConfig", "FrameMotion", "FrameState", "FrameSetup"} <= set(checked)
    assert "exact_boundary_cuts" in vfix.CycleConfig.fields


def test_exact_boundary_cuts_reach_the_solver(retinal, rng):
    # A dot pushed on in a new direction every cycle (tests/problem/test_exact_hold.cpp): cuts at
    # the QP's minimum on the ball end in few rounds, cuts at v/|v| in many.
    q = np.array([0.3, -0.6, 0.0, 0.1, 0.1, 0.0])
    tip, rot = retinal.fk(q)
    fixtures = [vfix.Dot(point=tip, epsilon=5e-6, label="dot"),
                vfix.PortRcm(point=tip - 0.01 * rot[:, 2], epsilon=1e-5, label="port")]
    pushes = rng.normal(0.0, 3e-5, (100, 3))  # far beyond the dot: always pushing on it
    rounds = {}
    for cuts in (True, False):
        config = vfix.CycleConfig(mode="exact", exact_boundary_cuts=cuts)
        assert config.exact_boundary_cuts is cuts
        cycle = vfix.CycleSolver(retinal, fixtures, config)
        assert cycle.config.exact_boundary_cuts is cuts
        x, total = q.copy(), 0
        for push in pushes:
            r = cycle.step(x, linear=push)
            assert r.ok
            total += r.rounds
            x = x + r.dq
        rounds[cuts] = total / len(pushes)
    assert rounds[False] >= 2.0 * rounds[True]
    with pytest.raises(ValueError, match="CycleConfig.exact_boundary_cuts: expected True or False"):
        vfix.CycleConfig(exact_boundary_cuts=1)


def eye_motion(eye):
    return vfix.FrameMotion(kind="rotate", center=eye.centre, axis=2 * eye.turn_axis, amplitude=AMPLITUDE,
                            frequency=FREQUENCY)


def test_motions_give_the_closed_form_states_per_cycle(eye):
    motion = eye_motion(eye)
    for t in (0.0, 0.3, 1.7):
        r, origin, linear, angular = eye.pose(t)
        s = motion.state(t)
        np.testing.assert_allclose(s.rotation, r, rtol=0, atol=1e-15)
        np.testing.assert_allclose(s.translation, origin, rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.concatenate([s.linear, s.angular]), np.concatenate([linear, angular]),
                                   rtol=0, atol=1e-15)
    cycles = 300
    run = solver(eye).run(eye.q0, cycles, frame=0, motions=[motion], start_time=0.5)
    poses, twists = eye_series(eye, cycles, start=0.5)  # cycle k at start_time + (k + 1) dt
    np.testing.assert_allclose(run["frame_poses"], poses, rtol=0, atol=1e-15)
    np.testing.assert_allclose(run["frame_twists"], twists, rtol=0, atol=1e-15)
    again = solver(eye).run(eye.q0, cycles, frame=0, frame_poses=run["frame_poses"], frame_twists=run["frame_twists"])
    assert_same_run(run, {k: again[k] for k in ("q", "tip", "axis", "status", "residuals")})


def test_port_rcm_follows_the_motion_in_a_solver_and_a_controller_run(eye):
    cycles = 4000
    poses, _ = eye_series(eye, cycles)
    run = solver(eye).run(eye.q0, cycles, frame=0, motions=[eye_motion(eye)])
    assert run["status"] == ["ok"] * cycles
    assert port_distances(eye, run["q"], poses).max() <= EPS + 1e-7
    # The controller's motions run on its clock: cycle k starting at t_k is given the frame at t_k + dt.
    ctl = vfix.Controller(vfix.LoopbackDriver(eye.q0), solver(eye))
    ctl.start()
    rec = ctl.run(cycles, frame=0, motions=[eye_motion(eye)])
    assert rec["status"] == ["ok"] * cycles
    for k in (0, 1234, cycles - 1):
        r, origin, _, _ = eye.pose(rec["t"][k] + DT)
        np.testing.assert_allclose(rec["frame_poses"][k, 0, :3, :3], r, rtol=0, atol=1e-15)
        np.testing.assert_allclose(rec["frame_poses"][k, 0, :3, 3], origin, rtol=0, atol=1e-15)
    assert port_distances(eye, rec["command"], rec["frame_poses"]).max() <= EPS + 1e-7


def test_bad_motions_are_named(eye):
    cycle, motion = solver(eye), eye_motion(eye)
    poses, _ = eye_series(eye, 3)
    cases = [(dict(motions=[motion], frame_poses=poses), "motions: give frame_poses or motions, not both"),
             (dict(motions=[motion, motion]), r"motions: expected 1 vfix.FrameMotion \(one per moving frame\), got 2"),
             (dict(motions=motion), "motions: expected a list of vfix.FrameMotion"),
             (dict(motions=[np.eye(4)]), r"motions\[0\]: expected a vfix.FrameMotion"),
             (dict(motions=[vfix.FrameMotion(kind="rotate", axis=[0, 0, 0])]),
              r"motions\[0\]: frame motion: expected a finite non-zero axis"),
             (dict(motions=[motion], start_time=np.nan), r"start_time: expected a finite time \[s\]"),
             (dict(motions=[motion], start_time=True), "start_time: expected a number")]
    for kw, message in cases:
        with pytest.raises(ValueError, match=message):
            cycle.run(eye.q0, 3, **kw)
    assert cycle.run(eye.q0, 3, motions=[motion])["status"] == ["ok"] * 3  # not left in use by the errors
    with pytest.raises(ValueError, match='FrameMotion.kind: expected one of "fixed", "rotate", "translate", "file"'):
        vfix.FrameMotion(kind="spin")
    with pytest.raises(ValueError, match=r"FrameMotion.poses: expected an array of shape \(n, 4, 4\)"):
        vfix.FrameMotion(kind="file", times=[0.0], poses=np.eye(4))
    with pytest.raises(ValueError, match=r"motions\[0\]: frame motion: expected one pose per time"):
        cycle.run(eye.q0, 3, motions=[vfix.FrameMotion(kind="file", times=[0.0, 1.0], poses=poses[:1, 0])])


def test_file_and_fixed_motions(eye):
    # file: linear between the poses (slerp), held outside; fixed: the pose of translation and rpy.
    a, b = eye_series(eye, 2000)[0][[0, -1], 0]
    motion = vfix.FrameMotion(kind="file", times=[1.0, 3.0], poses=np.stack([a, b]))
    np.testing.assert_array_equal(motion.poses, np.stack([a, b]))
    np.testing.assert_allclose(motion.state(2.0).translation, (a[:3, 3] + b[:3, 3]) / 2, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(motion.state(0.0).pose, a)
    np.testing.assert_array_equal(motion.state(9.0).pose, b)
    fixed = vfix.FrameMotion(kind="fixed", translation=[0.01, 0, 0], rpy=[0, 0, math.pi / 2]).state(0.0)
    np.testing.assert_allclose(fixed.rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(fixed.translation, [0.01, 0, 0])


def test_a_scenario_gives_its_frame_motions(eye, tmp_path):
    from test_frames import SCENARIO
    from conftest import DATA
    path = tmp_path / "eye.yaml"
    path.write_text(SCENARIO.format(urdf=DATA / "urdf" / "retinal_robot.urdf", centre=list(eye.centre),
                                    port=list(eye.port), amplitude=AMPLITUDE, frequency=FREQUENCY,
                                    velocity=[0, 0, 0]))
    (motion,) = vfix.load_scenario(str(path)).frame_motions
    assert motion.kind == "rotate" and motion.amplitude == AMPLITUDE and motion.frequency == FREQUENCY
    np.testing.assert_array_equal(motion.center, eye.centre)
    np.testing.assert_array_equal(motion.state(0.8).pose, eye_motion(eye).state(0.8).pose)
