"""How far the twin's finger is from every geom it may touch, from full-physics states: the test
that lets :func:`kinesthetic.sim.twin_montecarlo.simulate_twin_runs` step a run in free motion
more coarsely while nothing is within reach.

The finger's capsules are its planar chain: the base slides (x, y, z), the wrist roll about the
finger axis, the mount's fixed orientation, then one segment per hinge, each turned by the sum of
the hinge angles up to it. The gap is a lower bound of the distance: the capsules' axis-aligned
boxes (end points ± radius) against the static geoms' world boxes (MuJoCo's ``geom_aabb``), a
plane as a half-space, less the geoms' contact margins.

Dissertation: §7.5 (the finger and its scenes).
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["Clearance"]

_BASE_SLIDES = ("arm", "drive", "lift")


class Clearance:
    """The gap [m] between the finger of a :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger`
    model and the static geoms it may collide with, for many full-physics states at once."""

    def __init__(self, model: mujoco.MjModel, n_segments: int, segment_m: float, radius_m: float):
        """Raises ValueError when the model is not one this test covers: explicit contact pairs,
        a geom the finger may collide with that is not static, a base without its slides."""

        def jid(name: str) -> int:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise ValueError(f"Clearance: the model has no joint {name!r}")
            return int(j)

        if model.npair:
            raise ValueError("Clearance: the model declares explicit contact pairs")
        fingers = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"finger_{i}")
            for i in range(1, n_segments + 1)
        ]
        others = [
            g
            for g in range(model.ngeom)
            if g not in fingers
            and any(
                model.geom_contype[g] & model.geom_conaffinity[f]
                or model.geom_contype[f] & model.geom_conaffinity[g]
                for f in fingers
            )
        ]
        if any(model.geom_bodyid[g] != 0 for g in others):
            raise ValueError("Clearance: a geom the finger may touch is not static")
        d = mujoco.MjData(model)
        mujoco.mj_kinematics(model, d)  # qpos0: the base slides and the roll at 0
        mount = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "mount")
        roll = jid("roll")
        self._q_slides = 1 + model.jnt_qposadr[[jid(n) for n in _BASE_SLIDES]]
        self._q_roll = 1 + model.jnt_qposadr[roll]
        self._q_hinges = 1 + model.jnt_qposadr[[jid(f"j{i}") for i in range(1, n_segments + 1)]]
        self._origin = d.xpos[mount].copy()
        self._rot0 = d.xmat[mount].reshape(3, 3).copy()
        k = d.xaxis[roll].copy()
        self._axis = k
        self._cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        self._seg, self._r = float(segment_m), float(radius_m)
        top = max(float(model.geom_margin[f]) for f in fingers)
        planes = [g for g in others if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
        boxes = [g for g in others if g not in planes]
        self._normal = d.geom_xmat[planes].reshape(-1, 3, 3)[:, :, 2].copy()
        self._level = np.einsum("gj,gj->g", d.geom_xpos[planes], self._normal)
        self._plane_margin = model.geom_margin[planes] + top
        rot = d.geom_xmat[boxes].reshape(-1, 3, 3)
        centre = d.geom_xpos[boxes] + np.einsum("gij,gj->gi", rot, model.geom_aabb[boxes, :3])
        half = np.einsum("gij,gj->gi", np.abs(rot), model.geom_aabb[boxes, 3:])
        self._lo, self._hi = centre - half, centre + half
        self._box_margin = model.geom_margin[boxes] + top

    def points(self, states: np.ndarray) -> np.ndarray:
        """The finger's joint points in the world, shape (..., n_segments + 1, 3), from
        full-physics states (..., nstate): the mount, then each segment's far end."""
        th = np.cumsum(states[..., self._q_hinges], axis=-1)
        step = self._seg * np.stack([np.cos(th), np.zeros_like(th), -np.sin(th)], axis=-1)
        local = np.concatenate([np.zeros(step.shape[:-2] + (1, 3)), np.cumsum(step, axis=-2)], -2)
        a = states[..., self._q_roll][..., None, None]
        turn = np.cos(a) * np.eye(3) + np.sin(a) * self._cross
        turn = turn + (1 - np.cos(a)) * np.outer(self._axis, self._axis)  # Rodrigues
        rot = turn @ self._rot0
        world = np.einsum("...ij,...pj->...pi", rot, local)
        return world + (self._origin + states[..., self._q_slides])[..., None, :]

    def gap(self, states: np.ndarray, over: int | None = None) -> np.ndarray:
        """The smallest gap [m] between the finger's capsules and the geoms, shape (...); with
        ``over``, the gap of the boxes each capsule sweeps over that axis of the states (a
        lower bound of each state's gap, that axis reduced)."""
        p = self.points(states)
        a, b = p[..., :-1, :], p[..., 1:, :]
        lo, hi = np.minimum(a, b) - self._r, np.maximum(a, b) + self._r
        h = p @ self._normal.T - self._level  # height of each point above each plane
        if over is not None:
            lo, hi, h = lo.min(axis=over), hi.max(axis=over), h.min(axis=over)
        out = np.full(lo.shape[:-2], np.inf)
        if self._lo.size:
            lo, hi = lo[..., None, :], hi[..., None, :]
            sep = np.maximum(self._lo - hi, lo - self._hi).max(axis=-1) - self._box_margin
            out = np.minimum(out, sep.min(axis=(-2, -1)))
        if self._level.size:
            sep = h.min(axis=-2) - self._r - self._plane_margin
            out = np.minimum(out, sep.min(axis=-1))
        return out
