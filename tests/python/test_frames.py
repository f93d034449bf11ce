"""Moving frames from Python: fixtures on a frame that moves, operator input in a frame, scenario
runs with frames. The oracle is numpy: forward kinematics at the reached joints and the frame's
pose in closed form, then the shaft-to-port distance (docs/cycle.md, "Moving frames")."""
import math

import numpy as np
import pytest

import vfix
from conftest import DATA

DT = 1e-3
EPS = 2e-6  # port RCM tolerance [m]
AMPLITUDE = math.radians(5.0)
FREQUENCY = 0.25  # [Hz]


def rotation(axis, angle):
    """Rodrigues' formula: the rotation by `angle` about the unit `axis`."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


class Eye:
    """The retinal robot with the RCM pitch at -20 deg, the port 8 mm up the shaft, the eye centre
    12 mm from the port at 30 deg from the shaft; the eye turns about y through its centre."""

    def __init__(self, robot):
        self.robot = robot
        self.q0 = np.zeros(robot.dof)
        self.q0[3] = math.radians(-20.0)
        tip, rot = robot.fk(self.q0)
        self.tip0, self.axis0 = tip, rot[:, 2]
        self.port = tip - 0.008 * self.axis0
        self.turn_axis = np.array([0.0, 1.0, 0.0])
        self.centre = self.port + 0.012 * (math.cos(math.pi / 6) * self.axis0 + math.sin(math.pi / 6) * self.turn_axis)

    def fixtures(self):
        return [vfix.PortRcm(point=self.port, epsilon=EPS, label="port"),
                vfix.Sphere(center=self.centre, radius=0.012, offset=0.001, epsilon=1e-5, label="eye")]

    def pose(self, t):
        """Closed form: rotation R(theta(t)) about the line through the centre; (R, origin, twist)."""
        w = 2 * math.pi * FREQUENCY
        theta, rate = AMPLITUDE * math.sin(w * t), AMPLITUDE * w * math.cos(w * t)
        r = rotation(self.turn_axis, theta)
        origin = self.centre - r @ self.centre
        angular = rate * self.turn_axis
        return r, origin, np.cross(angular, origin - self.centre), angular

    def state(self, t):
        r, origin, linear, angular = self.pose(t)
        return vfix.FrameState(rotation=r, translation=origin, linear=linear, angular=angular)


def shaft_distance(point, tip, axis):
    d = point - tip
    return np.linalg.norm(d - d.dot(axis) * axis)


@pytest.fixture(scope="module")
def eye(retinal):
    return Eye(retinal)


def turning_run(eye, cycles, on_frame=True, mode="exact"):
    """A still hand in the eye frame while the eye turns; the largest shaft-to-port distance
    (against the frame at t + dt) and the tip's largest drift in the eye from its start."""
    setup = vfix.FrameSetup(frames=1, fixture_frames=[0, 0] if on_frame else [None, None])
    cycle = vfix.CycleSolver(eye.robot, eye.fixtures(), vfix.CycleConfig(mode=mode, dt=DT), frames=setup)
    q = eye.q0.copy()
    port_max = drift_max = 0.0
    holds = 0
    for k in range(cycles):
        t = (k + 1) * DT
        r = cycle.step(q, frame=0, frames=[eye.state(t)])
        holds += not r.ok
        q = q + r.dq
        tip, rot = eye.robot.fk(q)  # independent of the cycle's own tool state
        frame_r, origin, _, _ = eye.pose(t)
        port_max = max(port_max, shaft_distance(frame_r @ eye.port + origin, tip, rot[:, 2]))
        drift_max = max(drift_max, np.linalg.norm(frame_r.T @ (tip - origin) - eye.tip0))
    return port_max, drift_max, holds


def test_port_rcm_follows_a_turning_eye(eye):
    port_max, drift_max, holds = turning_run(eye, 2000)
    assert holds == 0
    assert port_max <= EPS + 1e-7
    assert drift_max <= 2e-6  # the still hand in the eye frame keeps the tip still in the eye
    # The oracle can fail: left in the base, the same fixtures lose the moving port.
    base_max, _, _ = turning_run(eye, 2000, on_frame=False)
    assert base_max > 50e-6


