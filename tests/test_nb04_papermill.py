"""notebooks/04_arx_identification.ipynb run by papermill on a system it has never seen."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest
import scipy.signal as sig

from kinesthetic.paths import ROOT

NOTEBOOK = ROOT / "notebooks" / "04_arx_identification.ipynb"
CH6_RAW = ROOT / "data" / "raw" / "ch6_multilink"
REALISTIC_RAW = ROOT / "data" / "raw" / "realistic_finger"
A_TRUE = np.real(np.poly([0.8, 0.5 + 0.4j, 0.5 - 0.4j]))  # third order, h = 0.05 s
B_TRUE = np.array([1.0, 0.5, 0.25])


def record(name, role, n, rng):
    """PRBS p ∈ {0, 2} (the Ch. 6 finger's dimensionless input) through A y = B p + e."""
    flips = rng.random(n) < 0.5
    p = 1.0 + np.where(np.cumsum(flips) % 2 == 0, 1.0, -1.0)
    y = sig.lfilter(np.r_[0.0, B_TRUE], A_TRUE, p) + sig.lfilter(
        [1.0], A_TRUE, rng.normal(0, 0.05, n)
    )
    return pd.DataFrame(
        {"experiment": name, "role": role, "t_s": 0.05 * np.arange(n), "p_kpa": p, "y": y}
    )


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nb04")
    rng = np.random.default_rng(2024)
    raw = tmp / "raw"
    raw.mkdir()
    pd.concat(
        [
            record("third_order", "estimation", 1500, rng),
            record("third_order", "validation", 600, rng),
        ]
    ).to_csv(raw / "identification.csv", index=False)
    pm.execute_notebook(
        NOTEBOOK,
        tmp / "out.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        parameters={
            "raw_dir": str(raw),
            "processed_dir": str(tmp / "processed"),
            "figures_dir": str(tmp / "figures"),
            "paper_model": "none",
            "ch6_raw_dir": str(CH6_RAW),
            "offsets": "none",
            "ch6_offsets": "none",
            # the realistic finger through the same identify call as a raw_dir of its own (its
            # resample_jitter and offsets as given here; max_delay_s the notebook's default, 1.5 s)
            "realistic_raw_dir": str(REALISTIC_RAW),
            "realistic_resample_jitter": 0.1,
            "realistic_offsets": "linear",
        },
    )  # the system has no offset (removing means costs ~3 fit points here)
    return tmp, json.loads((tmp / "processed" / "04_arx_identification.json").read_text())


def test_sweep_selects_the_true_order_and_coefficients_within_noise(run):
    _, res = run
    m = res["models"]["third_order"]
    assert m["selected_order"] == 3 and m["dt_s"] == pytest.approx(0.05)
    assert (m["selection_used"], m["m"], m["nk"], m["rule_choice"]["n"]) == ("validation", 3, 1, 3)
    assert m["verdict"] == "ok" and m["offsets"]["method"] == "none"
    assert [s["n"] for s in m["order_sweep"]] == [1, 2, 3, 4, 5, 6]
    assert m["order_sweep"][0]["improvement"] is None and m["order_sweep"][3]["improvement"] < 0.01
    theta = np.r_[m["A"][1:], m["B"]]
    truth = np.r_[A_TRUE[1:], B_TRUE]
    assert m["A"][0] == 1.0 and len(m["B"]) == 3
    assert np.all(np.abs(theta - truth) < 4 * np.asarray(m["param_std"]))
    assert m["fit_percent_validation"] > 95
    assert m["residual_whiteness_pass"] and m["cross_correlation_pass"]
    assert "paper_comparison" not in res


def test_paper_reduction_and_figures(run):
    tmp, res = run
    red = res["paper_reduction"]
    num, den = np.asarray(red["num"]), np.asarray(red["den"])
    assert num[0] / den[0] == pytest.approx(1.9502, rel=0.03)  # Eq. (6.13)
    np.testing.assert_allclose(den / den[0], [1, -1.263, 0.2632], atol=5e-4)
    assert red["dcgain"] == pytest.approx(28.0, abs=0.05) and len(red["removed"]) == 2
    assert red["printed_dcgain"] == pytest.approx(61.43, abs=0.05)
    names = {p.name for p in (tmp / "figures").glob("*.png")}
    assert {"04_order_sweep.png", "04_fig7_4_validation.png", "04_fig6_5_bode.png"} <= names
    assert "04_fig7_3_tap.png" not in names  # no impulse records in this dataset


