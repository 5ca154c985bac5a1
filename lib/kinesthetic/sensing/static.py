"""Static characteristic relations ΔR(p): fits, model choice, derivative bounds, monotonic range.

A soft finger's sensor resistance change ΔR (kΩ) against inflation pressure p (kPa) is fitted
by polynomials of degree 1–5 and by the exponential a·e^(b·p); the model is chosen by the
Bayesian information criterion. From the chosen fit come the derivative bounds over a pressure
range and the largest interval where dΔR/dp > 0, which the Lyapunov argument of §3.1 needs
(:mod:`kinesthetic.sensing.lyapunov` does that analysis). A sensor whose ΔR falls with pressure is
handled by a sign (:func:`sensor_sign`); a relation flat within noise is flagged (:func:`is_flat`,
an F-test against a constant); a relation needs at least three distinct pressure steps.

Why BIC and not AIC: the question here is *which relation the finger has* (the order), not the
best predictor. BIC = N ln(SSE/N) + k ln N is consistent — with the hundreds of samples of a
characterization it over-fits one extra coefficient with probability P(χ²₁ > ln N) ≈ 1.5 %
(N = 365), whereas AIC's fixed penalty 2k over-fits with P(χ²₁ > 2) ≈ 16 % whatever N is.
Both are reported.

Polynomial least squares and the exponential fit use numpy.polyfit and scipy.optimize.curve_fit;
the derivative bounds and monotonic range are written by hand here (no library does them).

Dissertation: §3.1 Eq. (3.1)–(3.5); §4.3 Eq. (4.1)–(4.9); §5.2.3 Eq. (5.2)–(5.4).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import optimize, stats

MODELS = ("poly", "exp")
MIN_STEPS = 3  #: distinct pressure steps a relation needs (a line plus one step to test it)


@dataclass(frozen=True)
class Fit:
    """A relation ΔR(p): fitted to data, or published (then without covariance) — the one
    relation type of the package: the fits, the plants (:mod:`kinesthetic.sim.plants.static_map`) and
    the virtual lab's characterizations use it.

    Attributes:
        model: ``"poly"`` or ``"exp"``.
        coefficients: poly — highest power first (kΩ/kPaⁱ); exp — [a (kΩ), b (1/kPa)] of a·e^(b·p).
        cov: covariance of the coefficients (same order), None for a published relation.
        n: number of samples fitted.
        sse: residual sum of squares (kΩ²).
        r2: coefficient of determination.
        rmse: root-mean-square residual (kΩ).
        p_range: (min, max) pressure of the fitted data (kPa).
        sst: total sum of squares of the fitted ΔR about its mean (kΩ²); scales the SSE floor of aic/bic.
        source: where a published relation comes from, e.g. "Eq. (4.1)" ("" for a fit).

    Dissertation: §3.1, §4.3, §5.2.3 (the relations ΔR(p)).
    """

    model: str
    coefficients: np.ndarray
    cov: np.ndarray | None = None
    n: int = 0
    sse: float = math.nan
    r2: float = math.nan
    rmse: float = math.nan
    p_range: tuple[float, float] = (math.nan, math.nan)
    sst: float = math.nan
    source: str = ""
    _c: np.ndarray = field(init=False, repr=False, compare=False)
    _horner: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"Fit(model={self.model!r}): expected one of {MODELS}")
        c = np.asarray(self.coefficients, dtype=float)
        if self.model == "exp" and c.shape != (2,):
            raise ValueError(f"Fit(model='exp'): expected coefficients [a, b], got {c.tolist()}")
        object.__setattr__(self, "_c", c)
        object.__setattr__(self, "_horner", tuple(float(v) for v in c))

    @classmethod
    def poly(cls, coefficients: Iterable[float], source: str = "") -> Fit:
        """A published polynomial (highest power first)."""
        return cls("poly", np.asarray(list(coefficients), dtype=float), source=source)

    @classmethod
    def exp(cls, a: float, b: float, source: str = "") -> Fit:
        """A published exponential a·e^(b·p)."""
        return cls("exp", np.array([a, b], dtype=float), source=source)

    @property
    def degree(self) -> int | None:
        """Polynomial degree (None for the exponential)."""
        return len(self._c) - 1 if self.model == "poly" else None

    @property
    def k(self) -> int:
        """Number of fitted coefficients."""
        return len(self._c)

    def _log_loss(self) -> float:
        # ln(SSE/N) with SSE floored at ε·SST (ε: float64 machine epsilon). A fit exact to double
        # precision (noiseless data) leaves an SSE of rounding noise: 0 on one machine, 1e-30 on
        # another. Below the floor all such fits are the same exact fit, so the criteria stay finite
        # and the parameter penalty alone ranks them. Constant data (SST = 0): the smallest normal float.
        floor = np.finfo(float).eps * self.sst if self.sst > 0 else self.n * np.finfo(float).tiny
        return math.log(max(self.sse, floor) / self.n)

    @property
    def aic(self) -> float:
        """Akaike information criterion N ln(SSE/N) + 2k (Gaussian errors; SSE floored at ε·SST)."""
        return self.n * self._log_loss() + 2 * self.k

    @property
    def bic(self) -> float:
        """Bayesian information criterion N ln(SSE/N) + k ln N (Gaussian errors; SSE floored at ε·SST)."""
        return self.n * self._log_loss() + self.k * math.log(self.n)

    def __call__(self, p: ArrayLike) -> np.ndarray | float:
        """ΔR(p) in kΩ (a float for a scalar p).

        A float p of a polynomial is evaluated by Horner's rule on Python floats: the operations
        of ``np.polyval`` in the same order (the same result, bit for bit) without its array set-up,
        which dominated the simulated loops that call the relation once per sample and per root
        iteration."""
        if self.model == "poly" and isinstance(p, float | int):
            y = 0.0
            for c in self._horner:
                y = y * p + c
            return y
        p = np.asarray(p, dtype=float)
        if self.model == "poly":
            y = np.polyval(self._c, p)
        else:
            y = self._c[0] * np.exp(self._c[1] * p)
        return float(y) if p.ndim == 0 else y

    def derivative(self, p: ArrayLike) -> np.ndarray | float:
        """dΔR/dp in kΩ/kPa (a float for a scalar p)."""
        p = np.asarray(p, dtype=float)
        if self.model == "poly":
            d = np.polyval(np.polyder(self._c), p)
        else:
            a, b = self._c
            d = a * b * np.exp(b * p)
        return float(d) if p.ndim == 0 else d

    def inverse(self, value: float, p_lo: float, p_hi: float) -> float:
        """p in [p_lo, p_hi] with ΔR(p) = value (clipped to the ends; the relation must be
        monotonic there). Root by ``scipy.optimize.brentq``."""
        if value <= self(p_lo):
            return float(p_lo)
        if value >= self(p_hi):
            return float(p_hi)
        return float(optimize.brentq(lambda p: self(p) - value, p_lo, p_hi, xtol=1e-10))

    def critical_points(self) -> np.ndarray:
        """Real p where d²ΔR/dp² = 0 (candidates for extrema of the derivative), kPa."""
        if self.model == "exp" or self.k < 4:
            return np.array([])
        return _real_roots(np.polyder(self._c, 2))

    def derivative_roots(self) -> np.ndarray:
        """Real p where dΔR/dp = 0, kPa (none for the exponential with a·b ≠ 0)."""
        if self.model == "exp":
            return np.array([])
        return _real_roots(np.polyder(self._c)) if self.k > 2 else np.array([])

    def gradient(self, p: ArrayLike) -> np.ndarray:
        """∂ΔR/∂θ at p, shape (len(p), k): the Jacobian used for the confidence band."""
        p = np.atleast_1d(np.asarray(p, dtype=float))
        if self.model == "poly":
            return np.vander(p, self.k)
        a, b = self._c
        e = np.exp(b * p)
        return np.column_stack([e, a * p * e])

    def band(self, p: ArrayLike, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """Pointwise confidence band of the mean curve (not of single samples).

        Args:
            p: pressures (kPa).
            level: confidence level, e.g. 0.95.
        Returns:
            (lower, upper) in kΩ: ΔR(p) ∓ t_{(1+level)/2, N−k} · sqrt(J Σ Jᵀ), J = ∂ΔR/∂θ (the
            delta method; exact for polynomials).
        """
        if self.cov is None:
            raise ValueError(
                "Fit.band: a published relation has no covariance; fit it to data first"
            )
        if not 0 < level < 1:
            raise ValueError(f"Fit.band(level={level}): expected 0 < level < 1")
        se = self.mean_stderr(p)
        t = stats.t.ppf(0.5 + level / 2, self.n - self.k)
        y = self(np.atleast_1d(np.asarray(p, dtype=float)))
        return y - t * se, y + t * se

    def mean_stderr(self, p: ArrayLike) -> np.ndarray:
        """Standard error of the fitted mean curve ΔR(p) in kΩ: sqrt(J Σ Jᵀ), J = ∂ΔR/∂θ (delta method)."""
        if self.cov is None:
            raise ValueError(
                "Fit.mean_stderr: a published relation has no covariance; fit it to data first"
            )
        jac = self.gradient(p)
        return np.sqrt(np.einsum("ij,jk,ik->i", jac, self.cov, jac))

    def scheffe_factor(self, level: float = 0.999) -> float:
        """Multiplier sqrt(k·F_level(k, N−k)) of a simultaneous (Scheffé) band over the whole curve."""
        return math.sqrt(self.k * stats.f.ppf(level, self.k, self.n - self.k))

    def derivative_stderr(self, p: ArrayLike) -> np.ndarray:
        """Standard error of the fitted dΔR/dp at p (kΩ/kPa), by the delta method on the covariance."""
        if self.cov is None:
            raise ValueError("Fit.derivative_stderr: a published relation has no covariance")
        p = np.atleast_1d(np.asarray(p, dtype=float))
        if self.model == "poly":
            powers = np.arange(self.k - 1, -1, -1)
            jac = np.where(powers > 0, powers * p[:, None] ** np.maximum(powers - 1, 0), 0.0)
        else:
            a, b = self._c
            e = np.exp(b * p)
            jac = np.column_stack([b * e, a * e * (1 + b * p)])
        return np.sqrt(np.einsum("ij,jk,ik->i", jac, self.cov, jac))

    def stderr(self) -> np.ndarray:
        """Standard errors of the coefficients (same order)."""
        if self.cov is None:
            raise ValueError("Fit.stderr: a published relation has no covariance")
        return np.sqrt(np.diag(self.cov))

    def label(self, digits: int = 4) -> str:
        """Formula with coefficients to ``digits`` significant digits, e.g. '0.0064p² + 0.93p + 1.1'."""
        if self.model == "exp":
            return f"{self._c[0]:.{digits}g}·e^({self._c[1]:.{digits}g}p)"
        sup = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")
        text = ""
        for i, c in enumerate(self._c):
            power = self.k - 1 - i
            x = "" if power == 0 else ("p" if power == 1 else f"p{str(power).translate(sup)}")
            sign = ("−" if c < 0 else "") if i == 0 else (" − " if c < 0 else " + ")
            text += f"{sign}{abs(c):.{digits}g}{x}"
        return text

    def to_dict(self) -> dict:
        """The JSON form of the results contract: model, degree (poly), coefficients, r2, rmse."""
        out: dict = {"model": self.model}
        if self.model == "poly":
            out["degree"] = self.degree
        out.update(coefficients=self._c.tolist(), r2=self.r2, rmse=self.rmse)
        return out


def relation(spec: Fit | Iterable[float] | tuple, source: str = "") -> Fit:
    """A published ΔR(p) from its short form: polynomial coefficients (highest power first) or
    ``("exp", a, b)`` for a·e^(b·p); a :class:`Fit` is returned as it is.

    Raises:
        ValueError: the spec is neither (names the spec).

    Dissertation: §4.3 Eq. (4.1)–(4.3), §5.2.3 Eq. (5.2), (5.4).
    """
    if isinstance(spec, Fit):
        return spec
    if isinstance(spec, (tuple, list)) and len(spec) == 3 and spec[0] == "exp":
        return Fit.exp(float(spec[1]), float(spec[2]), source=source)
    try:
        c = np.asarray(spec, dtype=float)
    except (TypeError, ValueError):
        c = np.array([math.nan])
    if c.ndim != 1 or c.size == 0 or not np.isfinite(c).all():
        raise ValueError(f"relation({spec!r}): expected polynomial coefficients or ('exp', a, b)")
    return Fit("poly", c, source=source)


def _real_roots(coeffs: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    r = np.roots(coeffs)
    return np.sort(r[np.abs(r.imag) <= tol * np.maximum(1.0, np.abs(r.real))].real)


def _data(p: ArrayLike, y: ArrayLike, k: int) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(p, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if p.shape != y.shape:
        raise ValueError(f"fit: pressure ({p.size}) and ΔR ({y.size}) differ in length")
    if not (np.isfinite(p).all() and np.isfinite(y).all()):
        raise ValueError("fit: pressure and ΔR must be finite")
    if np.unique(p).size < k or p.size <= k:
        raise ValueError(
            f"fit: {k} coefficients need more than {k} samples at ≥ {k} distinct pressures; "
            f"got {p.size} samples at {np.unique(p).size} pressures"
        )
    return p, y


def _finish(model: str, c: np.ndarray, cov: np.ndarray, p: np.ndarray, y: np.ndarray) -> Fit:
    fit = Fit(model, c, cov)
    resid = y - fit(p)
    sse = float(resid @ resid)
    sst = float(((y - y.mean()) ** 2).sum())
    return Fit(
        model,
        c,
        cov,
        n=p.size,
        sse=sse,
        sst=sst,
        r2=1.0 - sse / sst if sst > 0 else math.nan,
        rmse=math.sqrt(sse / p.size),
        p_range=(float(p.min()), float(p.max())),
    )


COV_TYPES = ("hc1", "ols")


def _covariance(
    model: str, c: np.ndarray, bread: np.ndarray, p: np.ndarray, y: np.ndarray, cov_type: str
) -> np.ndarray:
    """Coefficient covariance from the bread (JᵀJ)⁻¹: OLS s²·bread, or White's HC1 sandwich."""
    if cov_type not in COV_TYPES:
        raise ValueError(f"cov_type={cov_type!r}: expected one of {COV_TYPES}")
    fit = Fit(model, c)
    resid = y - fit(p)
    dof = p.size - c.size
    if cov_type == "ols":
        return bread * float(resid @ resid) / dof
    jac = fit.gradient(p)
    meat = jac.T @ (jac * resid[:, None] ** 2)
    return bread @ meat @ bread * p.size / dof


