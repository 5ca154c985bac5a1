"""What the two MuJoCo fingers share: a sample period of whole physics steps, the base target's
checks, and the plant's reset/step cycle with MuJoCo's own divergence checks.

:class:`MujocoPlant` holds the cycle; a finger (the Ch. 6 multi-link finger, the Ch. 7 soft
finger) builds its model and says how its base is placed at reset and driven each sample, what
its pressure input accepts, what it observes, and which of its parameters govern stability (the
error message names them).

Dissertation: §6.2 (the multi-link finger), §7.2–7.5 (the soft finger).
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

__all__ = ["BAD_WARNINGS", "MujocoPlant", "SimulationError", "steps_per_sample"]

#: MuJoCo's warnings that mean the state diverged
BAD_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL")


class SimulationError(RuntimeError):
    """The physics diverged (non-finite or exploding state); the message names the parameters."""


def steps_per_sample(dt: Any, timestep_s: float) -> int:
    """The physics steps in one sample period ``dt`` [s].

    Raises:
        ValueError: ``dt`` is not a positive integer multiple of ``timestep_s``.
    """
    ok = isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0
    n = round(dt / timestep_s) if ok else 0
    if n < 1 or abs(n * timestep_s - dt) > 1e-9:
        raise ValueError(
            f"dt={dt!r}: expected a positive integer multiple of timestep_s={timestep_s}"
        )
    return n


class MujocoPlant:
    """The reset/step cycle of a MuJoCo finger (a :class:`~kinesthetic.sim.plants.base.Plant`).

    A subclass sets ``model``, ``data``, ``physics`` (with ``settle_s``, ``timestep_s`` and
    ``workspace_m``), ``seed``, ``_nstep`` (:func:`steps_per_sample`), ``_act_p`` and
    ``_target``, calls :meth:`_init_warnings`, and defines :meth:`_place_base` (at reset),
    :meth:`_drive_base` (every sample), :meth:`_observe` and ``STABILITY_PARAMETERS``.
    """

    #: the physics fields named when the state diverges
    STABILITY_PARAMETERS: tuple[str, ...] = ()

    def _p_expected(self) -> str:
        """What :meth:`step` accepts, for its error message."""
        return "a finite number"

    def _init_warnings(self) -> None:
        self._warn_idx = np.array([int(getattr(mujoco.mjtWarning, w)) for w in BAD_WARNINGS])

    def _check_base_target(self, vals: dict[str, Any]) -> None:
        """Finite values, and x, y, z inside the physics' ``workspace_m`` (naming the axis)."""
        for k, v in vals.items():
            if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise ValueError(f"set_base {k}={v!r}: expected a finite number")
        for k, (lo, hi) in zip("xyz", self.physics.workspace_m):
            if not lo <= vals[k] <= hi:
                raise ValueError(
                    f"set_base {k}={vals[k]!r} m is outside the reachable workspace "
                    f"[{lo}, {hi}] m (physics parameter workspace_m)"
                )

    def reset(self) -> float:
        """Base at its target (the scene's start until ``set_base``), finger settled at p = 0 for
        ``settle_s``; returns the signal there."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._rng = np.random.default_rng(self.seed)
        self._place_base()
        mujoco.mj_forward(m, d)
        self._warn0 = d.warning.number[self._warn_idx].copy()
        n_settle = round(self.physics.settle_s / self.physics.timestep_s)
        if n_settle:
            self._physics_steps(n_settle)
        d.time = 0.0
        return self._observe()

    def step(self, p: float) -> float:
        """Apply command ``p`` for one sample period; return the signal at its end.

        Raises:
            ValueError: p is not a finite number.
            SimulationError: the physics diverged during the step.
        """
        if not isinstance(p, (int, float, np.floating, np.integer)) or not math.isfinite(p):
            raise ValueError(f"step p={p!r}: expected {self._p_expected()}")
        self.data.ctrl[self._act_p] = float(p)
        self._drive_base()
        self._physics_steps(self._nstep)
        return self._observe()

    def _physics_steps(self, n: int) -> None:
        m, d = self.model, self.data
        mujoco.mj_step(m, d, nstep=n)
        bad = (d.warning.number[self._warn_idx] > self._warn0).any()  # MuJoCo's own state checks
        if bad or not math.isfinite(float(d.qpos.sum()) + float(d.qvel.sum())):
            named = ", ".join(f"{k}={getattr(self.physics, k)}" for k in self.STABILITY_PARAMETERS)
            raise SimulationError(
                f"MuJoCo state diverged (non-finite or exploding accelerations) near "
                f"t={d.time:.3f} s; the physics parameters make the model unstable: {named}"
            )
