"""kinesthetic.ident.sysid: PRBS, ARX least squares, order sweep, fit %, residual tests, bad input."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import scipy.signal as sig

from kinesthetic.ident import sysid

A7 = np.array([1.0, -0.4305, 0.04118])  # Eq. (7.10)
B7 = np.array([26.85, -0.2633])  # Eq. (7.11)


def simulate_arx(A, B, u, sigma, rng, delay=1):
    """y with A y = B u + e (B for z^-delay …) via scipy.signal.lfilter — independent of sysid."""
    num = np.concatenate([np.zeros(delay), B])
    return sig.lfilter(num, A, u) + sig.lfilter([1.0], A, rng.normal(0.0, sigma, len(u)))


def ch7_record(seed, n=2000, sigma=2.0):
    rng = np.random.default_rng(seed)
    u = sysid.prbs(n, 27.5, 19.0, rng=rng)
    return simulate_arx(A7, B7, u, sigma, rng), u


# --- PRBS --------------------------------------------------------------------------------
def test_prbs_levels_flip_rate_and_seed():
    u = sysid.prbs(20000, 27.5, 19.0, rng=np.random.default_rng(1))
    assert set(np.unique(u)) == {8.5, 46.5}
    rate = np.mean(np.diff(u) != 0)
    assert abs(rate - 0.5) < 3 * np.sqrt(0.25 / 20000)
    u2 = sysid.prbs(20000, 27.5, 19.0, p_flip=0.1, rng=np.random.default_rng(1))
    assert abs(np.mean(np.diff(u2) != 0) - 0.1) < 3 * np.sqrt(0.09 / 20000)
    np.testing.assert_array_equal(u, sysid.prbs(20000, 27.5, 19.0, rng=np.random.default_rng(1)))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rng": None}, "seeded"),
        ({"p_flip": 0.0}, "p_flip"),
        ({"amplitude": 0.0}, "amplitude"),
        ({"n": 0}, "n="),
    ],
)
def test_prbs_bad_arguments(kwargs, match):
    args = {"n": 10, "bias": 1.0, "amplitude": 1.0, "rng": np.random.default_rng(0), **kwargs}
    with pytest.raises(ValueError, match=match):
        sysid.prbs(**args)


# --- least squares -----------------------------------------------------------------------
def test_noise_free_data_give_the_exact_parameters():
    rng = np.random.default_rng(3)
    u = sysid.prbs(200, 27.5, 19.0, rng=rng)
    y = simulate_arx(A7, B7, u, 0.0, rng)
    model = sysid.fit_arx(y, u, 2, dt=0.15)
    np.testing.assert_allclose(model.A, A7, atol=1e-10)
    np.testing.assert_allclose(model.B, B7, atol=1e-9)
    assert model.dt == 0.15 and model.sse < 1e-12
    np.testing.assert_allclose(model.predict(y, u), y, atol=1e-9)
    np.testing.assert_allclose(model.simulate(u, y[:2]), y, atol=1e-8)


def test_normal_equations_of_eq_3_14_agree():
    y, u = ch7_record(0)
    phi = np.column_stack([-y[1:-1], -y[:-2], u[1:-1], u[:-2]])  # φ(k) of Eq. (7.7), k = 2…N−1
    theta = np.linalg.solve(phi.T @ phi, phi.T @ y[2:])
    model = sysid.fit_arx(y, u, 2)
    np.testing.assert_allclose(model.theta, theta, rtol=1e-8)
    sigma2 = np.sum((y[2:] - phi @ theta) ** 2) / (len(y) - 2 - 4)
    np.testing.assert_allclose(
        model.param_std, np.sqrt(np.diag(sigma2 * np.linalg.inv(phi.T @ phi))), rtol=1e-6
    )


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_known_system_recovered_within_three_standard_errors(seed):
    y, u = ch7_record(seed)
    model = sysid.fit_arx(y, u, 2, dt=0.15)
    truth = np.concatenate([A7[1:], B7])
    assert np.all(np.abs(model.theta - truth) < 3 * model.param_std)


def test_standard_errors_match_monte_carlo_spread():
    rng = np.random.default_rng(10)
    u = sysid.prbs(2000, 27.5, 19.0, rng=rng)
    estimates, stds = [], []
    for _ in range(200):
        y = simulate_arx(A7, B7, u, 2.0, rng)
        model = sysid.fit_arx(y, u, 2)
        estimates.append(model.theta)
        stds.append(model.param_std)
    spread = np.std(estimates, axis=0, ddof=1)
    # the sample std of 200 draws has a relative error of ≈ 1/√400 = 5 %; allow 20 %
    np.testing.assert_allclose(spread, np.mean(stds, axis=0), rtol=0.2)
    np.testing.assert_allclose(
        np.mean(estimates, axis=0),
        np.concatenate([A7[1:], B7]),
        atol=4 * np.max(spread) / np.sqrt(200) * 3,
    )


def test_transfer_function_dc_gain_and_delay():
    y, u = ch7_record(0)
    model = sysid.fit_arx(y, u, 2, dt=0.15)
    G = model.to_tf()
    assert G.dt == 0.15
    np.testing.assert_allclose(np.ravel(G.den[0][0]), model.A)
    np.testing.assert_allclose(np.ravel(G.num[0][0]), model.B)
    # true DC gain ΣB/ΣA = 26.5867/0.61068 = 43.536
    assert model.dcgain() == pytest.approx(26.5867 / 0.61068, rel=1e-3)
    rng = np.random.default_rng(4)
    u2 = sysid.prbs(3000, 0.0, 1.0, rng=rng)
    y2 = simulate_arx([1.0, -0.7], [2.0, 1.0], u2, 0.01, rng, delay=2)
    m2 = sysid.fit_arx(y2, u2, 1, m=2, delay=2)
    assert m2.B[0] == 0.0 and len(m2.B) == 3
    np.testing.assert_allclose(m2.B[1:], [2.0, 1.0], atol=5e-3)
    np.testing.assert_allclose(np.ravel(m2.to_tf().num[0][0]), [2.0, 1.0], atol=5e-3)


# --- order sweep --------------------------------------------------------------------------
SYSTEMS = {
    1: ([1.0, -0.8], [1.0]),
    2: (A7, B7),
    3: (np.real(np.poly([0.8, 0.5 + 0.4j, 0.5 - 0.4j])), [1.0, 0.5, 0.25]),
}


@pytest.mark.parametrize("order", [1, 2, 3])
def test_sweep_selects_the_true_order(order):
    A, B = SYSTEMS[order]
    rng = np.random.default_rng(100 + order)
    u = sysid.prbs(3000, 1.0, 1.0, rng=rng)
    y = simulate_arx(A, B, u, 0.05 * np.std(sig.lfilter(np.r_[0, B], A, u)), rng)
    sweep = sysid.order_sweep(y, u, 6)
    assert sweep.selected_order == order and sweep.stopped
    assert sweep.table["improvement"].iloc[order - 1] > 0.01 or order == 1
    assert sweep.by_criterion["mdl"] == order
    assert list(sweep.table["n"]) == [1, 2, 3, 4, 5, 6]
    assert all(m.n_eq == sweep.models[1].n_eq for m in sweep.models.values())


def test_autoregressive_sweep_of_a_damped_oscillation():
    # free decay of a damped oscillator: y(k) = 2 r cos(w) y(k-1) - r^2 y(k-2) + noise
    r, w = 0.9, 0.6
    rng = np.random.default_rng(7)
    y = sig.lfilter([1.0], [1.0, -2 * r * np.cos(w), r * r], np.r_[10.0, np.zeros(299)])
    y = y + rng.normal(0, 0.01, 300)
    assert sysid.order_sweep(y, None, 5).selected_order > 2  # output noise: the SSE rule over-fits
    sweep = sysid.order_sweep(y, None, 5, rule="variance")
    assert sweep.selected_order == 2 and sweep.table["unexplained_pct"].iloc[1] < 0.1
    np.testing.assert_allclose(np.abs(np.roots(sweep.selected.A)), [r, r], atol=0.01)


# --- fit % and residual tests ---------------------------------------------------------------
def test_fit_percent_hand_values():
    y = np.array([1.0, 2.0, 3.0, 4.0])
    assert sysid.fit_percent(y, y) == 100.0
    assert sysid.fit_percent(y, np.full(4, 2.5)) == pytest.approx(0.0)
    # ‖y − ŷ‖ = 1, ‖y − ȳ‖ = √5
    assert sysid.fit_percent(y, y + np.array([1.0, 0, 0, 0])) == pytest.approx(
        100 * (1 - 1 / np.sqrt(5))
    )
    assert sysid.fit_percent(np.r_[99.0, y], np.r_[0.0, y], skip=1) == 100.0


def test_residual_tests_pass_for_true_order_and_cross_fails_under_ordered():
    y, u = ch7_record(0)
    good = sysid.fit_arx(y, u, 2)
    e = good.residuals(y, u)
    assert sysid.whiteness_test(e).passed
    assert sysid.cross_correlation_test(e, u[2:]).passed
    low = sysid.fit_arx(y, u, 1)
    e1 = low.residuals(y, u)
    cross = sysid.cross_correlation_test(e1, u[1:])
    assert not cross.passed and np.max(np.abs(cross.corr)) > 10 * cross.bound
    assert cross.bound == pytest.approx(2.5758 / np.sqrt(len(e1)), rel=1e-4)


def test_whiteness_detects_coloured_residuals():
    rng = np.random.default_rng(5)
    e = sig.lfilter([1.0], [1.0, -0.5], rng.normal(size=2000))
    test = sysid.whiteness_test(e)
    assert not test.passed and test.corr[0] == pytest.approx(0.5, abs=0.06)


# --- bad input ----------------------------------------------------------------------------
def test_bad_input_errors():
    y, u = ch7_record(0, n=200)
    bad = y.copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite value at sample 7"):
        sysid.fit_arx(bad, u, 2)
    with pytest.raises(ValueError, match="mismatched lengths"):
        sysid.fit_arx(y, u[:-1], 2)
    with pytest.raises(ValueError, match="too few samples"):
        sysid.fit_arx(y[:8], u[:8], 3)
    with pytest.raises(ValueError, match="constant"):
        sysid.fit_arx(y, np.full(200, 27.5), 2)
    k = np.arange(200)
    sine = np.sin(0.3 * k)
    ys = sig.lfilter([0, 26.85, -0.2633], A7, sine)
    with pytest.raises(ValueError, match="not persistently exciting"):
        sysid.fit_arx(ys, sine, 3)
    t = 0.15 * k
    t[50] += 0.05
    with pytest.raises(ValueError, match="non-uniform sample time"):
        sysid.fit_arx(y, u, 2, dt=t)
    with pytest.raises(ValueError, match="order"):
        sysid.fit_arx(y, u, 0)
    with pytest.raises(ValueError, match="delay"):
        sysid.fit_arx(y, u, 2, delay=0)
    with pytest.raises(ValueError, match="mismatched lengths"):
        sysid.order_sweep(y, u[:-3], 4)
    with pytest.raises(ValueError, match="max_order"):
        sysid.order_sweep(y, u, 1)
    with pytest.raises(ValueError, match="rule"):
        sysid.order_sweep(y, u, 3, rule="aic")


def test_time_stamps_give_the_sample_period():
    y, u = ch7_record(0, n=300)
    assert sysid.fit_arx(y, u, 2, dt=0.15 * np.arange(300)).dt == pytest.approx(0.15)


def test_simulation_with_a_delay_follows_the_difference_equation_by_hand():
    """ŷ(k) = −a1 ŷ(k−1) − a2 ŷ(k−2) + b1 u(k−3) + b2 u(k−4) (nk = 3) from the measured first samples."""
    rng = np.random.default_rng(12)
    u = rng.choice([0.0, 2.0], 60)
    m = sysid.ArxModel(
        A=np.array([1.0, -1.2, 0.35]),
        B=np.array([0.0, 0.0, 0.4, -0.1]),
        dt=0.1,
        delay=3,
        m=2,
        param_std=np.ones(4),
        cov=np.eye(4),
        sse=1.0,
        n_eq=50,
    )
    y0 = np.array([0.3, -0.2, 0.1, 0.5])
    y = np.zeros(60)
    y[:4] = y0
    for k in range(4, 60):
        y[k] = 1.2 * y[k - 1] - 0.35 * y[k - 2] + 0.4 * u[k - 3] - 0.1 * u[k - 4]
    np.testing.assert_allclose(m.simulate(u, y0), y, rtol=1e-12, atol=1e-12)


def test_arx_tf_and_dcgain_are_the_one_conversion():
    # Eq. (7.10)-(7.11): G(1) = (26.85 - 0.2633) / (1 - 0.4305 + 0.04118) = 26.5867 / 0.61068
    A, B = [1.0, -0.4305, 0.04118], [26.85, -0.2633]
    g = sysid.arx_tf(A, B, 0.15)
    assert abs(sysid.arx_dcgain(A, B) - 43.5362) < 1e-3
    assert abs(float(ct.dcgain(g)) - 43.5362) < 1e-3
    assert g.dt == 0.15 and np.allclose(g.num[0][0], [26.85, -0.2633], atol=1e-12)
    # m > n: both polynomials are multiplied by z^3; leading zeros of B (a delay) are dropped
    g3 = sysid.arx_tf([1.0, -0.5], [0.0, 1.0, 0.5], 0.1)
    assert np.allclose(g3.num[0][0], [1.0, 0.5], atol=1e-12)
    assert np.allclose(g3.den[0][0], [1.0, -0.5, 0.0, 0.0], atol=1e-12)
