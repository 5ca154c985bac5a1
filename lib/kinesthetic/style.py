"""One plot style for every notebook figure; call :func:`use` once in the import cell.

The one place where the inline figure resolution (``figure.dpi``) is set; notebooks do not set it.

In smoke mode (``KINESTHETIC_SMOKE=1``, as ``make test`` runs every notebook) figures are drafts:
every figure is still drawn and saved by :func:`kinesthetic.ledger.report.save_figure`, but at 40 dpi
without the tight crop, and not embedded in the notebook (its output keeps the text line
``<Figure size … with N Axes>``). Each full figure was drawn twice, for the file and inline, with
the tight crop's extra draw each time: a smoke run of notebook 01 that drew no figure at all took
7.8 s of CPU against 16.5 s (best of three). The tests read the numbers and check that the files
exist, never the pixels. ``make notebooks`` and ``python -m kinesthetic run`` (not smoke) render
them in full.
"""

from __future__ import annotations

import matplotlib as mpl

from kinesthetic.paths import smoke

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
DRAFT = {"savefig.dpi": 40, "savefig.bbox": "standard"}  # smoke mode's saved figures


def use() -> None:
    """Apply the repository's matplotlib style (idempotent); in smoke mode, draft figures."""
    mpl.rcParams.update(STYLE)
    if smoke():
        mpl.rcParams.update(DRAFT)
        _no_inline_images()


def _no_inline_images() -> None:
    """In an IPython kernel, display figures as their text line only (no PNG is rendered)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return
    if get_ipython() is None:
        return
    from matplotlib_inline.backend_inline import set_matplotlib_formats

    set_matplotlib_formats()  # no format: the Figure formatters are removed, text/plain stays
