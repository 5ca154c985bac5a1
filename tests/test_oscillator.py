"""Eq. (5.1) relaxation oscillator: values checked against arithmetic done by hand."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io.oscillator import (
    frequency_hz_from_kohm,
    oscillator_constant_kohm_hz,
    resistance_kohm_from_hz,
)

# Hand computation (R1 = 680 Ω, R2 = 9.9 kΩ, C = 10 nF):
#   a = 680 / 10580 = 0.0642722
#   (1 + a)/(1 − a) = (2·R1 + R2)/R2 = 11260 / 9900 = 1.1373737
#   ln(1.1373737) = ln(1.1) + ln(1.1373737/1.1) = 0.0953102 + ln(1.0339761) = 0.0953102 + 0.0334117
#                 = 0.1287219
#   f·R = 1 / (2 · 10e-9 F · 0.1287219) = 1 / 2.574438e-9 s/Ω = 3.884344e8 Ω·Hz = 388434 kΩ·Hz
#   R = 100 kΩ  → f = 388434 / 100 = 3884.34 Hz
#   R = 250 kΩ  → f = 388434 / 250 = 1553.74 Hz
#   f = 2000 Hz → R = 388434 / 2000 = 194.217 kΩ
FR_HAND = 388434.0


def test_constant_by_hand():
    assert oscillator_constant_kohm_hz() == pytest.approx(FR_HAND, rel=2e-6)


def test_frequency_by_hand():
    f = frequency_hz_from_kohm([100.0, 250.0])
    np.testing.assert_allclose(f, [3884.34, 1553.74], rtol=2e-6)


def test_resistance_by_hand_and_round_trip():
    assert float(resistance_kohm_from_hz(2000.0)) == pytest.approx(194.217, rel=2e-6)
    r = np.array([12.5, 180.0, 345.6])
    np.testing.assert_allclose(resistance_kohm_from_hz(frequency_hz_from_kohm(r)), r, rtol=1e-12)


def test_other_circuit():
    # R1 = R2 → a = 1/2, (1+a)/(1−a) = 3, f·R = 1/(2·1e-6·ln 3) = 455.12 Ω·kHz → 0.45512 kΩ·kHz... in kΩ·Hz:
    # 1/(2e-6 · 1.0986123) = 455119 Ω·Hz = 455.119 kΩ·Hz
    assert oscillator_constant_kohm_hz(r1_ohm=1000, r2_ohm=1000, c_farad=1e-6) == pytest.approx(
        455.119, rel=1e-5
    )


@pytest.mark.parametrize("bad", [0.0, -5.0])
def test_bad_values(bad):
    with pytest.raises(ValueError, match="> 0"):
        frequency_hz_from_kohm([10.0, bad])
    with pytest.raises(ValueError, match="> 0"):
        resistance_kohm_from_hz([bad])
    with pytest.raises(ValueError, match="must all be > 0"):
        oscillator_constant_kohm_hz(c_farad=bad)
