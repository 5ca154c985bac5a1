"""kinesthetic.style: the full style, and the draft figures of smoke mode (make test)."""

from __future__ import annotations

import matplotlib as mpl
import matplotlib.pyplot as plt
import pytest
from PIL import Image

from kinesthetic import style
from kinesthetic.ledger import report


@pytest.mark.parametrize("smoke, dpi, bbox", [("0", 110, "tight"), ("1", 40, None)])
def test_saved_figures_full_or_draft(monkeypatch, tmp_path, smoke, dpi, bbox):
    monkeypatch.setenv("KINESTHETIC_SMOKE", smoke)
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
