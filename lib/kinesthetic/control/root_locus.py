"""The root locus of Dc·G as arrays: closed-loop poles over a gain grid, the stable gain intervals,
and the gains where the locus crosses a damping ratio (§6.4.1, §7.5.1).

python-control draws root loci; the batched poles over a zero grid × gain grid that the search
of :mod:`kinesthetic.control.tuning` needs are computed here with numpy (``np.roots`` per gain, a
companion-matrix eigenvalue batch), which no pinned library provides.

Dissertation: §6.4.1 (Eq. 6.14–6.15), §7.5.1 (Eq. 7.12–7.14).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np

from kinesthetic.control.design_spec import char_roots, worst_zeta
from kinesthetic.control.plant_forms import check_plant, loop_polys, plant_polys

_SURELY_UNSTABLE = (
    1e-6  # Schur–Cohn reflection coefficient margin beyond which a polynomial is unstable
)


# --------------------------------------------------------------------------------------
# closed-loop poles along the root locus (batched numpy)
# --------------------------------------------------------------------------------------
def closed_loop_poles(
    plant: ct.TransferFunction, zeros: Sequence[float], gains: Sequence[float] | np.ndarray
) -> np.ndarray:
    """Roots of D(z) + K·N(z) for each gain K (rows), by batched companion-matrix eigenvalues."""
    n, d = loop_polys(plant, np.asarray(zeros, dtype=float))
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    return char_roots(d[None, :] + k[:, None] * n[None, :])


def gain_scan(
    plant: ct.TransferFunction, zeros: Sequence[float], gains: Sequence[float] | np.ndarray
) -> dict[str, np.ndarray]:
    """Along the root locus of a fixed zero set: max |pole| and worst ζ for each gain.

    Returns:
        {gains, poles (n_gains × n), max_abs_pole, zeta_min}.

    Dissertation: §6.4.1, §7.5.1 (root locus).
    """
    check_plant(plant)
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    p = closed_loop_poles(plant, zeros, k)
    return {
        "gains": k,
        "poles": p,
        "max_abs_pole": np.abs(p).max(axis=1),
        "zeta_min": worst_zeta(p, float(plant.dt)),
    }


def surely_unstable(char: np.ndarray) -> np.ndarray:
    """True for the rows of ``char`` (polynomials, highest power first) that the Schur–Cohn
    recursion finds unstable with a clear margin: some reflection coefficient |k_j| > 1 + 1e-6
    while all earlier ones are < 1 − 1e-6. False means "stable or too close to tell": those
    rows go to the eigenvalues. Written by hand (no library has a batched Schur–Cohn test)."""
    a = np.asarray(char, dtype=float)
    a = a / a[:, :1]
    inside = np.ones(len(a), dtype=bool)
    out = np.zeros(len(a), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(a.shape[1] - 1):
            k = a[:, -1] / a[:, 0]
            out |= inside & (np.abs(k) > 1.0 + _SURELY_UNSTABLE)
            inside &= np.abs(k) < 1.0 - _SURELY_UNSTABLE
            a = (a - k[:, None] * a[:, ::-1])[:, :-1]
    return out


def default_gains(
    plant: ct.TransferFunction, n: int = 241, decades: tuple[float, float] = (-5.0, 2.0)
) -> np.ndarray:
    """Log-spaced Kc scaled by the plant's high-frequency gain (leading numerator coefficient)."""
    num, _ = plant_polys(plant)
    return np.logspace(decades[0], decades[1], n) / abs(num[0])


def stable_gain_intervals(
    plant: ct.TransferFunction,
    zeros: Sequence[float],
    gains: np.ndarray | None = None,
    tol: float = 1e-6,
) -> list[tuple[float, float]]:
    """Intervals of Kc > 0 for which the loop is stable, edges refined by bisection (rel. tol).

    Dissertation: §6.4.1, §7.5.1 (root locus).
    """
    k = default_gains(plant, 2001) if gains is None else np.asarray(gains, dtype=float)
    stab = gain_scan(plant, zeros, k)["max_abs_pole"] < 1.0

    def edge(lo: float, hi: float, lo_stable: bool) -> float:
        while hi / lo - 1.0 > tol:
            mid = math.sqrt(lo * hi)
            s = gain_scan(plant, zeros, [mid])["max_abs_pole"][0] < 1.0
            lo, hi = (mid, hi) if s == lo_stable else (lo, mid)
        return math.sqrt(lo * hi)

    out, start = [], None
    for i in range(len(k)):
        if stab[i] and start is None:
            start = k[0] if i == 0 else edge(k[i - 1], k[i], False)
        if start is not None and (not stab[i] or i == len(k) - 1):
            end = k[-1] if stab[i] else edge(k[i - 1], k[i], True)
            out.append((float(start), float(end)))
            start = None
    return out


def gains_at_zeta(
    plant: ct.TransferFunction,
    zeros: Sequence[float],
    zeta: float,
    gains: np.ndarray | None = None,
    tol: float = 1e-6,
) -> list[float]:
    """Gains along the root locus of a fixed zero set where the worst ζ crosses ``zeta`` while
    the loop is stable — what one reads off a root-locus designer at the ζ contour. Crossings
    are bracketed on a log gain grid and refined by bisection (relative ``tol``).
    Dissertation: §6.4.1, §7.5.1 (ζ = 0.707 on the root locus).
    """
    if not 0.0 < zeta < 1.0:
        raise ValueError(f"zeta={zeta!r}: expected a damping ratio in (0, 1)")
    k = default_gains(plant, 4001) if gains is None else np.asarray(gains, dtype=float)
    sc = gain_scan(plant, zeros, k)
    f = np.where(sc["max_abs_pole"] < 1.0, sc["zeta_min"] - zeta, np.nan)

    def g(kk: float) -> float:
        s1 = gain_scan(plant, zeros, [kk])
        return float(s1["zeta_min"][0] - zeta) if s1["max_abs_pole"][0] < 1.0 else math.nan

    out = []
    for i in range(len(k) - 1):
        if np.isfinite(f[i]) and np.isfinite(f[i + 1]) and (f[i] == 0 or f[i] * f[i + 1] < 0):
            lo, hi, flo = k[i], k[i + 1], f[i]
            while hi / lo - 1.0 > tol:
                mid = math.sqrt(lo * hi)
                fm = g(mid)
                if not math.isfinite(fm):
                    break
                lo, hi, flo = (mid, hi, fm) if fm * flo > 0 else (lo, mid, flo)
            out.append(float(math.sqrt(lo * hi)))
    return out
