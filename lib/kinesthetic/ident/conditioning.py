"""Offsets of identification records before least squares (time stamps: :mod:`kinesthetic.io.time_stamps`).

Real signals carry an offset or a slow drift. This module removes them
(MATLAB ``detrend``): the model is then identified on deviations
``u_dev = u − u_offset − u_trend·(t − t_mid)``, ``y_dev = y − y_offset − y_trend·(t − t_mid)``
and the operating point ``(u_offset, y_offset)`` goes with it. No offset parameter is added to θ (an offset term in the
regression would change the dissertation's model structure).

Dissertation: beyond the paper (§3.3, §6.3, §7.4 identify from offset-free, uniform records).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["OFFSET_METHODS", "Offsets", "remove_offsets"]

OFFSET_METHODS = ("none", "mean", "linear")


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
