"""Calibration of the Ch. 7 soft finger's unpublished parameters, once, against the printed ARX.

Two stages, each with what it pins:
1. statics (horizontal mount, curling down, free space): the segment stiffness from the
   deflated finger's rest pose — its tip hangs 0.057 − 0.0358 = 0.0212 m below its base
   (§7.5.3, the §5.3.2 setup; the sag is gravity's on a finger cast straight) — and the moment
   per kPa from the full bend, 135° at 50 kPa (the assumption of
   :class:`kinesthetic.sim.plants.static_map.FingerGeometry`). The mass is physical (density ×
   volume, :class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics`): the p → y record cannot
   separate it from the stiffness (only their ratio, the sag, enters), so it sets the scale.
2. dynamics (the Ch. 7 mount, 30° below horizontal, curling down, §7.5.2): the segment damping,
   the regulator lag, the sensor gain and offset so that the finger's reading on the biased
   PRBS of Eq. (7.6) (27.5 ± 19 kPa, flip probability 0.5, h = 0.15 s) matches the output of the
   printed ARX (7.10)–(7.11) driven by the same input, from rest (:func:`fit_dynamics`).
   scipy.optimize.least_squares on the log finger lag (damping/stiffness) and log regulator lag,
   with the gain and offset solved linearly inside the residual (variable projection), from two
   starts (:data:`STARTS`: the two lags in either order are different local optima, because the
   chain's gravity-coupled modes are not one first-order lag); the lower cost is kept and both
   are printed. ``mujoco.sysid`` was not used: it needs absl-py, which the wheel's
   optional extra brings and ``environment.txt`` does not, and its residuals are MuJoCo sensor
   records, whereas the target here is another model's output; two nonlinear parameters do not
   need it.

:func:`compare_to_printed` identifies an ARX(2, 2) (:func:`kinesthetic.ident.sysid.fit_arx`, with an
intercept) from the calibrated finger on a fresh PRBS and sets it beside (7.10)–(7.11): DC gain,
poles, zero, fit %, step and frequency responses.

Reproduce the constants of :mod:`kinesthetic.sim.plants.soft_finger`:
``python -m kinesthetic.sim.plants.soft_finger_calibration`` (seed :data:`SEED`).

Dissertation: §7.4, Eq. (7.6), (7.10)–(7.11); §7.5.2–7.5.3.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq, least_squares
from scipy.signal import lfilter

from kinesthetic.ident.sysid import arx_dcgain, fit_arx, fit_percent, prbs
from kinesthetic.ledger import paper
from kinesthetic.sim.plants.mujoco_finger import CURLS
from kinesthetic.sim.plants.soft_finger import SEGMENT_STIFFNESS_NM_RAD, SoftFinger

__all__ = [
    "SEED",
    "calibrate",
    "compare_to_printed",
    "fit_dynamics",
    "printed_response",
    "static_anchors",
]

SEED = 7
N_FIT = 300  # PRBS samples of the fit (45 s)
N_CHECK = 400  # PRBS samples of the comparison (60 s)
#: starts (finger lag b/k, regulator lag) [s] of the fit: both orderings, the lower cost is kept
STARTS = ((0.1, 0.04), (0.04, 0.1))
DIFF_STEP = 1e-3  # relative finite-difference step of the Jacobian (on the log parameters)
FULL_BEND_RAD = 0.75 * math.pi  # 135° at 50 kPa: the FingerGeometry assumption
REST_DROP_M = paper.value("ch5.base_height_m") - paper.value("ch5.tip_height_m")
PRINTED_A = tuple(paper.value("ch7.A"))
PRINTED_B = tuple(paper.value("ch7.B"))


def _input(n: int, seed: int) -> np.ndarray:
    """The biased PRBS of Eq. (7.6): p_bias ± p_b kPa, flip probability 0.5."""
    bias, amp = paper.value("ch7.prbs_bias_kpa"), paper.value("ch7.prbs_amplitude_kpa")
    return prbs(n, bias, amp, 0.5, np.random.default_rng(seed))


def printed_response(p: np.ndarray) -> np.ndarray:
    """Output of the printed ARX (7.10)–(7.11) for the input p from rest: len(p) + 1 samples,
    y[0] = 0 read before p[0] acts (y(k) = −a1 y(k−1) − a2 y(k−2) + b1 p(k−1) + b2 p(k−2))."""
    return lfilter(np.concatenate([[0.0], PRINTED_B]), PRINTED_A, np.append(p, 0.0))


def _record(p: np.ndarray, **physics: Any) -> np.ndarray:
    """Noise-free curvature κ [1/m] of the finger at rest then driven by p (len(p) + 1 samples)."""
    f = SoftFinger(
        "free", noise_std_kohm=0.0, sensor_gain_kohm_m=1.0, sensor_offset_kohm=0.0, **physics
    )
    kappa = [f.reset()]
    kappa += [f.step(float(x)) for x in p]
    return np.asarray(kappa)


def _records(p: np.ndarray, physics: list[dict[str, float]]) -> np.ndarray:
    """:func:`_record` for each parameter set, in turn: shape (len(physics), len(p) + 1)."""
    return np.stack([_record(p, **ph) for ph in physics])


def _static(p: float, **physics: Any) -> SoftFinger:
    """The finger settled at constant p (free space, p applied from the start of the settling)."""
    f = SoftFinger("free", noise_std_kohm=0.0, settle_s=0.0, **physics)
    f.reset()
    for _ in range(round(4.0 / f.dt)):
        f.step(p)
    return f


def static_anchors() -> dict[str, float]:
    """Stage 1: segment stiffness from the rest drop, moment per kPa from the full bend.

    Returns:
        segment_stiffness_nm_rad, moment_per_kpa_nm.
    Dissertation: §7.5.3 (rest pose), §5.3.2.
    """
    flat = {"mount_pitch_deg": 0.0, "segment_damping_nms_rad": 0.002, "regulator_tau_s": 0.02}

    def drop(k: float) -> float:
        f = _static(0.0, segment_stiffness_nm_rad=k, **flat)
        return f.truth["base_xyz_m"][2] - f.truth["tip_xyz_m"][2] - REST_DROP_M

    k = brentq(drop, 0.005, 0.5, xtol=1e-6)

    def bend(m: float) -> float:
        f = _static(50.0, segment_stiffness_nm_rad=k, moment_per_kpa_nm=m, **flat)
        return sum(f.truth["joint_angles_rad"]) - FULL_BEND_RAD

    m = brentq(bend, 1e-5, 1e-2, xtol=1e-9)
    return {"segment_stiffness_nm_rad": float(k), "moment_per_kpa_nm": float(m)}


def fit_dynamics(
    p: np.ndarray,
    target: np.ndarray,
    *,
    fit_stiffness: bool = False,
    starts: tuple[tuple[float, ...], ...] = STARTS,
    bounds: tuple[tuple[float, ...], tuple[float, ...]] | None = None,
    skip: int = 0,
    tol: float = 1e-8,
    max_nfev: int | None = None,
    records: Callable[[np.ndarray, list[dict[str, float]]], np.ndarray] | None = None,
    **statics: float,
) -> dict[str, Any]:
    """Stage 2 on any record from rest: lags, gain and offset so the reading follows ``target``.

    Args:
        p: commanded pressures [kPa], one per sample.
        target: the reading to match [kΩ], len(p) + 1 samples, target[0] at rest before p[0].
        fit_stiffness: also fit the segment stiffness (a third nonlinear parameter, started at
            the given or shipped value): it enters the reading through the gravity sag, which
            the mass fixes (the twin of :mod:`kinesthetic.sim.twin`).
        starts: (finger lag, regulator lag[, stiffness]) [s, s, N·m/rad] of each start; the
            stiffness defaults to the given or shipped value.
        bounds: ``(lower, upper)`` of (finger lag, regulator lag[, stiffness]) [s, s, N·m/rad];
            None: unbounded (the shipped calibration).
        skip: leading samples left out of the residual (an initial transient the record's own
            history, not the model, explains).
        tol, max_nfev: ``ftol`` = ``xtol`` = ``gtol`` and ``max_nfev`` of
            scipy.optimize.least_squares per start (1e-8 and None: its defaults).
        records: the simulator of a batch of parameter sets, ``(p, [physics, …])`` → κ of
            shape (runs, len(p) + 1) (default: :func:`_record` per set, in turn; the twin passes
            :func:`kinesthetic.sim.twin_rollout.free_records`). The residual is one run, the
            finite-difference Jacobian (least_squares' '2-point' rule) one batch.
        **statics: the stage-1 values (``segment_stiffness_nm_rad``, ``moment_per_kpa_nm``) and
            any other fixed :class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics` field.
    Returns:
        segment_stiffness_nm_rad (the fitted or the fixed value), segment_damping_nms_rad,
        regulator_tau_s, sensor_offset_kohm, sensor_gain_kohm_m (signed: negative for a reading
        that falls as the finger curls), fit_percent (on ``target[skip:]``), local_optima
        ((finger lag, regulator lag[, stiffness], cost) per start), evaluations (of the
        residual), simulations (of the finger, the finite-difference Jacobians' included).
    Dissertation: §7.4.
    """
    p, target = np.asarray(p, float), np.asarray(target, float)
    if target.shape != (len(p) + 1,):
        raise ValueError(
            f"fit_dynamics: target has {target.size} samples; expected len(p) + 1 = {len(p) + 1}"
        )
    k0 = statics.pop("segment_stiffness_nm_rad", SEGMENT_STIFFNESS_NM_RAD)
    simulate = records if records is not None else _records
    sims = [0]

    def physics(x: np.ndarray) -> dict[str, float]:
        tau_f, tau_r, k = (*np.exp(x[:2]), math.exp(x[2]) if fit_stiffness else k0)
        return {
            **statics,
            "segment_stiffness_nm_rad": k,
            "segment_damping_nms_rad": k * tau_f,
            "regulator_tau_s": tau_r,
        }

    def project_all(xs: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
        sims[0] += len(xs)
        out = []
        for kappa in simulate(p, [physics(x) for x in xs]):
            X = np.column_stack([np.ones_like(kappa), kappa])[skip:]
            coef, *_ = np.linalg.lstsq(X, target[skip:], rcond=None)
            out.append((coef, X @ coef - target[skip:]))
        return out

    last: dict[bytes, np.ndarray] = {}  # the residual at the latest point (the Jacobian's f0)

    def residual(x: np.ndarray) -> np.ndarray:
        (r,) = [res for _, res in project_all([x])]
        last.clear()
        last[x.tobytes()] = r
        return r

    lo, hi = (np.log(bounds[0]), np.log(bounds[1])) if bounds is not None else (-np.inf, np.inf)

    def jacobian(x: np.ndarray) -> np.ndarray:
        """least_squares' '2-point' rule (relative step DIFF_STEP, turned back inside the
        bounds), its columns simulated as one batch."""
        h = DIFF_STEP * np.where(x >= 0, 1.0, -1.0) * np.maximum(1.0, np.abs(x))
        h = np.where((x + h < lo) | (x + h > hi), -h, h)
        xs = [x + np.eye(x.size)[i] * h[i] for i in range(x.size)]
        f0 = last.get(x.tobytes())
        res = [r for _, r in project_all(xs + ([x] if f0 is None else []))]
        f0 = res.pop() if f0 is None else f0
        return np.column_stack(
            [(r - f0) / (xi[i] - x[i]) for i, (r, xi) in enumerate(zip(res, xs))]
        )

    extra = {"bounds": (lo, hi)} if bounds is not None else {}
    starts = [(*x0, k0) if fit_stiffness and len(x0) == 2 else x0 for x0 in starts]
    sols = [
        least_squares(
            residual,
            np.log(x0),
            jac=jacobian,
            ftol=tol,
            xtol=tol,
            gtol=tol,
            max_nfev=max_nfev,
            **extra,
        )
        for x0 in starts
    ]
    sol = min(sols, key=lambda s: s.cost)
    ((coef, res),) = project_all([sol.x])
    tau_f, tau_r = np.exp(sol.x[:2])
    k = math.exp(sol.x[2]) if fit_stiffness else k0
    return {
        "segment_stiffness_nm_rad": float(k),
        "segment_damping_nms_rad": float(k * tau_f),
        "regulator_tau_s": float(tau_r),
        "sensor_offset_kohm": float(coef[0]),
        "sensor_gain_kohm_m": float(coef[1]),
        "fit_percent": fit_percent(target[skip:], target[skip:] + res),
        "local_optima": [(*(float(v) for v in np.exp(s.x)), float(s.cost)) for s in sols],
        "evaluations": int(sum(s.nfev for s in sols)),
        "simulations": sims[0],
    }


def calibrate(seed: int = SEED, n: int = N_FIT) -> dict[str, Any]:
    """Both stages against the printed ARX; the fitted values, fit %, local optima, wall time.

    Dissertation: §7.4, Eq. (7.6), (7.10)–(7.11).
    """
    t0 = time.perf_counter()
    statics = static_anchors()
    p = _input(n, seed)
    fit = fit_dynamics(p, printed_response(p), **statics)
    return {**statics, **fit, "wall_s": time.perf_counter() - t0}


def _freq(A: np.ndarray, B: np.ndarray, f_hz: np.ndarray, h: float) -> np.ndarray:
    z1 = np.exp(-2j * np.pi * f_hz * h)  # z⁻¹ on the unit circle
    num = sum(b * z1 ** (i + 1) for i, b in enumerate(B))
    den = sum(a * z1**i for i, a in enumerate(A))
    return num / den


def _step(A: np.ndarray, B: np.ndarray, n: int = 12) -> np.ndarray:
    """Unit-step response y(0) … y(n−1) of an ARX model (y(0) = 0: the step acts from k = 0)."""
    return lfilter(np.concatenate([[0.0], B]), A, np.ones(n))


def compare_to_printed(seed: int = SEED + 1, n: int = N_CHECK, **physics: Any) -> dict[str, Any]:
    """The calibrated finger (or one with ``physics`` overrides, noise-free) on a fresh PRBS of
    Eq. (7.6), against (7.10)–(7.11).

    Returns:
        dict with ``A``, ``B`` (the identified ARX(2, 2)), ``intercept``, ``dcgain`` and
        ``dcgain_printed`` [kΩ/kPa], ``poles``/``poles_printed`` ((re, im) pairs),
        ``dominant_pole``/``dominant_pole_printed`` (the largest |z|), ``zero``/``zero_printed``,
        ``fit_printed_percent`` (the printed model's simulated output against the finger's
        reading, intercept removed), ``fit_identified_percent``, ``step``/``step_printed``
        (unit-step responses, 12 samples), ``freq_hz``, ``gain_db``/``gain_db_printed`` and
        ``phase_deg``/``phase_deg_printed``.
    Dissertation: §7.4, Eq. (7.10)–(7.11).
    """
    p = _input(n, seed)
    f = SoftFinger("free", noise_std_kohm=0.0, **physics)
    y = np.asarray([f.reset()] + [f.step(float(x)) for x in p])
    u = np.concatenate([p, [p[-1]]])  # y[k] is read before u[k] acts
    model = fit_arx(y, u, 2, 2, 1, f.dt, intercept=True)
    A, B = np.asarray(model.A), np.asarray(model.B)
    Ap, Bp = np.asarray(PRINTED_A), np.asarray(PRINTED_B)
    rest = float(y[0])
    y_printed = printed_response(p) + rest
    sim = model.simulate(u, y[:2])
    freq = np.array([0.05, 0.2, 0.5, 1.0, 2.0, 3.0])
    G, Gp = _freq(A, B, freq, f.dt), _freq(Ap, Bp, freq, f.dt)
    sign = float(np.sign(arx_dcgain(A, B)))
    return {
        "A": A.tolist(),
        "B": B.tolist(),
        "intercept": float(model.intercept),
        "dcgain": arx_dcgain(A, B),
        "dcgain_printed": arx_dcgain(Ap, Bp),
        "poles": [[float(z.real), float(z.imag)] for z in np.roots(A)],
        "poles_printed": [[float(z.real), float(z.imag)] for z in np.roots(Ap)],
        "dominant_pole": float(np.max(np.abs(np.roots(A)))),
        "dominant_pole_printed": float(np.max(np.abs(np.roots(Ap)))),
        "zero": float(-B[1] / B[0]),
        "zero_printed": float(-Bp[1] / Bp[0]),
        "fit_printed_percent": fit_percent(y, rest + sign * (y_printed - rest)),
        "fit_identified_percent": fit_percent(y, sim, skip=2),
        "step": _step(A, B).tolist(),
        "step_printed": _step(Ap, Bp).tolist(),
        "freq_hz": freq.tolist(),
        "gain_db": (20 * np.log10(np.abs(G))).tolist(),
        "gain_db_printed": (20 * np.log10(np.abs(Gp))).tolist(),
        "phase_deg": np.degrees(np.unwrap(np.angle(sign * G))).tolist(),
        "phase_deg_printed": np.degrees(np.unwrap(np.angle(Gp))).tolist(),
    }


def main() -> None:
    """Print the calibration (stage 1 and 2) and its comparison with (7.10)–(7.11)."""
    fit = calibrate()
    print(
        f"calibration (seed {SEED}, {N_FIT}-sample PRBS, {fit['evaluations']} evaluations, "
        f"{fit['wall_s']:.1f} s wall):"
    )
    for key in (
        "segment_stiffness_nm_rad",
        "moment_per_kpa_nm",
        "segment_damping_nms_rad",
        "regulator_tau_s",
        "sensor_gain_kohm_m",
        "sensor_offset_kohm",
    ):
        print(f"  {key:26s} = {fit[key]:.6g}")
    print(f"  fit to the printed ARX output on the fit record: {fit['fit_percent']:.2f} %")
    for tau_f, tau_r, cost in fit["local_optima"]:
        print(
            f"  local optimum: finger lag {tau_f:.4f} s, regulator lag {tau_r:.4f} s, cost {cost:.1f}"
        )
    skip = ("fit_percent", "local_optima", "evaluations", "simulations", "wall_s")
    overrides = {k: v for k, v in fit.items() if k not in skip}
    rest = {curl: SoftFinger(curl=curl, noise_std_kohm=0.0, **overrides).reset() for curl in CURLS}
    print("  reading at rest (p = 0): " + ", ".join(f"{k} {v:.1f} kΩ" for k, v in rest.items()))
    c = compare_to_printed(**overrides)
    print(f"check on a fresh PRBS (seed {SEED + 1}, {N_CHECK} samples), identified vs printed:")
    print(f"  A = {np.round(c['A'], 4).tolist()}  vs {list(PRINTED_A)}")
    print(f"  B = {np.round(c['B'], 4).tolist()}  vs {list(PRINTED_B)}")
    print(f"  DC gain {c['dcgain']:.2f} vs {c['dcgain_printed']:.2f} kΩ/kPa")
    print(
        f"  poles (re, im) {np.round(c['poles'], 4).tolist()} vs {np.round(c['poles_printed'], 4).tolist()}"
    )
    h = paper.value("ch7.h_s")
    print(
        f"  dominant pole |z| {c['dominant_pole']:.4f} vs {c['dominant_pole_printed']:.4f} "
        f"(time constant {-h / math.log(c['dominant_pole']):.3f} vs "
        f"{-h / math.log(c['dominant_pole_printed']):.3f} s)"
    )
    print(f"  zero {c['zero']:.4f} vs {c['zero_printed']:.4f}")
    print(
        f"  fit of the printed model to the finger: {c['fit_printed_percent']:.2f} %; "
        f"of the identified model: {c['fit_identified_percent']:.2f} %"
    )
    print(
        "  unit step, samples 1–6: "
        + ", ".join(f"{a:.1f}/{b:.1f}" for a, b in zip(c["step"][:6], c["step_printed"][:6]))
    )
    print("  frequency response (identified/printed):")
    for fr, g, gp, ph, php in zip(
        c["freq_hz"], c["gain_db"], c["gain_db_printed"], c["phase_deg"], c["phase_deg_printed"]
    ):
        print(f"    {fr:4.2f} Hz: {g:6.2f}/{gp:6.2f} dB, {ph:7.1f}/{php:7.1f}°")


if __name__ == "__main__":
    main()
