"""Benchmark (not a test): the root-locus tuner before and after its batched screening.

Run: ``.venv/bin/python benchmarks/bench_tuning.py`` from a git checkout. "Before" is
``lib/kinesthetic/control/tuning.py`` as of commit ``0c6045b`` (one eigenvalue batch per zero set, a
python-control re-check of up to 25 candidates), read with ``git show`` and loaded as a
module; "after" is the installed ``kinesthetic.control.tuning``. The plants are identified ones: the
ARX(2, 2) that the virtual lab identified on ``data/raw/ch6_multilink`` (``controller.json``)
the same soft-finger ARX(2, 2) with an input delay of 7 samples (≈ 1 s, a specification
that cannot be met), and the ARX(5, 5) with 22 samples of delay that notebook 04 selects on the
realistic simulated finger (order-28 closed loops). Both implementations are timed
interleaved, so machine load hits them alike; the designs they return are printed side by side (they must be the same).
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
import types

import numpy as np

from kinesthetic.control import design_spec, plant_forms, tuning
from kinesthetic.paths import ROOT

OLD_COMMIT = "0c6045b"
REPEATS = 3


def old_tuning() -> types.ModuleType:
    """The tuner as of :data:`OLD_COMMIT` (self-contained: control, numpy, scipy only)."""
    src = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{OLD_COMMIT}:lib/kinesthetic/control/tuning.py"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    mod = types.ModuleType("tuning_before")
    sys.modules[mod.__name__] = mod  # dataclasses look their module up there
    exec(compile(src, "tuning_before.py", "exec"), mod.__dict__)  # noqa: S102 - the repository's own history
    return mod


def cases() -> dict:
    """name → (plant, structure, spec), identified plants only."""
    ctl = json.loads((ROOT / "data" / "raw" / "ch6_multilink" / "controller.json").read_text())
    g6 = plant_forms.arx_plant(ctl["arx_A"], ctl["arx_B"], ctl["dt_s"])
    a7, b7 = (
        [1.0, -0.43173, 0.041762],
        [26.854, -0.29592],
    )  # notebook 04 on data/raw/ch7_soft_finger
    g7d = plant_forms.arx_plant(a7, [0.0] * 6 + b7, 0.15)
    real_a = [
        1.0,
        -0.634642,
        -0.379311,
        -0.212145,
        0.0530684,
        0.254510,
    ]  # notebook 04 on the realistic finger:
    real_b = [0.0] * 21 + [
        0.00985702,
        0.0139009,
        0.0157882,
        0.0148948,
        0.0144596,
    ]  # ARX(5,5), nk = 22
    g_real = plant_forms.arx_plant(real_a, real_b, 0.05)
    diss, os25 = (0.707, 1.5, None), (0.707, 1.5, 25.0)
    return {
        "ch6_multilink ARX(2,2), two zeros, zeta/ts": (g6, "two_zeros", diss),
        "ch6_multilink ARX(2,2), two zeros, zeta/ts/overshoot 25 %": (g6, "two_zeros", os25),
        "soft finger + 7-sample delay, one zero (spec not met)": (g7d, "one_zero", diss),
        "soft finger + 7-sample delay, two zeros (spec not met)": (g7d, "two_zeros", diss),
        "realistic finger ARX(5,5) nk = 22, two zeros, overshoot 25 % (spec not met)": (
            g_real,
            "two_zeros",
            os25,
        ),
    }


def main() -> None:
    before = old_tuning()
    total = {"before": 0.0, "after": 0.0}
    for name, (plant, structure, spec) in cases().items():
        times = {"before": [], "after": []}
        res = {}
        for _ in range(REPEATS):
            for label, mod in (("before", before), ("after", tuning)):
                sp = (before.Spec if mod is before else design_spec.Spec)(*spec)
                t0 = time.perf_counter()
                res[label] = mod.tune(plant, structure, sp)
                times[label].append(time.perf_counter() - t0)
        b, a = res["before"].best, res["after"].best
        same = abs(a.gain - b.gain) <= 1e-9 * abs(b.gain) and np.allclose(
            a.zeros, b.zeros, rtol=0, atol=1e-9
        )
        tb, ta = float(np.median(times["before"])), float(np.median(times["after"]))
        total["before"] += tb
        total["after"] += ta
        print(
            f"{name}\n  before {tb:6.2f} s  after {ta:6.2f} s  ratio {tb / ta:4.1f}x   "
            f"Kc {b.gain:.6g} / {a.gain:.6g}, zeros {np.round(b.zeros, 5).tolist()} / "
            f"{np.round(a.zeros, 5).tolist()}, meets {res['before'].feasible} / {res['after'].feasible}, "
            f"same design: {same}"
        )
    print(
        f"total (median of {REPEATS} interleaved runs each): before {total['before']:.2f} s, "
        f"after {total['after']:.2f} s, ratio {total['before'] / total['after']:.1f}x"
    )


if __name__ == "__main__":
    main()
