"""Speed of the MuJoCo finger (not a test): simulated seconds per wall second, and the raster scan.

Prints, as medians of 3 repeats on this machine (one process, one core):
  1. free motion: PRBS input p = 1 ± 1 in free air (scene ``free``), 60 s simulated;
  2. sliding contact: only the samples whose ground truth says the finger touches a box, timed
     one by one during the three-box drag at constant p (scene ``three_boxes``);
  3. the wall time of the whole closed-loop raster scan of ``boxes_table`` exactly as the virtual
     lab writes it (39 passes 0.005 m apart, controller + edge block + loop logging).
Targets (issue 6): ≥ 150× real time in contact, ≤ 10 s for the raster scan.

Run: ``.venv/bin/python benchmarks/bench_mujoco.py`` (or ``make bench``).
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

from kinesthetic.ident import sysid
from kinesthetic.sim.plants.mujoco_finger import MUJOCO_VERSION, MujocoFinger
from kinesthetic.sim.virtual_lab import ch6_multilink as lab


def free_motion(seconds: float = 60.0) -> tuple[float, float]:
    f = MujocoFinger("free")
    p = sysid.prbs(round(seconds / f.dt), 1.0, 1.0, 0.5, np.random.default_rng(0))
    f.reset()
    t0, c0 = time.perf_counter(), time.process_time()
    for x in p:
        f.step(float(x))
    return seconds / (time.perf_counter() - t0), seconds / (time.process_time() - c0)


def sliding_contact() -> tuple[float, float, float]:
    f = MujocoFinger("three_boxes")
    f.set_base(0.0, 0.0, 0.075)
    f.reset()
    contact_wall = contact_cpu = contact_sim = 0.0
    for k in range(round(0.72 / 0.02 / f.dt)):
        f.set_base(0.02 * k * f.dt, 0.0, 0.075)
        t0, c0 = time.perf_counter(), time.process_time()
        f.step(0.6)
        dt_wall, dt_cpu = time.perf_counter() - t0, time.process_time() - c0
        if f.truth["contact"]:
            contact_wall += dt_wall
            contact_cpu += dt_cpu
            contact_sim += f.dt
    return contact_sim / contact_wall, contact_sim / contact_cpu, contact_sim


def raster(scene: str = "boxes_table") -> tuple[float, float, int, float]:
    design = lab.design_controller(lab.identification_records())
    specs = lab.raster_specs(scene)
    t0, c0 = time.perf_counter(), time.process_time()
    lab.simulate_runs(specs, design)
    return (
        time.perf_counter() - t0,
        time.process_time() - c0,
        len(specs),
        sum(s.duration_s for s in specs),
    )


def main() -> None:
    print(
        f"MuJoCo {MUJOCO_VERSION}, physics step {MujocoFinger().physics.timestep_s * 1e3:g} ms, sample 50 ms; "
        f"medians of 3; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores"
    )
    print(
        "(wall = elapsed time, cpu = this process's CPU time; they differ when other work shares the CPU)"
    )
    free = [free_motion() for _ in range(3)]
    print(
        f"free motion (PRBS, 60 s):  {statistics.median(w for w, _ in free):6.0f} simulated s per wall s, "
        f"{statistics.median(c for _, c in free):6.0f} per cpu s"
    )
    cont = [sliding_contact() for _ in range(3)]
    print(
        f"sliding contact ({cont[0][2]:.1f} s in contact): {statistics.median(w for w, _, _ in cont):6.0f} simulated s "
        f"per wall s, {statistics.median(c for _, c, _ in cont):6.0f} per cpu s  (target >= 150)"
    )
    runs = [raster() for _ in range(3)]
    _, _, n, sim = runs[0]
    wall, cpu = statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)
    print(
        f"raster boxes_table ({n} passes, {sim:.0f} s simulated, closed loop): {wall:5.2f} s wall "
        f"({sim / wall:.0f}x), {cpu:5.2f} s cpu  (target <= 10 s)"
    )


if __name__ == "__main__":
    main()
