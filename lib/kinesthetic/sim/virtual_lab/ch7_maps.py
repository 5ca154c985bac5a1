"""Dataset ``ch7_maps``: the §7.6 workspace scans (Fig. 7.9G–I) on the MuJoCo soft finger.

SIMULATED with the finger, controller and edge block of dataset ``ch7_contact`` (imported from
:mod:`kinesthetic.sim.virtual_lab.ch7_contact`, not redefined):
:class:`kinesthetic.sim.plants.soft_finger.SoftFinger` on the 30° mount, trailing the sweep, at the
drag height of ``ch7_contact``, Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)²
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
from kinesthetic.io.scenes import scene_to_dict
from kinesthetic.sim import scenes
from kinesthetic.sim.plants.arx import CH7_DT_S
from kinesthetic.sim.scenes import get_scene
from kinesthetic.sim.virtual_lab import ch7_contact as c7
from kinesthetic.sim.virtual_lab import paper_inputs, soft_physics, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_free_motion import ch7_loop_setup
from kinesthetic.touch.mapping import raster_passes

SEED = 78
PASS_STEP_M = 0.008  # §7.6: "half the width of the finger, 0.008m"
#: the §7.6 passes: along +x from 0 over the sweep, PASS_STEP_M apart, y = −0.068 … 0.068 m
PASSES = raster_passes(0.0, c7.SWEEP_M, (-0.068, 0.068), PASS_STEP_M)
PASS_Y_M = tuple(float(v) for v in np.round(PASSES["y0_m"].to_numpy(), 6))
ANTIWINDUP = "save_freeze_restore"  # the variant ch7_contact shows to find every edge (README)
SCENES: tuple[str, ...] = tuple(c7.EDGE_SCENES)  # boxes_gap_0mm, boxes_gap_60mm, boxes_gap_90mm
KEEP_FROM_S = c7.SWEEP_T0_S - 1.0  # the log starts 1 s before the sweep (the lead-in is not kept)
RUN_COLUMNS = c7.RUN_COLUMNS  # the same closed-loop log as the compliant-touch runs
UNPUBLISHED = soft_physics.UNPUBLISHED  #: the finger's unprinted parameters (sensitivity)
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


def _pass(scene: str, y_m: float, seed: int) -> pd.DataFrame:
    """One pass: the ch7_contact drag with the base at across-position ``y_m``."""
    return c7.drag_run(scene, seed, ANTIWINDUP, y_m)


def run_specs() -> list[tuple[dict, str, float]]:
    """(meta row, scene name, across-position y [m]) of every pass, in the order written."""
    out = []
    for i, name in enumerate(SCENES):
        for k, y_m in enumerate(PASS_Y_M):
            meta = {
                "run": f"map_{name.removeprefix('boxes_')}_p{k:02d}",
                "task": "raster",
                "scene": name,
                "pass": k,
                "reference_kind": "constant",
                "reference_level": c7.EDGE_LEVEL,
                "threshold": c7.T_CONSTANT,
                "blocked_gain": "",
                "antiwindup": ANTIWINDUP,
                "controller": c7.CONTROLLER_LABEL,
                "seed": SEED * 1000 + 100 * i + k,
            }
            out.append((meta, name, y_m))
    return out


def pass_log(meta: dict, scene: str, y_m: float) -> pd.DataFrame:
    """One pass simulated and cut and rounded as written to runs.csv."""
    log = _pass(scene, y_m, int(meta["seed"]))
    log = log[log["t_s"] >= KEEP_FROM_S - 1e-9].copy()
    log.insert(0, "run", meta["run"])
    log = log[RUN_COLUMNS].round(ROUNDING)
    log["error"] = (log["ref"] - log["y"]).round(ROUNDING["error"])
    log[list(ROUNDING)] += 0.0  # no "-0"
    log["touch"] = log["touch"].astype(int)
    log["contact_truth"] = log["contact_truth"].astype(int)
    return log


def meta_table() -> pd.DataFrame:
    """runs_meta.csv without simulating."""
    return pd.DataFrame([m for m, _, _ in run_specs()], columns=META_COLUMNS)


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write setup.json, runs.csv, runs_meta.csv and README.md into ``out_dir`` (``physics``: other
    values of :data:`UNPUBLISHED`, a sensitivity sample)."""
    out_dir = Path(out_dir)
    with soft_physics.varied(physics):
        logs = [pass_log(*spec) for spec in run_specs()]
        return [write_setup(out_dir, setup_data())] + write_runs(
            out_dir, logs, meta_table(), readme_text()
        )


