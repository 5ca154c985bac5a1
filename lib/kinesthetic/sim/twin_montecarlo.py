"""Monte Carlo on the physics twin: many closed-loop runs of the twin finger at once, threaded
with :mod:`mujoco.rollout`.

The twin (:mod:`kinesthetic.sim.twin`, a calibrated
:class:`~kinesthetic.sim.plants.soft_finger.SoftFinger`) runs under the dataset's controller,
sampled every h (the twin's ``h_s``), the physics in between. Per control period one
``Rollout.rollout`` call advances all M runs by the period's physics steps from their states,
each with its held pressure command and base-servo controls (threads: ``nthread``); then the M
controllers, the measurement noise and the base planners update vectorised in numpy. Per sample
k the order is :func:`kinesthetic.control.loop.run_loop`'s: y(k) read, e = r − y, u(k) = D(z) e
(clamped; the clamped u enters the history when the controller has anti-windup), base target
for t(k+1), physics for one period at u(k − d) (d = the twin's ``input_delay_samples``; u = 0,
the resting command, before the first), y(k+1).

Run m with seed s is the run ``SoftFinger(seed=s)`` makes when
:func:`~kinesthetic.control.loop.run_loop` drives it: the same settled start (settled once, the
base shifted per run: in free space the settle does not depend on where the base is), the same
noise stream (``default_rng(s).normal(0, σ)``, one draw per sample from ``reset`` on), the same
base planner (the trapezoidal profile of ``SoftFinger._drive_base``, vectorised). Differences:
MuJoCo's solver warm start is zeroed at each period here (rollout's rule) and carried over by
``SoftFinger``; with no contact there is no constraint and nothing differs, in contact the
solver's tolerance bounds it. Runs with nothing to reach and a base that does not move (a scene
without objects, no sweep) run on :func:`kinesthetic.sim.twin_rollout.rigid_base`'s model: the
base welded where its servos hold it (4 of the 12 joints gone, the static bodies fused, no
table, touch sensors, collision detection or geoms: the segments keep their capsules' inertia),
which shifts the reading by a fraction of the measurement noise (tests/test_twin_montecarlo.py
states both agreements).

A scene is a name of :data:`kinesthetic.sim.scenes.SCENES` or a
:class:`kinesthetic.io.scenes.Scene` (a dataset's declared ``scenes`` entry).

Dissertation: §7.4–7.5 (the finger, its controller Eq. 7.13–7.14), §7.5.2 (free-motion errors
and the threshold: the statistics :mod:`kinesthetic.run.montecarlo` computes from these runs).
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import mujoco.rollout
import numpy as np

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.io.scenes import Scene
from kinesthetic.sim.plants import soft_finger as sf
from kinesthetic.sim.twin import finger as twin_finger
from kinesthetic.sim.twin_clearance import Clearance
from kinesthetic.sim.twin_rollout import rigid_base

__all__ = ["TwinRuns", "Sweep", "simulate_twin_runs", "BLOCK"]

#: runs per rollout batch: the rollout writes runs × steps × state doubles per call (250 runs:
#: 3 MB), kept small so that the output can stay in the CPU cache
BLOCK = 250
_BASE_JOINTS = ("arm", "drive", "lift", "roll")
_BASE_ACTUATORS = ("a_arm", "a_drive", "a_lift", "a_roll")
#: with ``coarse_steps``: a period starts coarse when the finger is this far [m] from every geom,
#: and stays coarse when it kept :data:`KEEP_M` on the way (else it is run again at the fine step)
CLEAR_M, KEEP_M = 0.005, 0.002


@dataclass(frozen=True)
class Sweep:
    """The base's motion, the same for every run: along +x by ``distance_m`` from ``t0_s``
    at ``speed_m_s`` (trapezoidal, ``accel_m_s2``), relative to each run's start (§7.5.2: 0.01 m/s)."""

    t0_s: float
    distance_m: float
    speed_m_s: float = 0.01
    accel_m_s2: float = 0.02

    def __post_init__(self) -> None:
        for name in ("distance_m", "speed_m_s", "accel_m_s2"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"Sweep {name}={v!r}: expected a positive number")

    def offset(self, t: float) -> float:
        """x offset of the base target from its start at time t [m] (accelerate, cruise, brake)."""
        a, d = self.accel_m_s2, self.distance_m
        ta = min(self.speed_m_s / a, math.sqrt(d / a))  # a short move never reaches the speed
        v = a * ta
        tc = (d - a * ta**2) / v
        s = t - self.t0_s
        if s <= 0:
            return 0.0
        if s < ta:
            return 0.5 * a * s**2
        if s < ta + tc:
            return 0.5 * a * ta**2 + v * (s - ta)
        if s < 2 * ta + tc:
            return d - 0.5 * a * (2 * ta + tc - s) ** 2
        return d


