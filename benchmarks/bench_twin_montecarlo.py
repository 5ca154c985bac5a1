"""Monte Carlo on the physics twin (not a test): runs per minute of 30 s closed-loop runs.

The twin: ``data/twins/ch7_soft_finger/twin.json`` (``python -m kinesthetic twin
data/raw/ch7_soft_finger``); the loop: ``data/raw/ch7_free_motion``'s controller and constant
reference (h = 0.15 s, 50 physics steps of 3 ms per period), M free runs batched by
:func:`kinesthetic.sim.twin_montecarlo.simulate_twin_runs` on ``nthread`` rollout threads.
In the same run, for the model the free runs use (the rigid base of
:func:`kinesthetic.sim.twin_rollout.rigid_base`) and the batch: the raw speed of
``mujoco.mj_step`` (one thread; beside it the servo-held base's, contact off, what the rigid base
buys) and of ``mujoco.rollout`` open loop (the same M × steps, ``nthread`` threads), so the share
of the closed loop's numpy work (controller, noise, base planner) is seen. Wall and CPU time
(all threads) are printed: on a shared machine the CPU figure says what an idle one would do.
Target (issue 24): ≥ 10³ runs/min on this 2-core machine. ``--steps 20``: the physics steps per
sample of notebook 09's free runs (7.5 ms, :func:`kinesthetic.run.montecarlo.twin_free_runs`
``steps_per_sample``) instead of the twin's own 3 ms.

Run: ``.venv/bin/python benchmarks/bench_twin_montecarlo.py [--runs 1000] [--nthread 2] [--steps 20]``.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.rollout
import numpy as np

from kinesthetic.control.controllers import from_entry
from kinesthetic.io import load_setup
from kinesthetic.paths import ROOT
from kinesthetic.run import montecarlo as mc
from kinesthetic.sim import twin as tw
from kinesthetic.sim.twin import finger as twin_plant
from kinesthetic.sim.twin_montecarlo import BLOCK, simulate_twin_runs
from kinesthetic.sim.twin_rollout import rigid_base

DURATION_S = 30.0


def _clock(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--steps", type=int, default=None, help="physics steps per sample")
    args = ap.parse_args()
    twin = tw.read_twin(ROOT / "data/twins/ch7_soft_finger/twin.json")
    if args.steps:  # as twin_free_runs(steps_per_sample=...) sets it
        twin = {**twin, "physics": {**twin["physics"], "timestep_s": twin["h_s"] / args.steps}}
    setup = load_setup(ROOT / "data/raw/ch7_free_motion")
    (job,) = [
        j
        for k, j in mc.jobs_from_setup(
            setup, duration_s=DURATION_S, settled_after_s=6.0, seed=9, runs_per_chunk=10
        ).items()
        if k == "constant"
    ]
    ref = mc.job_reference(job, int(round(DURATION_S / twin["h_s"])) + 1)
    periods = ref.size - 1
    plant = twin_plant(twin)
    plant.reset()
    # as simulate_twin_runs does in the free scene (nothing to collide with, the base at rest)
    plant.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    m = rigid_base(plant)
    d = mujoco.MjData(m)
    nstep = round(twin["h_s"] / plant.physics.timestep_s)
    steps_per_run = periods * nstep
    print(
        f"twin of {twin['dataset']}: {plant.physics.n_segments} segments, step "
        f"{plant.physics.timestep_s * 1e3:.3g} ms, {nstep} steps per {twin['h_s']:.3g} s period; "
        f"a {DURATION_S:g} s run = {periods} periods = {steps_per_run} physics steps"
    )
    # raw mj_step, one thread: the servo-held base, then the rigid one, interleaved, best of 3
    plant.data.ctrl[0] = d.ctrl[0] = 5.0
    raw1 = {"servo-held base": [], "rigid base": []}
    for _ in range(3):
        for name, (mm, dd) in zip(raw1, [(plant.model, plant.data), (m, d)]):
            raw1[name].append(_clock(lambda mm=mm, dd=dd: mujoco.mj_step(mm, dd, nstep=20_000))[1:])
    for name, t in raw1.items():
        print(
            f"mj_step (1 thread), {name:15s}: {20_000 / min(w for w, _ in t):9.0f} steps/s wall, "
            f"{20_000 / min(c for _, c in t):9.0f} steps/s CPU"
        )
    # raw rollout, open loop, the same batch and period structure
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, x0, spec)
    runs, periods_raw = args.runs, 20
    block = min(BLOCK, runs)  # the batch size simulate_twin_runs uses
    state = np.tile(x0, (block, 1))
    ctrl = np.zeros((block, nstep, m.nu))
    ctrl[:, :, 0] = 5.0
    traj = np.empty((block, nstep, x0.size))
    sens = np.empty((block, nstep, m.nsensordata))
    with mujoco.rollout.Rollout(nthread=args.nthread) as pool:
        datas = [mujoco.MjData(m) for _ in range(max(args.nthread, 1))]

        def raw():
            for _ in range(0, runs, block):
                s = state
                for _ in range(periods_raw):
                    pool.rollout([m] * block, datas, s, ctrl, state=traj, sensordata=sens)
                    s = traj[:, -1].copy()

        _, w, c = _clock(raw)
    n_raw = len(range(0, runs, block)) * block * periods_raw * nstep
    print(
        f"rollout ({args.nthread} threads, open loop, batches of {block} runs x {periods_raw} "
        "periods): "
        f"{n_raw / w:9.0f} steps/s wall, {n_raw / c:9.0f} steps/s CPU"
        f" -> {60 * n_raw / w / steps_per_run:6.0f} runs/min wall"
    )
    # the closed-loop Monte Carlo
    seeds = 9 * 10**6 + np.arange(runs)
    b, w, c = _clock(
        lambda: simulate_twin_runs(
            twin, from_entry(job["controller"]), ref, seeds, nthread=args.nthread
        )
    )
    rpm_wall, rpm_cpu = 60 * runs / w, 60 * runs / c
    print(
        f"twin Monte Carlo ({runs} closed-loop {DURATION_S:g} s runs, {args.nthread} threads): "
        f"{w:.1f} s wall, {c:.1f} s CPU -> {rpm_wall:.0f} runs/min wall, "
        f"{rpm_cpu * min(args.nthread, 2):.0f} runs/min on 2 idle cores (CPU figure)"
    )
    cores = rpm_cpu * min(args.nthread, 2)
    print(
        f"  physics {runs * steps_per_run / w:.0f} steps/s wall; largest |e| after 6 s: median "
        f"{np.median(b.max_abs_error(6.0)):.2f} kOhm"
    )
    print(
        f"target >= 1000 runs/min: {'met' if rpm_wall >= 1000 else 'missed'} on the wall clock "
        f"({rpm_wall:.0f}), {'met' if cores >= 1000 else 'missed'} by the CPU figure ({cores:.0f})"
    )


if __name__ == "__main__":
    main()
