"""FK and the geometric Jacobian: against the C++ values printed by `vfix fk --json` and against
finite differences of the FK itself."""
import json

import numpy as np
import pytest

import vfix
from conftest import DATA, HERE, ROOT, URDFS, count, random_q, tool


def cli_fk(urdf, tip, q, point):
    args = ["fk", urdf, "--tip", tip, "--q", ",".join(repr(float(v)) for v in q), "--json"]
    if point is not None:
        args += ["--point", ",".join(repr(float(v)) for v in point)]
    return json.loads(tool(*args).stdout)


@pytest.mark.parametrize("name", sorted(URDFS))
def test_fk_and_jacobian_equal_the_cli(name, rng):
    path = str(DATA / "urdf" / f"{name}.urdf")
    robot = vfix.load_urdf(path, tip=URDFS[name])
    for _ in range(count(5)):
        q = random_q(robot, rng)
        point = rng.uniform(-0.05, 0.05, 3)
        expected = cli_fk(path, robot.tip, q, point)
        x, R = robot.fk(q, point=point)
        J = robot.jacobian(q, point=point)
        assert x.dtype == np.float64 and x.shape == (3,) and R.shape == (3, 3) and J.shape == (6, robot.dof)
        np.testing.assert_allclose(x, expected["position"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(R, expected["rotation"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(J, expected["jacobian"], rtol=0, atol=1e-12)


def rotation_vector_of(R):
    """Rotation vector of a small rotation R (log map, first order is enough for h = 1e-6)."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


@pytest.mark.parametrize("name", sorted(URDFS))
def test_jacobian_equals_finite_differences(name, rng):
    robot = vfix.load_urdf(str(DATA / "urdf" / f"{name}.urdf"), tip=URDFS[name])
    h = 1e-6
    for _ in range(count(5)):
        q = random_q(robot, rng)
        point = rng.uniform(-0.05, 0.05, 3)
        J = robot.jacobian(q, point=point)
        for k in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[k] = h
            xp, Rp = robot.fk(q + dq, point=point)
            xm, Rm = robot.fk(q - dq, point=point)
            np.testing.assert_allclose(J[:3, k], (xp - xm) / (2 * h), rtol=0, atol=1e-8)
            np.testing.assert_allclose(J[3:, k], rotation_vector_of(Rp @ Rm.T) / (2 * h), rtol=0, atol=1e-8)


def test_robot_properties(retinal):
    assert retinal.dof == 6
    assert retinal.joint_names == ["j1", "j2", "j3", "j4", "j5", "j6"]
    assert retinal.base == "base_link" and retinal.tip == "tool_tip"
    for arr in (retinal.lower, retinal.upper, retinal.velocity):
        assert arr.dtype == np.float64 and arr.shape == (6,)
    assert np.all(retinal.lower < retinal.upper) and np.all(retinal.velocity > 0)


def test_link_argument_and_unknown_link(retinal):
    q = np.zeros(6)
    x_tip, _ = retinal.fk(q)
    x_named, _ = retinal.fk(q, link="tool_tip")
    np.testing.assert_array_equal(x_tip, x_named)
    with pytest.raises(vfix.Error, match="no_such_link"):
        retinal.fk(q, link="no_such_link")


def test_hostile_names_come_through_exactly():
    robot = vfix.load_urdf(str(HERE / "data" / "hostile_names.urdf"), tip='tip "quoted"')
    assert robot.joint_names == ["élan, vital", "関節 <2> 🦾", "it's & \\back"]
    assert robot.links == ["base", "Gelenk-ä", "リンク 2", 'tip "quoted"']
    x, _ = robot.fk([0.0, 0.0, 0.0], link="リンク 2")
    np.testing.assert_allclose(x, [0.1, 0.0, 0.1], atol=1e-15)
    cycle = vfix.CycleSolver(robot, [vfix.Dot(point=robot.fk(np.zeros(3))[0], epsilon=1e-3, label="ünïcode ✓")])
    assert list(cycle.step(np.zeros(3)).residuals) == ["ünïcode ✓"]


@pytest.mark.parametrize("bad, expected", [
    (np.zeros((1, 6)), r"q: expected an array of shape \(6,\), got shape \(1, 6\)"),
    (np.zeros((6, 1)), r"q: expected an array of shape \(6,\), got shape \(6, 1\)"),
    (np.zeros(7), r"q: expected an array of shape \(6,\), got shape \(7,\)"),
    (np.zeros(6, dtype=complex), "q: expected real numbers"),
    (np.zeros(6, dtype=bool), "q: expected real numbers"),
    (["a"] * 6, "q: expected real numbers"),
    ("000000", "q: expected an array of numbers, got the string"),
    (None, "q: expected an array of numbers, got None"),
    ([0, np.nan, 0, 0, 0, 0], r"q\[1\]: expected a finite number, got nan"),
    ([0, 0, 0, 0, np.inf, 0], r"q\[4\]: expected a finite number, got inf"),
])
def test_bad_q_raises_naming_q(retinal, bad, expected):
    for call in (retinal.fk, retinal.jacobian):
        with pytest.raises(vfix.Error, match=expected):
            call(bad)


def test_integer_and_float32_inputs_are_widened_exactly(retinal):
    q32 = np.array([0.25, -0.5, 0.0, 0.125, 0.0625, 0.0], dtype=np.float32)
    np.testing.assert_array_equal(retinal.fk(q32)[0], retinal.fk(q32.astype(np.float64))[0])
    np.testing.assert_array_equal(retinal.fk([0, 0, 0, 0, 0, 0])[0], retinal.fk(np.zeros(6))[0])


def test_error_is_a_value_error():
    assert issubclass(vfix.Error, ValueError)


def test_hostile_names_key_the_run_dictionaries():
    """A scenario on a robot whose joint names hold a comma, quotes, markup, ä and 200 characters:
    the trajectory's joint columns and the residual dictionary are keyed by the exact names."""
    scenario = ROOT / "tests" / "viewer" / "data" / "hostile.yaml"
    robot = vfix.load_urdf(str(scenario.parent / "hostile_names.urdf"), tip="tip")
    run = vfix.run_scenario(str(scenario))
    assert 'j1,"el"' in robot.joint_names
    assert any("</script>" in name for name in robot.joint_names)
    for name in robot.joint_names:
        assert run.trajectory["q_" + name].shape == (run.summary["cycles"],)
    assert "res_guide" in run.trajectory
