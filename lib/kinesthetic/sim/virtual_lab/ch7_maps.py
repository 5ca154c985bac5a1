"""Dataset ``ch7_maps``: the §7.6 workspace scans (Fig. 7.9G–I) on the ARX soft finger with box contact.

SIMULATED with the finger, controller and edge block of dataset ``ch7_contact`` (imported from
:mod:`kinesthetic.sim.virtual_lab.ch7_contact`, not redefined):
:class:`kinesthetic.sim.plants.arx_contact.ArxContactFinger`
around the published ARX model (Eq. 7.10–7.11, h = 0.15 s), Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)²
(Eq. 7.13, Kc·h reading of Eq. 7.14, 0–50 kPa) wrapped in the save/freeze/restore anti-windup, a constant
reference at the DC signal of 38 kPa, the edge block T = 4 kΩ with the 4-sample debounce.

The scan (§7.6): passes along the sweep axis (the Stretch's z, here x) at 0.01 m/s, the base stepped
0.008 m ("half the width of the finger") across (here y) between passes, over the three scenes of
§7.5.4/§7.6 — the boxes 40.9, 49.3, 55.4 mm high, 0.03 m along the sweep × 0.095 m across, touching,
60 mm and 90 mm apart (:func:`kinesthetic.sim.scenes.get_scene`, as ``ch7_contact``).

Dissertation: §7.5.4, §7.6, Fig. 7.9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.control.controllers import to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.io.scenes import Scene, scene_to_dict
from kinesthetic.sim import scenes
from kinesthetic.sim.plants.arx import CH7_DT_S
from kinesthetic.sim.scenes import get_scene
from kinesthetic.sim.virtual_lab import ch7_contact as c7
from kinesthetic.sim.virtual_lab import paper_inputs, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_free_motion import ch7_loop_setup
from kinesthetic.touch.mapping import raster_passes
from kinesthetic.touch.references import Constant, LeadIn

SEED = 78
PASS_STEP_M = 0.008  # §7.6: "half the width of the finger, 0.008m"
#: the §7.6 passes: along +x from 0 over the sweep, PASS_STEP_M apart, y = −0.068 … 0.068 m
PASSES = raster_passes(0.0, c7.SWEEP_M, (-0.068, 0.068), PASS_STEP_M)
PASS_Y_M = tuple(float(v) for v in np.round(PASSES["y0_m"].to_numpy(), 6))
ANTIWINDUP = "save_freeze_restore"  # the variant ch7_contact shows to find every edge (README)
SCENES: tuple[str, ...] = tuple(c7.EDGE_SCENES)  # boxes_gap_0mm, boxes_gap_60mm, boxes_gap_90mm
KEEP_FROM_S = c7.SWEEP_T0_S - 1.0  # the log starts 1 s before the sweep (the lead-in is not kept)
SWEEP_S = c7.SWEEP_T0_S + c7.SWEEP_M / c7.SWEEP_SPEED + c7.SWEEP_SPEED / c7.SWEEP_ACCEL + 1.0
RUN_COLUMNS = c7.RUN_COLUMNS  # the same closed-loop log as the compliant-touch runs
META_COLUMNS = [
    "run",
    "task",
    "scene",
    "pass",
    "reference_kind",
    "reference_level",
    "threshold",
    "blocked_gain",
    "antiwindup",
    "controller",
    "seed",
]
#: decimals kept per column (1e-2 kΩ, 1e-3 kPa, 0.1 mm; the base moves 1.5 mm per sample)
ROUNDING = {
    "t_s": 2,
    "ref": 2,
    "y": 2,
    "error": 2,
    "p_cmd_kpa": 3,
    "p_meas_kpa": 3,
    "x_m": 4,
    "y_m": 4,
    "z_m": 4,
}


def _pass(scene: Scene, y_m: float, seed: int) -> pd.DataFrame:
    """One pass: the ch7_contact drag with the base at across-position ``y_m``."""
    k_arm = int(round(c7.SWEEP_T0_S / CH7_DT_S))

    def path(t: float) -> dict:
        return {**c7.sweep(t), "y": y_m}

    plant = c7.finger(scene, seed, direction=-1)
    plant.set_base(0.0, y_m, c7.BASE_Z_M)
    return run_loop(
        plant,
        c7.drag_controller(ANTIWINDUP),
        LeadIn(Constant(c7.EDGE_LEVEL), 0.0, c7.EDGE_LEAD_S),
        duration_s=SWEEP_S,
        detector=c7.ArmedEdgeDetector(c7.T_CONSTANT, k_arm),
        base_path=path,
    )


def _runs() -> list[tuple[dict, pd.DataFrame]]:
    out = []
    for i, name in enumerate(SCENES):
        scene = get_scene(name)
        for k, y_m in enumerate(PASS_Y_M):
            seed = SEED * 1000 + 100 * i + k
            run = f"map_{name.removeprefix('boxes_')}_p{k:02d}"
            meta = {
                "run": run,
                "task": "raster",
                "scene": name,
                "pass": k,
                "reference_kind": "constant",
                "reference_level": c7.EDGE_LEVEL,
                "threshold": c7.T_CONSTANT,
                "blocked_gain": c7.BLOCKED_GAIN,
                "antiwindup": ANTIWINDUP,
                "controller": c7.CONTROLLER_LABEL,
                "seed": seed,
            }
            out.append((meta, _pass(scene, y_m, seed)))
    return out


def generate(out_dir: Path) -> list[Path]:
    """Write setup.json, runs.csv, runs_meta.csv and README.md into ``out_dir``."""
    out_dir = Path(out_dir)
    runs = _runs()
    logs = []
    for meta, log in runs:
        log = log[log["t_s"] >= KEEP_FROM_S - 1e-9].copy()
        log.insert(0, "run", meta["run"])
        log = log[RUN_COLUMNS].round(ROUNDING)
        log["error"] = (log["ref"] - log["y"]).round(ROUNDING["error"])
        log[list(ROUNDING)] += 0.0  # no "-0"
        log["touch"] = log["touch"].astype(int)
        log["contact_truth"] = log["contact_truth"].astype(int)
        logs.append(log)
    meta = pd.DataFrame([m for m, _ in runs], columns=META_COLUMNS)
    return [write_setup(out_dir, setup_data())] + write_runs(out_dir, logs, meta, readme_text())


def setup_data() -> dict:
    """setup.json: the on-board controller (the runs' ``controller`` label), the §7.6 threshold, the
    reference, the three scenes' true geometry and the scan constants."""
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED §7.6 workspace scans: ARX soft finger with box contact "
        "(kinesthetic.sim.virtual_lab.ch7_maps)",
        **ch7_loop_setup(
            {
                c7.CONTROLLER_LABEL: to_entry(
                    c7.drag_controller(ANTIWINDUP),
                    "Eq. (7.13), Kc*h reading of Eq. (7.14), with the Ch. 6 save/freeze/restore rule",
                )
            },
            c7.CONTROLLER_LABEL,
        ),
        "thresholds": {"constant": c7.T_CONSTANT},
        "references": {
            "scan": {
                "kind": "constant",
                "lead_in_s": c7.EDGE_LEAD_S,
                "level": c7.EDGE_LEVEL,
                "pressure_kpa": c7.EDGE_PRESSURE_KPA,
            }
        },
        "scenes": {name: {"frame": "world", **scene_to_dict(get_scene(name))} for name in SCENES},
        "extra": {
            "paper_inputs": paper_inputs("ch7_maps"),
            "pass_step_m": PASS_STEP_M,
            "sweep_speed_mps": c7.SWEEP_SPEED,
            "sweep_start_s": c7.SWEEP_T0_S,
            "save_below": c7.SAVE_BELOW,
        },
    }