def _one_percent_rule(y, u, max_order=6, stop=0.01):
    """§6.3 by numpy least squares: ARX(n, n, 1) on the same equations k >= max_order; the first n whose
    successor improves the SSE by less than ``stop`` (None if none does), the improvements, and the
    one-step fit % of ARX(max_order, max_order) — written here, not taken from the library."""
    L = max_order
    sse, fit_top = [], None
    for n in range(1, max_order + 1):
        X = np.column_stack(
            [-y[L - i : len(y) - i] for i in range(1, n + 1)]
            + [u[L - 1 - j : len(u) - 1 - j] for j in range(n)]
        )
        theta = np.linalg.lstsq(X, y[L:], rcond=None)[0]
        resid = y[L:] - X @ theta
        sse.append(float(resid @ resid))
        ref = y[L:]
        fit_top = 100 * (1 - np.linalg.norm(resid) / np.linalg.norm(ref - ref.mean()))
    improvement = [
        (a - b) / a for a, b in zip(sse, sse[1:])
    ]  # improvement[k]: from n = k + 1 to k + 2
    order = next((k + 1 for k, imp in enumerate(improvement) if imp < stop), None)
    return order, improvement, fit_top


def test_ch6_records_one_percent_rule_and_fig_6_6(run):
    tmp, res = run
    ch6 = res["ch6_identification"]
    df = pd.read_csv(CH6_RAW / "identification.csv")
    assert set(ch6["experiments"]) == set(df.experiment) and ch6["offsets"] == "none"
    for name, got in ch6["experiments"].items():
        r = df[(df.experiment == name) & (df.role == "estimation")]
        order, improvement, fit6 = _one_percent_rule(r.y.to_numpy(), r.p_kpa.to_numpy())
        assert got["rule_order"] == order, (name, improvement)
        np.testing.assert_allclose(got["improvement"][1:], improvement, rtol=1e-6, atol=1e-9)
        assert got["one_step_fit_pct"]["6th order"] == pytest.approx(fit6, abs=0.01)
        assert got["reduced_order"] == 2  # the lowest-order good reduction of ARX(6, 6), as (6.13)
    assert "04_fig6_6_one_step.png" in {p.name for p in (tmp / "figures").glob("*.png")}


def test_unknown_paper_model_is_rejected(tmp_path):
    with pytest.raises(pm.PapermillExecutionError, match="paper_model"):
        pm.execute_notebook(
            NOTEBOOK,
            tmp_path / "out.ipynb",
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
            parameters={
                "paper_model": "ch9",
                "processed_dir": str(tmp_path),
                "figures_dir": str(tmp_path),
            },
        )


# ---- issue cases: real-recording defects, each built here with its own small generator -------------------------


def _execute(tmp, frames, **parameters):
    raw = tmp / "raw"
    raw.mkdir(exist_ok=True)
    pd.concat(frames).to_csv(raw / "identification.csv", index=False)
    pm.execute_notebook(
        NOTEBOOK,
        tmp / "out.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        parameters={
            "raw_dir": str(raw),
            "processed_dir": str(tmp / "processed"),
            "figures_dir": str(tmp / "figures"),
            "max_delay_s": 0.5,
            **parameters,
        },
    )
    return json.loads((tmp / "processed" / "04_arx_identification.json").read_text())


def _second_order(p, rng, h=0.05):
    """A y = B p + e with poles 0.9 ± 0.1j (an overdamped-ish finger at 20 Hz), noise on the equation."""
    a = np.real(np.poly([0.9 + 0.1j, 0.9 - 0.1j]))
    return sig.lfilter([0.0, 0.05, 0.03], a, p) + sig.lfilter([1.0], a, rng.normal(0, 0.02, len(p)))


def _prbs_frame(name, role, n, rng, h=0.05, t_scale=1.0, jitter_s=0.0):
    p = 10.0 + 30.0 * (np.cumsum(rng.random(n) < 0.2) % 2)
    t = h * np.arange(n) + np.r_[0.0, rng.uniform(-jitter_s, jitter_s, n - 1)]
    return pd.DataFrame(
        {
            "experiment": name,
            "role": role,
            "t_s": t * t_scale,
            "p_kpa": p,
            "y": _second_order(p, rng),
        }
    )


def test_time_in_milliseconds_stops_with_one_error_naming_the_column(tmp_path):
    rng = np.random.default_rng(31)
    with pytest.raises(
        pm.PapermillExecutionError,
        match=r"column 't_s': median sample step 50 s.*look like milliseconds",
    ):
        _execute(tmp_path, [_prbs_frame("ms", "estimation", 600, rng, t_scale=1000.0)])


def _jitter_frames():
    rng = np.random.default_rng(32)
    return [
        _prbs_frame("jit", "estimation", 800, rng, jitter_s=0.002),
        _prbs_frame("jit", "validation", 400, rng, jitter_s=0.002),
    ]


def _step_frame():
    rng = np.random.default_rng(33)
    n = 600
    p = np.where(np.arange(n) < 100, 10.0, 40.0)
    return pd.DataFrame(
        {
            "experiment": "step",
            "role": "estimation",
            "t_s": 0.05 * np.arange(n),
            "p_kpa": p,
            "y": _second_order(p, rng),
        }
    )