def fit_poly(p: ArrayLike, y: ArrayLike, degree: int, cov_type: str = "hc1") -> Fit:
    """Least-squares polynomial ΔR(p) of the given degree (numpy.polyfit).

    Args:
        p: pressures (kPa).
        y: ΔR samples (kΩ).
        degree: polynomial degree ≥ 1.
        cov_type: ``"hc1"`` (default) — White's heteroscedasticity-consistent sandwich
            (XᵀX)⁻¹ Xᵀdiag(r²)X (XᵀX)⁻¹ · N/(N−k), because the sensor noise grows with pressure
            (Ch. 8: "sensitive to the noise … especially at higher pressure values");
            ``"ols"`` — s²(XᵀX)⁻¹ with s² = SSE/(N − k).
    Returns:
        :class:`Fit` with coefficients highest power first and their covariance.
    Dissertation: §4.3 Eq. (4.1), (4.3); §5.2.3 Eq. (5.2), (5.4).
    """
    if int(degree) != degree or degree < 1:
        raise ValueError(f"fit_poly(degree={degree}): expected an integer ≥ 1")
    p, y = _data(p, y, degree + 1)
    c, bread = np.polyfit(p, y, degree, cov="unscaled")
    return _finish("poly", c, _covariance("poly", c, bread, p, y, cov_type), p, y)


