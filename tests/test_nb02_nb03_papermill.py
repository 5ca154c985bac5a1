"""Notebooks 02 and 03 run by papermill on small datasets in a temporary folder."""

from __future__ import annotations

import json

import pandas as pd
import papermill as pm
import pytest

from kinesthetic.paths import RAW_DIR, ROOT

NB = ROOT / "notebooks"


def _run(name, tmp_path, raw):
    out_nb = tmp_path / f"{name}.ipynb"
    params = {"raw_dir": str(raw), "processed_dir": str(tmp_path / "processed"), "figures_dir": str(tmp_path / "figures")}
    pm.execute_notebook(str(NB / f"{name}.ipynb"), str(out_nb), parameters=params, kernel_name="python3",
                        cwd=str(tmp_path), progress_bar=False)
    return json.loads((tmp_path / "processed" / f"{name}.json").read_text())


def test_nb02_on_a_small_characterization(tmp_path):
    raw = tmp_path / "ch4_small"
    raw.mkdir()
    df = pd.read_csv(RAW_DIR / "ch4_harvard_ssa" / "characterization.csv", dtype=str, keep_default_na=False)
    small = df[df["pressure_kpa"].astype(float).isin([0.0, 80.0, 165.0])]
    small.to_csv(raw / "characterization.csv", index=False)
    (raw / "setup.json").write_bytes((RAW_DIR / "ch4_harvard_ssa" / "setup.json").read_bytes())  # a Ch. 4 reproduction
    res = _run("02_firm_touch_force_control", tmp_path, raw)
    assert res["threshold_kohm"] == 5.0
    assert 3.0 < res["max_free_error_kohm"] < 5.0  # below T (Fig. 4.8)
    assert res["contact_start_s"] == pytest.approx(2.0, abs=1e-3)
    assert res["switch_time_s"] == pytest.approx(3.95, abs=0.3)
    assert len(list((tmp_path / "figures").glob("02_*.png"))) == 4


def test_nb03_on_a_subset_of_the_runs(tmp_path):
    raw = tmp_path / "ch5_small"
    raw.mkdir()
    keep = ["tracking_down", "tracking_side", "tracking_up", "saturation", "saturation_no_antiwindup",
            "free_sinusoid_0", "free_sinusoid_1", "free_triangle_0", "touch_light", "touch_firm"]
    for name in ("runs.csv", "runs_meta.csv"):
        df = pd.read_csv(RAW_DIR / "ch5_closed_loop" / name, dtype=str, keep_default_na=False)
        df[df["run"].isin(keep)].to_csv(raw / name, index=False)
    res = _run("03_touch_detection_curvature_only", tmp_path, raw)
    assert res["threshold_kohm"] == 33.0
    assert res["false_detections_free"] == 0
    assert res["impeded_s"] < res["detected_s"]
    assert 0.2 - 1e-9 <= res["detection_delay_s"] <= 0.4 + 1e-9  # one or two samples of h = 0.2 s
    assert res["firm_touch_settle_s"] < res["light_touch_settle_s"]
    assert res["free_error_by_kc_unit_kohm"]["kpa"] > 33.0 > res["free_error_by_kc_unit_kohm"]["psi"]
    assert len(list((tmp_path / "figures").glob("03_*.png"))) == 5
