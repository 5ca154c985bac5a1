"""Relaxation oscillator of the Ch. 5 finger: sensor resistance ↔ oscillator frequency.

The sensor resistance R_s is the timing resistor of an op-amp relaxation oscillator (Schmitt
trigger with positive feedback divider R1/(R1+R2) and timing capacitor C, Fig. 5.3). Its period
is T_s = 2 R_s C ln((1+a)/(1−a)) with a = R1/(R1+R2), so

    f_s = 1/T_s = 1 / (2 R_s C ln((1+a)/(1−a)))                                    (5.1)

Eq. (5.1) as printed is the textbook period of this astable circuit (the capacitor charges
between ±a·V_sat towards ±V_sat: t = R C ln((1+a)/(1−a)) per half period); it has no printing
error. With R1 = 680 Ω, R2 = 9.9 kΩ, C = 10 nF: a = 0.064272, ln((1+a)/(1−a)) = 0.128722, and
f·R = 1/(2 C ln(...)) = 388.43 kΩ·kHz, i.e. 3.884 kHz at 100 kΩ. The conversion is a one-line
inverse proportionality written by hand (no library does it).

Dissertation: §5.2.2, Eq. (5.1).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

R1_OHM: float = 680.0  #: divider resistor R1 of Eq. (5.1), Ω
R2_OHM: float = 9900.0  #: divider resistor R2 of Eq. (5.1), Ω
C_FARAD: float = 10e-9  #: timing capacitor C of Eq. (5.1), F


def oscillator_constant_kohm_hz(
    r1_ohm: float = R1_OHM, r2_ohm: float = R2_OHM, c_farad: float = C_FARAD
) -> float:
    """The product f·R of Eq. (5.1) in kΩ·Hz (f = constant / R).

    Args:
        r1_ohm, r2_ohm: feedback divider resistors (Ω), a = R1/(R1+R2).
        c_farad: timing capacitor (F).
    Returns:
        1 / (2 C ln((1+a)/(1−a))) expressed in kΩ·Hz.
    Dissertation: §5.2.2, Eq. (5.1).
    """
    if not (r1_ohm > 0 and r2_ohm > 0 and c_farad > 0):
        raise ValueError(f"oscillator: R1={r1_ohm}, R2={r2_ohm}, C={c_farad} must all be > 0")
    a = r1_ohm / (r1_ohm + r2_ohm)
    return 1.0 / (2.0 * c_farad * math.log((1.0 + a) / (1.0 - a))) / 1e3


def frequency_hz_from_kohm(r_kohm: ArrayLike, **circuit: float) -> np.ndarray:
    """Oscillator frequency for a sensor resistance, Eq. (5.1).

    Args:
        r_kohm: sensor resistance R_s in kΩ (> 0).
        **circuit: optional ``r1_ohm``, ``r2_ohm``, ``c_farad`` overriding the Ch. 5 values.
    Returns:
        f_s in Hz (same shape as ``r_kohm``).
    Raises:
        ValueError: a resistance that is not > 0.
    Dissertation: §5.2.2, Eq. (5.1).
    """
    r = np.asarray(r_kohm, dtype=float)
    if not np.all(r > 0):
        raise ValueError("frequency_hz_from_kohm: resistances must be > 0 kΩ")
    return oscillator_constant_kohm_hz(**circuit) / r


def resistance_kohm_from_hz(f_hz: ArrayLike, **circuit: float) -> np.ndarray:
    """Sensor resistance for a measured oscillator frequency, Eq. (5.1) solved for R_s.

    Args:
        f_hz: oscillator frequency f_s in Hz (> 0).
        **circuit: optional ``r1_ohm``, ``r2_ohm``, ``c_farad`` overriding the Ch. 5 values.
    Returns:
        R_s in kΩ (same shape as ``f_hz``).
    Raises:
        ValueError: a frequency that is not > 0.
    Dissertation: §5.2.2, Eq. (5.1).
    """
    f = np.asarray(f_hz, dtype=float)
    if not np.all(f > 0):
        raise ValueError("resistance_kohm_from_hz: frequencies must be > 0 Hz")
    return oscillator_constant_kohm_hz(**circuit) / f
