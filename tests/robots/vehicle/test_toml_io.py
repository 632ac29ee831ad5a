"""Vehicle parameters to and from TOML: exact round trips, errors that name the key."""

import numpy as np
import pytest

from robots import TaskqpError, bluerov2_heavy_layout
from robots.vehicle.parameters import PRESETS
from robots.vehicle.toml_io import load_vehicle, save_vehicle, vehicle_from_toml, vehicle_to_toml

ARRAYS = ("inertia", "r_g", "r_b", "added_mass", "linear_damping", "quadratic_damping")


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_every_preset_round_trips_exactly(preset, tmp_path):
    parameters = PRESETS[preset]()
    layout = bluerov2_heavy_layout()
    loaded = load_vehicle(save_vehicle(tmp_path / "v.toml", parameters, layout))
    back = loaded.parameters
    assert back.name == parameters.name and back.source == parameters.source
    for key in ("mass", "volume", "rho", "gravity"):
        assert getattr(back, key) == getattr(parameters, key)
    for key in ARRAYS:
        np.testing.assert_array_equal(getattr(back, key), getattr(parameters, key))
    np.testing.assert_array_equal(back.mass_matrix, parameters.mass_matrix)
    np.testing.assert_array_equal(back.hull.size, parameters.hull.size)
    np.testing.assert_array_equal(loaded.thrusters.tcm, layout.tcm)


def _edited(old: str, new: str) -> str:
    text = vehicle_to_toml(PRESETS["bluerov2_heavy"]())
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("mass = 13.5", "mass = -13.5", r"\[vehicle\].*mass"),
        ("mass = 13.5", "mas = 13.5", r"unknown key\(s\) \['mas'\] in \[vehicle\]"),
        ("mass = 13.5", "", r"missing key\(s\) \['mass'\] in \[vehicle\]"),
        ("volume = 0.0134", 'volume = "big"', r"\[vehicle\]\.volume must be a number"),
        ("r_b = [0.0, 0.0, -0.01]", "r_b = [0.0, -0.01]", r"\[vehicle\]\.r_b must have shape 3"),
        ("linear_damping = [13.7", "linear_damping = [-13.7", r"linear_damping must be >= 0"),
        ("size = [0.457", "size = [-0.457", r"\[hull\].*hull\.size"),
        ("[vehicle]", "[vehicle", r"not valid TOML"),
    ],
)
def test_bad_files_name_the_key(old, new, message):
    with pytest.raises(TaskqpError, match=message):
        vehicle_from_toml(_edited(old, new), where="test.toml")


def test_added_mass_shape_and_thruster_tables_are_checked():
    text = vehicle_to_toml(PRESETS["rexrov"](), bluerov2_heavy_layout())
    line = next(x for x in text.splitlines() if x.startswith("added_mass"))
    five_rows = "added_mass = " + str([[1.0] * 6] * 5)
    with pytest.raises(TaskqpError, match=r"\[vehicle\]\.added_mass must have shape 6x6"):
        vehicle_from_toml(text.replace(line, five_rows))
    with pytest.raises(TaskqpError, match=r"\[thrusters\]: positions and directions"):
        vehicle_from_toml(text.replace("directions = [[", "directions = [[0.0, 0.0, 1.0], [", 1))
    with pytest.raises(TaskqpError, match=r"cannot read vehicle file"):
        load_vehicle("/nonexistent/vehicle.toml")