@dataclass(frozen=True)
class TwinRuns:
    """M runs × n samples: ``t_s`` (n,); ``ref``, ``y``, ``error``, ``p_cmd``, ``p_meas`` [kPa],
    ``force`` [N] (summed touch sensors at the sample), ``base_x`` [m] (M, n); ``contact`` (M, n)
    bool (force > 0 at the sample: SoftFinger's ``truth["contact"]``); ``touched`` (M, n) bool
    (force > 0 at any physics step of the period ending at the sample, or at the sample: a touch
    between samples counts); ``seeds`` (M,). A run stopped early (``stop``) holds NaN, and no
    contact or touch, after its last sample."""

    t_s: np.ndarray
    ref: np.ndarray
    y: np.ndarray
    error: np.ndarray
    p_cmd: np.ndarray
    p_meas: np.ndarray
    force: np.ndarray
    base_x: np.ndarray
    contact: np.ndarray
    touched: np.ndarray
    seeds: np.ndarray

    def max_abs_error(self, t_min: float = -np.inf) -> np.ndarray:
        """Largest |error| of each run for t_s > t_min, shape (M,)."""
        return np.abs(self.error[:, self.t_s > t_min]).max(axis=1)


def _trapezoid(err, v, v_target, vmax, amax, h):
    """SoftFinger's planner step (``_trapezoid_velocity``), elementwise over runs and axes."""
    d = err - v_target * h
    v_rel = np.copysign(np.minimum(np.sqrt(2.0 * amax * np.abs(d)), np.abs(d) / h), d)
    want = np.minimum(np.maximum(v_target + v_rel, -vmax), vmax)
    return np.minimum(np.maximum(want, v - amax * h), v + amax * h)


def _check_controller(controller: Any, h: float) -> DiscreteController:
    if not isinstance(controller, DiscreteController):
        raise ValueError(
            f"controller: expected a DiscreteController (a setup.json entry with antiwindup "
            f"'clamp' or 'none'), got {type(controller).__name__}"
        )
    if not math.isclose(controller.dt, h, rel_tol=1e-9):
        raise ValueError(
            f"controller.dt = {controller.dt} s differs from the twin's sample time h_s = {h} s"
        )
    return controller