def fit_exp(p: ArrayLike, y: ArrayLike, cov_type: str = "hc1") -> Fit:
    """Least-squares exponential ΔR(p) = a·e^(b·p) (scipy.optimize.curve_fit on ΔR itself).

    The start values come from a straight line through ln|ΔR| of the samples with the majority
    sign. Args/Returns as :func:`fit_poly`; coefficients [a, b]; the covariance uses the Jacobian
    at the solution.
    Raises:
        RuntimeError: curve_fit does not converge.
    Dissertation: §4.3 Eq. (4.2).
    """
    p, y = _data(p, y, 2)
    sign = 1.0 if (y > 0).sum() >= (y < 0).sum() else -1.0
    keep = sign * y > 0
    if keep.sum() >= 2 and np.unique(p[keep]).size >= 2:
        b0, ln_a0 = np.polyfit(p[keep], np.log(sign * y[keep]), 1)
    else:
        b0, ln_a0 = 0.0, math.log(max(abs(y).max(), 1e-12))
    c, _ = optimize.curve_fit(
        lambda x, a, b: a * np.exp(b * x), p, y, p0=[sign * math.exp(ln_a0), b0], maxfev=20000
    )
    jac = Fit("exp", c).gradient(p)
    bread = np.linalg.pinv(jac.T @ jac)
    return _finish("exp", c, _covariance("exp", c, bread, p, y, cov_type), p, y)


