"""Notebooks 01 → 04 → 05 by papermill on a falling generated finger and on its rising mirror image
(issue 21): the same (n, m, nk), the contact sign in every results JSON, mirror-signed stable
controllers exported as C (and only the finger's: no published design in your folder)."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pandas as pd
import papermill as pm
import pytest

from generated_finger import GeneratedFinger, write_dataset
from kinesthetic.controllers import DiscreteController
from kinesthetic.paths import ROOT
from test_codegen import CC, build, run_c, run_py

NB = {
    k: ROOT / "notebooks" / f"{k}.ipynb"
    for k in ("01_static_fits_lyapunov", "04_arx_identification", "05_root_locus_tuning")
}
NK = 3
FAST = {  # a smaller grid and fewer draws than the defaults: the test's time, not its answers
    "04_arx_identification": {"max_order": 4, "max_delay_s": 0.6},
    "05_root_locus_tuning": {"robust_draws": 100},
}


def run_chain(tmp, sign: int, notebooks) -> dict:
    raw, processed, figures = tmp / "raw", tmp / "processed", tmp / "figures"
    write_dataset(raw, GeneratedFinger(sign=sign, nk=NK), characterization=True, drag=False)
    ident = raw / "identification.csv"
    df = pd.read_csv(ident)
    df["experiment"] = "prbs"  # the generator names its two roles differently
    df.to_csv(ident, index=False)
    out = {}
    for stem in notebooks:
        pm.execute_notebook(
            NB[stem],
            tmp / f"{stem}.ipynb",
            kernel_name="python3",
            cwd=str(tmp),
            progress_bar=False,
            parameters={
                "raw_dir": str(raw),
                "processed_dir": str(processed),
                "figures_dir": str(figures),
                **FAST.get(stem, {}),
            },
        )
        out[stem[:2]] = json.loads((processed / f"{stem}.json").read_text())
    return {"res": out, "processed": processed, "figures": figures}


@pytest.fixture(scope="module")
def falling(tmp_path_factory):
    return run_chain(tmp_path_factory.mktemp("falling"), -1, NB)


@pytest.fixture(scope="module")
def rising(tmp_path_factory):  # the dissertation's direction: 01 is covered by its own tests
    return run_chain(
        tmp_path_factory.mktemp("rising"), 1, ["04_arx_identification", "05_root_locus_tuning"]
    )


def test_both_fingers_identify_the_true_structure(falling, rising):
    for chain in (falling, rising):
        (m,) = chain["res"]["04"]["models"].values()
        assert (m["selected_order"], m["m"], m["nk"]) == (3, 3, NK)
        assert m["offsets"]["method"] == "intercept" and m["intercept"]["estimated"]
        assert m["verdict"] == "ok"


def test_contact_sign_in_every_results_file(falling, rising):
    assert [falling["res"][k]["contact_sign"]["sign"] for k in ("01", "04", "05")] == [-1, -1, -1]
    assert [rising["res"][k]["contact_sign"]["sign"] for k in ("04", "05")] == [1, 1]


def test_mirror_signed_stable_controllers_exported(falling, rising):
    (down,) = falling["res"]["05"]["tuned"].values()
    (up,) = rising["res"]["05"]["tuned"].values()
    assert down["gain"] < 0 < up["gain"]
    assert down["gain"] == pytest.approx(-up["gain"], rel=1e-3)
    assert down["zeros"] == pytest.approx(up["zeros"], abs=1e-3)
    for t, chain in ((down, falling), (up, rising)):
        (m,) = chain["res"]["04"]["models"].values()
        n = max(len(m["A"]) - 1, len(m["B"]))
        G = ct.tf(
            np.r_[m["B"], np.zeros(n - len(m["B"]))],
            np.r_[m["A"], np.zeros(n + 1 - len(m["A"]))],
            m["dt_s"],
        )
        cl = ct.feedback(ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], m["dt_s"]) * G, 1)
        assert np.abs(ct.poles(cl)).max() < 1  # stable on the full identified G
        header = (chain["processed"] / t["c_header"]).read_text()
        sign = chain["res"]["04"]["contact_sign"]["sign"]
        assert f"_CONTACT_SIGN ({sign:+d})" in header


def test_your_folder_holds_your_finger_only(falling):
    res = falling["res"]["05"]
    assert res["published_tuned"] == [] and list(res["tuned"]) == ["id_prbs"]
    assert sorted(p.name for p in falling["processed"].glob("*.c")) == ["dc_id_prbs.c"]


def test_summaries_name_their_figures(falling):
    for key in ("01", "04", "05"):
        rows = falling["res"][key]["summary"]
        assert rows and all(set(r) == {"label", "value", "figure"} for r in rows)
        assert all((falling["figures"] / r["figure"]).is_file() for r in rows), key
    labels = {r["label"]: r["value"] for r in falling["res"]["04"]["summary"]}
    assert labels["model (prbs)"].startswith(f"ARX(3,3,{NK})")
    assert labels["contact sign"].startswith("-1 (falling")


@pytest.mark.skipif(CC is None, reason="no system C compiler `cc`")
def test_exported_falling_controller_compiles_and_matches_python(falling, tmp_path):
    (t,) = falling["res"]["05"]["tuned"].values()
    lo, hi = t["pressure_limits"]
    ctrl = DiscreteController.double_integrator(t["gain"], t["zeros"], 0.1, u_min=lo, u_max=hi)
    errors = np.random.default_rng(3).normal(0.0, 2.0, 60)
    exe = build(ctrl, "dc_falling_nb", tmp_path, u0=10.0)
    diff = np.abs(run_c(exe, errors) - run_py(ctrl, errors, 10.0)).max()
    assert diff <= 1e-4 * (hi - lo)  # float32 rounding of the command range


def test_falling_static_relation_fitted_in_its_direction(falling):
    res = falling["res"]["01"]
    free = "curvature/free"
    assert res["sensor_sign"]["gen"][free] == -1
    assert res["monotonic_range_kpa"]["gen"][free] == pytest.approx([0.0, 48.0])
    b = res["derivative_bounds"]["gen"][free]
    assert b["max"] < 0 and b["min"] == pytest.approx(-abs(GeneratedFinger().dcgain) - 0.2, abs=0.1)
    assert res["lyapunov"]["gen"][free]["decreasing"]
    assert res["sampled_i_gain"]["gen"][free]["K_max"] > 0
