"""notebooks/05_root_locus_tuning.ipynb run by papermill on identified models it has never seen.

The test writes notebook 04's results file itself, from its own small generator: ARX records
simulated with numpy, fitted by least squares (θ̂ and its covariance σ²(ΦᵀΦ)⁻¹), so that the
notebook meets a well-identified plant, the same plant identified on a short, very noisy record (parameter
standard errors about 100× larger), a plant whose
specification cannot be met (seven samples of input delay, ts < 1.5 s is out of reach), a model
notebook 04 judged unusable, and a reduced model whose design is unstable on its full model.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import control as ct
import numpy as np
import papermill as pm
import pytest

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.ledger import collect as ledger
from kinesthetic.paths import ROOT

NOTEBOOK = ROOT / "notebooks" / "05_root_locus_tuning.ipynb"
A_ID, B_ID, DT_ID = [1.0, -0.6, 0.08], [10.0, 0.5], 0.15  # real poles 0.4, 0.2
# notebook 04's unrounded reduction of the Ch. 6 model (DC gain 28): pole 0.9994 instead of 0.99973
RED_NUM, RED_DEN = [1.9502, -1.9502 * 0.99365], list(np.poly([0.9994, 0.26335]))
ACTUATOR = (0.0, 40.0)  # declared in the test dataset's setup.json
CC = shutil.which("cc")
# a reduced entry (no covariance) whose full model has 5 more samples of delay than its reduction
RETUNED = {
    "A": A_ID,
    "B": [0.0] * 5 + B_ID,
    "dt_s": DT_ID,
    "selected_order": 7,
    "order_sweep": [],
    "reduced": {"num": B_ID, "den": A_ID, "dcgain": sum(B_ID) / sum(A_ID), "removed": []},
}


def identified(a, b, nk, noise, seed, n=2000):
    """Notebook 04's model entry for ARX data simulated here: y(k) = −a1 y(k−1) − a2 y(k−2) +
    b_nk u(k−nk) + b_nk+1 u(k−nk−1) + e(k), a PRBS u in [0, 30], θ̂ and cov by numpy lstsq."""
    rng = np.random.default_rng(seed)
    u = 30.0 * (rng.random(n) < 0.5)
    y = np.zeros(n)
    for k in range(nk + 2, n):
        y[k] = (
            -a[1] * y[k - 1]
            - a[2] * y[k - 2]
            + b[0] * u[k - nk]
            + b[1] * u[k - nk - 1]
            + noise * rng.normal()
        )
    k = np.arange(nk + 2, n)
    phi = np.column_stack([-y[k - 1], -y[k - 2], u[k - nk], u[k - nk - 1]])
    theta, *_ = np.linalg.lstsq(phi, y[k], rcond=None)
    sigma2 = np.sum((y[k] - phi @ theta) ** 2) / (len(k) - 4)
    cov = sigma2 * np.linalg.inv(phi.T @ phi)
    return {
        "A": [1.0, *theta[:2]],
        "B": [0.0] * (nk - 1) + list(theta[2:]),
        "dt_s": DT_ID,
        "nk": nk,
        "param_cov": cov.tolist(),
        "param_std": np.sqrt(np.diag(cov)).tolist(),
        "selected_order": 2,
        "order_sweep": [],
        "input_range": [0.0, 30.0],
        "verdict": "ok",
        "verdict_reasons": ["test model"],
        "offsets": {"method": "none", "u": 0.0, "y": 0.0, "y_trend_per_s": 0.0},
    }


def write_dataset(tmp, models, paper_reduction=None):
    raw, processed = tmp / "raw", tmp / "processed"
    raw.mkdir()
    processed.mkdir()
    (raw / "setup.json").write_text(
        json.dumps({"actuator": {"p_min": ACTUATOR[0], "p_max": ACTUATOR[1]}})
    )
    content = {"models": models} | ({"paper_reduction": paper_reduction} if paper_reduction else {})
    (processed / "04_arx_identification.json").write_text(json.dumps(content))
    return raw, processed


def execute(tmp, raw, processed, **parameters):
    pm.execute_notebook(
        NOTEBOOK,
        tmp / "out.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        parameters={
            "raw_dir": str(raw),
            "processed_dir": str(processed),
            "figures_dir": str(tmp / "figures"),
            "published": ["ch7"],
            **parameters,
        },
    )
    return json.loads((processed / "05_root_locus_tuning.json").read_text())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nb05")
    certain = identified(A_ID, B_ID, 1, noise=0.5, seed=1)
    uncertain = identified(
        A_ID, B_ID, 1, noise=40.0, seed=3, n=300
    )  # a short record, 80× the noise
    delayed = identified(A_ID, B_ID, 7, noise=0.5, seed=2)
    junk = dict(
        certain,
        verdict="unusable",
        verdict_reasons=["validation simulation fit -3130 % (below 0 %)"],
    )
    models = {
        "finger-A": certain,
        "finger-A-uncertain": uncertain,
        "delayed": delayed,
        "junk": junk,
    }
    models["retuned"] = RETUNED  # test_design_unstable_on_full_model_is_retuned_on_it
    raw, processed = write_dataset(
        tmp, models, {"num": RED_NUM, "den": RED_DEN, "dt_s": 0.05, "removed": []}
    )
    res = execute(tmp, raw, processed)
    text = "".join(
        o.get("text", "") if isinstance(o.get("text", ""), str) else "".join(o["text"])
        for c in json.loads((tmp / "out.ipynb").read_text())["cells"]
        for o in c.get("outputs", [])
    )
    return tmp, res, {"certain": certain, "delayed": delayed}, text


def closed_loop(t, G):
    return ct.feedback(ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], G.dt) * G, 1)


def plant(m):
    b = np.asarray(m["B"])
    n = max(len(m["A"]) - 1, len(b))
    return ct.tf(
        np.r_[b, np.zeros(n - len(b))], np.r_[m["A"], np.zeros(n + 1 - len(m["A"]))], m["dt_s"]
    )


def test_published_facts(run):
    _, res, _, _ = run
    p6, p7 = res["published"]["ch6"], res["published"]["ch7"]
    assert p6["gain"] == 3.8 and p6["zeros"] == [0.7] and not p6["stable"]
    assert p6["max_abs_pole"] == pytest.approx(2.80, abs=0.01)
    assert p7["max_abs_pole"] == pytest.approx(5.47, abs=0.01) and not p7["stable"]
    kh = p7["gain_times_h"]
    assert kh["gain"] == pytest.approx(0.0375) and kh["stable"]
    assert min(kh["zeta"]) == pytest.approx(0.648, abs=0.005)
    assert (
        res["tuned"]["ch7"]["meets_spec"] and res["tuned"]["ch7"]["spec"]["overshoot_pct"] is None
    )  # §6.4.1 spec


def test_well_identified_plant_meets_default_spec_with_setup_limits(run):
    """ζ ≥ 0.707, ts < 1.5 s and overshoot ≤ 25 % (the default) recomputed here; limits from setup.json."""
    tmp, res, m, _ = run
    t = res["tuned"]["id_finger-A"]
    assert t["spec"] == {"zeta_min": 0.707, "settling_s": 1.5, "overshoot_pct": 25.0}
    assert (
        t["meets_spec"]
        and t["pressure_limits"] == list(ACTUATOR)
        and "setup.json" in t["limits_source"]
    )
    cl = closed_loop(t, plant(m["certain"]))
    assert np.abs(ct.poles(cl)).max() < 1
    _, zeta, p = ct.damp(cl, doprint=False)
    osc = (np.abs(p.imag) > 1e-9) | (p.real < 0)
    assert np.all(zeta[osc] >= 0.707 - 1e-9)
    info = ct.step_info(cl, timepts=np.arange(0, 120, DT_ID))
    assert info["SettlingTime"] < 1.5 and info["Overshoot"] <= 25.0 + 1e-6
    assert (tmp / "processed" / t["c_source"]).is_file()


def test_unmeetable_spec_gets_closest_stable_design_exported(run):
    """Seven samples of delay: no design meets ts < 1.5 s. Exit 0 anyway, the design is stable, its C is
    written, the JSON says meets_spec false with the achieved figures, recomputed here with python-control."""
    tmp, res, m, _ = run
    t = res["tuned"]["id_delayed"]
    assert t["meets_spec"] is False and t["verdict"].startswith("specification not met")
    cl = closed_loop(t, plant(m["delayed"]))
    assert np.abs(ct.poles(cl)).max() < 1  # the closest design is stable
    _, zeta, p = ct.damp(cl, doprint=False)
    osc = (np.abs(p.imag) > 1e-9) | (p.real < 0)
    assert t["achieved"]["zeta_min"] == pytest.approx(
        zeta[osc].min() if osc.any() else 1.0, abs=1e-6
    )
    info = ct.step_info(cl, timepts=np.arange(0, 2000, DT_ID))
    assert t["achieved"]["settling_s"] == pytest.approx(info["SettlingTime"], rel=0.02)
    assert t["achieved"]["settling_s"] >= 1.5  # what it misses
    assert t["achieved"]["overshoot_pct"] == pytest.approx(info["Overshoot"], abs=0.5)
    header = (tmp / "processed" / t["c_header"]).read_text()
    assert "meets_spec false" in header and f"zeta_min {t['achieved']['zeta_min']:.3f}" in header
    assert t["c_source"] == "dc_id_delayed.c" and t["c_header"] == "dc_id_delayed.h"


@pytest.mark.skipif(CC is None, reason="no system C compiler `cc`")
def test_exported_c_of_unmet_spec_matches_python(run, tmp_path):
    """The C file of the plant whose spec cannot be met, compiled with cc, gives the Python controller's
    commands (DiscreteController from the JSON's gain, zeros and limits) on an error sequence that saturates."""
    tmp, res, _, _ = run
    t = res["tuned"]["id_delayed"]
    lo, hi = t["pressure_limits"]
    ctrl = DiscreteController.double_integrator(t["gain"], t["zeros"], DT_ID, u_min=lo, u_max=hi)
    driver = tmp_path / "main.c"
    driver.write_text(
        '#include <stdio.h>\n#include "dc_id_delayed.h"\nint main(void)\n{\n    float e;\n'
        '    dc_id_delayed_reset();\n    while (scanf("%f", &e) == 1)\n'
        '        printf("%.9g\\n", (double)dc_id_delayed_step(e));\n    return 0;\n}\n'
    )
    exe = tmp_path / "dc"
    subprocess.run(
        [
            CC,
            "-std=c99",
            "-Wall",
            "-Werror",
            "-O2",
            "-I",
            str(tmp / "processed"),
            "-o",
            str(exe),
            str(driver),
            str(tmp / "processed" / t["c_source"]),
        ],
        check=True,
        capture_output=True,
    )
    errors = np.float32(
        np.r_[np.full(300, 500.0), np.linspace(500, -500, 400), np.full(300, -50.0)]
    )
    out = subprocess.run(
        [str(exe)],
        input="\n".join(f"{e:.9g}" for e in errors) + "\n",
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    c = np.array([float(x) for x in out.split()])
    ctrl.reset(float(np.clip(0.0, lo, hi)))
    py = np.array([ctrl.step(float(e)) for e in errors])
    assert (
        py >= hi - 1e-9
    ).any()  # the sequence reaches the limit: saturation and anti-windup exercised
    # float32 vs float64, integrated twice: within 1e-4 of the command range
    assert np.abs(c - py).max() <= 1e-4 * (hi - lo)


def test_unusable_model_refused_by_name(run):
    tmp, res, _, text = run
    assert "id_junk" not in res["tuned"] and not (tmp / "processed" / "dc_id_junk.c").exists()
    assert res["refused"]["id_junk"]["verdict_reasons"] == [
        "validation simulation fit -3130 % (below 0 %)"
    ]
    assert "id_junk: REFUSED" in text and "unusable" in text


def test_robustness_fractions(run):
    _, res, _, _ = run
    fr = {
        n: res["tuned"][n]["robustness"]
        for n in ("id_finger-A", "id_finger-A-uncertain", "id_delayed")
    }
    for n, r in fr.items():
        assert r["n_draws"] == 400 and r["source"] == "param_cov", n
        assert 0.0 <= r["fraction_meets_spec"] <= r["fraction_stable"] <= 1.0, n
    assert (
        fr["id_finger-A"]["fraction_meets_spec"] >= 0.95
    )  # the rule: holds on >= 95 % of the draws
    assert (
        fr["id_finger-A-uncertain"]["fraction_meets_spec"]
        < fr["id_finger-A"]["fraction_meets_spec"] - 0.2
    )
    m = res["tuned"]["id_finger-A"]["margins"]
    assert m["phase_margin_deg"] is not None and 20.0 < m["phase_margin_deg"] < 90.0


def test_ch6_reduction_checked_on_published_sixth_order_model(run):
    _, res, _, _ = run
    t = res["tuned"]["ch6_reduction_04"]
    assert t["tuned_on"] == "reduced" and t["plant"]["num"] == pytest.approx(RED_NUM)
    assert t["spec"]["overshoot_pct"] is None  # a reproduction row: the dissertation's spec
    assert t["check_full_model"]["stable"] and t["meets_spec"]


def test_missing_identification_file_is_one_clear_error(tmp_path):
    raw, processed = write_dataset(tmp_path, {})
    (processed / "04_arx_identification.json").unlink()
    with pytest.raises(pm.PapermillExecutionError, match="identification_stem") as err:
        execute(tmp_path, raw, processed)
    assert (
        err.value.ename == "FileNotFoundError" and "04_arx_identification.json" in err.value.evalue
    )


def test_design_unstable_on_full_model_is_retuned_on_it(run):
    """A reduced entry whose full model has 5 more samples of delay: the design tuned on G' is unstable on G.
    The notebook searches again (the spec on both, then on G itself) and exports a design stable on G, with
    meets_spec false: never an unstable loop, never an assert on the user's plant."""
    tmp, res, _, _ = run
    t = res["tuned"]["id_retuned"]
    G_full = ct.tf(B_ID, np.polymul(A_ID, [1, 0, 0, 0, 0, 0]), DT_ID)
    assert (
        t["tuned_on"] in ("reduced", "full") and np.abs(ct.poles(closed_loop(t, G_full))).max() < 1
    )
    assert t["meets_spec"] is False and (tmp / "processed" / t["c_source"]).is_file()
    assert t["robustness"] is None  # no covariance in this entry: no draws


def test_figures_written(run):
    tmp, _, _, _ = run
    names = {p.name for p in (tmp / "figures").iterdir()}
    assert {
        "05_ch6_root_locus_published.png",
        "05_ch7_root_locus_published.png",
        "05_root_locus_tuned.png",
        "05_fig6_7_tracking_ch7.png",
        "05_fig6_7_tracking_id_finger-A.png",
        "05_reduced_vs_full_step.png",
    } <= names


def ledger_tables(tmp):
    """The closing tables the run displayed: {title: check rows} from report.show_ledger's output."""
    return {t["table"]: t["checks"] for t in ledger.tables_of(tmp / "out.ipynb")}


def worst_zeta(poles, dt):
    """Worst ζ of the oscillatory z-plane poles (complex or negative real), from s = ln(z)/dt."""
    osc = [p for p in poles if abs(p.imag) > 1e-9 or p.real < 0]
    s = np.log(np.asarray(osc, dtype=complex)) / dt
    return float(np.min(-s.real / np.abs(s)))


def test_closing_tables_are_checks_with_their_reasons(run):
    tmp = run[0]
    tables = ledger_tables(tmp)
    assert set(tables) == {"Ch. 6 (§6.4.1)", "Ch. 7 (§7.5.1)"}
    rows = {r["quantity"]: r for t in tables.values() for r in t}
    assert all(r["evidence"] in ("computed", "calibrated") for r in rows.values())
    assert not any(
        "SPEC" in str(r["source"]) for r in rows.values()
    )  # only printed numbers as "dissertation"
    # the Ch. 7 design with the factor h of Eq. (7.14): ζ 0.648 against 0.707 at the printed precision
    kh = rows["Ch. 7 worst ζ with Kc·h = 0.0375 (the factor h of Eq. 7.14, N = 1)"]
    assert kh["status"] == "DIFFERS" and kh["tolerance"] == "±0.0005"
    assert kh["reproduced"] == pytest.approx(0.648, abs=0.001)


def test_ch6_design_on_the_full_sixth_order_model(run):
    """3.8 (z − 0.7)/(z − 1)² around G(z) of Eq. (6.11), roots of the characteristic polynomial here."""
    tables = ledger_tables(run[0])
    row = {r["quantity"]: r for r in tables["Ch. 6 (§6.4.1)"]}[
        "Ch. 6 the printed design Kc = 3.8, zc = 0.7 (tuned on G′) is stable on the full G (6.11)"
    ]
    assert row["key"] == "ch6.design_on_reduced_serves_full"  # the printed design, ours in the note
    A = [1, -0.2956, -0.2534, -0.2808, -0.1212, -0.0847, 0.0371]  # Eq. (6.11), z⁻¹ … z⁻⁶
    B = [0, 1.419, 0.3242, -0.1622, -0.5952, -0.443, -0.5036]
    char = np.polyadd(np.polymul([1, -2, 1], A), 3.8 * np.polymul([1, -0.7], B))
    max_pole = np.abs(np.roots(char)).max()
    assert max_pole == pytest.approx(2.487, abs=1e-3)
    assert (
        row["status"] == "DIFFERS"
        and row["reproduced"] == "does not hold"
        and f"{max_pole:.3f}" in row["note"]
    )


def test_eq_7_14_against_eq_7_13_and_the_zeta_crossing(run):
    """(7.14) is h·N times (7.13): a DIFFERS claim; the gain where ζ crosses 0.707, found here by a gain
    scan of the characteristic polynomial, divided by h, against the printed Kc = 0.25."""
    rows = {r["quantity"]: r for r in ledger_tables(run[0])["Ch. 7 (§7.5.1)"]}
    eq = rows["Eq. (7.14) stepped literally (N = 1) gives the commands of Dc(z), Eq. (7.13)"]
    assert eq["status"] == "DIFFERS" and "0.1500 × (7.13)" in eq["note"]
    A, B, h = [1, -0.4305, 0.04118], [0, 26.85, -0.2633], 0.15  # Eq. (7.10)-(7.11)
    gains = np.arange(0.02, 0.05, 2e-6)
    base, zterm = np.polymul([1, -2, 1], A), np.polymul(np.poly([0.35, 0.85]), B)
    char = base[None, :] + gains[:, None] * np.r_[np.zeros(len(base) - len(zterm)), zterm]
    comp = np.zeros((len(gains), len(base) - 1, len(base) - 1))  # companion matrices, as np.roots
    comp[:, 0, :] = -char[:, 1:] / char[:, :1]
    comp[:, np.arange(1, len(base) - 1), np.arange(len(base) - 2)] = 1.0
    zeta = np.array([worst_zeta(p, h) for p in np.linalg.eigvals(comp)])
    crossing = gains[np.flatnonzero(zeta >= 0.707)[-1]]
    kc = rows[
        "Ch. 7 Kc where the worst ζ crosses 0.707 on the printed zeros, as Kc·h of Eq. (7.14)"
    ]
    assert kc["reproduced"] == pytest.approx(crossing / h, abs=1e-4)
    assert kc["reproduced"] == pytest.approx(0.2204, abs=1e-3) and kc["status"] == "DIFFERS"
