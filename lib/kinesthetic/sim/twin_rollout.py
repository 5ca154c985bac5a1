"""The free finger's open-loop records for the twin's calibration, many parameter sets at once,
threaded with :mod:`mujoco.rollout`.

:func:`free_records` returns what
:func:`kinesthetic.sim.plants.soft_finger_calibration._record` returns — the noise-free curvature
κ [1/m] of :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger` in the free scene, settled at
rest by its own ``reset``, then driven by the command p for one sample each — for every
parameter set of a batch: the models go to one ``Rollout.rollout`` call per chunk of samples
(the command, known in advance, is the open-loop control), on ``nthread`` threads, with no
Python per sample. The free scene holds nothing the finger can reach (the table lies below its
length) and the base stays at its start, so the model is :func:`rigid_base`'s: the base welded
where its servos hold it, collision detection off; the reading differs from SoftFinger's by a
fraction of the measurement noise (tests/test_twin_rollout.py states the bound).

Dissertation: §7.4 (the PRBS records the twin is fitted to).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import mujoco.rollout
import numpy as np

from kinesthetic.sim.plants import soft_finger as sf
from kinesthetic.sim.plants.mujoco_plant import BAD_WARNINGS

__all__ = ["free_records"]

CHUNK_STEPS = 5000  # physics steps per rollout call: runs × steps × state doubles stay small
_BASE_JOINTS = ("arm", "drive", "lift", "roll")
_BASE_ACTUATORS = ("a_arm", "a_drive", "a_lift", "a_roll")


def rigid_base(f: sf.SoftFinger) -> mujoco.MjModel:
    """``f``'s model with the base held rigidly where the servos hold it at rest (the base joints
    and servos removed, the base at the scene's start, the wrist unrolled, the static bodies
    fused), without the table, the touch sensors, collision detection and the finger's geoms
    (each segment keeps the mass and inertia its capsule gave it, so the dynamics are the same
    to the last bit; the kinematics skip the geoms): for a scene with nothing the finger
    reaches and a base that does not move. The servos' compliance is gone (the finger's weight
    sags the servo-held base by ≈ 4 µm), so the reading differs by a fraction of the noise
    (tests/test_twin_rollout.py)."""
    if f.scene.objects:
        raise ValueError(f"rigid_base: scene {f.scene.name!r} has objects the finger may touch")
    spec = mujoco.MjSpec.from_string(f.xml)
    for name in _BASE_JOINTS:
        spec.delete(spec.joint(name))
    for name in _BASE_ACTUATORS:
        spec.delete(spec.actuator(name))
    for i in range(1, f.physics.n_segments + 1):
        spec.delete(spec.sensor(f"touch{i}"))
        spec.delete(spec.site(f"touch{i}"))
    spec.delete(spec.geom("table__0"))
    st = f.scene.start
    spec.body("base").pos = [st.x, st.y, st.z]
    spec.compiler.fusestatic = True
    with_geoms = spec.compile()
    for i in range(1, f.physics.n_segments + 1):  # the capsules' inertia, stated explicitly
        b = spec.body(f"seg{i}")
        j = mujoco.mj_name2id(with_geoms, mujoco.mjtObj.mjOBJ_BODY, f"seg{i}")
        b.explicitinertial = True
        b.mass, b.ipos = with_geoms.body_mass[j], with_geoms.body_ipos[j]
        b.iquat, b.inertia = with_geoms.body_iquat[j], with_geoms.body_inertia[j]
        spec.delete(spec.geom(f"finger_{i}"))
    spec.delete(spec.site("tip"))
    m = spec.compile()
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return m


def free_model(physics: Mapping[str, Any]) -> tuple[mujoco.MjModel, sf.SoftFinger]:
    """The free finger with ``physics`` (noise-free, reading κ) and its :func:`rigid_base` model."""
    f = sf.SoftFinger(
        "free", noise_std_kohm=0.0, sensor_gain_kohm_m=1.0, sensor_offset_kohm=0.0, **physics
    )
    ph = f.physics
    if f.scene.start.z <= ph.length_m + ph.radius_m + 0.01:
        raise RuntimeError("free_model: the free scene's finger could reach the table")
    return rigid_base(f), f


def free_records(
    p: np.ndarray, physics: Sequence[Mapping[str, Any]], *, nthread: int | None = None
) -> np.ndarray:
    """κ [1/m] of the free finger at rest then driven by p, for each parameter set.

    Args:
        p: commanded pressures [kPa], one per sample (held for the sample).
        physics: one mapping of :class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics`
            fields per run (the same ``timestep_s``, sample time and ``settle_s`` for all).
        nthread: rollout threads (default: the machine's cores, at most one per run).
    Returns:
        Array (len(physics), len(p) + 1): κ after the settle at p = 0, then after each sample.
    Raises:
        SimulationError: the physics diverged (MuJoCo's state checks).
    """
    p = np.asarray(p, float)
    built = [free_model(ph) for ph in physics]
    models = [m for m, _ in built]
    f = built[0][1]
    timing = {(round(g.dt / g.physics.timestep_s), g.physics.settle_s) for _, g in built}
    if len(timing) != 1:
        raise ValueError("free_records: the parameter sets have different steps or settles")
    nstep = round(f.dt / f.physics.timestep_s)
    n_settle = round(f.physics.settle_s / f.physics.timestep_s)
    m0 = models[0]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty((len(models), mujoco.mj_stateSize(m0, spec)))
    d0 = mujoco.MjData(m0)
    mujoco.mj_getState(m0, d0, state[0], spec)
    state[:] = state[0]  # at rest, straight, p = 0 (SoftFinger.reset before its settle)
    hinges = 1 + np.array(  # the full-physics state is (time, qpos, qvel, act)
        [
            m0.jnt_qposadr[mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_JOINT, f"j{i}")]
            for i in range(1, f.physics.n_segments + 1)
        ]
    )
    length = np.array([g.physics.length_m for _, g in built])[:, None]
    n_thread = min(len(models), os.cpu_count() or 1) if nthread is None else int(nthread)
    datas = [mujoco.MjData(m0) for _ in range(max(n_thread, 1))]
    warn = np.array([int(getattr(mujoco.mjtWarning, w)) for w in BAD_WARNINGS])
    kappa = np.empty((len(models), p.size + 1))
    with mujoco.rollout.Rollout(nthread=n_thread) as pool:

        def run(u: np.ndarray, steps: int) -> np.ndarray:
            """Roll every model ``steps`` steps on from ``state`` under the per-step command u."""
            nonlocal state
            control = np.broadcast_to(u.reshape(1, steps, 1), (len(models), steps, 1))
            out, _ = pool.rollout(models, datas, state, np.ascontiguousarray(control))
            state = out[:, -1].copy()
            return out

        if n_settle:
            run(np.zeros(n_settle), n_settle)
        kappa[:, 0] = state[:, hinges].sum(axis=1) / length[:, 0]
        per = max(1, CHUNK_STEPS // nstep)  # samples per call
        for k0 in range(0, p.size, per):
            k1 = min(k0 + per, p.size)
            out = run(np.repeat(p[k0:k1], nstep), (k1 - k0) * nstep)
            kappa[:, k0 + 1 : k1 + 1] = (
                out[:, nstep - 1 :: nstep][:, :, hinges].sum(axis=2) / length
            )
    if any(d.warning.number[warn].any() for d in datas) or not np.isfinite(kappa).all():
        raise sf.SimulationError(
            "free_records: MuJoCo state diverged; the physics parameters make the model "
            f"unstable: {[dict(ph) for ph in physics]}"
        )
    return kappa
