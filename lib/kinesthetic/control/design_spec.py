"""The specification of a design and its measures: ζ of the closed-loop poles, 2 % settling time,
overshoot, stability, and the verdict against a :class:`Spec` (§6.4.1, §7.5.1).

:func:`evaluate` re-checks a design with python-control (``feedback``, ``step_info``); the step
screens of the search use ``scipy.signal.lfilter`` on the same loop (:func:`step_screen`).

Dissertation: §6.4.1 (ζ = 0.707, ts < 1.5 s), §7.5.1 (Eq. 7.12–7.14).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

import control as ct
import numpy as np
from scipy.signal import lfilter

from kinesthetic.control.plant_forms import _POS_REAL_TOL, check_plant, controller_tf, loop_polys

SETTLING_BAND = 0.02  # 2 % settling band


MAX_SAMPLES = 20000  # longest step record simulated for one design


# --------------------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Spec:
    """A closed-loop specification.

    Args:
        zeta_min: smallest damping ratio accepted for every oscillatory closed-loop pole, in (0, 1).
        settling_s: 2 % settling time of the closed-loop step response must be below this (s).
        overshoot_pct: optional bound on the step overshoot (%), None for no bound.

    Dissertation: §6.4.1, §7.5.1 (ζ = 0.707, ts < 1.5 s).
    """

    zeta_min: float = 0.707
    settling_s: float = 1.5
    overshoot_pct: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.zeta_min, (int, float)) and 0.0 < self.zeta_min < 1.0):
            raise ValueError(f"spec zeta_min={self.zeta_min!r}: expected a damping ratio in (0, 1)")
        if not (
            isinstance(self.settling_s, (int, float))
            and math.isfinite(self.settling_s)
            and self.settling_s > 0
        ):
            raise ValueError(f"spec settling_s={self.settling_s!r}: expected a positive time in s")
        if self.overshoot_pct is not None and not (
            isinstance(self.overshoot_pct, (int, float)) and self.overshoot_pct >= 0
        ):
            raise ValueError(
                f"spec overshoot_pct={self.overshoot_pct!r}: expected None or a percentage >= 0"
            )


def spec_from_dict(d: Mapping) -> Spec:
    """A :class:`Spec` from the notebook parameter ``spec`` ({zeta_min, settling_s[, overshoot_pct]})."""
    allowed = {"zeta_min", "settling_s", "overshoot_pct"}
    if not isinstance(d, Mapping) or set(d) - allowed or not {"zeta_min", "settling_s"} <= set(d):
        raise ValueError(
            f"parameter spec={d!r}: expected a dict with keys zeta_min, settling_s "
            f"and optionally overshoot_pct"
        )
    return Spec(**dict(d))


STRUCTURES: dict[str, int] = {"one_zero": 1, "two_zeros": 2}


# --------------------------------------------------------------------------------------
# pole measures
# --------------------------------------------------------------------------------------
def pole_zetas(poles: np.ndarray, dt: float) -> np.ndarray:
    """Damping ratio of each z-plane pole, ζ = −Re(s)/|s| with s = ln(z)/dt (ζ = 1 at z = 0).

    Equal to ``control.damp`` on the same poles; vectorised over any array shape.
    """
    p = np.asarray(poles, dtype=complex)
    zeta = np.ones(p.shape)
    nz = np.abs(p) > 1e-300
    s = np.log(p[nz]) / dt
    mag = np.abs(s)
    zeta[nz] = np.where(mag > 0, -s.real / np.where(mag > 0, mag, 1.0), 1.0)
    return zeta


def oscillatory(poles: np.ndarray) -> np.ndarray:
    """True for poles off the positive real axis (complex, or real and negative)."""
    p = np.asarray(poles, dtype=complex)
    return (np.abs(p.imag) > _POS_REAL_TOL * np.maximum(1.0, np.abs(p))) | (p.real < 0)


def worst_zeta(poles: np.ndarray, dt: float) -> np.ndarray:
    """Smallest ζ over the oscillatory poles along the last axis (1.0 when all are positive real)."""
    p = np.asarray(poles, dtype=complex)
    z = np.where(oscillatory(p), pole_zetas(p, dt), 1.0)
    return z.min(axis=-1)


def settling_circle_radius(dt: float, settling_s: float) -> float:
    """Radius e^(−4h/ts) of the z-plane circle inside which a pole decays to 2 % within ts."""
    return math.exp(-4.0 * dt / settling_s)


# --------------------------------------------------------------------------------------
# evaluation of one design (python-control)
# --------------------------------------------------------------------------------------
@dataclass
class Design:
    """A controller on a plant, with its closed-loop measures (from :func:`evaluate`).

    Times in s, overshoot in %, ``ramp_error`` = r − y at the end of the record for a
    unit-slope ramp r(t) = t (reference units), ``ramp_iae`` = ∫|r − y| dt over the record
    (reference units · s); NaN when the loop is unstable.
    """

    structure: str
    gain: float
    zeros: tuple[float, ...]
    dt: float
    poles: np.ndarray
    zeta: np.ndarray
    zeta_min: float
    max_abs_pole: float
    stable: bool
    settling_s: float
    overshoot_pct: float
    ramp_error: float
    ramp_iae: float
    meets_spec: bool | None = None
    violations: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready dict (poles as [re, im] pairs, NaN → null by report.write_json)."""
        return {
            "structure": self.structure,
            "gain": self.gain,
            "zeros": list(self.zeros),
            "poles": [[float(p.real), float(p.imag)] for p in self.poles],
            "zeta": [float(z) for z in self.zeta],
            "zeta_min": self.zeta_min,
            "max_abs_pole": self.max_abs_pole,
            "stable": self.stable,
            "settling_s": self.settling_s,
            "overshoot_pct": self.overshoot_pct,
            "ramp_error": self.ramp_error,
            "ramp_iae": self.ramp_iae,
            "meets_spec": self.meets_spec,
            "violations": list(self.violations),
        }


