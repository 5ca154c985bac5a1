"""Dataset ``ch6_free_errors``: more Ch. 6 free-motion runs for false-alarm estimation, simulated.

The 20 free-motion runs of ``ch6_multilink`` (§6.4.2: constant curvature, 4 s and 2 s triangles
while the arm moves up, two mounts × three curls, and the wrist roll) are repeated ``REPEATS``
times with new noise seeds on :class:`kinesthetic.plants.MujocoFinger`, using the same run
definitions and controller (:func:`kinesthetic.virtual_lab.ch6_multilink.run_specs`,
:func:`~kinesthetic.virtual_lab.ch6_multilink.simulate_run`, the design of
``ch6_multilink/controller.json``). Only the reference, the error and the contact flag are kept,
in the compact contract of :mod:`kinesthetic.io.error_runs` (``role`` = free).

Dissertation: §6.4.2. Used in: notebooks/06_error_distributions_thresholds.ipynb.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pandas as pd

from kinesthetic import report
from kinesthetic.paths import RAW_DIR
from kinesthetic.virtual_lab import ch6_multilink as lab6

SEED = 61
REPEATS = 5  # 5 × 20 = 100 free runs (≈ 12 s of generation)


def generate(out_dir: Path) -> list[Path]:
    """Write error_runs.csv, error_runs_meta.csv and README.md into ``out_dir``."""
    out_dir = Path(out_dir)
    design = json.loads((RAW_DIR / "ch6_multilink" / "controller.json").read_text())
    specs = [s for s in lab6.run_specs() if s.task == "free_motion"]
    logs, meta = [], []
    for j in range(REPEATS):
        for spec in specs:
            rid = len(meta)
            seed = SEED * 1000 + rid
            log, _ = lab6.simulate_run(dataclasses.replace(spec, seed=seed), design)
            logs.append(pd.DataFrame({"run": rid, "t_s": log["t_s"], "ref": log["ref"], "error": log["error"],
                                      "contact_truth": log["contact_truth"].astype(int)}))
            meta.append({"run": rid, "role": "free", "reference_kind": spec.reference_kind, "seed": seed,
                         "suite_run": spec.run, "period_s": spec.period_s, "mount": spec.mount, "curl": spec.curl,
                         "arm_motion": spec.arm_motion})
    fmt = {"float_format": "%.6g", "lineterminator": "\n"}
    paths = [report.write_csv(pd.concat(logs, ignore_index=True), out_dir / "error_runs.csv", **fmt),
             report.write_csv(pd.DataFrame(meta), out_dir / "error_runs_meta.csv", **fmt)]
    readme = out_dir / "README.md"
    with report.atomic_path(readme) as tmp:
        tmp.write_text(_README, encoding="utf-8")
    return paths + [readme]


_README = f"""# ch6_free_errors — SIMULATED extra Ch. 6 free-motion runs (false-alarm estimation)

**These data are simulated.** Written by `python -m kinesthetic.virtual_lab ch6_free_errors`
(`lib/kinesthetic/virtual_lab/ch6_free_errors.py`) with `kinesthetic.plants.MujocoFinger`: the 20
free-motion runs of `ch6_multilink` (§6.4.2; see that README for the finger, the controller, the
references and the arm motions) repeated {REPEATS} times with new noise seeds
({SEED}000 + run id; the seed drives the finger's sensor noise, σ = 0.02 mm), same run definitions
and the controller of `ch6_multilink/controller.json`. MuJoCo runs are deterministic per seed on
one machine and version; tests compare statistics.

## error_runs.csv / error_runs_meta.csv (contract `kinesthetic.io.error_runs`)
`run` (integer id), `t_s` [s], `ref`, `error` (= ref − y) [mm], `contact_truth` (0/1; always 0:
free scene). Every sample from t = 0; every reference starts with a 4 s lead-in: take errors for
t > 6 s. Meta: `run`, `role` (free), `reference_kind` (constant | triangle), `seed`, `suite_run` (the
`ch6_multilink` run it repeats), `period_s`, `mount`, `curl`, `arm_motion`.
"""
