"""Beyond the paper: detectors on the model residual e(k) − ê(k), and their delays at equal false-alarm rate.

While the finger moves freely the tracking error of a linear loop is, apart from noise, the
reference filtered by the loop's error transfer function S(z) = 1/(1 + D(z)G(z)) — the corner
errors of a triangle, which set the paper's large ramp threshold (T = 22 against T = 4 for a
constant), are *predictable*. Subtracting ê = S·r (python-control ``forced_response``) leaves a
residual that is only noise in free motion, so a much lower threshold holds the same
false-alarm rate. A two-sided CUSUM (Page 1954) on the residual accumulates small persistent
shifts. The statistic of each detector per sample is:

- ``fixed``: |e(k)| (the dissertation's block);
- ``model``: |e(k) − ê(k)|;
- ``cusum``: max(g⁺, g⁻), g⁺(k) = max(0, g⁺(k−1) + r(k)/σ − ν), g⁻ likewise with −r, r the residual,
  σ its free-motion standard deviation, ν the drift (σ units).

These are two-sided, the dissertation's |e|: the same for a finger and its mirror image, and what
thresholds are calibrated on. In the contact direction of a finger of sign s
(:mod:`kinesthetic.io.contact_sign`; ``absolute=False, sign=s``) they are one-sided: s·e, s·(e − ê)
and g⁺ of s·r alone, so that an opposite-sign excursion (a release transient) never alarms; a
two-sided threshold keeps its false-alarm rate as a bound there.

A detector alarms at the first watched sample whose statistic exceeds its threshold; thresholds are
set so that every detector has the same per-run false-alarm rate on the same free runs
(:func:`kinesthetic.touch.detection.rate_threshold`), and then compared on contact runs by the delay
from the first blocked sample to the alarm. The CUSUM recursion and the delay bookkeeping are
written by hand (small, and no pinned library provides them).

Dissertation: §6.4.2, §7.5.1 Eq. (7.12) (the error transfer function), §7.5.2.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np

from kinesthetic.touch.detection import statistic

__all__ = [
    "plant_from_entry",
    "error_transfer_function",
    "predicted_error",
    "cusum",
    "cusum_arl",
    "detector_statistics",
    "first_alarm",
    "detection_delays",
]


def plant_from_entry(entry: Mapping, where: str = "plant") -> ct.TransferFunction:
    """G(z) from a dataset's ``{"num": [...], "den": [...], "h_s": h}`` (z-polynomials, highest power
    first; a setup.json's ``extra.plant``), the model :func:`predicted_error` needs.

    Raises:
        ValueError: naming ``where`` and the key: a missing key, non-numeric coefficients, h ≤ 0,
            or an improper or zero-denominator G(z).

    Dissertation: §7.4 Eq. (7.10)–(7.11) (the identified plant).
    """
    if not isinstance(entry, Mapping):
        raise ValueError(
            f"{where}: expected an object with num, den, h_s; got {type(entry).__name__}"
        )
    for key in ("num", "den", "h_s"):
        if key not in entry:
            raise ValueError(f"{where}: missing {key!r} (expected num, den, h_s)")
    poly = {}
    for key in ("num", "den"):
        v = entry[key]
        ok = (
            isinstance(v, (list, tuple))
            and v
            and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in v
            )
        )
        if not ok:
            raise ValueError(
                f"{where}.{key}: expected a non-empty list of finite numbers, got {v!r}"
            )
        poly[key] = np.trim_zeros(np.asarray(v, dtype=float), "f")
    h = entry["h_s"]
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not (math.isfinite(h) and h > 0):
        raise ValueError(f"{where}.h_s: expected a sample time > 0 (s), got {h!r}")
    if poly["den"].size == 0 or poly["num"].size > poly["den"].size:
        raise ValueError(
            f"{where}: G(z) = num/den must be proper with a non-zero den (num {entry['num']}, den {entry['den']})"
        )
    return ct.tf(poly["num"] if poly["num"].size else [0.0], poly["den"], float(h))


def error_transfer_function(D: ct.TransferFunction, G: ct.TransferFunction) -> ct.TransferFunction:
    """S(z) = E(z)/R(z) = 1/(1 + D(z)G(z)) for the loop e = r − y, u = D e, y = G u.

    Raises:
        ValueError: D and G have different sample times, or the closed loop is unstable.

    Dissertation: §7.5.1 Eq. (7.12).
    """
    if not (
        D.isdtime(strict=True) and G.isdtime(strict=True) and math.isclose(float(D.dt), float(G.dt))
    ):
        raise ValueError(
            f"error_transfer_function: D (dt={D.dt}) and G (dt={G.dt}) must be discrete with one sample time"
        )
    S = ct.feedback(ct.tf([1], [1], D.dt), D * G)
    if np.max(np.abs(S.poles())) >= 1.0:
        raise ValueError(
            f"error_transfer_function: the loop is unstable (max |pole| = {np.max(np.abs(S.poles())):.3g})"
        )
    return S


def predicted_error(S: ct.TransferFunction, reference: Sequence[float]) -> np.ndarray:
    """ê(k): the free-motion error the linear loop predicts, S(z) applied to r(0…N−1) from rest.

    Dissertation: §6.4.2, §7.5.2 (beyond the paper: the error the linear loop predicts).
    """
    r = np.asarray(reference, dtype=float)
    if r.ndim != 1 or r.size < 2 or not np.isfinite(r).all():
        raise ValueError(
            "predicted_error: reference must be a finite 1-D sequence of at least two samples"
        )
    t = float(S.dt) * np.arange(r.size)
    return np.asarray(ct.forced_response(S, t, r).outputs, dtype=float)


def cusum(
    residual: Sequence[float] | np.ndarray,
    sigma: float,
    drift: float = 0.5,
    *,
    absolute: bool = True,
    sign: int = 1,
) -> np.ndarray:
    """Two-sided CUSUM statistic max(g⁺, g⁻) per sample (σ units), both starting at 0; with
    ``absolute=False`` the one-sided g⁺ of sign·r (the contact direction).

    Args:
        residual: r(k) (error unit), one run (n,) or many runs (M, n) at once;
            sigma: its free-motion standard deviation (> 0);
        drift: ν ≥ 0 in σ units (half the shift, in σ, the detector is tuned for);
        absolute, sign: two-sided, or one-sided in the direction of the contact sign (±1).

    Dissertation: beyond the paper (§6.4.2, §7.5.2 use a fixed threshold).
    """
    if not (math.isfinite(sigma) and sigma > 0):
        raise ValueError(f"cusum(sigma={sigma!r}): expected a standard deviation > 0")
    if not (math.isfinite(drift) and drift >= 0):
        raise ValueError(f"cusum(drift={drift!r}): expected a drift >= 0 (σ units)")
    if sign not in (1, -1):
        raise ValueError(f"cusum(sign={sign!r}): expected +1 or -1")
    x = np.asarray(residual, dtype=float) / sigma * (1 if absolute else sign)
    gp = np.zeros(x.shape[:-1])
    gm = np.zeros(x.shape[:-1])
    out = np.empty_like(x)
    for k in range(x.shape[-1]):
        gp = np.maximum(0.0, gp + x[..., k] - drift)
        if absolute:
            gm = np.maximum(0.0, gm - x[..., k] - drift)
        out[..., k] = np.maximum(gp, gm)
    return out


def _one_sided_arl(h: float, k: float, mu: float, states: int) -> float:
    from scipy import stats

    w = 2.0 * h / (2 * states - 1)
    centre = np.arange(states) * w
    upper = (np.arange(states) + 0.5) * w  # cell j = ((j − ½)w, (j + ½)w], cell 0 = [0, ½w]
    cdf = stats.norm.cdf(upper[None, :] - centre[:, None] + k - mu)
    R = np.diff(np.concatenate([np.zeros((states, 1)), cdf], axis=1), axis=1)
    R[:, 0] = cdf[:, 0]
    return float(np.linalg.solve(np.eye(states) - R, np.ones(states))[0])


def cusum_arl(
    h: float, k: float = 0.5, shift: float = 0.0, *, two_sided: bool = True, states: int = 400
) -> float:
    """Average run length of the CUSUM (decision interval h, reference value k, σ units) on
    i.i.d. N(shift, 1) input, by the Brook–Evans Markov chain (Brook & Evans 1972): the one-sided
    statistic discretised on [0, h] into ``states`` cells, ARL = first entry of (I − R)⁻¹·1, R the transitions among the
    in-control cells; two-sided by 1/ARL = 1/ARL⁺ + 1/ARL⁻. Written by hand: no pinned library
    computes it.

    Dissertation: beyond the paper (§6.4.2, §7.5.2 use a fixed threshold).

    Raises:
        ValueError: h ≤ 0, k < 0 or fewer than 10 states.
    """
    if not (h > 0 and k >= 0 and states >= 10):
        raise ValueError(
            f"cusum_arl(h={h!r}, k={k!r}, states={states!r}): need h > 0, k >= 0, states >= 10"
        )
    up = _one_sided_arl(h, k, shift, states)
    if not two_sided:
        return up
    down = _one_sided_arl(h, k, -shift, states)
    return 1.0 / (1.0 / up + 1.0 / down)


def detector_statistics(
    errors: Sequence[Sequence[float]],
    residuals: Sequence[Sequence[float]],
    sigma: float,
    drift: float = 0.5,
    *,
    absolute: bool = True,
    sign: int = 1,
) -> dict[str, list[np.ndarray]]:
    """The per-sample statistics of the three detectors (module docstring) for each run.

    Args:
        errors: e per run; residuals: e − ê per run (same samples); sigma, drift: of the CUSUM;
        absolute, sign: two-sided (default), or one-sided in the contact direction ``sign``.
    Returns:
        {"fixed": [|e|…], "model": [|e − ê|…], "cusum": [max(g⁺, g⁻)…]} (two-sided), or
        {"fixed": [s·e…], "model": [s·(e − ê)…], "cusum": [g⁺ of s·r…]} (one-sided).

    Dissertation: §6.4.2, §7.5.2.
    """
    if len(errors) != len(residuals):
        raise ValueError("detector_statistics: one residual sequence per error sequence is needed")
    side = {"absolute": absolute, "sign": sign}
    return {
        "fixed": [statistic(e, **side) for e in errors],
        "model": [statistic(r, **side) for r in residuals],
        "cusum": [cusum(r, sigma, drift, **side) for r in residuals],
    }


def first_alarm(statistic: Sequence[float], threshold: float, start: int = 0) -> int | None:
    """Index of the first sample k ≥ start with statistic > threshold, or None.

    Dissertation: §6.4.3, §7.5.3 (detection delay).
    """
    s = np.asarray(statistic, dtype=float)[start:]
    hit = np.flatnonzero(s > threshold)
    return int(hit[0]) + start if hit.size else None


def detection_delays(
    statistics: Sequence[Sequence[float]],
    contact_starts: Sequence[int],
    threshold: float,
    start: int = 0,
) -> dict[str, np.ndarray | int]:
    """Delays (samples) from each contact run's first blocked sample to its alarm.

    Args:
        statistics: one statistic sequence per contact run; contact_starts: index of the first
            blocked sample per run; threshold: the detector's threshold; start: first watched sample.
    Returns:
        dict with ``delays`` (samples, one per detected run), ``missed`` (no alarm),
        ``early`` (alarm before contact: a false alarm in the run's free part).

    Dissertation: §6.4.3, §7.5.3 (detection delay).
    """
    if len(statistics) != len(contact_starts):
        raise ValueError("detection_delays: one contact start per statistic sequence is needed")
    delays, missed, early = [], 0, 0
    for stat, k_c in zip(statistics, contact_starts):
        k = first_alarm(stat, threshold, start)
        if k is None:
            missed += 1
        elif k < k_c:
            early += 1
        else:
            delays.append(k - int(k_c))
    return {"delays": np.asarray(delays, dtype=int), "missed": missed, "early": early}
