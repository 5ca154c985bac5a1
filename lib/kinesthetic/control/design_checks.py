"""Checks of double-integrator designs: specification, plants, closed-loop measures, robustness.

The controllers are the dissertation's type-2 structures (zero steady-state ramp error)

    one zero:   Dc(z) = Kc (z − zc) / (z − 1)²                 (Eq. 6.15)
    two zeros:  Dc(z) = Kc (z − zc1)(z − zc2) / (z − 1)²       (Eq. 7.13)

in a unity feedback loop with a discrete plant G(z). Everything a design is judged by lives
here: the specification (:class:`Spec`), the plant constructors and checks, the closed-loop
measures recomputed with python-control (:func:`evaluate`: ``feedback``, ``poles``,
``step_response``/``step_info``, ``forced_response``), the check of a design tuned on a reduced
model against the full one (:func:`check_on_full_model`), the published designs
(:func:`check_published`), gain and phase margins (``stability_margins``) and the robustness
of a design over plants drawn from the identified parameter covariance (:func:`robustness`).
The search for the gain and zeros is :mod:`kinesthetic.control.tuning`.

Damping of a z-plane pole: ζ = −Re(s)/|s| with s = ln(z)/h, for every pole (a negative real
z-pole is an oscillation at the Nyquist frequency and gets ζ < 1; a pole at z = 0 gets ζ = 1).

Dissertation: §6.4.1 (Eq. 6.14–6.15), §7.5.1 (Eq. 7.12–7.14), §3.3 (parameter covariance).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.signal import lfilter

from kinesthetic.ident import sysid

STRUCTURES: dict[str, int] = {"one_zero": 1, "two_zeros": 2}
SETTLING_BAND = 0.02  # 2 % settling band
MAX_SAMPLES = 20000  # longest step record simulated for one design
_POS_REAL_TOL = 1e-9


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


def controller_tf(gain: float, zeros: Sequence[float], dt: float) -> ct.TransferFunction:
    """Dc(z) = gain · ∏(z − zc) / (z − 1)² (Eq. 6.15 with one zero, Eq. 7.13 with two).

    Dissertation: §6.4.1 Eq. (6.14), §7.5.1 Eq. (7.13).
    """
    return ct.tf(float(gain) * np.poly(np.asarray(zeros, dtype=float)), [1.0, -2.0, 1.0], dt)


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


def plant_polys(sys: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a SISO transfer function, leading zeros trimmed (highest power first)."""
    num = np.trim_zeros(np.asarray(sys.num[0][0], dtype=float), "f")
    den = np.trim_zeros(np.asarray(sys.den[0][0], dtype=float), "f")
    return (num if num.size else np.zeros(1)), den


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


