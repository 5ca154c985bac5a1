"""Plot helpers for notebook 01: data with fit and confidence band, derivative, Lyapunov run.

Each takes ``ax=None`` (a new figure if None), returns the axes, and never calls ``plt.show()``.

Dissertation: Fig. 4.4–4.6, Fig. 5.4, Fig. S3; §3.1.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

from kinesthetic.sensing.static import Fit


def _ax(ax: Axes | None) -> Axes:
    return plt.subplots()[1] if ax is None else ax


def panel_grid(n: int, ncols: int, width: float, row_height: float):
    """A figure of ``n`` panels in rows of ``ncols``, the unused ones hidden.

    Args:
        n: panels; ncols: panels per row; width: figure width (in); row_height: per row (in).
    Returns:
        (figure, the list of the n axes in reading order).
    """
    nrow = -(-n // ncols)
    fig, axes = plt.subplots(nrow, ncols, figsize=(width, row_height * nrow), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def plot_fit(
    p: ArrayLike,
    y: ArrayLike,
    fit: Fit,
    ax: Axes | None = None,
    *,
    level: float = 0.95,
    published: Fit | None = None,
    title: str = "",
    unit: str = "kΩ",
) -> Axes:
    """Samples ΔR(p), the fitted curve with its confidence band, and optionally the published curve.

    Args:
        p, y: samples (kPa, kΩ).
        fit: a fitted relation (with covariance).
        level: confidence level of the band of the mean curve.
        published: the dissertation's relation, drawn dashed.
        title: axes title.
        unit: the signal's unit (setup.json ``units``; the dissertation's kΩ by default).

    Dissertation: Fig. 4.4–4.6, Fig. 5.4, Fig. S3.
    """
    ax = _ax(ax)
    grid = np.linspace(np.min(p), np.max(p), 300)
    lo, hi = fit.band(grid, level)
    ax.plot(p, y, ".", ms=2, alpha=0.35, color="C0", label="samples")
    ax.fill_between(grid, lo, hi, color="C1", alpha=0.35, lw=0, label=f"{level:.0%} band (mean)")
    name = f"poly {fit.degree}" if fit.model == "poly" else "exp"
    ax.plot(grid, fit(grid), color="C1", label=f"fit: {name}, R² = {fit.r2:.4f}")
    if published is not None:
        ax.plot(grid, published(grid), "k--", lw=1, label="dissertation")
    ax.set(xlabel="pressure p (kPa)", ylabel=f"ΔR ({unit})", title=title)
    ax.legend(loc="upper left")
    return ax


def plot_derivative(
    fit: Fit,
    p_min: float,
    p_max: float,
    ax: Axes | None = None,
    *,
    bounds: dict | None = None,
    monotonic: tuple[float, float] | None = None,
    label: str = "",
    unit: str = "kΩ",
) -> Axes:
    """dΔR/dp over [p_min, p_max]: solid on the monotonic interval (rising or falling, as the
    sensor's sign), dotted elsewhere; bounds as markers; ``unit`` the signal's unit.

    Dissertation: §4.3 Eq. (4.8), §5.2.3 Eq. (5.3).
    """
    ax = _ax(ax)
    grid = np.linspace(p_min, p_max, 400)
    (line,) = ax.plot(grid, fit.derivative(grid), ":", lw=1)
    if monotonic is not None:
        inside = np.linspace(*monotonic, 300)
        ax.plot(
            inside, fit.derivative(inside), color=line.get_color(), lw=2, label=label or "dΔR/dp"
        )
    else:
        line.set_label(f"{label or 'dΔR/dp'} (never monotonic)")
    if bounds is not None:
        ax.plot(
            [bounds["p_at_min"], bounds["p_at_max"]],
            [bounds["min"], bounds["max"]],
            "o",
            color=line.get_color(),
            ms=4,
        )
    ax.axhline(0, color="k", lw=0.6)
    ax.set(xlabel="pressure p (kPa)", ylabel=f"dΔR/dp ({unit}/kPa)")
    return ax


def plot_lyapunov(
    run: pd.DataFrame, axes: tuple[Axes, Axes] | None = None, *, label: str = "", unit: str = "kΩ"
) -> tuple[Axes, Axes]:
    """V(t) and dV/dt(t) of an I-only run from :func:`kinesthetic.sensing.lyapunov.lyapunov_i_control`.

    Dissertation: §3.1 Eq. (3.2)–(3.5).
    """
    if axes is None:
        axes = tuple(plt.subplots(1, 2, figsize=(9, 3.2))[1])
    ax_v, ax_d = axes
    ax_v.plot(run["t_s"], run["V"], label=label)
    ax_v.set(xlabel="t (s)", ylabel=f"V = ½(ΔR − ΔR_ref)² ({unit}²)")
    ax_v.set_yscale("symlog", linthresh=1e-3)  # log above 1e-3, linear below (V reaches 0)
    ax_d.plot(run["t_s"], run["dV_dt"], label=label)
    ax_d.axhline(0, color="k", lw=0.6)
    ax_d.set(xlabel="t (s)", ylabel=f"dV/dt ({unit}²/s)")
    ax_d.set_yscale("symlog", linthresh=1e-3)
    return ax_v, ax_d
