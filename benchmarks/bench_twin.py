"""Time to calibrate the physics twin (not a test): ``kinesthetic.sim.twin`` on a 2000-sample record.

The record: a generated finger (SoftFinger with stiffness ×1.3, both lags ×0.7, sensor gain
70 kΩ·m, offset −240 kΩ, noise 0.4 kΩ) driven from rest by the biased PRBS of Eq. (7.6) at
h = 0.15 s, 2000 samples (300 s), written as a dataset folder (identification.csv, setup.json)
in a temporary folder; the twin holds out the last third. Prints, for one calibration (one
process; the finite-difference Jacobian's columns run on rollout threads), the wall and CPU time
(all threads), the finger simulations of both stages, the recovery error of every fitted
parameter and the validation fits of twin and ARX. Target (issue 24): ≤ 60 s on this 2-core
machine. The CPU time is the figure to compare when the machine is shared (on idle cores the
wall time is at most the CPU time).

Run: ``.venv/bin/python benchmarks/bench_twin.py``.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.ident.sysid import prbs
from kinesthetic.sim import twin
from kinesthetic.sim.plants import soft_finger as sf

N = 2000
H_S = 0.15
K = 1.3 * sf.SEGMENT_STIFFNESS_NM_RAD
TRUTH = {
    "segment_stiffness_nm_rad": K,
    "segment_damping_nms_rad": 0.7 * sf.SEGMENT_DAMPING_NMS_RAD / sf.SEGMENT_STIFFNESS_NM_RAD * K,
    "regulator_tau_s": 0.7 * sf.REGULATOR_TAU_S,
    "sensor_gain_kohm_m": 70.0,
    "sensor_offset_kohm": -240.0,
}


def _dataset(folder: Path) -> Path:
    p = prbs(N, 27.5, 19.0, 0.5, np.random.default_rng(5))
    f = sf.SoftFinger(seed=3, **TRUTH)
    y = [f.reset()] + [f.step(float(x)) for x in p[:-1]]
    pd.DataFrame(
        {"experiment": "prbs", "role": "estimation", "t_s": H_S * np.arange(N), "p_kpa": p, "y": y}
    ).to_csv(folder / "identification.csv", index=False)
    (folder / "setup.json").write_text(json.dumps({"schema": 1, "h_s": H_S}), encoding="utf-8")
    return folder


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        data = _dataset(Path(tmp))
        t0, c0 = time.perf_counter(), time.process_time()
        tw = twin.calibrate_dataset(data)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ph, fit = tw["physics"], tw["fit"]
    print(
        f"target <= 60 s: {'met' if wall <= 60 else 'missed'} on the wall clock ({wall:.1f} s), "
        f"{'met' if cpu <= 60 else 'missed'} by the CPU time ({cpu:.1f} s)"
    )
    print(
        f"twin calibration, {N}-sample record (h = {H_S} s), MuJoCo {tw['mujoco_version']}: "
        f"{wall:.1f} s wall, {cpu:.1f} s CPU (target ≤ 60 s); finger simulations "
        f"{tw['simulations']['coarse']} (10 ms step, {twin.COARSE_SAMPLES} samples, two starts) + "
        f"{tw['simulations']['fine']} (3 ms step, whole estimation record)"
    )
    lag = TRUTH["segment_damping_nms_rad"] / K
    rows = [("finger lag [s]", tw["finger_lag_s"], lag)] + [
        (k, ph[k], TRUTH[k])
        for k in ("segment_stiffness_nm_rad", "regulator_tau_s", "sensor_gain_kohm_m")
    ]
    for name, got, want in rows:
        print(f"  {name:26s} {got:.5g} (truth {want:.5g}): {100 * (got / want - 1):+.2f} %")
    off = ph["sensor_offset_kohm"]
    print(f"  {'sensor_offset_kohm':26s} {off:.2f} (truth {TRUTH['sensor_offset_kohm']:.2f})")
    print(
        f"  validation fit ({fit['validation']}): twin {fit['twin_validation_percent']:.2f} %, "
        f"{fit['arx_structure']} {fit['arx_validation_percent']:.2f} %"
    )


if __name__ == "__main__":
    main()