def require_steps(p: ArrayLike, where: str) -> None:
    """Raise ValueError naming ``where`` when ``p`` has fewer than ``MIN_STEPS`` distinct pressure steps."""
    steps = np.unique(np.asarray(p, dtype=float))
    if steps.size < MIN_STEPS:
        raise ValueError(
            f"{where}: {steps.size} distinct pressure step(s) ({', '.join(f'{v:g}' for v in steps)} kPa); "
            f"a static relation needs at least {MIN_STEPS} (a line and one more step to test it)"
        )


def select_model(
    p: ArrayLike,
    y: ArrayLike,
    degrees: Iterable[int] = (1, 2, 3, 4, 5),
    include_exp: bool = True,
    criterion: str = "bic",
    cov_type: str = "hc1",
) -> tuple[Fit, pd.DataFrame]:
    """Fit every candidate and choose the one with the smallest information criterion.

    Args:
        p: pressures (kPa).
        y: ΔR samples (kΩ).
        degrees: polynomial degrees to try.
        include_exp: also try a·e^(b·p).
        criterion: ``"bic"`` (default, see the module docstring) or ``"aic"``.
        cov_type: coefficient covariance, see :func:`fit_poly`.
    Returns:
        (chosen fit, table with one row per candidate: model, degree, k, r2, rmse, aic, bic, chosen).
        Degrees the data cannot support (≤ k samples or < k distinct pressures) are left out; an
        exponential that does not converge is listed with NaN values and never chosen.
    Raises:
        ValueError: fewer than ``MIN_STEPS`` (3) distinct pressure steps, naming them.

    Dissertation: §4.3, §5.2.3 (the dissertation's model shown beside the choice by information criterion).
    """
    if criterion not in ("bic", "aic"):
        raise ValueError(f"select_model(criterion={criterion!r}): expected 'bic' or 'aic'")
    require_steps(p, "select_model")
    n_p, n_distinct = np.size(p), np.unique(np.asarray(p, dtype=float)).size
    degrees = [
        d for d in degrees if n_p > d + 1 and n_distinct >= d + 1
    ]  # a degree needs > d+1 samples at ≥ d+1 pressures
    if not degrees:
        raise ValueError(
            f"select_model: {n_p} samples at {n_distinct} distinct pressures are too few for any candidate "
            "polynomial (degree 1 needs more than 2 samples at ≥ 2 pressures)"
        )
    fits: list[Fit] = [fit_poly(p, y, d, cov_type) for d in degrees]
    rows = [
        dict(model="poly", degree=f.degree, k=f.k, r2=f.r2, rmse=f.rmse, aic=f.aic, bic=f.bic)
        for f in fits
    ]
    fit_rows = list(range(len(fits)))
    if include_exp:
        try:
            f = fit_exp(p, y, cov_type)
            fits.append(f)
            fit_rows.append(len(rows))
            rows.append(
                dict(model="exp", degree=None, k=2, r2=f.r2, rmse=f.rmse, aic=f.aic, bic=f.bic)
            )
        except RuntimeError:
            rows.append(
                dict(
                    model="exp",
                    degree=None,
                    k=2,
                    r2=math.nan,
                    rmse=math.nan,
                    aic=math.nan,
                    bic=math.nan,
                )
            )
    best = int(np.argmin([getattr(f, criterion) for f in fits]))
    table = pd.DataFrame(rows)
    table["degree"] = table["degree"].astype("Int64")
    table["chosen"] = False
    table.loc[fit_rows[best], "chosen"] = True
    return fits[best], table


