"""notebooks/05_root_locus_tuning.ipynb run by papermill on its own plants and an identified model."""

from __future__ import annotations

import json
import shutil
import subprocess

import control as ct
import numpy as np
import papermill as pm
import pytest

from kinesthetic.paths import ROOT

NOTEBOOK = ROOT / "notebooks" / "05_root_locus_tuning.ipynb"
# a second-order plant it has never seen (real poles 0.4, 0.2), given as an identified ARX model
A_ID, B_ID, DT_ID = [1.0, -0.6, 0.08], [10.0, 0.5], 0.15
# notebook 04's unrounded reduction of the Ch. 6 model (DC gain 28): pole 0.9994 instead of 0.99973
RED_NUM, RED_DEN = [1.9502, -1.9502 * 0.99365], list(np.poly([0.9994, 0.26335]))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nb05")
    processed = tmp / "processed"
    processed.mkdir()
    (processed / "04_arx_identification.json").write_text(json.dumps(
        {"models": {"finger-A": {"A": A_ID, "B": B_ID, "dt_s": DT_ID, "selected_order": 2, "order_sweep": []}},
         "paper_reduction": {"num": RED_NUM, "den": RED_DEN, "dt_s": 0.05}}))
    pm.execute_notebook(
        NOTEBOOK, tmp / "out.ipynb", kernel_name="python3", cwd=str(tmp), progress_bar=False,
        parameters={"raw_dir": str(tmp / "raw"), "processed_dir": str(processed), "figures_dir": str(tmp / "figures"),
                    "plants": {"ch7": {"num": [26.85, -0.2633], "den": [1.0, -0.4305, 0.04118], "dt": 0.15}},
                    "spec": {"zeta_min": 0.707, "settling_s": 1.5}})
    return tmp, json.loads((processed / "05_root_locus_tuning.json").read_text())


def test_published_facts(run):
    _, res = run
    p6, p7 = res["published"]["ch6"], res["published"]["ch7"]
    assert p6["gain"] == 3.8 and p6["zeros"] == [0.7] and not p6["stable"]
    assert p6["max_abs_pole"] == pytest.approx(2.80, abs=0.01)
    assert p7["max_abs_pole"] == pytest.approx(5.47, abs=0.01) and not p7["stable"]
    kh = p7["gain_times_h"]
    assert kh["gain"] == pytest.approx(0.0375) and kh["stable"]
    assert sorted(np.hypot(*np.array(kh["poles"]).T)) == pytest.approx(
        sorted([0.819, 0.419, abs(0.093 + 0.321j), abs(0.093 + 0.321j)]), abs=2e-3)
    assert min(kh["zeta"]) == pytest.approx(0.648, abs=0.005)


def test_tuned_designs_recomputed_from_json_meet_spec(run):
    tmp, res = run
    assert set(res["tuned"]) == {"ch7", "id_finger-A", "ch6_reduction_04"}
    plants = {"ch7": ct.tf([26.85, -0.2633], [1.0, -0.4305, 0.04118], 0.15),
              "id_finger-A": ct.tf(B_ID, A_ID, DT_ID), "ch6_reduction_04": ct.tf(RED_NUM, RED_DEN, 0.05)}
    for name, t in res["tuned"].items():
        assert {"structure", "gain", "zeros", "poles", "zeta_min", "settling_s", "overshoot_pct", "ramp_error",
                "stable", "meets_spec", "c_source"} <= set(t)
        assert t["meets_spec"] and t["stable"], (name, t["message"])
        G = plants[name]
        cl = ct.feedback(ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], G.dt) * G, 1)
        assert np.abs(ct.poles(cl)).max() < 1
        _, zeta, p = ct.damp(cl, doprint=False)
        osc = (np.abs(p.imag) > 1e-9) | (p.real < 0)
        assert np.all(zeta[osc] >= 0.707 - 1e-9)
        assert ct.step_info(cl, timepts=np.arange(0, 60, G.dt))["SettlingTime"] < 1.5
        assert abs(t["ramp_error"]) < 1e-3
        assert (tmp / "processed" / t["c_source"]).is_file()


@pytest.mark.skipif(shutil.which("cc") is None, reason="no system C compiler `cc`")
def test_exported_c_compiles(run):
    tmp, res = run
    for t in res["tuned"].values():
        src = tmp / "processed" / t["c_source"]
        subprocess.run([shutil.which("cc"), "-std=c99", "-Wall", "-Werror", "-c", str(src), "-o",
                        str(src.with_suffix(".o"))], check=True, capture_output=True)


def test_figures_written(run):
    tmp, _ = run
    names = {p.name for p in (tmp / "figures").iterdir()}
    assert {"05_ch6_root_locus_published.png", "05_ch7_root_locus_published.png", "05_root_locus_tuned.png",
            "05_fig6_7_tracking_ch7.png", "05_fig6_7_tracking_id_finger-A.png"} <= names
