"""The chain a researcher runs on their own finger, on the repository's MuJoCo dataset:
notebook 04 on data/raw/ch6_multilink, then notebook 05 on the same processed_dir.

Notebook 04 reduces each identified ARX model (§6.3, DC gain kept); notebook 05 tunes on the
reduced G'(z) and checks the design on the full identified G(z) (§6.4.1). Everything below is
recomputed with python-control from the two JSON files, not taken from the notebooks' own checks.
"""

from __future__ import annotations

import json

import control as ct
import numpy as np
import papermill as pm
import pytest

from kinesthetic.paths import ROOT

RAW = ROOT / "data" / "raw" / "ch6_multilink"
EXPERIMENTS = {"multilink_horizontal_down", "multilink_vertical_down"}
ZETA_MIN, SETTLING_S = 0.707, 1.5


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    # the executed notebooks are written once at the end, not at each cell's start and end
    tmp = tmp_path_factory.mktemp("chain_ch6")
    processed, figures = tmp / "p", tmp / "f"
    pm.execute_notebook(
        ROOT / "notebooks" / "04_arx_identification.ipynb",
        tmp / "nb04.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        request_save_on_cell_execute=False,
        parameters={
            "raw_dir": str(RAW),
            "processed_dir": str(processed),
            "figures_dir": str(figures),
            "paper_model": "none",
            "selection": "rule",
            "offsets": "none",
        },
    )  # §6.3 as published: no offset removed, the 1 % rule's order, then reduced
    pm.execute_notebook(
        ROOT / "notebooks" / "05_root_locus_tuning.ipynb",
        tmp / "nb05.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        request_save_on_cell_execute=False,
        parameters={
            "raw_dir": str(RAW),
            "processed_dir": str(processed),
            "figures_dir": str(figures),
            "spec": {"zeta_min": ZETA_MIN, "settling_s": SETTLING_S},
            "published": [],
        },
    )
    ident = json.loads((processed / "04_arx_identification.json").read_text())
    tuned = json.loads((processed / "05_root_locus_tuning.json").read_text())
    return processed, ident, tuned


def closed_loop(plant, t):
    """Unity feedback of Kc·∏(z − zc)/(z − 1)² (from the JSON entry t) around plant."""
    return ct.feedback(
        ct.tf(t["gain"] * np.poly(t["zeros"]), [1.0, -2.0, 1.0], plant.dt) * plant, 1
    )


def full_model(m):
    """G(z) = B(z⁻¹)/A(z⁻¹) of notebook 04's ARX entry, in positive powers of z."""
    a, b = np.asarray(m["A"]), np.asarray(m["B"])
    n = max(len(a) - 1, len(b))
    return ct.tf(np.r_[b, np.zeros(n - len(b))], np.r_[a, np.zeros(n + 1 - len(a))], m["dt_s"])


def test_both_experiments_identified_and_reduced(chain):
    _, ident, _ = chain
    assert set(ident["models"]) == EXPERIMENTS
    for name, m in ident["models"].items():
        assert m["fit_percent_validation"] > 90, name
        assert m["selected_order"] > 2 and "reduced" in m, name
        G, red = full_model(m), m["reduced"]
        Gr = ct.tf(red["num"], red["den"], m["dt_s"])
        assert ct.dcgain(Gr) == pytest.approx(ct.dcgain(G), rel=1e-6), name  # G'(1) = G(1)


