"""The ARX soft finger on a moving base over boxes: a geometric contact model (Ch. 7).

:class:`ArxContactFinger` wraps :class:`kinesthetic.sim.plants.arx.ArxFinger` (the published Ch. 7
model, Eq. 7.10–7.11, with its equation noise and pressure regulator) and adds what the ARX
model cannot know — where the finger is and what it meets:

- geometry (planar, the finger's bending plane is the world x–z plane through the base): the
  finger is the constant-curvature arc of :class:`kinesthetic.sim.plants.static_map.FingerGeometry`
  (length 0.08 m, 135° full bend, rest pose of §5.3.2 — assumptions stated there), leaving the
  base horizontally along ``direction`` · x and bending down; its bend angle grows linearly with
  the curvature signal, θ(y) = θ_rest + (θ_full − θ_rest) · y / ``full_scale``;
- boxes: axis-aligned boxes on the table (z = 0), the parts of a
  :class:`kinesthetic.io.scenes.Scene`; a box counts when its y-footprint contains the base y;
- contact level: for the current base position, L = the smallest signal y ≥ 0 at which the arc
  touches a box (a box top or side; found by scanning θ and bisecting, ``level_tol``), +∞ when
  no bend up to θ_full reaches one;
- contact: the ARX model gives the free signal y_f (what the finger would read unimpeded);
  the sensor reads y = y_f while y_f ≤ L and y = L + κ·(y_f − L) once y_f > L, κ = ``blocked_gain``
  ∈ [0, 1] (0: the box stops the bending — the signal is capped where the fingertip meets the
  box; > 0: the impeded soft finger still bends a little, at κ times the free rate).
  ``truth["contact"]`` is True while y_f > L.
- the base: ``set_base(x, y, z)`` places it (kinematically: the base is where it was told at the
  next sample; the trajectory, e.g. a trapezoidal sweep, is the caller's ``base_path``).

Written by hand: no library models a soft finger against boxes.

Dissertation: §7.5.3 (compliant touch, the 0.03 m box of §5.3.2), §7.5.4 and §7.6 (edges,
dragging over boxes), Eq. (7.10)–(7.11).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from kinesthetic.io.scenes import BoxPart, Scene
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.plants.static_map import FingerGeometry

__all__ = ["ArxContactFinger"]


class ArxContactFinger:
    """ArxFinger + base position + boxes → curvature signal capped by contact (see module doc).

    Args:
        finger: the ARX finger (its ``dt``, ``pressure_unit``, noise and regulator are used).
        scene: the boxes (only :class:`BoxPart` parts; the table itself is not an obstacle).
        full_scale: signal y [model units, "kΩ"] at which the bend reaches θ_full (> 0).
        geometry: the finger's arc (default :class:`FingerGeometry`()).
        direction: +1 or −1, the world x direction the finger extends in from its base.
        blocked_gain: κ ∈ [0, 1].
        level_tol: bisection tolerance of the contact level, as a fraction of ``full_scale``.
    Raises:
        ValueError: bad argument (named), or a scene part that is not a box.

    Dissertation: §7.5.3, §7.5.4, §7.6.
    """

    def __init__(
        self,
        finger: ArxFinger,
        scene: Scene,
        full_scale: float,
        *,
        geometry: FingerGeometry | None = None,
        direction: int = -1,
        blocked_gain: float = 0.0,
        level_tol: float = 1e-5,
    ) -> None:
        if not (math.isfinite(full_scale) and full_scale > 0):
            raise ValueError(f"ArxContactFinger(full_scale={full_scale!r}): expected a signal > 0")
        if direction not in (1, -1):
            raise ValueError(f"ArxContactFinger(direction={direction!r}): expected +1 or -1")
        if not 0.0 <= blocked_gain <= 1.0:
            raise ValueError(
                f"ArxContactFinger(blocked_gain={blocked_gain!r}): expected κ in [0, 1]"
            )
        if not 0 < level_tol < 0.1:
            raise ValueError(f"ArxContactFinger(level_tol={level_tol!r}): expected 0 < tol < 0.1")
        self.boxes: list[BoxPart] = []
        for obj in scene.objects:
            for part in obj.parts:
                if not isinstance(part, BoxPart):
                    raise ValueError(
                        f"ArxContactFinger: scene {scene.name!r} object {obj.name!r} has a "
                        f"{type(part).__name__}; only boxes are modelled"
                    )
                self.boxes.append(part)
        self.finger, self.scene = finger, scene
        self.geometry = geometry if geometry is not None else FingerGeometry()
        self.full_scale, self.direction = float(full_scale), int(direction)
        self.blocked_gain, self.level_tol = float(blocked_gain), float(level_tol)
        self.dt, self.pressure_unit = finger.dt, finger.pressure_unit
        self._base = np.array([scene.start.x, scene.start.y, scene.start.z], dtype=float)
        self._s = np.linspace(0.0, self.geometry.length_m, 200)  # arc length of the arc's points
        self._grid = np.linspace(0.0, self.full_scale, 201)
        self._grid_arcs = self._arc(self._grid)
        self.truth: dict[str, Any] = {}
        self.reset()

    # --- geometry ---------------------------------------------------------------------------
    def theta(self, y: float) -> float:
        """Bend angle [rad] for the curvature signal y."""
        g = self.geometry
        return g.theta_rest + (g.theta_full - g.theta_rest) * float(y) / self.full_scale

    def _arc(self, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each signal in ``ys``: the arc's 200 points as offsets (Δx, −Δz) from the base [m]."""
        g = self.geometry
        th = np.maximum(
            g.theta_rest + (g.theta_full - g.theta_rest) * np.asarray(ys, float) / self.full_scale,
            1e-9,
        )
        r = g.length_m / th[:, None]
        return self.direction * r * np.sin(self._s / r), r * (1.0 - np.cos(self._s / r))

    def _touches(
        self, arc: tuple[np.ndarray, np.ndarray], boxes: list[tuple[float, float, float, float]]
    ) -> np.ndarray:
        """For each arc of :meth:`_arc`: does it enter one of ``boxes`` (x0, x1, z0, top)?"""
        x = self._base[0] + arc[0]
        z = self._base[2] - arc[1]
        hit = np.zeros(len(x), bool)
        for x0, x1, z0, top in boxes:
            hit |= np.any((x >= x0) & (x <= x1) & (z <= top) & (z >= z0), axis=1)
        return hit

    def contact_level(self) -> float:
        """L: the smallest signal at which the finger touches a box from the current base (+inf if none).

        The first touching signal of a grid of 201 over [0, full scale] (their arcs, which do not
        depend on the base, computed once), then bisection to ``level_tol``."""
        bx, by = self._base[0], self._base[1]
        reach = self.geometry.length_m
        boxes = []
        for b in self.boxes:
            x0, x1, y0, y1 = b.bounds()
            if y0 <= by <= y1 and x1 >= bx - reach and x0 <= bx + reach:
                boxes.append((x0, x1, b.z0, b.top))
        if not boxes:
            return math.inf
        hits = np.flatnonzero(self._touches(self._grid_arcs, boxes))
        if hits.size == 0:
            return math.inf
        if hits[0] == 0:
            return 0.0
        lo, hi = float(self._grid[hits[0] - 1]), float(self._grid[hits[0]])
        while hi - lo > self.level_tol * self.full_scale:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if self._touches(self._arc(np.array([mid])), boxes)[0] else (mid, hi)
        return hi

    # --- Plant protocol ---------------------------------------------------------------------
    def set_base(self, x: float, y: float, z: float, roll: float = 0.0, yaw: float = 0.0) -> None:
        """Place the base at (x, y, z) [m] (world frame, table top z = 0); planar model: roll = yaw = 0."""
        xyz = np.array([x, y, z], dtype=float)
        if not np.isfinite(xyz).all() or z <= 0:
            raise ValueError(
                f"ArxContactFinger.set_base(x={x!r}, y={y!r}, z={z!r}): expected finite "
                "coordinates with the base above the table (z > 0)"
            )
        if roll != 0.0 or yaw != 0.0:
            raise ValueError(
                f"ArxContactFinger.set_base(roll={roll!r}, yaw={yaw!r}): the model is planar; "
                "expected roll = yaw = 0"
            )
        self._base = xyz

    def _sense(self, y_free: float) -> float:
        level = self.contact_level()
        contact = y_free > level
        y = level + self.blocked_gain * (y_free - level) if contact else y_free
        self.truth = {
            "contact": bool(contact),
            "p_meas": self.finger.truth["p_meas"],
            "p_cmd": self.finger.truth["p_cmd"],
            "free_signal": y_free,
            "contact_level": level,
            "base_xyz_m": tuple(float(v) for v in self._base),
        }
        return y

    def reset(self) -> float:
        """Deflate the finger (ArxFinger.reset) at the current base; return the signal at rest."""
        return self._sense(self.finger.reset())

    def step(self, p: float) -> float:
        """Command pressure ``p`` [kPa] for one sample; return the (possibly capped) signal."""
        return self._sense(self.finger.step(p))
