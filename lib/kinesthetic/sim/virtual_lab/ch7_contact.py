"""Dataset ``ch7_contact``: the Ch. 7 contact tasks on the ARX soft finger with a geometric contact model.

SIMULATED with :class:`kinesthetic.sim.plants.arx_contact.ArxContactFinger` around
:class:`kinesthetic.sim.plants.arx.ArxFinger` (the published model, Eq. 7.10–7.11, h = 0.15 s), the
controller ``DiscreteController.double_integrator(0.25, [0.35, 0.85], 0.15, gain_scale=0.15)``
(Eq. 7.13 with the Kc·h reading of Eq. 7.14; 0–50 kPa with conditional-integration anti-windup)
and :func:`kinesthetic.control.loop.run_loop`:

- compliant touch (§7.5.3, Fig. 7.8): the 0.03 m box of §5.3.2 (base 0.057 m above the table,
  tip 0.0358 m above it, box front edge 0.0174 m from the tip), a ramp-then-triangle reference,
  latched block T = 22 kΩ (Eq. 7.15), light (Eq. 7.16) and firm (Eq. 7.17) holds; plus the firm
  touch on a rigid cap (κ = 0) and the same reference in free air (the free error must stay < T);
- edges (§7.5.4, Fig. 7.9D–F): a constant reference at the DC signal of 38 kPa, the finger dragged
  along +x at 0.01 m/s over three boxes 40.9, 49.3, 55.4 mm high with gaps 0, 60, 90 mm, edge
  block T = 4 kΩ with the 4-sample debounce; plus the constant reference in free air.

Dissertation: §7.5.3–7.5.4, §7.6, Fig. 7.8–7.9.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore, to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.ident.sysid import arx_dcgain
from kinesthetic.io.scenes import BasePose, Scene, scene_to_dict
from kinesthetic.sim import scenes
from kinesthetic.sim.plants.arx import CH7_A, CH7_B, CH7_DT_S
from kinesthetic.sim.plants.arx_contact import ArxContactFinger
from kinesthetic.sim.plants.static_map import FingerGeometry, contact_level_for_box
from kinesthetic.sim.scenes import get_scene
from kinesthetic.sim.virtual_lab import motion, paper_inputs, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_free_motion import (  # the finger and noise of ch7_free_motion
    NOISE_STD,
    P_RANGE_KPA,
    RIPPLE_DEFLATE_KPA,
    RIPPLE_INFLATE_KPA,
    arx_finger,
    ch7_loop_setup,
)
from kinesthetic.touch.detection import EdgeDetector, ThresholdDetector
from kinesthetic.touch.references import Constant, LeadIn, TouchSwitched, Triangle

SEED = 77
KC, ZEROS = 0.25, (0.35, 0.85)  # Eq. (7.13)
DC_GAIN = arx_dcgain(CH7_A, CH7_B)  # kΩ per kPa of the published model
FULL_SCALE = (
    DC_GAIN * P_RANGE_KPA[1]
)  # the full bend (135°) at the DC signal of 50 kPa (assumption)
GEOMETRY = FingerGeometry()  # 0.08 m arc, 135° full bend, §5.3.2 rest pose (assumptions, as Ch. 5)
BLOCKED_GAIN = 0.12  # κ: calibrated so the firm touch is detected at ≈ 4.65 s (Fig. 7.8D)
T_CONSTANT, T_PERIODIC = 4.0, 22.0  # §7.5.2 / §7.5.3–7.5.4 thresholds (kΩ)
PERIOD_S, TRI_SPAN = (
    6.0,
    193.0,
)  # the ch7_free_motion triangle (6 s, span 193 kΩ: its T = 22 applies)
TOUCH_LOW = (
    620.0  # kΩ: the triangle's low level, reached by the lead-in; calibrated: impeded ≈ 3.5 s
)
LEAD_S = 4.0  # touch: cosine lead-in from rest
EDGE_LEAD_S = (
    8.0  # drags: cosine lead-in from rest to the 38 kPa level (its transient is over by ≈ 11 s)
)
LIGHT_LAMBDA = 1.0  # λ of Eq. (7.16), 1/s
TOUCH_DURATION_S = 12.0
EDGE_PRESSURE_KPA = 38.0  # §7.6: "an inflation value of roughly 38 kPa (5.5 PSI)"
EDGE_LEVEL = DC_GAIN * EDGE_PRESSURE_KPA
SWEEP_SPEED, SWEEP_ACCEL = 0.01, 0.02  # m/s (§7.6), m/s² (chosen, as ch7_free_motion)
SWEEP_T0_S, SWEEP_M = (
    EDGE_LEAD_S + 4.0,
    0.50,
)  # sweep start (lead-in + 4 s settling; the block is armed here), length
SAVE_BELOW = 0.25  # the Ch. 6 save/freeze/restore variant: save the command while |e| < 0.25 (§6.5)
BASE_Z_M = (
    scenes.CH7_DRAG_BASE_Z_M
)  # the drags' base height (the edge scenes of kinesthetic.sim.scenes)
EDGE_SCENES = scenes.CH7_EDGE_GAPS_M  # scene name → gap [m]
FREE_SCENE = Scene(
    "free", (), BasePose(0.0, 0.0, BASE_Z_M), "no objects"
)  # free air, base at the drag height
RUN_COLUMNS = [
    "run",
    "t_s",
    "ref",
    "y",
    "error",
    "p_cmd_kpa",
    "p_meas_kpa",
    "mode",
    "touch",
    "contact_truth",
    "x_m",
    "y_m",
    "z_m",
]
META_COLUMNS = [
    "run",
    "task",
    "scene",
    "reference_kind",
    "period_s",
    "reference_level",
    "threshold",
    "blocked_gain",
    "antiwindup",
    "controller",
    "seed",
]
CONTROLLER_LABEL = "Kc*h*(z-0.35)(z-0.85)/(z-1)^2, Kc=0.25, h=0.15, 0-50 kPa"


class ArmedEdgeDetector(EdgeDetector):
    """The edge block held reset until sample ``k_arm`` (§7.5.4: "before activating … the output of the
    block is reset", i.e. before the arm starts the sweep), then :class:`EdgeDetector`."""

    def __init__(self, threshold: float, k_arm: int) -> None:
        self.k_arm = int(k_arm)
        super().__init__(threshold)

    def reset(self) -> None:
        super().reset()
        self._seen = -1

    def update(self, error: float) -> bool:
        self._seen += 1
        if self._seen < self.k_arm:
            return False
        return super().update(error)


def controller() -> DiscreteController:
    """Eq. (7.13), Kc·h reading of (7.14), 0–50 kPa, conditional-integration anti-windup."""
    return DiscreteController.double_integrator(
        KC, list(ZEROS), CH7_DT_S, gain_scale=CH7_DT_S, u_min=P_RANGE_KPA[0], u_max=P_RANGE_KPA[1]
    )


def finger(
    scene: Scene, seed: int, blocked_gain: float = BLOCKED_GAIN, direction: int = 1
) -> ArxContactFinger:
    """The ARX finger (noise of ch7_free_motion) with the geometric contact model in ``scene``."""
    arx = arx_finger(seed)
    return ArxContactFinger(
        arx, scene, FULL_SCALE, geometry=GEOMETRY, direction=direction, blocked_gain=blocked_gain
    )


def touch_reference() -> LeadIn:
    """Cosine lead-in from rest to TOUCH_LOW in LEAD_S, then the 6 s triangle of span 193 kΩ."""
    return LeadIn(Triangle(TOUCH_LOW, TOUCH_LOW + TRI_SPAN, PERIOD_S), 0.0, LEAD_S)


def sweep(t: float) -> dict:
    """Base target at t: along +x from 0 over SWEEP_M from SWEEP_T0_S, trapezoidal velocity profile."""
    x, _ = motion.trapezoid(t, SWEEP_T0_S, SWEEP_M, SWEEP_SPEED, SWEEP_ACCEL)
    return {"x": x, "y": 0.0, "z": BASE_Z_M}


def drag_controller(antiwindup: str):
    """``"saturation"``: :func:`controller` (integration stops at the pressure limit, §7.6);
    ``"save_freeze_restore"``: wrapped in Ch. 6's rule (:class:`SaveFreezeRestore`, hold the saved command)."""
    if antiwindup == "saturation":
        return controller()
    if antiwindup == "save_freeze_restore":
        return SaveFreezeRestore(controller(), SAVE_BELOW, hold="saved")
    raise ValueError(
        f"drag_controller(antiwindup={antiwindup!r}): expected 'saturation' or 'save_freeze_restore'"
    )


def _runs() -> list[tuple[dict, pd.DataFrame]]:
    out = []
    ts = get_scene("touch_box")
    sweep_s = SWEEP_T0_S + SWEEP_M / SWEEP_SPEED + SWEEP_SPEED / SWEEP_ACCEL + 1.0
    k_arm = int(round(SWEEP_T0_S / CH7_DT_S))

    def add(meta: dict, log: pd.DataFrame) -> None:
        out.append(({**{c: "" for c in META_COLUMNS}, **meta, "controller": CONTROLLER_LABEL}, log))

    seed = SEED * 100
    log = run_loop(
        finger(FREE_SCENE, seed),
        controller(),
        touch_reference(),
        duration_s=TOUCH_DURATION_S,
        detector=ThresholdDetector(T_PERIODIC),
    )
    add(
        {
            "run": "free_triangle",
            "task": "free_motion",
            "scene": "free",
            "reference_kind": "triangle",
            "period_s": PERIOD_S,
            "reference_level": TOUCH_LOW + TRI_SPAN,
            "threshold": T_PERIODIC,
            "antiwindup": "saturation",
            "seed": seed,
        },
        log,
    )
    for rule, kappa in (("light", BLOCKED_GAIN), ("firm", BLOCKED_GAIN), ("firm", 0.0)):
        seed = SEED * 100 + 1  # the same finger noise: the runs differ only after the detection
        name = f"touch_{rule}" + ("_rigid" if kappa == 0 else "")
        ref = TouchSwitched(touch_reference(), rule, CH7_DT_S, lam=LIGHT_LAMBDA)
        log = run_loop(
            finger(ts, seed, kappa),
            controller(),
            ref,
            duration_s=TOUCH_DURATION_S,
            detector=ThresholdDetector(T_PERIODIC),
        )
        add(
            {
                "run": name,
                "task": f"touch_{rule}",
                "scene": ts.name,
                "reference_kind": "triangle",
                "period_s": PERIOD_S,
                "reference_level": TOUCH_LOW + TRI_SPAN,
                "threshold": T_PERIODIC,
                "blocked_gain": kappa,
                "antiwindup": "saturation",
                "seed": seed,
            },
            log,
        )
    for i, name in enumerate(("free", *EDGE_SCENES)):
        seed = SEED * 100 + 10 + i
        for aw in ("saturation",) if name == "free" else ("saturation", "save_freeze_restore"):
            log = run_loop(
                finger(FREE_SCENE if name == "free" else get_scene(name), seed, direction=-1),
                drag_controller(aw),
                LeadIn(Constant(EDGE_LEVEL), 0.0, EDGE_LEAD_S),
                duration_s=sweep_s,
                detector=ArmedEdgeDetector(T_CONSTANT, k_arm),
                base_path=sweep,
            )
            run = "free_constant" if name == "free" else f"drag_{name.removeprefix('boxes_')}"
            add(
                {
                    "run": run + ("_sfr" if aw == "save_freeze_restore" else ""),
                    "task": "free_motion" if name == "free" else "drag",
                    "scene": name,
                    "reference_kind": "constant",
                    "reference_level": EDGE_LEVEL,
                    "threshold": T_CONSTANT,
                    "blocked_gain": "" if name == "free" else BLOCKED_GAIN,
                    "antiwindup": aw,
                    "seed": seed,
                },
                log,
            )
    return out


#: decimals kept per column (1e-3 kΩ, 1e-4 kPa, µm)
ROUNDING = {
    "t_s": 3,
    "ref": 3,
    "y": 3,
    "error": 3,
    "p_cmd_kpa": 4,
    "p_meas_kpa": 4,
    "x_m": 6,
    "y_m": 6,
    "z_m": 6,
}


def generate(out_dir: Path) -> list[Path]:
    """Write setup.json, runs.csv, runs_meta.csv and README.md into ``out_dir``."""
    out_dir = Path(out_dir)
    runs = _runs()
    logs = []
    for meta, log in runs:
        log = log.copy()
        log.insert(0, "run", meta["run"])
        log = log[RUN_COLUMNS].round(ROUNDING)
        log["error"] = (log["ref"] - log["y"]).round(ROUNDING["error"])
        log[list(ROUNDING)] += 0.0  # no "-0"
        logs.append(log)
    meta = pd.DataFrame([m for m, _ in runs], columns=META_COLUMNS)
    return [write_setup(out_dir, setup_data())] + write_runs(out_dir, logs, meta, readme_text())


def setup_data() -> dict:
    """setup.json: the controllers (keyed by the runs' ``controller`` label), the §7.5 thresholds, the
    references, every scene's true geometry and the constants notebook 07 checks the runs against."""
    label_sfr = f"{CONTROLLER_LABEL}, save/freeze/restore"
    touch = get_scene("touch_box")
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED Ch. 7 contact tasks: ARX soft finger with a geometric contact model "
        "(kinesthetic.sim.virtual_lab.ch7_contact)",
        **ch7_loop_setup(
            {
                CONTROLLER_LABEL: to_entry(
                    controller(),
                    "Eq. (7.13), Kc*h reading of Eq. (7.14), integration stopped at the pressure limit",
                ),
                label_sfr: to_entry(
                    drag_controller("save_freeze_restore"),
                    "the same, wrapped in the Ch. 6 save/freeze/restore rule",
                ),
            },
            CONTROLLER_LABEL,
        ),
        "thresholds": {"triangle": T_PERIODIC, "constant": T_CONSTANT},
        "references": {
            "touch": {
                "kind": "triangle",
                "lead_in_s": LEAD_S,
                "low": TOUCH_LOW,
                "high": TOUCH_LOW + TRI_SPAN,
                "period_s": PERIOD_S,
            },
            "drag": {
                "kind": "constant",
                "lead_in_s": EDGE_LEAD_S,
                "level": EDGE_LEVEL,
                "pressure_kpa": EDGE_PRESSURE_KPA,
            },
        },
        "scenes": {
            name: {
                "frame": "world",
                **scene_to_dict(FREE_SCENE if name == "free" else get_scene(name)),
            }
            for name in ("free", "touch_box", *EDGE_SCENES)
        },
        "extra": {
            "paper_inputs": paper_inputs("ch7_contact"),
            "light_lambda_per_s": LIGHT_LAMBDA,
            "dc_gain_kohm_per_kpa": DC_GAIN,
            "full_bend_kohm": FULL_SCALE,
            "finger_geometry": {
                "length_m": GEOMETRY.length_m,
                "theta_full_rad": GEOMETRY.theta_full,
                "base_height_m": GEOMETRY.base_height_m,
                "tip_height_m": GEOMETRY.tip_height_m,
                "tip_rest_x_m": contact_level_for_box(GEOMETRY, 1.0)["tip_rest_xz_m"][0],
            },
            "touch_base": touch.start.as_dict(),
            "edge_block_armed_s": SWEEP_T0_S,
            "sweep_speed_mps": SWEEP_SPEED,
            "save_below": SAVE_BELOW,
            "controller_by_antiwindup": {
                "saturation": CONTROLLER_LABEL,
                "save_freeze_restore": label_sfr,
            },
        },
    }


