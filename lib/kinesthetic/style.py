"""One plot style for every notebook figure; call :func:`use` once in the import cell.

The one place where the inline figure resolution (``figure.dpi``) is set; notebooks do not set it.

A saved figure is drawn once (:func:`render`, through :func:`kinesthetic.ledger.report.save_figure`):
the file's tight crop is cut from that draw's pixels and, in a notebook, the inline image is the same
cut resampled, where ``savefig`` and the inline backend drew it four times
(``benchmarks/bench_figures.py`` prints both).

In smoke mode (``KINESTHETIC_SMOKE=1``, as ``make test`` runs every notebook) figures are drafts:
every figure is still drawn and saved, but at 40 dpi without the tight crop, and not embedded in the
notebook (its output keeps the text line ``<Figure size … with N Axes>``). The tests read the
numbers and check that the files exist, never the pixels. ``make notebooks`` and
``python -m kinesthetic run`` (not smoke) render them in full.

With ``KINESTHETIC_SMOKE_FIGURES=undrawn`` as well, a smoke-mode figure is built (every plotting
call runs) but not drawn: its file is a blank draft of the figure's size. The test suite sets it
for the notebooks it executes on its own data (drawing is most of a figure's cost, and those runs
repeat figure code that nbval's runs of the committed notebooks draw).
"""

from __future__ import annotations

import io
import os

import matplotlib as mpl
import numpy as np
from PIL import Image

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
UNDRAWN_ENV = "KINESTHETIC_SMOKE_FIGURES"  # "undrawn": smoke-mode figure files are blank drafts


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


def render(fig, inline: bool | None = None) -> tuple[bytes, bytes | None]:
    """``fig`` as PNG bytes for its file (``savefig.dpi``, the tight crop) and, in full mode in a
    kernel, for the notebook (``figure.dpi``), both from one draw.

    ``savefig(bbox_inches="tight")`` draws a figure twice (to find the tight box, then cropped) and
    the inline backend twice more at the end of the cell. Here it is drawn once at ``savefig.dpi``;
    the tight box (``Figure.get_tightbbox`` of that draw, padded by ``savefig.pad_inches``) is cut
    from its pixels, and the inline image is that cut resampled to ``figure.dpi`` (Pillow, Lanczos)
    in 256 colours.
    When something was drawn past the canvas (e.g. a legend placed outside the figure) a cut would
    lose it, and ``savefig`` saves the figure with that tight box (one more draw, without its own
    layout pass: the same file); smoke mode saves it by ``savefig`` too (draft, no tight crop,
    no inline image), and an undrawn draft (:func:`undrawn`) is a blank image of the figure's size.
    Hand-written: matplotlib crops only while it draws.

    ``inline``: whether to make the inline image (None: under the inline backend, in full mode).
    """
    rc = mpl.rcParams
    if undrawn():
        return _blank(fig), None
    if inline is None:
        inline = _inline_backend() and not smoke()
    if rc["savefig.bbox"] != "tight" or not hasattr(fig.canvas, "buffer_rgba"):
        return _savefig(fig), None
    screen_dpi, dpi = fig.dpi, _save_dpi(fig)
    try:
        fig.set_dpi(dpi)
        fig.canvas.draw()
        tight = fig.get_tightbbox(fig.canvas.get_renderer())
        pixels = np.asarray(fig.canvas.buffer_rgba())
    finally:
        fig.set_dpi(screen_dpi)
    h, w = pixels.shape[:2]
    inch_w, inch_h = w / dpi, h / dpi
    box = tight.padded(rc["savefig.pad_inches"])
    if tight.x0 < 0 or tight.y0 < 0 or tight.x1 > inch_w or tight.y1 > inch_h:
        # something was drawn past the canvas: savefig grows it, given the box this draw found
        # (the box its own layout pass would find, so the file is the same)
        return _savefig(fig, box), None
    # savefig's size (the box truncated to whole pixels), its corner rounded to the nearest pixel;
    # the padding past the canvas is the figure's face colour, as savefig paints it
    left, top = round(box.x0 * dpi), round(h - box.y1 * dpi)
    cut = np.empty((int(box.height * dpi), int(box.width * dpi), 4), dtype=np.uint8)
    cut[:] = np.round(255 * np.array(mpl.colors.to_rgba(fig.get_facecolor()))).astype(np.uint8)
    rows = slice(max(top, 0), min(top + cut.shape[0], h))
    cols = slice(max(left, 0), min(left + cut.shape[1], w))
    cut[rows.start - top : rows.stop - top, cols.start - left : cols.stop - left] = pixels[
        rows, cols
    ]
    image = Image.fromarray(cut, "RGBA")
    shown = None
    if inline:
        scale = screen_dpi / dpi
        size = (max(1, round(image.width * scale)), max(1, round(image.height * scale)))
        small = image.resize(size, Image.Resampling.LANCZOS)
        if small.getextrema()[3][0] == 255:  # opaque (the style's figures): no alpha channel
            small = small.convert("RGB")
        # resampling blends every edge into new colours (ten times matplotlib's own inline image,
        # twice its PNG bytes); an adaptive 256-colour palette keeps notebooks light
        shown = _png(
            small.quantize(256, Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE), screen_dpi
        )
    return _png(image, dpi), shown


def show_inline(fig, png: bytes) -> None:
    """Display ``png`` (from :func:`render`) as ``fig``'s output and close ``fig``, so that the
    inline backend does not draw it again at the end of the cell."""
    import matplotlib.pyplot as plt
    from IPython.display import Image as Png
    from IPython.display import display

    display(Png(data=png))
    plt.close(fig)


def undrawn() -> bool:
    """Whether figures are built but not drawn (smoke mode with ``KINESTHETIC_SMOKE_FIGURES=undrawn``)."""
    return smoke() and os.environ.get(UNDRAWN_ENV) == "undrawn"


def _blank(fig) -> bytes:
    """A blank PNG of ``fig``'s size at ``savefig.dpi``: the undrawn draft."""
    dpi = _save_dpi(fig)
    w, h = (max(1, round(v * dpi)) for v in fig.get_size_inches())
    return _png(Image.new("RGB", (w, h), "white"), dpi)


def _save_dpi(fig) -> float:
    dpi = mpl.rcParams["savefig.dpi"]
    return fig.dpi if dpi == "figure" else float(dpi)


def _savefig(fig, bbox=None) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", **({} if bbox is None else {"bbox_inches": bbox}))
    return buf.getvalue()


def _png(image: Image.Image, dpi: float) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="png", dpi=(dpi, dpi))
    return buf.getvalue()


def _inline_backend() -> bool:
    """Whether this process's figures are shown by the inline backend of an IPython kernel (a
    notebook; not a script, nor an interactive backend such as ipympl's, whose figure stays open)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    kernel = shell is not None and getattr(shell, "kernel", None) is not None
    return kernel and "inline" in mpl.get_backend()
