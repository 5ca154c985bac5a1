"""ARX structure selection on validation data and delay estimation (MATLAB ``arxstruc``/``selstruc``/``delayest``).

The dissertation's 1 % rule (:func:`kinesthetic.ident.sysid.order_sweep`) looks only at the
estimation data and keeps m = n, nk = 1. On a record with a transport delay or a nonlinearity it
keeps adding parameters that fit the estimation record and fail on new data. Here every
structure (n, m, nk) of a grid is fitted by least squares on the estimation record and scored
by its free-run **simulation** on the validation record (MATLAB ``compare``) — the test a
controller design relies on; ``arxstruc`` scores the one-step prediction instead, which is also
tabulated. Without a validation record only :func:`estimate_delay` applies.

All fits use :func:`kinesthetic.ident.sysid.fit_arx` (numpy least squares) and simulations
:meth:`kinesthetic.ident.sysid.ArxModel.simulate` (scipy ``lfilter``); the grid search and the
parsimony rule are written here (no Python library does ``arxstruc``).

Dissertation: beyond the paper (§6.3, §7.4 choose n by the 1 % rule with m = n, nk = 1).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from kinesthetic.ident.residuals import _as_signal
from kinesthetic.ident.sysid import ArxModel, fit_arx, fit_percent

__all__ = ["StructureSelection", "estimate_delay", "select_structure", "simulation_fit"]


def simulation_fit(model: ArxModel, y: ArrayLike, u: ArrayLike, start: int) -> tuple[float, float]:
    """(free-run fit %, one-step fit %) of ``model`` on (y, u) over the samples k ≥ ``start``.

    The simulation starts from the measured outputs before ``start`` (``start`` ≥ the model's
    lag); fit % over k ≥ ``start`` (:func:`kinesthetic.ident.sysid.fit_percent`). An unstable or
    diverging simulation gives −inf; a constant validation output raises ValueError.
    """
    y = _as_signal(y, "y")
    u = _as_signal(u, "u")
    if start < model.max_lag:
        raise ValueError(f"simulation_fit(start={start}): below the model's lag {model.max_lag}")
    shift = (
        start - model.max_lag
    )  # simulate from sample `shift` so the initial conditions end at start − 1
    with np.errstate(over="ignore", invalid="ignore"):
        sim = model.simulate(u[shift:], y[shift:start])[model.max_lag :]
    one = model.predict(y, u)
    return fit_percent(y[start:], sim), fit_percent(y, one, skip=start)


def estimate_delay(
    y: ArrayLike,
    u: ArrayLike,
    max_delay: int,
    n: int = 2,
    m: int = 2,
    min_delay: int = 1,
    intercept: bool = False,
    drift: bool = False,
) -> tuple[int, pd.DataFrame]:
    """Input delay nk by the smallest one-step loss of ARX(n, m, nk), nk = min_delay…max_delay (MATLAB ``delayest``).

    Every fit uses the same equations (k ≥ max_delay + m − 1), so the losses compare;
    ``intercept``, ``drift``: offset terms estimated with θ (:func:`kinesthetic.ident.sysid.fit_arx`).
    Returns:
        (nk, table with columns nk, loss).
    """
    y = _as_signal(y, "y")
    u = _as_signal(u, "u")
    if not 1 <= min_delay <= max_delay:
        raise ValueError(
            f"estimate_delay: expected 1 <= min_delay <= max_delay, got {min_delay}, {max_delay}"
        )
    lag_max = max(n, max_delay + m - 1)
    rows = []
    for nk in range(min_delay, max_delay + 1):
        start = lag_max - max(n, nk + m - 1)
        try:
            mdl = fit_arx(y[start:], u[start:], n, m, nk, intercept=intercept, drift=drift)
            rows.append({"nk": nk, "loss": mdl.loss})
        except ValueError:
            rows.append({"nk": nk, "loss": np.nan})
    table = pd.DataFrame(rows)
    if table["loss"].isna().all():
        raise ValueError(
            f"estimate_delay: no ARX({n},{m},nk) could be fitted for nk = {min_delay}…{max_delay}"
        )
    return int(table.loc[table["loss"].idxmin(), "nk"]), table


@dataclass(frozen=True)
class StructureSelection:
    """Result of :func:`select_structure`.

    Attributes:
        table: one row per (n, m, nk): n_params, fit_sim (validation free-run fit %),
            fit_one_step (validation one-step fit %), loss_est (estimation loss SSE/N on the
            common equations), feasible.
        best: (n, m, nk) with the highest validation simulation fit.
        chosen: the structure used — the fewest parameters whose validation fits, free-run and
            one-step, are both within ``parsimony_pct`` points of the best ones and whose free-run
            error is within ``parsimony_rel`` of the best one's (the free-run fit of a noisy record
            barely tells a missing pole from noise; the one-step fit does);
            when no structure is close in both, the free-run fit alone decides.
        start: first validation sample scored (the largest lag of the grid).
        model: the chosen structure refitted by :func:`kinesthetic.ident.sysid.fit_arx` on all its
            estimation equations (with its covariance).
    """

    table: pd.DataFrame
    best: tuple[int, int, int]
    chosen: tuple[int, int, int]
    parsimony_pct: float
    start: int
    model: ArxModel = field(repr=False)

    def fit(self, structure: tuple[int, int, int]) -> float:
        """Validation simulation fit % of a structure in the grid."""
        n, m, nk = structure
        row = self.table[(self.table.n == n) & (self.table.m == m) & (self.table.nk == nk)]
        if row.empty:
            raise KeyError(f"ARX{structure} is not in the searched grid")
        return float(row["fit_sim"].iloc[0])

    def by_params(self) -> pd.DataFrame:
        """Best validation fit (and its structure) per number of parameters d = n + m (``selstruc``'s plot)."""
        ok = self.table[self.table.feasible]
        idx = ok.groupby("n_params")["fit_sim"].idxmax()
        return ok.loc[
            idx, ["n_params", "n", "m", "nk", "fit_sim", "fit_one_step", "loss_est"]
        ].reset_index(drop=True)


def select_structure(
    y_est: ArrayLike,
    u_est: ArrayLike,
    y_val: ArrayLike,
    u_val: ArrayLike,
    orders: Iterable[int],
    input_orders: Iterable[int],
    delays: Iterable[int],
    dt: float = 1.0,
    parsimony_pct: float = 0.5,
    intercept: bool = False,
    drift: bool = False,
    parsimony_rel: float = 0.1,
) -> StructureSelection:
    """Grid search of ARX(n, m, nk) scored by the validation free-run simulation (``arxstruc``/``selstruc``).

    As ``arxstruc`` does, every structure is fitted on the same estimation equations
    (k ≥ the largest lag of the grid): per delay nk one regressor matrix
    Φ = [−y(k−1) … −y(k−n_max), u(k−nk) … u(k−nk−m_max+1)] and its Gram matrix ΦᵀΦ, from which
    each (n, m) is a sub-block solve (column-scaled normal equations; a sub-block whose
    condition exceeds 1e20, i.e. singular values below 1e-10 of the largest, is infeasible).
    The offset terms (``intercept``, ``drift``: :func:`kinesthetic.ident.sysid.fit_arx`) are
    columns of every sub-block.

    Args:
        y_est, u_est: estimation record (conditioned: offsets removed, or estimated with
            ``intercept``).
        y_val, u_val: validation record (conditioned the same way).
        orders: n values (na); input_orders: m values (nb ≥ 1); delays: nk values (≥ 1, samples).
        dt: sample period (s).
        parsimony_pct: a structure with fewer parameters is preferred while its validation fits
            (free-run and one-step) are within this many points of the best (0: plain best fit).
        parsimony_rel: and while its free-run validation error, 100 − fit, is at most
            (1 + parsimony_rel) times the best one's: on a record with little noise every fit is
            within a point of 100 and the points alone would drop a true pole.
    Returns:
        :class:`StructureSelection`.
    Raises:
        ValueError: mismatched lengths, a grid too large for the records, or no structure that
            could be fitted and simulated.
    """
    y_est, u_est = _as_signal(y_est, "y_est"), _as_signal(u_est, "u_est")
    y_val, u_val = _as_signal(y_val, "y_val"), _as_signal(u_val, "u_val")
    if len(y_est) != len(u_est) or len(y_val) != len(u_val):
        raise ValueError("select_structure: y and u of a record differ in length")
    orders, input_orders, delays = (
        sorted(set(orders)),
        sorted(set(input_orders)),
        sorted(set(delays)),
    )
    if (
        not orders
        or min(orders) < 1
        or not input_orders
        or min(input_orders) < 1
        or not delays
        or min(delays) < 1
    ):
        raise ValueError("select_structure: orders, input_orders and delays need values >= 1")
    if parsimony_pct < 0:
        raise ValueError(f"select_structure(parsimony_pct={parsimony_pct!r}): expected >= 0")
    n_max, m_max = max(orders), max(input_orders)
    start = max(n_max, max(delays) + m_max - 1)
    if len(y_val) <= start + 10 or len(y_est) <= start + n_max + m_max + 10:
        raise ValueError(
            f"select_structure: the records ({len(y_est)} and {len(y_val)} samples) are too short "
            f"for lags up to {start}"
        )
    target = y_est[start:]
    N = len(target)
    terms = tuple(t for t, on in (("intercept", intercept), ("drift", drift)) if on)
    tau = (np.arange(len(y_est)) - 0.5 * (len(y_est) - 1)) * float(dt)
    extra = {"intercept": np.ones(N), "drift": tau[start:]}
    n_off = len(terms)
    rows = []
    for nk in delays:
        phi = np.column_stack(
            [-y_est[start - i : len(y_est) - i] for i in range(1, n_max + 1)]
            + [u_est[start - nk - j : len(u_est) - nk - j] for j in range(m_max)]
            + [extra[t] for t in terms]
        )
        scale = np.linalg.norm(phi, axis=0)
        scale[scale == 0] = 1.0
        gram = (phi.T @ phi) / np.outer(scale, scale)
        rhs = (phi.T @ target) / scale
        for n in orders:
            for m in input_orders:
                row = {
                    "n": n,
                    "m": m,
                    "nk": nk,
                    "n_params": n + m,
                    "fit_sim": -np.inf,
                    "fit_one_step": np.nan,
                    "loss_est": np.nan,
                    "feasible": False,
                }
                cols = (
                    list(range(n))
                    + [n_max + j for j in range(m)]
                    + [n_max + m_max + i for i in range(n_off)]
                )
                g = gram[np.ix_(cols, cols)]
                ev = np.linalg.eigvalsh(g)
                if N <= n + m + n_off or not ev[0] > 1e-20 * ev[-1]:
                    rows.append(row)
                    continue
                theta = np.linalg.solve(g, rhs[cols]) / scale[cols]
                resid = target - phi[:, cols] @ theta
                sse = float(resid @ resid)
                off = dict(zip(terms, theta[n + m :]))
                mdl = ArxModel(
                    A=np.concatenate([[1.0], theta[:n]]),
                    B=np.concatenate([np.zeros(nk - 1), theta[n : n + m]]),
                    dt=float(dt),
                    delay=nk,
                    m=m,
                    param_std=np.full(n + m, np.nan),
                    cov=np.full((n + m, n + m), np.nan),
                    sse=sse,
                    n_eq=N,
                    intercept=float(off.get("intercept", 0.0)),
                    drift_per_s=float(off.get("drift", 0.0)),
                    offset_terms=terms,
                )
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    fit_sim, fit_one = simulation_fit(mdl, y_val, u_val, start)
                row.update(
                    fit_sim=fit_sim,
                    fit_one_step=fit_one,
                    loss_est=sse / N,
                    feasible=bool(np.isfinite(fit_sim)),
                )
                rows.append(row)
    table = pd.DataFrame(rows)
    ok = table[table.feasible]
    if ok.empty:
        raise ValueError("select_structure: no structure of the grid could be fitted and simulated")
    b = ok.loc[ok["fit_sim"].idxmax()]
    close = ok[
        (ok["fit_sim"] >= b["fit_sim"] - parsimony_pct)
        & (100 - ok["fit_sim"] <= (1 + parsimony_rel) * (100 - b["fit_sim"]))
    ]
    both = close[close["fit_one_step"] >= ok["fit_one_step"].max() - parsimony_pct]
    c = (
        (both if not both.empty else close)
        .sort_values(["n_params", "fit_sim"], ascending=[True, False])
        .iloc[0]
    )
    chosen = (int(c.n), int(c.m), int(c.nk))
    return StructureSelection(
        table=table,
        best=(int(b.n), int(b.m), int(b.nk)),
        chosen=chosen,
        parsimony_pct=float(parsimony_pct),
        start=start,
        model=fit_arx(y_est, u_est, *chosen, dt, intercept=intercept, drift=drift),
    )