def setup_data() -> dict:
    """setup.json: the on-board controller (the runs' ``controller`` label), the §7.6 threshold, the
    reference, the three scenes' true geometry and the scan constants."""
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED §7.6 workspace scans: the MuJoCo soft finger "
        "(kinesthetic.sim.virtual_lab.ch7_maps)",
        "contact_sign": c7.contact_sign(),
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
            "physics": c7.physics_block(),
        },
        "kinematics": c7.kinematics(),
    }


def readme_text() -> str:
    """README.md of the dataset."""
    boxes = get_scene(SCENES[1]).objects
    # verbatim README text: its long lines cannot be wrapped without changing the file
    return f"""# ch7_maps — SIMULATED §7.6 workspace scans (Fig. 7.9G–I): the MuJoCo soft finger

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_maps` (`lib/kinesthetic/sim/virtual_lab/ch7_maps.py`),
master seed {SEED} (run seed = {SEED}·1000 + 100·scene index + pass index, in `runs_meta.csv`), MuJoCo, single-threaded;
regenerating gives byte-identical files on one machine (`tests/test_regeneration.py` compares setup.json,
runs_meta.csv and this README byte for byte and three passes statistically: release snaps are sensitive to
floating-point details). Generation: about 2 minutes on one core (54 passes).

## Model (the drags of `ch7_contact`, reused by import)
- Finger: `kinesthetic.sim.plants.soft_finger.SoftFinger`, the MuJoCo soft pneumatic finger (segment chain with
  compliant hinges, pressure as a bending moment behind the regulator's lag, gravity on its mass, touch sensors
  for `contact_truth`), calibrated once in free space to the printed ARX model (7.10)–(7.11), nothing fitted to
  the scans; MuJoCo {soft_physics.soft_finger("free").meta()["mujoco_version"]}, single-threaded. On the 30° mount (§7.5.2), extending along −x from the
  base (trailing), curling down; the base at z = {c7.drag_base_z()} m (chosen in `ch7_contact`: the free finger's
  underside at the 38 kPa level reaches {1e3 * c7.DRAG_DEPTH_M:g} mm below the lowest box top). The finger is 16 mm wide
  (capsules of radius {soft_physics.soft_finger("free").physics.radius_m} m): a pass meets a box when the finger overlaps its y-extent.
- Controller: Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15 s (Eq. 7.13, Kc·h reading of
  Eq. 7.14), 0–50 kPa, with the **save/freeze/restore** anti-windup (Ch. 6's rule, `SaveFreezeRestore`, save the
  command while |e| < {c7.SAVE_BELOW:g} kΩ, hold it while the edge block is set, restore on release) — `ch7_contact`
  runs both rules on the same drags; notebook 07 shows that with the text's rule (integration stopped at pressure
  saturation) the recovery from 50 kPa after a box bridges the gaps.
- Reference: constant {c7.EDGE_LEVEL:.1f} kΩ = the DC signal of {c7.EDGE_PRESSURE_KPA:g} kPa (§7.6), reached by a
  {c7.EDGE_LEAD_S:g} s cosine lead-in from the rest reading; edge block T = {c7.T_CONSTANT:g} kΩ (§7.6) with the 4-sample debounce,
  armed when the sweep starts.
- `setup.json` `kinematics`: the finger's true constant-curvature kinematics (κ = curvature_per_unit·(y − y_flat),
  arc of length_m from the base position, the mount) for placing contacts in the world (notebook 08).

## Scan and scenes
- {len(PASS_Y_M)} passes per scene, each a run: the base at z = {c7.drag_base_z()} m and y = {PASS_Y_M[0]} … {PASS_Y_M[-1]} m in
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
`touch` (edge block output, 0/1), `contact_truth` (0/1: the finger's touch sensors report a force), `x_m`,
`y_m`, `z_m` [m] (base position). Rounded to 0.01 kΩ, 0.001 kPa, 0.1 mm.
## runs_meta.csv
`run`, `task` (raster), `scene`, `pass` (index across), `reference_kind` (constant), `reference_level` [kΩ],
`threshold` [kΩ], `blocked_gain` (empty: no blocked gain in the physics), `antiwindup`, `controller`, `seed`.

## setup.json — what the notebooks need to know about these experiments
Read by `kinesthetic.io.load_setup`: `reproduces: "ch7"` (notebook 08 compares with the dissertation), `contact_sign`
(the simulated sensor rises as the finger curls), units
kΩ / kPa, h = {CH7_DT_S} s, the actuator range 0–50 kPa, the on-board controller keyed by the `controller` label
(with save/freeze/restore), the threshold of the constant reference ({c7.T_CONSTANT:g} kΩ), the reference, the true
geometry of the three scenes in the world frame (table z = 0), and in `extra` the pass step, sweep speed and start,
the physics (`physics`) and the kinematics (`kinematics`).
"""  # noqa: E501
