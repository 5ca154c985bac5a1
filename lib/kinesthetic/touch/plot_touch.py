"""Plot helpers for notebook 03's figures of closed-loop logs (rows: y, error, pressure).

Dissertation: Fig. 5.6, Fig. 5.7.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["label_rows"]


def label_rows(axes, ylabels: Sequence[str], legends: Iterable[int] = ()) -> None:
    """Label the first column of a grid of axes (one y label per row) and draw the legend of
    the rows ``legends`` in that column; returns nothing, changes only ``axes``."""
    for i, label in enumerate(ylabels):
        axes[i, 0].set_ylabel(label)
    for i in legends:
        axes[i, 0].legend()
