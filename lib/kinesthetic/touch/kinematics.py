"""Where the finger touched: the constant-curvature shape of the reading, placed in the world.

The dissertation draws its maps at the end-effector (flange) position (§6.5, §7.6); the finger
itself reaches several centimetres beyond it. This module turns each logged sample into a point
of the finger in the world from the finger's kinematics declared in setup.json ``kinematics``
(:class:`kinesthetic.io.setup.Kinematics`):

- curvature from the reading through the block's linear relation, κ = c·(y − y_flat) [1/m];
- shape: the constant-curvature (CC) arc of length L (§2.1.1, "one of the most common kinematic
  models … the constant curvature (CC) model"), from the root = base position + ``origin_m``,
  initial tangent t₀ along ``heading_deg`` pitched ``pitch_deg`` below the horizontal, bending
  toward the unit normal n₀ of the ``curl`` plane:
  P(s) = root + t₀·sin(κs)/κ + n₀·(1 − cos κs)/κ, 0 ≤ s ≤ L;
- the contact point: the arc's **lowest point** (smallest world z over s ∈ [0, L]; exact, from
  the endpoints and the stationary points of z(s)). Why this point: the maps are made by dragging
  the finger at a fixed height over objects standing on a table, so what an object meets first
  and leaves last is the lowest part of the finger; for a finger pitched down and curling down
  by less than 180° − pitch that is the fingertip. ``point="tip"`` gives the arc's end (s = L)
  for fingers whose lowest point is not where they touch.

The point is the arc's centre line (the finger's radius is not in the block). The heading is
fixed in the world: a base that yaws or rolls during a scan is not modelled.

Dissertation: §2.1.1 (constant-curvature kinematics), §5.2 (curvature from the reading), §6.5 and
§7.6 (maps from the end-effector position and the error), §7.5.2 (the 30° mount).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from kinesthetic.io.setup import Kinematics

__all__ = [
    "root_frame",
    "arc_points",
    "contact_points",
    "world_positions",
    "first_touch_offset",
    "POINTS",
]

POINTS = ("lowest", "tip")  #: which point of the arc :func:`contact_points` returns
_CURL_ANGLE = {"down": 0.0, "side": math.pi / 2, "up": math.pi}  # about t₀, as the sim's CURLS


def root_frame(kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangent t₀ and unit bending normal n₀ of the arc at its root (world frame).

    "down": n₀ is the unit vector of the vertical plane through t₀, perpendicular to t₀, toward
    −z; "side" and "up" turn it about t₀ by +90° and 180° (right-handed, as the simulated fingers'
    curls: a finger pointing −x curls side toward −y).
    """
    h, p = math.radians(kin.heading_deg), math.radians(kin.pitch_deg)
    t0 = np.array([math.cos(p) * math.cos(h), math.cos(p) * math.sin(h), -math.sin(p)])
    n_down = -np.array([math.sin(p) * math.cos(h), math.sin(p) * math.sin(h), math.cos(p)])
    a = _CURL_ANGLE[kin.curl]
    n0 = n_down * math.cos(a) + np.cross(t0, n_down) * math.sin(a)
    return t0, n0


