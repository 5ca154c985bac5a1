"""kinesthetic.style.render on a figure drawn past its canvas: the file is savefig's tight crop,
byte for byte, although savefig is given the tight box of render's own draw."""

from __future__ import annotations

import io

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

from kinesthetic import style


def test_past_the_canvas_the_file_is_savefigs_tight_crop(monkeypatch):
    monkeypatch.setenv("KINESTHETIC_SMOKE", "0")
    with mpl.rc_context():
        style.use()
        fig, axs = plt.subplots(3, 1, figsize=(5.0, 2.4), sharex=True)
        for ax in axs:
            ax.plot(np.linspace(0.0, 1.0, 50), np.linspace(0.0, 1.0, 50) ** 2)
        axs[2].set_ylabel("a label much longer than its row")  # runs past the bottom edge
        axs[2].set_xlabel("t (s)")
        buf = io.BytesIO()
        fig.savefig(buf, format="png")  # matplotlib's own tight crop
        png, shown = style.render(fig, inline=True)
        plt.close(fig)
    assert png == buf.getvalue() and shown is None
