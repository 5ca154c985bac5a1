"""Conditioning of identification records before least squares: units, uniform time, offsets.

Real loggers give what the ARX equations do not expect: time stamps in milliseconds, a sample
period that jitters by a few per cent, and signals with an offset or a slow drift. This module
catches the first, resamples the second onto the nominal grid when the jitter is within an
explicit tolerance (linear interpolation, ``numpy.interp``), and removes the third
(MATLAB ``detrend``): the model is then identified on deviations
``u_dev = u − u_offset − u_trend·(t − t_mid)``, ``y_dev = y − y_offset − y_trend·(t − t_mid)``
and the operating point ``(u_offset, y_offset)`` goes with it. No offset parameter is added to θ (an offset term in the
regression would change the dissertation's model structure).

Dissertation: beyond the paper (§3.3, §6.3, §7.4 identify from offset-free, uniform records).
Used in: notebooks/04_arx_identification.ipynb (through kinesthetic.io.identification).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "OFFSET_METHODS",
    "Offsets",
    "Resampling",
    "check_time_units",
    "remove_offsets",
    "uniform_time",
]

OFFSET_METHODS = ("none", "mean", "linear")


def check_time_units(t: ArrayLike, where: str, max_step_s: float = 1.0) -> None:
    """Refuse time stamps whose median step exceeds ``max_step_s`` and say what they look like.

    A soft finger sampled slower than once a second cannot be identified at the time scale of
    its dynamics; a median step of 1…1000 with integer-looking stamps is almost always a log in
    milliseconds (50 ms → "50 s").

    Raises:
        ValueError: naming ``where``, the median step found and the likely cause.
    Used in: kinesthetic.io.identification (notebooks/04_arx_identification.ipynb).
    """
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return
    h = float(np.median(np.diff(t)))
    if h <= max_step_s:
        return
    looks_ms = 1.0 <= h <= 1000.0 and np.allclose(t, np.round(t), atol=1e-6 * max(1.0, h))
    hint = (
        f"the values ({t[0]:g} … {t[-1]:g}) look like milliseconds: divide the column by 1000 "
        f"(a {h:g} ms step)"
        if looks_ms
        else "check the time unit (seconds are expected)"
    )
    raise ValueError(
        f"{where}: median sample step {h:g} s is above {max_step_s:g} s; {hint}, "
        "or raise max_step_s if the record really is this slow"
    )


@dataclass(frozen=True)
class Resampling:
    """How :func:`uniform_time` treated a record.

    Attributes:
        h: nominal sample period (median step, s).
        max_deviation: largest |step − h| / h found.
        resampled: True when the record was interpolated onto t0 + k·h.
        n_in, n_out: samples before and after.
    """

    h: float
    max_deviation: float
    resampled: bool
    n_in: int
    n_out: int

    def to_dict(self) -> dict:
        """JSON form."""
        return {
            "h_s": self.h,
            "max_step_deviation": self.max_deviation,
            "resampled": self.resampled,
            "samples_in": self.n_in,
            "samples_out": self.n_out,
        }


def uniform_time(
    t: ArrayLike,
    signals: dict[str, np.ndarray],
    where: str,
    jitter: float = 0.0,
    strict_rtol: float = 1e-3,
    rows: ArrayLike | None = None,
) -> tuple[np.ndarray, dict[str, np.ndarray], Resampling]:
    """Return the record on a uniform grid, resampling when its jitter is within ``jitter``.

    Args:
        t: increasing time stamps (s).
        signals: name → samples at ``t``.
        where: the record's name for messages (file, experiment, role).
        jitter: largest tolerated |step − h| as a fraction of the median step h. 0 (default) is
            strict: only steps within ``strict_rtol`` pass, nothing is resampled.
        strict_rtol: tolerance below which a record counts as uniform as it is.
        rows: the file's data-row number of each sample, named in errors (default: "sample k").
    Returns:
        (t on t0 + k·h, signals interpolated linearly at those times — for a held command this
        keeps the area of a step that switched between grid points —, :class:`Resampling`).
    Raises:
        ValueError: non-increasing time, or a step deviation beyond the tolerance (naming the
            record, the largest deviation, where it is and the tolerance).
    Used in: kinesthetic.io.identification (notebooks/04_arx_identification.ipynb).
    """
    if not 0.0 <= jitter < 0.5:
        raise ValueError(
            f"resample_jitter={jitter!r}: expected a fraction of the sample period in [0, 0.5)"
        )
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ValueError(f"{where}: needs at least two samples")
    at = (lambda k: f"data row {rows[k]}") if rows is not None else (lambda k: f"sample {k}")
    d = np.diff(t)
    if not np.all(d > 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise ValueError(
            f"{where}: time is not increasing at {at(k + 1)} ({t[k + 1]:g} s after {t[k]:g} s)"
        )
    h = float(np.median(d))
    dev = np.abs(d - h) / h
    k = int(np.argmax(dev))
    worst = float(dev[k])
    if worst <= strict_rtol + 1e-9 / h:
        return t, signals, Resampling(h, worst, False, t.size, t.size)
    if worst > jitter:
        allowed = (
            f"resample_jitter={jitter:g} (strict: {strict_rtol:g})"
            if jitter > 0
            else f"the strict {strict_rtol:g} (resample_jitter=0)"
        )
        raise ValueError(
            f"{where}: irregular sample time, largest deviation {100 * worst:.3g} % of the median step "
            f"{h:.6g} s (step {d[k]:.6g} s at {at(k + 1)}); exceeds {allowed}. "
            "Raise resample_jitter to resample onto a uniform grid if this is logger jitter"
        )
    n_out = int(np.floor((t[-1] - t[0]) / h + 1e-9)) + 1
    grid = t[0] + h * np.arange(n_out)
    out = {name: np.interp(grid, t, np.asarray(x, dtype=float)) for name, x in signals.items()}
    return grid, out, Resampling(h, worst, True, t.size, n_out)


@dataclass(frozen=True)
class Offsets:
    """The operating point removed from a record (MATLAB ``detrend``).

    Attributes:
        method: ``"none"``, ``"mean"`` or ``"linear"`` (a straight line removed from each signal).
        u, y: input and output offsets at ``t_mid``; u_trend_per_s, y_trend_per_s: slopes removed
            (0 unless ``linear``); t_mid: the record's mid time (s).
    """

    method: str
    u: float
    y: float
    u_trend_per_s: float
    y_trend_per_s: float
    t_mid: float

    def apply(self, t: ArrayLike, u: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(u_dev, y_dev) = (u − u_offset − u_trend·(t − t_mid), y − y_offset − y_trend·(t − t_mid))."""
        dt = np.asarray(t, dtype=float) - self.t_mid
        return (
            np.asarray(u, dtype=float) - self.u - self.u_trend_per_s * dt,
            np.asarray(y, dtype=float) - self.y - self.y_trend_per_s * dt,
        )

    def to_dict(self) -> dict:
        """JSON form, with the rule that applies it."""
        return {
            "method": self.method,
            "u": self.u,
            "y": self.y,
            "u_trend_per_s": self.u_trend_per_s,
            "y_trend_per_s": self.y_trend_per_s,
            "t_mid_s": self.t_mid,
            "apply": "u_dev = u - u_offset - u_trend_per_s*(t - t_mid_s); "
            "y_dev = y - y_offset - y_trend_per_s*(t - t_mid_s); "
            "the model A(z) y_dev = B(z) u_dev; absolute y = y_offset + y_dev",
        }


