"""Time stamps of a record: seconds, strictly increasing, one sample period (§3.3, §6.3, §7.4).

Real loggers give time stamps in milliseconds and a sample period that jitters by a few per
cent. :func:`check_time_units` catches the first; :func:`uniform_time` resamples the second onto
the nominal grid when the jitter is within an explicit tolerance (linear interpolation,
``numpy.interp``). The ARX equations of Ch. 6–7 assume one period.

Dissertation: beyond the paper (§3.3, §6.3, §7.4 identify from uniform records).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


def check_time_units(t: ArrayLike, where: str, max_step_s: float = 1.0) -> None:
    """Refuse time stamps whose median step exceeds ``max_step_s`` and say what they look like.

    A soft finger sampled slower than once a second cannot be identified at the time scale of
    its dynamics; a median step of 1…1000 with integer-looking stamps is almost always a log in
    milliseconds (50 ms → "50 s").

    Raises:
        ValueError: naming ``where``, the median step found and the likely cause.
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