def _along(kappa: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin(κs)/κ and (1 − cos κs)/κ, finite at κ = 0 (np.sinc: sin(πx)/(πx))."""
    a = s * np.sinc(kappa * s / np.pi)
    b = 0.5 * kappa * s**2 * np.sinc(kappa * s / (2 * np.pi)) ** 2
    return a, b


def arc_points(
    kin: Kinematics, y: np.ndarray, base_xyz: np.ndarray, s: np.ndarray | None = None
) -> np.ndarray:
    """Points of the finger's arc in the world for every sample.

    Args:
        kin: the finger's kinematics.
        y: readings, shape (n,) [units.y].
        base_xyz: logged base positions, shape (n, 3) [m, world].
        s: arc lengths of the points, shape (k,) in [0, L] (default 41 points from root to tip).
    Returns:
        array (n, k, 3) [m].
    """
    y = np.atleast_1d(np.asarray(y, float))
    base = np.asarray(base_xyz, float).reshape(-1, 3)
    s = np.linspace(0.0, kin.length_m, 41) if s is None else np.asarray(s, float)
    t0, n0 = root_frame(kin)
    a, b = _along(kin.curvature(y)[:, None], s[None, :])
    root = base + np.asarray(kin.origin_m)
    return root[:, None, :] + a[..., None] * t0 + b[..., None] * n0


def _lowest_s(kin: Kinematics, kappa: np.ndarray) -> np.ndarray:
    """Arc length of the lowest point for each curvature: the smallest z among s = 0, s = L and
    the stationary points of z(s) = t₀z·sin(κs)/κ + n₀z·(1 − cos κs)/κ inside (0, L)."""
    t0, n0 = root_frame(kin)
    L = kin.length_m
    # dz/ds = t₀z cos κs + n₀z sin κs = 0  ⇔  κs = δ + jπ with δ = atan2(−t₀z, n₀z)
    delta = math.atan2(-t0[2], n0[2])
    j = np.arange(-4, 5)
    with np.errstate(divide="ignore", invalid="ignore"):
        cand = (delta + j[None, :] * np.pi) / kappa[:, None]
    ok = np.isfinite(cand) & (cand > 0) & (cand < L)
    cand = np.where(ok, cand, 0.0)  # s = 0 stands in for the discarded ones
    cand = np.concatenate([np.zeros((kappa.size, 1)), np.full((kappa.size, 1), L), cand], axis=1)
    a, b = _along(kappa[:, None], cand)
    z = a * t0[2] + b * n0[2]
    return cand[np.arange(kappa.size), np.argmin(z + 1e-15 * cand, axis=1)]  # ties: nearer root


def contact_points(
    kin: Kinematics, y: np.ndarray, base_xyz: np.ndarray, point: str = "lowest"
) -> np.ndarray:
    """The finger's contact point in the world for every sample (module docstring: which point).

    Args:
        kin: the finger's kinematics.
        y: readings, shape (n,) [units.y].
        base_xyz: logged base positions, shape (n, 3) [m, world].
        point: "lowest" (the arc's lowest point) or "tip" (its end).
    Returns:
        array (n, 3) [m].
    Raises:
        ValueError: an unknown ``point``, arrays of different lengths, or non-finite input.
    """
    if point not in POINTS:
        raise ValueError(f"contact_points(point={point!r}): expected one of {list(POINTS)}")
    y = np.atleast_1d(np.asarray(y, float))
    base = np.asarray(base_xyz, float).reshape(-1, 3)
    if y.shape[0] != base.shape[0]:
        raise ValueError(
            f"contact_points: {y.shape[0]} readings but {base.shape[0]} base positions"
        )
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(base))):
        raise ValueError("contact_points: readings and base positions must be finite")
    kappa = kin.curvature(y)
    s = np.full(y.shape, kin.length_m) if point == "tip" else _lowest_s(kin, kappa)
    t0, n0 = root_frame(kin)
    a, b = _along(kappa, s)
    return base + np.asarray(kin.origin_m) + a[:, None] * t0 + b[:, None] * n0


def world_positions(
    samples: pd.DataFrame, kin: Kinematics, point: str = "lowest", where: str = "runs.csv"
) -> pd.DataFrame:
    """``samples`` with the contact point in the world added: columns ``xw_m``, ``yw_m``, ``zw_m``
    and the curvature ``kappa_1_m`` [1/m].

    Args:
        samples: runs.csv rows with ``y`` (the reading) and the base position ``x_m``, ``y_m``,
            ``z_m`` [m, world].
        kin: the finger's kinematics (setup.json ``kinematics``).
        point: see :func:`contact_points`.
        where: the file named in errors.
    Raises:
        ValueError: a missing column (named).
    """
    missing = [c for c in ("y", "x_m", "y_m", "z_m") if c not in samples.columns]
    if missing:
        raise ValueError(
            f"{where}: world positions need the reading y and the base position x_m, y_m, z_m; "
            f"missing {missing}"
        )
    p = contact_points(
        kin, samples["y"].to_numpy(), samples[["x_m", "y_m", "z_m"]].to_numpy(), point
    )
    return samples.assign(
        xw_m=p[:, 0], yw_m=p[:, 1], zw_m=p[:, 2], kappa_1_m=kin.curvature(samples["y"].to_numpy())
    )


def first_touch_offset(
    kin: Kinematics, y: float, base_xyz, height_m: float, direction=(1.0, 0.0), n: int = 801
) -> float:
    """How far behind the part that first meets an object the map puts the contact.

    A finger moving along ``direction`` (unit vector in the table plane) meets an object of
    height ``height_m`` with the foremost point of its surface at or below that height, not
    necessarily with its lowest point (where :func:`contact_points` places the sample). The
    difference, lowest-point coordinate minus foremost coordinate along ``direction`` [m], is the
    front-edge error that map should show (≤ 0 for a thin finger). The surface is taken as the
    arc's points at or below ``height_m + radius_m`` pushed ``radius_m`` forward (the block's
    ``radius_m``; 0: the centre line).

    Args:
        kin: the finger's kinematics; y: its (free) reading; base_xyz: base position [m].
        height_m: the object's top above the table (z = 0) [m].
        direction: pass direction (x, y) in the world.
        n: points sampled along the arc.
    Returns:
        the offset [m], NaN when no point of the arc is at or below ``height_m``.

    Dissertation: §6.5 (front edges met higher up the finger), beyond the paper.
    """
    u = np.asarray(direction, float)
    u = np.r_[u / np.linalg.norm(u), 0.0]
    pts = arc_points(
        kin, [y], np.asarray(base_xyz, float)[None, :], np.linspace(0, kin.length_m, n)
    )[0]
    low = contact_points(kin, [y], np.asarray(base_xyz, float)[None, :])[0]
    below = pts[:, 2] <= height_m + kin.radius_m
    if not below.any():
        return math.nan
    return float(low @ u - np.max(pts[below] @ u) - kin.radius_m)
