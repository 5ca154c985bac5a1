"""kinesthetic.sensing.static: fits, derivative bounds, monotonic range, Lyapunov I-control, gain bound.

Expected values are computed by hand in the comments (or follow from theory), never from the code.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.ledger import paper
from kinesthetic.sensing.lyapunov import (
    i_gain_bound,
    lyapunov_i_control,
    max_stable_i_gain,
    sampled_i_control,
)
from kinesthetic.sensing.static import (
    Fit,
    derivative_bounds,
    fit_exp,
    fit_poly,
    is_flat,
    monotonic_range,
    relation,
    select_model,
    sensor_sign,
)


def test_line_fit_statistics_by_hand():
    # y = 1 + 2p + d with d = [1, −2, 0, 2, −1] orthogonal to [1, p] → coefficients exactly [2, 1]
    # SSE = 1+4+0+4+1 = 10, s² = 10/3, Sxx = Σ(p−2)² = 10 → se(slope) = sqrt(s²/Sxx) = 0.57735
    # se(intercept) = s·sqrt(1/5 + 2²/10) = sqrt(10/3 · 0.6) = 1.41421
    # y = [2, 1, 5, 9, 8], mean 5, SST = 9+16+0+16+9 = 50 → R² = 0.8, RMSE = sqrt(10/5) = 1.41421
    # 95 % band at p = 2 (the mean): se = s/sqrt(5) = 0.81650, t(0.975, 3) = 3.18245 → ±2.59845
    p = np.arange(5.0)
    y = 1 + 2 * p + np.array([1, -2, 0, 2, -1.0])
    f = fit_poly(p, y, 1, cov_type="ols")
    np.testing.assert_allclose(f.coefficients, [2, 1], atol=1e-12)
    np.testing.assert_allclose(f.stderr(), [0.57735, 1.41421], rtol=1e-5)
    assert f.derivative_stderr([0.0, 3.0]) == pytest.approx(
        [0.57735, 0.57735], rel=1e-5
    )  # slope of a line
    assert f.r2 == pytest.approx(0.8) and f.rmse == pytest.approx(1.41421, rel=1e-5)
    lo, hi = f.band([2.0])
    assert hi[0] - 5 == pytest.approx(2.59845, rel=1e-4) and 5 - lo[0] == pytest.approx(
        2.59845, rel=1e-4
    )
    # HC1 sandwich: A = (XᵀX)⁻¹ = [[0.1, −0.2], [−0.2, 0.6]], M = Σ r²xxᵀ = [[56, 20], [20, 10]],
    # A·M·A = [[0.16, −0.32], [−0.32, 1.04]], × N/(N−k) = 5/3 → se = sqrt(0.26667), sqrt(1.73333) = 0.51640, 1.31656
    np.testing.assert_allclose(fit_poly(p, y, 1).stderr(), [0.51640, 1.31656], rtol=1e-5)
    with pytest.raises(ValueError, match="cov_type"):
        fit_poly(p, y, 1, cov_type="hc3")
    # BIC = N ln(SSE/N) + k ln N = 5 ln 2 + 2 ln 5 = 3.46574 + 3.21888 = 6.68461; AIC = 3.46574 + 4 = 7.46574
    assert f.bic == pytest.approx(6.68461, rel=1e-5) and f.aic == pytest.approx(7.46574, rel=1e-5)
    assert f.to_dict() == {
        "model": "poly",
        "degree": 1,
        "coefficients": pytest.approx([2, 1]),
        "r2": pytest.approx(0.8),
        "rmse": pytest.approx(1.41421, rel=1e-5),
    }


def test_exact_recovery_poly_and_exp():
    p = np.linspace(0, 165, 34)
    c = paper.value("ch4.curv_free")
    np.testing.assert_allclose(fit_poly(p, np.polyval(c, p), 2).coefficients, c, rtol=1e-9)
    a, b = paper.value("ch4.force_blocked")
    np.testing.assert_allclose(fit_exp(p, a * np.exp(b * p)).coefficients, [a, b], rtol=1e-6)
    np.testing.assert_allclose(
        fit_exp(p, -3 * np.exp(-0.02 * p)).coefficients, [-3, -0.02], rtol=1e-6
    )
    # quadratic y = 1 + p²/10 + d (d orthogonal to 1, p, p² on p = 0..4): g(p) = 2θ₂p + θ₁ → se² = [2p, 1]Σ[2p, 1]ᵀ
    p5 = np.arange(5.0)
    f = fit_poly(p5, 1 + p5**2 / 10 + np.array([1, -4, 6, -4, 1.0]), 2)
    c = f.cov
    assert f.derivative_stderr([2.0])[0] == pytest.approx(
        math.sqrt(16 * c[0, 0] + 8 * c[0, 1] + c[1, 1])
    )
    # exp: g = a·b·e^(bp); ∂g/∂a = b·e^(bp), ∂g/∂b = a·e^(bp)(1 + bp); at p = 0: [b, a]
    fe = fit_exp(p, a * np.exp(b * p) * (1 + 0.01 * np.sin(p)))
    ce, (ae, be) = fe.cov, fe.coefficients
    assert fe.derivative_stderr([0.0])[0] == pytest.approx(
        math.sqrt(be**2 * ce[0, 0] + 2 * ae * be * ce[0, 1] + ae**2 * ce[1, 1]), rel=1e-9
    )


def test_select_model_cubic_and_exp():
    rng = np.random.default_rng(7)
    p = np.repeat(np.arange(0, 61, 2.0), 5)
    y = 0.0005 * p**3 - 0.02 * p**2 + 1.2 * p + rng.normal(0, 0.5, p.size)
    f, table = select_model(p, y)
    assert (f.model, f.degree) == ("poly", 3)
    assert table["chosen"].sum() == 1 and table.loc[table["chosen"], "degree"].iloc[0] == 3
    # within 4 standard errors of the truth
    assert np.all(np.abs(f.coefficients - [0.0005, -0.02, 1.2, 0]) < 4 * f.stderr())
    y = 0.4619 * np.exp(0.03763 * np.repeat(np.linspace(0, 165, 34), 5))
    p = np.repeat(np.linspace(0, 165, 34), 5)
    f, _ = select_model(p, y * (1 + rng.normal(0, 0.01, p.size)))
    assert f.model == "exp" and f.degree is None and "degree" not in f.to_dict()
    assert select_model(p, y, criterion="aic")[0].model == "exp"
    with pytest.raises(ValueError, match="criterion"):
        select_model(p, y, criterion="r2")
    # four pressures, two samples each: degrees 1–3 can be fitted (degree 3 needs > 4 samples at ≥ 4 pressures)
    p4 = np.repeat([0.0, 1, 2, 3], 2)
    _, small = select_model(p4, p4**2 + np.tile([0.01, -0.01], 4))
    assert small.loc[small.model == "poly", "degree"].tolist() == [1, 2, 3]
    with pytest.raises(
        ValueError, match=r"select_model: 2 distinct pressure step\(s\) \(0, 1 kPa\).*at least 3"
    ):
        select_model([0.0, 0.0, 1.0, 1.0], [0.0, 0.1, 1.0, 1.1])


def test_published_derivative_bounds_show_the_printing_errors():
    # (4.1): dΔRcf/dp = 2·0.0064p + 0.93 → at 160: 2.048 + 0.93 = 2.978; at 165: 2.112 + 0.93 = 3.042
    f = Fit.poly(paper.value("ch4.curv_free"))
    b160, b165 = derivative_bounds(f, 0, 160), derivative_bounds(f, 0, 165)
    assert (b160["min"], b160["max"], b160["p_at_max"]) == pytest.approx((0.93, 2.978, 160))
    assert b165["max"] == pytest.approx(3.042)
    # (5.2): g(0) = 0.7648 (not the constant term 0.1988);
    # g(50) = 4·4.964e-5·50³ − 3·0.002687·50² + 2·0.05297·50 + 0.7648 = 24.82 − 20.1525 + 5.297 + 0.7648 = 10.7293
    b = derivative_bounds(Fit.poly(paper.value("ch5.curv_free")), 0, 50)
    assert (b["min"], b["p_at_min"], b["max"], b["p_at_max"]) == pytest.approx(
        (0.7648, 0, 10.7293, 50)
    )
    # (4.2): d/dp 0.4619 e^(0.03763p) = 0.017381 e^(0.03763p); at 165: 0.017381·e^6.20895 = 0.017381·497.17 = 8.6415
    b = derivative_bounds(Fit.exp(*paper.value("ch4.force_blocked")), 0, 165)
    assert b["min"] == pytest.approx(0.017381, rel=1e-4) and b["max"] == pytest.approx(
        8.6415, rel=1e-4
    )


def test_interior_extremum_found_at_critical_point():
    # ΔR = p³ − 6p² + 20p → g = 3p² − 12p + 20, g'' root p = 2, g(2) = 12 − 24 + 20 = 8; grid [0, 1.5, 3] misses it
    b = derivative_bounds(Fit.poly([1, -6, 20, 0]), 0, 3, n_grid=3)
    assert (b["min"], b["p_at_min"]) == pytest.approx((8, 2))
    assert (b["max"], b["p_at_max"]) == pytest.approx((20, 0))
    with pytest.raises(ValueError, match="p_min < p_max"):
        derivative_bounds(Fit.poly([1, 0]), 3, 3)


def test_monotonic_range():
    # ΔR = p³/3 − 3p² + 8p → g = (p − 2)(p − 4): positive on [0, 2) and (4, ∞)
    f = Fit.poly([1 / 3, -3, 8, 0])
    assert monotonic_range(f, 0, 10) == pytest.approx((4, 10))
    assert monotonic_range(f, 0, 5) == pytest.approx((0, 2))
    assert monotonic_range(Fit.poly([-1, 0]), 0, 5) is None
    assert monotonic_range(Fit.exp(0.4619, 0.03763), 0, 165) == (0, 165)
    # (5.4) tube: g(25) = −0.084 < 0, g(30) = +0.222 > 0 (by hand) → the range starts in (25, 30)
    tube = Fit.poly(paper.value("ch5.curv_blocked_tube"))
    lo, hi = monotonic_range(tube, 0, 50)
    assert 25 < lo < 30 and hi == 50 and abs(tube.derivative(lo)) < 1e-9


def test_lyapunov_linear_map_analytic():
    # ΔR = 2p, ref 10, K = 0.5: ė = 2ṗ = −K·2·e → e(t) = −10·e^(−t); e(2) = −1.35335
    f = Fit.poly([2.0, 0.0])
    df = lyapunov_i_control(f, 10.0, 0.5, p0=0.0, t_end=4.0, n_t=401)
    assert df["e_kohm"].iloc[200] == pytest.approx(-10 * math.exp(-2), rel=1e-6)
    assert df["dV_dt"].iloc[200] == pytest.approx(
        -100 * math.exp(-4), rel=3e-6
    )  # (3.4): −K·2·e² = −e² at t = 2
    assert (df["dV_dt"] <= 0).all() and (np.diff(df["V"]) <= 1e-12).all()
    np.testing.assert_allclose(
        df["dV_dt"].iloc[1:-1], df["dV_dt_numeric"].iloc[1:-1], rtol=2e-3, atol=1e-3
    )
    sat = lyapunov_i_control(f, 10.0, 0.5, p0=0.0, t_end=10.0, p_bounds=(0, 3))
    assert sat["p_kpa"].max() == pytest.approx(3) and sat["dV_dt"].iloc[-1] == 0
    with pytest.raises(ValueError, match="K > 0"):
        lyapunov_i_control(f, 1.0, 0.0, 0.0, 1.0)


def test_lyapunov_fails_where_the_map_decreases():
    # (5.4) tube: ΔR falls for p < 26.7, so driving p up from 0 towards ΔR_ref = 10 raises V there
    tube = Fit.poly(paper.value("ch5.curv_blocked_tube"))
    df = lyapunov_i_control(tube, 10.0, 0.5, p0=0.0, t_end=20.0, p_bounds=(0, 50))
    assert df["dV_dt"].max() > 0 and df["V"].iloc[5] > df["V"].iloc[0]


def test_sampled_i_gain_bound():
    # (4.8) bounds with h = 0.2 s: K_max = 2/(0.2 · 3.042) = 3.28731
    bounds = dict(p_min=0, p_max=165, min=0.93, max=3.042, p_at_min=0, p_at_max=165)
    assert max_stable_i_gain(bounds, 0.2) == pytest.approx(3.28731, rel=1e-5)
    # linear map g = 2, h = 0.2 → K_max = 5: factor 1 − K·h·g = −0.96 (K = 4.9) converges, −1.04 (K = 5.1) diverges
    f = Fit.poly([2.0, 0.0])
    assert max_stable_i_gain(derivative_bounds(f, 0, 10), 0.2) == pytest.approx(5)
    ok = sampled_i_control(f, 10.0, 4.9, 0.2, 0.0, 201)
    bad = sampled_i_control(f, 10.0, 5.1, 0.2, 0.0, 201)
    assert abs(ok["e_kohm"].iloc[-1]) == pytest.approx(10 * 0.96**200, rel=1e-6)
    assert abs(bad["e_kohm"].iloc[-1]) == pytest.approx(10 * 1.04**200, rel=1e-6)
    with pytest.raises(ValueError, match=r"not > 0 on \[0, 50\].*monotonic"):
        max_stable_i_gain(
            derivative_bounds(Fit.poly(paper.value("ch5.curv_blocked_tube")), 0, 50), 0.2
        )
    with pytest.raises(ValueError, match="sample time"):
        max_stable_i_gain(bounds, 0.0)


def test_bad_fit_input():
    with pytest.raises(ValueError, match="differ in length"):
        fit_poly([0, 1, 2], [0, 1], 1)
    with pytest.raises(ValueError, match="more than 4 samples"):
        fit_poly([0, 1, 2, 3], [0, 1, 2, 3], 3)
    with pytest.raises(ValueError, match="integer ≥ 1"):
        fit_poly([0, 1, 2], [0, 1, 2], 0)
    with pytest.raises(ValueError, match="finite"):
        fit_poly([0, 1, np.nan], [0, 1, 2], 1)
    with pytest.raises(ValueError, match="no covariance"):
        Fit.poly([1, 0]).band([1.0])
    with pytest.raises(ValueError, match="expected one of"):
        Fit("spline", np.array([1.0]))


def test_label():
    assert (
        Fit.poly(paper.value("ch5.curv_blocked_tube")).label()
        == "2.27e-05p⁴ − 0.001145p³ + 0.02184p² − 0.4481p + 0.2213"
    )
    assert Fit.exp(0.4619, 0.03763).label() == "0.4619·e^(0.03763p)"


def test_scheffe_factor_large_sample_limit():
    # k·F(k, ∞) is χ²_k; for k = 2 the 99.9 % quantile is −2·ln(0.001) = 13.8155 → sqrt = 3.71692
    f = Fit("poly", np.array([1.0, 0.0]), cov=np.eye(2), n=10**7)
    assert f.scheffe_factor(0.999) == pytest.approx(3.71692, rel=1e-4)
    # and the mean-curve s.e. with Σ = I at p = 3: sqrt(3² + 1²) = 3.16228
    assert f.mean_stderr([3.0])[0] == pytest.approx(3.16228, rel=1e-5)


def test_decreasing_sensor_carries_its_sign_through_the_lyapunov_loop_and_the_gain():
    """ΔR = −(0.01p² + 0.5p): the slope is −0.5 … −1.5 on [0, 50]; the sign flips the I-law."""
    p = np.repeat(np.arange(0, 51, 5.0), 6)
    y = -(0.01 * p**2 + 0.5 * p) + np.random.default_rng(3).normal(0, 0.05, p.size)
    fit = fit_poly(p, y, 2)
    assert sensor_sign(fit) == -1
    assert monotonic_range(fit, 0, 50) is None and monotonic_range(fit, 0, 50, sign=-1) == (
        0.0,
        50.0,
    )
    b = derivative_bounds(fit, 0, 50)
    with pytest.raises(ValueError, match="monotonically increasing"):
        max_stable_i_gain(b, 0.2)
    assert max_stable_i_gain(b, 0.2, sign=-1) == pytest.approx(
        2 / (0.2 * 1.5), rel=0.03
    )  # 2/(h·|g|max)
    run = lyapunov_i_control(
        fit, float(fit(40.0)), 0.5, p0=0.0, t_end=20.0, p_bounds=(0, 50), sign=-1
    )
    assert run["dV_dt"].max() <= 1e-12 and abs(run["e_kohm"].iloc[-1]) < 1e-3 * abs(
        run["e_kohm"].iloc[0]
    )
    wrong = lyapunov_i_control(fit, float(fit(40.0)), 0.5, p0=0.0, t_end=20.0, p_bounds=(0, 50))
    assert abs(wrong["e_kohm"].iloc[-1]) >= abs(
        wrong["e_kohm"].iloc[0]
    )  # without the sign it runs away
    with pytest.raises(ValueError, match="sign"):
        monotonic_range(fit, 0, 50, sign=0)


def test_gain_from_the_slope_confidence_bound_is_below_the_nominal_one():
    rng = np.random.default_rng(5)
    p = np.repeat(np.arange(0, 51, 5.0), 5)
    y = 0.01 * p**2 + 0.5 * p + rng.normal(0, 0.3, p.size)
    fit = fit_poly(p, y, 2)
    g = i_gain_bound(fit, 0.2, level=0.95)
    truth = 2 / (0.2 * 1.5)  # true g_max = 0.5 + 0.02·50
    assert g["K_max"] == pytest.approx(
        max_stable_i_gain(derivative_bounds(fit, 0, 50), 0.2), rel=1e-3
    )
    assert g["K_max_lower"] < g["K_max"] and g["K_max_lower"] < truth * 1.02
    se = fit.derivative_stderr([50.0])[0]
    assert g["g_max_upper"] == pytest.approx(
        fit.derivative(50.0) + 1.66 * se, rel=0.01
    )  # t₀.₉₅ with 52 dof ≈ 1.675


def test_flat_relation_is_flagged_and_gets_no_gain():
    rng = np.random.default_rng(8)
    p = np.repeat(np.arange(0, 51, 5.0), 8)
    noise = fit_poly(p, 80 + rng.normal(0, 0.05, p.size) - 80, 1)
    flat, p_value = is_flat(noise)
    assert flat and p_value > 0.01
    g = i_gain_bound(noise, 0.2)
    assert g["flat"] and g["K_max"] is None and g["K_max_lower"] is None
    slope = fit_poly(p, 0.02 * p + rng.normal(0, 0.05, p.size), 1)
    assert is_flat(slope) == (False, pytest.approx(0.0, abs=1e-6))


def test_relation_short_forms_give_the_one_relation_type():
    # ΔR = 2p + 1 and 0.5·e^(0.1p), by hand: at p = 10, 21 kΩ and 0.5·e ≈ 1.35914 kΩ
    line = relation([2.0, 1.0], source="by hand")
    assert isinstance(line, Fit) and line.source == "by hand" and relation(line) is line
    assert isinstance(line(10.0), float) and line(10.0) == pytest.approx(21.0, abs=1e-12)
    assert line(np.array([0.0, 1.0])) == pytest.approx([1.0, 3.0], abs=1e-12)
    e = relation(("exp", 0.5, 0.1))
    assert e.model == "exp" and e(10.0) == pytest.approx(0.5 * math.e, rel=1e-12)
    assert e.derivative(10.0) == pytest.approx(0.05 * math.e, rel=1e-12)
    assert e.inverse(0.5 * math.e, 0.0, 50.0) == pytest.approx(10.0, abs=1e-8)
    assert line.inverse(-5.0, 0.0, 50.0) == 0.0  # clipped to the ends
    assert line.inverse(500.0, 0.0, 50.0) == 50.0
    with pytest.raises(ValueError, match="relation"):
        relation([[1.0, 2.0]])
    with pytest.raises(ValueError, match="relation"):
        relation(["a", "b"])
