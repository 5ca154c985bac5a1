"""virtual_lab ch7_contact (the MuJoCo soft finger): what the committed runs must show (§7.5.3–7.5.4).

Regeneration is tested in tests/test_regeneration.py."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import load_runs, load_setup
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import ch7_contact as lab
from kinesthetic.touch import contact_tasks as ctk

COMMITTED = RAW_DIR / "ch7_contact"


def test_readme_and_size():
    readme = (COMMITTED / "README.md").read_text()
    assert "SIMULATED" in readme and f"master seed {lab.SEED}" in readme and "calibrated" in readme
    assert "SoftFinger" in readme and "MuJoCo" in readme
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 2_000_000


@pytest.fixture(scope="module")
def runs():
    return load_runs(COMMITTED)


def test_free_runs_stay_below_the_published_thresholds(runs):
    tri = runs.run("free_triangle")
    assert not tri.touch.any() and tri.error.abs().max() < 22.0  # T = 22 kΩ (§7.5.3)
    const = runs.run("free_constant")
    assert (
        not const.touch.any() and const[const.t_s >= lab.SWEEP_T0_S].error.abs().max() < 4.0
    )  # T = 4 kΩ


def test_touch_light_and_firm(runs):
    light, firm = runs.run("touch_light"), runs.run("touch_firm")
    t_imp = float(light.t_s[light.contact_truth].iloc[0])
    t_light, t_firm = ctk.detection_times(light)[0], ctk.detection_times(firm)[0]
    # the §7.5.2 triangle meets the box on its first up-ramp (4 s lead-in + 3 s ramp)
    assert lab.LEAD_S < t_imp < lab.LEAD_S + lab.PERIOD_S / 2
    assert t_light == t_firm > t_imp  # same noise until detection; detected after the contact
    k = int(np.flatnonzero(light.touch.to_numpy())[0])
    assert abs(light.error[k]) > lab.T_PERIODIC  # Eq. (7.15) on the latched block
    after = light.t_s >= t_light
    assert light.contact_truth[after].all() and firm.contact_truth[firm.t_s >= t_firm].all()
    assert firm.ref.iloc[-1] == pytest.approx(firm.ref[k], abs=1e-3)  # Eq. (7.17) holds R_ref(k_T)
    assert abs(light.ref.iloc[-1] - light.y[k]) < 1.0  # Eq. (7.16) decays to ΔR_T
    assert 0.0 < firm.p_cmd_kpa.iloc[-10:].mean() < 50.0  # held in contact, not wound up


def test_touch_box_from_the_resting_tip():
    setup = load_setup(COMMITTED)
    g, box = setup.extra["finger_geometry"], setup.scene("touch_box").objects[0]
    assert g["tip_height_m"] == pytest.approx(0.0358, abs=5e-5)  # §5.3.2, from the physics
    assert g["tip_rest_x_m"] - box.footprint[1] == pytest.approx(0.0174, abs=2e-6)  # printed


def test_edges_with_save_freeze_restore_follow_the_contact_changes(runs):
    log = runs.run("drag_gap_90mm_sfr")  # three separate blocks: each found after its contact
    ev, truth = ctk.edge_events(log), ctk.edge_events(log, column="contact_truth")
    assert list(ev.edge) == ["front", "back"] * 3
    for e in ev.itertuples():
        before = truth[(truth.edge == e.edge) & (truth.t_s <= e.t_s)]
        assert 0 < e.position_m - before.position_m.iloc[-1] < 0.02  # < 20 mm behind the truth
    one = runs.run("drag_gap_0mm_sfr")  # touching boxes: one block
    assert list(ctk.edge_events(one).edge) == ["front", "back"]


def test_saturation_antiwindup_holds_the_limit_in_contact(runs):
    log = runs.run("drag_gap_90mm")
    assert (log.p_cmd_kpa[log.touch] == 50.0).mean() > 0.5  # integration stops at the limit
    assert len(ctk.edge_events(log)) < 6  # the recovery from 50 kPa bridges a 90 mm gap
    assert len(ctk.edge_events(runs.run("drag_gap_60mm"))) == 2  # 60 mm: the three boxes merge


def test_error_grows_with_box_height(runs):
    log = runs.run("drag_gap_90mm_sfr")
    ev = ctk.edge_events(log)
    fronts, backs = ev[ev.edge == "front"].t_s.to_numpy(), ev[ev.edge == "back"].t_s.to_numpy()
    level = [log.error[(log.t_s >= a) & (log.t_s < b)].mean() for a, b in zip(fronts, backs)]
    assert level[0] < level[1] < level[2]  # 40.9 < 49.3 < 55.4 mm: taller box, larger error


def test_drag_height_rule():
    z = lab.drag_base_z()
    reach = lab.lowest_point_at_edge_level()
    assert z - reach == pytest.approx(0.0409 - lab.DRAG_DEPTH_M, abs=1e-4)


def test_scene_geometry():
    s = lab.get_scene("boxes_gap_60mm")
    e = ctk.true_edges(s)
    assert np.allclose(e.height_m, [0.0409, 0.0493, 0.0554])
    assert np.allclose(e.front_m.to_numpy()[1:] - e.back_m.to_numpy()[:-1], 0.060)
    assert len(ctk.true_edges(lab.get_scene("boxes_gap_0mm"), merge_touching=True)) == 1
    with pytest.raises(KeyError, match="boxes_gap_1mm"):
        lab.get_scene("boxes_gap_1mm")


def test_drag_controller_bad_input():
    with pytest.raises(ValueError, match="antiwindup='hold'"):
        lab.drag_controller("hold")
