"""Dataset ``ch7_orientations``: the Ch. 7 curvature tracking controller in three orientations.

The finger is :class:`kinesthetic.sim.plants.soft_finger.SoftFinger`, the MuJoCo soft finger
calibrated once (curling down on the 30° mount, in free space) to the printed ARX model
(7.10)–(7.11), h = 0.15 s, under the controller of ``ch7_free_motion`` (Eq. 7.13, Kc = 0.25,
zc1 = 0.35, zc2 = 0.85, with the Kc·h reading of Eq. 7.14), run by
:func:`kinesthetic.control.loop.run_loop` for a triangular and a sinusoidal reference while the
finger curls down, to the side and up (Fig. 7.6B–D, F–H): the same finger, its curl plane turned
0°, 90° and 180° about its axis on the 30° mount.

Gravity per orientation comes from the physics: it acts on the finger's mass in every
orientation, helping the curl down, across it to the side, against it up. The finger's rest
reading and the pressure it needs for a given reading change with it; nothing is a pressure
offset. ``gravity_kpa`` (runs_meta) is *measured*: the mean command over the settled part of the
run minus that of the run curling down with the same reference.

Files: ``runs.csv`` / ``runs_meta.csv`` (contract of :mod:`kinesthetic.io.runs`, task
``tracking``, one run per orientation × reference kind), ``setup.json`` (contract of
:mod:`kinesthetic.io.setup`) and ``README.md``.

Dissertation: §7.5.1, Eq. (7.10)–(7.14), Fig. 7.6.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from kinesthetic.control.controllers import to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.sim.plants.arx import CH7_DT_S
from kinesthetic.sim.plants.soft_finger import MUJOCO_VERSION, SoftFinger
from kinesthetic.sim.virtual_lab import paper_inputs, soft_physics, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_contact import LOOP_COLUMNS
from kinesthetic.sim.virtual_lab.ch7_free_motion import (
    CONTROLLER_LABEL,
    P_RANGE_KPA,
    ch7_loop_setup,
    controller,
)
from kinesthetic.touch.references import LeadIn, Sinusoid, Triangle

SEED = 76
ORIENTATIONS = ("down", "side", "up")  # Fig. 7.6 B/F, C/G, D/H
KINDS = ("triangle", "sinusoid")  # Fig. 7.6 B–D, F–H
LOW, HIGH = 100.0, 293.0  # kΩ: the ch7_free_motion triangle (≈ 2.3–6.7 kPa at the DC gain)
PERIOD_S = 6.0  # §7.5.2
LEAD_S = 4.0  # cosine lead-in from the rest reading
DURATION_S = LEAD_S + 2 * PERIOD_S  # two periods after the lead-in
SETTLED_S = LEAD_S + PERIOD_S  # gravity_kpa: the mean command over the second period
BASE_XYZ_M = (0.0, 0.0, 0.3)  # the base high above the table: free air
RUN_COLUMNS = LOOP_COLUMNS  # the closed-loop log of the Ch. 7 runs, the base at rest
UNPUBLISHED = soft_physics.UNPUBLISHED  #: the finger's unprinted parameters (sensitivity)


def finger(orientation: str, seed: int, noise: bool = True) -> SoftFinger:
    """The soft finger on the 30° mount, curling ``orientation``, base in free air."""
    if orientation not in ORIENTATIONS:
        raise ValueError(f"orientation={orientation!r}: expected one of {list(ORIENTATIONS)}")
    f = soft_physics.soft_finger(
        "free", curl=orientation, seed=seed, **({} if noise else {"noise_std_kohm": 0})
    )
    f.set_base(*BASE_XYZ_M)
    return f


def rest_reading(orientation: str) -> float:
    """The deflated finger's reading [kΩ] settled in ``orientation`` (noise-free)."""
    return round(finger(orientation, 0, noise=False).reset(), 6)


def reference(kind: str, orientation: str = "down") -> LeadIn:
    """The triangle or the sinusoid between LOW and HIGH, after a LEAD_S cosine lead-in from the
    finger's rest reading in ``orientation``."""
    if kind == "triangle":
        base = Triangle(LOW, HIGH, PERIOD_S)
    elif kind == "sinusoid":
        base = Sinusoid(LOW, HIGH, PERIOD_S)
    else:
        raise ValueError(f"reference(kind={kind!r}): expected one of {KINDS}")
    return LeadIn(base, rest_reading(orientation), LEAD_S)


