"""Benchmark (not a test): a notebook's kernel start, fresh and warm (the test suite's kernels).

Run: ``.venv/bin/python benchmarks/bench_kernels.py [N]``. Executes a one-cell notebook that
imports what the chain's notebooks import (numpy, pandas, scipy.signal, scipy.stats, matplotlib,
python-control) N times (default 5) through papermill: once with fresh ipykernel kernels, once with
kernels forked by kinesthetic.run.warm_kernel, started here as conftest.py starts
it for ``make test``. Prints the median and range of each, and the saving over the ~75 kernels
of a ``make test``.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import papermill as pm

from kinesthetic.run import warm_kernel

CELL = "import control, matplotlib.pyplot, numpy, pandas, scipy.signal, scipy.stats"


def _times(notebook: Path, out: Path, n: int) -> list[float]:
    times = []
    for _ in range(n):
        start = time.perf_counter()
        pm.execute_notebook(str(notebook), str(out), kernel_name="python3", progress_bar=False)
        times.append(time.perf_counter() - start)
    return times


def _line(label: str, times: list[float]) -> str:
    return f"{label:<6} median {statistics.median(times):5.2f} s  (range {min(times):.2f}–{max(times):.2f} s)"


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    os.environ.setdefault("MPLBACKEND", "Agg")
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # as make test: one BLAS thread (the server needs it)
    with tempfile.TemporaryDirectory() as tmp:
        notebook, out = Path(tmp) / "imports.ipynb", Path(tmp) / "out.ipynb"
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(CELL)])
        nb.metadata["kernelspec"] = {
            "name": "python3",
            "display_name": "Python 3",
            "language": "python",
        }
        nbformat.write(nb, notebook)
        fresh = _times(notebook, out, n)
        server, env = warm_kernel.start_server(tmp)
        try:
            os.environ.update(env)
            _times(notebook, out, 1)  # waits for the server's imports
            warm = _times(notebook, out, n)
        finally:
            warm_kernel.stop_server(server)
    print(f"one-cell notebook of the chain's imports, papermill, {n} runs each:")
    print(_line("fresh", fresh))
    print(_line("warm", warm))
    saved = statistics.median(fresh) - statistics.median(warm)
    print(
        f"saved per kernel {saved:.2f} s; over 75 kernels on 2 workers ≈ {75 * saved / 2:.0f} s of wall time"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
