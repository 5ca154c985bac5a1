"""Simulated sensor characterizations: the Harvard SSA of Ch. 4 and the two Ch. 5 fingers.

A static-map finger is held at a sequence of pressure steps, free and blocked by objects, and
its curvature and force/contact sensors are sampled a few times per step. Each relation is the
published one where the dissertation gives it (Eq. 4.1–4.3, 5.2, 5.4) and an invented one of
the shape the text describes where it does not (Ch. 5 flat and post contacts, force sensor,
second finger of Fig. S3). Noise model per sample:

    p_true = p_cmd + A_r·sin(φ) + N(0, σ_p²)      regulator ripple (random phase φ per sample)
    ΔR     = ΔR_rel(p_true) + δ(p_cmd) + N(0, (σ_0 + ρ·|ΔR_rel|)²)     sensor noise
    R      = R0 + ΔR

where δ is the *free-relation correction*: ΔR is defined as R − R(0), so the free data average
0 at p = 0, yet the published free fits have a constant term (1.1 kΩ in (4.1), 0.1988 kΩ in
(5.2)). δ is the smallest per-step offset (minimum norm) that sets the p = 0 value to 0 while
being orthogonal to every polynomial of the published degree on the step grid — so the least
squares fit of that degree to noise-free data returns the published coefficients exactly, and
the data still obey ΔR(0) = 0. Blocked relations need no correction (they are relative to the
free R0, Eq. 5.4).

Ch. 5 files log the oscillator frequencies f = 388434 kΩ·Hz / R (Eq. 5.1) measured like the
Arduino: the period of 16 oscillations counted with a 16 MHz timer (integer ticks).

Dissertation: §4.3 Eq. (4.1)–(4.3), Fig. 4.3–4.6; §5.2.2–5.2.4 Eq. (5.1)–(5.4), Fig. 5.4,
Fig. S1–S3.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.io.oscillator import frequency_hz_from_kohm
from kinesthetic.ledger import paper
from kinesthetic.sensing.static import Fit
from kinesthetic.sim.virtual_lab import paper_inputs, write_setup

TIMER_HZ = 16e6  #: Arduino Nano timer clock (Hz)
PERIODS_COUNTED = 16  #: oscillations per frequency measurement

ZERO = Fit.poly([0.0], "≈ 0 (negligible, §4.3)")

# --- Ch. 4: Harvard SSA -------------------------------------------------------------------
CH4 = dict(
    name="ch4_harvard_ssa",
    seed=2019,
    steps_kpa=np.arange(0.0, 165.0 + 1e-9, 5.0),
    samples_per_step=5,
    ripple_kpa=0.4,
    white_kpa=0.1,
    fingers={
        "harvard_ssa": dict(
            R0_curv_kohm=120.0,
            R0_force_kohm=95.0,
            curv_noise=(1.5, 0.004),
            force_noise=(0.2, 0.01),
            curvature={
                "free": Fit.poly(paper.value("ch4.curv_free"), "Eq. (4.1)"),
                "block": Fit.poly(paper.value("ch4.curv_blocked"), "Eq. (4.3)"),
            },
            force={"free": ZERO, "block": Fit.exp(*paper.value("ch4.force_blocked"), "Eq. (4.2)")},
        )
    },
    frequencies=False,
    setup={
        "schema": 1,
        "simulated": True,
        "reproduces": "ch4",
        "description": "Harvard SSA static characterization simulated from Eq. (4.1)-(4.3) (Ch. 4)",
        "units": {"y": "kOhm", "p": "kPa"},
        "actuator": {"p_min": 0.0, "p_max": 165.0},
        "extra": {"paper_inputs": paper_inputs("ch4_harvard_ssa")},
    },
)

# --- Ch. 5: two fingers, curvature + force sensors, three objects ---------------------------
CH5 = dict(
    name="ch5_fingers",
    seed=2021,
    steps_kpa=np.append(np.round(np.arange(0.0, 50.0, 0.7), 1), 50.0),
    samples_per_step=5,
    ripple_kpa=0.25,
    white_kpa=0.05,
    fingers={
        "finger1": dict(
            R0_curv_kohm=150.0,
            R0_force_kohm=85.0,
            curv_noise=(0.3, 0.01),
            force_noise=(0.15, 0.01),
            curvature={
                "free": Fit.poly(paper.value("ch5.curv_free"), "Eq. (5.2)"),
                "flat": Fit.poly(
                    [3.0e-5, -0.0021, 0.055, 0.35, 0.5], "invented: Fig. 5.4D (positive slope)"
                ),
                "post": Fit.poly(
                    [2.4e-5, -0.0017, 0.047, 0.40, 0.8], "invented: Fig. 5.4F (similar to flat)"
                ),
                "tube": Fit.poly(paper.value("ch5.curv_blocked_tube"), "Eq. (5.4)"),
            },
            force={
                "free": ZERO,
                "flat": Fit.poly([0.004, 0.2, 0.0], "invented: ΔR ≈ 20 kΩ over 0–50 kPa (§5.2.4)"),
                "post": Fit.exp(0.3, 0.09, "invented: rises from just below 30 kPa (§5.2.4)"),
                "tube": Fit.exp(0.35, 0.085, "invented: similar to the post (§5.2.4)"),
            },
        ),
        "finger2": dict(
            R0_curv_kohm=135.0,
            R0_force_kohm=92.0,
            curv_noise=(0.3, 0.01),
            force_noise=(0.15, 0.01),
            curvature={
                "free": Fit.poly(
                    [4.6e-5, -0.00252, 0.0512, 0.70, 0.15], "invented: Fig. S3A (like 5.2)"
                ),
                "flat": Fit.poly([2.7e-5, -0.0019, 0.050, 0.38, 0.4], "invented: Fig. S3B"),
                "post": Fit.poly([2.2e-5, -0.0016, 0.045, 0.42, 0.6], "invented: Fig. S3C"),
                "tube": Fit.poly(
                    [2.1e-5, -0.00105, 0.0200, -0.40, 0.25], "invented: Fig. S3D (like 5.4)"
                ),
            },
            force={
                "free": ZERO,
                "flat": Fit.poly([0.0035, 0.22, 0.0], "invented: Fig. S3B"),
                "post": Fit.exp(0.25, 0.095, "invented: Fig. S3C"),
                "tube": Fit.exp(0.3, 0.09, "invented: Fig. S3D"),
            },
        ),
    },
    frequencies=True,
)


def free_correction(relation: Fit, steps_kpa: np.ndarray) -> np.ndarray:
    """Per-step offset δ that makes the free relation 0 at p = 0 without changing its LS fit.

    δ = −c0 (I − H)e₀ / (1 − H₀₀), H the hat matrix of the degree-d Vandermonde on the steps and
    e₀ the indicator of the p = 0 step: δ(0) = −c0 and Vᵀδ = 0 (written by hand).

    Args:
        relation: a polynomial free relation with constant term c0.
        steps_kpa: the pressure steps (one must be 0).
    Returns:
        δ per step (kΩ).
    """
    c0 = float(relation(np.array([0.0]))[0])
    if relation.model != "poly" or c0 == 0.0:
        return np.zeros(steps_kpa.size)
    v = np.vander(steps_kpa, len(relation.coefficients))
    e0 = (steps_kpa == 0.0).astype(float)
    resid = e0 - v @ np.linalg.lstsq(v, e0, rcond=None)[0]
    return -c0 * resid / resid[steps_kpa == 0.0][0]


def _simulate(spec: dict) -> pd.DataFrame:
    rng = np.random.default_rng(spec["seed"])
    steps, m = spec["steps_kpa"], spec["samples_per_step"]
    p_cmd = np.repeat(steps, m)
    rows = []
    for finger, f in spec["fingers"].items():
        for obj in f["curvature"]:
            condition = "free" if obj == "free" else "blocked"
            ripple = spec["ripple_kpa"] * np.sin(rng.uniform(0, 2 * np.pi, p_cmd.size))
            p_true = np.maximum(p_cmd + ripple + rng.normal(0, spec["white_kpa"], p_cmd.size), 0.0)
            out = {
                "finger": finger,
                "condition": condition,
                "object": "" if obj == "free" else obj,
                "pressure_kpa": p_cmd,
            }
            for sensor, infix in (("curvature", "curv"), ("force", "force")):
                rel = f[sensor][obj]
                d = rel(p_true)
                if obj == "free":
                    d = d + np.repeat(free_correction(rel, steps), m)
                s0, rho = f[f"{infix}_noise"]
                r = (
                    f[f"R0_{infix}_kohm"]
                    + d
                    + rng.normal(0, 1, p_cmd.size) * (s0 + rho * np.abs(rel(p_true)))
                )
                if spec["frequencies"]:
                    ticks = np.round(PERIODS_COUNTED * TIMER_HZ / frequency_hz_from_kohm(r))
                    out[f"f_{infix}_hz"] = PERIODS_COUNTED * TIMER_HZ / ticks
                else:
                    out[f"R_{infix}_kohm"] = r
            rows.append(pd.DataFrame(out))
    return pd.concat(rows, ignore_index=True)


def _readme(spec: dict, columns: list[str]) -> str:
    steps = spec["steps_kpa"]
    lines = [
        f"# {spec['name']} — SIMULATED sensor characterization",
        "",
        "**These data are simulated** by `kinesthetic.sim.virtual_lab.characterization` (the dissertation's",
        "recordings are not published). Regenerate byte-identically with "
        f"`python -m kinesthetic.sim.virtual_lab {spec['name']}`.",
        "",
        f"- seed: `numpy.random.default_rng({spec['seed']})`",
        f"- pressure steps: {steps.size} steps {steps[0]:g}–{steps[-1]:g} kPa"
        + (
            " in 0.7 kPa steps (0.1 PSI) up to the 50 kPa limit, each held 15 s; the 15 s hold is subsampled"
            if spec["frequencies"]
            else " in 5 kPa steps up to 165 kPa (Fig. 4.3)"
        )
        + f"; {spec['samples_per_step']} samples per step (taken after the sensor has settled, Fig. S2)",
        f"- regulator ripple: p_true = p_cmd + {spec['ripple_kpa']} kPa·sin(random phase)"
        f" + N(0, {spec['white_kpa']}² kPa²); `pressure_kpa` is the commanded step",
        "- sensor noise: N(0, (σ0 + ρ·|ΔR|)²) per sample (noise grows with pressure, Ch. 8)",
        "- free relations get the correction δ (see the module docstring): the data satisfy ΔR(0) = 0 while a",
        "  least-squares fit of the published degree returns the published coefficients",
        "- R0 (resistance at p = 0, free) and the noise sizes are plausible choices; the dissertation does not"
        " give them. Relations marked *invented* have the shape the text describes but no published coefficients",
    ]
    if spec["frequencies"]:
        lines.append(
            "- logged as relaxation-oscillator frequencies (Eq. 5.1, R1 = 680 Ω, R2 = 9.9 kΩ, C = 10 nF),"
            f" period of {PERIODS_COUNTED} cycles counted with a {TIMER_HZ / 1e6:g} MHz timer"
        )
    lines += [
        "",
        "## Relations ΔR(p) (p in kPa, ΔR in kΩ, relative to the free R at p = 0)",
        "",
        "| finger | sensor | condition/object | model"
        " | coefficients (highest power first; exp: a, b of a·e^(b·p))"
        " | source | R0 (kΩ) | σ0 (kΩ), ρ |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for finger, f in spec["fingers"].items():
        for sensor, infix in (("curvature", "curv"), ("force", "force")):
            for obj, rel in f[sensor].items():
                coeffs = ", ".join(f"{c:g}" for c in rel.coefficients)
                s0, rho = f[f"{infix}_noise"]
                lines.append(
                    f"| {finger} | {sensor} | {obj} | {rel.model} | {coeffs} | {rel.source} | "
                    f"{f[f'R0_{infix}_kohm']:g} | {s0:g}, {rho:g} |"
                )
    units = {
        "finger": "finger name",
        "condition": "free | blocked",
        "object": "blocking object (empty when free)",
        "pressure_kpa": "commanded pressure, kPa",
        "R_curv_kohm": "curvature-sensor resistance, kΩ",
        "R_force_kohm": "contact/force-sensor resistance, kΩ",
        "f_curv_hz": "curvature-sensor oscillator frequency, Hz (Eq. 5.1)",
        "f_force_hz": "force-sensor oscillator frequency, Hz (Eq. 5.1)",
    }
    lines += ["", "## Columns of `characterization.csv`", ""] + [
        f"- `{c}`: {units[c]}" for c in columns
    ]
    lines += [
        "",
        "Read with `kinesthetic.io.load_characterization(folder)`; analysed by "
        "`notebooks/01_static_fits_lyapunov.ipynb`.",
        "",
    ]
    if "setup" in spec:
        lines += [
            "## setup.json",
            "",
            f'`reproduces: "{spec["setup"]["reproduces"]}"` (the notebooks compare with the '
            "dissertation), simulated, units kΩ and kPa, actuator range "
            f"{spec['setup']['actuator']['p_min']:g}–{spec['setup']['actuator']['p_max']:g} kPa; read by "
            "`kinesthetic.io.load_setup`.",
            "",
        ]
    return "\n".join(lines)


def _write(spec: dict, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    df = _simulate(spec)
    csv = out_dir / "characterization.csv"
    df.to_csv(csv, index=False, float_format="%.8g", lineterminator="\n")
    readme = out_dir / "README.md"
    readme.write_text(_readme(spec, list(df.columns)), encoding="utf-8")
    return [csv, readme] + ([write_setup(out_dir, spec["setup"])] if "setup" in spec else [])


def generate_ch4(out_dir: Path) -> list[Path]:
    """Write the Harvard SSA dataset (Ch. 4): ``characterization.csv`` (resistances), README.md, setup.json."""
    return _write(CH4, out_dir)


def generate_ch5(out_dir: Path) -> list[Path]:
    """Write the two-finger Ch. 5 dataset: ``characterization.csv`` (oscillator Hz) and README.md."""
    return _write(CH5, out_dir)
