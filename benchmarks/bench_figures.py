"""Benchmark (not a test): a notebook figure saved and shown, as matplotlib does it and from one draw.

Run: ``.venv/bin/python benchmarks/bench_figures.py [N]``. A figure like the notebooks' larger ones
(3 × 3 axes, four 3000-sample lines each, labels) is, best of N (default 5) in CPU seconds:
- ``savefig + inline``: ``savefig`` at ``savefig.dpi`` with the tight crop, then the inline
  backend's own ``savefig`` at ``figure.dpi`` with the tight crop (what a full-mode notebook cell did:
  four draws);
- ``render``: :func:`kinesthetic.style.render` (one draw, the crop cut from its pixels, the inline
  image resampled from it).
Prints both and the ratio.
"""

from __future__ import annotations

import io
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinesthetic import style  # noqa: E402


def figure():
    fig, axes = plt.subplots(3, 3, figsize=(10, 8))
    t = np.linspace(0, 100, 3000)
    for ax in axes.flat:
        for k in range(4):
            ax.plot(t, np.sin(t * (k + 1) / 10), label=f"line {k}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("y [kΩ]")
        ax.legend()
    return fig


def matplotlib_way(fig) -> None:
    for dpi in (matplotlib.rcParams["savefig.dpi"], fig.dpi):
        fig.savefig(io.BytesIO(), format="png", dpi=dpi, bbox_inches="tight")


def one_draw(fig) -> None:
    style.render(fig, inline=True)


def best(way, n: int) -> float:
    times = []
    for _ in range(n):
        fig = figure()
        start = time.process_time()
        way(fig)
        times.append(time.process_time() - start)
        plt.close(fig)
    return min(times)


def main(n: int = 5) -> None:
    style.use()
    old, new = best(matplotlib_way, n), best(one_draw, n)
    print(f"savefig + inline: {old:.2f} s CPU per figure (best of {n})")
    print(f"render:           {new:.2f} s CPU per figure")
    print(f"ratio:            {old / new:.1f}×")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
