"""kinesthetic.ident.structure: the delay and the structure chosen on validation data, on a system built here."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from kinesthetic.ident.structure import estimate_delay, select_structure, simulation_fit
from kinesthetic.ident.sysid import fit_arx

A = np.array([1.0, -1.3, 0.42])  # poles 0.7 and 0.6
B = np.array([0.5, 0.3])  # b1, b2 after a delay of 6 samples: y(k) depends on u(k−6), u(k−7)
NK = 6


def record(n, rng, noise=0.02):
    u = np.where(np.cumsum(rng.random(n) < 0.3) % 2 == 0, 1.0, -1.0)
    b = np.concatenate([np.zeros(NK), B])
    return u, sig.lfilter(b, A, u) + rng.normal(0, noise, n)


def test_delay_estimate_finds_the_transport_delay():
    u, y = record(1500, np.random.default_rng(1))
    nk, table = estimate_delay(y, u, max_delay=12)
    assert nk == NK and list(table.nk) == list(range(1, 13))
    assert (
        table.loss.min() < 0.1 * table.loss.iloc[0]
    )  # nk = 1 leaves most of the output unexplained


def test_validation_grid_recovers_the_structure_and_the_fit_agrees_with_the_refit():
    rng = np.random.default_rng(2)
    u, y = record(1500, rng)
    uv, yv = record(600, rng)
    sel = select_structure(
        y, u, yv, uv, range(1, 4), range(1, 4), range(1, 10), dt=0.05, parsimony_pct=0.5
    )
    assert sel.chosen == (2, 2, NK)
    assert len(sel.table) == 3 * 3 * 9 and sel.table.feasible.all()
    assert sel.fit(sel.best) - sel.fit(sel.chosen) <= 0.5
    assert sel.fit((2, 2, 1)) < 50  # no delay: poor on new data
    theta = np.r_[sel.model.A[1:], sel.model.B[NK - 1 :]]
    assert np.all(np.abs(theta - np.r_[A[1:], B]) < 4 * sel.model.param_std)
    fit_sim, fit_one = simulation_fit(sel.model, yv, uv, sel.start)
    assert fit_sim == pytest.approx(sel.fit(sel.chosen), abs=0.2) and fit_one > 95
    bp = sel.by_params()
    assert list(bp.n_params) == [2, 3, 4, 5, 6] and bp.fit_sim.iloc[2] == pytest.approx(
        sel.fit(sel.chosen)
    )
    with pytest.raises(KeyError, match="not in the searched grid"):
        sel.fit((9, 9, 9))


def test_unstable_fits_are_not_selectable_and_bad_grids_are_refused():
    rng = np.random.default_rng(3)
    u, y = record(400, rng)
    with pytest.raises(ValueError, match="too short"):
        select_structure(y, u, y[:30], u[:30], [1, 2], [1, 2], range(1, 40))
    with pytest.raises(ValueError, match=">= 1"):
        select_structure(y, u, y, u, [0, 1], [1], [1])
    mdl = fit_arx(y, u, 2, 2, NK)
    bad = type(mdl)(
        A=np.array([1.0, -2.2, 1.3]),
        B=mdl.B,
        dt=1.0,
        delay=NK,
        m=2,
        param_std=mdl.param_std,
        cov=mdl.cov,
        sse=mdl.sse,
        n_eq=mdl.n_eq,
    )  # poles outside the unit circle
    assert simulation_fit(bad, y, u, 20)[0] < -100 or not np.isfinite(
        simulation_fit(bad, y, u, 20)[0]
    )
