"""The Python examples run (exit 0 = their own checks held); the dot VF prints the same table as
the C++ example examples/01_dot_vf.cpp."""
import os
import subprocess
import sys

import pytest

from conftest import BUILD, ROOT

EXAMPLES = ROOT / "examples" / "python"


def run_example(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=600)


def table(stdout):
    """mode, start, arrival cycle, arrival and pushed errors of each row (timings left out)."""
    rows = []
    for line in stdout.splitlines():
        f = line.split()
        if len(f) >= 7 and f[0] in ("nonlinear", "linear", "exact"):
            rows.append((f[0], float(f[1]), int(f[2]), float(f[3]), float(f[4])))
    return rows


def test_dot_vf_reproduces_the_cpp_example(tmp_path):
    exe = BUILD / "examples" / "vfix_example_01_dot_vf"
    assert exe.exists(), f"build the C++ example first: {exe}"
    cpp = subprocess.run([str(exe), str(tmp_path / "dot.csv")], capture_output=True, text=True, timeout=600)
    py = run_example("01_dot_vf.py")
    assert cpp.returncode == 0 and py.returncode == 0, py.stderr
    ours, theirs = table(py.stdout), table(cpp.stdout)
    assert len(ours) == len(theirs) == 24
    for a, b in zip(ours, theirs):
        assert a[:3] == b[:3]  # mode, start, the cycle of arrival
        assert a[3] == pytest.approx(b[3], rel=2e-3) and a[4] == pytest.approx(b[4], rel=2e-3)  # %.3e printed


def test_port_rcm_loop():
    r = run_example("02_port_rcm_loop.py")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "port: largest residual" in r.stdout and "eye: largest residual" in r.stdout


def test_turning_eye():
    r = run_example("04_turning_eye.py")
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count("4000 cycles, 0 held") == 2


def test_plot_scenario_writes_a_png(tmp_path):
    png = tmp_path / "plot.png"
    r = run_example("03_plot_scenario.py", ROOT / "data" / "scenarios" / "port_rcm.yaml", png)
    assert r.returncode == 0, r.stdout + r.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
