"""Root-locus tuning of double-integrator controllers, and checks of published designs.

The controllers are the dissertation's type-2 structures (zero steady-state ramp error)

    one zero:   Dc(z) = Kc (z − zc) / (z − 1)²                 (Eq. 6.15)
    two zeros:  Dc(z) = Kc (z − zc1)(z − zc2) / (z − 1)²       (Eq. 7.13)

in a unity feedback loop with a discrete plant G(z). The dissertation reads Kc and the zeros
off MATLAB's interactive root-locus designer; python-control (like MATLAB) has no function
that returns "the gain and zeros meeting ζ and ts", so the search in :func:`tune` is written
here by hand. Every number it reports is recomputed with python-control by :func:`evaluate`
(``feedback``, ``poles``, ``step_response``/``step_info``, ``forced_response``).

Damping of a z-plane pole: ζ = −Re(s)/|s| with s = ln(z)/h, for every pole (a negative real
z-pole is an oscillation at the Nyquist frequency and gets ζ < 1; a pole at z = 0 gets ζ = 1).

Dissertation: §6.4.1 (Eq. 6.14–6.15), §7.5.1 (Eq. 7.12–7.14).
Used in: notebooks/05_root_locus_tuning.ipynb
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.signal import lfilter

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
    Used in: notebooks/05_root_locus_tuning.ipynb, kinesthetic.virtual_lab.ch6_multilink.
    """

    zeta_min: float = 0.707
    settling_s: float = 1.5
    overshoot_pct: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.zeta_min, (int, float)) and 0.0 < self.zeta_min < 1.0):
            raise ValueError(f"spec zeta_min={self.zeta_min!r}: expected a damping ratio in (0, 1)")
        if not (isinstance(self.settling_s, (int, float)) and math.isfinite(self.settling_s)
                and self.settling_s > 0):
            raise ValueError(f"spec settling_s={self.settling_s!r}: expected a positive time in s")
        if self.overshoot_pct is not None and not (
                isinstance(self.overshoot_pct, (int, float)) and self.overshoot_pct >= 0):
            raise ValueError(f"spec overshoot_pct={self.overshoot_pct!r}: expected None or a percentage >= 0")


def spec_from_dict(d: Mapping) -> Spec:
    """A :class:`Spec` from the notebook parameter ``spec`` ({zeta_min, settling_s[, overshoot_pct]}).

    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    allowed = {"zeta_min", "settling_s", "overshoot_pct"}
    if not isinstance(d, Mapping) or set(d) - allowed or not {"zeta_min", "settling_s"} <= set(d):
        raise ValueError(f"parameter spec={d!r}: expected a dict with keys zeta_min, settling_s "
                         f"and optionally overshoot_pct")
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
        raise ValueError(f"{name}: expected a discrete-time plant with a sample time dt > 0 (s), "
                         f"got dt={dt!r} (continuous plants must be discretised first, e.g. ct.c2d)")
    num, den = _polys(plant)
    if len(num) > len(den):
        raise ValueError(f"{name}: not proper (numerator degree {len(num) - 1} > denominator "
                         f"degree {len(den) - 1}); a sampled plant must be proper")
    return plant


def discrete_plant(num: Sequence[float], den: Sequence[float], dt: float,
                   name: str = "plant") -> ct.TransferFunction:
    """G(z) = num(z)/den(z) (coefficients highest power first), checked by :func:`check_plant`.

    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    num_a = np.atleast_1d(np.asarray(num, dtype=float))
    den_a = np.atleast_1d(np.asarray(den, dtype=float))
    if num_a.ndim != 1 or den_a.ndim != 1 or not (np.isfinite(num_a).all() and np.isfinite(den_a).all()):
        raise ValueError(f"{name}: num and den must be finite 1-D coefficient lists")
    if not np.any(den_a) or not np.any(num_a):
        raise ValueError(f"{name}: num and den must not be all zero")
    if not isinstance(dt, (int, float)) or isinstance(dt, bool) or not dt > 0:
        raise ValueError(f"{name}: dt={dt!r}: expected the sample time in s (> 0); "
                         f"continuous plants must be discretised first")
    num_a, den_a = np.trim_zeros(num_a, "f"), np.trim_zeros(den_a, "f")
    if len(num_a) > len(den_a):
        raise ValueError(f"{name}: not proper (numerator degree {len(num_a) - 1} > denominator "
                         f"degree {len(den_a) - 1})")
    return check_plant(ct.tf(num_a, den_a, float(dt)), name)


