"""Dataset ``realistic_finger``: a soft finger with the defects of real recordings, simulated.

Unlike the other datasets, which are generated from the dissertation's linear models, this one
has what a recording of a pneumatic actuator has: a transport delay of 1 s in the supply line,
a pressure regulator lag, Bouc–Wen hysteresis, a gain that grows with pressure, a sensor offset
and drift, sensor noise and ±2 ms logger jitter on a 50 ms sample period. It is the test bench
of the "your finger" mode of notebooks 01, 04 and 05 (``setup.json`` has ``reproduces: null``).

The continuous model is integrated by forward Euler on a 2 ms grid and sampled at the logged
(jittered) instants by linear interpolation; the command changes at those instants.

Dissertation: beyond the paper (the shipped Ch. 7 data follow the linear model (7.10)–(7.11)).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.io import results

SEED = 20261217
H_S = 0.05  # nominal logger period
JITTER_S = 0.002  # logged instants t_k = k·h + U(−2 ms, +2 ms)
DT_FINE_S = 0.002  # integration step
DELAY_S = 1.0  # transport delay command → regulator
TAU_REG_S = 0.2  # pressure-regulator lag
BOUC_WEN = {
    "alpha": 0.8,
    "A": 1.0,
    "beta": 0.05,
    "gamma": 0.05,
}  # p_eff = α p + (1 − α) z, z in kPa
GAIN = (0.008, 0.6)  # ΔR_static = 0.008 p_eff² + 0.6 p_eff (kΩ): slope 0.6 → 1.4 kΩ/kPa on 0–50 kPa
FINGER = {"f_n_hz": 0.7, "zeta": 0.8}  # second-order bending dynamics (pressurised)
OFFSET_KOHM = 15.0  # sensor offset of y in the identification records
DRIFT_KOHM_S = 0.01  # linear sensor drift
WALK_KOHM = 0.02  # random-walk drift, std per √s
NOISE_KOHM = 0.4  # white sensor noise
PRBS = {
    "bias": 30.0,
    "amplitude": 20.0,
    "p_flip": 0.08,
}  # p ∈ {10, 50} kPa, mean hold h/p_flip = 0.625 s
DURATIONS_S = {"estimation": 200.0, "validation": 100.0}
TAP = {"duration_s": 8.0, "t_tap_s": 1.0, "f_n_hz": 1.6, "zeta": 0.08, "amplitude": 20.0}
STEPS_KPA = np.arange(0.0, 50.1, 5.0)  # characterization staircase, up then down
STEP_HOLD_S = 6.0
SAMPLES_PER_STEP = 8
R0_CURV_KOHM, R0_FORCE_KOHM = 40.0, 80.0
FORCE_BLOCKED = (0.3, 0.06)  # blocked force sensor ΔR = 0.3·e^(0.06 p) − 0.3
CURV_BLOCKED_FACTOR = 0.5  # the blocked finger bends half as much
FORCE_NOISE_KOHM = 0.05
P_LIMITS_KPA = (0.0, 60.0)


def _jittered_instants(duration: float, rng: np.random.Generator) -> np.ndarray:
    n = int(round(duration / H_S))
    t = H_S * np.arange(n) + rng.uniform(-JITTER_S, JITTER_S, n)
    t[0] = 0.0
    return t


def _simulate(t_log: np.ndarray, p_cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Curvature signal ΔR (kΩ, noise-free, no offset/drift) and regulator pressure at the logged instants."""
    t_f = np.arange(0.0, t_log[-1] + DT_FINE_S, DT_FINE_S)
    idx = (
        np.searchsorted(t_log, t_f - DELAY_S, side="right") - 1
    )  # command held from each logged instant on
    p_in = np.where(idx >= 0, p_cmd[np.clip(idx, 0, None)], p_cmd[0])
    wn = 2 * np.pi * FINGER["f_n_hz"]
    zeta = FINGER["zeta"]
    al, A, be, ga = (BOUC_WEN[k] for k in ("alpha", "A", "beta", "gamma"))
    c2, c1 = GAIN
    p = float(p_cmd[0])
    z = 0.0
    p_eff = al * p
    x = c2 * p_eff**2 + c1 * p_eff
    v = 0.0
    out_x = np.empty(t_f.size)
    out_p = np.empty(t_f.size)
    for k in range(t_f.size):
        out_x[k], out_p[k] = x, p
        pdot = (p_in[k] - p) / TAU_REG_S
        z += DT_FINE_S * (A * pdot - be * abs(pdot) * z - ga * pdot * abs(z))
        p += DT_FINE_S * pdot
        p_eff = al * p + (1 - al) * z
        target = c2 * p_eff**2 + c1 * p_eff
        a = wn * wn * (target - x) - 2 * zeta * wn * v
        x += DT_FINE_S * v
        v += DT_FINE_S * a
    return np.interp(t_log, t_f, out_x), np.interp(t_log, t_f, out_p)