def evaluate(
    plant: ct.TransferFunction, gain: float, zeros: Sequence[float], spec: Spec | None = None
) -> Design:
    """Closed-loop poles, ζ, 2 % settling time, overshoot and ramp error of Dc·G in unity feedback.

    All computed with python-control: ``feedback``, ``poles``, ``step_info`` on a
    ``step_response`` record (only when max |pole| < 1: on unstable loops ``step_info``
    returns garbage without warning), ``forced_response`` for the unit ramp.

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


def check_on_full_model(
    full: ct.TransferFunction,
    gain: float,
    zeros: Sequence[float],
    spec: Spec,
    *,
    tuned_on: ct.TransferFunction | None = None,
    negligible: float = 0.01,
) -> dict:
    """A design tuned on a reduced model G'(z), checked on the full model G(z) it came from.

    The dissertation tunes on G' (§6.3–6.4.1) and runs the result on the finger; this is the
    check in between. On the full loop: stability and poles; the step-response amplitude of every
    mode (:func:`step_modes`, :func:`mode_amplitudes`); the *dominant* poles, those whose mode amplitude is at
    least ``negligible`` (default 1 % of the step, half the 2 % settling band); ζ of the dominant
    oscillatory poles and ζ over all poles; settling time, overshoot and ramp error from the full
    loop's own step response (:func:`evaluate`, so ts and overshoot include every mode). With
    ``tuned_on``: where each of its closed-loop poles went (distance to the nearest full-loop
    pole), the largest difference between the two step responses, and |G/G'| and the phase of
    G/G' at the gain crossover ω_c of Dc·G' (``ct.margin``) — where a model error moves the
    dominant poles most.

    Args:
        full: the full discrete G(z); gain, zeros: the design; spec: the specification.
        tuned_on: the reduced model the design was tuned on (optional).
        negligible: mode amplitude below which a pole is not dominant (fraction of the step).
    Returns:
        {stable, max_abs_pole, poles ([re, im]), zeta, mode_amplitude, dominant (bools),
        zeta_dominant, zeta_min_all, settling_s, overshoot_pct, ramp_error, meets_spec,
        violations[, pole_shift_max, step_max_difference, crossover_rad_s,
        gain_ratio_at_crossover, phase_diff_at_crossover_deg]}. ``meets_spec``: stable, ζ of the
        dominant poles ≥ ζ_min, ts (and overshoot) met on the full model.
    """
    check_plant(full, "full model")
    if not 0.0 < negligible < 1.0:
        raise ValueError(f"negligible={negligible!r}: expected a step fraction in (0, 1)")
    d = evaluate(full, gain, zeros, spec)
    poles, coeffs = step_modes(full, gain, zeros)
    amp = mode_amplitudes(poles, coeffs)
    zeta = pole_zetas(poles, d.dt)
    dominant = amp >= negligible
    osc = oscillatory(poles) & dominant
    zeta_dom = float(zeta[osc].min()) if osc.any() else 1.0
    viol = list(_violations(d.stable, zeta_dom, d.settling_s, d.overshoot_pct, spec))
    out = {
        "stable": d.stable,
        "max_abs_pole": d.max_abs_pole,
        "poles": [[float(p.real), float(p.imag)] for p in poles],
        "zeta": zeta.tolist(),
        "mode_amplitude": amp.tolist(),
        "dominant": dominant.tolist(),
        "negligible_amplitude": negligible,
        "zeta_dominant": zeta_dom if d.stable else math.nan,
        "zeta_min_all": d.zeta_min,
        "settling_s": d.settling_s,
        "overshoot_pct": d.overshoot_pct,
        "ramp_error": d.ramp_error,
        "meets_spec": not viol,
        "violations": viol,
    }
    if tuned_on is not None:
        r = evaluate(tuned_on, gain, zeros, spec)
        out["pole_shift_max"] = float(max(np.abs(poles - p).min() for p in r.poles))
        out["step_max_difference"] = math.nan
        if d.stable and r.stable:
            t = (
                np.arange(
                    record_samples(max(d.max_abs_pole, r.max_abs_pole), d.dt, spec.settling_s)
                )
                * d.dt
            )
            y = [
                np.squeeze(
                    ct.step_response(
                        ct.feedback(controller_tf(gain, zeros, d.dt) * g, 1), timepts=t
                    ).outputs
                )
                for g in (full, tuned_on)
            ]
            out["step_max_difference"] = float(np.abs(y[0] - y[1]).max())
        with (
            warnings.catch_warnings()
        ):  # python-control's note that it falls back to its 'frd' method
            warnings.filterwarnings(
                "ignore", message="stability_margins: Falling back", category=UserWarning
            )
            _, _, _, wc = ct.margin(controller_tf(gain, zeros, d.dt) * tuned_on)
        zc = np.exp(1j * wc * d.dt)
        out["crossover_rad_s"] = float(wc)
        out["gain_ratio_at_crossover"] = float(abs(full(zc) / tuned_on(zc)))
        out["phase_diff_at_crossover_deg"] = float(np.degrees(np.angle(full(zc) / tuned_on(zc))))
    return out


def check_published(plant: ct.TransferFunction, gain: float, zeros: Sequence[float]) -> dict:
    """A published design checked as printed and with the gain times h (Eq. 7.14, N = 1).

    Eq. (7.14) implements the controller as p(k) = 2p(k−1) − p(k−2) + b·h·N·Kc, i.e. with
    the effective gain Kc·h·N; this returns both readings so the notebook can show which one
    is self-consistent.

    Returns:
        {gain, zeros, poles ([re, im]), max_abs_pole, zeta (per pole), zeta_min, stable,
        settling_s, overshoot_pct, gain_times_h: {same keys}}.

    Dissertation: §6.4.1 Eq. (6.14)–(6.15), §7.5.1 Eq. (7.13)–(7.14).
    """
    check_plant(plant)
    out = {}
    for key, k in (("printed", float(gain)), ("gain_times_h", float(gain) * float(plant.dt))):
        d = evaluate(plant, k, zeros)
        out[key] = {
            "gain": k,
            "zeros": list(d.zeros),
            "poles": d.to_dict()["poles"],
            "max_abs_pole": d.max_abs_pole,
            "zeta": d.to_dict()["zeta"],
            "zeta_min": d.zeta_min,
            "stable": d.stable,
            "settling_s": d.settling_s,
            "overshoot_pct": d.overshoot_pct,
        }
    res = out["printed"]
    res["gain_times_h"] = out["gain_times_h"]
    return res


# --------------------------------------------------------------------------------------
# closed-loop polynomials, batched roots and step figures (hand-written, numpy / scipy)
# --------------------------------------------------------------------------------------
def loop_polys(plant: ct.TransferFunction, zeros: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """N(z), D(z) of L0 = ∏(z − zc)/(z − 1)² · G, padded to the same length."""
    num, den = plant_polys(plant)
    n = np.polymul(num, np.poly(zeros))
    d = np.polymul(den, [1.0, -2.0, 1.0])
    return np.concatenate([np.zeros(len(d) - len(n)), n]), d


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
    of K·N/(D + K·N), by ``scipy.signal.lfilter`` (inf when the response is not finite)."""
    b, a = gain * n, d + gain * n
    y = lfilter(b, a, np.ones(samples))
    t = np.arange(samples) * dt
    e = t - lfilter(b, a, t)
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(e))):
        return math.inf, math.inf, math.inf
    out = np.nonzero(np.abs(y - 1.0) >= SETTLING_BAND)[0]
    settled = 0 if out.size == 0 else out[-1] + 1
    ts = math.inf if settled >= samples else float(settled) * dt
    return ts, max(0.0, (y.max() - 1.0) * 100.0), float(np.abs(e).sum() * dt)


