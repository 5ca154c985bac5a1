"""The batched forms in kinesthetic.control give what their one-by-one forms give, bit for bit:
robustness over drawn plants (residues of all draws at once), the root-locus branches
(zplane.locus_map), step_screen's single lfilter call, and evaluate's memo of repeated designs.
The references are written here, one draw / one root / one signal at a time."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from scipy.signal import lfilter

from kinesthetic.control import design_robustness, design_spec, plant_forms, root_locus, zplane
from kinesthetic.control.design_spec import (
    mode_amplitudes,
    oscillatory,
    pole_zetas,
    record_samples,
)

A7, B7, H7 = [1.0, -0.4305, 0.04118], [26.85, -0.2633], 0.15  # Eq. (7.10)–(7.11)
REAL_A = [1.0, -0.634642, -0.379311, -0.212145, 0.0530684, 0.254510]
REAL_B = [0.0] * 21 + [0.00985702, 0.0139009, 0.0157882, 0.0148948, 0.0144596]  # nk = 22


def _trim(c):
    nz = np.flatnonzero(c)
    return c[nz[0] :]


def _screen_one(b, a, samples, dt):
    """Settling time (2 % band) and overshoot of b/a, one lfilter call per signal."""
    y = lfilter(b, a, np.ones(samples))
    t = np.arange(samples) * dt
    e = t - lfilter(b, a, t)
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(e))):
        return math.inf, math.inf
    out = np.nonzero(np.abs(y - 1.0) >= design_spec.SETTLING_BAND)[0]
    settled = 0 if out.size == 0 else out[-1] + 1
    return (math.inf if settled >= samples else settled * dt), max(0.0, (y.max() - 1.0) * 100.0)


def _robustness_one_by_one(A, B, dt, gain, zeros, spec, negligible=0.01):
    """Fractions stable / meeting the spec and the per-draw ζ, ts, overshoot, draw by draw."""
    zpoly = np.poly(zeros)
    order = max(A.shape[1] - 1, B.shape[1])  # G(z) = B(z⁻¹)/A(z⁻¹) times z^order
    rows = []
    for a_row, b_row in zip(A, B):
        n = np.concatenate([[0.0], b_row, np.zeros(order - len(b_row))])
        n = np.convolve(_trim(n), zpoly)
        d = np.convolve(np.concatenate([a_row, np.zeros(order + 1 - len(a_row))]), [1.0, -2.0, 1.0])
        n = np.concatenate([np.zeros(len(d) - len(n)), n])
        num, den = gain * n, d + gain * n
        p = np.linalg.eigvals(np.vstack([-den[1:] / den[0], np.eye(len(den) - 1)[:-1]]))
        pmax = float(np.abs(p).max())
        if not pmax < 1.0:
            rows.append((False, False, math.nan, math.nan, math.nan))
            continue
        c = np.polyval(_trim(num), p) / (np.polyval(np.polyder(den), p) * (p - 1.0))
        sel = oscillatory(p) & (mode_amplitudes(p, c) >= negligible)
        zdom = float(pole_zetas(p[sel], dt).min()) if sel.any() else 1.0
        ts, os_ = _screen_one(num, den, record_samples(pmax, dt, spec.settling_s), dt)
        ok = zdom >= spec.zeta_min and ts < spec.settling_s
        ok = ok and (spec.overshoot_pct is None or os_ <= spec.overshoot_pct)
        rows.append((True, ok, zdom, ts, os_))
    return rows


@pytest.mark.parametrize(
    "A, B, dt, zeros, scale",
    [
        (A7, B7, H7, [0.35, 0.85], 1e-4),  # the Ch. 7 ARX(2, 2), tight draws
        (A7, B7, H7, [0.9], 3e-3),  # one zero, wide draws: some unstable
        (REAL_A, REAL_B, 0.05, [-0.5, 0.985], 1e-5),  # order-28 loops with a slow pole
    ],
    ids=["ch7_two_zeros", "ch7_one_zero_wide", "realistic_nk22"],
)
def test_robustness_is_the_draw_by_draw_computation(A, B, dt, zeros, scale):
    nk = next(i for i, b in enumerate(B) if b) + 1
    n_theta = len(A) - 1 + len(B) - nk + 1
    draws = design_robustness.arx_draws(
        A, B, cov=scale * np.eye(n_theta), n_draws=40, rng=np.random.default_rng(3)
    )
    spec = design_spec.Spec(0.707, 1.5, 25.0)
    plant = plant_forms.arx_plant(A, B, dt)
    ((lo, hi),) = root_locus.stable_gain_intervals(plant, zeros)[:1]
    for gain in (lo * 1.5, math.sqrt(lo * hi), hi / 1.5):
        rob = design_robustness.robustness(*draws[:2], dt, gain, zeros, spec)
        ref = _robustness_one_by_one(*draws[:2], dt, gain, zeros, spec)
        stable = [r[0] for r in ref]
        assert rob.fraction_stable == np.mean(stable)
        assert rob.fraction_meets_spec == np.mean([r[1] for r in ref])
        for k, got in (
            (2, rob.zeta_dominant_pct),
            (3, rob.settling_s_pct),
            (4, rob.overshoot_pct_pct),
        ):
            x = np.array([r[k] for r in ref])
            x = x[np.isfinite(x)]
            want = tuple(np.percentile(x, [5, 50, 95])) if x.size else (math.nan,) * 3
            np.testing.assert_array_equal(got, want)  # NaN-aware, exact


def _locus_one_by_one(loop, gains):
    """Each row's roots (sorted) matched greedily to the nearest free branch of the previous row,
    root by root."""
    num, den = (np.trim_zeros(np.asarray(c, float), "f") for c in (loop.num[0][0], loop.den[0][0]))
    num = np.concatenate([np.zeros(len(den) - len(num)), num])
    rows = [np.sort(design_spec.char_roots(den + k * num)[0].astype(complex)) for k in gains]
    loci = [rows[0]]
    for r_n in rows[1:]:
        free, row = list(range(len(r_n))), np.zeros(len(r_n), complex)
        for r in r_n:
            row[free.pop(int(np.argmin([abs(r - loci[-1][j]) for j in free])))] = r
        loci.append(row)
    return np.array(loci)


@pytest.mark.parametrize(
    "plant, zeros",
    [
        (plant_forms.arx_plant(A7, B7, H7), [0.35, 0.85]),
        (plant_forms.arx_plant(REAL_A, REAL_B, 0.05), [0.7]),
    ],
    ids=["ch7", "realistic_nk22"],
)
def test_locus_map_branches_are_the_greedy_nearest_match(plant, zeros):
    loop = plant_forms.controller_tf(1.0, zeros, float(plant.dt)) * plant
    gains = root_locus.default_gains(plant, 300, (-6.0, 3.0))
    got, ref = zplane.locus_map(loop, gains), _locus_one_by_one(loop, gains)
    np.testing.assert_array_equal(got, ref)
    assert got.shape == (300, len(ct.poles(loop)))


def test_step_screen_is_two_lfilter_calls():
    plant = plant_forms.arx_plant(A7, B7, H7)
    n, d = plant_forms.loop_polys(plant, np.array([0.35, 0.85]))
    gain, samples = 0.012, 400
    ts, os_, iae = design_spec.step_screen(n, d, gain, samples, H7)
    b, a = gain * n, d + gain * n
    t = np.arange(samples) * H7
    assert (ts, os_) == _screen_one(b, a, samples, H7)
    assert iae == float(np.abs(t - lfilter(b, a, t)).sum() * H7)
    assert 0.0 < ts < samples * H7 and os_ > 0.0  # a settled, overshooting type-2 loop


def test_evaluate_repeats_are_copies_of_one_answer():
    plant, spec = plant_forms.arx_plant(A7, B7, H7), design_spec.Spec(0.707, 1.5)
    first = design_spec.evaluate(plant, 0.012, [0.35, 0.85], spec)
    first.poles[:] = 0.0  # a caller's change stays with that caller
    again = design_spec.evaluate(plant_forms.arx_plant(A7, B7, H7), 0.012, [0.35, 0.85], spec)
    fresh = design_spec._evaluate(plant, 0.012, (0.35, 0.85), spec)
    np.testing.assert_array_equal(again.poles, fresh.poles)
    assert again.to_dict() == fresh.to_dict() and np.abs(again.poles).max() > 0.1
    other = design_spec.evaluate(plant, 0.012, [0.35, 0.85], design_spec.Spec(0.707, 0.5))
    # the spec is part of the key: the same loop, judged against another settling bound
    assert again.violations[-1].endswith(">= 1.5 s") and other.violations[-1].endswith(">= 0.5 s")