def _sensor(t: np.ndarray, x: np.ndarray, rng: np.random.Generator, offset: float) -> np.ndarray:
    walk = np.cumsum(rng.normal(0.0, WALK_KOHM * np.sqrt(H_S), t.size))
    return offset + DRIFT_KOHM_S * t + walk + x + rng.normal(0.0, NOISE_KOHM, t.size)


def _prbs_hold(n: int, rng: np.random.Generator) -> np.ndarray:
    flips = rng.random(n) < PRBS["p_flip"]
    flips[0] = False
    sign = rng.choice([-1.0, 1.0]) * np.where(np.cumsum(flips) % 2 == 0, 1.0, -1.0)
    return PRBS["bias"] + PRBS["amplitude"] * sign


def _identification(rng: np.random.Generator) -> pd.DataFrame:
    frames = []
    for role, duration in DURATIONS_S.items():
        t = _jittered_instants(duration, rng)
        p = _prbs_hold(t.size, rng)
        x, _ = _simulate(t, p)
        frames.append(
            pd.DataFrame(
                {
                    "experiment": "prbs",
                    "role": role,
                    "t_s": t,
                    "p_kpa": p,
                    "y": _sensor(t, x, rng, OFFSET_KOHM),
                }
            )
        )
    t = _jittered_instants(TAP["duration_s"], rng)
    wn = 2 * np.pi * TAP["f_n_hz"]
    s = np.clip(t - TAP["t_tap_s"], 0.0, None)
    ring = (
        TAP["amplitude"]
        * np.exp(-TAP["zeta"] * wn * s)
        * np.sin(wn * np.sqrt(1 - TAP["zeta"] ** 2) * s)
    )
    frames.append(
        pd.DataFrame(
            {
                "experiment": "tap",
                "role": "impulse",
                "t_s": t,
                "p_kpa": 0.0,
                "y": _sensor(t, ring, rng, OFFSET_KOHM),
            }
        )
    )
    return pd.concat(frames, ignore_index=True)