def test_an_identity_frame_at_rest_changes_nothing(eye, rng):
    fixtures = eye.fixtures()
    plain = vfix.CycleSolver(eye.robot, fixtures, vfix.CycleConfig(mode="exact"))
    framed = vfix.CycleSolver(eye.robot, fixtures, vfix.CycleConfig(mode="exact"),
                              frames=vfix.FrameSetup(frames=1, fixture_frames=[0, 0]))
    q = eye.q0.copy()
    for _ in range(200):
        dx = rng.normal(0.0, 2e-6, 3)
        a = plain.step(q, linear=dx)
        b = framed.step(q, linear=dx, frame=0, frames=[vfix.FrameState()])
        assert a.status == b.status
        np.testing.assert_allclose(b.dq, a.dq, rtol=0, atol=1e-12)
        for label in a.residuals:
            assert abs(a.residuals[label] - b.residuals[label]) <= 1e-12
        q = q + a.dq


def test_input_in_the_eye_frame_is_tracked_there(eye):
    # The shaft pivots about the port: its rotation is the port's business, not the hand's.
    config = vfix.CycleConfig(mode="exact", dt=DT, orientation_weight=1e-8)
    cycle = vfix.CycleSolver(eye.robot, eye.fixtures(), config, frames=vfix.FrameSetup(frames=1, fixture_frames=[0, 0]))
    direction = np.cross(eye.axis0, eye.turn_axis)  # across the shaft, in the plane the eye turns in
    step = 3e-7 * direction  # 0.3 mm/s in the eye's coordinates
    q = eye.q0.copy()
    tip, tip_in_eye = eye.tip0.copy(), eye.tip0.copy()
    asked = along = along_base = 0.0
    for k in range(1000):
        t = (k + 1) * DT
        q = q + cycle.step(q, linear=step, frame=0, frames=[eye.state(t)]).dq
        frame_r, origin, _, _ = eye.pose(t)
        now = eye.robot.fk(q)[0]
        now_in_eye = frame_r.T @ (now - origin)
        asked += np.linalg.norm(step)
        along += (now_in_eye - tip_in_eye).dot(direction)
        along_base += (now - tip).dot(direction)
        tip, tip_in_eye = now, now_in_eye
    assert 0.95 <= along / asked <= 1.05
    assert abs(along_base / asked - 1.0) > 0.3  # in the base the eye's own turn is added


def test_set_frames_is_what_step_without_frames_uses(eye):
    a = vfix.CycleSolver(eye.robot, eye.fixtures(), frames=vfix.FrameSetup(frames=1, fixture_frames=[0, 0]))
    b = vfix.CycleSolver(eye.robot, eye.fixtures(), frames=vfix.FrameSetup(frames=1, fixture_frames=[0, 0]))
    state = eye.state(0.4)
    b.set_frames([state])
    ra = a.step(eye.q0, linear=[1e-6, 0, 0], frames=[state])
    rb = b.step(eye.q0, linear=[1e-6, 0, 0])
    np.testing.assert_array_equal(ra.dq, rb.dq)
    np.testing.assert_allclose(b.frame_pose(0), state.pose, rtol=0, atol=1e-15)
    assert b.frame_count == 1


