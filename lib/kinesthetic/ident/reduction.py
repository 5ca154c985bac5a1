"""Model reduction by removing pole–zero pairs while keeping the DC gain, G'(1) = G(1).

The dissertation's procedure (§3.3.1, §6.3): pair each zero of the identified G(z) with the
pole nearest to it, remove pairs (every combination), rescale so that the DC gain is kept,
compare the Bode plots and keep the lowest-order model that follows G(z) in magnitude and
phase. No library does this: python-control's ``minreal`` cancels pairs but keeps the
high-frequency gain (it silently changes G(1)), and ``modred(…, 'matchdc')`` is not
implemented for discrete-time systems in 0.10.2 — so the rebuild is written here with
``control.zpk`` and an explicit gain rule.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy import signal


@dataclass(frozen=True)
class PoleZeroPair:
    """A pole group and the zero group paired with it (a real pair, or a conjugate pair of each)."""

    poles: tuple[complex, ...]
    zeros: tuple[complex, ...]

    @property
    def distance(self) -> float:
        """|pole − zero| of the (upper half-plane) members."""
        return float(abs(self.poles[0] - self.zeros[0]))

    def label(self) -> str:
        """Short text such as 'p 0.9994 / z 0.9937' or 'p 0.0229±0.6056j / z 0.0378±0.7450j'."""

        def fmt(x: complex) -> str:
            return f"{x.real:.4f}" if x.imag == 0 else f"{x.real:.4f}±{abs(x.imag):.4f}j"

        return f"p {fmt(self.poles[0])} / z {fmt(self.zeros[0])}"


def _groups(roots: np.ndarray, tol: float = 1e-9) -> list[tuple[complex, ...]]:
    """Real roots alone, complex roots as (upper, lower) conjugate tuples."""
    out: list[tuple[complex, ...]] = []
    for r in roots:
        if abs(r.imag) <= tol:
            out.append((complex(r.real, 0.0),))
        elif r.imag > 0:
            out.append((complex(r), complex(r.conjugate())))
    return out


def pair_poles_zeros(G: ct.TransferFunction) -> list[PoleZeroPair]:
    """Pair every zero of G(z) with its nearest pole (real with real, conjugate pairs together).

    Greedy on distance: the closest pole–zero couple is paired first, then the next among the
    remaining ones. Poles left without a zero stay in every reduced model.

    Args:
        G: a SISO discrete-time transfer function.
    Returns:
        pairs sorted by distance (closest first).
    Dissertation: §6.3, Fig. 6.4 ("the other poles also show up in pairs with zeros in their proximity").
    """
    poles = _groups(np.asarray(ct.poles(G)))
    zeros = _groups(np.asarray(ct.zeros(G)))
    cand = sorted(
        (abs(p[0] - z[0]), i, j)
        for i, p in enumerate(poles)
        for j, z in enumerate(zeros)
        if len(p) == len(z)
    )
    used_p: set[int] = set()
    used_z: set[int] = set()
    pairs = []
    for _, i, j in cand:
        if i not in used_p and j not in used_z:
            used_p.add(i)
            used_z.add(j)
            pairs.append(PoleZeroPair(poles[i], zeros[j]))
    return sorted(pairs, key=lambda q: q.distance)


def remove_pairs(G: ct.TransferFunction, pairs: list[PoleZeroPair]) -> ct.TransferFunction:
    """G'(z): G(z) without the given pole–zero pairs, gain rescaled so that G'(1) = G(1).

    Raises:
        ValueError: if G has a pole at z = 1 (no finite DC gain to keep) or the reduced
            model has a zero at z = 1.
    Dissertation: §3.3.1, §6.3 ("removing one or more pole–zero pairs, while keeping the DC
    gain unchanged").
    """
    poles = list(np.asarray(ct.poles(G), dtype=complex))
    zeros = list(np.asarray(ct.zeros(G), dtype=complex))
    for pair in pairs:
        for x in pair.poles:
            poles.pop(int(np.argmin([abs(p - x) for p in poles])))
        for x in pair.zeros:
            zeros.pop(int(np.argmin([abs(z - x) for z in zeros])))
    g1 = _dcgain(G)
    num = np.real(np.poly(zeros)) if zeros else np.array([1.0])
    den = np.real(np.poly(poles)) if poles else np.array([1.0])
    at1 = np.polyval(num, 1.0) / np.polyval(den, 1.0)
    if at1 == 0 or not np.isfinite(at1):
        raise ValueError(
            "remove_pairs: the reduced model has a pole or zero at z = 1; G'(1) = G(1) is impossible"
        )
    return ct.tf(num * (g1 / at1), den, G.dt)


def _dcgain(G: ct.TransferFunction) -> float:
    num, den = np.ravel(G.num[0][0]), np.ravel(G.den[0][0])
    d1 = np.polyval(den, 1.0)
    if abs(d1) <= 1e-12 * np.sum(np.abs(den)):
        raise ValueError("G has a pole at z = 1: its DC gain is infinite, there is no G(1) to keep")
    return float(np.real(np.polyval(num, 1.0) / d1))


@dataclass(frozen=True)
class Reduction:
    """One reduced model G'(z) and how well its frequency response follows G(z).

    Attributes:
        removed: the pairs removed; tf: G'(z); order: its number of poles;
        omega: frequencies (rad/s); mag, phase_deg: |G'(e^{jωh})| and its phase;
        max_mag_err_db, max_phase_err_deg: worst deviation from G over ω ≤ ``omega_max``;
        good: both within the tolerances of :func:`sequential_removals`.
    """

    removed: tuple[PoleZeroPair, ...]
    tf: ct.TransferFunction
    order: int
    omega: np.ndarray = field(repr=False)
    mag: np.ndarray = field(repr=False)
    phase_deg: np.ndarray = field(repr=False)
    max_mag_err_db: float
    max_phase_err_deg: float
    good: bool

    def label(self) -> str:
        """The removed pairs as text."""
        return "; ".join(p.label() for p in self.removed) or "none"


def frequency_response(G: ct.TransferFunction, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """|G(e^{jωh})| and its unwrapped phase in degrees (python-control ``frequency_response``).

    Dissertation: §6.3, Fig. 6.5 (Bode comparison).
    """
    resp = ct.frequency_response(G, omega)
    return np.asarray(resp.magnitude).ravel(), np.degrees(np.unwrap(np.asarray(resp.phase).ravel()))


def step_response(G: ct.TransferFunction, n: int) -> np.ndarray:
    """The first ``n`` samples of the discrete ``G``'s unit step response (y at k = 0 … n − 1).

    ``scipy.signal.lfilter`` on G's coefficients: the recursion ``ct.step_response`` runs one
    Python step per sample, in C (the 1000 s step of Fig. 6.5's models is 20 001 samples).

    Dissertation: §6.3 (the reduced model's creep to G(1)).
    """
    num, den = (np.ravel(c[0][0]) for c in ct.tfdata(G))
    num = np.r_[np.zeros(len(den) - len(num)), num]  # both in powers of z⁻¹ from z⁰
    return signal.lfilter(num / den[0], den / den[0], np.ones(n))


def sequential_removals(
    G: ct.TransferFunction,
    omega: np.ndarray | None = None,
    omega_max: float | None = None,
    tol_db: float = 3.0,
    tol_deg: float = 20.0,
) -> list[Reduction]:
    """Every reduction of G(z) by removing a non-empty combination of its pole–zero pairs.

    Args:
        G: discrete-time SISO transfer function (the identified high-order model).
        omega: frequency grid in rad/s (default 400 points from 10⁻³ to just below π/h).
        omega_max: upper end of the band where G' must follow G (default 0.2 π/h, a fifth of
            the Nyquist frequency — the control band; near Nyquist every reduction differs).
        tol_db, tol_deg: accepted worst magnitude (dB) and phase (deg) deviation in that band.
    Returns:
        reductions sorted by order, then by magnitude error.
    Dissertation: §3.3.1, §6.3, Fig. 6.5.
    """
    if not ct.isdtime(G, strict=True):
        raise ValueError(
            "sequential_removals: G must be a discrete-time transfer function (dt > 0)"
        )
    h = float(G.dt)
    if omega is None:
        omega = np.logspace(-3, np.log10(0.999 * np.pi / h), 400)
    omega = np.asarray(omega, dtype=float)
    w_max = 0.2 * np.pi / h if omega_max is None else float(omega_max)
    band = omega <= w_max
    if not band.any():
        raise ValueError(
            f"sequential_removals(omega_max={w_max:g}): no frequency of the grid lies below it"
        )
    mag0, ph0 = frequency_response(G, omega)
    pairs = pair_poles_zeros(G)
    out = []
    for r in range(1, len(pairs) + 1):
        for combo in itertools.combinations(pairs, r):
            Gr = remove_pairs(G, list(combo))
            mag, ph = frequency_response(Gr, omega)
            dph = (ph - ph0 + 180.0) % 360.0 - 180.0
            err_db = float(np.max(np.abs(20 * np.log10(mag[band] / mag0[band]))))
            err_deg = float(np.max(np.abs(dph[band])))
            out.append(
                Reduction(
                    tuple(combo),
                    Gr,
                    len(ct.poles(Gr)),
                    omega,
                    mag,
                    ph,
                    err_db,
                    err_deg,
                    err_db <= tol_db and err_deg <= tol_deg,
                )
            )
    return sorted(out, key=lambda q: (q.order, q.max_mag_err_db))


def reduce_model(G: ct.TransferFunction, **kwargs) -> Reduction:
    """The lowest-order good reduction of G(z) (keyword arguments as :func:`sequential_removals`).

    Raises:
        ValueError: if no pole–zero removal follows G within the tolerances.
    Dissertation: §3.3.1 ("choose the transfer function G'(z) with the smallest order").
    """
    good = [r for r in sequential_removals(G, **kwargs) if r.good]
    if not good:
        raise ValueError("reduce_model: no pole–zero removal approximates G within the tolerances")
    return good[0]