def _characterization(rng: np.random.Generator) -> pd.DataFrame:
    levels = np.concatenate([STEPS_KPA, STEPS_KPA[-2::-1]])  # up then down: the hysteresis loop
    per = int(round(STEP_HOLD_S / H_S))
    t = H_S * np.arange(levels.size * per)
    p_cmd = np.repeat(levels, per)
    x, _ = _simulate(t, p_cmd)
    keep = np.concatenate(
        [np.arange(i * per + per - SAMPLES_PER_STEP, (i + 1) * per) for i in range(levels.size)]
    )
    p_keep = np.repeat(levels, SAMPLES_PER_STEP)
    x_keep = x[
        keep
    ]  # settled: the delayed step arrived 1 s after the command, 5 s before these samples
    n = keep.size
    frames = []
    for condition, obj, factor, force in (
        ("free", "", 1.0, np.zeros(n)),
        (
            "blocked",
            "flat",
            CURV_BLOCKED_FACTOR,
            FORCE_BLOCKED[0] * (np.exp(FORCE_BLOCKED[1] * p_keep) - 1.0),
        ),
    ):
        drift = DRIFT_KOHM_S * 0.05 * t[keep]  # a characterization holds each step: slower drift
        frames.append(
            pd.DataFrame(
                {
                    "finger": "realistic",
                    "condition": condition,
                    "object": obj,
                    "pressure_kpa": p_keep,
                    "R_curv_kohm": R0_CURV_KOHM
                    + factor * x_keep
                    + drift
                    + rng.normal(0.0, NOISE_KOHM, n),
                    "R_force_kohm": R0_FORCE_KOHM + force + rng.normal(0.0, FORCE_NOISE_KOHM, n),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def generate(out_dir: Path) -> list[Path]:
    """Write ``identification.csv``, ``characterization.csv``, ``setup.json`` and ``README.md`` into ``out_dir``."""
    rng = np.random.default_rng(SEED)
    out_dir = Path(out_dir)
    ident = _identification(rng)
    char = _characterization(rng)
    paths = [
        results.write_csv(
            ident, out_dir / "identification.csv", float_format="%.6g", lineterminator="\n"
        ),
        results.write_csv(
            char, out_dir / "characterization.csv", float_format="%.6g", lineterminator="\n"
        ),
    ]
    for name, text in (
        ("setup.json", json.dumps(_SETUP, indent=2, ensure_ascii=False) + "\n"),
        ("README.md", _README),
    ):
        with results.atomic_path(out_dir / name) as tmp:
            tmp.write_text(text, encoding="utf-8")
        paths.append(out_dir / name)
    return paths


_SETUP = {
    "schema": 1,
    "description": "SIMULATED soft finger with a 1 s transport delay, Bouc-Wen hysteresis, pressure-dependent "
    "gain, sensor offset and drift and +-2 ms logger jitter (kinesthetic.sim.virtual_lab.realistic_finger)",
    "simulated": True,
    "reproduces": None,
    "units": {"y": "kOhm", "p": "kPa"},
    "h_s": H_S,
    "actuator": {"p_min": P_LIMITS_KPA[0], "p_max": P_LIMITS_KPA[1]},
}

# verbatim README text: its long lines cannot be wrapped without changing the file
_README = f"""# realistic_finger — SIMULATED soft finger with the defects of real recordings

**These data are simulated**, not recorded. Generated by
`python -m kinesthetic.sim.virtual_lab realistic_finger` (`lib/kinesthetic/sim/virtual_lab/realistic_finger.py`),
seed {SEED} (`numpy.random.default_rng`); regenerating gives byte-identical files (tested).
It is not a dissertation dataset (`setup.json`: `"reproduces": null`): it tests that notebooks 01,
04 and 05 give honest answers on a finger that is not linear, not offset-free, not delay-free and not
uniformly sampled.

## Model (continuous time, forward Euler on a {1000 * DT_FINE_S:g} ms grid)
- Command p_cmd (kPa), changed at each logged instant, reaches the regulator after a **transport
  delay of {DELAY_S:g} s**; the regulator pressure p follows with a first-order lag τ = {TAU_REG_S:g} s.
- **Bouc–Wen hysteresis**: ż = A ṗ − β|ṗ| z − γ ṗ |z| (A = {BOUC_WEN["A"]}, β = γ = {BOUC_WEN["beta"]} 1/kPa,
  |z| ≤ 10 kPa), effective pressure p_eff = α p + (1 − α) z with α = {BOUC_WEN["alpha"]}.
- **Pressure-dependent gain**: static ΔR = {GAIN[0]} p_eff² + {GAIN[1]} p_eff (kΩ), slope 0.6 → 1.4 kΩ/kPa over 0–50 kPa.
- Bending dynamics: second order, f_n = {FINGER["f_n_hz"]} Hz, ζ = {FINGER["zeta"]}, driven by the static ΔR.
- **Sensor**: y = {OFFSET_KOHM:g} kΩ offset + {DRIFT_KOHM_S:g} kΩ/s drift + random walk ({WALK_KOHM:g} kΩ/√s) + ΔR
  + white noise σ = {NOISE_KOHM:g} kΩ.
- **Logger jitter**: samples at t_k = k·{1000 * H_S:g} ms + U(−{1000 * JITTER_S:g}, +{1000 * JITTER_S:g}) ms, logged with
  their true time (load with `resample_jitter` ≥ 0.08 to resample onto the 50 ms grid).

## Files
`identification.csv` (contract `kinesthetic.io.identification`):
- experiment `prbs`: `estimation` ({DURATIONS_S["estimation"]:g} s) and `validation` ({DURATIONS_S["validation"]:g} s)
  records of a held PRBS p ∈ {{{PRBS["bias"] - PRBS["amplitude"]:g}, {PRBS["bias"] + PRBS["amplitude"]:g}}} kPa
  (sign flip probability {PRBS["p_flip"]} per sample: mean hold {H_S / PRBS["p_flip"]:g} s);
- experiment `tap`, role `impulse`: the un-inflated finger (p = 0) tapped at t = {TAP["t_tap_s"]:g} s, ringing as
  a damped oscillator f_n = {TAP["f_n_hz"]} Hz, ζ = {TAP["zeta"]}, amplitude {TAP["amplitude"]:g} kΩ, on the same drifting,
  noisy sensor.

`characterization.csv` (contract `kinesthetic.io.characterization`): finger `realistic`, a staircase
0 → 50 → 0 kPa in 5 kPa steps held {STEP_HOLD_S:g} s (the last {SAMPLES_PER_STEP} samples of each step), so the
up and down branches of the hysteresis both appear; R_curv = {R0_CURV_KOHM:g} kΩ + ΔR (× {CURV_BLOCKED_FACTOR} when
blocked by `flat`) + slow drift + noise σ = {NOISE_KOHM:g} kΩ; R_force = {R0_FORCE_KOHM:g} kΩ + noise σ =
{FORCE_NOISE_KOHM:g} kΩ when free (**pure noise: flat relation**), + {FORCE_BLOCKED[0]}(e^({FORCE_BLOCKED[1]} p) − 1) when blocked.

`setup.json`: simulated, reproduces nothing, units, h = {H_S:g} s, actuator limits {P_LIMITS_KPA[0]:g}–{P_LIMITS_KPA[1]:g} kPa.
"""  # noqa: E501
