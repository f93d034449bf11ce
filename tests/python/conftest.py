"""Shared paths, seeds and helpers of the Python tests (run through ctest: `python: pytest`)."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import vfix

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
HERE = pathlib.Path(__file__).resolve().parent
BUILD = pathlib.Path(os.environ.get("VFIX_BUILD_DIR", ROOT / "build"))
TOOL = pathlib.Path(os.environ.get("VFIX_TOOL") or BUILD / "vfix")
URDFS = {"retinal_robot": "tool_tip", "three_link": "tip", "panda": None}


def seed(fallback=20181206):
    """VFIX_SEED overrides the default, as in the C++ tests (tests/support/seed.hpp)."""
    return int(os.environ.get("VFIX_SEED", fallback))


def count(fallback):
    return int(os.environ.get("VFIX_COUNT", fallback))


@pytest.fixture
def rng():
    return np.random.default_rng(seed())


@pytest.fixture(scope="session")
def retinal():
    return vfix.load_urdf(str(DATA / "urdf" / "retinal_robot.urdf"), tip="tool_tip")


def tool(*args, check=True):
    """Runs the built command-line tool; returns the CompletedProcess."""
    assert TOOL.exists(), f"the vfix tool is not built at {TOOL} (set VFIX_TOOL)"
    return subprocess.run([str(TOOL), *map(str, args)], capture_output=True, text=True, check=check)


def random_q(robot, rng):
    """Joint positions inside the limits (continuous joints: within +-pi)."""
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    return lo + (hi - lo) * rng.uniform(0.05, 0.95, robot.dof)


def cartesian_tool_urdf(speed=0.05, turn=1.0, travel=0.5):
    """A 6-DOF tool: prismatic x, y, z then revolute z, y, x, so the tip translates and the tool
    turns freely (the orientation fixtures need that)."""
    axes = ["1 0 0", "0 1 0", "0 0 1", "0 0 1", "0 1 0", "1 0 0"]
    names = ["x", "y", "z", "yaw", "pitch", "roll"]
    links = ["world"] + [n + "_link" for n in names]
    xml = ['<robot name="cartesian_tool">'] + [f'<link name="{l}"/>' for l in links]
    for i, n in enumerate(names):
        kind, lim, vel = ("prismatic", travel, speed) if i < 3 else ("revolute", 2 * np.pi, turn)
        xml.append(f'<joint name="{n}" type="{kind}"><parent link="{links[i]}"/><child link="{links[i + 1]}"/>'
                   f'<axis xyz="{axes[i]}"/><limit lower="{-lim}" upper="{lim}" velocity="{vel}" effort="1"/></joint>')
    xml.append("</robot>")
    return "\n".join(xml)


@pytest.fixture(scope="session")
def cartesian():
    return vfix.load_urdf_string(cartesian_tool_urdf(), tip="roll_link", source="<cartesian tool>")
