"""detection: false-alarm rates with Clopper–Pearson intervals, the α-rate threshold, the look-up table."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.touch.detection import (
    false_alarm_rate,
    lookup_threshold,
    rate_threshold,
    threshold_table,
)

RUNS = [[0.0, 1.0, -5.0], [0.0, 0.0, 0.0], [6.0, 7.0, 0.0]]


def test_per_run_and_per_sample_counts():
    fa = false_alarm_rate(RUNS, 4.0)
    assert (fa.per_run.k, fa.per_run.n) == (2, 3) and fa.per_run.rate == pytest.approx(2 / 3)
    assert (fa.per_sample.k, fa.per_sample.n) == (3, 9)  # |−5| counts: the block compares |e|
    assert fa.per_run.low < 2 / 3 < fa.per_run.high


def test_clopper_pearson_interval_matches_the_closed_form_for_zero_events():
    fa = false_alarm_rate([np.zeros(10)] * 100, 1.0)
    assert fa.per_run.k == 0 and fa.per_run.low == 0.0
    assert fa.per_run.high == pytest.approx(1 - 0.025 ** (1 / 100), rel=1e-9)  # (α/2)^(1/n) rule
    assert fa.per_sample.high == pytest.approx(1 - 0.025 ** (1 / 1000), rel=1e-9)
    full = false_alarm_rate([np.ones(3) * 5] * 20, 1.0)
    assert full.per_run.rate == 1.0 and full.per_run.low == pytest.approx(
        0.025 ** (1 / 20), rel=1e-9
    )


def test_rate_threshold_is_an_order_statistic_of_the_run_maxima():
    runs = RUNS + [[3.0, -2.0]]  # maxima 5, 0, 7, 3
    assert rate_threshold(runs) == 7.0  # α = 0: the largest free error
    assert rate_threshold(runs, 0.25) == 5.0
    assert false_alarm_rate(runs, rate_threshold(runs, 0.25)).per_run.rate <= 0.25
    assert false_alarm_rate(runs, rate_threshold(runs, 0.5)).per_run.rate <= 0.5


def test_threshold_table_and_lookup():
    table = threshold_table(
        {"constant": [2.7, -1.0], "triangle": [-20.4, 3.0]}, margin=0.1, relative=True
    )
    assert table == pytest.approx({"constant": 2.97, "triangle": 22.44})
    assert lookup_threshold(table, "triangle") == pytest.approx(22.44)
    with pytest.raises(KeyError, match="sinusoid"):
        lookup_threshold(table, "sinusoid")
    with pytest.raises(ValueError, match="unknown reference kind 'square'"):
        threshold_table({"square": [1.0]}, margin=0.5)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: false_alarm_rate([], 1.0), "at least one free run"),
        (lambda: false_alarm_rate([[1.0], []], 1.0), "at least one free run"),
        (lambda: false_alarm_rate([[np.nan]], 1.0), "NaN"),
        (lambda: false_alarm_rate(RUNS, 0.0), "T > 0"),
        (lambda: false_alarm_rate(RUNS, 1.0, confidence=1.0), "confidence"),
        (lambda: rate_threshold(RUNS, 1.0), "alpha"),
        (lambda: rate_threshold(RUNS, -0.1), "alpha"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()
