"""Information criteria of exact fits: SSE = 0 (or rounding noise) must not crash nor decide the ranking.

The guard floors the SSE at ε·SST (ε = float64 machine epsilon): every fit whose residuals are
below double precision relative to the data spread is the same exact fit, and the parameter
penalty alone ranks the exact fits.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal as sig

from kinesthetic.ident import sysid
from kinesthetic.sensing.static import fit_exp, fit_poly, select_model

EPS = np.finfo(float).eps


def test_static_criteria_of_an_exact_zero_sse_are_finite_and_floored():
    p = np.repeat(np.arange(0, 31, 2.0), 2)
    y = 0.3 * p + 1.0 + np.tile([0.05, -0.05], p.size // 2)
    f = fit_poly(p, y, 1)
    exact = dataclasses.replace(
        f, sse=0.0
    )  # the exact-zero SSE another CPU gives on noiseless data
    sst = float(((y - y.mean()) ** 2).sum())
    floor_ln = math.log(EPS * sst / p.size)
    assert math.isfinite(exact.aic) and math.isfinite(exact.bic)
    assert exact.aic == pytest.approx(p.size * floor_ln + 2 * 2, rel=1e-12)
    assert exact.bic == pytest.approx(p.size * floor_ln + 2 * math.log(p.size), rel=1e-12)
    # rounding noise below the floor ranks like zero: 0 and 1e-300 give the same criteria
    assert dataclasses.replace(f, sse=1e-300).bic == pytest.approx(exact.bic, rel=1e-12)
    # a real residual is untouched: N ln(SSE/N) + k ln N
    assert f.bic == pytest.approx(
        p.size * math.log(f.sse / p.size) + 2 * math.log(p.size), rel=1e-12
    )


def test_static_constant_data_with_zero_sse_stay_finite():
    p = np.arange(0, 10, 1.0)
    f = fit_poly(p, np.full(p.size, 2.5), 1)
    assert math.isfinite(dataclasses.replace(f, sse=0.0).bic)


def test_noiseless_data_choose_the_fewest_parameters_on_every_machine():
    # degrees 1-3 all fit a noiseless line to rounding noise: the penalty, not the noise, decides
    p = np.repeat(np.arange(0, 61, 2.0), 3)
    f, table = select_model(p, 1.2 * p + 0.5, include_exp=False)
    assert f.degree == 1
    poly = table[table.model == "poly"].set_index("degree")
    assert np.isfinite(poly["bic"]).all()
    # below the floor the criteria differ by the penalty alone: k ln N per extra coefficient
    np.testing.assert_allclose(np.diff(poly["bic"].to_numpy()), math.log(p.size), rtol=1e-9)
    # the noiseless exponential of the failing CI run (SSE exactly 0 there)
    p = np.repeat(np.linspace(0, 165, 34), 5)
    y = 0.4619 * np.exp(0.03763 * p)
    for criterion in ("bic", "aic"):
        f, table = select_model(p, y, criterion=criterion)
        assert f.model == "exp" and np.isfinite(table[criterion]).all()
    assert math.isfinite(dataclasses.replace(fit_exp(p, y), sse=0.0).aic)


def test_arx_criteria_and_sweep_of_noiseless_data():
    A, B = np.real(np.poly([0.9, 0.6])), [0.5, 0.3]
    u = sysid.prbs(600, 1.0, 1.0, rng=np.random.default_rng(3))
    y = sig.lfilter(np.r_[0, B], A, u)  # noiseless ARX(2, 2): order 2 fits to rounding noise
    sweep = sysid.order_sweep(y, u, 2)  # (order 3 would be rank-deficient: fit_arx refuses it)
    assert sweep.selected_order == 2 and sweep.table["improvement"].iloc[1] > 0.99
    assert sweep.by_criterion == {"aic": 2, "fpe": 2, "mdl": 2}
    assert np.isfinite(sweep.table[["aic", "fpe", "mdl"]].to_numpy()).all()
    exact = dataclasses.replace(sweep.models[2], sse=0.0)
    crit = exact.criteria()
    assert all(math.isfinite(v) for v in crit.values())
    N, d = exact.n_eq, exact.n_params
    assert crit["aic"] == pytest.approx(N * math.log(EPS * exact.sst / N) + 2 * d, rel=1e-12)
