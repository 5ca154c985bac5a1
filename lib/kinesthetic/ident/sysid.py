"""ARX identification from a biased PRBS: input design, least squares, order sweep, validation.

The dissertation's procedure (§3.3, §6.3, §7.4): drive the finger open loop with a biased
pseudo-random binary sequence, fit A(z) y = B(z) p + e by least squares for n = 1, 2, …
(m = n) and stop when the sum of squared one-step prediction errors improves by less than
1 %. Beside it this module gives what MATLAB's System Identification Toolbox users expect:
parameter standard errors (``arx``), AIC/FPE/MDL (``selstruc``), one-step and simulated
fit % (``compare``) and the residual tests of ``resid`` (99 % bounds).

Conventions: ``A = [1, a1, …, an]`` and ``B = [b1, …, bM]`` are the coefficients of
z⁰…z⁻ⁿ and z⁻¹…z⁻ᴹ; an input delay ``delay`` (MATLAB's nk) appears as ``delay − 1``
leading zeros of ``B``. ``m = 0`` fits a pure autoregression (no input), used for the
free decay of a tap test.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import signal

from kinesthetic.ident.residuals import (
    CorrelationTest,
    _as_signal,
    cross_correlation_test,
    whiteness_test,
)

__all__ = [
    "ArxModel",
    "CorrelationTest",
    "OrderSweep",
    "arx_dcgain",
    "arx_tf",
    "cross_correlation_test",
    "fit_arx",
    "fit_percent",
    "order_sweep",
    "prbs",
    "sample_period",
    "whiteness_test",
]


def prbs(
    n: int,
    bias: float,
    amplitude: float,
    p_flip: float = 0.5,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Biased pseudo-random binary sequence p(k) = bias + p_b(k), p_b(k) = ±amplitude.

    The sign flips at each sample with probability ``p_flip`` and the first sign is drawn at
    random, as in the dissertation (π = 0.5 gives a white binary input).

    Args:
        n: number of samples.
        bias: p_bias (input units, e.g. kPa).
        amplitude: |p_b| (input units); the input takes the values bias ± amplitude.
        p_flip: probability π that the sign flips at a sample, in (0, 1].
        rng: the random generator (required: the sequence must be reproducible).
    Returns:
        array of ``n`` input values.

    Dissertation: §3.3, Eq. (3.11); §6.3, Eq. (6.7); §7.4, Eq. (7.6).
    """
    if rng is None:
        raise ValueError("prbs(rng=None): pass a seeded numpy.random.Generator")
    if int(n) != n or n < 1:
        raise ValueError(f"prbs(n={n!r}): expected a positive integer number of samples")
    if not 0.0 < p_flip <= 1.0:
        raise ValueError(f"prbs(p_flip={p_flip!r}): expected a probability in (0, 1]")
    if not amplitude > 0:
        raise ValueError(f"prbs(amplitude={amplitude!r}): expected a positive amplitude")
    first = rng.choice([-1.0, 1.0])
    flips = rng.random(int(n) - 1) < p_flip
    signs = first * np.concatenate([[1.0], np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)])
    return bias + amplitude * signs


