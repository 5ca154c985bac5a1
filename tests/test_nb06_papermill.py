"""Notebook 06 run by papermill on a small copy of its two datasets in a temporary folder."""

from __future__ import annotations

import json

import pandas as pd
import papermill as pm
import pytest

from kinesthetic.paths import RAW_DIR, ROOT

NB = ROOT / "notebooks" / "06_error_distributions_thresholds.ipynb"


def _copy(src, dst, names, keep):
    dst.mkdir()
    for name in names:
        df = pd.read_csv(src / name, dtype=str, keep_default_na=False)
        df[df["run"].isin(keep)].to_csv(dst / name, index=False)


def test_nb06_on_small_datasets(tmp_path):
    meta6 = pd.read_csv(RAW_DIR / "ch6_multilink" / "runs_meta.csv")
    _copy(RAW_DIR / "ch6_multilink", tmp_path / "ch6", ["runs.csv", "runs_meta.csv"],
          set(meta6.loc[meta6["task"] == "free_motion", "run"]))
    meta7 = pd.read_csv(RAW_DIR / "ch7_free_motion" / "error_runs_meta.csv")
    keep = set()
    for (role, kind), g in meta7.groupby(["role", "reference_kind"]):
        keep |= set(g["run"].astype(str).iloc[: 16 if role == "free" else 8])
    _copy(RAW_DIR / "ch7_free_motion", tmp_path / "ch7", ["error_runs.csv", "error_runs_meta.csv"], keep)
    for name in ("runs.csv", "runs_meta.csv"):
        (tmp_path / "ch7" / name).write_bytes((RAW_DIR / "ch7_free_motion" / name).read_bytes())
    _copy(RAW_DIR / "ch6_free_errors", tmp_path / "ch6_errors", ["error_runs.csv", "error_runs_meta.csv"],
          {str(i) for i in range(20)})  # one repeat of the 20 suite runs: 6 constant, 14 triangle
    params = {"raw_dir": str(tmp_path / "ch7"), "raw_dir_ch6": str(tmp_path / "ch6"),
              "raw_dir_ch6_errors": str(tmp_path / "ch6_errors"),
              "processed_dir": str(tmp_path / "processed"), "figures_dir": str(tmp_path / "figures"), "smoke": False}
    pm.execute_notebook(str(NB), str(tmp_path / "out.ipynb"), parameters=params, kernel_name="python3",
                        cwd=str(tmp_path), progress_bar=False)
    res = json.loads((tmp_path / "processed" / "06_error_distributions_thresholds.json").read_text())
    assert res["max_free_error"]["ch6"]["triangle"] == pytest.approx(2.5, abs=0.2)  # §6.4.2 |e_max| = 2.5
    assert res["max_free_error"]["ch7"]["constant"] == pytest.approx(2.7, abs=0.3)  # §7.5.2
    assert res["max_free_error"]["ch7"]["triangle"] == pytest.approx(20.4, abs=0.5)
    assert res["threshold"] == {"ch6": {"constant": 1.0, "triangle": 3.0}, "ch7": {"constant": 4.0, "triangle": 22.0}}
    fa = res["false_alarm_rate"]["ch7"]["triangle"]
    assert fa["per_run"]["n"] == 16 and fa["per_run"]["k"] == 0
    assert fa["per_run"]["high"] == pytest.approx(1 - 0.025 ** (1 / 16), rel=1e-6)  # Clopper–Pearson, 0 of 16
    assert res["false_alarm_rate"]["ch6"]["constant"]["per_run"]["n"] == 6
    assert res["false_alarm_rate"]["ch6"]["triangle"]["per_run"] == pytest.approx(
        {"k": 0, "n": 14, "rate": 0.0, "low": 0.0, "high": 1 - 0.025 ** (1 / 14)})
    det = res["detectors"]["triangle"]
    assert det["model"]["threshold"] < det["fixed"]["threshold"] / 4  # the corner errors are predicted
    assert det["fixed"]["contacts"] == 8 and det["model"]["median_delay_s"] < det["fixed"]["median_delay_s"]
    assert res["ch7_reference"]["error_to_span"] == pytest.approx(0.1, abs=0.01)
    assert len(list((tmp_path / "figures").glob("06_*.png"))) == 5
