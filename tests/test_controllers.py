"""Controllers: difference equations against python-control and hand computation, anti-windup."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from kinesthetic.control.controllers import (
    DiscreteController,
    SaveFreezeRestore,
    curvature_controller_s,
    discretize,
    force_controller_s,
    forward_gains,
)


def test_double_integrator_coefficients_and_impulse_response_by_hand():
    K, zc = 0.07, 0.955
    c = DiscreteController.double_integrator(K, zc, 0.2)
    np.testing.assert_allclose(c.num, [0.0, K, -K * zc])
    np.testing.assert_allclose(c.den, [1.0, -2.0, 1.0])
    # impulse response of K z^-1 (1 - zc z^-1)/(1 - z^-1)^2 : h(0)=0, h(k) = K (k - zc (k - 1))
    u = [c.step(1.0 if k == 0 else 0.0) for k in range(8)]
    expected = [0.0] + [K * (k - zc * (k - 1)) for k in range(1, 8)]
    np.testing.assert_allclose(u, expected, atol=1e-12)


def test_two_zero_form_with_gain_scale_of_eq_7_14():
    c = DiscreteController.double_integrator(0.25, [0.35, 0.85], 0.15, gain_scale=0.15)
    np.testing.assert_allclose(c.num, 0.25 * 0.15 * np.array([1.0, -1.2, 0.2975]))
    # p(k) = 2p(k-1) - p(k-2) + b h N Kc with b = e(k) - 1.2 e(k-1) + 0.2975 e(k-2)
    rng = np.random.default_rng(1)
    e = rng.normal(size=30)
    p = np.zeros(32)
    for k in range(30):
        b = e[k] - 1.2 * (e[k - 1] if k >= 1 else 0) + 0.2975 * (e[k - 2] if k >= 2 else 0)
        p[k + 2] = 2 * p[k + 1] - p[k] + b * 0.15 * 0.25
    np.testing.assert_allclose([c.step(x) for x in e], p[2:], atol=1e-12)


def test_unsaturated_stepping_equals_python_control_forced_response():
    c = DiscreteController([1.3, -0.4, 0.1], [2.0, -1.0, 0.3], 0.05)
    rng = np.random.default_rng(0)
    e = rng.normal(size=50)
    ours = np.array([c.step(x) for x in e])
    t = np.arange(50) * 0.05
    ref = ct.forced_response(c.transfer_function(), timepts=t, inputs=e).outputs
    np.testing.assert_allclose(ours, ref, atol=1e-10)
    assert c.den[0] == 1.0  # normalised monic


def _static_loop(ctrl, g, refs):
    """Static plant sampled as in kinesthetic.control.loop: y(k+1) = g·u(k); returns errors and commands."""
    y, errs, us = 0.0, [], []
    for r in refs:
        e = r - y
        u = ctrl.step(e)
        errs.append(e)
        us.append(u)
        y = g * u
    return np.array(errs), np.array(us)


def test_double_integrator_tracks_a_ramp_with_zero_steady_state_error():
    # char. poly z(z-1)^2 + K g (z - zc) with K g = 0.2, zc = 0.8: max |root| = 0.929 (stable)
    c = DiscreteController.double_integrator(0.1, 0.8, 0.1)
    refs = 3.0 * np.arange(400) * 0.1  # ramp 3 units/s
    e, _ = _static_loop(c, 2.0, refs)
    assert abs(e[-1]) < 1e-6
    assert np.max(np.abs(e[10:])) < 3.0 * 0.1 * 3  # bounded transient


def test_antiwindup_keeps_command_bounded_and_recovers_but_windup_does_not():
    refs = np.concatenate(
        [np.full(100, 30.0), np.full(100, 5.0)]
    )  # 30 unreachable with u <= 10, g = 2
    aw = DiscreteController.double_integrator(0.1, 0.8, 0.1, u_min=0.0, u_max=10.0)
    nw = DiscreteController.double_integrator(
        0.1, 0.8, 0.1, u_min=0.0, u_max=10.0, antiwindup=False
    )
    e_aw, u_aw = _static_loop(aw, 2.0, refs)
    e_nw, u_nw = _static_loop(nw, 2.0, refs)
    assert u_aw.max() <= 10.0 and u_aw.min() >= 0.0
    assert np.all(np.abs(aw._u) <= 10.0)  # the history holds clamped values only
    # with anti-windup the loop is back on the reachable reference: |e| < 0.05 from 8.5 s on
    assert np.max(np.abs(e_aw[185:])) < 0.05
    # without it the integrators wound up during the 100 saturated samples: still saturated long after
    assert np.sum(u_nw[100:] == 10.0) > 50
    assert np.max(np.abs(e_nw[180:])) > 1.0


def test_forward_discretisation_matches_hand_substitution_and_zoh_formula():
    h = 0.2
    Dc = curvature_controller_s(50.0, 2.0)
    fwd = discretize(Dc, h, "forward")
    K, zd = forward_gains(50.0, 2.0, h)
    assert (K, zd) == pytest.approx((10.0, 0.6))
    np.testing.assert_allclose(fwd.num, [0.0, K, -K * zd], atol=1e-12)
    # ZOH: K' = Kc h (1 + a), z' = (1 - a)/(1 + a), a = zc h / 2
    a = 2.0 * h / 2
    zoh = discretize(Dc, h, "zoh")
    np.testing.assert_allclose(
        zoh.num, [0.0, 50 * h * (1 + a), -50 * h * (1 + a) * (1 - a) / (1 + a)], atol=1e-9
    )
    # Ch. 5's printed pair read back to continuous: Kc = 0.07/0.2 = 0.35, zc = (1 - 0.955)/0.2 = 0.225
    back = discretize(curvature_controller_s(0.35, 0.225), 0.2, "forward")
    np.testing.assert_allclose(back.num, [0.0, 0.07, -0.07 * 0.955], atol=1e-12)


def test_force_controller_forward_form():
    c = discretize(force_controller_s(50.0, 5.0), 0.001, "forward")
    np.testing.assert_allclose(c.num, [50.0, -50.0 * (1 - 5.0 * 0.001)], atol=1e-9)
    np.testing.assert_allclose(c.den, [1.0, -1.0])


def test_reset_rests_at_u0():
    c = DiscreteController.double_integrator(0.1, 0.9, 0.2)
    c.reset(12.0)
    assert [c.step(0.0) for _ in range(5)] == pytest.approx([12.0] * 5)


def test_save_freeze_restore_rule():
    inner = DiscreteController.double_integrator(1.0, 0.5, 0.05)
    c = SaveFreezeRestore(inner, save_below=0.25)
    c.reset(1.0)
    u1 = c.step(0.1)  # small error: stepped, saved
    assert c.saved_u == pytest.approx(u1)
    u2 = c.step(2.0)  # large error, free: stepped, not saved
    assert c.saved_u == pytest.approx(u1)
    frozen = [c.step(5.0, contact=True) for _ in range(3)]
    assert frozen == pytest.approx([u2] * 3)  # no integration in contact
    u3 = c.step(0.0, contact=False)  # release: restore to the saved command, then step with e = 0
    assert u3 == pytest.approx(u1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(num=[1, 2, 3], den=[1, 1], dt=0.1), "improper"),
        (dict(num=[1], den=[1, -1], dt=0.0), "dt"),
        (dict(num=[1], den=[1, -1], dt=0.1, u_min=1.0, u_max=0.0), "u_min"),
        (dict(num=[1], den=[0.0], dt=0.1), "den"),
    ],
)
def test_bad_controller_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DiscreteController(**kwargs)


def test_bad_step_and_method():
    c = DiscreteController.double_integrator(0.1, 0.9, 0.2)
    with pytest.raises(ValueError, match="not finite"):
        c.step(math.nan)
    with pytest.raises(ValueError, match="method"):
        discretize(curvature_controller_s(1, 1), 0.1, "matched")
    with pytest.raises(ValueError, match="zeros"):
        DiscreteController.double_integrator(0.1, [0.1, 0.2, 0.3], 0.2)
    with pytest.raises(ValueError, match="save_below"):
        SaveFreezeRestore(c, save_below=0.0)


def test_current_error_form_is_z_times_D():
    K, zc = 0.07, 0.955
    c = DiscreteController.double_integrator(K, zc, 0.2, current_error=True)
    np.testing.assert_allclose(c.num, [K, -K * zc, 0.0])
    # p(k) = 2p(k-1) - p(k-2) + K (e(k) - zc e(k-1)): unit impulse gives K, 2K - K zc, ...
    u = [c.step(1.0 if k == 0 else 0.0) for k in range(4)]
    np.testing.assert_allclose(u, [K, 2 * K - K * zc, 3 * K - 2 * K * zc, 4 * K - 3 * K * zc])
    with pytest.raises(ValueError, match="one zero"):
        DiscreteController.double_integrator(K, [0.3, 0.5], 0.2, current_error=True)


def test_save_freeze_restore_hold_saved_relaxes_to_the_saved_command():
    c = SaveFreezeRestore(
        DiscreteController.double_integrator(0.1, [0.5], 0.05, u_min=0, u_max=2), hold="saved"
    )
    c.reset(0.6)
    c.step(0.1)  # |e| < 0.25: saved
    saved = c.saved_u
    c.step(1.5)  # winds up (not yet "in contact")
    assert c.inner.u_last != saved
    assert c.step(3.0, contact=True) == saved  # relax to the saved command
    assert c.step(0.0, contact=False) == pytest.approx(c.inner.u_last)
    with pytest.raises(ValueError, match="hold"):
        SaveFreezeRestore(DiscreteController.double_integrator(0.1, [0.5], 0.05), hold="first")