def plant_from_dict(d: Mapping, name: str = "plant") -> ct.TransferFunction:
    """G(z) from the notebook parameter form {"num": [...], "den": [...], "dt": h} (highest power first).

    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    if not isinstance(d, Mapping) or set(d) != {"num", "den", "dt"}:
        keys = sorted(d) if isinstance(d, Mapping) else type(d).__name__
        raise ValueError(f"{name}: expected a dict with exactly the keys num, den, dt (got {keys})")
    return discrete_plant(d["num"], d["den"], d["dt"], name)


def arx_plant(A: Sequence[float], B: Sequence[float], dt: float, name: str = "plant") -> ct.TransferFunction:
    """G(z) = B(z⁻¹)/A(z⁻¹) of an ARX model, A = [1, a1 … an], B = [b1 … bm] for z⁻¹ … z⁻ᵐ.

    Both polynomials are multiplied by z^max(n, m), so G is returned in positive powers of z.
    Dissertation: §3.3, Eq. (3.14); Eq. (7.10–7.11).
    Used in: notebooks/05_root_locus_tuning.ipynb, kinesthetic.virtual_lab.ch6_multilink.
    """
    a = [float(x) for x in A]
    b = [float(x) for x in B]
    if not a or abs(a[0] - 1.0) > 1e-12 or not b:
        raise ValueError(f"{name}: expected A = [1, a1, …] (leading 1) and a non-empty B = [b1, …]")
    n, m = len(a) - 1, len(b)
    order = max(n, m)
    return discrete_plant(b + [0.0] * (order - m), a + [0.0] * (order - n), dt, name)


def arx_coefficients(plant: ct.TransferFunction, name: str = "plant") -> tuple[list[float], list[float]]:
    """The inverse of :func:`arx_plant`: (A = [1, a1 … an], B = [b1 … bn]) of a strictly proper G(z).

    Raises:
        ValueError: the plant is not strictly proper (an ARX model has no direct feed-through).

    Dissertation: §7.5.1 Eq. (7.14).
    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    check_plant(plant, name)
    num, den = _polys(plant)
    if len(num) >= len(den):
        raise ValueError(f"{name}: biproper plant (numerator degree = denominator degree); an ARX "
                         f"model needs at least one sample of delay")
    a = (den / den[0]).tolist()
    b = np.concatenate([np.zeros(len(den) - 1 - len(num)), num / den[0]]).tolist()
    return a, b


def controller_tf(gain: float, zeros: Sequence[float], dt: float) -> ct.TransferFunction:
    """Dc(z) = gain · ∏(z − zc) / (z − 1)² (Eq. 6.15 with one zero, Eq. 7.13 with two).

    Dissertation: §6.4.1 Eq. (6.14), §7.5.1 Eq. (7.13).
    Used in: notebooks/05_root_locus_tuning.ipynb, kinesthetic.zplane.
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
    """True for poles off the positive real axis (complex, or real and negative).

    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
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


