"""kinesthetic.ident.model_quality: the verdict and its reasons on models and inputs built here."""

from __future__ import annotations

import numpy as np
import scipy.signal as sig

from kinesthetic.ident.model_quality import assess, excitation
from kinesthetic.ident.residuals import cross_correlation_test, whiteness_test
from kinesthetic.ident.sysid import fit_arx

A = np.array([1.0, -1.3, 0.42])
B = np.array([0.5, 0.3])


def identified(u, rng, noise=0.02):
    y = sig.lfilter(np.r_[0.0, B], A, u) + sig.lfilter(
        [1.0], A, rng.normal(0, noise, len(u))
    )  # equation noise
    m = fit_arx(y, u, 2, 2)
    e = m.residuals(y, u)
    return m, whiteness_test(e), cross_correlation_test(e, u[m.max_lag :])


def test_good_model_is_ok_with_every_check_named():
    rng = np.random.default_rng(0)
    u = np.where(np.cumsum(rng.random(2000) < 0.3) % 2 == 0, 1.0, -1.0)
    m, w, c = identified(u, rng)
    v = assess(m, u, 97.0, w, c)
    assert (
        v.verdict == "ok" and len(v.reasons) == 6 and v.checks["excitation"]["value"]["levels"] == 2
    )
    assert v.to_dict()["verdict"] == "ok"


def test_single_step_input_is_unusable():
    rng = np.random.default_rng(1)
    u = np.r_[np.zeros(100), np.ones(900)]
    m, w, c = identified(u, rng)
    v = assess(m, u, 90.0, w, c)
    assert v.verdict == "unusable"
    assert v.reasons[0].startswith("input with 2 levels and 1 switches")
    assert excitation(u) == {"levels": 2, "switches": 1, "range": [0.0, 1.0]}


def test_weak_and_unusable_fits_and_instability():
    rng = np.random.default_rng(2)
    u = np.where(np.cumsum(rng.random(2000) < 0.3) % 2 == 0, 1.0, -1.0)
    m, w, c = identified(u, rng)
    assert assess(m, u, 55.0, w, c).verdict == "weak"
    assert assess(m, u, None, w, c).reasons == [
        "no validation record: the free-run fit on new data is not checked"
    ]
    assert assess(m, u, -20.0, w, c).verdict == "unusable"
    unstable = type(m)(
        A=np.array([1.0, -2.2, 1.3]),
        B=m.B,
        dt=1.0,
        delay=1,
        m=2,
        param_std=m.param_std,
        cov=m.cov,
        sse=m.sse,
        n_eq=m.n_eq,
    )
    v = assess(unstable, u, 80.0, w, c)
    assert v.verdict == "unusable" and "unstable model" in v.reasons[0]


def test_loose_parameters_and_coloured_residuals_make_a_model_weak():
    rng = np.random.default_rng(3)
    u = np.where(np.cumsum(rng.random(3000) < 0.3) % 2 == 0, 1.0, -1.0)
    y = sig.lfilter(np.r_[0.0, B], A, u) + sig.lfilter(
        [1.0], [1.0, -0.95], rng.normal(0, 0.2, 3000)
    )
    m = fit_arx(y, u, 1, 4)  # under-ordered, with lags that carry nothing
    e = m.residuals(y, u)
    v = assess(m, u, 85.0, whiteness_test(e), cross_correlation_test(e, u[m.max_lag :]))
    assert v.verdict == "weak" and any("not white" in r for r in v.reasons)