def test_frame_state_round_trips_and_bad_frames_are_named(eye):
    s = eye.state(0.7)
    np.testing.assert_array_equal(s.pose[:3, :3], s.rotation)
    np.testing.assert_array_equal(s.pose[:3, 3], s.translation)
    assert vfix.FrameState(pose=s.pose).translation.tolist() == s.translation.tolist()
    cycle = vfix.CycleSolver(eye.robot, eye.fixtures(), frames=vfix.FrameSetup(frames=1, fixture_frames=[0, None]))
    assert cycle.step(eye.q0, frames=[s]).ok
    with pytest.raises(vfix.Error, match=r"frames: expected 1 vfix.FrameState .*got 2"):
        cycle.step(eye.q0, frames=[s, s])
    with pytest.raises(vfix.Error, match=r"frames\[0\]: expected a vfix.FrameState"):
        cycle.step(eye.q0, frames=[np.eye(4)])
    with pytest.raises(vfix.Error, match="bottom row"):
        vfix.FrameState(pose=np.ones((4, 4)))
    with pytest.raises(vfix.Error, match="FrameState.rotation: expected an array of shape"):
        vfix.FrameState(rotation=np.eye(2))
    # Values are the cycle's to judge, as NaN in q: a hold, not an exception.
    assert cycle.step(eye.q0, frames=[vfix.FrameState(rotation=2 * np.eye(3))]).status == "invalid_input"
    assert cycle.step(eye.q0, frame=3, frames=[s]).status == "invalid_input"
    with pytest.raises(vfix.Error):
        vfix.CycleSolver(eye.robot, eye.fixtures(), frames=vfix.FrameSetup(frames=1, fixture_frames=[0]))


SCENARIO = """vfix_scenario: 1
robot:
  urdf: {urdf}
  tip: tool_tip
  q0: {{j4: -0.3490658503988659}}
control:
  rate_hz: 1000
  solver: exact
  input_weights: {{position: 1.0, orientation: 1.0e-8}}
frames:
  - name: eye
    motion: {{kind: rotate, center: {centre}, axis: [0, 1, 0], amplitude: {amplitude}, frequency: {frequency}}}
phases:
  - name: turn
    duration: 0.5
    fixtures:
      - {{type: port_rcm, label: port, frame: eye, point: {port}, epsilon: 2.0e-6}}
      - {{type: sphere, label: eye, frame: eye, center: {centre}, radius: 0.012, offset: 0.001, epsilon: 1.0e-5}}
    input: {{kind: velocity, linear: {velocity}, frame: eye}}
"""


def test_a_scenario_with_frames_exposes_the_frame_columns(eye, tmp_path):
    path = tmp_path / "eye.yaml"
    path.write_text(SCENARIO.format(urdf=DATA / "urdf" / "retinal_robot.urdf", centre=list(eye.centre),
                                    port=list(eye.port), amplitude=AMPLITUDE, frequency=FREQUENCY,
                                    velocity=list(3e-4 * np.cross(eye.axis0, eye.turn_axis))))
    s = vfix.load_scenario(str(path))
    assert s.frames == ["eye"]
    assert s.frame_setup("turn").fixture_frames == [0, 0] and s.input_frame(0) == 0
    run = vfix.run_scenario(s)
    traj = run.trajectory
    rows = len(traj["cycle"])
    assert rows == 500
    for k in range(rows):  # the true pose at the row's t + dt, in closed form
        r, origin, _, _ = eye.pose((k + 1) * DT)
        quat = [traj[f"frame_eye_q{c}"][k] for c in "wxyz"]
        w, x, y, z = quat
        from_quat = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                              [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                              [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(from_quat, r, rtol=0, atol=1e-12)
        np.testing.assert_allclose([traj[f"frame_eye_{c}"][k] for c in "xyz"], origin, rtol=0, atol=1e-12)
        tip = np.array([traj[f"tip_{c}"][k] for c in "xyz"])
        axis = np.array([traj[f"axis_{c}"][k] for c in "xyz"])
        assert shaft_distance(r @ eye.port + origin, tip, axis) <= EPS + 1e-7
    assert run.summary["frames"] == [{"name": "eye", "tracked": False,
                                      "tracker": {"latency": 0.0, "noise": 0.0, "angle_noise": 0.0, "seed": 1}}]
    tracking = run.phases[0]["tracking"]
    assert 0.95 <= tracking["ratio"] <= 1.05  # measured in the eye frame
    assert [f["frame"] for f in run.phases[0]["fixtures"]] == ["eye", "eye"]
    assert run.ok
