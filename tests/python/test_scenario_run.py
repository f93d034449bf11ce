"""vfix.run_scenario against `vfix run` on every shipped scenario: the summary equals the
`--json` object and the trajectory the CSV (to 1e-12; the timing columns differ by nature)."""
import csv
import json
import math

import numpy as np
import pytest

import vfix
from conftest import DATA, tool

SCENARIOS = sorted((DATA / "scenarios").glob("*.yaml"))
TIMING_KEYS = {"solve_us", "cycle_us", "wall_s"}
TIMING_COLUMNS = {"solve_us", "cycle_us"}


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: [r[i] for r in body] for i, name in enumerate(header)}


def assert_same(a, b, where="summary"):
    """Equal JSON values; numbers to 1e-12 relative (the text round-trips them exactly)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), where
        for k in a:
            assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300), f"{where}: {a} != {b}"
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_run_scenario_equals_the_cli(tmp_path, path):
    out = tmp_path / "traj.csv"
    cli_summary = json.loads(tool("run", path, "--out", out, "--json").stdout)
    header, columns = read_csv(out)

    run = vfix.run_scenario(str(path))
    summary = run.summary
    for key in TIMING_KEYS:
        assert key in summary and key in cli_summary
        del summary[key], cli_summary[key]
    summary.pop("scenario"), cli_summary.pop("scenario")  # the path as given (both are the same file)
    assert_same(summary, cli_summary)

    traj = run.trajectory
    assert list(traj) == header
    for name in header:
        ours, theirs = traj[name], columns[name]
        assert len(ours) == len(theirs), name
        if ours.dtype.kind == "U":
            assert list(ours) == theirs, name
        elif name not in TIMING_COLUMNS:
            expected = np.array([float(c) if c != "" else np.nan for c in theirs])
            np.testing.assert_array_equal(np.isnan(ours), np.isnan(expected), err_msg=name)
            np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12, equal_nan=True, err_msg=name)
    assert run.ok == cli_summary["ok"]


def test_run_scenario_every_and_errors(tmp_path):
    run = vfix.run_scenario(vfix.load_scenario(str(DATA / "scenarios" / "dot.yaml")), every=10)
    cycles = run.summary["cycles"]
    np.testing.assert_array_equal(run.trajectory["cycle"], np.arange(0, cycles, 10))
    with pytest.raises(vfix.Error, match="every: expected an integer >= 1"):
        vfix.run_scenario(str(DATA / "scenarios" / "dot.yaml"), every=0)
    bad = tmp_path / "bad.yaml"
    bad.write_text("vfix_scenario: 2\n")
    with pytest.raises(vfix.Error, match=str(bad)):
        vfix.run_scenario(str(bad))


def test_phases_report_allowance_and_fixtures():
    s = vfix.load_scenario(str(DATA / "scenarios" / "retinal_vein_cannulation.yaml"))
    run = vfix.run_scenario(s, every=100)
    for p, phase in enumerate(run.phases):
        labels = [f.label for f in s.fixtures(p)]
        assert [f["label"] for f in phase["fixtures"]] == labels
        assert [f.label for f in s.fixtures(phase["name"])] == labels
        for f in phase["fixtures"]:
            assert f["allowance"] >= 0.0
            assert f["max_residual"] == run.summary["phases"][p]["max_residual"][f["label"]]