# --------------------------------------------------------------------------------------
# margins and robustness
# --------------------------------------------------------------------------------------
def margins(plant: ct.TransferFunction, gain: float, zeros: Sequence[float]) -> dict:
    """Gain and phase margins of the loop L = Dc·G by ``control.stability_margins(returnall=True)``.

    A type-2 loop starts at −180° phase, so python-control reports a spurious gain margin of
    about 1e-9 at ω → 0 (python-control 0.10): crossings with a gain margin below 1e-6 are
    dropped. ``gain_margin_up`` is the smallest margin above 1 (the factor by which Kc may grow),
    ``gain_margin_down`` the largest below 1 (a conditionally stable loop: the factor it may
    shrink to; None when the loop has no lower limit), ``phase_margin_deg`` the smallest phase
    margin over the gain crossovers (None when |L| never crosses 1).

    Dissertation: §6.4.1 (root locus).
    """
    check_plant(plant)
    L = controller_tf(gain, zeros, float(plant.dt)) * plant
    with warnings.catch_warnings():  # python-control's note that it falls back to its 'frd' method
        warnings.filterwarnings(
            "ignore", message="stability_margins: Falling back", category=UserWarning
        )
        gm, pm, _, wpc, wgc, _ = ct.stability_margins(L, returnall=True)
    gm, wpc = np.atleast_1d(gm).astype(float), np.atleast_1d(wpc).astype(float)
    keep = np.isfinite(gm) & (gm > 1e-6)
    up, down = gm[keep & (gm > 1.0)], gm[keep & (gm < 1.0)]
    pm = np.atleast_1d(pm).astype(float)
    pm = pm[np.isfinite(pm)]
    i_up = int(np.argmin(np.where(keep & (gm > 1.0), gm, np.inf))) if up.size else None
    return {
        "gain_margin_up": float(up.min()) if up.size else None,
        "gain_margin_up_db": float(20 * np.log10(up.min())) if up.size else None,
        "phase_crossover_rad_s": float(wpc[i_up]) if i_up is not None else None,
        "gain_margin_down": float(down.max()) if down.size else None,
        "phase_margin_deg": float(pm[np.argmin(np.abs(pm))]) if pm.size else None,
        "gain_crossover_rad_s": float(np.atleast_1d(wgc)[np.argmin(np.abs(np.atleast_1d(pm)))])
        if pm.size
        else None,
    }


