"""The tracking figures of a run (per phase in the summary, per cycle in the trajectory) against
an independent computation: the trajectory's own tip column, the input columns, and the
singular values of the speed-scaled Jacobian from vfix.RobotModel.jacobian by numpy's SVD."""
import numpy as np
import pytest

import vfix
from conftest import DATA

URDF = DATA / "urdf" / "retinal_robot.urdf"
JOINTS = ["j1", "j2", "j3", "j4", "j5", "j6"]


def free_motion(tmp_path, q0, velocity, duration, joint_terms=True):
    """A scenario without fixtures: the tip asked to move at `velocity` [m/s] from q0."""
    q0_text = ", ".join(f"{j}: {v}" for j, v in zip(JOINTS, q0))
    path = tmp_path / "free.yaml"
    path.write_text(
        "vfix_scenario: 1\n"
        f"robot: {{urdf: {URDF}, tip: tool_tip, q0: {{{q0_text}}}}}\n"
        f"control: {{rate_hz: 1000, solver: qp, joint_terms: {str(joint_terms).lower()}}}\n"
        "phases:\n"
        f"  - name: free\n    duration: {duration}\n    fixtures: []\n"
        f"    input: {{kind: velocity, linear: [{velocity[0]}, {velocity[1]}, {velocity[2]}]}}\n"
    )
    return vfix.run_scenario(str(path))


def speed_singular_values(robot, q):
    """sigma of the translational Jacobian with each joint at its full speed [m/s], descending."""
    jv = robot.jacobian(q)[:3] * robot.velocity
    return np.linalg.svd(jv, compute_uv=False)


def columns(traj, names):
    return np.column_stack([traj[n] for n in names])


def check_against_trajectory(run, robot):
    traj = run.trajectory
    tip = columns(traj, ["tip_x", "tip_y", "tip_z"])
    achieved = columns(traj, ["achieved_dx", "achieved_dy", "achieved_dz"])
    asked = columns(traj, ["in_dx", "in_dy", "in_dz"])
    q = columns(traj, ["q_" + j for j in JOINTS])
    # achieved_d* is the tip's displacement in the cycle: the tip column's differences
    np.testing.assert_allclose(achieved[1:], np.diff(tip, axis=0), rtol=0, atol=1e-15)
    # sigma_min is taken at the cycle's start: the joints of the row before
    sigma = np.array([speed_singular_values(robot, q[k])[-1] for k in range(len(q) - 1)])
    np.testing.assert_allclose(traj["sigma_min"][1:], sigma, rtol=1e-8)
    # the phase's figures are the sums and extremes of the rows
    t = run.phases[0]["tracking"]
    norm = np.linalg.norm(asked, axis=1)
    along = np.einsum("ij,ij->i", achieved, asked) / norm
    assert t["asked_path"] == pytest.approx(norm.sum(), rel=1e-12)
    assert t["achieved_path"] == pytest.approx(along.sum(), rel=1e-9)
    assert t["ratio"] == pytest.approx(along.sum() / norm.sum(), rel=1e-9)
    cos = np.clip(along / np.linalg.norm(achieved, axis=1), -1.0, 1.0)
    assert t["worst_angle"] == pytest.approx(np.arccos(cos).max(), rel=1e-6, abs=1e-9)
    assert t["sigma_min"] == pytest.approx(traj["sigma_min"].min(), rel=1e-12)
    return t, sigma


def test_tracking_from_a_bent_pose(tmp_path):
    robot = vfix.load_urdf(str(URDF), tip="tool_tip")
    run = free_motion(tmp_path, [0.3, -0.8, 0, 0, 0, 0], [0.001, 0.001, 0], 1.0)
    t, sigma = check_against_trajectory(run, robot)
    assert t["ratio"] >= 0.98
    assert t["singular_cycles"] == 0 and not t["singular_at_start"]
    assert t["cycles_at_limit"] == 0
    assert sigma.min() > 0.02 * speed_singular_values(robot, [0.3, -0.8, 0, 0, 0, 0])[0]


def test_tracking_from_the_stretched_pose_reports_the_lost_direction(tmp_path):
    robot = vfix.load_urdf(str(URDF), tip="tool_tip")
    q0 = [0, 0, 0, 0, 0, 0]
    run = free_motion(tmp_path, q0, [0.001, 0, 0], 0.5)
    t, sigma = check_against_trajectory(run, robot)
    s = speed_singular_values(robot, q0)
    assert s[-1] < 0.02 * s[0]  # the radial direction is near-singular at q = 0
    assert t["singular_at_start"]
    assert t["singular_cycles"] > 0
    assert any("singularity" in w for w in run.summary["warnings"])
    assert t["ratio"] >= 0.95  # x is not the singular direction


def test_joint_terms_false_reports_no_lost_direction(tmp_path):
    run = free_motion(tmp_path, [0, 0, 0, 0, 0, 0], [0.001, 0, 0], 0.2, joint_terms=False)
    t = run.phases[0]["tracking"]
    assert t["singular_cycles"] == 0 and not t["singular_at_start"]
