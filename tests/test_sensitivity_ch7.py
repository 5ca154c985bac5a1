"""The Ch. 7 sensitivity study (issue 25 item 5): the soft finger's unpublished parameters reach the
generated data, and the ``ch7`` study runs the notebooks that check the Ch. 7 physics rows."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from kinesthetic.run import sensitivity
from kinesthetic.run.sensitivity import STUDIES, _unpublished, study
from kinesthetic.sim import virtual_lab
from kinesthetic.sim.plants.soft_finger import SoftFingerPhysics
from kinesthetic.sim.virtual_lab import ch7_contact, ch7_free_motion, soft_physics
from lab_command import in_process


def test_every_ch7_physics_dataset_declares_the_soft_fingers_shipped_values(monkeypatch):
    monkeypatch.setattr(sensitivity, "_lab", in_process)  # the lab's command, in this process
    shipped = SoftFingerPhysics()
    for name in ("ch7_orientations", "ch7_contact", "ch7_maps", "ch7_free_motion"):
        values = virtual_lab.unpublished(name)
        assert set(values) == {
            "segment_damping_nms_rad",
            "moment_per_kpa_nm",
            "regulator_tau_s",
            "sensor_gain_kohm_m",
            "mass_kg",
            "friction",
            "noise_std_kohm",
        }, name
        assert values["regulator_tau_s"] == pytest.approx(0.126714, rel=1e-9)
        assert values["mass_kg"] == pytest.approx(0.0172) and values["noise_std_kohm"] == 0.4
        assert values == {k: float(getattr(shipped, k)) for k in values}
    s = study("ch7")
    assert _unpublished(s, "ch7") == virtual_lab.unpublished("ch7_contact")
    # 06 runs on the sample's ch7_free_motion (its physics contact runs) with the orientations
    # beside it, 07/08 read the contact logs and the scans beside ch6_multilink: every Ch. 7
    # dataset a pass reads is one the sample generates
    read = {v for p in s.passes for v in (p.dataset, *p.params.values()) if v.startswith("ch7")}
    assert read == set(s.generates)
    assert read == {"ch7_free_motion", "ch7_orientations", "ch7_contact", "ch7_maps"}
    assert s.chapter == "ch7"
    assert [p.only for p in STUDIES["ch7"].passes] == [("06",), ("07",), ("08",)]


def test_a_value_in_force_reaches_every_finger_and_the_cached_rest_pose():
    shipped = SoftFingerPhysics()
    offset, y0 = shipped.sensor_offset_kohm, ch7_contact.rest_pose(True)
    pressing0 = ch7_free_motion.soft_rest_reading()  # the finger of ch7_free_motion's contact runs
    with soft_physics.varied({"sensor_gain_kohm_m": 1.1 * shipped.sensor_gain_kohm_m}):
        f = soft_physics.soft_finger("free", noise_std_kohm=0.0)  # an explicit keyword wins
        assert f.physics.noise_std_kohm == 0.0
        y1 = ch7_contact.rest_pose(True)  # the cache is keyed on the values in force
        pressing1 = ch7_free_motion.soft_rest_reading()
    assert (pressing1 - offset) / (pressing0 - offset) == pytest.approx(1.1, rel=1e-5)
    assert soft_physics.soft_finger("free").physics.sensor_gain_kohm_m == shipped.sensor_gain_kohm_m
    assert ch7_contact.rest_pose(True) == y0  # the shipped finger's entry, after the block
    # the gain moves the reading, not the physics: 10 % farther from the straight finger's reading
    assert (y1["y"] - offset) / (y0["y"] - offset) == pytest.approx(1.1, rel=1e-6)
    assert y1["tip_dz_m"] == y0["tip_dz_m"]
    # 20 % more mass: the stiffness follows (×1.2), so the printed rest pose stays — the tip's drop
    # 0.0212 m (0.057 − 0.0358, §5.3.2) within 0.01 mm; without it the sag would grow by ≈ 18 %
    with soft_physics.varied({"mass_kg": 1.2 * shipped.mass_kg}):
        k = soft_physics.soft_finger("free").physics.segment_stiffness_nm_rad
        heavy = ch7_contact.rest_pose(True)
    assert k == pytest.approx(1.2 * shipped.segment_stiffness_nm_rad)
    assert heavy["tip_dz_m"] == pytest.approx(-0.0212, abs=1e-5)
    assert heavy["tip_dz_m"] == pytest.approx(y0["tip_dz_m"], abs=1e-5)
    with pytest.raises(ValueError, match="sensor_offset_kohm"):
        with soft_physics.varied({"sensor_offset_kohm": 0.0}):
            pass


def test_a_failed_pass_fails_only_its_notebooks(monkeypatch, tmp_path):
    """07 and 08 are separate chains beside 06: 07 stopping leaves the others' statuses."""
    from kinesthetic.run import sensitivity as sens

    def fake(run, folders, out, kept=None):
        if run.only == ("07",):
            return {sens.FAILED: "notebook 07_contact_tasks failed: AssertionError"}
        return {(run.only[0], f"ch7.k{run.only[0]}"): "reproduced"}

    monkeypatch.setattr(sens, "_run", fake)
    got = sens._passes(STUDIES["ch7"], {}, tmp_path, None)
    assert sens._status(got, "06", "ch7.k06") == sens._status(got, "08", "ch7.k08") == "reproduced"
    assert sens._status(got, "07", "ch7.touch_detected_s") == (
        "failed: notebook 07_contact_tasks failed: AssertionError"
    )
    assert sens._status(got, "06", "ch7.other") == "missing"


def test_a_sample_of_the_orientations_carries_its_values_into_the_data(tmp_path):
    """Through the lab command, as the study generates it: a 10 % higher sensor gain scales every
    reading's distance from the straight finger by 1.1 (the gain does not move the physics)."""
    shipped = virtual_lab.RAW_DIR / "ch7_orientations"
    gain = SoftFingerPhysics().sensor_gain_kohm_m
    virtual_lab.generate("ch7_orientations", tmp_path, physics={"sensor_gain_kohm_m": 1.1 * gain})
    setup = json.loads((tmp_path / "setup.json").read_text())
    before = json.loads((shipped / "setup.json").read_text())
    assert setup["extra"]["physics"]["sensor_gain_kohm_m"] == pytest.approx(1.1 * gain)
    offset = SoftFingerPhysics().sensor_offset_kohm
    y1, y0 = setup["extra"]["rest_reading_kohm"], before["extra"]["rest_reading_kohm"]
    for o in (
        "down",
        "up",
    ):  # gravity bends the deflated finger with (down) or against (up) its curl
        assert (y1[o] - offset) / (y0[o] - offset) == pytest.approx(1.1, rel=1e-5), o
    # to the side gravity acts across the bending plane: no curvature, the offset whatever the gain
    assert y1["side"] == y0["side"] == pytest.approx(offset, abs=1e-3)
    sample, ship = pd.read_csv(tmp_path / "runs.csv"), pd.read_csv(shipped / "runs.csv")
    assert len(sample) == len(ship) and not sample.y.equals(ship.y)


def test_the_ch7_study_compares_the_chapters_keys_and_its_predictions_beyond_the_paper():
    from kinesthetic.run.sensitivity import _studied

    assert _studied("ch7.touch_detected_s", "ch7")
    assert _studied("other.ch7_residual_detectors_no_later", "ch7")
    # the rows of the datasets read beside the sample's (Ch. 6, Ch. 5) are not the study's
    assert not _studied("ch6.threshold_constant", "ch7")
    assert not _studied("other.ch6_anything", "ch7")
    assert not _studied("ch7x.key", "ch7")
