"""kinesthetic.style: the full style, and the draft figures of smoke mode (make test)."""

from __future__ import annotations

import io

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from kinesthetic import style
from kinesthetic.ledger import report


@pytest.mark.parametrize("smoke, dpi, bbox", [("0", 110, "tight"), ("1", 40, None)])
def test_saved_figures_full_or_draft(monkeypatch, tmp_path, smoke, dpi, bbox):
    monkeypatch.setenv("KINESTHETIC_SMOKE", smoke)
    monkeypatch.delenv(style.UNDRAWN_ENV, raising=False)
    with mpl.rc_context():
        style.use()
        assert mpl.rcParams["savefig.dpi"] == dpi and mpl.rcParams["savefig.bbox"] == bbox
        assert mpl.rcParams["figure.dpi"] == 75  # inline resolution, the same in both modes
        fig, ax = plt.subplots(figsize=(5.0, 2.0))
        ax.plot([0, 1], [0, 1])
        path = report.save_figure(fig, tmp_path, "f")
        plt.close(fig)
    with Image.open(path) as im:
        assert im.info["dpi"][0] == pytest.approx(dpi, abs=0.5)
        if bbox is None:  # "standard", no crop: the figure's own size in pixels
            assert im.size == (5 * dpi, 2 * dpi)


def _figure(outside: bool = False):
    fig, axes = plt.subplots(1, 2, figsize=(6.0, 2.5))
    t = np.linspace(0.0, 10.0, 400)
    for k, ax in enumerate(axes):
        ax.plot(t, np.sin((k + 1) * t), label="sin")
        ax.set_xlabel("t [s]")
        ax.legend()
    fig.tight_layout()  # every label inside the canvas
    if outside:  # a note past the canvas's right edge: the tight box reaches beyond it
        fig.text(1.15, 0.5, "outside the canvas")
    return fig


def _png(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGB"), dtype=float)


def test_render_is_one_draw_of_what_savefig_crops(monkeypatch):
    monkeypatch.setenv("KINESTHETIC_SMOKE", "0")
    with mpl.rc_context():
        style.use()
        fig = _figure()
        buf = io.BytesIO()
        fig.savefig(buf, format="png")  # matplotlib's tight crop: the reference
        draws = []
        fig.canvas.mpl_connect("draw_event", draws.append)
        png, shown = style.render(fig, inline=True)
        plt.close(fig)
    ref, got = _png(buf.getvalue()), _png(png)
    assert len(draws) == 1
    assert got.shape == ref.shape  # the same whole-pixel size as savefig's
    # the same picture: at most half a pixel apart (antialiased edges differ a little); the same
    # image cut 3 px further right would differ several times more
    assert np.abs(got - ref).mean() < 6.0
    assert np.abs(got[:, 3:] - ref[:, :-3]).mean() > 2 * np.abs(got - ref).mean()
    # the inline image: the same cut at figure.dpi (75 of 110 dpi), within a pixel
    small = _png(shown)
    assert small.shape[0] == pytest.approx(ref.shape[0] * 75 / 110, abs=1)
    assert small.shape[1] == pytest.approx(ref.shape[1] * 75 / 110, abs=1)
    # in a 256-colour palette (PNG-8), the same picture as the cut resampled in full colour
    with Image.open(io.BytesIO(shown)) as im:
        assert im.mode == "P"
    full = Image.fromarray(got.astype(np.uint8)).resize(
        small.shape[1::-1], Image.Resampling.LANCZOS
    )
    assert np.abs(small - np.asarray(full, dtype=float)).mean() < 3.0


def test_render_leaves_a_figure_reaching_past_its_canvas_to_savefig(monkeypatch):
    monkeypatch.setenv("KINESTHETIC_SMOKE", "0")
    with mpl.rc_context():
        style.use()
        fig = _figure(outside=True)
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        png, shown = style.render(fig, inline=True)
        plt.close(fig)
    wide = _png(buf.getvalue())
    assert wide.shape[1] > 6.0 * 110  # savefig grows the image to the note past the edge
    assert _png(png).shape == wide.shape and shown is None


def test_smoke_mode_renders_the_draft_and_no_inline_image(monkeypatch):
    monkeypatch.setenv("KINESTHETIC_SMOKE", "1")
    monkeypatch.delenv(style.UNDRAWN_ENV, raising=False)
    with mpl.rc_context():
        style.use()
        fig = _figure()
        png, shown = style.render(fig)
        plt.close(fig)
    draft = _png(png)
    assert draft.shape[:2] == (round(2.5 * 40), round(6.0 * 40)) and shown is None
    assert (draft < 128).any(axis=2).mean() > 0.01  # drawn: lines and labels darken the page


@pytest.mark.parametrize("smoke, drawn", [("1", False), ("0", True)])
def test_undrawn_drafts_only_in_smoke_mode(monkeypatch, smoke, drawn):
    """KINESTHETIC_SMOKE_FIGURES=undrawn: a smoke-mode figure is built but never drawn, its
    file a blank page of its size; outside smoke mode the variable changes nothing."""
    monkeypatch.setenv("KINESTHETIC_SMOKE", smoke)
    monkeypatch.setenv(style.UNDRAWN_ENV, "undrawn")
    with mpl.rc_context():
        style.use()
        fig = _figure()
        draws = []
        fig.canvas.mpl_connect("draw_event", draws.append)
        png, _ = style.render(fig, inline=False)
        plt.close(fig)
    page = _png(png)
    assert bool(draws) is drawn and bool(page.min() < 255) is drawn
    if not drawn:
        assert page.shape[:2] == (round(2.5 * 40), round(6.0 * 40))
