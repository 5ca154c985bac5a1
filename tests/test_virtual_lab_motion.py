"""virtual_lab.motion: the trapezoidal move, sweeps, out-and-back moves and the tapping path."""

from __future__ import annotations

import pytest

from kinesthetic.sim.virtual_lab import motion
from kinesthetic.touch.detection import EdgeDetector


def test_trapezoid_by_hand():
    # 0.15 m at 0.02 m/s with 0.05 m/s²: 0.4 s ramps, cruise 7.1 s, total 7.9 s (the Ch. 6 lift)
    def x(t):
        return motion.trapezoid(t, 1.0, 0.15, 0.02, 0.05)

    assert x(1.0) == (0.0, 0.0) and x(-5.0) == (0.0, 0.0)
    assert x(1.2) == pytest.approx((0.5 * 0.05 * 0.2**2, 0.05), abs=1e-12)
    assert x(5.0)[0] - x(4.0)[0] == pytest.approx(0.02, abs=1e-12) and x(5.0)[1] == 0.0
    assert x(8.8)[1] == -0.05 and x(8.9) == (0.15, 0.0) and x(100.0) == (0.15, 0.0)


def test_trapezoid_triangular_and_negative():
    # 0.01 m with v = 1 m/s, a = 1 m/s²: never cruises; peak speed sqrt(0.01) = 0.1 m/s at 0.1 s
    assert motion.trapezoid(0.1, 0.0, 0.01, 1.0, 1.0)[0] == pytest.approx(0.005, abs=1e-12)
    assert motion.trapezoid(0.2, 0.0, 0.01, 1.0, 1.0)[0] == pytest.approx(0.01, abs=1e-12)
    assert motion.trapezoid(0.05, 0.0, -0.01, 1.0, 1.0) == pytest.approx(
        (-0.00125, -1.0), abs=1e-12
    )
    with pytest.raises(ValueError, match="positive speed"):
        motion.trapezoid(0.0, 0.0, 1.0, 0.0, 1.0)


def test_out_and_back_returns_and_sweep_moves_one_axis():
    # 0.02 m at 0.01 m/s, 0.02 m/s²: the move takes 0.02/0.01 + 0.01/0.02 = 2.5 s
    assert motion.out_and_back(3.5, 1.0, 3.5, 0.02, 0.01, 0.02)[0] == pytest.approx(0.02, abs=1e-12)
    assert motion.out_and_back(6.0, 1.0, 3.5, 0.02, 0.01, 0.02) == pytest.approx(
        (0.0, 0.0), abs=1e-12
    )
    path = motion.sweep({"x": 0.1, "y": -0.2, "z": 0.07}, "x", 2.0, 0.5, 0.01, 0.02)
    assert path(0.0) == {"x": 0.1, "y": -0.2, "z": 0.07}
    assert path(100.0)["x"] == pytest.approx(0.6, abs=1e-12) and path(100.0)["y"] == -0.2
    with pytest.raises(ValueError, match="axis"):
        motion.sweep({"x": 0.0}, "roll", 0.0, 1.0, 1.0, 1.0)


def test_tap_path_approaches_then_moves_sideways_once_the_edge_block_sets():
    det = EdgeDetector(1.0)
    path = motion.TapPath(det, {"x": 0.0, "y": 0.1, "z": 0.05}, lead_s=1.0)
    assert path(6.0)["y"] == pytest.approx(0.1 - 0.002 * 5.0, abs=1e-12)
    for _ in range(10):  # errors beyond T set the debounced edge block
        det.update(5.0)
    assert det.ever_set
    stop = path(7.0)
    later = path(9.0)
    assert later["y"] == stop["y"] and later["x"] == pytest.approx(0.003 * 2.0, abs=1e-12)