def simulate(kind: str, orientation: str, seed: int) -> pd.DataFrame:
    """One closed-loop run (the log of :func:`run_loop`); deterministic per seed."""
    log = run_loop(
        finger(orientation, seed), controller(), reference(kind, orientation), duration_s=DURATION_S
    )
    return log


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write runs.csv, runs_meta.csv, README.md and setup.json (``physics``: other values of
    :data:`UNPUBLISHED`, a sensitivity sample)."""
    with soft_physics.varied(physics):
        return _generate(Path(out_dir))


def _generate(out_dir: Path) -> list[Path]:
    logs, meta, held = [], [], {}
    for i, (kind, orientation) in enumerate((k, o) for k in KINDS for o in ORIENTATIONS):
        seed = SEED * 100 + i
        name = f"{kind}_{orientation}"
        log = simulate(kind, orientation, seed).assign(run=name)[RUN_COLUMNS]
        logs.append(log)
        held[(kind, orientation)] = float(log.loc[log.t_s >= SETTLED_S, "p_cmd_kpa"].mean())
        meta.append(
            {
                "run": name,
                "task": "tracking",
                "reference_kind": kind,
                "period_s": PERIOD_S,
                "orientation": orientation,
                "gravity_kpa": math.nan,
                "controller": CONTROLLER_LABEL,
                "threshold": math.nan,
                "seed": seed,
            }
        )
    for m in meta:
        k, o = m["reference_kind"], m["orientation"]
        m["gravity_kpa"] = round(held[(k, o)] - held[(k, "down")], 3)
    paths = write_runs(out_dir, logs, pd.DataFrame(meta), _readme(), float_format="%.6g")
    return paths + [write_setup(out_dir, setup_data())]


def setup_data() -> dict:
    """setup.json: the controller, the references, units, h, the regulator's range, the rest
    reading per orientation and the physics (``extra``)."""
    meta = finger("down", 0).meta()
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED Ch. 7 curvature tracking in three orientations (Fig. 7.6): the "
        "MuJoCo soft finger under the Kc*h controller "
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
            "rest_reading_kohm": {o: rest_reading(o) for o in ORIENTATIONS},
            "physics": {
                "plant": "kinesthetic.sim.plants.soft_finger.SoftFinger",
                **{k: v for k, v in meta.items() if k not in ("scene", "curl", "seed")},
                "base_xyz_m": list(BASE_XYZ_M),
            },
        },
    }


def _readme() -> str:
    rest = " / ".join(f"{rest_reading(o):.1f}" for o in ORIENTATIONS)
    ph = finger("down", 0).physics
    return f"""# ch7_orientations — SIMULATED Ch. 7 curvature tracking in three orientations (Fig. 7.6)

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_orientations`
(`lib/kinesthetic/sim/virtual_lab/ch7_orientations.py`), master seed {SEED} (each run's
measurement-noise seed is in its meta row), MuJoCo {MUJOCO_VERSION}, single-threaded; regenerating
gives byte-identical files (tested).

## Model (§7.4–7.5.1)
- Finger: `kinesthetic.sim.plants.soft_finger.SoftFinger`, the MuJoCo soft pneumatic finger ({ph.n_segments}
  compliant-hinge segments, {ph.length_m} m, {ph.mass_kg} kg; pressure a bending moment behind the
  regulator's lag), calibrated once — curling down on the 30° mount, in free space — to the printed ARX
  model (7.10)–(7.11), h = {CH7_DT_S} s; reading noise σ = {ph.noise_std_kohm:g} kΩ. Nothing here is tuned to Fig. 7.6.
- Orientation (Fig. 7.6 B/F down, C/G side, D/H up): the same finger on the 30° mount (§7.5.2) with its
  curl plane turned 0°, 90°, 180° about its axis. **Gravity comes from the physics** (it acts on the
  finger's mass), not from a pressure offset: the deflated finger reads {rest} kΩ down / side / up.
  `gravity_kpa` in runs_meta.csv is measured: the mean command over t ≥ {SETTLED_S:g} s minus that of the
  run curling down with the same reference.
- Controller: the one of `ch7_free_motion`, Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25
  (Eq. 7.13 with the Kc·h reading of Eq. 7.14), commands clamped to {P_RANGE_KPA[0]:g}–{P_RANGE_KPA[1]:g} kPa
  with anti-windup; run by `kinesthetic.control.loop.run_loop`.
- References: a {LEAD_S:g} s cosine lead-in from the rest reading, then the {PERIOD_S:g} s triangle or the sinusoid
  (1 − cos)/2 between {LOW:g} and {HIGH:g} kΩ (the `ch7_free_motion` triangle), {DURATION_S:g} s per run
  (two periods after the lead-in); the base in free air at {BASE_XYZ_M} m.

## runs.csv / runs_meta.csv (contract `kinesthetic.io.runs`)
Every sample of `run_loop`'s log: `run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ],
`p_cmd_kpa`, `p_meas_kpa` [kPa] (commanded, applied), `mode`, `touch` (no detector: False),
`contact_truth` (the touch sensors: False, free air).
Meta: `run` (kind_orientation), `task` (tracking), `reference_kind` (triangle | sinusoid),
`period_s`, `orientation` (down | side | up), `gravity_kpa` (measured, see above), `controller`,
`threshold` (empty: no detector), `seed`.

## setup.json (contract `kinesthetic.io.setup`)
`reproduces: "ch7"`, units (y kOhm, p kPa), `h_s`, the actuator range, the controller, the two
references, and in `extra` the rest reading per orientation and the physics (every SoftFinger
parameter). No thresholds: Fig. 7.6 has no detector.
"""
