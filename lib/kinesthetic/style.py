"""One plot style for every notebook figure; call :func:`use` once in the import cell.

The one place where the inline figure resolution (``figure.dpi``) is set; notebooks do not set it.
"""

from __future__ import annotations

import matplotlib as mpl

STYLE = {
    "figure.figsize": (7.0, 4.0),
    "figure.dpi": 75,  # inline figures only (saved PNGs use savefig.dpi): keeps notebooks < 1 MB
    "savefig.dpi": 110,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 10,
    "legend.fontsize": 8,
    "legend.frameon": False,
    "lines.linewidth": 1.4,
    "image.cmap": "viridis",
}


def use() -> None:
    """Apply the repository's matplotlib style (idempotent)."""
    mpl.rcParams.update(STYLE)
