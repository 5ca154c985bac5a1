"""papermill contract of notebook 01 on datasets it has never seen (made here, with their own seeds).

    papermill notebooks/01_static_fits_lyapunov.ipynb OUT.ipynb -k python3 \
        -p raw_dir DIR -p processed_dir P -p figures_dir F
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.io.oscillator import frequency_hz_from_kohm
from kinesthetic.ledger import collect as ledger
from kinesthetic.paths import ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "01_static_fits_lyapunov.ipynb"


def _run(tmp_path, raw, **extra):
    params = dict(
        raw_dir=str(raw),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        **extra,
    )
    return execute(NB, tmp_path, **params)


def _frame(finger, condition, obj, p, **cols):
    return pd.DataFrame(
        {"finger": finger, "condition": condition, "object": obj, "pressure_kpa": p, **cols}
    )


def test_tiny_dataset_with_frequencies(tmp_path):
    rng = np.random.default_rng(11)
    p = np.repeat(np.arange(0, 41, 4.0), 5)  # 11 steps × 5 samples
    n = p.size
    free = 0.01 * p**2 + 0.5 * p  # ΔR = 0.01p² + 0.5p: slope 0.5 at 0 … 0.5 + 0.02·40 = 1.3 at 40
    force = 0.2 * np.exp(0.05 * p)  # blocked contact sensor: 0.2·e^(0.05p) − its free value 0
    df = pd.concat(
        [
            _frame(
                "tiny",
                "free",
                "",
                p,
                f_curv_hz=frequency_hz_from_kohm(100 + free + rng.normal(0, 0.05, n)),
                f_force_hz=frequency_hz_from_kohm(80 + rng.normal(0, 0.01, n)),
            ),
            _frame(
                "tiny",
                "blocked",
                "box",
                p,
                f_curv_hz=frequency_hz_from_kohm(100 + 2 + 0.3 * p + rng.normal(0, 0.05, n)),
                f_force_hz=frequency_hz_from_kohm(80 + force + rng.normal(0, 0.01, n)),
            ),
        ]
    )
    raw = tmp_path / "raw"
    raw.mkdir()
    df.to_csv(raw / "characterization.csv", index=False)
    res = _run(tmp_path, raw, ch4_raw_dir="", ch5_raw_dir="")
    assert set(res["fits"]) == {"tiny"}
    assert set(res["fits"]["tiny"]) == {
        "curvature/free",
        "curvature/blocked/box",
        "force/free",
        "force/blocked/box",
    }
    fit = res["fits"]["tiny"]["curvature/free"]
    assert (fit["model"], fit["degree"]) == ("poly", 2)
    # the mean free R at p = 0 has s.e. 0.05/√5 ≈ 0.02 kΩ, which shifts every ΔR: tolerances 0.1 kΩ on the intercept
    assert np.all(np.abs(np.array(fit["coefficients"]) - [0.01, 0.5, 0.0]) <= [5e-4, 0.02, 0.1]), (
        fit
    )
    exp = res["fits"]["tiny"]["force/blocked/box"]
    assert exp["model"] == "exp" and "degree" not in exp
    np.testing.assert_allclose(exp["coefficients"], [0.2, 0.05], rtol=0.05)
    b = res["derivative_bounds"]["tiny"]["curvature/free"]
    assert (b["p_min"], b["p_max"], b["p_at_min"], b["p_at_max"]) == (0, 40, 0, 40)
    assert b["min"] == pytest.approx(0.5, abs=0.03) and b["max"] == pytest.approx(1.3, abs=0.03)
    assert res["monotonic_range_kpa"]["tiny"]["curvature/free"] == [0, 40]
    assert len(list((tmp_path / "figures").glob("01_*.png"))) >= 4
    # the checks from the printed coefficients run for any dataset; a finger of its own shows no ledger
    table = {
        r["key"] + ("!" if r["status"] == "printing error shown" else ""): r
        for r in res["closing_table"]
    }
    # (4.1) slope at 160 kPa by hand: 2·0.0064·160 + 0.93 = 2.978; (5.2) slope at 0: its linear coefficient
    assert table["ch4.curv_free_dmax!"]["reproduced"] == pytest.approx(2.978, abs=1e-9)
    assert table["ch5.curv_free_dmin!"]["reproduced"] == pytest.approx(0.7648, abs=1e-9)
    # one row for 3.042 (#25): the printing error at 160 kPa, whose note gives the slope at 165 kPa
    assert (
        "ch4.curv_free_dmax" not in table and "(here 3.042)" in table["ch4.curv_free_dmax!"]["note"]
    )
    assert (
        table["ch5.relations_positive_slope"]["status"] == "DIFFERS"
    )  # (5.4) slope −0.4481 at p = 0
    assert not any(
        k.startswith(("ch4.static", "ch5.static")) for k in table
    )  # no shipped data: no recovery
    assert ledger.tables_of(tmp_path / "out.ipynb") == []


def test_unseen_cubic_finger(tmp_path):
    """A finger the notebook has never seen: cubic free ΔR on 0–60 kPa and a blocked relation that dips."""
    rng = np.random.default_rng(20260613)
    sigma = 0.5  # kΩ, white sensor noise
    p = np.repeat(np.arange(0, 61, 2.0), 5)  # 31 steps × 5 samples
    c_free = np.array([0.0005, -0.02, 1.2, 0.0])  # ΔR = 0.0005p³ − 0.02p² + 1.2p
    c_block = np.array([0.0002, 0.01, -0.5, 3.0])  # ΔR = 0.0002p³ + 0.01p² − 0.5p + 3
    df = pd.concat(
        [
            _frame(
                "unseen",
                "free",
                "",
                p,
                R_curv_kohm=200 + np.polyval(c_free, p) + rng.normal(0, sigma, p.size),
            ),
            _frame(
                "unseen",
                "blocked",
                "block",
                p,
                R_curv_kohm=200 + np.polyval(c_block, p) + rng.normal(0, sigma, p.size),
            ),
        ]
    )
    raw = tmp_path / "raw"
    raw.mkdir()
    df.to_csv(raw / "characterization.csv", index=False)
    res = _run(tmp_path, raw)  # exactly the papermill contract: raw_dir, processed_dir, figures_dir

    # Tolerance "within noise": 4 standard errors of OLS with the known σ, cov = σ²(XᵀX)⁻¹ for this design,
    # plus the R0 estimate (mean of 5 free samples at p = 0, s.e. σ/√5) that shifts the constant term.
    X = np.vander(p, 4)
    cov = sigma**2 * np.linalg.inv(X.T @ X)
    se = np.sqrt(np.diag(cov))
    se_const = np.hypot(se[3], sigma / np.sqrt(5))
    tol = 4 * np.array([*se[:3], se_const])
    for rel, c in (("curvature/free", c_free), ("curvature/blocked/block", c_block)):
        fit = res["fits"]["unseen"][rel]
        assert (fit["model"], fit["degree"]) == ("poly", 3), (rel, fit)
        assert np.all(np.abs(np.array(fit["coefficients"]) - c) <= tol), (
            rel,
            fit["coefficients"],
            tol,
        )
        assert fit["rmse"] == pytest.approx(sigma, rel=0.15)

    # slope s.e. at p: J = [3p², 2p, 1, 0]
    def se_slope(x):
        j = np.array([3 * x**2, 2 * x, 1.0, 0.0])
        return float(np.sqrt(j @ cov @ j))

    # free: g = 0.0015p² − 0.04p + 1.2; g' = 0 at p = 0.04/0.003 = 13.333, g(13.333) = 0.26667 − 0.53333 + 1.2
    #       = 0.93333 (minimum); g(60) = 5.4 − 2.4 + 1.2 = 4.2 (maximum)
    b = res["derivative_bounds"]["unseen"]["curvature/free"]
    assert (b["p_min"], b["p_max"]) == (0, 60)
    assert b["min"] == pytest.approx(0.93333, abs=4 * se_slope(13.333))
    assert b["max"] == pytest.approx(4.2, abs=4 * se_slope(60))
    assert b["p_at_max"] == 60 and b["p_at_min"] == pytest.approx(
        13.333, abs=2.0
    )  # flat minimum: ±2 kPa
    assert res["monotonic_range_kpa"]["unseen"]["curvature/free"] == [0, 60]

    # blocked: g = 0.0006p² + 0.02p − 0.5 → g(0) = −0.5 (minimum), g(60) = 2.16 + 1.2 − 0.5 = 2.86 (maximum),
    # root (−0.02 + sqrt(0.0004 + 0.0012))/0.0012 = 16.667 kPa, where g' = 0.0012·16.667 + 0.02 = 0.04
    b = res["derivative_bounds"]["unseen"]["curvature/blocked/block"]
    assert b["min"] == pytest.approx(-0.5, abs=4 * se_slope(0)) and b["p_at_min"] == 0
    assert b["max"] == pytest.approx(2.86, abs=4 * se_slope(60)) and b["p_at_max"] == 60
    lo, hi = res["monotonic_range_kpa"]["unseen"]["curvature/blocked/block"]
    assert hi == 60 and lo == pytest.approx(16.667, abs=4 * se_slope(16.667) / 0.04)

    # the Lyapunov check holds for the monotonic free relation and fails for the dipping one
    assert res["lyapunov"]["unseen"]["curvature/free"]["decreasing"] is True
    assert res["lyapunov"]["unseen"]["curvature/blocked/block"]["decreasing"] is False
    # K_max = 2/(h·g_max) with h = 0.2 s and g_max ≈ 4.2 → ≈ 2.38
    assert res["sampled_i_gain"]["unseen"]["curvature/free"]["K_max"] == pytest.approx(
        2 / (0.2 * 4.2), rel=0.05
    )
    assert res["sampled_i_gain"]["unseen"]["curvature/blocked/block"]["K_max"] is None


def test_bad_parameters_name_the_parameter(tmp_path):
    with pytest.raises(pm.PapermillExecutionError, match=r"parameter raw_dir=.*does not exist"):
        _run(tmp_path, tmp_path / "no_such_folder")
    raw = tmp_path / "raw"
    raw.mkdir()
    (raw / "characterization.csv").write_text(
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,-1,100\n"
    )
    with pytest.raises(pm.PapermillExecutionError, match=r"'pressure_kpa'.*negative"):
        _run(tmp_path, raw)


# ---- issue cases: fingers the dissertation's data never showed, each built here --------------------------------


def _write(tmp_path, df):
    raw = tmp_path / "raw"
    raw.mkdir(exist_ok=True)
    df.to_csv(raw / "characterization.csv", index=False)
    return raw


def test_two_pressure_steps_stop_with_one_error_naming_the_relation_and_the_minimum(tmp_path):
    rng = np.random.default_rng(41)
    p = np.repeat([0.0, 30.0], 10)
    raw = _write(
        tmp_path,
        _frame("two", "free", "", p, R_curv_kohm=100 + 0.8 * p + rng.normal(0, 0.1, p.size)),
    )
    with pytest.raises(
        pm.PapermillExecutionError,
        match=r"finger 'two', relation 'curvature/free': "
        r"2 distinct pressure step\(s\) \(0, 30 kPa\).*at least 3",
    ):
        _run(tmp_path, raw)


def test_sensor_falling_with_bending_is_controlled_with_its_sign(tmp_path):
    """ΔR = −(0.01p² + 0.5p): slope −0.5 … −1.5 on 0–50 kPa; h = 0.2 s → K_max = 2/(0.2·1.5) = 6.67."""
    rng = np.random.default_rng(42)
    p = np.repeat(np.arange(0, 51, 5.0), 6)
    raw = _write(
        tmp_path,
        _frame(
            "down",
            "free",
            "",
            p,
            R_curv_kohm=100 - (0.01 * p**2 + 0.5 * p) + rng.normal(0, 0.1, p.size),
        ),
    )
    res = _run(tmp_path, raw)
    assert res["sensor_sign"]["down"]["curvature/free"] == -1
    assert res["monotonic_range_kpa"]["down"]["curvature/free"] == [0, 50]
    assert res["lyapunov"]["down"]["curvature/free"]["decreasing"] is True
    g = res["sampled_i_gain"]["down"]["curvature/free"]
    assert g["K_max"] == pytest.approx(2 / (0.2 * 1.5), rel=0.03) and g["K_max_lower"] < g["K_max"]
    assert g["sign"] == -1 and g["flat"] is False


def test_force_sensor_that_is_pure_noise_is_flagged_flat_and_gets_no_gain(tmp_path):
    rng = np.random.default_rng(43)
    p = np.repeat(np.arange(0, 51, 5.0), 6)
    raw = _write(
        tmp_path,
        _frame(
            "f",
            "free",
            "",
            p,
            R_curv_kohm=100 + 0.9 * p + rng.normal(0, 0.2, p.size),
            R_force_kohm=80 + rng.normal(0, 0.05, p.size),
        ),
    )
    res = _run(tmp_path, raw)
    g = res["sampled_i_gain"]["f"]["force/free"]
    assert (
        g["flat"] is True
        and g["K_max"] is None
        and g["K_max_lower"] is None
        and g["flat_p_value"] > 0.01
    )
    curv = res["sampled_i_gain"]["f"]["curvature/free"]
    assert curv["flat"] is False and curv["K_max"] == pytest.approx(2 / (0.2 * 0.9), rel=0.05)
    # the conservative gain lies below the truth (the slope's upper bound is above 0.9)
    assert curv["K_max_lower"] < 2 / (0.2 * 0.9) * 1.01
