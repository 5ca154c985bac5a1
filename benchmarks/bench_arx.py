"""Benchmark (not a test): ARX(6,6) fit on N = 10⁵ samples, sysid.fit_arx vs bare numpy.linalg.lstsq.

Run: ``.venv/bin/python benchmarks/bench_arx.py``. Both solve the same regression of
Eq. (3.12)–(3.14); ``fit_arx`` also validates the signals, checks the rank and computes the
parameter covariance. Prints the min and median wall time of each over interleaved runs and the ratios.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.signal as sig

from kinesthetic.ident import sysid

N, ORDER, REPEATS = 100_000, 6, 15


def timings(fns, repeats: int = REPEATS) -> list[np.ndarray]:
    """Wall times of each function, interleaved so that machine load hits both alike."""
    out = [[] for _ in fns]
    for _ in range(repeats):
        for times, fn in zip(out, fns):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    return [np.asarray(t) for t in out]


def main() -> None:
    rng = np.random.default_rng(0)
    A = [1, -0.2956, -0.2534, -0.2808, -0.1212, -0.0847, 0.0371]  # Eq. (6.12)
    B = [0, 1.419, 0.3242, -0.1622, -0.5952, -0.443, -0.5036]  # Eq. (6.11)
    u = sysid.prbs(N, 1.0, 1.0, rng=rng)
    y = sig.lfilter(B, A, u) + sig.lfilter([1.0], A, rng.normal(0, 0.05, N))

    def bare() -> np.ndarray:
        phi = np.column_stack(
            [-y[ORDER - i : N - i] for i in range(1, ORDER + 1)]
            + [u[ORDER - j : N - j] for j in range(1, ORDER + 1)]
        )
        return np.linalg.lstsq(phi, y[ORDER:], rcond=None)[0]

    def library() -> np.ndarray:
        return sysid.fit_arx(y, u, ORDER, dt=0.05).theta

    assert np.allclose(bare(), library(), rtol=1e-7, atol=1e-9)
    t_bare, t_lib = timings([bare, library])
    print(f"ARX({ORDER},{ORDER}) fit, N = {N} samples, {REPEATS} interleaved runs (min / median)")
    for label, t in (
        ("numpy.linalg.lstsq (regressors + solve)", t_bare),
        ("kinesthetic.ident.sysid.fit_arx (+ checks, rank, covariance)", t_lib),
    ):
        print(f"  {label:56s} {1e3 * t.min():7.2f} / {1e3 * np.median(t):7.2f} ms")
    print(
        f"  ratio fit_arx / lstsq: {t_lib.min() / t_bare.min():.2f} (min), "
        f"{np.median(t_lib) / np.median(t_bare):.2f} (median)"
    )


if __name__ == "__main__":
    main()
