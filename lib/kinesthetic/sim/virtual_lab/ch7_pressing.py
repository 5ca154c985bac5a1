"""The contact error runs of ``ch7_free_motion``: the MuJoCo soft finger moved by the arm into an object.

One contact run (§7.5.2's setting — the finger on the 30° mount curling down, the constant or
the 6 s triangle reference, the arm moving at 0.01 m/s with a trapezoidal profile — until an
object stops it) is simulated twice with the same seed:

1. free: the arm moves the base from ``ARM_T0_S`` one way along the run's axis (Stretch z, the
   telescoping arm: world +x, the way the finger points; y, the lift: world −z, lowering it;
   x, the base drive: world +y, sideways), far enough to reach the drawn onset time and
   ``PRESS_M`` beyond; the farthest reach of the finger's surface along the motion,
   max over the segments of u·p + radius, is recorded every sample;
   (up to ``TWIN_AFTER_S`` past the onset);
2. contact: the same run with a large box whose face, normal to the motion, is placed at that
   reach's running maximum up to the drawn onset — so the finger cannot touch it before the
   onset, and meets it at the onset or at the next sample its surface reaches further.

The object is rigid and the arm keeps pressing for ``PRESS_M`` after reaching it. The truth
is the physics: ``contact_truth`` is the finger's touch sensors, from the first sample at which
the contact run departs from its free twin (a touch inside a sample that the sampled sensor
misses is still a contact), and ``contact_onset_s`` is that sample's time.

Dissertation: §7.5.2–7.5.3 (thresholds indicate an impeded motion), Fig. 7.7.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import pandas as pd

from kinesthetic.control.loop import run_loop
from kinesthetic.io.scenes import BasePose, BoxPart, Scene, SceneObject
from kinesthetic.sim.plants.soft_finger import SoftFinger
from kinesthetic.sim.virtual_lab import motion
from kinesthetic.sim.virtual_lab.soft_physics import soft_finger

START_M = (0.0, 0.0, 0.3)  # base start, high above the table
PRESS_M = 0.02  # the arm keeps moving 20 mm after the drawn onset (chosen)
#: Stretch axis → world direction of the move (the finger points along world +x)
DIRECTIONS = {"z": (1.0, 0.0, 0.0), "y": (0.0, 0.0, -1.0), "x": (0.0, 1.0, 0.0)}
DIVERGED_KOHM = 1e-6  # the contact run has departed from its free twin
TWIN_AFTER_S = 2.0  # the free twin runs this long past the drawn onset


class _Reach:
    """A SoftFinger that records the farthest reach of its surface along ``u`` each sample."""

    def __init__(self, finger: SoftFinger, u: np.ndarray) -> None:
        self.finger, self.u, self.reach = finger, u, []
        m = finger.model
        self._bodies = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"seg{i}")
            for i in range(1, finger.physics.n_segments + 1)
        ]
        self.dt, self.pressure_unit = finger.dt, finger.pressure_unit

    @property
    def truth(self) -> dict[str, Any]:
        return self.finger.truth

    def set_base(self, **target: float) -> None:
        self.finger.set_base(**target)

    def _record(self) -> None:
        d = self.finger.data
        pts = np.vstack([d.xpos[self._bodies], d.site_xpos[self.finger._tip]])
        self.reach.append(float((pts @ self.u).max()) + self.finger.physics.radius_m)

    def reset(self) -> float:
        y = self.finger.reset()
        self.reach = []
        self._record()
        return y

    def step(self, p: float) -> float:
        y = self.finger.step(p)
        self._record()
        return y


def base_path(axis: str, onset_s: float, t0_s: float, speed: float, accel: float):
    """t → base target: from START_M, one way along ``axis`` from ``t0_s``, far enough to reach
    the onset and PRESS_M beyond (trapezoidal profile)."""
    if axis not in DIRECTIONS:
        raise ValueError(f"axis={axis!r}: expected one of {sorted(DIRECTIONS)}")
    u = np.array(DIRECTIONS[axis])
    distance = speed * max(onset_s - t0_s, 0.0) + PRESS_M

    def path(t: float) -> dict:
        s, _ = motion.trapezoid(t, t0_s, distance, speed, accel)
        x, y, z = (np.array(START_M) + s * u).tolist()
        return {"x": x, "y": y, "z": z}

    return path


def obstacle(axis: str, face_m: float) -> Scene:
    """A large box beyond ``face_m`` along the move of ``axis`` (its face normal to the move)."""
    if axis == "z":
        part = BoxPart((face_m + 0.15, 0.0), (0.3, 0.4, 0.6))
    elif axis == "x":
        part = BoxPart((0.0, face_m + 0.15), (0.6, 0.3, 0.6))
    else:  # lowering: a box top at height −face_m
        part = BoxPart((0.0, 0.0), (0.6, 0.6, -face_m))
    return Scene(
        "obstacle",
        (SceneObject("obstacle", (part,)),),
        BasePose(*START_M),
        f"a box met by the finger moved along Stretch {axis}",
    )


def pressing_run(
    axis: str,
    seed: int,
    onset_s: float,
    controller_factory,
    reference_factory,
    *,
    duration_s: float,
    t0_s: float,
    speed: float,
    accel: float,
) -> tuple[pd.DataFrame, float]:
    """One contact run (module doc): the log of :func:`run_loop` and the true onset [s].

    Raises:
        RuntimeError: the finger never meets the object within ``duration_s``.
    """
    path = base_path(axis, onset_s, t0_s, speed, accel)
    u = np.array(DIRECTIONS[axis])
    free = _Reach(soft_finger("free", direction=1, seed=seed), u)
    free_log = run_loop(  # up to TWIN_AFTER_S past the onset: where the two runs part
        free,
        controller_factory(),
        reference_factory(),
        duration_s=min(duration_s, onset_s + TWIN_AFTER_S),
        base_path=path,
    )
    k_on = int(round(onset_s / free.dt))
    face = max(free.reach[: k_on + 1])
    finger = soft_finger(obstacle(axis, face), direction=1, seed=seed)
    log = run_loop(
        finger, controller_factory(), reference_factory(), duration_s=duration_s, base_path=path
    )
    n = len(free_log)
    departed = np.zeros(len(log), bool)
    departed[:n] = np.abs(log["y"].to_numpy()[:n] - free_log["y"].to_numpy()) > DIVERGED_KOHM
    touched = log["contact_truth"].to_numpy()
    if not (departed.any() or touched.any()):
        raise RuntimeError(
            f"pressing_run(axis={axis!r}, seed={seed}, onset_s={onset_s}): the finger never met "
            "the object"
        )
    k0 = int(np.argmax(departed | touched))
    k1 = int(np.argmax(touched)) if touched.any() else len(log)
    truth = touched.copy()
    truth[k0:k1] = True  # touched within a sample the sampled sensor missed
    log["contact_truth"] = truth
    return log, float(log["t_s"].iloc[k0])
