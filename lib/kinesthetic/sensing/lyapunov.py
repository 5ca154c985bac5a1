"""The Lyapunov I-control analysis of a static relation ΔR(p) (§3.1).

Along the I-only loop ṗ = −K(ΔR(p) − ΔR_ref) the Lyapunov function V = ½(ΔR(p) − ΔR_ref)²
decreases wherever dΔR/dp > 0 (:func:`lyapunov_i_control` simulates it with scipy's solve_ivp and
reports V and dV/dt); the sampled I-controller p(k+1) = p(k) − K·h·e(k) is stable for
K·h·max dΔR/dp < 2 (:func:`max_stable_i_gain`, nominal; :func:`i_gain_bound` from the upper
confidence bound of the slope, i.e. a lower confidence bound on the gain; :func:`sampled_i_control`
simulates it). A sensor whose ΔR falls with pressure carries ``sign = −1`` through
(ṗ = +K(ΔR − ΔR_ref)). The fits, derivative bounds, flatness test and monotonic range come from
:mod:`kinesthetic.sensing.static`. Written by hand: no library does the Lyapunov check or the gain bound.

Dissertation: §3.1 Eq. (3.1)–(3.5); §4.3 Eq. (4.4)–(4.9); §5.2.5 (h = 0.2 s).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats
from scipy.integrate import solve_ivp

from kinesthetic.sensing.static import Fit, check_sign, is_flat

MAX_RATE_TIMES_T = 1e6  #: largest K·max|dΔR/dp|·t_end the continuous I-loop is integrated over
MAX_EVALUATIONS = 1_000_000  #: right-hand-side evaluations after which the integration stops


def lyapunov_i_control(
    fit: Fit,
    dR_ref: float,
    K: float,
    p0: float,
    t_end: float,
    p_bounds: tuple[float, float] | None = None,
    n_t: int = 401,
    sign: int = 1,
) -> pd.DataFrame:
    """Simulate the I-only loop ṗ = −sign·K(ΔR(p) − ΔR_ref), i.e. p = −sign·K∫(ΔR − ΔR_ref)dt, Eq. (3.5).

    Integrated with scipy's solve_ivp (RK45). With ``p_bounds`` the pressure is held inside the
    regulator's range (ṗ = 0 when a bound would be crossed). The integration is bounded: a loop
    whose rate K·max|dΔR/dp| times ``t_end`` exceeds :data:`MAX_RATE_TIMES_T` (an explicit
    integrator would need about that many steps: a slope far beyond the data's scale, e.g. an
    outlier, or a gain far too high), or that needs more than :data:`MAX_EVALUATIONS`
    evaluations, ends in a ValueError instead of running for hours.

    Args:
        fit: the relation ΔR(p).
        dR_ref: reference (kΩ).
        K: gain > 0 (kPa per kΩ·s).
        p0: initial pressure (kPa).
        t_end: duration (s).
        p_bounds: (lo, hi) pressure limits (kPa) or None.
        n_t: output samples.
        sign: +1, or −1 for a sensor whose ΔR falls with pressure (:func:`sensor_sign`).
    Returns:
        DataFrame t_s, p_kpa, dR_kohm, e_kohm, V (½e², kΩ²), dV_dt (from the state, kΩ²/s) and
        dV_dt_numeric (finite difference of V, kΩ²/s).
    Raises:
        ValueError: K ≤ 0, or a run beyond the bounds above (naming the rate and the slope).
    Dissertation: §3.1 Eq. (3.1)–(3.5); §4.3 Eq. (4.4)–(4.9).
    """
    if not K > 0:
        raise ValueError(f"lyapunov_i_control(K={K}): expected K > 0")
    check_sign(sign, "lyapunov_i_control")
    lo, hi = p_bounds if p_bounds is not None else (-math.inf, math.inf)
    ends = [x for x in (lo, hi, *fit.p_range, p0) if math.isfinite(x)]
    slope = float(np.max(np.abs(fit.derivative(np.linspace(min(ends), max(ends), 201)))))
    if K * slope * t_end > MAX_RATE_TIMES_T:  # NaN (an unknown slope): the budget below bounds it
        raise ValueError(
            f"lyapunov_i_control: the loop rate K·max|dΔR/dp| = {K:g} × {slope:.4g} = "
            f"{K * slope:.4g} 1/s over t_end = {t_end:g} s exceeds {MAX_RATE_TIMES_T:g}: the "
            "integration would not end in reasonable time. The slope is far beyond a sensor's "
            "(check the characterization for an outlier or a wrong unit) or K is far too high"
        )

    def rate(x: float) -> float:
        v = -sign * K * (float(fit(x)) - dR_ref)
        return 0.0 if (x <= lo and v < 0) or (x >= hi and v > 0) else v

    calls = 0

    def pdot(t: float, x: np.ndarray) -> list[float]:
        nonlocal calls
        calls += 1
        if calls > MAX_EVALUATIONS:
            raise ValueError(
                f"lyapunov_i_control: no solution after {MAX_EVALUATIONS} evaluations (reached "
                f"t = {t:.4g} of {t_end:g} s); the loop is too stiff for K = {K:g} on this relation"
            )
        return [rate(x[0])]

    t = np.linspace(0.0, t_end, n_t)
    sol = solve_ivp(pdot, (0.0, t_end), [p0], t_eval=t, rtol=1e-9, atol=1e-9, max_step=t_end / 200)
    p = np.clip(sol.y[0], lo, hi)
    e = fit(p) - dR_ref
    v = np.array([rate(x) for x in p])
    V = 0.5 * e**2
    return pd.DataFrame(
        dict(
            t_s=t,
            p_kpa=p,
            dR_kohm=fit(p),
            e_kohm=e,
            V=V,
            dV_dt=e * fit.derivative(p) * v,
            dV_dt_numeric=np.gradient(V, t),
        )
    )


def max_stable_i_gain(bounds: dict, h: float, sign: int = 1) -> float:
    """Largest gain K of the sampled I-controller p(k+1) = p(k) − sign·K·h·e(k) that stays stable.

    Near any operating point the error obeys e(k+1) ≈ (1 − K·h·sign·g) e(k) with g = dΔR/dp
    there; the loop is stable for every g in [g_min, g_max] iff |1 − K·h·sign·g| < 1 for all of
    them, i.e. sign·g > 0 throughout and K < 2/(h·max|g|).

    Args:
        bounds: the output of :func:`derivative_bounds` over the working range.
        h: sample time (s).
        sign: +1, or −1 for a sensor whose ΔR falls with pressure.
    Returns:
        K_max = 2/(h·max|g|) in kPa per kΩ·s (stable for 0 < K < K_max).
    Raises:
        ValueError: if sign·g ≤ 0 somewhere — the relation is not monotonic in the sensor's
            direction on the working range and no I-gain is stable for every slope (the
            Lyapunov argument of §3.1 fails there).
    Dissertation: §3.1 Eq. (3.3)–(3.5) discretised with sample time h (§5.2.5 uses h = 0.2 s).
    """
    if not h > 0:
        raise ValueError(f"max_stable_i_gain(h={h}): expected a sample time > 0 s")
    check_sign(sign, "max_stable_i_gain")
    worst, at = (
        (bounds["min"], bounds["p_at_min"]) if sign > 0 else (-bounds["max"], bounds["p_at_max"])
    )
    if not worst > 0:
        word = "increasing" if sign > 0 else "decreasing"
        raise ValueError(
            f"max_stable_i_gain: dΔR/dp = {sign * worst:.4g} kΩ/kPa at p = {at:.4g} kPa "
            f"is not {'>' if sign > 0 else '<'} 0 on [{bounds['p_min']:g}, {bounds['p_max']:g}] kPa; "
            f"the I-control Lyapunov argument needs a monotonically {word} relation — "
            "restrict the working range to its monotonic interval"
        )
    return 2.0 / (h * (bounds["max"] if sign > 0 else -bounds["min"]))


def i_gain_bound(
    fit: Fit,
    h: float,
    level: float = 0.95,
    sign: int = 1,
    flat_level: float = 0.99,
    n_grid: int = 401,
) -> dict:
    """K_max of the sampled I-controller from the fit's confidence bounds on the slope.

    With se(p) the delta-method standard error of dΔR/dp and t the one-sided Student quantile
    at ``level``, the slope lies within sign·g(p) ± t·se(p) pointwise. The conservative gain
    ``K_max_lower`` = 2/(h·max_p(sign·g + t·se)) uses the upper bound of the steepest slope (a
    lower confidence bound on K_max); it exists only when the lower bound min_p(sign·g − t·se)
    is > 0 (monotonic beyond doubt). ``K_max`` is the nominal 2/(h·max sign·g). A relation flat
    within noise (:func:`is_flat` at ``flat_level``) gets neither.

    Returns:
        dict K_max, K_max_lower (None when monotonicity is not established or the relation is
        flat), level, sign, flat, flat_p_value, g_max_upper, g_min_lower (kΩ/kPa, in the
        sensor's direction), p_at_max (kPa).
    Dissertation: §3.1 discretised (§5.2.5); the confidence bound is beyond the paper.
    """
    if not h > 0:
        raise ValueError(f"i_gain_bound(h={h}): expected a sample time > 0 s")
    if not 0 < level < 1:
        raise ValueError(f"i_gain_bound(level={level}): expected 0 < level < 1")
    check_sign(sign, "i_gain_bound")
    lo, hi = fit.p_range
    p = np.linspace(lo, hi, n_grid)
    g = sign * fit.derivative(p)
    t = stats.t.ppf(level, fit.n - fit.k)
    se = fit.derivative_stderr(p)
    upper, lower = g + t * se, g - t * se
    k = int(np.argmax(upper))
    flat, p_value = is_flat(fit, flat_level)
    return {
        "K_max": 2.0 / (h * float(g.max())) if g.min() > 0 and not flat else None,
        "K_max_lower": 2.0 / (h * float(upper[k])) if lower.min() > 0 and not flat else None,
        "level": level,
        "sign": sign,
        "flat": flat,
        "flat_p_value": p_value,
        "g_max_upper": float(upper[k]),
        "g_min_lower": float(lower.min()),
        "p_at_max": float(p[k]),
    }


def sampled_i_control(
    fit: Fit,
    dR_ref: float,
    K: float,
    h: float,
    p0: float,
    n_steps: int,
    p_bounds: tuple[float, float] | None = None,
    sign: int = 1,
) -> pd.DataFrame:
    """Run the sampled I-controller p(k+1) = p(k) − sign·K·h·(ΔR(p(k)) − ΔR_ref) on the static map.

    Args:
        fit: the relation ΔR(p).
        dR_ref: reference (kΩ).
        K: gain (kPa per kΩ·s).
        h: sample time (s).
        p0: initial pressure (kPa).
        n_steps: number of samples.
        p_bounds: (lo, hi) pressure saturation (kPa) or None.
        sign: +1, or −1 for a sensor whose ΔR falls with pressure.
    Returns:
        DataFrame k, t_s, p_kpa, e_kohm.
    Dissertation: §3.1 Eq. (3.5) with the forward-difference integrator of §5.2.5.
    """
    check_sign(sign, "sampled_i_control")
    lo, hi = p_bounds if p_bounds is not None else (-math.inf, math.inf)
    p = np.empty(n_steps)
    e = np.empty(n_steps)
    p[0] = p0
    for k in range(n_steps):
        e[k] = float(fit(p[k])) - dR_ref
        if k + 1 < n_steps:
            p[k + 1] = min(max(p[k] - sign * K * h * e[k], lo), hi)
    return pd.DataFrame(dict(k=np.arange(n_steps), t_s=np.arange(n_steps) * h, p_kpa=p, e_kohm=e))
