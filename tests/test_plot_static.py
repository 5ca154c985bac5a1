"""kinesthetic.sensing.plot_static: what the notebook-01 plot helpers draw, checked on the drawn data."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from kinesthetic.sensing.plot_static import plot_derivative, plot_fit, plot_lyapunov  # noqa: E402
from kinesthetic.sensing.static import Fit, fit_poly  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _line(ax, label):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def test_plot_fit_draws_samples_fit_band_and_the_published_curve():
    rng = np.random.default_rng(0)
    p = np.repeat(np.arange(0.0, 50.0, 5.0), 5)
    y = 0.5 * p + 2.0 + rng.normal(0.0, 0.3, p.size)
    fit = fit_poly(p, y, 1)
    ax = plot_fit(p, y, fit, published=Fit.poly([0.5, 2.0]))
    samples = _line(ax, "samples")
    assert np.array_equal(samples.get_xdata(), p) and np.array_equal(samples.get_ydata(), y)
    fitted = next(line for line in ax.get_lines() if line.get_label().startswith("fit: poly 1"))
    gx = np.asarray(fitted.get_xdata())
    assert (gx[0], gx[-1]) == (0.0, 45.0)  # over the data's pressure range
    np.testing.assert_allclose(fitted.get_ydata(), fit(gx), rtol=1e-12)
    np.testing.assert_allclose(_line(ax, "dissertation").get_ydata(), 0.5 * gx + 2.0, rtol=1e-12)
    band = ax.collections[0].get_paths()[0].vertices  # fill_between: the band around the mean curve
    lo, hi = fit.band(gx, 0.95)
    assert band[:, 1].min() == pytest.approx(lo.min(), abs=1e-9) and band[
        :, 1
    ].max() == pytest.approx(hi.max(), abs=1e-9)


def test_plot_derivative_is_the_analytic_slope_solid_on_the_monotonic_range():
    fit = Fit.poly([-0.01, 1.0, 0.0])  # ΔR = −0.01p² + p: dΔR/dp = 1 − 0.02p, positive for p < 50
    bounds = {"p_at_min": 80.0, "p_at_max": 0.0, "min": -0.6, "max": 1.0}
    ax = plot_derivative(fit, 0.0, 80.0, bounds=bounds, monotonic=(0.0, 50.0), label="g")
    dotted, solid = ax.get_lines()[:2]
    x = np.asarray(dotted.get_xdata())
    np.testing.assert_allclose(dotted.get_ydata(), 1 - 0.02 * x, atol=1e-12)
    assert solid.get_label() == "g" and np.asarray(solid.get_xdata()).max() == pytest.approx(50.0)
    markers = ax.get_lines()[2]
    assert list(markers.get_xdata()) == [80.0, 0.0] and list(markers.get_ydata()) == [-0.6, 1.0]
    never = plot_derivative(Fit.poly([-1.0, 0.0]), 0.0, 5.0)
    assert never.get_lines()[0].get_label().endswith("(never monotonic)")


def test_plot_lyapunov_draws_v_and_its_derivative():
    t = np.linspace(0.0, 2.0, 21)
    run = pd.DataFrame({"t_s": t, "V": 50 * np.exp(-2 * t), "dV_dt": -100 * np.exp(-2 * t)})
    ax_v, ax_d = plot_lyapunov(run, label="K = 0.5")
    np.testing.assert_allclose(ax_v.get_lines()[0].get_ydata(), run["V"])
    np.testing.assert_allclose(ax_d.get_lines()[0].get_ydata(), run["dV_dt"])
    assert ax_v.get_yscale() == "symlog" and ax_v.get_lines()[0].get_label() == "K = 0.5"
    fig, axes = plt.subplots(1, 2)
    assert plot_lyapunov(run, tuple(axes)) == tuple(axes)  # draws into the given axes