def readme_text() -> str:
    """README.md of the dataset."""
    c = contact_level_for_box(GEOMETRY, 1.0)
    box = get_scene("touch_box").objects[0].footprint
    # verbatim README text: its long lines cannot be wrapped without changing the file
    return f"""# ch7_contact — SIMULATED Ch. 7 contact tasks: compliant touch and edges (ARX finger + geometric contact)

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_contact` (`lib/kinesthetic/sim/virtual_lab/ch7_contact.py`),
master seed {SEED} (each run's `numpy.random.default_rng` seed is in `runs_meta.csv`); regenerating gives
byte-identical files (tested).

## Model
- Finger: `kinesthetic.sim.plants.arx.ArxFinger`, the published model A = 1 − 0.4305 z⁻¹ + 0.04118 z⁻² (7.10),
  B = 26.85 z⁻¹ − 0.2633 z⁻² (7.11), h = 0.15 s, DC gain {DC_GAIN:.2f} kΩ/kPa; equation noise σ = {NOISE_STD:g} kΩ
  and valve ripple {RIPPLE_INFLATE_KPA:g} / {RIPPLE_DEFLATE_KPA:g} kPa (the noise of `ch7_free_motion`); regulator 0–50 kPa.
- Contact: `kinesthetic.sim.plants.arx_contact.ArxContactFinger`. The finger is a planar constant-curvature
  arc (`FingerGeometry`: 0.08 m long, 135° full bend, rest bend {math.degrees(GEOMETRY.theta_rest):.1f}° from the §5.3.2 rest
  pose — the Ch. 5 assumptions) leaving its base horizontally and bending down; the bend grows linearly
  with the signal, reaching 135° at {FULL_SCALE:.0f} kΩ, the DC signal of 50 kPa (**assumption**). For the current
  base position the contact level L is the smallest signal at which the arc touches a box top or side;
  the ARX model gives the free signal y_f and the sensor reads y_f while y_f ≤ L, else L + κ·(y_f − L):
  κ = {BLOCKED_GAIN:g} (the impeded soft finger still bends at {BLOCKED_GAIN:g} × the free rate; **calibrated** so that the
  firm touch is detected at ≈ 4.65 s, Fig. 7.8D; 0.10 gives 4.35 s, 0.13 gives 4.8 s, ≥ 0.14 no detection before the
  triangle's top: the detection time is sensitive to κ). `contact_truth` is True while y_f > L.
- Controller: Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15 s (Eq. 7.13 with the Kc·h reading of
  Eq. 7.14), commands clamped to 0–50 kPa with conditional-integration anti-windup (integration stops while
  the pressure is saturated, §7.6); `kinesthetic.control.loop.run_loop`.

## Runs (runs_meta.csv)
- `free_triangle`: the touch reference in free air (no box), latched block T = {T_PERIODIC:g} kΩ — its largest free
  error must stay below T.
- `touch_light`, `touch_firm` (§7.5.3): base at (0, 0, 0.057) m, the finger extending along +x, the 0.03 m cube
  with its front edge 0.0174 m behind the resting tip (tip 0.0358 m above the table; box x ∈
  [{box[0]:.4f}, {box[1]:.4f}] m; first contact at the signal
  {c["level_fraction"] * FULL_SCALE:.0f} kΩ). Reference: a {LEAD_S:g} s cosine lead-in from rest to {TOUCH_LOW:g} kΩ, then the
  6 s triangle {TOUCH_LOW:g} → {TOUCH_LOW + TRI_SPAN:g} kΩ (the slope of the `ch7_free_motion` triangle, so its T = 22 kΩ applies);
  {TOUCH_LOW:g} kΩ is **calibrated** so the finger is impeded at ≈ 3.5 s. At the first |e| > {T_PERIODIC:g} kΩ (Eq. 7.15)
  the reference switches: light, Eq. (7.16) with λ = {LIGHT_LAMBDA:g} 1/s; firm, Eq. (7.17). `touch_firm_rigid`: the firm
  touch with κ = 0 (a rigid cap), to show what the compliance does.
- `free_constant`, `drag_gap_0mm`, `drag_gap_60mm`, `drag_gap_90mm` (§7.5.4, §7.6): constant reference
  {EDGE_LEVEL:.1f} kΩ = the DC signal of {EDGE_PRESSURE_KPA:g} kPa (printed), after a {LEAD_S:g} s lead-in; the base at z = {BASE_Z_M} m,
  the finger extending along −x (trailing), swept along +x over {SWEEP_M} m at {SWEEP_SPEED} m/s from t = {SWEEP_T0_S:g} s
  (trapezoidal profile, {SWEEP_ACCEL} m/s²); edge block T = {T_CONSTANT:g} kΩ with the 4-sample debounce. Boxes
  {", ".join(f"{1e3 * h:g}" for h in scenes.CH7_BOX_HEIGHTS_M)} mm high in the order met, {scenes.CH7_BOX_LEN_M} m along the sweep × {scenes.CH7_BOX_WIDTH_M} m
  (the printed 0.095 × 0.03 m footprint; which side lies along the sweep is not printed), the first front edge at
  x = {scenes.CH7_BOX_X0_M} m, gaps 0, 60, 90 mm. The dissertation's sweep is along the Stretch's z; here it is x.
  The true geometry: `setup.json` (`scenes`), from `kinesthetic.sim.scenes.get_scene(name)`.

## runs.csv (contract `kinesthetic.io.runs`)
`run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ], `p_cmd_kpa`, `p_meas_kpa` [kPa], `mode` (track | light |
firm), `touch` (detector output), `contact_truth` (y_f > L), `x_m`, `y_m`, `z_m` [m] (base position; the touch runs'
base is fixed). Values rounded to 1e-3 kΩ, 1e-4 kPa, 1 µm.
Meta: `run`, `task` (free_motion | touch_light | touch_firm | drag), `scene`, `reference_kind`, `period_s`,
`reference_level` [kΩ], `threshold` [kΩ], `blocked_gain` (κ), `antiwindup` (saturation | save_freeze_restore),
`controller`, `seed`.

## setup.json — what the notebooks need to know about these experiments
Read by `kinesthetic.io.load_setup`: `reproduces: "ch7"` (notebook 07 compares with the dissertation), units
kΩ / kPa, h = {CH7_DT_S} s, the actuator range 0–50 kPa, the two on-board controllers (the `controller` label of
`runs_meta.csv` with the saturation anti-windup, and the same label + ", save/freeze/restore"; `extra.controller_by_antiwindup`
maps the `antiwindup` column to them), the thresholds per reference kind (triangle {T_PERIODIC:g} kΩ, constant
{T_CONSTANT:g} kΩ), the references, the true geometry of every scene in the world frame (table z = 0, base start pose),
and in `extra` the light-touch λ, the DC gain, the signal of the full bend, the finger geometry, the time the
edge block is armed and the sweep speed.
"""  # noqa: E501
