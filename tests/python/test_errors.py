"""Bad input of every kind raises vfix.Error (a ValueError) with the same one-line message the
command-line tool prints."""
import pathlib

import numpy as np
import pytest

import vfix
from conftest import ROOT, tool

# Every test URDF but the one whose hostile names are all legal (it must load).
BAD_URDFS = sorted(p for p in (ROOT / "tests" / "data" / "urdf").glob("*.urdf") if p.stem != "hostile_names")


@pytest.mark.parametrize("path", BAD_URDFS, ids=[p.stem for p in BAD_URDFS])
def test_bad_urdf_message_equals_the_cli(path):
    with pytest.raises(vfix.Error) as err:
        vfix.load_urdf(str(path), tip="tip")
    cli = tool("fk", path, "--tip", "tip", "--q", "0", check=False)
    assert cli.returncode == 2
    assert cli.stderr.strip() == "vfix fk: " + str(err.value)
    assert str(path) in str(err.value)


def test_bad_urdf_text_and_missing_links():
    with pytest.raises(vfix.Error, match="<mine>"):
        vfix.load_urdf_string("<robot name='r'><link name='a'/>", tip="a", source="<mine>")
    with pytest.raises(vfix.Error, match="nowhere"):
        vfix.load_urdf(str(ROOT / "data" / "urdf" / "retinal_robot.urdf"), tip="nowhere")
    with pytest.raises(vfix.Error, match="no_file.urdf"):
        vfix.load_urdf("no_file.urdf", tip="tip")
    with pytest.raises(vfix.Error, match="path: expected a string"):
        vfix.load_urdf(3, tip="tip")


SCENARIO = """vfix_scenario: 1
robot: {{urdf: {urdf}, tip: tool_tip{robot_extra}}}
control: {{rate_hz: 1000{control_extra}}}
phases:
  - name: hold
    duration: 0.01
    fixtures:
      - {{type: dot, point: [0, 0, 0], epsilon: {epsilon}}}
"""
BAD_SCENARIOS = {
    "unknown key": dict(robot_extra=", bogus: 1"),
    "negative epsilon": dict(epsilon="-1"),
    "nan": dict(epsilon=".nan"),
    "string for a number": dict(control_extra=', damping: "1e-5"'),
    "out of range": dict(control_extra=", velocity_scale: 2"),
    "bad joint": dict(robot_extra=", q0: {nope: 0.1}"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_bad_scenario_message_equals_the_cli(tmp_path, case):
    fields = dict(urdf=ROOT / "data" / "urdf" / "retinal_robot.urdf", robot_extra="", control_extra="", epsilon="1e-5")
    fields.update(BAD_SCENARIOS[case])
    path = tmp_path / "bad.yaml"
    path.write_text(SCENARIO.format(**fields))
    with pytest.raises(vfix.Error) as err:
        vfix.load_scenario(str(path)).load_robot()
    cli = tool("run", path, "--quiet", check=False)
    assert cli.returncode == 2
    assert cli.stderr.strip() == "vfix run: " + str(err.value)
    assert str(err.value).startswith(str(path) + ": ")


def test_good_scenario_loads():
    s = vfix.load_scenario(str(ROOT / "data" / "scenarios" / "dot.yaml"))
    robot = s.load_robot()
    assert s.dt == 1.0 / s.rate_hz and s.total_cycles >= len(s.phases) >= 1
    assert s.initial_positions(robot).shape == (robot.dof,)


def test_cycle_config_errors(retinal):
    with pytest.raises(vfix.Error, match=r"CycleConfig: unknown keyword 'rate' \(allowed: dt, mode"):
        vfix.CycleConfig(rate=1000)
    with pytest.raises(vfix.Error, match='CycleConfig.mode: expected one of "linear", "nonlinear", "exact"'):
        vfix.CycleConfig(mode="qp")
    with pytest.raises(vfix.Error, match=r"CycleConfig.tool_axis: expected an array of shape \(3,\)"):
        vfix.CycleConfig(tool_axis=[0, 1])
    with pytest.raises(vfix.Error, match="CycleConfig.lazy_rows: expected True or False"):
        vfix.CycleConfig(lazy_rows="yes")
    with pytest.raises(vfix.Error, match="velocity_scale"):  # validated by the solver's setup
        vfix.CycleSolver(retinal, [], vfix.CycleConfig(velocity_scale=2.0))
    with pytest.raises(vfix.Error, match="dt"):
        vfix.CycleSolver(retinal, [], vfix.CycleConfig(dt=float("nan")))


def test_step_shapes_raise_but_nan_is_a_status(retinal):
    cycle = vfix.CycleSolver(retinal, [])
    with pytest.raises(vfix.Error, match=r"q: expected an array of shape \(6,\), got shape \(1, 6\)"):
        cycle.step(np.zeros((1, 6)))
    with pytest.raises(vfix.Error, match=r"linear: expected an array of shape \(3,\)"):
        cycle.step(np.zeros(6), linear=[0, 0])
    with pytest.raises(vfix.Error, match="angular: expected real numbers"):
        cycle.step(np.zeros(6), angular=np.zeros(3, dtype=complex))
    # The cycle never raises on NaN (the real-time contract): it holds with invalid_input.
    r = cycle.step([0, np.nan, 0, 0, 0, 0])
    assert r.status == "invalid_input" and not np.any(r.dq)
    assert cycle.step(np.zeros(6), linear=[np.inf, 0, 0]).status == "invalid_input"
    # A strided view is accepted (copied), not misread.
    q = np.zeros(12)[::2]
    assert cycle.step(q).status in ("ok", "dead_band")