def derivative_bounds(fit: Fit, p_min: float, p_max: float, n_grid: int = 2001) -> dict:
    """Smallest and largest dΔR/dp over [p_min, p_max] and where they occur.

    Evaluated on a fine grid plus the end points plus the critical points inside the range
    (for polynomials the real roots of d²ΔR/dp², where interior extrema of the derivative are).

    Args:
        fit: the relation.
        p_min, p_max: pressure range (kPa), p_min < p_max.
        n_grid: grid points.
    Returns:
        dict p_min, p_max, min, max (kΩ/kPa), p_at_min, p_at_max (kPa).
    Dissertation: §4.3 Eq. (4.8), §4.4 (after Eq. 4.15), §5.2.3 Eq. (5.3).
    """
    if not p_max > p_min:
        raise ValueError(f"derivative_bounds: expected p_min < p_max, got [{p_min}, {p_max}]")
    crit = fit.critical_points()
    p = np.concatenate([np.linspace(p_min, p_max, n_grid), crit[(crit > p_min) & (crit < p_max)]])
    g = fit.derivative(p)
    i, j = int(np.argmin(g)), int(np.argmax(g))
    return dict(
        p_min=float(p_min),
        p_max=float(p_max),
        min=float(g[i]),
        max=float(g[j]),
        p_at_min=float(p[i]),
        p_at_max=float(p[j]),
    )