def sample_period(t: ArrayLike, name: str = "t", rtol: float = 1e-3) -> float:
    """The constant sample period of time stamps ``t`` (s); ValueError if not uniform."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"{name}: expected at least two time stamps")
    d = np.diff(t)
    if not np.all(np.isfinite(d)) or not np.all(d > 0):
        raise ValueError(f"{name}: time stamps must be finite and increasing")
    h = float(np.median(d))
    if np.max(np.abs(d - h)) > rtol * h:
        k = int(np.argmax(np.abs(d - h)))
        raise ValueError(
            f"{name}: non-uniform sample time ({d[k]:.6g} s at sample {k + 1}, median {h:.6g} s)"
        )
    return h


@dataclass(frozen=True)
class ArxModel:
    """An ARX model A(z) y = B(z) p + e with its least-squares statistics.

    Attributes:
        A: [1, a1, …, an].
        B: [b1, …, bM] for z⁻¹ … z⁻ᴹ (``delay − 1`` leading zeros), empty for m = 0.
        dt: sample period (s).
        delay: input delay nk ≥ 1 (samples).
        m: number of free input coefficients.
        param_std: standard errors of the free parameters [a1…an, b_delay…b_M].
        cov: their covariance σ²(ΦᵀΦ)⁻¹.
        sse: sum of squared one-step prediction errors over the ``n_eq`` equations.
        n_eq: number of equations (samples used in the fit).
        sst: total sum of squares of the fitted outputs about their mean; scales the SSE floor of
            the order criteria.
        intercept: the constant c of A(z) y = B(z) p + c + d·τ + e, estimated with θ (0 when not
            fitted); intercept_std its standard error (NaN when not fitted).
        drift_per_s: d, the linear-drift coefficient (output units per s) on τ = the time from the
            record's middle (s); drift_std its standard error.
        offset_terms: which of "intercept", "drift" were estimated (they count as parameters).
    """

    A: np.ndarray
    B: np.ndarray
    dt: float
    delay: int
    m: int
    param_std: np.ndarray
    cov: np.ndarray = field(repr=False)
    sse: float
    n_eq: int
    sst: float = np.nan
    intercept: float = 0.0
    intercept_std: float = np.nan
    drift_per_s: float = 0.0
    drift_std: float = np.nan
    offset_terms: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Order of A."""
        return len(self.A) - 1

    @property
    def theta(self) -> np.ndarray:
        """Free parameters [a1…an, b_delay…b_M] (the θ of Eq. (3.14))."""
        return np.concatenate([self.A[1:], self.B[self.delay - 1 :]])

    @property
    def n_params(self) -> int:
        """Number of estimated parameters d = n + m (+ 1 per offset term)."""
        return self.n + self.m + len(self.offset_terms)

    @property
    def rest_output(self) -> float:
        """The output at rest, y₀ = c / A(1): the steady state for p = 0 (no drift).

        Dissertation: beyond the paper (the operating point estimated with θ, issue 21).
        """
        return float(self.intercept / np.sum(self.A))

    def operating_input(self, y_ref: float) -> float:
        """The constant input p₀ at which the model's steady output equals ``y_ref``:
        p₀ = (y_ref − y₀) / G(1) (input units)."""
        return float((y_ref - self.rest_output) / self.dcgain())

    def _offset(self, N: int) -> np.ndarray:
        """c + d·τ(k) for k = 0…N−1, τ the time from the record's middle (s)."""
        tau = (np.arange(N) - 0.5 * (N - 1)) * self.dt
        return self.intercept + self.drift_per_s * tau

    @property
    def max_lag(self) -> int:
        """Samples needed before the first equation: max(n, delay + m − 1)."""
        return max(self.n, len(self.B))

    @property
    def noise_variance(self) -> float:
        """Unbiased equation-noise variance σ̂² = SSE / (N − d)."""
        return self.sse / (self.n_eq - self.n_params)

    @property
    def loss(self) -> float:
        """Loss function V = SSE / N (MATLAB's LossFcn)."""
        return self.sse / self.n_eq

    def floored_sse(self) -> float:
        """SSE floored at ε·SST (ε: float64 machine epsilon) for order comparisons.

        A fit exact to double precision (noiseless data) leaves an SSE of rounding noise, 0 on one
        machine and 1e-30 on another; below the floor all such fits count as the same exact fit, so
        ln V stays finite and the parameter penalties alone rank them. SST = 0 or unknown: the
        smallest normal float per equation.

        Dissertation: §3.3.1, §6.3 (the order sweep's SSE comparisons).
        """
        eps, tiny = np.finfo(float).eps, np.finfo(float).tiny
        return max(self.sse, eps * self.sst if self.sst > 0 else self.n_eq * tiny)

    def criteria(self) -> dict[str, float]:
        """AIC = N ln V + 2d, FPE = V (1 + d/N)/(1 − d/N), MDL = V (1 + d ln N / N) (MATLAB).

        V is the floored SSE over N (see :meth:`floored_sse`).
        """
        N, d = self.n_eq, self.n_params
        V = self.floored_sse() / N
        return {
            "aic": N * np.log(V) + 2 * d,
            "fpe": V * (1 + d / N) / (1 - d / N),
            "mdl": V * (1 + d * np.log(N) / N),
        }

    def to_tf(self) -> ct.TransferFunction:
        """G(z) = B(z)/A(z) as a python-control transfer function in z (:func:`arx_tf`)."""
        if self.m == 0:
            raise ValueError("to_tf(): an autoregression (m = 0) has no input transfer function")
        return arx_tf(self.A, self.B, self.dt)

    def dcgain(self) -> float:
        """G(1) = ΣB / ΣA (input units → output units; :func:`arx_dcgain`)."""
        return arx_dcgain(self.A, self.B)

    def predict(self, y: ArrayLike, u: ArrayLike | None = None) -> np.ndarray:
        """One-step-ahead prediction ŷ(k) = φ(k)ᵀθ from measured y and u (MATLAB ``compare(…, 1)``).

        The first ``max_lag`` samples have no prediction and are copied from ``y``.
        """
        y = _as_signal(y, "y")
        u = self._input(u, len(y))
        phi = _regressors(y, u, self.n, self.m, self.delay)
        yhat = y.copy()
        yhat[self.max_lag :] = phi @ self.theta + self._offset(len(y))[self.max_lag :]
        return yhat

    def simulate(
        self, u: ArrayLike | None, y0: ArrayLike, n_samples: int | None = None
    ) -> np.ndarray:
        """Free-run simulation A(z) ŷ = B(z) u (MATLAB ``compare``/``sim``, noise-free).

        Args:
            u: input sequence (ignored for m = 0).
            y0: the first ``max_lag`` outputs (initial conditions, e.g. the measured ones).
            n_samples: length for an autoregression (m = 0); default ``len(u)``.
        Returns:
            ŷ of the same length as u, starting with ``y0``.
        """
        y0 = _as_signal(y0, "y0")
        N = len(np.asarray(u)) if u is not None and self.m > 0 else int(n_samples or 0)
        u = self._input(u, N)
        L = self.max_lag
        if len(y0) < L:
            raise ValueError(f"simulate(y0): needs the first {L} outputs, got {len(y0)}")
        if N < L:
            raise ValueError(f"simulate(): {N} samples is fewer than the {L} initial conditions")
        y = np.zeros(N)
        y[:L] = y0[:L]
        if (
            N > L
        ):  # the recursion A ŷ = f from sample L on, f = B u + c + d·τ, from the measured past
            b = np.concatenate([[0.0], self.B]) if len(self.B) else np.zeros(1)
            f = signal.lfilter(b, [1.0], u) + self._offset(N)
            zi = signal.lfiltic([1.0], self.A, y[L - 1 :: -1])
            with np.errstate(over="ignore", invalid="ignore"):  # an unstable model may diverge
                y[L:] = signal.lfilter([1.0], self.A, f[L:], zi=zi)[0]
        return y

    def residuals(self, y: ArrayLike, u: ArrayLike | None = None) -> np.ndarray:
        """One-step prediction errors e(k) = y(k) − ŷ(k) for k ≥ ``max_lag``."""
        y = _as_signal(y, "y")
        return (y - self.predict(y, u))[self.max_lag :]

    def _input(self, u: ArrayLike | None, N: int) -> np.ndarray:
        if self.m == 0:
            return np.zeros(N)
        if u is None:
            raise ValueError("u: this model has an input; pass the input sequence")
        u = _as_signal(u, "u")
        if len(u) != N:
            raise ValueError(f"u: length {len(u)} does not match y's {N}")
        return u


