"""Does a design survive what it was not tuned on: the full model, the published design, gain and
phase margins, and ARX parameter draws from the identification's covariance (§3.3, §6.4.1).

Dissertation: §3.3 (least squares and its covariance), §6.3–6.4.1 (reduction, root locus).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from kinesthetic.control.design_spec import (
    Spec,
    _violations,
    char_roots,
    evaluate,
    mode_amplitudes,
    oscillatory,
    pole_zetas,
    record_samples,
    step_modes,
    step_screen,
)
from kinesthetic.control.plant_forms import check_plant, controller_tf


def check_on_full_model(
    full: ct.TransferFunction,
    gain: float,
    zeros: Sequence[float],
    spec: Spec,
    *,
    tuned_on: ct.TransferFunction | None = None,
    negligible: float = 0.01,
) -> dict:
    """A design tuned on a reduced model G'(z), checked on the full model G(z) it came from.

    The dissertation tunes on G' (§6.3–6.4.1) and runs the result on the finger; this is the
    check in between. On the full loop: stability and poles; the step-response amplitude of every
    mode (:func:`step_modes`, :func:`mode_amplitudes`); the *dominant* poles, those whose mode amplitude is at
    least ``negligible`` (default 1 % of the step, half the 2 % settling band); ζ of the dominant
    oscillatory poles and ζ over all poles; settling time, overshoot and ramp error from the full
    loop's own step response (:func:`evaluate`, so ts and overshoot include every mode). With
    ``tuned_on``: where each of its closed-loop poles went (distance to the nearest full-loop
    pole), the largest difference between the two step responses, and |G/G'| and the phase of
    G/G' at the gain crossover ω_c of Dc·G' (``ct.margin``) — where a model error moves the
    dominant poles most.

    Args:
        full: the full discrete G(z); gain, zeros: the design; spec: the specification.
        tuned_on: the reduced model the design was tuned on (optional).
        negligible: mode amplitude below which a pole is not dominant (fraction of the step).
    Returns:
        {stable, max_abs_pole, poles ([re, im]), zeta, mode_amplitude, dominant (bools),
        zeta_dominant, zeta_min_all, settling_s, overshoot_pct, ramp_error, meets_spec,
        violations[, pole_shift_max, step_max_difference, crossover_rad_s,
        gain_ratio_at_crossover, phase_diff_at_crossover_deg]}. ``meets_spec``: stable, ζ of the
        dominant poles ≥ ζ_min, ts (and overshoot) met on the full model.
    """
    check_plant(full, "full model")
    if not 0.0 < negligible < 1.0:
        raise ValueError(f"negligible={negligible!r}: expected a step fraction in (0, 1)")
    d = evaluate(full, gain, zeros, spec)
    poles, coeffs = step_modes(full, gain, zeros)
    amp = mode_amplitudes(poles, coeffs)
    zeta = pole_zetas(poles, d.dt)
    dominant = amp >= negligible
    osc = oscillatory(poles) & dominant
    zeta_dom = float(zeta[osc].min()) if osc.any() else 1.0
    viol = list(_violations(d.stable, zeta_dom, d.settling_s, d.overshoot_pct, spec))
    out = {
        "stable": d.stable,
        "max_abs_pole": d.max_abs_pole,
        "poles": [[float(p.real), float(p.imag)] for p in poles],
        "zeta": zeta.tolist(),
        "mode_amplitude": amp.tolist(),
        "dominant": dominant.tolist(),
        "negligible_amplitude": negligible,
        "zeta_dominant": zeta_dom if d.stable else math.nan,
        "zeta_min_all": d.zeta_min,
        "settling_s": d.settling_s,
        "overshoot_pct": d.overshoot_pct,
        "ramp_error": d.ramp_error,
        "meets_spec": not viol,
        "violations": viol,
    }
    if tuned_on is not None:
        r = evaluate(tuned_on, gain, zeros, spec)
        out["pole_shift_max"] = float(max(np.abs(poles - p).min() for p in r.poles))
        out["step_max_difference"] = math.nan
        if d.stable and r.stable:
            t = (
                np.arange(
                    record_samples(max(d.max_abs_pole, r.max_abs_pole), d.dt, spec.settling_s)
                )
                * d.dt
            )
            y = [
                np.squeeze(
                    ct.step_response(
                        ct.feedback(controller_tf(gain, zeros, d.dt) * g, 1), timepts=t
                    ).outputs
                )
                for g in (full, tuned_on)
            ]
            out["step_max_difference"] = float(np.abs(y[0] - y[1]).max())
        with (
            warnings.catch_warnings()
        ):  # python-control's note that it falls back to its 'frd' method
            warnings.filterwarnings(
                "ignore", message="stability_margins: Falling back", category=UserWarning
            )
            _, _, _, wc = ct.margin(controller_tf(gain, zeros, d.dt) * tuned_on)
        zc = np.exp(1j * wc * d.dt)
        out["crossover_rad_s"] = float(wc)
        out["gain_ratio_at_crossover"] = float(abs(full(zc) / tuned_on(zc)))
        out["phase_diff_at_crossover_deg"] = float(np.degrees(np.angle(full(zc) / tuned_on(zc))))
    return out


def check_published(plant: ct.TransferFunction, gain: float, zeros: Sequence[float]) -> dict:
    """A published design checked as printed and with the gain times h (Eq. 7.14, N = 1).

    Eq. (7.14) implements the controller as p(k) = 2p(k−1) − p(k−2) + b·h·N·Kc, i.e. with
    the effective gain Kc·h·N; this returns both readings so the notebook can show which one
    is self-consistent.

    Returns:
        {gain, zeros, poles ([re, im]), max_abs_pole, zeta (per pole), zeta_min, stable,
        settling_s, overshoot_pct, gain_times_h: {same keys}}.

    Dissertation: §6.4.1 Eq. (6.14)–(6.15), §7.5.1 Eq. (7.13)–(7.14).
    """
    check_plant(plant)
    out = {}
    for key, k in (("printed", float(gain)), ("gain_times_h", float(gain) * float(plant.dt))):
        d = evaluate(plant, k, zeros)
        out[key] = {
            "gain": k,
            "zeros": list(d.zeros),
            "poles": d.to_dict()["poles"],
            "max_abs_pole": d.max_abs_pole,
            "zeta": d.to_dict()["zeta"],
            "zeta_min": d.zeta_min,
            "stable": d.stable,
            "settling_s": d.settling_s,
            "overshoot_pct": d.overshoot_pct,
        }
    res = out["printed"]
    res["gain_times_h"] = out["gain_times_h"]
    return res


# --------------------------------------------------------------------------------------
# margins and robustness
# --------------------------------------------------------------------------------------
def margins(plant: ct.TransferFunction, gain: float, zeros: Sequence[float]) -> dict:
    """Gain and phase margins of the loop L = Dc·G by ``control.stability_margins(returnall=True)``.

    A type-2 loop starts at −180° phase, so python-control reports a spurious gain margin of
    about 1e-9 at ω → 0 (python-control 0.10): crossings with a gain margin below 1e-6 are
    dropped. ``gain_margin_up`` is the smallest margin above 1 (the factor by which Kc may grow),
    ``gain_margin_down`` the largest below 1 (a conditionally stable loop: the factor it may
    shrink to; None when the loop has no lower limit), ``phase_margin_deg`` the smallest phase
    margin over the gain crossovers (None when |L| never crosses 1).

    Dissertation: §6.4.1 (root locus).
    """
    check_plant(plant)
    L = controller_tf(gain, zeros, float(plant.dt)) * plant
    with warnings.catch_warnings():  # python-control's note that it falls back to its 'frd' method
        warnings.filterwarnings(
            "ignore", message="stability_margins: Falling back", category=UserWarning
        )
        gm, pm, _, wpc, wgc, _ = ct.stability_margins(L, returnall=True)
    gm, wpc = np.atleast_1d(gm).astype(float), np.atleast_1d(wpc).astype(float)
    keep = np.isfinite(gm) & (gm > 1e-6)
    up, down = gm[keep & (gm > 1.0)], gm[keep & (gm < 1.0)]
    pm = np.atleast_1d(pm).astype(float)
    pm = pm[np.isfinite(pm)]
    i_up = int(np.argmin(np.where(keep & (gm > 1.0), gm, np.inf))) if up.size else None
    return {
        "gain_margin_up": float(up.min()) if up.size else None,
        "gain_margin_up_db": float(20 * np.log10(up.min())) if up.size else None,
        "phase_crossover_rad_s": float(wpc[i_up]) if i_up is not None else None,
        "gain_margin_down": float(down.max()) if down.size else None,
        "phase_margin_deg": float(pm[np.argmin(np.abs(pm))]) if pm.size else None,
        "gain_crossover_rad_s": float(np.atleast_1d(wgc)[np.argmin(np.abs(np.atleast_1d(pm)))])
        if pm.size
        else None,
    }


def arx_draws(
    A: Sequence[float],
    B: Sequence[float],
    *,
    cov: Sequence | None = None,
    std: Sequence[float] | None = None,
    nk: int | None = None,
    n_draws: int = 400,
    rng: np.random.Generator,
    name: str = "model",
) -> tuple[np.ndarray, np.ndarray, str]:
    """ARX models A, B drawn from θ ~ N(θ̂, Σ), θ = [a1 … an, b_nk … b_M] (the free parameters).

    Σ is ``cov`` (the least-squares covariance σ²(ΦᵀΦ)⁻¹) when given, else diag(``std``²). The
    input delay ``nk`` (samples) puts ``nk − 1`` leading zeros in B that are not drawn; by default
    it is read off B's leading zeros.

    Returns:
        (A draws, n_draws × (n + 1); B draws, n_draws × len(B); "param_cov" or "param_std").
    Raises:
        ValueError: naming ``name`` when the covariance does not fit θ or is not a covariance.

    Dissertation: §3.3 (least squares and its covariance).
    """
    a, b = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if nk is None:
        nz = np.flatnonzero(b)
        nk = int(nz[0]) + 1 if nz.size else 1
    if not (isinstance(nk, (int, np.integer)) and 1 <= nk <= len(b)):
        raise ValueError(
            f"{name}: nk={nk!r}: expected an input delay in samples between 1 and len(B) = {len(b)}"
        )
    theta = np.concatenate([a[1:], b[nk - 1 :]])
    if cov is not None:
        sigma, source = np.asarray(cov, dtype=float), "param_cov"
    elif std is not None:
        sigma, source = np.diag(np.asarray(std, dtype=float) ** 2), "param_std"
    else:
        raise ValueError(
            f"{name}: neither param_cov nor param_std given: no parameter uncertainty to draw from"
        )
    if sigma.shape != (theta.size, theta.size) or not np.all(np.isfinite(sigma)):
        raise ValueError(
            f"{name}: {source} has shape {sigma.shape}, expected {theta.size}×{theta.size} "
            f"finite values for θ = [a1..a{len(a) - 1}, b{nk}..b{len(b)}] (nk = {nk})"
        )
    if not np.allclose(sigma, sigma.T, rtol=1e-8, atol=0.0) or np.linalg.eigvalsh(
        sigma
    ).min() < -1e-9 * max(1e-300, np.abs(sigma).max()):
        raise ValueError(f"{name}: {source} is not a symmetric positive semi-definite covariance")
    th = rng.multivariate_normal(theta, sigma, size=n_draws, method="eigh")
    A_d = np.concatenate([np.ones((n_draws, 1)), th[:, : len(a) - 1]], axis=1)
    B_d = np.concatenate([np.zeros((n_draws, nk - 1)), th[:, len(a) - 1 :]], axis=1)
    return A_d, B_d, source


def _horner(coef: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``np.polyval(coef[i], x[i])`` for every row i, by the same Horner steps (leading zero
    coefficients leave the value unchanged)."""
    y = np.zeros_like(x)
    for j in range(coef.shape[1]):
        y = y * x + coef[:, j : j + 1]
    return y


