"""The examples run headless on short settings."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_uvms_hierarchy_example_keeps_clearance(tmp_path):
    """The UVMS example reaches its goal, keeps its safety clearances and writes its figure."""
    result = _load("uvms_hierarchy").main(["--duration", "10", "--plot", str(tmp_path / "f.png")])
    assert result["final_position_error_m"] < 1e-3
    assert result["min_clearance_ee_m"] >= 0.1 - 0.02 and result["min_altitude_m"] >= 1.0
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_admittance_contact_example_settles_at_the_series_stiffness():
    """Pressing 2 cm into the panel settles at depth K k / (K + k), far below the unfiltered k depth."""
    result = _load("admittance_contact").main(["--depth", "0.02", "--duration", "6"])
    assert abs(result["force_N"] - result["expected_N"]) < 0.01 * result["expected_N"]
    assert result["without_filter_N"] > 10 * result["force_N"]


@pytest.mark.parametrize("name", ["jaco2_on_bluerov2", "gen3_on_bluerov2", "oberon7_on_bluerov2"])
def test_shipped_arm_on_bluerov2_reaches_its_target_within_limits(name, tmp_path):
    """Each shipped URDF arm on a BlueROV2 Heavy (headless): the end-effector reaches the end of
    its 4 s line, no joint passes its safety threshold, the guard keeps (nearly) its 10 cm."""
    result = _load(name).main(["--duration", "4.5"])
    assert result["final_position_error_m"] < 2e-3
    assert result["joint_limit_depth_past_safety"] <= 1e-9
    assert result["min_clearance_m"] >= 0.1 - 0.005