def simulate_twin_runs(
    twin: dict[str, Any],
    controller: DiscreteController,
    reference: Sequence[float] | np.ndarray,
    seeds: Sequence[int] | np.ndarray,
    *,
    scene: str | Scene = "free",
    curl: str = "down",
    starts: np.ndarray | None = None,
    sweep: Sweep | None = None,
    noise: bool = True,
    nthread: int | None = None,
    stop: Callable[[int, dict[str, np.ndarray]], np.ndarray] | None = None,
    coarse_steps: int | None = None,
) -> TwinRuns:
    """Simulate one closed-loop run of the twin per seed, batched (module docstring).

    Args:
        twin: the content of a twin.json (:func:`kinesthetic.sim.twin.read_twin`).
        controller: the on-board controller (a :class:`DiscreteController`, dt = twin h_s).
        reference: r(k) at t_k = k·h, shape (n,) for every run or (M, n).
        seeds: one noise seed per run (M,).
        scene: a catalogue name or a declared :class:`Scene`.
        curl: ``"down"``, ``"side"`` or ``"up"``.
        starts: per-run base start (x, y, z) [m], shape (M, 3) (default: the scene's start).
        sweep: the base motion (None: the base stays at its start).
        noise: False: the twin's noise-free reading (the predicted trace).
        nthread: rollout threads (default: the machine's cores).
        stop: ``stop(k, rows)`` after sample k, ``rows`` a block's arrays (``y``, ``error``,
            ``touched``, ... of :class:`TwinRuns`, filled up to column k): True for the runs whose
            physics may end there (their later samples are NaN); the others go on unchanged.
        coarse_steps: physics steps per sample of a period in free motion (None: the twin's own
            step throughout): a run whose finger is :data:`CLEAR_M` from every geom at the
            period's start and :data:`KEEP_M` on the way
            (:class:`~kinesthetic.sim.twin_clearance.Clearance`) takes the period at
            ``h / coarse_steps`` without collision detection; the others at the twin's step.
    Returns:
        :class:`TwinRuns`.
    Raises:
        ValueError: a controller other than a DiscreteController or with another sample time,
            a reference or starts of the wrong shape, no seeds, a start the finger cannot reach,
            ``coarse_steps`` not a positive integer.
        SimulationError: the physics diverged (a non-finite state).
    """
    h = float(twin["h_s"])
    ctrl = _check_controller(controller, h)
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    m = seeds.size
    if m == 0:
        raise ValueError("seeds: expected at least one run")
    ref = np.asarray(reference, dtype=float)
    n = ref.shape[-1]
    ref = np.broadcast_to(ref, (m, n)) if ref.ndim == 1 else ref
    if ref.shape != (m, n) or n < 2:
        raise ValueError(f"reference has shape {ref.shape}; expected (n,) or ({m}, n), n ≥ 2")
    plant = twin_finger(twin, scene, curl, **({} if noise else {"noise_std_kohm": 0.0}))
    st = plant.scene.start
    starts = np.tile([st.x, st.y, st.z], (m, 1)) if starts is None else np.asarray(starts, float)
    if starts.shape != (m, 3) or not np.isfinite(starts).all():
        raise ValueError(f"starts has shape {starts.shape}; expected ({m}, 3) finite positions")
    travel = np.zeros((m, 3))
    travel[:, 0] = sweep.distance_m if sweep is not None else 0.0
    for i, (lo, hi) in enumerate(plant.physics.workspace_m):
        ends = np.concatenate([starts[:, i], starts[:, i] + travel[:, i]])
        if ends.min() < lo or ends.max() > hi:
            raise ValueError(
                f"starts: the base {'xyz'[i]} leaves the workspace [{lo}, {hi}] m "
                "(physics parameter workspace_m)"
            )
    ph = plant.physics
    rigid = None
    if not plant.scene.objects and starts[:, 2].min() > ph.length_m + ph.radius_m + 0.01:
        # nothing the finger can reach (the table below its length): collision detection,
        # which finds nothing, is skipped; the physics is the same
        plant.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        if sweep is None:  # and the base stays put: held rigidly (module docstring)
            rigid = rigid_base(plant)
    coarse = None
    if coarse_steps is not None:
        if not (isinstance(coarse_steps, (int, np.integer)) and coarse_steps >= 1):
            raise ValueError(f"coarse_steps={coarse_steps!r}: expected an integer ≥ 1")
        fine = plant.model if rigid is None else rigid
        cm = copy.copy(fine)
        cm.opt.timestep = h / int(coarse_steps)
        cm.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        clear = None
        if not fine.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT):
            clear = Clearance(fine, ph.n_segments, ph.length_m / ph.n_segments, ph.radius_m)
        coarse = (cm, int(coarse_steps), clear)
    names = ("y", "error", "p_cmd", "p_meas", "force", "base_x", "touched")
    out = {k: np.empty((m, n)) for k in names}
    contact = np.zeros((m, n), dtype=bool)
    n_thread = (os.cpu_count() or 1) if nthread is None else int(nthread)
    with mujoco.rollout.Rollout(nthread=n_thread) as pool:
        for b0 in range(0, m, BLOCK):
            rows = slice(b0, min(b0 + BLOCK, m))
            _block(
                plant,
                ctrl,
                ref[rows],
                seeds[rows],
                starts[rows],
                sweep,
                twin,
                pool,
                max(n_thread, 1),
                {k: v[rows] for k, v in out.items()},
                contact[rows],
                rigid,
                stop,
                coarse,
            )
    touched = out.pop("touched") > 0
    return TwinRuns(
        t_s=np.arange(n) * h,
        ref=np.array(ref),
        contact=contact,
        touched=touched,
        seeds=seeds,
        **out,
    )


