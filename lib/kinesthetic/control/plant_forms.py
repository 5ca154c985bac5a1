"""The plant G(z) and the controller Dc(z) as transfer functions, from each form they come in (§6.4.1, §7.5.1).

A G(z) is checked once (:func:`check_plant`: discrete, SISO, proper, finite) whatever it came
from: z-polynomials, the notebook parameter form, or ARX coefficients (:func:`arx_plant`, the one
ARX → G(z) conversion of :func:`kinesthetic.ident.sysid.arx_tf`). ``plant_sign`` is the sign of
its DC gain, which sets the sign of the controller gain (a reading that falls as the finger curls).

Dissertation: §6.3, §6.4.1, §7.4–7.5.1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np

from kinesthetic.ident import sysid


def check_plant(plant: ct.TransferFunction, name: str = "plant") -> ct.TransferFunction:
    """Check that ``plant`` is a SISO, proper, discrete-time transfer function with a numeric dt.

    Raises:
        ValueError: naming ``name`` and what was expected.
    """
    if not isinstance(plant, ct.TransferFunction):
        raise ValueError(f"{name}: expected a control.TransferFunction, got {type(plant).__name__}")
    if not plant.issiso():
        raise ValueError(f"{name}: expected a SISO transfer function")
    dt = plant.dt
    if dt is None or dt is True or dt is False or not (float(dt) > 0 and math.isfinite(float(dt))):
        raise ValueError(
            f"{name}: expected a discrete-time plant with a sample time dt > 0 (s), "
            f"got dt={dt!r} (continuous plants must be discretised first, e.g. ct.c2d)"
        )
    num, den = plant_polys(plant)
    if len(num) > len(den):
        raise ValueError(
            f"{name}: not proper (numerator degree {len(num) - 1} > denominator "
            f"degree {len(den) - 1}); a sampled plant must be proper"
        )
    return plant


def discrete_plant(
    num: Sequence[float], den: Sequence[float], dt: float, name: str = "plant"
) -> ct.TransferFunction:
    """G(z) = num(z)/den(z) (coefficients highest power first), checked by :func:`check_plant`."""
    num_a = np.atleast_1d(np.asarray(num, dtype=float))
    den_a = np.atleast_1d(np.asarray(den, dtype=float))
    if (
        num_a.ndim != 1
        or den_a.ndim != 1
        or not (np.isfinite(num_a).all() and np.isfinite(den_a).all())
    ):
        raise ValueError(f"{name}: num and den must be finite 1-D coefficient lists")
    if not np.any(den_a) or not np.any(num_a):
        raise ValueError(f"{name}: num and den must not be all zero")
    if not isinstance(dt, (int, float)) or isinstance(dt, bool) or not dt > 0:
        raise ValueError(
            f"{name}: dt={dt!r}: expected the sample time in s (> 0); "
            f"continuous plants must be discretised first"
        )
    num_a, den_a = np.trim_zeros(num_a, "f"), np.trim_zeros(den_a, "f")
    if len(num_a) > len(den_a):
        raise ValueError(
            f"{name}: not proper (numerator degree {len(num_a) - 1} > denominator "
            f"degree {len(den_a) - 1})"
        )
    return check_plant(ct.tf(num_a, den_a, float(dt)), name)


def plant_from_dict(d: Mapping, name: str = "plant") -> ct.TransferFunction:
    """G(z) from the notebook parameter form {"num": [...], "den": [...], "h_s": h} (highest power first)."""
    if not isinstance(d, Mapping) or set(d) != {"num", "den", "h_s"}:
        keys = sorted(d) if isinstance(d, Mapping) else type(d).__name__
        raise ValueError(
            f"{name}: expected a dict with exactly the keys num, den, h_s (got {keys})"
        )
    return discrete_plant(d["num"], d["den"], d["h_s"], name)


def arx_plant(
    A: Sequence[float], B: Sequence[float], dt: float, name: str = "plant"
) -> ct.TransferFunction:
    """G(z) = B(z⁻¹)/A(z⁻¹) of an ARX model (:func:`kinesthetic.ident.sysid.arx_tf`), checked.

    A = [1, a1 … an], B = [b1 … bm] for z⁻¹ … z⁻ᵐ; G is returned in positive powers of z.
    Dissertation: §3.3, Eq. (3.14); Eq. (7.10–7.11).
    """
    a = np.atleast_1d(np.asarray(A, dtype=float))
    b = np.atleast_1d(np.asarray(B, dtype=float))
    if a.ndim != 1 or b.ndim != 1 or not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError(f"{name}: A and B must be finite 1-D coefficient lists")
    if not a.size or abs(a[0] - 1.0) > 1e-12 or not np.any(b):
        raise ValueError(f"{name}: expected A = [1, a1, …] (leading 1) and a non-zero B = [b1, …]")
    if not isinstance(dt, (int, float)) or isinstance(dt, bool) or not dt > 0:
        raise ValueError(
            f"{name}: dt={dt!r}: expected the sample time in s (> 0); "
            f"continuous plants must be discretised first"
        )
    return check_plant(sysid.arx_tf(a, b, dt), name)


def arx_coefficients(
    plant: ct.TransferFunction, name: str = "plant"
) -> tuple[list[float], list[float]]:
    """The inverse of :func:`arx_plant`: (A = [1, a1 … an], B = [b1 … bn]) of a strictly proper G(z).

    Raises:
        ValueError: the plant is not strictly proper (an ARX model has no direct feed-through).

    Dissertation: §7.5.1 Eq. (7.14).
    """
    check_plant(plant, name)
    num, den = plant_polys(plant)
    if len(num) >= len(den):
        raise ValueError(
            f"{name}: biproper plant (numerator degree = denominator degree); an ARX "
            f"model needs at least one sample of delay"
        )
    a = (den / den[0]).tolist()
    b = np.concatenate([np.zeros(len(den) - 1 - len(num)), num / den[0]]).tolist()
    return a, b


def plant_polys(sys: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a SISO transfer function, leading zeros trimmed (highest power first)."""
    num = np.trim_zeros(np.asarray(sys.num[0][0], dtype=float), "f")
    den = np.trim_zeros(np.asarray(sys.den[0][0], dtype=float), "f")
    return (num if num.size else np.zeros(1)), den


