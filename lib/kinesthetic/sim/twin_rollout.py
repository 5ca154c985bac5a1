"""The free finger's open-loop records for the twin's calibration, many parameter sets at once,
threaded with :mod:`mujoco.rollout`.

:func:`free_records` returns what
:func:`kinesthetic.sim.plants.soft_finger_calibration._record` returns — the noise-free curvature
κ [1/m] of :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger` in the free scene, settled at
rest by its own ``reset``, then driven by the command p for one sample each — for every
parameter set of a batch: the models go to one ``Rollout.rollout`` call per chunk of samples
(the command, known in advance, is the open-loop control), on ``nthread`` threads, with no
Python per sample. The free scene holds nothing the finger can reach (the table lies below its
length), so collision detection, which finds nothing, is switched off; with no constraint the
physics is the same step for step (tests/test_twin_rollout.py states the agreement).

Dissertation: §7.4 (the PRBS records the twin is fitted to).
Used in: :mod:`kinesthetic.sim.twin` (the residuals and their finite-difference Jacobian).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import mujoco.rollout
import numpy as np

from kinesthetic.sim.plants import soft_finger as sf
from kinesthetic.sim.plants.mujoco_finger import _BAD_WARNINGS

__all__ = ["free_records"]

CHUNK_STEPS = 5000  # physics steps per rollout call: runs × steps × state doubles stay small


def _finger(physics: Mapping[str, Any]) -> sf.SoftFinger:
    f = sf.SoftFinger(
        "free", noise_std_kohm=0.0, sensor_gain_kohm_m=1.0, sensor_offset_kohm=0.0, **physics
    )
    ph = f.physics
    if f.scene.objects or f.scene.start.z <= ph.length_m + ph.radius_m + 0.01:
        raise RuntimeError("free_records: the free scene's finger could reach the table")
    f.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return f


def free_records(
    p: np.ndarray, physics: Sequence[Mapping[str, Any]], *, nthread: int | None = None
) -> np.ndarray:
    """κ [1/m] of the free finger at rest then driven by p, for each parameter set.

    Args:
        p: commanded pressures [kPa], one per sample (held for the sample).
        physics: one mapping of :class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics`
            fields per run (the same ``timestep_s`` for all).
        nthread: rollout threads (default: the machine's cores, at most one per run).
    Returns:
        Array (len(physics), len(p) + 1): κ after the settle, then after each sample.
    Raises:
        SimulationError: the physics diverged (MuJoCo's state checks).
    """
    p = np.asarray(p, float)
    fingers = [_finger(ph) for ph in physics]
    models = [f.model for f in fingers]
    nstep = {round(f.dt / f.physics.timestep_s) for f in fingers}
    if len(nstep) != 1:
        raise ValueError("free_records: the parameter sets have different physics steps")
    (nstep,) = nstep
    m0 = models[0]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(m0, spec)
    state = np.empty((len(fingers), nstate))
    kappa = np.empty((len(fingers), p.size + 1))
    for i, f in enumerate(fingers):
        kappa[i, 0] = f.reset()  # the finger's own settle; gain 1, offset 0: the reading is κ
        mujoco.mj_getState(f.model, f.data, state[i], spec)
    hinges = 1 + fingers[0]._hinge_qadr  # the full-physics state is (time, qpos, qvel, act)
    length = np.array([f.physics.length_m for f in fingers])[:, None]
    p_id = fingers[0]._act_p
    n_thread = min(len(fingers), os.cpu_count() or 1) if nthread is None else int(nthread)
    datas = [mujoco.MjData(m0) for _ in range(max(n_thread, 1))]
    warn = np.array([int(getattr(mujoco.mjtWarning, w)) for w in _BAD_WARNINGS])
    per = max(1, CHUNK_STEPS // nstep)  # samples per call
    control = np.zeros((len(fingers), per * nstep, m0.nu))
    traj = np.empty((len(fingers), per * nstep, nstate))
    sens = np.empty((len(fingers), per * nstep, m0.nsensordata))
    with mujoco.rollout.Rollout(nthread=n_thread) as pool:
        for k0 in range(0, p.size, per):
            k1 = min(k0 + per, p.size)
            steps = (k1 - k0) * nstep
            control[:, :steps, p_id] = np.repeat(p[k0:k1], nstep)
            out, _ = pool.rollout(  # a short last chunk: the wrapper's own contiguous outputs
                models,
                datas,
                state,
                control[:, :steps],
                state=traj if steps == traj.shape[1] else None,
                sensordata=sens if steps == sens.shape[1] else None,
            )
            ends = out[:, nstep - 1 :: nstep]
            kappa[:, k0 + 1 : k1 + 1] = ends[:, :, hinges].sum(axis=2) / length
            state = out[:, -1].copy()
    if any(d.warning.number[warn].any() for d in datas) or not np.isfinite(kappa).all():
        raise sf.SimulationError(
            "free_records: MuJoCo state diverged; the physics parameters make the model "
            f"unstable: {[dict(ph) for ph in physics]}"
        )
    return kappa
