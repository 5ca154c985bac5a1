"""kinesthetic.ident.residuals: whiteness and input–residual correlation tests with 99 % bounds."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from kinesthetic.ident import residuals


def test_white_noise_passes_and_bound_is_z_over_sqrt_n():
    e = np.random.default_rng(0).normal(size=4000)
    test = residuals.whiteness_test(e, max_lag=25)
    assert test.passed and test.bound == pytest.approx(2.5758 / np.sqrt(4000), rel=1e-4)
    assert test.threshold == pytest.approx(44.314, abs=1e-2)  # χ²₀.₉₉ with 25 degrees of freedom


def test_ar1_residuals_fail_with_lag_one_correlation_near_the_pole():
    e = sig.lfilter([1.0], [1.0, -0.5], np.random.default_rng(1).normal(size=4000))
    test = residuals.whiteness_test(e)
    assert not test.passed and test.corr[0] == pytest.approx(0.5, abs=0.05)


def test_cross_correlation_finds_the_lag_of_a_missing_input_term():
    rng = np.random.default_rng(2)
    u = rng.normal(size=3000)
    e = rng.normal(size=3000)
    assert residuals.cross_correlation_test(e, u).passed
    e_bad = e + np.r_[np.zeros(3), u[:-3]]  # e(k) contains u(k−3): correlation 1/√2 at τ = 3
    test = residuals.cross_correlation_test(e_bad, u)
    assert not test.passed
    assert test.lags[np.argmax(test.corr)] == 3 and test.corr.max() == pytest.approx(
        1 / np.sqrt(2), abs=0.05
    )


def test_bad_input():
    with pytest.raises(ValueError, match="mismatched lengths"):
        residuals.cross_correlation_test(np.ones(100), np.arange(99.0))
    with pytest.raises(ValueError, match="constant"):
        residuals.cross_correlation_test(np.arange(100.0), np.ones(100))
    with pytest.raises(ValueError, match="too few"):
        residuals.whiteness_test(np.arange(40.0), max_lag=25)
    with pytest.raises(ValueError, match="e: NaN or infinite value at sample 0"):
        residuals.whiteness_test(np.r_[np.nan, np.arange(99.0)])
    with pytest.raises(ValueError, match=r"u: NaN or infinite value at sample 3"):
        residuals.cross_correlation_test(
            np.ones(100), np.r_[0.0, 1.0, 2.0, np.inf, np.arange(96.0)]
        )
    with pytest.raises(ValueError, match=r"e: expected a 1-D signal, got shape \(10, 10\)"):
        residuals.whiteness_test(np.ones((10, 10)))