def _block(
    plant, ctrl, ref, seeds, starts, sweep, twin, pool, nthread, out, contact, rigid, stop, coarse
) -> None:
    """One block of runs of :func:`simulate_twin_runs`, written into ``out`` / ``contact``
    (``rigid``: the :func:`~kinesthetic.sim.twin_rollout.rigid_base` model, or None; ``stop``:
    the runs that end early, or None; ``coarse``: (model, steps, clearance) or None)."""
    model, ph = (plant.model if rigid is None else rigid), plant.physics
    m, n = ref.shape
    h = plant.dt
    nstep = round(h / ph.timestep_s)
    ids = {
        "joint": [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in _BASE_JOINTS],
        "act": [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in _BASE_ACTUATORS],
    }
    nq, nv, na = model.nq, model.nv, model.na
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(model, spec)
    if nstate != 1 + nq + nv + na:
        raise RuntimeError(f"MuJoCo {mujoco.__version__}: unexpected full-physics state layout")
    hinges = (
        1
        + model.jnt_qposadr[
            [
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"j{i}")
                for i in range(1, ph.n_segments + 1)
            ]
        ]
    )
    p_act = (
        1
        + nq
        + nv
        + model.actuator_actadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "p")]
    )
    x0 = np.empty(nstate)
    if rigid is None:
        q_base = 1 + model.jnt_qposadr[ids["joint"]]
        a_base = 1 + nq + nv + model.actuator_actadr[ids["act"]]
        # settle once at the first start; the others are the same state with the base shifted
        s0 = starts[0]
        plant.set_base(float(s0[0]), float(s0[1]), float(s0[2]))
        plant.reset()
        mujoco.mj_getState(model, plant.data, x0, spec)
        state = np.tile(x0, (m, 1))
        shift = np.zeros((m, 4))
        shift[:, :3] = starts - s0
        state[:, q_base] += shift
        state[:, a_base] += shift
        force = np.full(m, plant.truth["contact_force_n"])
    else:  # SoftFinger.reset's settle at p = 0, on the rigid base (no base state)
        d0 = mujoco.MjData(model)
        mujoco.mj_step(model, d0, nstep=round(ph.settle_s / ph.timestep_s))
        mujoco.mj_getState(model, d0, x0, spec)
        state = np.tile(x0, (m, 1))
        force = np.zeros(m)
    # the base planner (SoftFinger._drive_base), every run and axis at once
    home = np.concatenate([starts, np.zeros((m, 1))], axis=1)
    setpoint, last, vel = home.copy(), home.copy(), np.zeros((m, 4))
    vmax = np.array([ph.max_speed_m_s] * 3 + [ph.max_roll_rate_rad_s])
    amax = np.array([ph.max_accel_m_s2] * 3 + [ph.max_roll_accel_rad_s2])
    # noise: run m's stream, one draw per sample from reset on (SoftFinger._observe)
    sigma = ph.noise_std_kohm
    noise = (
        np.stack([np.random.default_rng(int(s)).normal(0.0, sigma, n) for s in seeds])
        if sigma > 0
        else np.zeros((m, n))
    )
    gain, offset, sign, length = ph.sensor_gain_kohm_m, ph.sensor_offset_kohm, ph.sign, ph.length_m
    delay = int(twin.get("input_delay_samples", 0))
    sent = [np.zeros(m) for _ in range(delay)]  # commands on their way to the regulator
    num, den = ctrl.num.tolist(), ctrl.den.tolist()
    c_u = [np.zeros(m) for _ in range(ctrl.order)]
    c_e = [np.zeros(m) for _ in range(ctrl.order)]
    control = np.zeros((m, nstep, model.nu))
    p_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "p")
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    peak = force.copy()  # the largest touch force of the period ending at the sample
    live = np.arange(m)  # the runs whose physics goes on
    for k in range(n):
        kappa = state[:, hinges].sum(axis=1) / length
        y = sign * (offset + gain * kappa) + noise[:, k]
        e = ref[:, k] - y
        v = num[0] * e
        for coef, past in zip(num[1:], c_e):
            v = v + coef * past
        for coef, past in zip(den[1:], c_u):
            v = v - coef * past
        u = np.minimum(np.maximum(v, ctrl.u_min), ctrl.u_max)
        if ctrl.order:
            c_u = [u if ctrl.antiwindup else v] + c_u[:-1]
            c_e = [e] + c_e[:-1]
        out["y"][:, k], out["error"][:, k], out["p_cmd"][:, k] = y, e, u
        out["p_meas"][:, k] = state[:, p_act]
        out["force"][:, k] = force
        out["base_x"][:, k] = starts[:, 0] if rigid is not None else state[:, q_base[0]]
        out["touched"][:, k] = peak
        if live.size < m:
            ended = np.setdiff1d(np.arange(m), live)
            for v in out.values():
                v[ended, k] = np.nan
        if stop is not None:
            live = live[~np.asarray(stop(k, out), dtype=bool)[live]]
        if k == n - 1 or live.size == 0:
            if k < n - 1:
                for v in out.values():
                    v[:, k + 1 :] = np.nan
            break
        target = home.copy()
        if sweep is not None:
            target[:, 0] += sweep.offset((k + 1) * h)
        vel = _trapezoid(target - setpoint, vel, (target - last) / h, vmax, amax, h)
        setpoint = setpoint + vel * h
        last = target
        sent.append(u)
        control[:, :, p_id] = sent.pop(0)[:, None]
        if rigid is None:
            control[:, :, ids["act"]] = vel[:, None, :]
        state[live], force[live], peak[live] = _period(
            pool, datas, state[live], control[live], (model, nstep), coarse
        )
        if not np.isfinite(state).all():
            raise sf.SimulationError(
                f"twin Monte Carlo: the physics diverged near t = {(k + 1) * h:.3f} s"
            )
    contact[:] = out["force"] > 0.0  # NaN after a stop: no contact


