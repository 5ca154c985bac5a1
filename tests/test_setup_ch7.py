"""setup.json of the Ch. 7 datasets ch7_contact and ch7_maps: written by setup_data() without re-simulating,
equal to the committed file, and holding what notebooks 07 and 08 read (§7.5–7.6)."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.controllers import from_entry
from kinesthetic.io import load_setup
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.scenes import get_scene


@pytest.mark.parametrize("name", ["ch7_contact", "ch7_maps"])
def test_readme_describes_the_setup(name):
    assert "## setup.json" in (RAW_DIR / name / "README.md").read_text()


def test_ch7_contact_setup_declares_the_published_setup():
    s = load_setup(RAW_DIR / "ch7_contact")
    assert s.reproduces == "ch7" and s.simulated is True and s.h_s == pytest.approx(0.15)  # §7.4
    assert s.thresholds == {"triangle": 22.0, "constant": 4.0}  # §7.5.2
    c = s.controller_entry()
    assert c["num"][0] == pytest.approx(0.25 * 0.15, rel=1e-12)  # Kc·h, Eq. (7.13)–(7.14)
    assert -c["num"][1] / c["num"][0] == pytest.approx(0.35 + 0.85, rel=1e-12) and c["limits"] == [
        0.0,
        50.0,
    ]
    sfr = s.controller_entry(s.extra["controller_by_antiwindup"]["save_freeze_restore"])
    assert sfr["antiwindup"] == "save_freeze_restore" and sfr["save_below"] == pytest.approx(0.25)
    built = from_entry(c)
    assert np.allclose(built.num, c["num"]) and built.dt == pytest.approx(0.15)
    touch = s.scene("touch_box")
    assert touch.start.z == pytest.approx(0.057) and touch.objects[0].height == pytest.approx(
        0.03
    )  # §5.3.2
    g = s.extra["finger_geometry"]
    assert g["tip_rest_x_m"] - touch.objects[0].footprint[1] == pytest.approx(
        0.0174, abs=2e-6
    )  # §5.3.2 (both rounded to 1 µm)
    for gap in (0, 60, 90):
        name = f"boxes_gap_{gap}mm"
        got, want = s.scene(name).footprints(), get_scene(name).footprints()
        assert list(got) == list(want) and all(
            np.allclose(got[k], want[k], atol=1e-12) for k in want
        )


def test_ch7_maps_setup_holds_the_scan():
    s = load_setup(RAW_DIR / "ch7_maps")
    assert s.reproduces == "ch7" and s.thresholds == {"constant": 4.0}  # §7.6
    assert s.extra["pass_step_m"] == pytest.approx(0.008)  # §7.6
    assert set(s.scenes) == {"boxes_gap_0mm", "boxes_gap_60mm", "boxes_gap_90mm"}
    assert [round(1e3 * o.height, 1) for o in s.scene("boxes_gap_60mm").objects] == [
        40.9,
        49.3,
        55.4,
    ]
