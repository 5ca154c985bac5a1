"""Damping and natural frequency of a tap test's free decay, robust to the analysis window.

An autoregression fitted to a window of a noisy free decay is biased towards more damping as
the window runs into the noise floor (the measurement noise enters the regressors). Two
estimates that do not depend on an arbitrary window:

- the **logarithmic decrement** of the first cycles: the extrema of the decay whose amplitude
  is at least ``min_snr`` times the noise level; a straight line through ln|peak| against time
  gives the decay rate σ = ζωₙ, the spacing of the extrema the damped frequency ω_d;
- a window **chosen from the data**: from the peak until the envelope e^(−σt) has fallen to
  ``min_snr`` times the noise level, for the AR(2) estimate (:func:`kinesthetic.ident.sysid.fit_arx`).

Peaks are found with ``scipy.signal.find_peaks`` and refined by a parabola through three
samples; the rest is written here (the textbook log decrement, no library function).

Dissertation: §3.3.2, §7.4, Fig. 7.3 (the tap test shows a damped second-order oscillation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from kinesthetic.ident.residuals import _as_signal

__all__ = ["Decay", "log_decrement", "noise_level"]


def noise_level(y: ArrayLike, k_peak: int) -> float:
    """Sensor-noise σ: the std of the samples before the tap (≥ 8 of them), else of the last
    fifth's differences / √2."""
    y = _as_signal(y, "y")
    before = y[: max(k_peak - 2, 0)]
    if before.size >= 8:
        return float(np.std(before - np.median(before), ddof=1))
    tail = y[-max(len(y) // 5, 8) :]
    return float(np.std(np.diff(tail), ddof=1) / np.sqrt(2))


@dataclass(frozen=True)
class Decay:
    """Result of :func:`log_decrement`.

    Attributes:
        zeta: damping ratio; f_n_hz: natural frequency (Hz); sigma: decay rate ζωₙ (1/s);
        n_extrema: extrema used; noise_std: noise level; window_s: time from the peak until the
        envelope falls to ``min_snr``·noise (the data-chosen window for an AR fit); baseline: the
        output's rest value removed.
    """

    zeta: float
    f_n_hz: float
    sigma: float
    n_extrema: int
    noise_std: float
    window_s: float
    baseline: float


def log_decrement(
    t: ArrayLike, y: ArrayLike, min_snr: float = 10.0, max_extrema: int = 12
) -> Decay:
    """ζ and fₙ of a free decay by the logarithmic decrement of its first extrema.

    Args:
        t, y: the tap record (time in s, output); the decay starts at the largest |y − baseline|.
        min_snr: extrema below this multiple of the noise level are not used.
        max_extrema: at most this many extrema (the first cycles) are used.
    Returns:
        :class:`Decay`.
    Raises:
        ValueError: fewer than three extrema above ``min_snr`` × noise (naming what was found).
    Dissertation: §7.4, Fig. 7.3.
    """
    t = _as_signal(t, "t")
    y = _as_signal(y, "y")
    if len(t) != len(y):
        raise ValueError(f"log_decrement: {len(t)} time stamps for {len(y)} samples")
    k0 = int(np.argmax(np.abs(y - np.median(y))))
    baseline = (
        float(np.median(y[: k0 - 2])) if k0 >= 10 else float(np.median(y[-max(len(y) // 5, 8) :]))
    )
    x = y - baseline
    k0 = int(np.argmax(np.abs(x)))
    noise = max(noise_level(y, k0), 1e-12 * max(np.abs(x).max(), 1e-300))
    seg = x[k0:]
    idx = np.sort(np.concatenate([signal.find_peaks(seg)[0], signal.find_peaks(-seg)[0], [0]]))
    times, amps = [], []
    for i in idx:
        if 0 < i < len(seg) - 1:  # parabola through three samples: vertex time and value
            a, b, c = seg[i - 1], seg[i], seg[i + 1]
            den = a - 2 * b + c
            off = 0.5 * (a - c) / den if den != 0 else 0.0
            val = b - 0.25 * (a - c) * off
        else:
            off, val = 0.0, seg[i]
        if abs(val) < min_snr * noise:
            break
        if amps and np.sign(val) == np.sign(amps[-1]):
            continue  # keep alternating extrema only (noise can add a same-sign bump)
        times.append(t[k0 + i] + off * (t[1] - t[0]))
        amps.append(val)
        if len(amps) >= max_extrema:
            break
    if len(amps) < 3:
        raise ValueError(
            f"log_decrement: only {len(amps)} alternating extrema above {min_snr:g}× the noise level "
            f"{noise:.3g}; the decay is too short or too noisy for a damping estimate"
        )
    times, amps = np.asarray(times), np.abs(np.asarray(amps))
    slope = np.polyfit(times - times[0], np.log(amps), 1)[0]
    sigma = -float(slope)
    wd = np.pi / float(np.mean(np.diff(times)))
    wn = float(np.hypot(sigma, wd))
    window = (
        float(np.log(amps[0] / (min_snr * noise)) / sigma) if sigma > 0 else float(t[-1] - t[k0])
    )
    return Decay(
        zeta=sigma / wn,
        f_n_hz=wn / (2 * np.pi),
        sigma=sigma,
        n_extrema=len(amps),
        noise_std=noise,
        window_s=min(window, float(t[-1] - t[k0])),
        baseline=baseline,
    )
