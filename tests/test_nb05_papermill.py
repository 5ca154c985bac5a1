"""notebooks/05_root_locus_tuning.ipynb run by papermill on its own plants and an identified model."""

from __future__ import annotations

import json
import shutil
import subprocess

import control as ct
import numpy as np
import papermill as pm
import pytest

from kinesthetic import paper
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
         "paper_reduction": {"num": RED_NUM, "den": RED_DEN, "dt_s": 0.05, "removed": []}}))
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


def test_ch6_reduction_checked_on_published_sixth_order_model(run):
    """Tuned on notebook 04's G'(z), checked on Eq. (6.11): stable there, figures recomputed here."""
    _, res = run
    t = res["tuned"]["ch6_reduction_04"]
    assert t["tuned_on"] == "reduced" and t["plant"]["num"] == pytest.approx(RED_NUM)
    a, b = paper.value("ch6.A"), paper.value("ch6.B")
    G6 = ct.tf(b, a, 0.05)  # both of length 7/6: B(z^-1)/A(z^-1) = (b1 z^5 + ... + b6)/(z^6 + ...)
    cl = ct.feedback(ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], 0.05) * G6, 1)
    p = np.sort_complex(ct.poles(cl))
    chk = t["check_full_model"]
    assert np.abs(p).max() < 1 and chk["stable"] and t["meets_spec"]
    assert np.abs(p).max() == pytest.approx(chk["max_abs_pole"], abs=1e-9)
    np.testing.assert_allclose(np.sort_complex([complex(*q) for q in chk["poles"]]), p, atol=1e-7)
    info = ct.step_info(cl, timepts=np.arange(0, 60, 0.05))
    assert chk["settling_s"] == pytest.approx(info["SettlingTime"], abs=0.05)
    assert chk["overshoot_pct"] == pytest.approx(info["Overshoot"], abs=0.1)


def test_design_unstable_on_full_model_is_flagged_and_not_exported(tmp_path):
    """A reduced entry whose full model has 5 more samples of delay: the design tuned on G' meets the
    spec there, is unstable on G, and must come out as meets_spec False with no C file; the closing
    table then fails the notebook (after the results file is written)."""
    processed = tmp_path / "processed"
    processed.mkdir()
    models = {"finger-A": {"A": A_ID, "B": B_ID, "dt_s": DT_ID, "selected_order": 2, "order_sweep": []},
              "delayed": {"A": A_ID, "B": [0.0] * 5 + B_ID, "dt_s": DT_ID, "selected_order": 7, "order_sweep": [],
                          "reduced": {"num": B_ID, "den": A_ID, "dcgain": sum(B_ID) / sum(A_ID), "removed": []}}}
    (processed / "04_arx_identification.json").write_text(json.dumps({"models": models}))
    with pytest.raises(pm.PapermillExecutionError, match="all_reproduced"):
        pm.execute_notebook(NOTEBOOK, tmp_path / "out.ipynb", kernel_name="python3", cwd=str(tmp_path), progress_bar=False,
                            parameters={"raw_dir": str(tmp_path / "raw"), "processed_dir": str(processed),
                                        "figures_dir": str(tmp_path / "figures"), "plants": {}})
    res = json.loads((processed / "05_root_locus_tuning.json").read_text())
    t = res["tuned"]["id_delayed"]
    G_red = ct.tf(B_ID, A_ID, DT_ID)
    G_full = ct.tf(B_ID, np.polymul(A_ID, [1, 0, 0, 0, 0, 0]), DT_ID)
    dc = ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], DT_ID)
    assert np.abs(ct.poles(ct.feedback(dc * G_red, 1))).max() < 1  # fine on the model it was tuned on
    assert np.abs(ct.poles(ct.feedback(dc * G_full, 1))).max() > 1  # unstable on the full model
    assert t["tuned_on"] == "reduced" and not t["check_full_model"]["stable"]
    assert t["meets_spec"] is False and "unstable on the full model" in t["violations"]
    assert t["c_source"] is None and not (processed / "dc_id_delayed.c").exists()
    assert res["tuned"]["id_finger-A"]["meets_spec"] and res["tuned"]["id_finger-A"]["c_source"]


def test_figures_written(run):
    tmp, _ = run
    names = {p.name for p in (tmp / "figures").iterdir()}
    assert {"05_ch6_root_locus_published.png", "05_ch7_root_locus_published.png", "05_root_locus_tuned.png",
            "05_fig6_7_tracking_ch7.png", "05_fig6_7_tracking_id_finger-A.png", "05_reduced_vs_full_step.png"} <= names