@pytest.fixture(scope="module")
def defects(tmp_path_factory):
    """One execution on the jittered records (resampled on request) and the single-step record."""
    return _execute(
        tmp_path_factory.mktemp("nb04_defects"),
        [*_jitter_frames(), _step_frame()],
        resample_jitter=0.1,
    )


def test_logger_jitter_names_the_record_then_is_resampled_on_request(tmp_path, defects):
    with pytest.raises(
        pm.PapermillExecutionError,
        match=r"experiment 'jit', role 'estimation'\): column 't_s': "
        r"irregular sample time, largest deviation",
    ):
        _execute(tmp_path, _jitter_frames())
    res = defects
    rs = res["conditioning"]["resampling"]["jit/estimation"]
    assert rs["resampled"] and 0.05 < rs["max_step_deviation"] <= 0.08 + 1e-9
    m = res["models"]["jit"]
    assert m["verdict"] in ("ok", "weak") and m["verdict_reasons"]
    assert (
        m["fit_percent_validation"] > 80
    )  # ±2 ms of 50 ms, resampled linearly: the dynamics survive


def test_single_step_input_gets_an_unusable_verdict_not_a_model_silently(defects):
    m = defects["models"]["step"]
    assert m["verdict"] == "unusable" and m["selection_used"] == "rule"
    assert any("1 switches" in r for r in m["verdict_reasons"])
    assert len(m["param_cov"]) == len(m["param_std"]) and m["offsets"]["method"] == "intercept"
    assert m["intercept"]["estimated"] and m["intercept"]["std"] > 0  # the default: with θ


# ---- the realistic finger: the validation-selected model against an independent grid search ------------------


def _independent_grid(est, val, orders, delays, start):
    """Every ARX(n, m, nk) by numpy least squares on the estimation record, free-run simulated (zero state) on
    the validation record and scored from sample ``start`` on — written here, not taken from the library."""

    def fit_sim(theta, n, nk, u, y):
        a = np.r_[1.0, theta[:n]]
        b = np.r_[np.zeros(nk), theta[n:]]
        ref = y[start:]
        return 100 * (
            1
            - np.linalg.norm(ref - sig.lfilter(b, a, u)[start:]) / np.linalg.norm(ref - ref.mean())
        )

    (ue, ye), (uv, yv) = est, val
    scores = {}
    for nk in delays:
        for n in orders:
            for m in orders:
                L = max(n, nk + m - 1)
                X = np.column_stack(
                    [-ye[L - i : len(ye) - i] for i in range(1, n + 1)]
                    + [ue[L - nk - j : len(ue) - nk - j] for j in range(m)]
                )
                theta = np.linalg.lstsq(X, ye[L:], rcond=None)[0]
                scores[(n, m, nk)] = fit_sim(theta, n, nk, uv, yv)
    return scores, fit_sim


def _conditioned(df, role):
    r = df[(df.experiment == "prbs") & (df.role == role)]
    t = r.t_s.to_numpy()
    h = np.median(np.diff(t))
    grid = t[0] + h * np.arange(int((t[-1] - t[0]) / h) + 1)
    out = []
    for col in ("p_kpa", "y"):
        x = np.interp(grid, t, r[col].to_numpy())
        out.append(x - np.polyval(np.polyfit(grid, x, 1), grid))  # linear detrend
    return tuple(out)


def test_realistic_finger_validation_choice_is_within_a_few_points_of_the_best_structure(run):
    _, res = run
    realistic = res["realistic_finger"]
    assert realistic["dataset"] == str(REALISTIC_RAW) and realistic["resample_jitter"] == 0.1
    m = realistic["models"]["prbs"]
    assert (
        m["selection_used"] == "validation"
        and m["verdict"] in ("ok", "weak")
        and m["verdict_reasons"]
    )
    assert m["offsets"]["method"] == "linear"
    assert 0.9 <= m["nk"] * m["dt_s"] <= 1.3  # the 1 s transport delay (+ the regulator lag)
    assert (
        not m["rule_choice"]["stop_rule_fired"] and m["rule_choice"]["nk"] == 1
    )  # the 1 % rule misses it
    grid = m["validation_choice"]["grid"]
    assert grid["n"] == list(range(1, 7)) and grid["nk"][-1] == 30
    df = pd.read_csv(REALISTIC_RAW / "identification.csv")
    scores, fit_sim = _independent_grid(
        _conditioned(df, "estimation"),
        _conditioned(df, "validation"),
        range(1, 7),
        range(1, 31),
        start=100,
    )
    best = max(scores.values())
    n, nk = m["selected_order"], m["nk"]
    theta = np.r_[m["A"][1:], m["B"][nk - 1 :]]
    uv, yv = _conditioned(df, "validation")
    chosen = fit_sim(theta, n, nk, uv, yv)
    assert chosen >= best - 3, (chosen, best, max(scores, key=scores.get))
    assert best > 85 and scores[(6, 6, 1)] < best - 20  # the structure matters
    assert abs(chosen - m["fit_percent_validation"]) < 3