def arx_draws(
    A: Sequence[float],
    B: Sequence[float],
    *,
    cov: Sequence | None = None,
    std: Sequence[float] | None = None,
    nk: int | None = None,
    n_draws: int = 400,
    rng: np.random.Generator,
    name: str = "model",
) -> tuple[np.ndarray, np.ndarray, str]:
    """ARX models A, B drawn from θ ~ N(θ̂, Σ), θ = [a1 … an, b_nk … b_M] (the free parameters).

    Σ is ``cov`` (the least-squares covariance σ²(ΦᵀΦ)⁻¹) when given, else diag(``std``²). The
    input delay ``nk`` (samples) puts ``nk − 1`` leading zeros in B that are not drawn; by default
    it is read off B's leading zeros.

    Returns:
        (A draws, n_draws × (n + 1); B draws, n_draws × len(B); "param_cov" or "param_std").
    Raises:
        ValueError: naming ``name`` when the covariance does not fit θ or is not a covariance.

    Dissertation: §3.3 (least squares and its covariance).
    """
    a, b = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if nk is None:
        nz = np.flatnonzero(b)
        nk = int(nz[0]) + 1 if nz.size else 1
    if not (isinstance(nk, (int, np.integer)) and 1 <= nk <= len(b)):
        raise ValueError(
            f"{name}: nk={nk!r}: expected an input delay in samples between 1 and len(B) = {len(b)}"
        )
    theta = np.concatenate([a[1:], b[nk - 1 :]])
    if cov is not None:
        sigma, source = np.asarray(cov, dtype=float), "param_cov"
    elif std is not None:
        sigma, source = np.diag(np.asarray(std, dtype=float) ** 2), "param_std"
    else:
        raise ValueError(
            f"{name}: neither param_cov nor param_std given: no parameter uncertainty to draw from"
        )
    if sigma.shape != (theta.size, theta.size) or not np.all(np.isfinite(sigma)):
        raise ValueError(
            f"{name}: {source} has shape {sigma.shape}, expected {theta.size}×{theta.size} "
            f"finite values for θ = [a1..a{len(a) - 1}, b{nk}..b{len(b)}] (nk = {nk})"
        )
    if not np.allclose(sigma, sigma.T, rtol=1e-8, atol=0.0) or np.linalg.eigvalsh(
        sigma
    ).min() < -1e-9 * max(1e-300, np.abs(sigma).max()):
        raise ValueError(f"{name}: {source} is not a symmetric positive semi-definite covariance")
    th = rng.multivariate_normal(theta, sigma, size=n_draws, method="eigh")
    A_d = np.concatenate([np.ones((n_draws, 1)), th[:, : len(a) - 1]], axis=1)
    B_d = np.concatenate([np.zeros((n_draws, nk - 1)), th[:, len(a) - 1 :]], axis=1)
    return A_d, B_d, source


@dataclass
class Robustness:
    """A design over plants drawn from the identified parameter uncertainty (:func:`robustness`).

    Fractions are of the ``n_draws`` draws; ζ, ts and overshoot percentiles (5, 50, 95) are over
    the stable draws (NaN when none is stable).
    """

    n_draws: int
    source: str
    fraction_stable: float
    fraction_meets_spec: float
    zeta_dominant_pct: tuple[float, float, float]
    settling_s_pct: tuple[float, float, float]
    overshoot_pct_pct: tuple[float, float, float]

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "n_draws": self.n_draws,
            "source": self.source,
            "fraction_stable": self.fraction_stable,
            "fraction_meets_spec": self.fraction_meets_spec,
            "zeta_dominant_p5_p50_p95": list(self.zeta_dominant_pct),
            "settling_s_p5_p50_p95": list(self.settling_s_pct),
            "overshoot_pct_p5_p50_p95": list(self.overshoot_pct_pct),
        }


