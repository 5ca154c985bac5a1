"""Notebook 07 run by papermill on the six Ch. 6 contact runs (with the dataset's setup.json: reproduction
mode) and the Ch. 7 contact dataset, copied into tmp_path."""

from __future__ import annotations

import shutil

import nbformat
import pandas as pd
import pytest
from PIL import Image

from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import report
from kinesthetic.paths import RAW_DIR, ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "07_contact_tasks.ipynb"
CONTACT_RUNS = ["firm_touch", "drag_23mm", "drag_24mm", "drag_25mm", "tap_2s", "tap_4s"]


def test_nb07_on_the_contact_runs(tmp_path):
    raw = tmp_path / "ch6_contact"
    raw.mkdir()
    for name in ("runs.csv", "runs_meta.csv"):
        df = pd.read_csv(RAW_DIR / "ch6_multilink" / name, dtype=str, keep_default_na=False)
        df[df["run"].isin(CONTACT_RUNS)].to_csv(raw / name, index=False)
    shutil.copy(RAW_DIR / "ch6_multilink" / "setup.json", raw / "setup.json")
    raw7 = tmp_path / "ch7_contact"
    shutil.copytree(RAW_DIR / "ch7_contact", raw7)
    params = {
        "raw_dir": str(raw),
        "ch7_raw_dir": str(raw7),
        "processed_dir": str(tmp_path / "processed"),
        "figures_dir": str(tmp_path / "figures"),
    }
    res = execute(NB, tmp_path, **params)
    assert res["mode"] == "reproduction"
    ft = res["firm_touch"]
    assert ft["impeded_s"] == pytest.approx(0.7, abs=0.15)  # Fig. 6.11b: impeded at t ≈ 0.7 s
    assert ft["impeded_s"] < ft["detection_times_s"][0] < 1.8
    assert ft["contact_held_fraction_after_s"]["fraction"] == 1.0
    for run in ("drag_23mm", "drag_24mm", "drag_25mm"):
        d = res["drag"][run]
        assert len(d["detection_times_s"]) == 3 and len(d["release_times_s"]) == 3  # three boxes
        errs = {(e["object"], e["edge"]): e["error_mm"] for e in d["edges"]}
        assert errs[("box1", "front")] == pytest.approx(0.0, abs=1e-6)  # calibration object
        assert all(abs(v) < 25.0 for v in errs.values())
        assert all(v > 0 for v in d["lag_behind_contact_mm"])
    assert res["tap_detection_ratio_4s_2s"] == pytest.approx(
        0.5, abs=0.1
    )  # §6.5: half the detections
    assert res["tap"]["tap_2s"]["far_edge_true_m"] == pytest.approx(0.05)
    t7 = res[
        "ch7_touch"
    ]  # the MuJoCo soft finger: predictions, not calibrated to the printed times
    assert t7["max_free_error_kohm"] < t7["threshold_kohm"] == 22.0
    light, firm = t7["touch_light"], t7["touch_firm"]
    assert light["impeded_s"] < light["detection_times_s"][0] == firm["detection_times_s"][0]
    assert light["error_at_detection"] < -22.0  # detected on the down-ramp, held curled on the box
    assert light["contact_kept"] and firm["contact_kept"]
    d7 = res["ch7_drag"]
    assert d7["max_free_error_kohm"] < d7["threshold_kohm"] == 4.0
    assert [d7[f"drag_gap_{g}mm_sfr"]["fronts_found"] for g in (0, 60, 90)] == [1, 2, 3]
    assert all(abs(e["error_mm"]) < 30.0 for e in d7["drag_gap_90mm_sfr"]["edges"])
    assert d7["drag_gap_60mm"]["fronts_found"] == 1  # saturation anti-windup: the gaps are bridged
    assert d7["height_error_correlation"]["drag_gap_90mm_sfr"] > 0.9  # taller box, larger error
    figures = sorted((tmp_path / "figures").glob("07_*.png"))
    assert len(figures) == 6
    # smoke mode (make test): draft figures, saved at 40 dpi and not embedded in the notebook
    for f in figures:
        with Image.open(f) as im:
            assert im.info["dpi"][0] == pytest.approx(40, abs=0.5), f.name
    outputs = [
        o for c in nbformat.read(tmp_path / "out.ipynb", 4).cells for o in c.get("outputs", [])
    ]
    assert not any("image/png" in o.get("data", {}) for o in outputs)
    assert sum("<Figure size" in o.get("data", {}).get("text/plain", "") for o in outputs) >= 6
    tables = {t["table"]: t["checks"] for t in ledger.tables_of(tmp_path / "out.ipynb")}
    ch6 = {r["key"]: r for r in tables["Ch. 6"]}
    # the debounce read back by replaying the drags' error is §6.5's four samples, and only four
    assert ch6["ch6.debounce_samples"]["reproduced"] == 4
    assert ch6["ch6.debounce_samples"]["status"] == report.STATUS_OK
    # the last command saved before a box has |e| below the save level; the error rises by tenths of a mm
    # per sample at a front edge, so the largest such |e| lies below 0.25 by more than the printed precision
    aw = ch6["ch6.antiwindup_save_below"]
    assert 0.0 < aw["reproduced"] < 0.245 and aw["status"] == report.STATUS_DIFFERS
    # first contact at 0.8 s: two samples of h = 0.05 s after the printed 0.7 s, beyond one sample period
    assert ch6["ch6.firm_impeded_s"]["status"] == report.STATUS_DIFFERS
    assert ch6["ch6.firm_contact_held"]["status"] == report.STATUS_OK
    # tapping: the 4 s run detects later (its slower first flexion), over the same distance: the claims differ
    assert ch6["ch6.tap_slow_detects_quicker"]["status"] == report.STATUS_DIFFERS
    assert ch6["ch6.tap_slow_shorter_distance"]["status"] == report.STATUS_DIFFERS
    # both runs detect from the stop of the approach (base x = −0.04 m) to just past the far edge (x = 0.05 m)
    assert all(0.09 < res["tap"][n]["detected_distance_m"] < 0.1 for n in ("tap_2s", "tap_4s"))
    found7 = [r for r in tables["Ch. 7"] if r["key"] == "ch7.edge_boxes_found"]
    assert [r["reproduced"] for r in found7] == [2, 1]  # saturation: 90 mm partly, 60 mm bridged
    assert all(
        r["status"] == report.STATUS_DIFFERS and r["evidence"] == "physics" for r in tables["Ch. 7"]
    )
