"""kinesthetic.ident.conditioning: time units, jitter resampling and offsets, on records built here."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.ident.conditioning import remove_offsets
from kinesthetic.io.time_stamps import check_time_units, uniform_time


def test_time_in_milliseconds_is_named():
    t_ms = 50.0 * np.arange(200)  # a 50 ms logger writing milliseconds into t_s
    with pytest.raises(
        ValueError,
        match=r"rec: median sample step 50 s is above 1 s; the values \(0 … 9950\) look like "
        r"milliseconds: divide the column by 1000",
    ):
        check_time_units(t_ms, "rec")
    check_time_units(t_ms / 1000, "rec")  # seconds pass
    with pytest.raises(ValueError, match="check the time unit"):
        check_time_units(1.37 * np.arange(10), "slow")  # not ms-looking, still refused
    check_time_units(1.37 * np.arange(10), "slow", max_step_s=2.0)


def test_jitter_within_tolerance_is_resampled_onto_the_nominal_grid():
    rng = np.random.default_rng(1)
    h = 0.05
    t = h * np.arange(400) + rng.uniform(-0.002, 0.002, 400)
    t[0] = 0.0
    y = 3.0 + 2.0 * t  # linear: interpolation is exact
    grid, out, info = uniform_time(t, {"y": y}, "rec", jitter=0.1)
    assert (
        info.resampled and 0.06 < info.max_deviation <= 0.08 + 1e-9
    )  # steps deviate by up to 4 ms of 50
    np.testing.assert_allclose(np.diff(grid), info.h, rtol=1e-12)
    assert info.h == pytest.approx(h, rel=0.01) and grid[-1] <= t[-1]
    np.testing.assert_allclose(out["y"], 3.0 + 2.0 * grid, atol=1e-12)
    assert info.to_dict()["resampled"] is True


def test_jitter_beyond_tolerance_names_the_record_and_the_deviation():
    t = 0.05 * np.arange(100)
    t[40:] += 0.01  # one step of 60 ms: 20 % of the step
    with pytest.raises(
        ValueError,
        match=r"exp 'a': irregular sample time, largest deviation 20 % of the median step "
        r"0\.05 s \(step 0\.06 s at sample 40\); exceeds the strict 0\.001",
    ):
        uniform_time(t, {}, "exp 'a'")
    with pytest.raises(ValueError, match="exceeds resample_jitter=0.1"):
        uniform_time(t, {}, "exp 'a'", jitter=0.1)
    with pytest.raises(ValueError, match="resample_jitter"):
        uniform_time(t, {}, "x", jitter=0.7)


def test_uniform_record_passes_unchanged():
    t = 0.15 * np.arange(50)
    y = np.sin(t)
    grid, out, info = uniform_time(t, {"y": y}, "rec", jitter=0.1)
    assert not info.resampled and grid is t and out["y"] is y


def test_offsets_mean_and_linear_recover_the_operating_point_and_drift():
    t = np.linspace(0, 100, 1001)
    u = 30 + 20 * np.sign(np.sin(t))
    y = 15 + 0.01 * t + 0.5 * (u - 30)  # offset 15 (at mid time 50 s: 15.5), drift 0.01/s
    lin = remove_offsets(t, u, y, "linear")
    u_dev, y_dev = lin.apply(t, u, y)
    np.testing.assert_allclose(
        y_dev, 0.5 * u_dev, atol=1e-9
    )  # offset and drift gone, the dynamics kept
    assert abs(u_dev.mean()) < 1e-9 and abs(np.polyfit(t, u_dev, 1)[0]) < 1e-12
    assert lin.y_trend_per_s == pytest.approx(0.01 + 0.5 * lin.u_trend_per_s, rel=1e-9)
    assert lin.y == pytest.approx(15.5 + 0.5 * (lin.u - 30), rel=1e-9)  # at the mid time 50 s
    mean = remove_offsets(t, u, y, "mean")
    assert (mean.y, mean.y_trend_per_s) == (pytest.approx(y.mean()), 0.0)
    none = remove_offsets(t, u, y, "none")
    np.testing.assert_array_equal(none.apply(t, u, y)[1], y)
    assert "y_offset" in lin.to_dict()["apply"]
    with pytest.raises(ValueError, match="offsets='quadratic'"):
        remove_offsets(t, u, y, "quadratic")
