"""The threshold block and the threshold selection rule."""

from __future__ import annotations

import pytest

from kinesthetic.touch.detection import EdgeDetector, ThresholdDetector, select_threshold


def test_block_sets_holds_and_resets():
    d = ThresholdDetector(33.0)
    out = [d.update(e) for e in (5.0, -20.0, 33.0, -33.5, 1.0, 0.0)]
    assert out == [False, False, False, True, True, True]  # |e| > T strictly, then latched
    assert d.k_set == 3
    d.reset()
    assert d.touch is False and d.k_set is None
    assert d.update(1.0) is False


def test_signed_and_unlatched_variants():
    d = ThresholdDetector(5.0, absolute=False)  # Eq. (4.10): ref − y > T
    assert [d.update(e) for e in (-9.0, 4.0, 6.0)] == [False, False, True]
    u = ThresholdDetector(1.0, latch=False)
    assert [u.update(e) for e in (0.5, 2.0, 0.2, -3.0)] == [False, True, False, True]


def test_select_threshold_slightly_above_the_largest_free_error():
    errors = [1.0, -4.2, 3.9, 0.0]
    assert select_threshold(errors, margin=0.8) == pytest.approx(5.0)
    assert select_threshold(errors, margin=0.1, relative=True) == pytest.approx(4.62)


@pytest.mark.parametrize("T", [0.0, -1.0, float("nan")])
def test_threshold_must_be_positive(T):
    with pytest.raises(ValueError, match="threshold"):
        ThresholdDetector(T)


def test_select_threshold_bad_input():
    with pytest.raises(ValueError, match="empty"):
        select_threshold([], 1.0)
    with pytest.raises(ValueError, match="margin"):
        select_threshold([1.0], -0.1)
    with pytest.raises(ValueError, match="NaN"):
        select_threshold([1.0, float("nan")], 0.1)


def test_edge_detector_debounce():
    det = EdgeDetector(1.0)
    out = [det.update(e) for e in [0, 2, 2, 2, 0, 2, 2, 2, 2, 2, 0, 0, 0, 2, 0, 0, 0, 0]]
    #       set after 4 consecutive |e| > T (index 8); 3 below, 1 above, then 4 below: reset at 17
    assert out == [False] * 8 + [True] * 9 + [False]
    assert det.events == [(8, True), (17, False)]
    with pytest.raises(ValueError, match="threshold"):
        EdgeDetector(0.0)