def sensor_sign(fit: Fit) -> int:
    """+1 for a sensor whose ΔR rises with pressure over the fitted range, −1 for one that falls.

    Judged from ΔR(p_max) − ΔR(p_min) of the fit. A falling sensor is controlled with the
    error's sign reversed (ṗ = +K(ΔR − ΔR_ref)); the Lyapunov argument then needs dΔR/dp < 0.
    Dissertation: beyond the paper (§3.1 assumes ∂ΔR/∂p > 0).
    """
    lo, hi = fit.p_range
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(
            "sensor_sign: the fit has no pressure range (a published relation); pass the sign"
        )
    return 1 if float(fit(hi)) >= float(fit(lo)) else -1


def monotonic_range(
    fit: Fit, p_min: float, p_max: float, sign: int = 1
) -> tuple[float, float] | None:
    """The largest interval inside [p_min, p_max] on which sign·dΔR/dp > 0.

    The range is cut at the real roots of dΔR/dp; each piece has one sign, tested at its middle.
    Args:
        sign: +1 (default: a sensor rising with pressure) or −1 (falling, see :func:`sensor_sign`).
    Returns:
        (lo, hi) in kPa, or None when sign·dΔR/dp ≤ 0 on the whole range.
    Dissertation: §3.1 (the Lyapunov decrease (3.4) needs ∂ΔR/∂p > 0), §5.2.3 after Eq. (5.4).
    """
    if not p_max > p_min:
        raise ValueError(f"monotonic_range: expected p_min < p_max, got [{p_min}, {p_max}]")
    check_sign(sign, "monotonic_range")
    roots = fit.derivative_roots()
    cuts = np.concatenate([[p_min], roots[(roots > p_min) & (roots < p_max)], [p_max]])
    best: tuple[float, float] | None = None
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        if sign * fit.derivative(0.5 * (lo + hi)) > 0 and (
            best is None or hi - lo > best[1] - best[0]
        ):
            best = (float(lo), float(hi))
    return best


def is_flat(fit: Fit, level: float = 0.99) -> tuple[bool, float]:
    """Whether a fitted relation is flat within noise: the F-test of the fit against a constant.

    F = (R²/(k − 1)) / ((1 − R²)/(N − k)); flat when its p-value exceeds 1 − ``level`` (the
    pressure explains nothing the noise could not). A flat relation gets no gain bound.
    Returns:
        (flat, p-value).
    Dissertation: §4.3 (the free contact sensor's ΔR ≈ 0) — the test is beyond the paper.
    """
    if not (fit.n > fit.k >= 2 and math.isfinite(fit.r2)):
        raise ValueError(
            "is_flat: needs a fit to data with at least two coefficients and more samples than coefficients"
        )
    if fit.r2 >= 1.0:
        return False, 0.0
    f = (max(fit.r2, 0.0) / (fit.k - 1)) / ((1.0 - fit.r2) / (fit.n - fit.k))
    p_value = float(stats.f.sf(f, fit.k - 1, fit.n - fit.k))
    return p_value > 1.0 - level, p_value


def check_sign(sign: int, where: str) -> None:
    """The sensor sign of :func:`sensor_sign`: +1 or −1 (ValueError naming ``where`` otherwise)."""
    if sign not in (1, -1):
        raise ValueError(f"{where}(sign={sign!r}): expected +1 or -1")
