"""kinesthetic.ident.reduction: pole–zero pairing and DC-gain-preserving removal (§3.3.1, §6.3)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from kinesthetic.ident import reduction
from kinesthetic.ledger import paper


def test_exact_cancellation_returns_the_lower_order_model_and_keeps_g1():
    # G = 2 (z − 0.6)(z + 0.8) / ((z − 0.6)(z − 0.9)(z − 0.2)): the pair at 0.6 cancels exactly
    G = ct.zpk([0.6, -0.8], [0.6, 0.9, 0.2], 2.0, dt=0.1)
    pairs = reduction.pair_poles_zeros(G)
    assert pairs[0].distance == pytest.approx(0.0, abs=1e-9)
    Gr = reduction.remove_pairs(G, [pairs[0]])
    expected = ct.zpk([-0.8], [0.9, 0.2], 2.0, dt=0.1)  # cancelling changes nothing, gain stays 2
    np.testing.assert_allclose(np.ravel(Gr.num[0][0]), np.ravel(expected.num[0][0]), atol=1e-9)
    np.testing.assert_allclose(np.ravel(Gr.den[0][0]), np.ravel(expected.den[0][0]), atol=1e-9)
    # G(1) = 2·1.8/(0.1·0.8) = 45
    assert ct.dcgain(Gr) == pytest.approx(45.0, rel=1e-9)
    best = reduction.reduce_model(G)
    assert best.order == 2 and best.max_mag_err_db < 1e-6 and best.max_phase_err_deg < 1e-6


def test_removal_keeps_the_dc_gain_not_the_high_frequency_gain():
    # remove the pair (pole 0.5, zero 0.3) from 1·(z − 0.3)/((z − 0.5)(z − 0.8)):
    # G(1) = 0.7/(0.5·0.2) = 7, so G' = 7·0.2/(z − 0.8) = 1.4/(z − 0.8)
    G = ct.zpk([0.3], [0.5, 0.8], 1.0, dt=1.0)
    Gr = reduction.remove_pairs(G, reduction.pair_poles_zeros(G))
    np.testing.assert_allclose(np.ravel(Gr.num[0][0]), [1.4], atol=1e-12)
    np.testing.assert_allclose(np.ravel(Gr.den[0][0]), [1.0, -0.8], atol=1e-12)


def test_conjugate_pairs_are_paired_together_and_real_with_real():
    G = ct.zpk([0.1 + 0.5j, 0.1 - 0.5j, 0.95], [0.0 + 0.55j, 0.0 - 0.55j, 0.99, 0.3], 1.0, dt=0.05)
    pairs = reduction.pair_poles_zeros(G)
    assert len(pairs) == 2
    assert {len(p.poles) for p in pairs} == {1, 2}
    real = next(p for p in pairs if len(p.poles) == 1)
    assert real.poles[0].real == pytest.approx(0.99) and real.zeros[0].real == pytest.approx(0.95)


def test_published_ch6_model_reduces_to_eq_6_13():
    A, B = paper.value("ch6.A"), paper.value("ch6.B")
    G = ct.tf(B, A, paper.value("ch6.h_s"))
    assert ct.dcgain(G) == pytest.approx(sum(B) / sum(A)) and sum(B) / sum(A) == pytest.approx(
        28.0, abs=0.05
    )
    reductions = reduction.sequential_removals(G)
    assert len(reductions) == 7  # 3 pairs (one real, two conjugate) → 2³ − 1 combinations
    near_one = [r for r in reductions if any(abs(p.poles[0] - 1) < 0.01 for p in r.removed)]
    assert len(near_one) == 4 and not any(r.good for r in near_one)  # §6.3: a poor approximation
    best = reduction.reduce_model(G)
    assert best.order == 2
    poles = np.sort(np.real(ct.poles(best.tf)))
    np.testing.assert_allclose(poles, [0.2634, 0.9994], atol=5e-4)  # 3 decimals
    np.testing.assert_allclose(np.real(ct.zeros(best.tf)), [0.9937], atol=5e-4)
    num, den = np.ravel(best.tf.num[0][0]), np.ravel(best.tf.den[0][0])
    assert num[0] / den[0] == pytest.approx(paper.value("ch6.reduced_gain"), rel=0.03)
    np.testing.assert_allclose(den / den[0], paper.value("ch6.reduced_den"), atol=5e-4)
    assert ct.dcgain(best.tf) == pytest.approx(ct.dcgain(G), rel=1e-9)


def test_bad_input():
    with pytest.raises(ValueError, match="pole at z = 1"):
        reduction.remove_pairs(ct.zpk([0.5], [1.0, 0.4], 1.0, dt=0.1), [])
    with pytest.raises(ValueError, match="discrete-time"):
        reduction.sequential_removals(ct.tf([1], [1, 1]))
    with pytest.raises(ValueError, match="no pole–zero removal"):
        reduction.reduce_model(ct.zpk([-0.9], [0.9, 0.5], 1.0, dt=0.1))


@pytest.mark.parametrize(
    "num, den",
    [
        ([1.9502, -1.9379], [1.0, -1.263, 0.2632]),  # (6.13) as printed: a pole near 1
        ([0.5, 0.2, 0.1], [1.0, -0.4, 0.1]),  # biproper
        ([0.3], [1.0, -1.2, 0.5, -0.1]),  # strictly proper by two samples (a delay)
    ],
)
def test_step_response_equals_python_controls(num, den):
    G = ct.tf(num, den, 0.05)
    t = np.arange(0.0, 20.0, 0.05)
    expected = ct.step_response(G, t).outputs
    got = reduction.step_response(G, len(t))
    assert got.shape == expected.shape
    assert np.abs(got - expected).max() <= 1e-9 * max(1.0, np.abs(expected).max())
