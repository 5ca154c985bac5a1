"""References and the touch switching rules (5.10)/(5.11)."""

from __future__ import annotations

import math

import pytest

from kinesthetic.io import REFERENCE_KINDS
from kinesthetic.touch.references import (
    REFERENCE_CLASSES,
    Constant,
    LeadIn,
    Ramp,
    RampHold,
    Sinusoid,
    TouchSwitched,
    Triangle,
    make_reference,
)


def test_shapes_by_hand():
    tri = Triangle(1.0, 11.0, 4.0)
    assert [tri.value(t) for t in (0, 1, 2, 3, 4, 5)] == pytest.approx([1, 6, 11, 6, 1, 6])
    sin = Sinusoid(1.0, 11.0, 4.0)
    assert [sin.value(t) for t in (0, 1, 2, 3)] == pytest.approx([1, 6, 11, 6])
    assert RampHold(10.0, 2.0).value(1.0) == pytest.approx(5.0)
    assert RampHold(10.0, 2.0).value(7.0) == pytest.approx(10.0)
    assert Ramp(3.0, 1.0).value(2.0) == pytest.approx(7.0)
    assert Constant(4.0).value(100.0) == 4.0
    assert make_reference("triangle", low=0, high=2, period_s=2).value(0.5) == pytest.approx(1.0)
    assert set(REFERENCE_CLASSES) == {"constant", "ramp", "ramp_hold", "triangle", "sinusoid"}


def test_references_implement_exactly_the_kinds_of_the_data_contract():
    # kinesthetic.io owns the vocabulary (a log's reference_kind); the references implement it
    assert sorted(REFERENCE_CLASSES) == sorted(REFERENCE_KINDS)
    assert all(cls.kind == kind for kind, cls in REFERENCE_CLASSES.items())


def test_firm_rule_eq_5_11_holds_the_reference_at_k_T():
    h = 0.2
    ref = TouchSwitched(Sinusoid(0.0, 100.0, 4.0), "firm", dt=h)
    ref.on_touch(t=8 * h, y=40.0)
    r_T = 50 * (1 - math.cos(2 * math.pi * 1.6 / 4.0))
    assert ref.value(8 * h) == pytest.approx(r_T)
    assert [ref.value(k * h) for k in range(9, 40)] == pytest.approx([r_T] * 31)
    assert ref.mode == "firm"


def test_light_rule_eq_5_10_is_the_recursion():
    h, lam = 0.2, 2.0
    a = math.exp(-lam * h)
    base = Sinusoid(0.0, 100.0, 4.0)
    ref = TouchSwitched(base, "light", dt=h, lam=lam)
    assert ref.mode == "track"
    k_T, y_T = 8, 40.0
    ref.on_touch(t=k_T * h, y=y_T)
    r = base.value(k_T * h)
    for k in range(k_T + 1, k_T + 30):
        r = a * r + (1 - a) * y_T  # Eq. (5.10) in ΔR units
        assert ref.value(k * h) == pytest.approx(r, rel=1e-12)
    assert ref.value(200 * h) == pytest.approx(y_T, abs=1e-9)
    ref.reset()
    assert ref.mode == "track" and ref.value(3.0) == pytest.approx(base.value(3.0))


def test_firm_holds_higher_than_light_when_error_is_positive():
    firm = TouchSwitched(Sinusoid(0, 100, 4), "firm", dt=0.2)
    light = TouchSwitched(Sinusoid(0, 100, 4), "light", dt=0.2, lam=1.0)
    for r in (firm, light):
        r.on_touch(1.6, 40.0)  # error r_T − y_T > 0 at detection
    assert firm.value(10.0) > light.value(10.0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: make_reference("sawtooth", period_s=1), "unknown reference kind 'sawtooth'"),
        (lambda: make_reference("triangle", low=0, high=1, period_s=-4), "period_s"),
        (lambda: Sinusoid(0, 1, 0.0), "period_s"),
        (lambda: make_reference("triangle", low=0, high=1, periode_s=4), "bad parameters"),
        (lambda: RampHold(1.0, 0.0), "rise_s"),
        (lambda: Constant(float("nan")), "finite"),
        (lambda: TouchSwitched(Constant(1), "medium", dt=0.2), "rule"),
        (lambda: TouchSwitched(Constant(1), "light", dt=0.2, lam=-1), "λ"),
    ],
)
def test_bad_references(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_lead_in():
    ref = LeadIn(
        Triangle(20.0, 29.0, 2.0), 7.0, 4.0
    )  # cosine from 7 to the triangle's 20, then the triangle
    assert (
        ref.value(0.0) == 7.0 and ref.value(2.0) == pytest.approx(13.5) and ref.value(4.0) == 20.0
    )
    assert ref.value(5.0) == pytest.approx(29.0) and ref.kind == "triangle"
    with pytest.raises(ValueError, match="lead_s"):
        LeadIn(Triangle(20.0, 29.0, 2.0), 7.0, 0.0)
