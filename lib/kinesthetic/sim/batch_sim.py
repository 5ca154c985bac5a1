"""Many runs of the ARX finger in closed loop at once, vectorised over runs with numpy.

False-alarm rates near 10⁻³ per run need thousands of free runs; the one-run loop
(:func:`kinesthetic.control.loop.run_loop` with :class:`kinesthetic.sim.plants.arx.ArxFinger` and a
:class:`kinesthetic.control.controllers.DiscreteController`) steps one Python object per sample. Here
the same loop steps M runs per sample: the state of every run is a row of an array, each run
keeps its own random stream, and the arithmetic is the loop's, written out so that every run
equals its one-run counterpart (tested to 1e-12: only the summation order of two-term dot
products can differ).

Per sample k, for every run (the order of :func:`kinesthetic.control.loop.run_loop`):
    e(k) = r(k) − y(k);  u(k) = clamp(D(z) e)  (anti-windup: the clamped u enters the history);
    the plant takes u(k): p_cmd = clip(u, p_range); ripple ~ N(0, σ_inflate or σ_deflate) by
    whether p_cmd rose; equation noise ~ N(0, σ_e); y(k+1) = −Σ a_i y(k+1−i) + Σ b_j u_applied(k+1−j) + e.
All noise is drawn at once from one generator, as standard normals z of shape (n − 1, 2, M):
run m, step k takes ripple = σ·z[k, 0, m] then noise = σ_e·z[k, 1, m], the order in which
``ArxFinger.step`` draws them, so an ``ArxFinger`` whose generator returns run m's normals gives
run m exactly (tested). One generator, not one per run: creating 10⁴ generators would cost more
than simulating the runs.
Contact (optional, per run): from ``contact_onset_s`` on, the signal cannot exceed the level
y_c(t) = y(t_on) − rate·(t − t_on), y(t_on) the free signal at onset — the obstacle model of the
shipped ``ch7_free_motion`` contact runs (rate < 0: a compliant object, the signal still rises
more slowly). For a finger whose reading falls as it curls (contact sign −1,
:mod:`kinesthetic.io.contact_sign`) the obstacle is the mirror image: the signal cannot fall below
y(t_on) + rate·(t − t_on). Detectors are applied afterwards to the error array: they do not act on the loop.

Written by hand: no library steps a switching, saturating closed loop over a batch of runs.

Dissertation: §7.5.2 (free-motion errors and the threshold), §7.4 (the ARX finger).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.sim.plants.arx import ArxFinger

__all__ = ["BatchRuns", "simulate_arx_runs"]


@dataclass(frozen=True)
class BatchRuns:
    """M runs × n samples: ``t_s`` (n,), ``ref``/``y``/``error``/``p_cmd``/``p_meas`` (M, n),
    ``contact`` (M, n) bool (the signal is held by the obstacle)."""

    t_s: np.ndarray
    ref: np.ndarray
    y: np.ndarray
    error: np.ndarray
    p_cmd: np.ndarray
    p_meas: np.ndarray
    contact: np.ndarray

    def max_abs_error(self, t_min: float = -np.inf) -> np.ndarray:
        """Largest |error| of each run for t_s > t_min, shape (M,)."""
        return np.abs(self.error[:, self.t_s > t_min]).max(axis=1)


def simulate_arx_runs(
    finger: ArxFinger,
    controller: DiscreteController,
    reference: Sequence[float] | np.ndarray,
    runs: int,
    rng: np.random.Generator | int = 0,
    *,
    contact_onset_s: Sequence[float] | np.ndarray | None = None,
    contact_rate: float = 0.0,
    sign: int = 1,
) -> BatchRuns:
    """Simulate ``runs`` free runs of ``finger`` under ``controller`` tracking ``reference``.

    Args:
        finger: the template plant (A, B, dt, noise and regulator parameters; its own rng unused).
        controller: the template controller (num, den, limits, anti-windup; its state unused).
        reference: r(k) at t_k = k·dt, shape (n,) for every run or (M, n).
        runs: M, the number of runs.
        rng: the generator (or its seed) of all the runs' noise (module docstring).
        contact_onset_s: per run, the obstacle's onset time (NaN or inf: a free run); None: all free.
        contact_rate: the obstacle's rate (signal unit per s), see the module docstring.
        sign: the finger's contact sign (+1: the obstacle caps a rising signal, −1: a falling one).

    Returns:
        :class:`BatchRuns` with the loop's columns.

    Raises:
        ValueError: controller.dt ≠ finger.dt, or a reference of the wrong shape.
    """
    if not np.isclose(controller.dt, finger.dt, rtol=1e-9, atol=1e-12):
        raise ValueError(
            f"simulate_arx_runs: controller.dt = {controller.dt} s differs from finger.dt = {finger.dt} s"
        )
    m = int(runs)
    ref = np.asarray(reference, dtype=float)
    n = ref.shape[-1]
    ref = np.broadcast_to(ref, (m, n)) if ref.ndim == 1 else ref
    if ref.shape != (m, n):
        raise ValueError(
            f"simulate_arx_runs: reference has shape {ref.shape}; expected ({n},) or ({m}, {n})"
        )
    if sign not in (1, -1):
        raise ValueError(f"simulate_arx_runs: sign = {sign!r}; expected +1 or -1")
    if (finger.ripple_inflate_kpa > 0) != (finger.ripple_deflate_kpa > 0):
        raise ValueError(
            "simulate_arx_runs: ripple_inflate_kpa and ripple_deflate_kpa must be both > 0 or "
            "both 0 (otherwise ArxFinger draws a state-dependent number of normals per step)"
        )
    # noise: per run and step, the ripple's then the equation noise's standard normal (ArxFinger.step's order)
    onset = (
        np.full(m, np.inf) if contact_onset_s is None else np.asarray(contact_onset_s, dtype=float)
    )
    if onset.shape != (m,):
        raise ValueError(
            f"simulate_arx_runs: contact_onset_s has shape {onset.shape}; expected ({m},)"
        )
    onset = np.where(np.isnan(onset), np.inf, onset)
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    ripple_on, noise_on = finger.ripple_inflate_kpa > 0, finger.noise_std > 0
    z = rng.standard_normal((n - 1, int(ripple_on) + int(noise_on), m))
    ref_t = np.ascontiguousarray(ref.T)
    out = {
        k: np.empty((n, m)) for k in ("y", "error", "p_cmd", "p_meas")
    }  # sample-major: contiguous rows
    held = np.zeros((n, m), dtype=bool)
    for b0 in range(0, m, BLOCK):  # blocks of runs small enough for the CPU cache
        cols = slice(b0, min(b0 + BLOCK, m))
        _simulate_block(
            finger,
            controller,
            ref_t[:, cols],
            z[:, :, cols],
            onset[cols],
            contact_rate,
            {k: v[:, cols] for k, v in out.items()},
            held[:, cols],
            sign,
        )
    return BatchRuns(
        t_s=np.arange(n) * finger.dt,
        ref=np.array(ref),
        contact=held.T,
        **{k: v.T for k, v in out.items()},
    )  # (M, n) views of the sample-major arrays


BLOCK = 1024  #: runs simulated together: each step's arrays stay in the CPU cache


def _simulate_block(
    finger: ArxFinger,
    controller: DiscreteController,
    ref_t: np.ndarray,
    z: np.ndarray,
    onset: np.ndarray,
    contact_rate: float,
    out: dict,
    held: np.ndarray,
    sign: int = 1,
) -> None:
    """The loop of :func:`simulate_arx_runs` for one block of runs, written into ``out``/``held``."""
    n, m = ref_t.shape
    ripple_on, noise_on = finger.ripple_inflate_kpa > 0, finger.noise_std > 0
    a, b = finger.A[1:].tolist(), finger.B.tolist()
    num, den = controller.num.tolist(), controller.den.tolist()
    lo, hi = finger.p_range_kpa
    # histories as lists of (m,) arrays, newest first; a shift is a list operation, not a copy
    y_hist = [np.zeros(m) for _ in a]  # y(k), y(k−1), …
    u_hist = [np.zeros(m) for _ in b]  # applied u(k−1), …
    c_u = [np.zeros(m) for _ in range(controller.order)]  # controller: u(k−1), …
    c_e = [np.zeros(m) for _ in range(controller.order)]  # controller: e(k−1), …
    p_prev = np.full(m, lo)
    p_lag = np.full(m, lo)
    y_on = np.full(m, np.nan)
    y = np.zeros(m)
    meas = np.full(m, lo)
    no_noise = np.zeros(m)
    first_onset = float(onset.min()) if m else np.inf
    out_y, out_e, out_u, out_m = out["y"], out["error"], out["p_cmd"], out["p_meas"]
    out_y[0], out_m[0] = y, meas
    clip = not (
        lo <= controller.u_min and controller.u_max <= hi
    )  # the plant's range binds only if wider
    for k in range(n):
        e = np.subtract(
            ref_t[k], out_y[k], out=out_e[k]
        )  # the log's rows are the loop's arrays: no copies
        v = num[0] * e
        for coef, past in zip(num[1:], c_e):
            v += coef * past
        for coef, past in zip(den[1:], c_u):
            v -= coef * past
        u = np.minimum(np.maximum(v, controller.u_min), controller.u_max, out=out_u[k])
        if controller.order:
            c_u = [u if controller.antiwindup else v] + c_u[:-1]
            c_e = [e] + c_e[:-1]
        if k == n - 1:
            break
        p_cmd = np.clip(u, lo, hi) if clip else u
        ripple = no_noise
        if ripple_on:
            sd = np.where(p_cmd >= p_prev, finger.ripple_inflate_kpa, finger.ripple_deflate_kpa)
            ripple = sd * z[k, 0]
        noise = finger.noise_std * z[k, int(ripple_on)] if noise_on else no_noise
        u_hist = [p_cmd + ripple] + u_hist[:-1]
        acc = -(a[0] * y_hist[0])
        for coef, past in zip(a[1:], y_hist[1:]):
            acc -= coef * past
        for coef, past in zip(b, u_hist):
            acc += coef * past
        y = acc + noise
        y_hist = [y] + y_hist[:-1]
        t = (k + 1) * finger.dt
        if t >= first_onset - 1e-9:
            active = t >= onset - 1e-9
            y_on = np.where(active & np.isnan(y_on), y, y_on)
            level = np.where(active, sign * y_on - contact_rate * (t - onset), np.inf)
            held[k + 1] = sign * y > level
            np.minimum(
                sign * y, level, out=out_y[k + 1]
            )  # the measurement (in the contact direction); the finger's own state stays free
            if sign < 0:
                np.negative(out_y[k + 1], out=out_y[k + 1])
        else:
            out_y[k + 1] = y
        p_lag = p_cmd + (p_lag - p_cmd) * finger._lag
        p_prev = p_cmd
        np.add(p_lag, ripple, out=out_m[k + 1])