def readme_text() -> str:
    """README.md of the dataset."""
    boxes = get_scene(SCENES[1]).objects
    # verbatim README text: its long lines cannot be wrapped without changing the file
    return f"""# ch7_maps — SIMULATED §7.6 workspace scans (Fig. 7.9G–I): ARX soft finger + box contact

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_maps` (`lib/kinesthetic/sim/virtual_lab/ch7_maps.py`),
master seed {SEED} (run seed = {SEED}·1000 + 100·scene index + pass index, in `runs_meta.csv`); regenerating
gives byte-identical files (tested).

## Model (the drags of `ch7_contact`, reused by import)
- Finger: `kinesthetic.sim.plants.arx.ArxFinger` (published ARX model, Eq. 7.10–7.11, h = 0.15 s, equation noise
  σ = {c7.NOISE_STD:g} kΩ, regulator 0–50 kPa) inside `kinesthetic.sim.plants.arx_contact.ArxContactFinger`: a planar
  constant-curvature arc (0.08 m, 135° at the DC signal of 50 kPa — assumptions of `ch7_contact`), extending
  along −x from the base (trailing) and curling down; the signal is capped at the contact level with the
  blocked gain κ = {c7.BLOCKED_GAIN:g} (calibrated in `ch7_contact` to the 4.65 s touch of Fig. 7.8D). The
  model is planar: a box is met when the pass's base y lies within its y-extent (the finger's 16 mm width
  is not modelled).
- Controller: Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15 s (Eq. 7.13, Kc·h reading of
  Eq. 7.14), 0–50 kPa, with the **save/freeze/restore** anti-windup (Ch. 6's rule, `SaveFreezeRestore`, save the
  command while |e| < {c7.SAVE_BELOW:g} kΩ, hold it while the edge block is set, restore on release).
  **Why this one and not the text's Ch. 7 rule** (integration stopped at pressure saturation): dataset
  `ch7_contact` runs both on the same drags, and notebook 07 shows that with the saturation rule the command
  sits at 50 kPa on a box and the identified model needs ≈ 5 s (≈ 50 mm of sweep) to come back under T after
  each box, so the back edges are found late and the 60 mm gaps are bridged (the boxes merge); with
  save/freeze/restore every edge is found a few mm after the true contact change in all three scenes.
- Reference: constant {c7.EDGE_LEVEL:.1f} kΩ = the DC signal of {c7.EDGE_PRESSURE_KPA:g} kPa (§7.6), reached by a
  {c7.EDGE_LEAD_S:g} s cosine lead-in from rest; edge block T = {c7.T_CONSTANT:g} kΩ (§7.6) with the 4-sample debounce,
  armed when the sweep starts.

## Scan and scenes
- {len(PASS_Y_M)} passes per scene, each a run: the base at z = {c7.BASE_Z_M} m and y = {PASS_Y_M[0]} … {PASS_Y_M[-1]} m in
  steps of {PASS_STEP_M} m (§7.6: "half the width of the finger, 0.008m"), swept along +x over {c7.SWEEP_M} m at
  {c7.SWEEP_SPEED} m/s from t = {c7.SWEEP_T0_S:g} s (trapezoidal profile, {c7.SWEEP_ACCEL} m/s²). The dissertation sweeps along the
  Stretch's z and drives the base in x between passes; here the sweep is x and the step y. Each pass
  starts from rest with the lead-in (the text does not say whether the finger stays inflated between
  passes); **only the samples from t = {KEEP_FROM_S:g} s on are written** (1 s before the sweep starts).
- Scenes (`scene` column): `boxes_gap_0mm` (touching), `boxes_gap_60mm`, `boxes_gap_90mm` — three boxes
  {", ".join(f"{1e3 * o.height:g}" for o in boxes)} mm high in the order met along +x, {scenes.CH7_BOX_LEN_M} m along x ×
  {scenes.CH7_BOX_WIDTH_M} m along y (the printed 0.095 × 0.03 m; which side lies along the sweep is not printed), centred
  on y = 0, the first front edge at x = {scenes.CH7_BOX_X0_M} m. Ground truth: `setup.json` (`scenes`), from `kinesthetic.sim.scenes.get_scene(name)`
  (footprints, heights; the same geometry as `ch7_contact`).

## runs.csv (contract `kinesthetic.io.runs`)
`run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ], `p_cmd_kpa`, `p_meas_kpa` [kPa], `mode` (track),
`touch` (edge block output, 0/1), `contact_truth` (0/1: the free signal exceeds the contact level), `x_m`,
`y_m`, `z_m` [m] (base position). Rounded to 0.01 kΩ, 0.001 kPa, 0.1 mm.
## runs_meta.csv
`run`, `task` (raster), `scene`, `pass` (index across), `reference_kind` (constant), `reference_level` [kΩ],
`threshold` [kΩ], `blocked_gain` (κ), `antiwindup`, `controller`, `seed`.

## setup.json — what the notebooks need to know about these experiments
Read by `kinesthetic.io.load_setup`: `reproduces: "ch7"` (notebook 08 compares with the dissertation), units
kΩ / kPa, h = {CH7_DT_S} s, the actuator range 0–50 kPa, the on-board controller keyed by the `controller` label
(with save/freeze/restore), the threshold of the constant reference ({c7.T_CONSTANT:g} kΩ), the reference, the true
geometry of the three scenes in the world frame (table z = 0), and in `extra` the pass step, sweep speed and start.
"""  # noqa: E501