def remove_offsets(t: ArrayLike, u: ArrayLike, y: ArrayLike, method: str = "mean") -> Offsets:
    """The offsets of one record by ``method`` (apply them with :meth:`Offsets.apply`).

    ``"mean"`` removes the means of u and y (MATLAB ``detrend(data, 0)``); ``"linear"`` removes
    a least-squares straight line from each (``detrend(data, 1)``: a sensor drift; detrending
    both keeps A y_dev = B u_dev consistent when the input has a trend too); ``"none"``
    removes nothing.

    Used in: notebooks/04_arx_identification.ipynb.
    """
    if method not in OFFSET_METHODS:
        raise ValueError(f"offsets={method!r}: expected one of {OFFSET_METHODS}")
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    t_mid = float(0.5 * (t[0] + t[-1]))
    if method == "none":
        return Offsets("none", 0.0, 0.0, 0.0, 0.0, t_mid)
    if method == "mean":
        return Offsets("mean", float(u.mean()), float(y.mean()), 0.0, 0.0, t_mid)
    u_slope, u_mid = np.polyfit(t - t_mid, u, 1)
    y_slope, y_mid = np.polyfit(t - t_mid, y, 1)
    return Offsets("linear", float(u_mid), float(y_mid), float(u_slope), float(y_slope), t_mid)
