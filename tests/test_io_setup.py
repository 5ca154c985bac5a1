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