def _structure_of(zeros: Sequence[float]) -> str:
    for name, n in STRUCTURES.items():
        if n == len(zeros):
            return name
    raise ValueError(
        f"zeros={list(zeros)!r}: expected 1 (one_zero) or 2 (two_zeros) controller zeros"
    )


def record_samples(max_abs_pole: float, dt: float, settling_s: float | None = None) -> int:
    """Samples simulated for a step: until the slowest pole has decayed to 1e-4, ≥ 20 s and
    ≥ 4·settling_s, at most :data:`MAX_SAMPLES`."""
    n = max(20.0 / dt, 4.0 * (settling_s or 0.0) / dt)
    if 0 < max_abs_pole < 1:
        n = max(n, math.log(1e-4) / math.log(max_abs_pole))
    return int(min(math.ceil(n) + 1, MAX_SAMPLES))


def _violations(stable: bool, zmin: float, ts: float, os_pct: float, spec: Spec) -> tuple[str, ...]:
    v = []
    if not stable:
        v.append("unstable")
        return tuple(v)
    if zmin < spec.zeta_min:
        v.append(f"zeta {zmin:.3f} < {spec.zeta_min}")
    if not (ts < spec.settling_s):
        v.append(f"settling {ts:.3g} s >= {spec.settling_s} s")
    if spec.overshoot_pct is not None and not (os_pct <= spec.overshoot_pct):
        v.append(f"overshoot {os_pct:.3g} % > {spec.overshoot_pct} %")
    return tuple(v)


_EVALUATED: OrderedDict = (
    OrderedDict()
)  # the last designs evaluated: (plant, Kc, zeros, spec) → Design
_EVALUATED_MAX = 128