def _polys(sys: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    num = np.trim_zeros(np.asarray(sys.num[0][0], dtype=float), "f")
    den = np.trim_zeros(np.asarray(sys.den[0][0], dtype=float), "f")
    return (num if num.size else np.zeros(1)), den


def _structure_of(zeros: Sequence[float]) -> str:
    for name, n in STRUCTURES.items():
        if n == len(zeros):
            return name
    raise ValueError(f"zeros={list(zeros)!r}: expected 1 (one_zero) or 2 (two_zeros) controller zeros")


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


def evaluate(plant: ct.TransferFunction, gain: float, zeros: Sequence[float],
             spec: Spec | None = None) -> Design:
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
                info = ct.step_info(y, timepts=t, final_output=1.0,
                                    SettlingTimeThreshold=SETTLING_BAND)
                ts = float(info["SettlingTime"])
                os_pct = float(info["Overshoot"])
            except IndexError:  # response never reaches the rise-time limits (notes/control.md §1.5)
                ts = os_pct = math.nan
        ramp_y = np.squeeze(ct.forced_response(loop, timepts=t, inputs=t).outputs)
        ramp = float(t[-1] - ramp_y[-1])
        iae = float(np.abs(t - ramp_y).sum() * dt)
    meets, viol = None, ()
    if spec is not None:
        viol = _violations(stable, zmin, ts, os_pct, spec)
        meets = not viol
    return Design(structure, float(gain), zeros, dt, poles, zeta, zmin, pmax, stable,
                  ts, os_pct, ramp, iae, meets, viol)


def step_modes(plant: ct.TransferFunction, gain: float,
               zeros: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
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
    n, d = _loop_polys(plant, np.asarray(zeros, dtype=float))
    num, den = float(gain) * n, d + float(gain) * n
    poles = np.sort_complex(np.roots(den))
    return poles, np.polyval(num, poles) / (np.polyval(np.polyder(den), poles) * (poles - 1.0))


def mode_amplitudes(poles: np.ndarray, coeffs: np.ndarray) -> np.ndarray:
    """Peak size of each mode in the step response: |c| for a real pole, 2|c| for each member of a
    conjugate pair (the amplitude of the real oscillation it makes with its partner)."""
    p = np.asarray(poles, dtype=complex)
    return np.abs(np.asarray(coeffs)) * np.where(np.abs(p.imag) > _POS_REAL_TOL * np.maximum(1.0, np.abs(p)), 2.0, 1.0)


def check_on_full_model(full: ct.TransferFunction, gain: float, zeros: Sequence[float], spec: Spec, *,
                        tuned_on: ct.TransferFunction | None = None, negligible: float = 0.01) -> dict:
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

    Used in: notebooks/05_root_locus_tuning.ipynb.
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
    out = {"stable": d.stable, "max_abs_pole": d.max_abs_pole,
           "poles": [[float(p.real), float(p.imag)] for p in poles], "zeta": zeta.tolist(),
           "mode_amplitude": amp.tolist(), "dominant": dominant.tolist(), "negligible_amplitude": negligible,
           "zeta_dominant": zeta_dom if d.stable else math.nan, "zeta_min_all": d.zeta_min,
           "settling_s": d.settling_s, "overshoot_pct": d.overshoot_pct, "ramp_error": d.ramp_error,
           "meets_spec": not viol, "violations": viol}
    if tuned_on is not None:
        r = evaluate(tuned_on, gain, zeros, spec)
        out["pole_shift_max"] = float(max(np.abs(poles - p).min() for p in r.poles))
        out["step_max_difference"] = math.nan
        if d.stable and r.stable:
            t = np.arange(record_samples(max(d.max_abs_pole, r.max_abs_pole), d.dt, spec.settling_s)) * d.dt
            y = [np.squeeze(ct.step_response(ct.feedback(controller_tf(gain, zeros, d.dt) * g, 1), timepts=t).outputs)
                 for g in (full, tuned_on)]
            out["step_max_difference"] = float(np.abs(y[0] - y[1]).max())
        with warnings.catch_warnings():  # python-control's note that it falls back to its 'frd' method
            warnings.filterwarnings("ignore", message="stability_margins: Falling back", category=UserWarning)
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
    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    check_plant(plant)
    out = {}
    for key, k in (("printed", float(gain)), ("gain_times_h", float(gain) * float(plant.dt))):
        d = evaluate(plant, k, zeros)
        out[key] = {"gain": k, "zeros": list(d.zeros), "poles": d.to_dict()["poles"],
                    "max_abs_pole": d.max_abs_pole, "zeta": d.to_dict()["zeta"],
                    "zeta_min": d.zeta_min, "stable": d.stable,
                    "settling_s": d.settling_s, "overshoot_pct": d.overshoot_pct}
    res = out["printed"]
    res["gain_times_h"] = out["gain_times_h"]
    return res


# --------------------------------------------------------------------------------------
# vectorised screening along the root locus (hand-written, numpy)
# --------------------------------------------------------------------------------------
def _loop_polys(plant: ct.TransferFunction, zeros: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """N(z), D(z) of L0 = ∏(z − zc)/(z − 1)² · G, padded to the same length."""
    num, den = _polys(plant)
    n = np.polymul(num, np.poly(zeros))
    d = np.polymul(den, [1.0, -2.0, 1.0])
    return np.concatenate([np.zeros(len(d) - len(n)), n]), d


def closed_loop_poles(plant: ct.TransferFunction, zeros: Sequence[float],
                      gains: Sequence[float] | np.ndarray) -> np.ndarray:
    """Roots of D(z) + K·N(z) for each gain K (rows), by batched companion-matrix eigenvalues."""
    n, d = _loop_polys(plant, np.asarray(zeros, dtype=float))
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    char = d[None, :] + k[:, None] * n[None, :]
    lead = char[:, :1]
    if np.any(lead == 0):
        raise ValueError("closed-loop characteristic polynomial loses degree at one of the gains")
    coef = char[:, 1:] / lead
    deg = coef.shape[1]
    comp = np.zeros((len(k), deg, deg))
    comp[:, 0, :] = -coef
    if deg > 1:
        comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    return np.linalg.eigvals(comp)


def gain_scan(plant: ct.TransferFunction, zeros: Sequence[float],
              gains: Sequence[float] | np.ndarray) -> dict[str, np.ndarray]:
    """Along the root locus of a fixed zero set: max |pole| and worst ζ for each gain.

    Returns:
        {gains, poles (n_gains × n), max_abs_pole, zeta_min}.

    Dissertation: §6.4.1, §7.5.1 (root locus).
    Used in: notebooks/05_root_locus_tuning.ipynb.
    """
    check_plant(plant)
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    p = closed_loop_poles(plant, zeros, k)
    return {"gains": k, "poles": p, "max_abs_pole": np.abs(p).max(axis=1),
            "zeta_min": worst_zeta(p, float(plant.dt))}


def default_gains(plant: ct.TransferFunction, n: int = 241, decades: tuple[float, float] = (-5.0, 2.0)) -> np.ndarray:
    """Log-spaced Kc scaled by the plant's high-frequency gain (leading numerator coefficient)."""
    num, _ = _polys(plant)
    return np.logspace(decades[0], decades[1], n) / abs(num[0])


def stable_gain_intervals(plant: ct.TransferFunction, zeros: Sequence[float],
                          gains: np.ndarray | None = None, tol: float = 1e-6) -> list[tuple[float, float]]:
    """Intervals of Kc > 0 for which the loop is stable, edges refined by bisection (rel. tol).

    Dissertation: §6.4.1, §7.5.1 (root locus).
    Used in: notebooks/05_root_locus_tuning.ipynb.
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


def gains_at_zeta(plant: ct.TransferFunction, zeros: Sequence[float], zeta: float,
                  gains: np.ndarray | None = None, tol: float = 1e-6) -> list[float]:
    """Gains along the root locus of a fixed zero set where the worst ζ crosses ``zeta`` while
    the loop is stable — what one reads off a root-locus designer at the ζ contour. Crossings
    are bracketed on a log gain grid and refined by bisection (relative ``tol``).
    Dissertation: §6.4.1, §7.5.1 (ζ = 0.707 on the root locus).
    Used in: notebooks/05_root_locus_tuning.ipynb.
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


def _step_screen(n: np.ndarray, d: np.ndarray, gain: float, samples: int,
                 dt: float) -> tuple[float, float, float]:
    """Settling time (s, 2 % band, counted as step_info does), overshoot (%) and ∫|ramp error| dt
    of K·N/(D + K·N), by ``scipy.signal.lfilter``."""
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


@dataclass
class TuningResult:
    """Outcome of :func:`tune`.

    ``best`` is the design meeting the spec with the smallest integral of |ramp error| (the
    loop's purpose is ramp tracking; this also penalises slow pole–zero dipoles), or — when ``feasible`` is False — the closest design (see :func:`tune`).
    ``feasible_region`` lists (zeros, Kc_min, Kc_max, ts_best) for each screened zero set (grid
    and refinement) with at least one screened gain meeting the spec. ``full_check`` is
    :func:`check_on_full_model` of ``best`` when :func:`tune` was given ``also_on``.
    """

    best: Design
    feasible: bool
    message: str
    spec: Spec
    n_screened: int
    feasible_region: list = field(default_factory=list)
    full_check: dict | None = None


def _rank_key(stable: bool, zmin: float, ts_s: float, os_pct: float, iae: float, pmax: float,
              spec: Spec, full_short: float = 0.0) -> tuple:
    """Lexicographic rank: stability, ζ shortfall, settling excess, overshoot excess, shortfall on
    the full model (:func:`_full_shortfall`, 0 without one), then the integral of |ramp error| and
    the settling time."""
    if not stable:
        return (1, pmax, 0.0, 0.0, 0.0, 0.0, 0.0)
    z_short = max(0.0, spec.zeta_min - zmin)
    ts_ex = max(0.0, ts_s - spec.settling_s) / spec.settling_s if math.isfinite(ts_s) else math.inf
    if ts_s >= spec.settling_s and ts_ex == 0.0:
        ts_ex = 1e-9  # ts == bound: not met (strict <)
    os_ex = 0.0 if spec.overshoot_pct is None else max(0.0, os_pct - spec.overshoot_pct)
    return (0, z_short, ts_ex, os_ex, full_short, iae, ts_s)


def _full_shortfall(full: ct.TransferFunction, zeros: Sequence[float], gain: float, spec: Spec,
                    negligible: float) -> float:
    """How far Kc·∏(z − zc)/(z − 1)² misses ``spec`` on ``full`` as :func:`check_on_full_model` judges
    it (ζ of the dominant poles, 2 % settling, overshoot), by numpy/lfilter: 0 when met, inf when
    unstable, else ζ shortfall + relative settling excess + overshoot excess (%/100)."""
    n, d = _loop_polys(full, np.asarray(zeros, dtype=float))
    num, den = gain * n, d + gain * n
    p = np.roots(den)
    pmax = float(np.abs(p).max())
    if not pmax < 1.0:
        return math.inf
    dt = float(full.dt)
    amp = mode_amplitudes(p, np.polyval(num, p) / (np.polyval(np.polyder(den), p) * (p - 1.0)))
    sel = oscillatory(p) & (amp >= negligible)
    zdom = float(pole_zetas(p[sel], dt).min()) if sel.any() else 1.0
    ts, os_pct, _ = _step_screen(n, d, gain, record_samples(pmax, dt, spec.settling_s), dt)
    if not math.isfinite(ts):
        return math.inf
    short = max(0.0, spec.zeta_min - zdom) + max(0.0, ts - spec.settling_s) / spec.settling_s
    short += 1e-9 if ts >= spec.settling_s else 0.0
    if spec.overshoot_pct is not None:
        short += max(0.0, os_pct - spec.overshoot_pct) / 100.0
    return short


def tune(plant: ct.TransferFunction, structure: str, spec: Spec, *,
         zero_range: tuple[float, float] = (-0.5, 0.99), n_zeros: int | None = None,
         n_gains: int = 121, refine_rounds: int = 3, also_on: ct.TransferFunction | None = None,
         negligible: float = 0.01) -> TuningResult:
    """Search Kc and the controller zero(s) for a design meeting ``spec``.

    Method (deterministic, no random numbers):
      1. grid of real zeros: ``n_zeros`` points evenly over ``zero_range`` (for two zeros all
         pairs zc1 ≤ zc2 of the grid);
      2. for each zero set, a log-spaced scan of ``n_gains`` gains over seven decades scaled by
         the plant's high-frequency gain: closed-loop poles by batched eigenvalues, ζ of every
         oscillatory pole from s = ln(z)/h; for the stable gains with ζ ≥ ζ_min, step and
         ramp responses by ``scipy.signal.lfilter`` give the 2 % settling time, overshoot
         and ∫|ramp error| dt;
      3. all screened points are ranked lexicographically (stable; ζ shortfall; settling-time
         excess; overshoot excess; with ``also_on``, the shortfall on that full model of the
         points that meet the spec on ``plant`` — ζ of its dominant poles, settling time and
         overshoot as :func:`check_on_full_model` counts them; then smallest ∫|ramp error| dt,
         then settling time) — so
         among the designs that meet the spec the best tracks a ramp best, and otherwise the
         closest one violates the spec least in that order;
      4. local refinement around the best point: a 5-point grid per zero (± one grid step)
         and per gain (± one gain step, log), halving the steps, ``refine_rounds`` times;
      5. the best candidates are re-checked with python-control (:func:`evaluate`, and
         :func:`check_on_full_model` with ``also_on``); the first that meets the spec (on
         both models with ``also_on``) is returned. If none does, the best-ranked one is returned with
         ``feasible=False`` and a message saying no design of this structure meets the spec.

    Args:
        plant: discrete G(z).
        structure: "one_zero" or "two_zeros".
        spec: the specification; ``spec.settling_s`` must span at least two samples.
        zero_range: interval searched for each controller zero.
        n_zeros: zero grid size (default 150 for one zero, 36 for two).
        n_gains: gains per zero set.
        refine_rounds: refinement rounds (0 for none).
        also_on: optional full model G(z) of which ``plant`` is a reduction (§6.3); the design
            must then meet the spec on it too (tuned on G', checked on G inside the search).
        negligible: with ``also_on``, mode amplitude below which a full-model pole is not
            dominant (see :func:`check_on_full_model`).
    Returns:
        :class:`TuningResult`.
    Raises:
        ValueError: unknown structure, spec not a :class:`Spec`, settling time < 2 samples,
        bad plant (see :func:`check_plant`).

    Dissertation: §6.4.1, §7.5.1.
    Used in: notebooks/05_root_locus_tuning.ipynb, kinesthetic.virtual_lab.ch6_multilink.
    """
    check_plant(plant)
    if structure not in STRUCTURES:
        raise ValueError(f"structure={structure!r}: expected one of {sorted(STRUCTURES)}")
    if not isinstance(spec, Spec):
        raise ValueError(f"spec={spec!r}: expected a kinesthetic.tuning.Spec")
    dt = float(plant.dt)
    if spec.settling_s < 2 * dt:
        raise ValueError(f"spec settling_s={spec.settling_s} s is shorter than two samples "
                         f"(2·dt = {2 * dt:g} s) of the plant")
    lo_z, hi_z = zero_range
    if not (-1.0 <= lo_z < hi_z <= 1.0):
        raise ValueError(f"zero_range={zero_range!r}: expected lo < hi within [-1, 1]")
    if also_on is not None:
        check_plant(also_on, "also_on (full model)")
        if abs(float(also_on.dt) - dt) > 1e-9 * dt:
            raise ValueError(f"also_on: sample time {also_on.dt} s differs from the plant's {dt} s")
    nz = STRUCTURES[structure]
    n_zeros = n_zeros or (150 if nz == 1 else 36)
    grid = np.linspace(lo_z, hi_z, n_zeros)
    zsets = [(z,) for z in grid] if nz == 1 else [(grid[i], grid[j]) for i in range(n_zeros)
                                                   for j in range(i, n_zeros)]
    gains = default_gains(plant, n_gains)
    samples = record_samples(0.0, dt, spec.settling_s)

    points: dict[tuple, tuple] = {}

    def screen(zs: tuple[float, ...], ks: np.ndarray) -> None:
        sc = gain_scan(plant, zs, ks)
        n, d = _loop_polys(plant, np.asarray(zs))
        for k, pmax, zmin in zip(ks, sc["max_abs_pole"], sc["zeta_min"]):
            key = (tuple(float(z) for z in zs), float(k))
            if key in points:
                continue
            stable = pmax < 1.0
            ts = os_ = iae = math.inf
            if stable and zmin >= spec.zeta_min:
                n_s = record_samples(pmax, dt, spec.settling_s)
                ts, os_, iae = _step_screen(n, d, k, max(n_s, samples), dt)
            rank = _rank_key(stable, zmin, ts, os_, iae, pmax, spec)
            if also_on is not None and rank[:4] == (0, 0.0, 0.0, 0.0):
                rank = _rank_key(stable, zmin, ts, os_, iae, pmax, spec,
                                 _full_shortfall(also_on, zs, float(k), spec, negligible))
            points[key] = rank

    for zs in zsets:
        screen(zs, gains)
    n_grid = len(points)

    # local refinement around the best point
    best_key = min(points, key=points.get)
    zstep = grid[1] - grid[0]
    kstep = math.log(gains[1] / gains[0])
    for _ in range(refine_rounds):
        zs0, k0 = best_key
        offs = np.linspace(-1.0, 1.0, 5)
        zcands = [np.clip(z + offs * zstep, lo_z, hi_z) for z in zs0]
        ks = k0 * np.exp(offs * kstep)
        if nz == 1:
            for z in zcands[0]:
                screen((z,), ks)
        else:
            for z1 in zcands[0]:
                for z2 in zcands[1]:
                    screen((min(z1, z2), max(z1, z2)), ks)
        best_key = min(points, key=points.get)
        zstep, kstep = zstep / 2.0, kstep / 2.0

    region = _region(points)
    ranked = sorted(points, key=points.get)[:25]
    first = first_chk = None
    for zs, k in ranked:
        d = evaluate(plant, k, zs, spec)
        chk = None if also_on is None else check_on_full_model(also_on, k, zs, spec, tuned_on=plant,
                                                               negligible=negligible)
        if first is None:
            first, first_chk = d, chk
        if d.meets_spec and (chk is None or chk["meets_spec"]):
            msg = (f"{structure}: Kc = {d.gain:.5g}, zeros = {np.round(d.zeros, 4).tolist()} meets "
                   f"zeta >= {spec.zeta_min} (worst {d.zeta_min:.3f}), ts = {d.settling_s:.3g} s "
                   f"< {spec.settling_s} s, overshoot {d.overshoot_pct:.3g} %")
            if chk is not None:
                msg += (f"; on the full model too (dominant zeta {chk['zeta_dominant']:.3f}, "
                        f"ts = {chk['settling_s']:.3g} s)")
            return TuningResult(d, True, msg, spec, len(points), region, chk)
    where = "" if also_on is None else " on both the model and the full model"
    viol = list(first.violations) + ([] if first_chk is None or first_chk["meets_spec"] else
                                     [f"full model: {v}" for v in first_chk["violations"]])
    msg = (f"no design of the structure {structure} meets the specification{where} (zeta >= {spec.zeta_min}, "
           f"ts < {spec.settling_s} s" + (f", overshoot <= {spec.overshoot_pct} %" if spec.overshoot_pct
                                            is not None else "")
           + f") on the {n_grid} grid points searched; closest: Kc = {first.gain:.5g}, zeros = "
           f"{np.round(first.zeros, 4).tolist()}, violating: {'; '.join(viol)}")
    return TuningResult(first, False, msg, spec, len(points), region, first_chk)


def _region(points: Mapping[tuple, tuple]) -> list:
    """Per zero set: (zeros, smallest and largest screened Kc meeting the spec — on both models with
    ``also_on`` — and the shortest ts)."""
    acc: dict[tuple, list] = {}
    for (zs, k), key in points.items():
        if key[:5] == (0, 0.0, 0.0, 0.0, 0.0) and math.isfinite(key[6]):
            a = acc.setdefault(zs, [k, k, key[6]])
            a[0], a[1], a[2] = min(a[0], k), max(a[1], k), min(a[2], key[6])
    return [(list(zs), v[0], v[1], v[2]) for zs, v in sorted(acc.items())]
