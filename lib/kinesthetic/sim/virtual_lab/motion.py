"""Base motions of the simulated experiments: trapezoidal moves, sweeps, out-and-back arm moves
and the tapping path. Every motion takes its start time(s) as arguments.

A trapezoidal velocity profile accelerates at ``a`` to the cruise speed ``v``, cruises, and
decelerates at ``a`` to rest after ``distance`` (triangular, never reaching ``v``, if the move is
too short); written by hand (a few lines; no library gives the profile with its acceleration).

Dissertation: §6.4.2 (arm moves of the free-motion suite), §6.5 (drags, raster passes, tapping),
§7.5.2 (the Stretch arm moves), §7.5.4 and §7.6 (sweeps).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from kinesthetic.touch.detection import EdgeDetector

__all__ = ["trapezoid", "sweep", "out_and_back", "TapPath"]


def trapezoid(t: float, t0: float, distance: float, v: float, a: float) -> tuple[float, float]:
    """(displacement, acceleration) at ``t`` of a trapezoidal move of ``distance`` from ``t0``.

    Args:
        t, t0: time and start time of the move (s).
        distance: signed length of the move (m or rad).
        v, a: cruise speed and acceleration (> 0; per s and per s²).
    Returns:
        0 before t0, ``distance`` after the move; the acceleration is ±a or 0.
    """
    if not (v > 0 and a > 0):
        raise ValueError(f"trapezoid(v={v!r}, a={a!r}): expected a positive speed and acceleration")
    sign, d = math.copysign(1.0, distance), abs(distance)
    ta = v / a
    if a * ta**2 > d:  # never reaches v
        ta = math.sqrt(d / a)
        v = a * ta
    tc = (d - a * ta**2) / v
    s = t - t0
    if s <= 0:
        return 0.0, 0.0
    if s < ta:
        x, acc = 0.5 * a * s**2, a
    elif s < ta + tc:
        x, acc = 0.5 * a * ta**2 + v * (s - ta), 0.0
    elif s < 2 * ta + tc:
        x, acc = d - 0.5 * a * (2 * ta + tc - s) ** 2, -a
    else:
        x, acc = d, 0.0
    return sign * x, sign * acc


def sweep(
    pose: dict, axis: str, t0: float, distance: float, v: float, a: float
) -> Callable[[float], dict]:
    """Base path: ``pose`` moved along its coordinate ``axis`` by one trapezoidal move from t0.

    Returns:
        t ↦ a copy of ``pose`` with ``pose[axis] + trapezoid(t, t0, distance, v, a)``.
    """
    if axis not in pose:
        raise ValueError(f"sweep(axis={axis!r}): expected one of the pose's keys {sorted(pose)}")
    start = dict(pose)
    return lambda t: {**start, axis: start[axis] + trapezoid(t, t0, distance, v, a)[0]}


def out_and_back(
    t: float, t0: float, t_back: float, distance: float, v: float, a: float
) -> tuple[float, float]:
    """(displacement, acceleration) of a trapezoidal move out by ``distance`` from t0 and the
    same move back from ``t_back`` (≥ the end of the first move, for a pause between them)."""
    out, back = trapezoid(t, t0, distance, v, a), trapezoid(t, t_back, distance, v, a)
    return out[0] - back[0], out[1] - back[1]


class TapPath:
    """Tapping base path (§6.5): approach along −y at ``approach_v`` from ``lead_s`` until the
    edge block first sets (or ``max_approach_s`` passed), then stop and move along +x at
    ``lateral_v``; the rest of the pose is held at ``start``.
    """

    def __init__(
        self,
        detector: EdgeDetector,
        start: dict,
        lead_s: float,
        approach_v: float = 0.002,
        lateral_v: float = 0.003,
        max_approach_s: float = 30.0,
    ) -> None:
        self.det, self.start, self.lead_s = detector, dict(start), lead_s
        self.va, self.vl, self.max_approach_s = approach_v, lateral_v, max_approach_s
        self.t_switch: float | None = None
        self.y_stop = start["y"]

    def __call__(self, t: float) -> dict:
        pose = dict(self.start)
        if self.t_switch is None:
            y = self.start["y"] - self.va * max(t - self.lead_s, 0.0)
            if self.det.ever_set or t - self.lead_s >= self.max_approach_s:
                self.t_switch, self.y_stop = t, y
            pose["y"] = y
        else:
            pose["y"] = self.y_stop
            pose["x"] = self.start["x"] + self.vl * (t - self.t_switch)
        return pose
