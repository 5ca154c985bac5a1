"""Speed of the Ch. 7 soft finger in MuJoCo (not a test): simulated seconds per wall second.

Prints, best of 3 (one process, one core), in the same run:
  1. pressed: the finger at 38 kPa (§7.6) pressed on the middle box of ``boxes_gap_0mm``,
     60 s simulated through ``SoftFinger.step`` and as many physics steps of raw
     ``mujoco.mj_step`` on the same state, interleaved, so that the wrapper's share is seen;
  2. yardstick: the raw ``mj_step`` of the Ch. 6 finger (:mod:`kinesthetic.sim.plants.mujoco_finger`)
     pressed on its firm-touch box, in the same run (compare with ``bench_mujoco.py``'s figures:
     it shows how fast this machine is while the benchmark runs);
  3. dragged: the arm sweeping the finger at 0.01 m/s along +x over the three boxes (§7.6),
     timing only the samples whose touch sensors report contact.
Target (issue 24): ≥ 100× real time in contact on this 2-core machine.

Run: ``.venv/bin/python benchmarks/bench_soft_finger.py``.
"""

from __future__ import annotations

import os
import time

import mujoco

from kinesthetic.sim.plants.mujoco_finger import MujocoFinger
from kinesthetic.sim.plants.soft_finger import MUJOCO_VERSION, SoftFinger

P_KPA = 38.0  # §7.6: the edge experiments' inflation
PRESS_BASE = (0.22, 0.0, 0.09)  # over the 49.3 mm box, low enough to press on it
DRAG_Z = 0.115  # the finger at 38 kPa hangs ≈ 0.07 m: it meets the boxes without being flattened
SECONDS = 60.0


def _pressed_finger() -> SoftFinger:
    f = SoftFinger("boxes_gap_0mm")
    f.set_base(*PRESS_BASE)
    f.reset()
    for _ in range(20):
        f.step(P_KPA)
    if not f.truth["contact"]:
        raise RuntimeError("bench_soft_finger: the finger does not touch the box; check PRESS_BASE")
    return f


def pressed() -> dict[str, float]:
    """Samples through the wrapper and raw mj_step over as many physics steps, interleaved in
    chunks of 10 samples so that both see the same load on the machine."""
    f = _pressed_finger()
    m, d, nstep = f.model, f.data, round(f.dt / f.physics.timestep_s)
    n = round(SECONDS / f.dt)
    in_contact = 0
    wall = cpu = raw_wall = raw_cpu = 0.0
    for _ in range(n // 10):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(10):
            f.step(P_KPA)
            in_contact += f.truth["contact"]
        t1, c1 = time.perf_counter(), time.process_time()
        mujoco.mj_step(m, d, nstep=10 * nstep)
        t2, c2 = time.perf_counter(), time.process_time()
        wall, cpu = wall + t1 - t0, cpu + c1 - c0
        raw_wall, raw_cpu = raw_wall + t2 - t1, raw_cpu + c2 - c1
    return {
        "wall": wall,
        "cpu": cpu,
        "raw_wall": raw_wall,
        "raw_cpu": raw_cpu,
        "steps": n * nstep,
        "contact": in_contact / n,
    }


def yardstick() -> tuple[float, float]:
    """Raw mj_step of the Ch. 6 finger at p = 1.5 on the firm-touch box: (steps/s wall, cpu)."""
    f = MujocoFinger("firm_touch_box")
    f.reset()
    for _ in range(40):
        f.step(1.5)
    n = 20000
    t0, c0 = time.perf_counter(), time.process_time()
    mujoco.mj_step(f.model, f.data, nstep=n)
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def dragged() -> dict[str, float]:
    """The contact samples of a 0.01 m/s sweep over the three boxes."""
    f = SoftFinger("boxes_gap_0mm")
    f.set_base(0.0, 0.0, DRAG_Z)
    f.reset()
    for _ in range(20):
        f.step(P_KPA)
    f.set_base(0.45, 0.0, DRAG_Z)
    wall = cpu = 0.0
    n_contact = 0
    for _ in range(round(46.0 / f.dt)):
        t0, c0 = time.perf_counter(), time.process_time()
        f.step(P_KPA)
        dw, dc = time.perf_counter() - t0, time.process_time() - c0
        if f.truth["contact"]:
            wall, cpu, n_contact = wall + dw, cpu + dc, n_contact + 1
    return {
        "wall": wall,
        "cpu": cpu,
        "steps": n_contact * round(f.dt / f.physics.timestep_s),
        "sim": n_contact * f.dt,
    }


def main() -> None:
    f = SoftFinger()
    nstep = round(f.dt / f.physics.timestep_s)
    print(
        f"MuJoCo {MUJOCO_VERSION}, {f.physics.n_segments} segments, physics step "
        f"{f.physics.timestep_s * 1e3:g} ms, sample {f.dt:g} s ({nstep} steps); best of 3; "
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    print(
        "(wall = elapsed time, cpu = this process's CPU time; they differ when other work shares the CPU)"
    )
    runs = [pressed() for _ in range(3)]
    best = min(runs, key=lambda r: r["wall"])
    best_raw = min(runs, key=lambda r: r["raw_wall"])
    best_cpu = min(r["cpu"] for r in runs)
    best_raw_cpu = min(r["raw_cpu"] for r in runs)
    steps = best["steps"]
    print(
        f"pressed on a box ({SECONDS:g} s simulated, {100 * best['contact']:.0f} % of samples in contact):"
    )
    print(
        f"  SoftFinger.step: {steps / best['wall']:8.0f} steps/s = {SECONDS / best['wall']:5.0f}× real time "
        f"(cpu {SECONDS / best_cpu:5.0f}×)"
    )
    raw = best_raw["raw_wall"]
    print(
        f"  raw mj_step:     {steps / raw:8.0f} steps/s = {SECONDS / raw:5.0f}× real time "
        f"(cpu {SECONDS / best_raw_cpu:5.0f}×)"
    )
    print(
        f"  wrapper's share: {100 * (1 - best_raw['raw_wall'] / best['wall']):.0f} % of the wall time, "
        f"{100 * (1 - best_raw_cpu / best_cpu):.0f} % of the cpu time"
    )
    ys = [yardstick() for _ in range(3)]
    print(
        f"yardstick, Ch. 6 finger pressed on its box, raw mj_step ({MujocoFinger().physics.timestep_s * 1e3:g} ms): "
        f"{max(w for w, _ in ys):8.0f} steps/s (cpu {max(c for _, c in ys):8.0f})"
    )
    drags = [dragged() for _ in range(3)]
    d = min(drags, key=lambda r: r["wall"] / max(r["sim"], 1e-9))
    dc = min(r["cpu"] / max(r["sim"], 1e-9) for r in drags)
    print(
        f"dragged over the boxes at 0.01 m/s ({d['sim']:.1f} s in contact): "
        f"{d['steps'] / d['wall']:8.0f} steps/s = {d['sim'] / d['wall']:5.0f}× real time (cpu {1 / dc:5.0f}×)"
    )
    worst_wall = min(SECONDS / best["wall"], d["sim"] / d["wall"])
    worst_cpu = min(SECONDS / best_cpu, 1 / dc)
    print(
        f"target ≥ 100× real time in contact (SoftFinger.step, pressed and dragged): "
        f"{'met' if worst_wall >= 100 else 'missed'} on the wall clock ({worst_wall:.0f}×), "
        f"{'met' if worst_cpu >= 100 else 'missed'} by the CPU time ({worst_cpu:.0f}×)"
    )


if __name__ == "__main__":
    main()
