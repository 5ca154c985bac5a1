"""residual_detectors: the loop's error transfer function, the predicted error, CUSUM, delays."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.touch.residual_detectors import (
    cusum,
    detection_delays,
    detector_statistics,
    error_transfer_function,
    first_alarm,
    predicted_error,
)


def test_predicted_error_of_a_proportional_loop_on_a_delay():
    # D = K, G = 1/z: S = z/(z + K), e(k) = r(k) − K e(k−1) (by hand): an impulse gives (−K)^k,
    # a step (1 − (−K)^(k+1))/(1 + K)
    K = 0.5
    S = error_transfer_function(ct.tf([K], [1], 1.0), ct.tf([1], [1, 0], 1.0))
    assert predicted_error(S, np.eye(1, 6)[0]) == pytest.approx(
        [(-K) ** k for k in range(6)], abs=1e-12
    )
    assert predicted_error(S, np.ones(6)) == pytest.approx(
        [(1 - (-K) ** (k + 1)) / (1 + K) for k in range(6)]
    )


def test_ch7_loop_poles_with_the_kc_h_reading():
    h = 0.15
    G = ct.tf([26.85, -0.2633], [1, -0.4305, 0.04118], h)
    D = DiscreteController.double_integrator(
        0.25, [0.35, 0.85], h, gain_scale=h
    ).transfer_function()
    S = error_transfer_function(D, G)
    poles = sorted(S.poles(), key=lambda p: (p.real, p.imag))
    expected = sorted(
        [0.819, 0.419, 0.093 + 0.321j, 0.093 - 0.321j], key=lambda p: (p.real, p.imag)
    )
    assert np.allclose(poles, expected, atol=5e-3)  # SPEC §5/05
    t = h * np.arange(200)
    assert (
        abs(predicted_error(S, 2.0 * t)[-1]) < 1e-6
    )  # type 2: zero steady-state ramp error (7.12)


def test_unstable_loop_and_mixed_sample_times_are_refused():
    with pytest.raises(ValueError, match="unstable"):
        error_transfer_function(ct.tf([2.0], [1], 1.0), ct.tf([1], [1, 0], 1.0))
    with pytest.raises(ValueError, match="sample time"):
        error_transfer_function(ct.tf([1.0], [1], 0.1), ct.tf([1], [1, 0], 0.2))
    with pytest.raises(ValueError, match="reference"):
        predicted_error(ct.tf([1], [1], 1.0), [1.0, np.nan])


def test_cusum_by_hand():
    g = cusum([1.0, 1.0, 1.0, -3.0, 0.0], sigma=1.0, drift=0.5)
    assert g == pytest.approx([0.5, 1.0, 1.5, 2.5, 2.0])  # g⁺ 0.5,1,1.5,0,0; g⁻ 0,0,0,2.5,2.0
    assert cusum([2.0, 2.0], sigma=2.0, drift=0.0) == pytest.approx([1.0, 2.0])
    with pytest.raises(ValueError, match="sigma"):
        cusum([1.0], sigma=0.0)
    with pytest.raises(ValueError, match="drift"):
        cusum([1.0], sigma=1.0, drift=-1.0)


def test_first_alarm_and_delays():
    assert first_alarm([0, 5, 0, 6], 4.0) == 1 and first_alarm([0, 5, 0, 6], 4.0, start=2) == 3
    assert first_alarm([0, 1], 4.0) is None
    out = detection_delays(
        [[0, 0, 1, 9], [0, 0, 0, 0], [9, 0, 0, 0], [0, 9, 0, 0]], [1, 1, 2, 1], 4.0, start=1
    )
    assert (
        out["delays"].tolist() == [2, 0] and out["missed"] == 2 and out["early"] == 0
    )  # run 3: alarm at 0 unwatched
    assert detection_delays([[0, 9, 0]], [2], 4.0)["early"] == 1
    with pytest.raises(ValueError, match="contact start"):
        detection_delays([[0.0]], [], 1.0)


def test_detector_statistics():
    st = detector_statistics([[1.0, -3.0]], [[0.5, -1.0]], sigma=0.5, drift=0.0)
    assert st["fixed"][0].tolist() == [1.0, 3.0] and st["model"][0].tolist() == [0.5, 1.0]
    assert st["cusum"][0] == pytest.approx([1.0, 2.0])  # g⁺ 1, 0; g⁻ 0, 2
    with pytest.raises(ValueError, match="one residual"):
        detector_statistics([[1.0]], [], 1.0)


def test_plant_from_entry_builds_g_and_names_the_bad_key():
    from kinesthetic.touch import residual_detectors as rd

    G = rd.plant_from_entry({"num": [26.85, -0.2633], "den": [1, -0.4305, 0.04118], "h_s": 0.15})
    assert float(G.dt) == 0.15 and float(ct.dcgain(G)) == pytest.approx(26.5867 / 0.61068, rel=1e-4)
    with pytest.raises(ValueError, match=r"setup.json: extra.plant: missing 'h_s'"):
        rd.plant_from_entry({"num": [1.0], "den": [1.0, -0.5]}, "setup.json: extra.plant")
    with pytest.raises(ValueError, match=r"extra.plant.den: expected a non-empty list"):
        rd.plant_from_entry({"num": [1.0], "den": ["a"], "h_s": 0.1}, "extra.plant")
    with pytest.raises(ValueError, match="must be proper"):
        rd.plant_from_entry({"num": [1.0, 2.0, 3.0], "den": [1.0, -0.5], "h_s": 0.1})
    with pytest.raises(ValueError, match="h_s: expected a sample time"):
        rd.plant_from_entry({"num": [1.0], "den": [1.0, -0.5], "h_s": 0})
