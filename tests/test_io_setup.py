"""kinesthetic.io.load_setup: the dataset's setup.json, validated with errors naming file and key."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinesthetic.control.controllers import (
    DiscreteController,
    SaveFreezeRestore,
    from_entry,
    to_entry,
)
from kinesthetic.io import DataError, load_setup
from kinesthetic.paths import RAW_DIR


def write(tmp_path, data) -> None:
    (tmp_path / "setup.json").write_text(json.dumps(data))


def test_a_folder_without_setup_declares_nothing(tmp_path):
    s = load_setup(tmp_path)
    assert (
        s.path is None and not s.is_reproduction and s.actuator_limits is None and not s.has_truth
    )
    with pytest.raises(KeyError, match="no threshold for reference kind 'constant'"):
        s.threshold("constant")


def test_a_user_setup_round_trips_controller_thresholds_and_truth(tmp_path):
    ctrl = SaveFreezeRestore(
        DiscreteController([0.3, -0.25], [1, -1.2, 0.2], 0.1, u_min=0, u_max=80), 0.5, hold="saved"
    )
    write(
        tmp_path,
        {
            "description": "my finger",
            "actuator": {"p_min": 0, "p_max": 80},
            "controllers": {"pi": to_entry(ctrl)},
            "thresholds": {"sinusoid": 12.5},
            "scenes": {
                "desk": {
                    "frame": "base",
                    "objects": [
                        {"name": "mug", "x_m": [0.1, 0.18], "y_m": [-0.04, 0.04], "height_m": 0.09}
                    ],
                }
            },
        },
    )
    s = load_setup(tmp_path)
    assert (
        s.actuator_limits == (0.0, 80.0)
        and s.threshold("sinusoid") == 12.5
        and not s.is_reproduction
    )
    rebuilt = from_entry(s.controller_entry())
    errors = np.sin(np.arange(300) / 7.0) * 40
    contact = (np.arange(300) % 60) < 10
    a = [ctrl.step(e, contact=c) for e, c in zip(errors, contact)]
    b = [rebuilt.step(e, contact=c) for e, c in zip(errors, contact)]
    assert np.allclose(a, b, rtol=0, atol=1e-12) and max(a) <= 80
    mug = s.scene("desk").object("mug")
    assert mug.footprint == pytest.approx((0.1, 0.18, -0.04, 0.04)) and mug.height == pytest.approx(
        0.09
    )


@pytest.mark.parametrize(
    "data, message",
    [
        ({"reproduce": "ch5"}, "unknown key 'reproduce'"),
        ({"reproduces": "ch9"}, "reproduces: 'ch9' is not one of"),
        ({"actuator": {"p_min": 50, "p_max": 0}}, "p_min 50.0 must be < p_max 0.0"),
        (
            {"thresholds": {"sinusoid": "high"}},
            "thresholds.sinusoid: expected a positive finite number",
        ),
        ({"controllers": {"c": {"num": [1.0], "den": [1, -1]}}}, "controllers.c: missing 'h_s'"),
        ({"controllers": {"c": {"num": [1, 2, 3], "den": [1, -1], "h_s": 0.1}}}, "must be proper"),
        (
            {"controllers": {"c": {"num": [1], "den": [1, -1], "h_s": 0.1, "antiwindup": "magic"}}},
            "antiwindup: 'magic'",
        ),
        (
            {
                "scenes": {
                    "desk": {
                        "objects": [
                            {"name": "mug", "x_m": [0.2, 0.1], "y_m": [0, 1], "height_m": 1}
                        ]
                    }
                }
            },
            r"scenes.desk.objects\[0\]: need x0 < x1",
        ),
    ],
)
def test_bad_setups_name_the_file_and_the_key(tmp_path, data, message):
    write(tmp_path, data)
    with pytest.raises(DataError, match=message) as info:
        load_setup(tmp_path)
    assert "setup.json" in str(info.value)


def test_invalid_json_names_the_file(tmp_path):
    (tmp_path / "setup.json").write_text("{'not': json}")
    with pytest.raises(DataError, match="setup.json: not valid JSON"):
        load_setup(tmp_path)


@pytest.mark.parametrize("folder", sorted(p.parent.name for p in RAW_DIR.glob("*/setup.json")))
def test_shipped_setups_load_and_declare_themselves_simulated(folder):
    s = load_setup(RAW_DIR / folder)
    assert s.simulated is True and (
        s.is_reproduction or folder == "realistic_finger"
    )  # the one "your finger" example
    assert "setup.json" in (RAW_DIR / folder / "README.md").read_text()
    for label in s.controllers:
        from_entry(s.controller_entry(label))


KINEMATICS = {
    "model": "constant_curvature",
    "length_m": 0.08,
    "y_flat": -298.666,
    "curvature_per_unit": 0.011255,
    "mount": {
        "origin_m": [0.0, 0.01, -0.02],
        "pitch_deg": 30.0,
        "heading_deg": 90.0,
        "curl": "down",
    },
}


def test_the_kinematics_block_is_read_and_gives_the_curvature(tmp_path):
    write(tmp_path, {"kinematics": KINEMATICS})
    k = load_setup(tmp_path).kinematics
    assert k.length_m == 0.08 and k.origin_m == (0.0, 0.01, -0.02) and k.curl == "down"
    assert k.pitch_deg == 30.0 and k.heading_deg == 90.0
    # κ = c·(y − y_flat): 0 at y_flat, c·100 one hundred units above it
    assert k.curvature(np.array([-298.666, -198.666])) == pytest.approx([0.0, 1.1255], abs=1e-9)
    assert k.to_dict() == KINEMATICS


def test_kinematics_is_optional_and_mount_keys_default(tmp_path):
    assert load_setup(tmp_path).kinematics is None
    write(tmp_path, {"kinematics": {"length_m": 0.1, "y_flat": 2.0, "curvature_per_unit": -3.0}})
    k = load_setup(tmp_path).kinematics
    assert (k.origin_m, k.pitch_deg, k.heading_deg, k.curl) == ((0.0, 0.0, 0.0), 0.0, 0.0, "down")
    assert k.radius_m == 0.0 and "radius_m" not in k.to_dict()
    write(tmp_path, {"kinematics": {**KINEMATICS, "radius_m": 0.006}})
    assert load_setup(tmp_path).kinematics.to_dict()["radius_m"] == 0.006
    assert k.curvature(1.0) == pytest.approx(3.0)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"length_m": -0.08}, r"kinematics.length_m: expected a positive finite number"),
        ({"model": "piecewise"}, r"kinematics.model: 'piecewise' is not one of"),
        ({"curvature_per_unit": 0}, r"kinematics.curvature_per_unit: must be non-zero"),
        ({"y_flat": "flat"}, r"kinematics.y_flat: expected a finite number"),
        ({"lenght_m": 0.08}, r"kinematics: unknown key 'lenght_m' \(did you mean 'length_m'"),
        ({"mount": {"curl": "left"}}, r"kinematics.mount.curl: 'left' is not one of"),
        ({"mount": {"origin_m": [0, 0]}}, r"kinematics.mount.origin_m: expected \[x, y, z\]"),
        ({"mount": {"pitch": 30}}, r"kinematics.mount: unknown key 'pitch'"),
        ({"mount": {"heading_deg": None}}, r"kinematics.mount.heading_deg: expected a finite"),
        ({"radius_m": -0.001}, r"kinematics.radius_m: expected a finite number ≥ 0"),
    ],
)
def test_bad_kinematics_name_the_file_and_the_key(tmp_path, change, message):
    block = {k: v for k, v in KINEMATICS.items() if k != "lenght_m"} | change
    if "lenght_m" in change:
        del block["length_m"]
    write(tmp_path, {"kinematics": block})
    with pytest.raises(DataError, match=message) as info:
        load_setup(tmp_path)
    assert "setup.json" in str(info.value)


def test_a_kinematics_block_without_the_relation_names_the_missing_key(tmp_path):
    write(tmp_path, {"kinematics": {"length_m": 0.08, "y_flat": 0.0}})
    with pytest.raises(DataError, match=r"setup.json: kinematics: missing 'curvature_per_unit'"):
        load_setup(tmp_path)