def arx_tf(A: ArrayLike, B: ArrayLike, dt: float) -> ct.TransferFunction:
    """G(z) = B(z⁻¹)/A(z⁻¹) of an ARX model in positive powers of z (highest power first).

    A = [1, a1 … an], B = [b1 … bm] for z⁻¹ … z⁻ᵐ; both polynomials are multiplied by
    z^max(n, m). The one ARX → transfer-function conversion of the package.

    Dissertation: §3.3 Eq. (3.14); §6.3; Eq. (7.10)–(7.11).
    """
    a, b = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    order = max(len(a) - 1, len(b))
    num = np.concatenate([b, np.zeros(order - len(b))])
    den = np.concatenate([a, np.zeros(order + 1 - len(a))])
    return ct.tf(np.trim_zeros(num, "f"), den, float(dt))


def arx_dcgain(A: ArrayLike, B: ArrayLike) -> float:
    """Static gain G(1) = ΣB / ΣA of an ARX model (output units per input unit).

    Dissertation: §6.3 (G(1) ≈ 28, Fig. 6.5).
    """
    return float(np.sum(np.asarray(B, dtype=float)) / np.sum(np.asarray(A, dtype=float)))


def _regressors(y: np.ndarray, u: np.ndarray, n: int, m: int, delay: int) -> np.ndarray:
    """Rows φ(k)ᵀ = [−y(k−1) … −y(k−n), u(k−delay) … u(k−delay−m+1)] for k = L…N−1 (Eq. 3.12)."""
    N = len(y)
    L = max(n, delay + m - 1)
    cols = [-y[L - i : N - i] for i in range(1, n + 1)]
    cols += [u[L - delay - j : N - delay - j] for j in range(m)]
    return np.column_stack(cols) if cols else np.zeros((N - L, 0))