def test_design_meets_spec_on_reduced_model_and_is_stable_on_full_model(chain):
    processed, ident, res = chain
    for exp, m in ident["models"].items():
        t = res["tuned"][f"id_{exp}"]
        assert t["tuned_on"] == "reduced" and t["meets_spec"], (exp, t["message"])
        red = m["reduced"]
        Gr = ct.tf(red["num"], red["den"], m["dt_s"])
        cl = closed_loop(Gr, t)
        assert np.abs(ct.poles(cl)).max() < 1.0, exp  # stable before step_info is trusted
        _, zeta, p = ct.damp(cl, doprint=False)
        osc = (np.abs(p.imag) > 1e-9) | (p.real < 0)
        assert np.all(zeta[osc] >= ZETA_MIN - 1e-9), (exp, zeta)
        assert ct.step_info(cl, timepts=np.arange(0, 60, Gr.dt))["SettlingTime"] < SETTLING_S, exp
        p_full = ct.poles(closed_loop(full_model(m), t))
        assert np.abs(p_full).max() < 1.0, exp
        chk = t["check_full_model"]
        assert chk["stable"] and chk["max_abs_pole"] == pytest.approx(
            np.abs(p_full).max(), abs=1e-9
        ), exp
        assert (processed / t["c_source"]).is_file() and (processed / t["c_header"]).is_file(), exp
        assert f"{float(np.float32(t['gain'])):.9e}f" in (processed / t["c_source"]).read_text(), (
            exp
        )  # b1 = Kc of Dc(z) in the C file
        assert t["pressure_limits"] == [0.0, 2.0] and "setup.json" in t["limits_source"], (
            exp
        )  # the dataset's actuator


def test_exported_design_meets_spec_on_full_model_dominant_poles(chain):
    """On the full model the exported design meets the spec too (notebook 05 re-tunes with the spec
    required on both when the design tuned on G' alone misses it): ζ of the poles whose step-mode
    amplitude is ≥ 1 % (scipy residues, recomputed here), settling time of the full loop's step."""
    import scipy.signal as sig

    _, ident, res = chain
    for exp, m in ident["models"].items():
        t = res["tuned"][f"id_{exp}"]
        cl = closed_loop(full_model(m), t)
        num, den = np.ravel(cl.num[0][0]), np.ravel(cl.den[0][0])
        r, p, _ = sig.residuez(np.r_[np.zeros(len(den) - len(num)), num], den)
        amp = np.abs(r * p / (1 - p)) * np.where(np.abs(p.imag) > 1e-9, 2, 1)
        osc = ((np.abs(p.imag) > 1e-9) | (p.real < 0)) & (amp >= 0.01)
        zeta = -np.log(np.abs(p[osc])) / np.hypot(np.log(np.abs(p[osc])), np.angle(p[osc]))
        assert zeta.min() >= ZETA_MIN - 1e-9, (exp, zeta)
        assert ct.step_info(cl, timepts=np.arange(0, 60, m["dt_s"]))["SettlingTime"] < SETTLING_S, (
            exp
        )
        assert t["check_full_model"]["meets_spec"], exp
        d0 = t[
            "design_on_reduced_only"
        ]  # the dissertation's design (tuned on G' alone) is kept in the file
        assert d0["meets_spec"] and d0["check_full_model"]["stable"], exp
        assert t["full_model_spec_required"] == (not d0["check_full_model"]["meets_spec"]), exp


def test_robustness_over_drawn_plants(chain):
    """Notebook 04's parameter uncertainty drawn around each identified model: fractions in [0, 1], the
    stable fraction at least the fraction meeting the spec, and 400 draws by default."""
    _, _, res = chain
    for exp in EXPERIMENTS:
        r = res["tuned"][f"id_{exp}"]["robustness"]
        assert r["n_draws"] == 400 and r["source"] in ("param_cov", "param_std"), exp
        assert 0.0 <= r["fraction_meets_spec"] <= r["fraction_stable"] <= 1.0, exp


def test_near_pairs_cancelled_in_closed_loop(chain):
    """Each plant pole notebook 04 removed has a closed-loop pole within 0.01 of it on the full loop,
    with a step-response mode amplitude below 1 % (recomputed here from the residues)."""
    _, ident, res = chain
    for exp, m in ident["models"].items():
        cl = closed_loop(full_model(m), res["tuned"][f"id_{exp}"])
        num, den = np.ravel(cl.num[0][0]), np.ravel(cl.den[0][0])
        poles = np.roots(den)
        assert m["reduced"]["removed"], (
            exp
        )  # selected_order > 2 was reduced: at least one pair removed
        for pair in m["reduced"]["removed"]:
            p0 = complex(*pair["poles"][0])
            p = poles[np.argmin(np.abs(poles - p0))]
            assert abs(p - p0) < 0.01, (exp, p0, p)
            amp = abs(np.polyval(num, p) / (np.polyval(np.polyder(den), p) * (p - 1.0)))
            assert amp < 0.01, (exp, p0, amp)