def _lead_trimmed(c: np.ndarray) -> np.ndarray:
    """``c`` without its leading zeros, [0.0] when all are zero (as ``np.poly1d`` stores it)."""
    nz = np.flatnonzero(c)
    return c[nz[0] :] if nz.size else np.zeros(1, dtype=c.dtype)


@dataclass
class Robustness:
    """A design over plants drawn from the identified parameter uncertainty (:func:`robustness`).

    Fractions are of the ``n_draws`` draws; ζ, ts and overshoot percentiles (5, 50, 95) are over
    the stable draws (NaN when none is stable).
    """

    n_draws: int
    source: str
    fraction_stable: float
    fraction_meets_spec: float
    zeta_dominant_pct: tuple[float, float, float]
    settling_s_pct: tuple[float, float, float]
    overshoot_pct_pct: tuple[float, float, float]

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "n_draws": self.n_draws,
            "source": self.source,
            "fraction_stable": self.fraction_stable,
            "fraction_meets_spec": self.fraction_meets_spec,
            "zeta_dominant_p5_p50_p95": list(self.zeta_dominant_pct),
            "settling_s_p5_p50_p95": list(self.settling_s_pct),
            "overshoot_pct_p5_p50_p95": list(self.overshoot_pct_pct),
        }


def robustness(
    A_draws: np.ndarray,
    B_draws: np.ndarray,
    dt: float,
    gain: float,
    zeros: Sequence[float],
    spec: Spec,
    *,
    source: str = "",
    negligible: float = 0.01,
) -> Robustness:
    """Closed loops of one design on each drawn ARX plant (:func:`arx_draws`): the fraction that is
    stable and the fraction that meets ``spec`` as :func:`check_on_full_model` judges it (ζ of the
    dominant oscillatory poles, 2 % settling time and overshoot of the step response).

    Poles of all draws at once by batched companion eigenvalues, their mode amplitudes
    (:func:`~kinesthetic.control.design_spec.step_modes`' residues) for all stable draws at once;
    the step and ramp responses of each stable draw by :func:`~kinesthetic.control.design_spec.step_screen`.

    Dissertation: §3.3 (parameter covariance), §6.4.1 (specification).
    """
    A_draws, B_draws = np.atleast_2d(A_draws), np.atleast_2d(B_draws)
    n_draws = len(A_draws)
    if n_draws == 0 or len(B_draws) != n_draws:
        raise ValueError("robustness: expected the same positive number of A and B draws")
    order = max(A_draws.shape[1] - 1, B_draws.shape[1])
    den = np.concatenate([A_draws, np.zeros((n_draws, order + 1 - A_draws.shape[1]))], axis=1)
    num = np.concatenate(
        [np.zeros((n_draws, 1)), B_draws, np.zeros((n_draws, order - B_draws.shape[1]))], axis=1
    )
    zpoly = np.poly(np.asarray(zeros, dtype=float))
    n_l = np.array([np.convolve(_lead_trimmed(r), zpoly) for r in num])  # np.polymul, row by row
    d_l = np.array([np.convolve(_lead_trimmed(r), [1.0, -2.0, 1.0]) for r in den])
    n_l = np.concatenate([np.zeros((n_draws, d_l.shape[1] - n_l.shape[1])), n_l], axis=1)
    cnum, cden = gain * n_l, d_l + gain * n_l
    p = char_roots(cden)
    pmax = np.abs(p).max(axis=1)
    stable = pmax < 1.0
    zdom = np.full(n_draws, np.nan)
    ts = np.full(n_draws, np.nan)
    os_ = np.full(n_draws, np.nan)
    meets = np.zeros(n_draws, dtype=bool)
    idx = np.flatnonzero(stable)
    if idx.size:
        ps = p[idx]
        # the residue of each mode, c = N(p) / (D'(p)(p − 1)), by np.polyval's Horner steps on all rows
        dder = cden[idx, :-1] * np.arange(cden.shape[1] - 1, 0, -1)  # np.polyder, row by row
        c = _horner(cnum[idx], ps) / (_horner(dder, ps) * (ps - 1.0))
        sel = oscillatory(ps) & (mode_amplitudes(ps, c) >= negligible)
        zeta = np.where(sel, pole_zetas(ps, dt), np.inf).min(axis=1)
        zdom[idx] = np.where(sel.any(axis=1), zeta, 1.0)
    for i in idx.tolist():
        ts[i], os_[i], _ = step_screen(
            n_l[i], d_l[i], gain, record_samples(float(pmax[i]), dt, spec.settling_s), dt
        )
        meets[i] = not _violations(True, zdom[i], ts[i], os_[i], spec)

    def pct(x: np.ndarray) -> tuple[float, float, float]:
        x = x[np.isfinite(x)]
        return tuple(float(v) for v in np.percentile(x, [5, 50, 95])) if x.size else (math.nan,) * 3

    return Robustness(
        n_draws, source, float(stable.mean()), float(meets.mean()), pct(zdom), pct(ts), pct(os_)
    )