def fit_arx(
    y: ArrayLike,
    u: ArrayLike | None,
    n: int,
    m: int | None = None,
    delay: int = 1,
    dt: float | ArrayLike = 1.0,
    intercept: bool = False,
    drift: bool = False,
) -> ArxModel:
    """Least-squares ARX fit (Eq. (3.12)–(3.14); MATLAB ``arx(data, [n m delay])``).

    θ̂ minimises Σ (y(k) − φ(k)ᵀθ)² over k = L…N−1; solved by ``numpy.linalg.lstsq`` (SVD)
    on column-scaled regressors (the normal equations (3.14) give the same θ̂ but square the
    condition number); the singular values give the rank test.
    The covariance is σ̂²(ΦᵀΦ)⁻¹ with σ̂² = SSE/(N_eq − d). The dissertation's model has no
    offset; ``intercept`` adds a constant regressor (the operating point, estimated with θ
    instead of subtracted: a record that starts from rest has no meaningful mean) and ``drift``
    a linear-drift regressor τ (s from the record's middle).

    Args:
        y: output samples.
        u: input samples (same length), or None for an autoregression (then m = 0).
        n: order of A(z), ≥ 1.
        m: number of B coefficients (default n; 0 for no input).
        delay: input delay nk ≥ 1 in samples (the dissertation uses 1).
        dt: sample period in s, or the time stamps (checked to be uniform).
        intercept, drift: estimate the constant c and the drift d of A y = B p + c + d·τ + e.
    Returns:
        the fitted :class:`ArxModel` (``param_std``/``cov`` for θ; c and d with their own
        standard errors).
    Raises:
        ValueError: NaN/inf samples, mismatched lengths, non-uniform time stamps, too few
            samples for the order, a constant input, or a rank-deficient regression (an input
            that is not persistently exciting for this order).

    Dissertation: §3.3, Eq. (3.12)–(3.14); §6.3, Eq. (6.8)–(6.10); §7.4, Eq. (7.7)–(7.9).
    """
    y = _as_signal(y, "y")
    if m is None:
        m = 0 if u is None else n
    if int(n) != n or n < 1:
        raise ValueError(f"fit_arx(n={n!r}): expected an integer order >= 1")
    if int(m) != m or m < 0:
        raise ValueError(f"fit_arx(m={m!r}): expected an integer >= 0")
    if int(delay) != delay or delay < 1:
        raise ValueError(f"fit_arx(delay={delay!r}): expected an integer input delay >= 1")
    n, m, delay = int(n), int(m), int(delay)
    if np.ndim(dt) == 0:
        h = float(dt)
        if not h > 0:
            raise ValueError(f"fit_arx(dt={dt!r}): expected a positive sample period")
    else:
        if len(np.asarray(dt)) != len(y):
            raise ValueError(f"fit_arx(dt): {len(np.asarray(dt))} time stamps for {len(y)} samples")
        h = sample_period(dt, "fit_arx(dt)")
    if m > 0:
        if u is None:
            raise ValueError(f"fit_arx(m={m}): an input u is needed")
        u = _as_signal(u, "u")
        if len(u) != len(y):
            raise ValueError(f"fit_arx: mismatched lengths, y has {len(y)} samples and u {len(u)}")
        if np.ptp(u) == 0:
            raise ValueError(
                f"fit_arx: the input u is constant ({u[0]:g}); it does not excite the system"
            )
    else:
        u = np.zeros(len(y))
    terms = tuple(t for t, on in (("intercept", intercept), ("drift", drift)) if on)
    d = n + m + len(terms)
    L = max(n, delay + m - 1)
    if len(y) - L <= d:
        raise ValueError(
            f"fit_arx: too few samples ({len(y)}) for ARX(n={n}, m={m}, delay={delay}); "
            f"needs more than {L + d}"
        )
    phi = _regressors(y, u, n, m, delay)
    target = y[L:]
    extra = {"intercept": np.ones(len(y)), "drift": (np.arange(len(y)) - 0.5 * (len(y) - 1)) * h}
    if terms:
        phi = np.column_stack([phi] + [extra[t][L:] for t in terms])
    scale = np.linalg.norm(phi, axis=0)
    if np.any(scale == 0):
        raise ValueError("fit_arx: a regressor column is identically zero (signal is all zeros)")
    phi_s = phi / scale  # unit-norm columns: the rank test is then independent of the units
    theta_s, _, _, sv = np.linalg.lstsq(phi_s, target, rcond=None)
    if sv[-1] <= 1e-10 * sv[0]:
        raise ValueError(
            f"fit_arx: rank-deficient regression for ARX(n={n}, m={m}) (condition number "
            f"{sv[0] / max(sv[-1], 1e-300):.3g}); the input is not persistently exciting for this order"
        )
    theta = theta_s / scale
    resid = target - phi @ theta
    sse = float(resid @ resid)
    sst = float(((target - target.mean()) ** 2).sum())
    n_eq = len(target)
    cov_all = (sse / (n_eq - d)) * np.linalg.inv(phi_s.T @ phi_s) / np.outer(scale, scale)
    std_all = np.sqrt(np.diag(cov_all))
    est = {t: (float(theta[n + m + i]), float(std_all[n + m + i])) for i, t in enumerate(terms)}
    cov = cov_all[: n + m, : n + m]
    A = np.concatenate([[1.0], theta[:n]])
    B = np.concatenate([np.zeros(delay - 1 if m else 0), theta[n : n + m]])
    return ArxModel(
        A=A,
        B=B,
        dt=h,
        delay=delay,
        m=m,
        param_std=np.sqrt(np.diag(cov)),
        cov=cov,
        sse=sse,
        n_eq=n_eq,
        sst=sst,
        intercept=est.get("intercept", (0.0, np.nan))[0],
        intercept_std=est.get("intercept", (0.0, np.nan))[1],
        drift_per_s=est.get("drift", (0.0, np.nan))[0],
        drift_std=est.get("drift", (0.0, np.nan))[1],
        offset_terms=terms,
    )


