"""virtual_lab ch7_maps (the MuJoCo soft finger): the §7.6 scan pattern and what the passes must show."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import load_runs
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import ch7_maps as lab

COMMITTED = RAW_DIR / "ch7_maps"


def test_readme_and_size():
    readme = (COMMITTED / "README.md").read_text()
    assert (
        "SIMULATED" in readme
        and f"master seed {lab.SEED}" in readme
        and "save/freeze/restore" in readme
    )
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 2_000_000


@pytest.fixture(scope="module")
def runs():
    return load_runs(COMMITTED)


def test_scan_pattern_is_the_printed_one(runs):
    meta = runs.meta
    assert sorted(meta["scene"].unique()) == ["boxes_gap_0mm", "boxes_gap_60mm", "boxes_gap_90mm"]
    assert (meta["task"] == "raster").all() and (
        meta["threshold"].astype(float) == 4.0
    ).all()  # T = 4 kΩ (§7.6)
    for sc in lab.SCENES:
        ys = np.sort(
            runs.samples[runs.samples["run"].isin(runs.select(scene=sc))]
            .groupby("run")["y_m"]
            .first()
        )
        np.testing.assert_allclose(np.diff(ys), 0.008, atol=1e-9)  # 0.008 m between passes (§7.6)
    one = runs.run(meta.index[0])
    cruise = one[(one.t_s > lab.c7.SWEEP_T0_S + 2) & (one.t_s < lab.c7.SWEEP_T0_S + 40)]
    v = np.diff(cruise.x_m) / np.diff(cruise.t_s)
    assert v == pytest.approx(0.01, abs=1e-3)  # 0.01 m/s (§7.6); 0.1 mm rounding of x over 0.15 s


def test_scenes_have_the_printed_boxes_and_gaps():
    for sc, gap in zip(lab.SCENES, (0.0, 0.060, 0.090)):
        objs = lab.get_scene(sc).objects
        assert [round(1e3 * o.height, 1) for o in objs] == [40.9, 49.3, 55.4]
        fp = [o.footprint for o in objs]
        assert all(
            f[1] - f[0] == pytest.approx(0.03) and f[3] - f[2] == pytest.approx(0.095) for f in fp
        )
        assert [fp[i + 1][0] - fp[i][1] for i in range(2)] == pytest.approx([gap, gap], abs=1e-12)
    with pytest.raises(ValueError, match="not a known scene"):
        lab.get_scene("boxes_gap_1mm")


def test_edge_block_fires_only_on_passes_over_the_boxes(runs):
    s = runs.samples
    # the boxes span y ∈ [−0.0475, 0.0475] m; the finger is 16 mm wide (capsules of radius 8 mm)
    reach = 0.0475 + lab.c7.SoftFinger("free").physics.radius_m
    on_box = s.groupby("run")["y_m"].first().abs() < reach
    touched = s.groupby("run")["touch"].any()
    assert (touched == on_box).all()
    free = s[s["run"].isin(on_box.index[~on_box]) & (s.t_s >= lab.c7.SWEEP_T0_S)]
    assert free["error"].abs().max() < 4.0  # free passes stay below T (§7.5.2: max 2.7 kΩ)
    assert s.groupby("run")["contact_truth"].any().equals(on_box)  # the touch sensors agree


def test_setup_carries_the_true_kinematics():
    import json

    k = json.loads((COMMITTED / "setup.json").read_text())["kinematics"]
    ph = lab.c7.SoftFinger("free").physics
    assert k["model"] == "constant_curvature" and k["length_m"] == ph.length_m
    # y = offset + gain·κ  ⇔  κ = (y − y_flat)·curvature_per_unit
    assert k["y_flat"] == ph.sensor_offset_kohm
    assert k["curvature_per_unit"] * ph.sensor_gain_kohm_m == pytest.approx(1.0, rel=1e-12)
    assert k["radius_m"] == ph.radius_m == 0.008  # the 16 mm-wide finger (§7.6)
    assert k["mount"] == {
        "origin_m": [0.0, 0.0, 0.0],
        "pitch_deg": 30.0,
        "heading_deg": 180.0,
        "curl": "down",
    }


def test_the_kinematics_block_places_the_fingertip_within_a_centimetre():
    # the constant-curvature arc of the block (κ from the reading) against the physics finger's
    # tip, free, at 0–50 kPa: the 8-hinge chain differs from the arc by 6–10 mm
    import json
    import math

    from kinesthetic.sim.plants.soft_finger import SoftFinger

    k = json.loads((COMMITTED / "setup.json").read_text())["kinematics"]
    pitch, heading = math.radians(k["mount"]["pitch_deg"]), math.radians(k["mount"]["heading_deg"])
    f = SoftFinger("free", direction=-1, noise_std_kohm=0.0)
    f.set_base(0.0, 0.0, 0.3)
    f.reset()
    s = np.linspace(0.0, k["length_m"], 400)
    for p in (0.0, 20.0, 38.0, 50.0):
        for _ in range(60):
            y = f.step(p)
        phi = -pitch - k["curvature_per_unit"] * (y - k["y_flat"]) * s  # tangent below horizontal
        x, z = np.trapezoid(np.cos(phi), s), np.trapezoid(np.sin(phi), s)
        tip = np.array([math.cos(heading) * x, math.sin(heading) * x, 0.3 + z])
        assert np.linalg.norm(tip - np.array(f.truth["tip_xyz_m"])) < 0.012, p
