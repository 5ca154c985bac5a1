"""Benchmark (not a test): a Monte-Carlo job serial vs on a Dask LocalCluster of 2 workers, and the
overhead per work item.

Run: ``.venv/bin/python benchmarks/bench_batch.py``. The job is the Ch. 7 free-motion experiment
(published ARX model of Eq. 7.10–7.11, Kc·h controller of Eq. 7.13–7.14, the 6 s triangle, 30 s
runs) in chunks of free runs (``kinesthetic.run.montecarlo.free_maxima_chunk``). Prints the serial
and parallel wall times, the speed-up and the efficiency (speed-up / workers), then the wall time
per item of items that do almost nothing (what a user pays per item, to choose a chunk size).
"""

from __future__ import annotations

import os
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from kinesthetic.control.controllers import DiscreteController, to_entry  # noqa: E402
from kinesthetic.run import batch  # noqa: E402
from kinesthetic.run import montecarlo as mc

PLANT = {"num": [26.85, -0.2633], "den": [1.0, -0.4305, 0.04118], "h_s": 0.15}
NOISE = {"noise_std": 0.4, "ripple_inflate_kpa": 0.02, "ripple_deflate_kpa": 0.006}
WORKERS, ITEMS, RUNS_PER_ITEM = 2, 8, 80_000  # items of a few seconds each


def main() -> None:
    ctrl = to_entry(
        DiscreteController.double_integrator(
            0.25, [0.35, 0.85], 0.15, gain_scale=0.15, u_min=0, u_max=50
        )
    )
    job = mc.job(
        PLANT,
        NOISE,
        ctrl,
        {"low": 100.0, "high": 293.0, "period_s": 6.0, "lead_in_s": 4.0},
        kind="triangle",
        duration_s=30.0,
        settled_after_s=6.0,
        seed=1,
        runs_per_chunk=RUNS_PER_ITEM,
    )
    job["predicted_error"] = [0.0] * 201
    items = [
        batch.Item(
            f"c{i}", "kinesthetic.run.montecarlo:free_maxima_chunk", {"job": job, "chunk": i}
        )
        for i in range(ITEMS)
    ]
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        for it in items:
            batch.execute_item(it, out)
        serial = time.perf_counter() - t0
    with batch.cluster(None, WORKERS) as client, tempfile.TemporaryDirectory() as out:
        batch.run_items(
            items[:WORKERS], out, client=client, progress=False
        )  # warm: workers import the package
        t0 = time.perf_counter()
        man = batch.run_items(items, out, client=client, progress=False)
        parallel = time.perf_counter() - t0
        assert all(m["status"] == "ok" for m in man)
        small = [
            batch.Item(
                f"s{i}", "kinesthetic.touch.residual_detectors:cusum_arl", {"h": 4.0, "states": 10}
            )
            for i in range(200)
        ]
        t0 = time.perf_counter()
        batch.run_items(small, out, client=client, progress=False)
        per_item = (time.perf_counter() - t0) / len(small)
    steps = ITEMS * RUNS_PER_ITEM * 201
    print(
        f"{ITEMS} items × {RUNS_PER_ITEM} runs × 201 samples ({steps:.3g} sample-steps; "
        f"{serial / ITEMS:.2f} s per item serial)"
    )
    print(f"serial        : {serial:7.2f} s")
    print(
        f"LocalCluster {WORKERS}: {parallel:7.2f} s   speed-up {serial / parallel:.2f}×, "
        f"efficiency {serial / parallel / WORKERS:.0%}"
    )
    print(f"overhead per small item on the cluster: {1e3 * per_item:.1f} ms")


if __name__ == "__main__":
    main()