def evaluate(
    plant: ct.TransferFunction, gain: float, zeros: Sequence[float], spec: Spec | None = None
) -> Design:
    """Closed-loop poles, ζ, 2 % settling time, overshoot and ramp error of Dc·G in unity feedback.

    All computed with python-control: ``feedback``, ``poles``, ``step_info`` on a
    ``step_response`` record (only when max |pole| < 1: on unstable loops ``step_info``
    returns garbage without warning), ``forced_response`` for the unit ramp. The same design on
    the same plant (coefficients, dt) and spec is evaluated once: the last
    ``_EVALUATED_MAX`` answers are kept, and each caller gets its own copy.

    Args:
        plant: discrete G(z) (see :func:`check_plant`).
        gain: Kc.
        zeros: controller zeros (1 or 2).
        spec: when given, ``meets_spec`` and ``violations`` are filled in.
    Returns:
        :class:`Design`.
    """
    check_plant(plant)
    zeros = tuple(float(z) for z in zeros)
    key = (
        tuple(np.asarray(plant.num[0][0], dtype=float).tolist()),
        tuple(np.asarray(plant.den[0][0], dtype=float).tolist()),
        float(plant.dt),
        float(gain),
        zeros,
        spec,
    )
    if key not in _EVALUATED:
        _EVALUATED[key] = _evaluate(plant, gain, zeros, spec)
        if len(_EVALUATED) > _EVALUATED_MAX:
            _EVALUATED.popitem(last=False)
    d = _EVALUATED[key]
    return replace(d, poles=d.poles.copy(), zeta=d.zeta.copy())


def _evaluate(plant: ct.TransferFunction, gain: float, zeros: tuple, spec: Spec | None) -> Design:
    structure = _structure_of(zeros)
    dt = float(plant.dt)
    loop = ct.feedback(controller_tf(gain, zeros, dt) * plant, 1)
    poles = np.sort_complex(ct.poles(loop))
    zeta = pole_zetas(poles, dt)
    zmin = float(worst_zeta(poles, dt))
    pmax = float(np.abs(poles).max())
    stable = pmax < 1.0
    ts = os_pct = ramp = iae = math.nan
    if stable:
        n = record_samples(pmax, dt, spec.settling_s if spec else None)
        t = np.arange(n) * dt
        resp = ct.step_response(loop, timepts=t)
        y = np.squeeze(resp.outputs)
        if np.all(np.isfinite(y)):
            try:
                info = ct.step_info(
                    y, timepts=t, final_output=1.0, SettlingTimeThreshold=SETTLING_BAND
                )
                ts = float(info["SettlingTime"])
                os_pct = float(info["Overshoot"])
            # python-control 0.10's step_info raises IndexError when the response never
            # reaches the rise-time limits
            except IndexError:
                ts = os_pct = math.nan
        ramp_y = np.squeeze(ct.forced_response(loop, timepts=t, inputs=t).outputs)
        ramp = float(t[-1] - ramp_y[-1])
        iae = float(np.abs(t - ramp_y).sum() * dt)
    meets, viol = None, ()
    if spec is not None:
        viol = _violations(stable, zmin, ts, os_pct, spec)
        meets = not viol
    return Design(
        structure,
        float(gain),
        zeros,
        dt,
        poles,
        zeta,
        zmin,
        pmax,
        stable,
        ts,
        os_pct,
        ramp,
        iae,
        meets,
        viol,
    )