@dataclass(frozen=True)
class OrderSweep:
    """Result of :func:`order_sweep`.

    Attributes:
        table: one row per n: n, sse, improvement (relative SSE decrease from n − 1), aic, fpe, mdl.
        selected_order: the dissertation's choice — the first n whose successor improves the
            SSE by less than ``stop_improvement`` (``max_order`` if none does).
        stopped: False when the rule never fired within ``max_order``.
        by_criterion: the order minimising each of aic, fpe, mdl.
        models: n → :class:`ArxModel`.
    """

    table: pd.DataFrame
    selected_order: int
    stopped: bool
    by_criterion: dict[str, int]
    models: dict[int, ArxModel] = field(repr=False)

    @property
    def selected(self) -> ArxModel:
        """The model of the selected order."""
        return self.models[self.selected_order]


def order_sweep(
    y: ArrayLike,
    u: ArrayLike | None,
    max_order: int,
    stop_improvement: float = 0.01,
    delay: int = 1,
    dt: float | ArrayLike = 1.0,
    rule: str = "sse",
    intercept: bool = False,
    drift: bool = False,
) -> OrderSweep:
    """Fit ARX(n, n) for n = 1…max_order and apply the "< 1 % SSE improvement" stop rule.

    All fits use the same equations (k ≥ max lag of the largest model) so their SSEs are
    comparable. AIC, FPE and MDL are reported beside the rule (MATLAB ``selstruc``).

    Args:
        y, u: output and input (u None: autoregressions, m = 0, e.g. a tap test's free decay).
        max_order: largest n tried (≥ 2).
        stop_improvement: relative SSE improvement below which the sweep stops (0.01 = 1 %).
        delay, dt, intercept, drift: as in :func:`fit_arx`.
        rule: ``"sse"`` — the dissertation's rule on the relative SSE improvement
            (SSE(n−1) − SSE(n))/SSE(n−1); ``"variance"`` — the drop of the unexplained output
            variance, (SSE(n−1) − SSE(n))/Σ(y − ȳ)² (MATLAB ``selstruc``'s plot). Use the latter
            when the residual is measurement noise rather than equation noise (a tap test's
            free decay): there higher AR orders keep whitening the noise and the relative
            SSE improvement never falls below 1 %.
    Returns:
        :class:`OrderSweep` (table columns n, sse, improvement, unexplained_pct, aic, fpe, mdl;
        ``improvement`` follows ``rule``).

    Dissertation: §3.3.1 and §6.3 ("increase n until … not more than 1 % in the reduction of
    the sum of squares of prediction errors").
    """
    if int(max_order) != max_order or max_order < 2:
        raise ValueError(f"order_sweep(max_order={max_order!r}): expected an integer >= 2")
    if rule not in ("sse", "variance"):
        raise ValueError(f"order_sweep(rule={rule!r}): expected 'sse' or 'variance'")
    if not 0 < stop_improvement < 1:
        raise ValueError(
            f"order_sweep(stop_improvement={stop_improvement!r}): expected a fraction in (0, 1)"
        )
    y = _as_signal(y, "y")
    max_order = int(max_order)
    if u is not None:
        u = _as_signal(u, "u")
        if len(u) != len(y):
            raise ValueError(
                f"order_sweep: mismatched lengths, y has {len(y)} samples and u {len(u)}"
            )
    lag_max = max(max_order, delay + max_order - 1) if u is not None else max_order
    y_eq = y[lag_max:]
    spread = float(np.sum((y_eq - y_eq.mean()) ** 2))
    if spread == 0:
        raise ValueError("order_sweep: y is constant")
    models: dict[int, ArxModel] = {}
    rows = []
    prev = None
    for n in range(1, max_order + 1):
        m = n if u is not None else 0
        start = lag_max - max(n, delay + m - 1)  # first equation at k = lag_max for every n
        t = dt if np.ndim(dt) == 0 else np.asarray(dt)[start:]
        model = fit_arx(
            y[start:], None if u is None else u[start:], n, m, delay, t, intercept, drift
        )
        models[n] = model
        basis = prev if rule == "sse" else spread
        improvement = None if prev is None else (prev - model.floored_sse()) / basis
        rows.append(
            {
                "n": n,
                "sse": model.sse,
                "improvement": improvement,
                "unexplained_pct": 100.0 * model.sse / spread,
                **model.criteria(),
            }
        )
        prev = model.floored_sse()
    table = pd.DataFrame(rows)
    selected, stopped = max_order, False
    for n in range(1, max_order):
        if table.loc[n, "improvement"] < stop_improvement:
            selected, stopped = n, True
            break
    by_criterion = {c: int(table.loc[table[c].idxmin(), "n"]) for c in ("aic", "fpe", "mdl")}
    return OrderSweep(
        table=table,
        selected_order=selected,
        stopped=stopped,
        by_criterion=by_criterion,
        models=models,
    )


def fit_percent(y: ArrayLike, yhat: ArrayLike, skip: int = 0) -> float:
    """Fit % = 100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖), the NRMSE complement of MATLAB ``compare``.

    Args:
        y: measured output; yhat: predicted or simulated output (same length).
        skip: leading samples left out (initial conditions copied from the data).
    Returns:
        fit in percent (100 is perfect, 0 is as good as the mean, can be negative; −inf when ŷ
        diverged to a non-finite value).
    """
    y = _as_signal(y, "y")[skip:]
    yhat = np.asarray(yhat, dtype=float)[skip:]
    if len(y) != len(yhat):
        raise ValueError(f"fit_percent: mismatched lengths {len(y)} and {len(yhat)}")
    spread = np.linalg.norm(y - y.mean())
    if spread == 0:
        raise ValueError("fit_percent: y is constant, the fit is undefined")
    with np.errstate(over="ignore", invalid="ignore"):
        err = np.linalg.norm(y - yhat)
    return float(100.0 * (1.0 - err / spread)) if np.isfinite(err) else -np.inf
