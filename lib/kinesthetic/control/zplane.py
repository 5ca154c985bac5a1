"""z-plane root-locus figure: locus, unit circle, ζ contour, settling-time circle, chosen poles.

python-control's ``root_locus_plot`` draws a ζ/ωn grid without the ζ = 0.707 contour or a
settling-time circle, and its equal-aspect axes ignore later limits (python-control 0.10);
this helper computes the locus as ``control.root_locus_map`` does (:func:`locus_map`, the roots of
all gains at once) and draws the rest.

Dissertation: §6.4.1, §7.5.1 (root-locus design to ζ = 0.707, ts < 1.5 s).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from kinesthetic.control.design_spec import settling_circle_radius
from kinesthetic.control.plant_forms import check_plant, controller_tf
from kinesthetic.control.root_locus import default_gains


def zeta_contour(zeta: float, n: int = 200) -> np.ndarray:
    """Upper half of the constant-ζ curve z = e^(sh), s = ωn(−ζ + j√(1−ζ²)), from z = 1 to the
    negative real axis (ωd·h from 0 to π)."""
    if not 0.0 < zeta < 1.0:
        raise ValueError(f"zeta={zeta!r}: expected a damping ratio in (0, 1)")
    theta = np.linspace(0.0, math.pi, n)
    return np.exp(-zeta / math.sqrt(1.0 - zeta**2) * theta) * np.exp(1j * theta)


def locus_map(loop: ct.TransferFunction, gains: np.ndarray) -> np.ndarray:
    """``control.root_locus_map(loop, gains).loci``: the roots of den + K·num for each gain (rows,
    each sorted), every row's roots matched to the nearest of the previous row's, so that each
    column is one branch. The roots of all gains come from one batched companion-matrix
    eigenvalue call, where python-control calls ``np.roots`` once per gain; a characteristic
    polynomial that loses degree or has a root at 0 goes to python-control itself."""
    num, den = (
        np.trim_zeros(np.asarray(c, dtype=float), "f") for c in (loop.num[0][0], loop.den[0][0])
    )
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    char = den[None, :] + np.concatenate([np.zeros(len(den) - len(num)), num])[None, :] * k[:, None]
    if len(num) > len(den) or len(den) < 2 or np.any(char[:, 0] == 0) or np.any(char[:, -1] == 0):
        return ct.root_locus_map(loop, gains=k).loci
    deg = len(den) - 1
    comp = np.zeros((len(k), deg, deg))
    comp[:, 0, :] = -char[:, 1:] / char[:, :1]
    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    rows = np.sort(np.linalg.eigvals(comp).astype(complex), axis=1)
    loci = np.zeros_like(rows)
    loci[0] = rows[0]
    for n in range(1, len(rows)):
        # each root in turn takes the nearest free column (the lowest of equal distances, as
        # argmin over the free columns): its columns by distance, a stable sort of all at once
        near = np.argsort(
            np.abs(rows[n][:, None] - loci[n - 1][None, :]), axis=1, kind="stable"
        ).tolist()
        taken, src = [False] * deg, [0] * deg
        for i, cols in enumerate(near):
            j = next(c for c in cols if not taken[c])
            taken[j], src[j] = True, i
        loci[n] = rows[n][src]
    return loci


def root_locus_axes(
    plant: ct.TransferFunction,
    zeros: Sequence[float],
    *,
    marked: Mapping[str, Sequence[complex]] | None = None,
    zeta: float = 0.707,
    settling_s: float | None = 1.5,
    gains: np.ndarray | None = None,
    lim: float = 1.3,
    title: str | None = None,
    ax=None,
):
    """Root locus of Kc·∏(z − zc)/(z − 1)²·G(z) over Kc > 0 on the z-plane.

    Args:
        plant: discrete G(z).
        zeros: controller zeros (fixed along the locus).
        marked: label → closed-loop poles to mark (e.g. the chosen design's poles).
        zeta: damping ratio of the drawn contour.
        settling_s: draws |z| = e^(−4h/ts) (2 % settling circle) when given.
        gains: gains of the locus (default: dense log grid over the plant's gain scale).
        lim: half-width of the square view (axis limits ±lim; markers outside are clipped).
        title: axes title.
        ax: matplotlib axes (a new figure when None).
    Returns:
        the axes.

    Dissertation: §6.4.1, §7.5.1 (root-locus design to ζ = 0.707, ts < 1.5 s).
    """
    check_plant(plant)
    dt = float(plant.dt)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.2, 5.2))
    loop0 = controller_tf(1.0, zeros, dt) * plant
    k = default_gains(plant, 1500, (-6.0, 3.0)) if gains is None else np.asarray(gains, dtype=float)
    loci = locus_map(loop0, k)
    for i in range(loci.shape[1]):
        ax.plot(
            loci[:, i].real,
            loci[:, i].imag,
            color="0.35",
            lw=1.0,
            label="root locus (Kc > 0)" if i == 0 else None,
        )
    poles, zs = ct.poles(loop0), ct.zeros(loop0)
    ax.plot(poles.real, poles.imag, "x", color="k", ms=7, label="open-loop poles")
    ax.plot(zs.real, zs.imag, "o", mfc="none", color="k", ms=7, label="open-loop zeros")
    th = np.linspace(0, 2 * math.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="k", lw=0.8, ls=":", label="unit circle")
    zc = zeta_contour(zeta)
    ax.plot(zc.real, zc.imag, color="tab:green", lw=1.2, label=f"ζ = {zeta:g}")
    ax.plot(zc.real, -zc.imag, color="tab:green", lw=1.2)
    if settling_s is not None:
        r = settling_circle_radius(dt, settling_s)
        ax.plot(
            r * np.cos(th),
            r * np.sin(th),
            color="tab:red",
            lw=1.0,
            ls="--",
            label=f"|z| = e^(−4h/ts), ts = {settling_s:g} s",
        )
    markers = ["s", "D", "^", "v", "P"]
    for j, (label, poles) in enumerate((marked or {}).items()):
        p = np.asarray(poles, dtype=complex)
        ax.plot(p.real, p.imag, markers[j % len(markers)], ms=7, label=label)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.legend(loc="lower left", fontsize=7)
    if title:
        ax.set_title(title)
    return ax