def step_modes(
    plant: ct.TransferFunction, gain: float, zeros: Sequence[float]
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-loop poles p_i and the coefficient c_i of each one's mode in the unit-step response.

    For T(z) = N(z)/D(z) = Dc·G/(1 + Dc·G) with simple poles, the unit-step response is
    y(k) = T(1) + Σ c_i p_iᵏ (k ≥ 1) with c_i = N(p_i) / (D'(p_i)·(p_i − 1)), the residue of
    T(z)·z/(z − 1)·z^(k−1) at p_i. A pole nearly cancelled by a closed-loop zero (a plant zero
    next to it) has a tiny c: it cannot spoil the response however low its ζ. Written here by
    hand (python-control has no modal residues); assumes simple poles.

    Args:
        plant: discrete G(z); gain: Kc; zeros: controller zeros.
    Returns:
        (poles sorted with ``np.sort_complex``, complex coefficients c, in units of the step).
    Dissertation: §6.3 (the reason near pole–zero pairs may be removed before tuning).
    """
    check_plant(plant)
    n, d = loop_polys(plant, np.asarray(zeros, dtype=float))
    num, den = float(gain) * n, d + float(gain) * n
    poles = np.sort_complex(np.roots(den))
    return poles, np.polyval(num, poles) / (np.polyval(np.polyder(den), poles) * (poles - 1.0))


def mode_amplitudes(poles: np.ndarray, coeffs: np.ndarray) -> np.ndarray:
    """Peak size of each mode in the step response: |c| for a real pole, 2|c| for each member of a
    conjugate pair (the amplitude of the real oscillation it makes with its partner)."""
    p = np.asarray(poles, dtype=complex)
    return np.abs(np.asarray(coeffs)) * np.where(
        np.abs(p.imag) > _POS_REAL_TOL * np.maximum(1.0, np.abs(p)), 2.0, 1.0
    )


def char_roots(char: np.ndarray) -> np.ndarray:
    """Roots of each row of ``char`` (polynomials, highest power first) by batched
    companion-matrix eigenvalues (``numpy.linalg.eigvals`` on a stack)."""
    char = np.atleast_2d(np.asarray(char, dtype=float))
    lead = char[:, :1]
    if np.any(lead == 0):
        raise ValueError("closed-loop characteristic polynomial loses degree at one of the gains")
    coef = char[:, 1:] / lead
    deg = coef.shape[1]
    comp = np.zeros((len(char), deg, deg))
    comp[:, 0, :] = -coef
    if deg > 1:
        comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    return np.linalg.eigvals(comp)


def step_screen(
    n: np.ndarray, d: np.ndarray, gain: float, samples: int, dt: float
) -> tuple[float, float, float]:
    """Settling time (s, 2 % band, counted as step_info does), overshoot (%) and ∫|ramp error| dt
    of K·N/(D + K·N), the step and the ramp in one ``scipy.signal.lfilter`` call (inf when the
    response is not finite)."""
    b, a = gain * n, d + gain * n
    t = np.arange(samples) * dt
    y, ramp = lfilter(b, a, np.stack([np.ones(samples), t]), axis=-1)
    e = t - ramp
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(e))):
        return math.inf, math.inf, math.inf
    out = np.nonzero(np.abs(y - 1.0) >= SETTLING_BAND)[0]
    settled = 0 if out.size == 0 else out[-1] + 1
    ts = math.inf if settled >= samples else float(settled) * dt
    return ts, max(0.0, (y.max() - 1.0) * 100.0), float(np.abs(e).sum() * dt)


class Rank(NamedTuple):
    """How well a screened (zeros, Kc) point does, compared field by field in this order (smaller
    is better): stable first; then the largest pole modulus of an unstable point; ζ shortfall;
    relative settling-time excess; overshoot excess (%); shortfall on the full model
    (the tuner's shortfall on the full model, 0 without one); ∫|ramp error| dt; settling time."""

    unstable: int
    max_abs_pole_unstable: float
    zeta_shortfall: float
    settling_excess: float
    overshoot_excess: float
    full_shortfall: float
    ramp_iae: float
    settling_s: float

    @property
    def meets(self) -> bool:
        """Stable and the spec met on the plant screened (ζ, ts, overshoot)."""
        return (
            self.unstable == 0
            and self.zeta_shortfall == 0.0
            and self.settling_excess == 0.0
            and self.overshoot_excess == 0.0
        )

    @property
    def meets_both(self) -> bool:
        """:attr:`meets`, and met on the full model too when there is one."""
        return self.meets and self.full_shortfall == 0.0


def rank_point(
    stable: bool,
    zmin: float,
    ts_s: float,
    os_pct: float,
    iae: float,
    pmax: float,
    spec: Spec,
    full_short: float = 0.0,
) -> Rank:
    """The :class:`Rank` of one screened point (ts == bound counts as missed: the bound is strict)."""
    if not stable:
        return Rank(1, pmax, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    z_short = max(0.0, spec.zeta_min - zmin)
    ts_ex = max(0.0, ts_s - spec.settling_s) / spec.settling_s if math.isfinite(ts_s) else math.inf
    if ts_s >= spec.settling_s and ts_ex == 0.0:
        ts_ex = 1e-9
    os_ex = 0.0 if spec.overshoot_pct is None else max(0.0, os_pct - spec.overshoot_pct)
    return Rank(0, 0.0, z_short, ts_ex, os_ex, full_short, iae, ts_s)
