"""Benchmark (not a test): wall time of each notebook, executed by papermill on its shipped dataset.

Run: ``.venv/bin/python benchmarks/bench_notebooks.py [--smoke] [NN ...]`` (e.g. ``04 05``).
The notebooks run one after the other (each on an otherwise idle core is what ``make reproduce``
gives them side by side), in full mode unless ``--smoke`` (``KINESTHETIC_SMOKE=1``, as ``make
test``). Results and figures go to a temporary folder, so data/processed/ and figures/ are left
alone; notebook 05 reads notebook 04's results there, so 04 runs first. Prints one line per
notebook and the total.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import papermill as pm

from kinesthetic.paths import ROOT

# (run name, notebook stem, extra parameters): the runs of `make reproduce`
RUNS = [(p.stem, p.stem, {}) for p in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))] + [
    ("01_ch4_harvard_ssa", "01_static_fits_lyapunov", {"raw_dir": "data/raw/ch4_harvard_ssa"}),
    (
        "04_ch6_multilink",
        "04_arx_identification",
        {"raw_dir": "data/raw/ch6_multilink", "paper_model": "none"},
    ),
    ("05_ch6_multilink", "05_root_locus_tuning", {"raw_dir": "data/raw/ch6_multilink"}),
]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "only", nargs="*", help="run names starting with these (e.g. 04 05); default: all"
    )
    ap.add_argument(
        "--smoke", action="store_true", help="KINESTHETIC_SMOKE=1 (the smoke mode of make test)"
    )
    args = ap.parse_args()
    if args.smoke:
        os.environ["KINESTHETIC_SMOKE"] = "1"
    else:
        os.environ.pop("KINESTHETIC_SMOKE", None)
    runs = [r for r in RUNS if not args.only or r[0].startswith(tuple(args.only))]
    print(
        f"{'run':<40} {'wall (s)':>9}   mode: {'smoke' if args.smoke else 'full'}, {os.cpu_count()} CPUs"
    )
    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for name, stem, extra in runs:
            dataset = Path(extra.get("raw_dir", "")).name or "shipped"
            params = {
                **extra,
                "processed_dir": f"{tmp}/processed/{dataset}",
                "figures_dir": f"{tmp}/figures/{dataset}",
            }
            t0 = time.perf_counter()
            pm.execute_notebook(
                str(ROOT / "notebooks" / f"{stem}.ipynb"),
                f"{tmp}/{name}.ipynb",
                parameters=params,
                kernel_name="python3",
                cwd=str(ROOT),
                progress_bar=False,
            )
            wall = time.perf_counter() - t0
            total += wall
            print(f"{name:<40} {wall:9.1f}", flush=True)
    print(f"{'total (one after the other)':<40} {total:9.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
