"""Benchmark (not a test): M free runs of the Ch. 7 loop, batch (numpy over runs) vs one-run loop.

Run: ``.venv/bin/python benchmarks/bench_batch_sim.py``. Both simulate the Ch. 7 ARX finger
(Eq. 7.10–7.11, regulator ripple and equation noise) under the Kc·h controller of Eq. (7.13)–(7.14)
with saturation and anti-windup, tracking the 6 s triangle of §7.5.2 for 30 s (201 samples).
Prints sample-steps per second (runs × samples / wall time) of each, on one core.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core, as stated

from kinesthetic.control.controllers import DiscreteController  # noqa: E402
from kinesthetic.control.loop import run_loop  # noqa: E402
from kinesthetic.sim.batch_sim import simulate_arx_runs  # noqa: E402
from kinesthetic.sim.plants.arx import ArxFinger  # noqa: E402
from kinesthetic.touch.references import LeadIn, Triangle  # noqa: E402

N_SAMPLES = 201


def controller() -> DiscreteController:
    return DiscreteController.double_integrator(
        0.25, [0.35, 0.85], 0.15, gain_scale=0.15, u_min=0.0, u_max=50.0
    )


def main() -> None:
    ref = LeadIn(Triangle(200.0, 400.0, 6.0), 0.0, 4.0)
    r = [ref.value(k * 0.15) for k in range(N_SAMPLES)]
    one_runs = 20
    t0 = time.perf_counter()
    for s in range(one_runs):
        run_loop(ArxFinger(rng=s), controller(), ref, duration_s=(N_SAMPLES - 1) * 0.15)
    one = one_runs * N_SAMPLES / (time.perf_counter() - t0)
    print(f"one-run loop   : {one_runs:6d} runs × {N_SAMPLES} samples: {one:12.3g} sample-steps/s")
    for m in (1_000, 10_000, 50_000):
        t0 = time.perf_counter()
        simulate_arx_runs(ArxFinger(), controller(), r, m, rng=0)
        rate = m * N_SAMPLES / (time.perf_counter() - t0)
        print(
            f"batch          : {m:6d} runs × {N_SAMPLES} samples: {rate:12.3g} sample-steps/s "
            f"({rate / one:.0f}× the one-run loop)"
        )


if __name__ == "__main__":
    main()
