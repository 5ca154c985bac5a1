"""Dataset ``ch7_orientations``: the Ch. 7 curvature tracking controller in three orientations.

The finger is :class:`kinesthetic.sim.plants.arx.ArxFinger` with the published Ch. 7 model
(7.10)–(7.11), h = 0.15 s, and the noise of ``ch7_free_motion``, under the controller of
``ch7_free_motion`` (Eq. 7.13, Kc = 0.25, zc1 = 0.35, zc2 = 0.85, with the Kc·h reading of
Eq. 7.14), run by :func:`kinesthetic.control.loop.run_loop` for a triangular and a sinusoidal reference
while the finger curls down, to the side and up (Fig. 7.6B–D, F–H).

Gravity per orientation as in Ch. 5 (:class:`kinesthetic.sim.plants.static_map.StaticMapFinger`):
a pressure the finger spends against gravity, p_g =
:data:`kinesthetic.sim.plants.static_map.ORIENTATION_SHIFT_KPA` (0 / 2.5 / 6 kPa down / side / up),
so the ARX model is driven by max(p − p_g, 0) (see :class:`OrientedFinger`). The 6 kPa up-vs-down
shift is the 3 kPa per g of ``ch7_free_motion`` over a 2 g swing.

Files: ``runs.csv`` / ``runs_meta.csv`` (contract of :mod:`kinesthetic.io.runs`, task
``tracking``, one run per orientation × reference kind), ``setup.json`` (contract of
:mod:`kinesthetic.io.setup`) and ``README.md``.

Dissertation: §7.5.1, Eq. (7.10)–(7.14), Fig. 7.6.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd

from kinesthetic.control.controllers import to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.sim.plants.arx import CH7_DT_S, ArxFinger
from kinesthetic.sim.plants.static_map import ORIENTATION_SHIFT_KPA
from kinesthetic.sim.virtual_lab import paper_inputs, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_free_motion import (
    CONTROLLER_LABEL,
    NOISE_STD,
    P_RANGE_KPA,
    RIPPLE_DEFLATE_KPA,
    RIPPLE_INFLATE_KPA,
    arx_finger,
    ch7_loop_setup,
    controller,
)
from kinesthetic.touch.references import LeadIn, Sinusoid, Triangle

SEED = 76
ORIENTATIONS = ("down", "side", "up")  # Fig. 7.6 B/F, C/G, D/H
KINDS = ("triangle", "sinusoid")  # Fig. 7.6 B–D, F–H
LOW, HIGH = 100.0, 293.0  # kΩ: the ch7_free_motion triangle (≈ 2.3–6.7 kPa at the DC gain)
PERIOD_S = 6.0  # §7.5.2
LEAD_S = 4.0  # cosine lead-in from rest
DURATION_S = LEAD_S + 2 * PERIOD_S  # two periods after the lead-in


class OrientedFinger:
    """ArxFinger in an orientation: gravity costs the pressure ``p_g`` (kPa).

    The model is driven by max(p − p_g, 0), the Ch. 5 static map's rule; the logged measured
    pressure is the regulator's, the finger's applied pressure plus the part min(p, p_g) spent
    against gravity.
    """

    pressure_unit = "kpa"

    def __init__(self, finger: ArxFinger, orientation: str) -> None:
        if orientation not in ORIENTATION_SHIFT_KPA:
            raise ValueError(
                f"OrientedFinger(orientation={orientation!r}): expected one of "
                f"{sorted(ORIENTATION_SHIFT_KPA)}"
            )
        self.finger, self.dt = finger, finger.dt
        self.p_g = ORIENTATION_SHIFT_KPA[orientation]
        self.truth: dict[str, Any] = {}
        self.reset()

    def reset(self) -> float:
        y = self.finger.reset()
        self.truth = dict(self.finger.truth)
        return y

    def step(self, p: float) -> float:
        y = self.finger.step(max(float(p) - self.p_g, 0.0))
        self.truth = {
            **self.finger.truth,
            "p_meas": self.finger.truth["p_meas"] + min(max(float(p), 0.0), self.p_g),
        }
        return y


def reference(kind: str) -> LeadIn:
    """The triangle or the sinusoid between LOW and HIGH, after a LEAD_S cosine lead-in from rest."""
    if kind == "triangle":
        return LeadIn(Triangle(LOW, HIGH, PERIOD_S), 0.0, LEAD_S)
    if kind == "sinusoid":
        return LeadIn(Sinusoid(LOW, HIGH, PERIOD_S), 0.0, LEAD_S)
    raise ValueError(f"reference(kind={kind!r}): expected one of {KINDS}")


def simulate(kind: str, orientation: str, seed: int) -> pd.DataFrame:
    """One closed-loop run (the log of :func:`run_loop`); deterministic per seed."""
    finger = arx_finger(seed)
    return run_loop(
        OrientedFinger(finger, orientation), controller(), reference(kind), duration_s=DURATION_S
    )


def generate(out_dir: Path) -> list[Path]:
    """Write runs.csv, runs_meta.csv, README.md and setup.json."""
    logs, meta = [], []
    for i, (kind, orientation) in enumerate((k, o) for k in KINDS for o in ORIENTATIONS):
        seed = SEED * 100 + i
        name = f"{kind}_{orientation}"
        log = simulate(kind, orientation, seed).assign(run=name)
        logs.append(log[["run"] + [c for c in log.columns if c != "run"]])
        meta.append(
            {
                "run": name,
                "task": "tracking",
                "reference_kind": kind,
                "period_s": PERIOD_S,
                "orientation": orientation,
                "gravity_kpa": ORIENTATION_SHIFT_KPA[orientation],
                "controller": CONTROLLER_LABEL,
                "threshold": math.nan,
                "seed": seed,
            }
        )
    paths = write_runs(out_dir, logs, pd.DataFrame(meta), _readme(), float_format="%.6g")
    return paths + [write_setup(out_dir, setup_data())]


def setup_data() -> dict:
    """setup.json: the controller, the references, units, h, the regulator's range and the
    pressure spent against gravity per orientation (``extra.gravity_kpa``)."""
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED Ch. 7 curvature tracking in three orientations (Fig. 7.6): the "
        "published ARX finger under the Kc*h controller "
        "(kinesthetic.sim.virtual_lab.ch7_orientations)",
        **ch7_loop_setup(
            {
                CONTROLLER_LABEL: to_entry(
                    controller(), "Eq. (7.13) with the Kc*h reading of Eq. (7.14), N = 1"
                )
            },
            CONTROLLER_LABEL,
        ),
        "references": {
            kind: {"low": LOW, "high": HIGH, "period_s": PERIOD_S, "lead_in_s": LEAD_S}
            for kind in KINDS
        },
        "extra": {
            "paper_inputs": paper_inputs("ch7_orientations"),
            "gravity_kpa": {o: ORIENTATION_SHIFT_KPA[o] for o in ORIENTATIONS},
        },
    }


def _readme() -> str:
    shifts = " / ".join(f"{ORIENTATION_SHIFT_KPA[o]:g}" for o in ORIENTATIONS)
    return f"""# ch7_orientations — SIMULATED Ch. 7 curvature tracking in three orientations (Fig. 7.6)

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_orientations`
(`lib/kinesthetic/sim/virtual_lab/ch7_orientations.py`), master seed {SEED} (each run's
`numpy.random.default_rng` seed is in its meta row); regenerating gives byte-identical files (tested).

## Model (§7.4–7.5.1)
- Finger: `kinesthetic.sim.plants.arx.ArxFinger`, the published model (7.10)–(7.11), h = {CH7_DT_S} s,
  DC gain 43.5 kΩ/kPa, with the noise of `ch7_free_motion` (equation noise σ_e = {NOISE_STD:.3g} kΩ,
  valve ripple {RIPPLE_INFLATE_KPA:.3g} / {RIPPLE_DEFLATE_KPA:.3g} kPa).
- Controller: the one of `ch7_free_motion`, Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25
  (Eq. 7.13 with the Kc·h reading of Eq. 7.14), commands clamped to {P_RANGE_KPA[0]:g}–{P_RANGE_KPA[1]:g} kPa
  with anti-windup; run by `kinesthetic.control.loop.run_loop`.
- Orientation (Fig. 7.6 B/F down, C/G side, D/H up): gravity as a pressure the finger spends
  against it, {shifts} kPa down / side / up — the Ch. 5 rule of
  `kinesthetic.sim.plants.static_map` (an assumption there too): the ARX model is driven by
  max(p − p_g, 0). `p_meas_kpa` is the regulator's pressure (the finger's applied pressure plus
  min(p, p_g)).
- References: a {LEAD_S:g} s cosine lead-in from rest, then the {PERIOD_S:g} s triangle or the sinusoid
  (1 − cos)/2 between {LOW:g} and {HIGH:g} kΩ (the `ch7_free_motion` triangle), {DURATION_S:g} s per run
  (two periods after the lead-in).

## runs.csv / runs_meta.csv (contract `kinesthetic.io.runs`)
Every sample of `run_loop`'s log: `run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ],
`p_cmd_kpa`, `p_meas_kpa` [kPa], `mode`, `touch` (no detector: False), `contact_truth` (False).
Meta: `run` (kind_orientation), `task` (tracking), `reference_kind` (triangle | sinusoid),
`period_s`, `orientation` (down | side | up), `gravity_kpa` (p_g), `controller`, `threshold`
(empty: no detector), `seed`.

## setup.json (contract `kinesthetic.io.setup`)
`reproduces: "ch7"`, units (y kOhm, p kPa), `h_s`, the actuator range, the controller, the two
references, and `extra.gravity_kpa` (p_g per orientation). No thresholds: Fig. 7.6 has no detector.
"""