def robustness(
    A_draws: np.ndarray,
    B_draws: np.ndarray,
    dt: float,
    gain: float,
    zeros: Sequence[float],
    spec: Spec,
    *,
    source: str = "",
    negligible: float = 0.01,
) -> Robustness:
    """Closed loops of one design on each drawn ARX plant (:func:`arx_draws`): the fraction that is
    stable and the fraction that meets ``spec`` as :func:`check_on_full_model` judges it (ζ of the
    dominant oscillatory poles, 2 % settling time and overshoot of the step response).

    Poles of all draws at once by batched companion eigenvalues; step responses by
    ``scipy.signal.lfilter`` per stable draw.

    Dissertation: §3.3 (parameter covariance), §6.4.1 (specification).
    """
    A_draws, B_draws = np.atleast_2d(A_draws), np.atleast_2d(B_draws)
    n_draws = len(A_draws)
    if n_draws == 0 or len(B_draws) != n_draws:
        raise ValueError("robustness: expected the same positive number of A and B draws")
    order = max(A_draws.shape[1] - 1, B_draws.shape[1])
    den = np.concatenate([A_draws, np.zeros((n_draws, order + 1 - A_draws.shape[1]))], axis=1)
    num = np.concatenate(
        [np.zeros((n_draws, 1)), B_draws, np.zeros((n_draws, order - B_draws.shape[1]))], axis=1
    )
    zpoly = np.poly(np.asarray(zeros, dtype=float))
    n_l = np.array([np.polymul(r, zpoly) for r in num])
    d_l = np.array([np.polymul(r, [1.0, -2.0, 1.0]) for r in den])
    n_l = np.concatenate([np.zeros((n_draws, d_l.shape[1] - n_l.shape[1])), n_l], axis=1)
    cnum, cden = gain * n_l, d_l + gain * n_l
    p = char_roots(cden)
    pmax = np.abs(p).max(axis=1)
    stable = pmax < 1.0
    zdom = np.full(n_draws, np.nan)
    ts = np.full(n_draws, np.nan)
    os_ = np.full(n_draws, np.nan)
    meets = np.zeros(n_draws, dtype=bool)
    for i in np.flatnonzero(stable):
        nu, de = np.trim_zeros(cnum[i], "f"), cden[i]
        dder = np.polyder(de)
        c = np.polyval(nu, p[i]) / (np.polyval(dder, p[i]) * (p[i] - 1.0))
        sel = oscillatory(p[i]) & (mode_amplitudes(p[i], c) >= negligible)
        zdom[i] = float(pole_zetas(p[i][sel], dt).min()) if sel.any() else 1.0
        ts[i], os_[i], _ = step_screen(
            n_l[i], d_l[i], gain, record_samples(float(pmax[i]), dt, spec.settling_s), dt
        )
        meets[i] = not _violations(True, zdom[i], ts[i], os_[i], spec)

    def pct(x: np.ndarray) -> tuple[float, float, float]:
        x = x[np.isfinite(x)]
        return tuple(float(v) for v in np.percentile(x, [5, 50, 95])) if x.size else (math.nan,) * 3

    return Robustness(
        n_draws, source, float(stable.mean()), float(meets.mean()), pct(zdom), pct(ts), pct(os_)
    )


PUBLISHED_PLANTS = ("ch6", "ch7")  #: the dissertation's plants notebook 05 can tune


def published_plants(requested: Sequence[str], reproduction: bool) -> list[str]:
    """The published plants to tune: ``["auto"]`` is both on a reproduction and none on your
    finger (your output folder holds your finger's controllers only); else ``requested``.

    Raises:
        ValueError: an unknown name, or "auto" mixed with names.
    Dissertation: §6.4.1, §7.5.1 (the published plants).
    """
    req = list(requested)
    if "auto" in req:
        if len(req) > 1:
            raise ValueError(f"parameter published={req!r}: 'auto' stands alone")
        return list(PUBLISHED_PLANTS) if reproduction else []
    unknown = sorted(set(req) - set(PUBLISHED_PLANTS))
    if unknown:
        raise ValueError(
            f"parameter published: unknown plant(s) {unknown}; expected a subset of "
            f"{list(PUBLISHED_PLANTS)} or ['auto']"
        )
    return req


def summary(tuned: Mapping[str, Mapping], figures: Mapping[str, str]) -> list[dict]:
    """The answers of notebook 05 for ``summary.md``: per tuned plant its controller (gain with
    its sign, zeros), whether it meets its specification, and the C file, each
    ``{"label", "value", "figure"}``.

    Args:
        tuned: plant → its entry of ``05_root_locus_tuning.json`` ``tuned``.
        figures: plant → the PNG of its tracking simulation (default: the root loci figure).
    """
    rows = []
    for name, t in tuned.items():
        zeros = ", ".join(f"{z:.4g}" for z in t["zeros"])
        fig = figures.get(name, figures.get("", ""))
        s = t["spec"]
        spec = f"ζ ≥ {s['zeta_min']:g}, ts < {s['settling_s']:g} s" + (
            f", overshoot ≤ {s['overshoot_pct']:g} %" if s.get("overshoot_pct") is not None else ""
        )
        met = (
            "met"
            if t["meets_spec"]
            else "not met: " + "; ".join(t.get("violations") or ["see the tuner's message"])
        )
        rows += [
            {
                "label": f"controller ({name})",
                "value": f"Dc(z) = Kc·∏(z − zc)/(z − 1)², Kc = {t['gain']:.5g}, zeros {zeros}",
                "figure": fig,
            },
            {"label": f"specification ({name})", "value": f"{spec}: {met}", "figure": fig},
            {
                "label": f"C controller ({name})",
                "value": t["c_source"] or "none exported (the loop is not stable)",
                "figure": fig,
            },
        ]
    return rows
