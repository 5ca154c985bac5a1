"""kinesthetic.control.zplane: the z-plane root-locus figure (light checks on the drawn geometry)."""

from __future__ import annotations

import math

import control as ct
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from kinesthetic.control import design_spec, zplane  # noqa: E402

G7 = ct.tf([26.85, -0.2633], [1.0, -0.4305, 0.04118], 0.15)


def test_zeta_contour_has_constant_zeta():
    z = zplane.zeta_contour(0.707)[1:-1]
    np.testing.assert_allclose(design_spec.pole_zetas(z, 0.15), 0.707, atol=1e-9)
    assert zplane.zeta_contour(0.5)[0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="zeta"):
        zplane.zeta_contour(1.0)


def test_root_locus_axes_draws_circles_locus_and_marks():
    fig, ax = plt.subplots()
    poles = [0.819, 0.419, 0.093 + 0.321j, 0.093 - 0.321j]
    out = zplane.root_locus_axes(G7, [0.35, 0.85], marked={"Kc·h": poles}, settling_s=1.5, ax=ax)
    assert out is ax
    radii = {}
    for line in ax.get_lines():
        x, y = line.get_data()
        r = np.hypot(np.asarray(x, float), np.asarray(y, float))
        radii[line.get_label()] = (r.min(), r.max())
    unit = radii["unit circle"]
    assert unit == pytest.approx((1.0, 1.0))
    ts_label = [k for k in radii if k.startswith("|z|")][0]
    assert radii[ts_label][0] == pytest.approx(math.exp(-4 * 0.15 / 1.5), abs=1e-9)
    assert "root locus (Kc > 0)" in radii and "Kc·h" in radii
    assert ax.get_xlim() == pytest.approx((-1.3, 1.3))
    plt.close(fig)


def test_root_locus_axes_new_figure_and_bad_plant():
    ax = zplane.root_locus_axes(G7, [0.35, 0.85], settling_s=None)
    labels = [line.get_label() for line in ax.get_lines()]
    assert "unit circle" in labels and not any(
        lb.startswith("|z|") for lb in labels
    )  # no ts circle asked for
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="discrete-time"):
        zplane.root_locus_axes(ct.tf([1], [1, 1]), [0.5])