def _period(pool, datas, x0, control, fine, coarse):
    """One control period of the runs from states ``x0``: (states after it, touch force at its
    end, largest touch force during it). ``fine``: (model, steps); ``coarse``: (model, steps,
    clearance or None: always clear) or None (module docstring of ``coarse_steps``)."""
    model, nstep = fine
    n, size = x0.shape
    far = np.zeros(n, dtype=bool)
    end, force, peak = np.empty_like(x0), np.zeros(n), np.zeros(n)
    if coarse is not None:
        cm, cstep, clear = coarse
        far = np.ones(n, dtype=bool) if clear is None else clear.gap(x0) > CLEAR_M
        idx = np.flatnonzero(far)
        if idx.size:
            traj = np.empty((idx.size, cstep, size))
            u = np.ascontiguousarray(control[idx, :cstep])  # held over the period
            pool.rollout([cm] * idx.size, datas, x0[idx], u, nstep=cstep, state=traj)
            if clear is not None:  # no contact on the way: the fine physics would find none
                kept = clear.gap(traj, over=1) > KEEP_M
                far[idx[~kept]] = False
                idx, traj = idx[kept], traj[kept]
            end[idx] = traj[:, -1]
    rest = np.flatnonzero(~far)
    if rest.size:
        traj = np.empty((rest.size, nstep, size))
        sens = np.empty((rest.size, nstep, model.nsensordata))
        pool.rollout([model] * rest.size, datas, x0[rest], np.ascontiguousarray(control[rest]),
                     nstep=nstep, state=traj, sensordata=sens)  # fmt: skip
        end[rest] = traj[:, -1]
        force[rest] = sens[:, -1].sum(axis=1)
        peak[rest] = sens.sum(axis=2).max(axis=1)
    return end, force, peak