def controller_tf(gain: float, zeros: Sequence[float], dt: float) -> ct.TransferFunction:
    """Dc(z) = gain · ∏(z − zc) / (z − 1)² (Eq. 6.15 with one zero, Eq. 7.13 with two).

    Dissertation: §6.4.1 Eq. (6.14), §7.5.1 Eq. (7.13).
    """
    return ct.tf(float(gain) * np.poly(np.asarray(zeros, dtype=float)), [1.0, -2.0, 1.0], dt)


# --------------------------------------------------------------------------------------
# closed-loop polynomials, batched roots and step figures (hand-written, numpy / scipy)
# --------------------------------------------------------------------------------------
def loop_polys(plant: ct.TransferFunction, zeros: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """N(z), D(z) of L0 = ∏(z − zc)/(z − 1)² · G, padded to the same length."""
    num, den = plant_polys(plant)
    n = np.polymul(num, np.poly(zeros))
    d = np.polymul(den, [1.0, -2.0, 1.0])
    return np.concatenate([np.zeros(len(d) - len(n)), n]), d


def plant_sign(plant: ct.TransferFunction) -> int:
    """The sign (+1/−1) of the plant's static gain G(1) (of the residue at z = 1 for a pole there).

    A curvature reading that falls as the finger curls gives −1 (the contact sign,
    :mod:`kinesthetic.io.contact_sign`). Raises ValueError for G(1) = 0 (no direction).
    Dissertation: beyond the paper (§6.4.1, §7.5.1 assume G(1) > 0).
    """
    num, den = plant_polys(plant)
    d1 = np.polyval(den, 1.0)
    g = np.polyval(num, 1.0) / (d1 if abs(d1) > 1e-12 else np.polyval(np.polyder(den), 1.0))
    if not (math.isfinite(g) and g != 0.0):
        raise ValueError(f"plant: static gain G(1) = {g!r} gives no sign to design for")
    return 1 if g > 0 else -1


_POS_REAL_TOL = 1e-9
