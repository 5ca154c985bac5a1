"""virtual_lab ch7_contact: byte-identical regeneration and what the runs must show (§7.5.3–7.5.4)."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import load_runs
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import ch7_contact as lab
from kinesthetic.touch import contact_tasks as ctk

COMMITTED = RAW_DIR / "ch7_contact"


def test_readme_and_size():
    readme = (COMMITTED / "README.md").read_text()
    assert "SIMULATED" in readme and f"master seed {lab.SEED}" in readme and "calibrated" in readme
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
    light, firm, rigid = (
        runs.run("touch_light"),
        runs.run("touch_firm"),
        runs.run("touch_firm_rigid"),
    )
    t_imp = float(light.t_s[light.contact_truth].iloc[0])
    t_light, t_firm = ctk.detection_times(light)[0], ctk.detection_times(firm)[0]
    assert t_imp == pytest.approx(3.5, abs=0.15)  # calibrated (TOUCH_LOW)
    assert (
        t_light == t_firm == pytest.approx(4.65, abs=0.15)
    )  # calibrated (κ); same noise until detection
    assert ctk.detection_times(rigid)[0] < t_firm - 0.3  # a rigid cap is felt sooner
    assert (
        light.contact_truth.iloc[-10:].all() and firm.contact_truth.iloc[-10:].all()
    )  # contact maintained
    assert (
        firm.p_cmd_kpa.iloc[-10:].mean() > light.p_cmd_kpa.iloc[-10:].mean() + 2.0
    )  # firm presses harder
    assert firm.ref.iloc[-1] > light.ref.iloc[-1]
    assert rigid.p_cmd_kpa.iloc[-1] == 50.0  # rigid cap: the pressure winds up to the limit


def test_edges_with_save_freeze_restore_follow_the_contact_changes(runs):
    for gap in (0, 60, 90):
        log = runs.run(f"drag_gap_{gap}mm_sfr")
        edges = ctk.true_edges(lab.get_scene(f"boxes_gap_{gap}mm"), merge_touching=True)
        ev, truth = ctk.edge_events(log), ctk.edge_events(log, column="contact_truth")
        assert len(ev) == len(truth) == 2 * len(edges)  # one front and one back edge per block
        lag = ev.position_m.to_numpy() - truth.position_m.to_numpy()
        assert np.all(
            (lag > 0) & (lag < 0.006)
        )  # within the debounce + a sample: < 6 mm at 0.01 m/s


def test_saturation_antiwindup_holds_the_limit_in_contact(runs):
    log = runs.run("drag_gap_90mm")
    assert (log.p_cmd_kpa[log.contact_truth] == 50.0).mean() > 0.8  # integration stops at the limit
    assert len(ctk.edge_events(log)) == 6
    merged = runs.run(
        "drag_gap_60mm"
    )  # the slow recovery after leaving a box bridges the 60 mm gaps
    assert len(ctk.edge_events(merged)) < 6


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
