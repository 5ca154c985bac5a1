"""Residual tests of an identified model (MATLAB ``resid``): whiteness and input independence.

If an ARX model is right, its one-step prediction errors are white and uncorrelated with past
inputs. Per-lag 99 % bounds are drawn as MATLAB does; the pass/fail decision uses portmanteau
statistics over all lags at once. Re-exported by :mod:`kinesthetic.ident.sysid`.

Dissertation: beyond the paper (§3.3 assumes "e(t_k) is a white noise zero-mean" but does not test it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats


def _as_signal(x: ArrayLike, name: str) -> np.ndarray:
    """``x`` as a 1-D float array; ValueError naming ``name`` (and the first bad sample) otherwise."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D signal, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        k = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(f"{name}: NaN or infinite value at sample {k}")
    return x


@dataclass(frozen=True)
class CorrelationTest:
    """A residual correlation test (MATLAB ``resid``).

    Attributes:
        lags: lags τ (samples); corr: normalised correlation at each lag;
        bound: the per-lag 99 % bound z/√N (drawn on the plot);
        statistic, threshold: the portmanteau statistic and its χ² quantile;
        passed: statistic ≤ threshold; n_outside: lags outside ``bound``.
    """

    lags: np.ndarray
    corr: np.ndarray
    bound: float
    statistic: float
    threshold: float
    passed: bool
    n_outside: int


def _xcorr(a: np.ndarray, b: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """Normalised cross-correlation r_ab(τ) = Σ a(k) b(k−τ) / √(Σa² Σb²) (a, b zero-mean)."""
    N = len(a)
    out = np.empty(len(lags))
    for i, t in enumerate(lags):
        out[i] = a[t:] @ b[: N - t] if t >= 0 else a[: N + t] @ b[-t:]
    return out / np.sqrt((a @ a) * (b @ b))


def whiteness_test(e: ArrayLike, max_lag: int = 25, confidence: float = 0.99) -> CorrelationTest:
    """Residual whiteness: autocorrelation of the one-step errors at lags 1…max_lag.

    Per-lag bound z_{(1+c)/2}/√N as in MATLAB ``resid``; pass/fail by the Ljung–Box statistic
    Q = N(N+2) Σ r²(τ)/(N−τ) against χ²_{max_lag} at ``confidence`` (testing all lags at once,
    so 25 lags do not give a 22 % false-alarm rate as per-lag checks would).
    """
    e = _as_signal(e, "e")
    e = e - e.mean()
    N = len(e)
    if N <= 2 * max_lag:
        raise ValueError(f"whiteness_test: {N} residuals are too few for max_lag={max_lag}")
    lags = np.arange(1, max_lag + 1)
    r = _xcorr(e, e, lags)
    q = float(N * (N + 2) * np.sum(r**2 / (N - lags)))
    thr = float(stats.chi2.ppf(confidence, max_lag))
    bound = float(stats.norm.ppf(0.5 + confidence / 2) / np.sqrt(N))
    return CorrelationTest(lags, r, bound, q, thr, q <= thr, int(np.sum(np.abs(r) > bound)))


def cross_correlation_test(
    e: ArrayLike, u: ArrayLike, max_lag: int = 25, confidence: float = 0.99
) -> CorrelationTest:
    """Independence of residuals and input: r_eu(τ) at τ = −max_lag…max_lag.

    ``u`` must be aligned with ``e`` (pass ``u[model.max_lag:]``). Under the hypothesis that e
    is white and independent of u, √N r_eu(τ) is N(0, 1) whatever the colour of u, so the
    per-lag bound is z/√N; pass/fail by S = N Σ r_eu² against χ²_{2·max_lag+1}. Significant
    correlation at τ > 0 means missing dynamics (under-ordered model or wrong delay); at τ < 0
    it points to feedback in the data.
    """
    e = _as_signal(e, "e")
    u = _as_signal(u, "u")
    if len(e) != len(u):
        raise ValueError(f"cross_correlation_test: mismatched lengths e {len(e)} and u {len(u)}")
    if np.ptp(u) == 0:
        raise ValueError("cross_correlation_test: the input u is constant")
    N = len(e)
    if N <= 2 * max_lag:
        raise ValueError(f"cross_correlation_test: {N} samples are too few for max_lag={max_lag}")
    lags = np.arange(-max_lag, max_lag + 1)
    r = _xcorr(e - e.mean(), u - u.mean(), lags)
    s = float(N * np.sum(r**2))
    thr = float(stats.chi2.ppf(confidence, len(lags)))
    bound = float(stats.norm.ppf(0.5 + confidence / 2) / np.sqrt(N))
    return CorrelationTest(lags, r, bound, s, thr, s <= thr, int(np.sum(np.abs(r) > bound)))
