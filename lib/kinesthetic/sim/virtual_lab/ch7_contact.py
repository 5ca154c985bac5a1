"""Dataset ``ch7_contact``: the Ch. 7 contact tasks on the MuJoCo soft finger (physics, not the ARX cap).

SIMULATED with :class:`kinesthetic.sim.plants.soft_finger.SoftFinger` (the calibrated soft pneumatic
finger: segment chain with compliant hinges, pressure as a bending moment behind the regulator's
lag, gravity on its mass, touch sensors for the contact truth), the controller
``DiscreteController.double_integrator(0.25, [0.35, 0.85], 0.15, gain_scale=0.15)`` (Eq. 7.13 with
the Kc·h reading of Eq. 7.14; 0–50 kPa with conditional-integration anti-windup) and
:func:`kinesthetic.control.loop.run_loop`. Nothing here is tuned to a printed result: the finger
was calibrated once to the printed ARX (7.10)–(7.11) in free space; the scenes are built from the
printed sizes; what the text leaves open is chosen by a stated rule:

- compliant touch (§7.5.3, Fig. 7.8): the finger leaves its base horizontally (the Ch. 5 setup,
  base 0.057 m above the table; the deflated physics finger's tip then rests 0.0358 m above the
  table, as printed), the 0.03 m cube with its far face 0.0174 m short of the resting tip; the
  reference is the §7.5.2 triangle of ``ch7_free_motion`` (100 → 293 kΩ, 6 s) after a 4 s cosine
  lead-in from the rest reading; latched block T = 22 kΩ (Eq. 7.15), light (Eq. 7.16) and firm
  (Eq. 7.17) holds; plus the same reference in free air;
- edges (§7.5.4, Fig. 7.9D–F): the finger on the 30° mount (§7.5.2), trailing, a constant
  reference at the DC signal of 38 kPa, the base at the height where the free finger's underside
  at that level reaches ``DRAG_DEPTH_M`` below the top of the lowest box, swept along +x at
  0.01 m/s over three boxes 40.9, 49.3, 55.4 mm high with gaps 0, 60, 90 mm, edge block T = 4 kΩ
  with the 4-sample debounce; plus the constant reference in free air.

Dissertation: §7.5.3–7.5.4, §7.6, Fig. 7.8–7.9.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import pandas as pd

from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore, to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.ident.sysid import arx_dcgain
from kinesthetic.io.runs import log_columns
from kinesthetic.io.scenes import BasePose, BoxPart, Scene, SceneObject, scene_to_dict
from kinesthetic.sim import scenes
from kinesthetic.sim.plants.arx import CH7_A, CH7_B, CH7_DT_S
from kinesthetic.sim.plants.soft_finger import SoftFinger
from kinesthetic.sim.scenes import get_scene
from kinesthetic.sim.virtual_lab import ch7_free_motion as free_motion
from kinesthetic.sim.virtual_lab import motion, paper_inputs, soft_physics, write_runs, write_setup
from kinesthetic.sim.virtual_lab.ch7_free_motion import P_RANGE_KPA, ch7_loop_setup
from kinesthetic.sim.virtual_lab.soft_physics import cached, soft_finger
from kinesthetic.touch.detection import EdgeDetector, ThresholdDetector
from kinesthetic.touch.references import Constant, LeadIn, TouchSwitched, Triangle

SEED = 77
KC, ZEROS = 0.25, (0.35, 0.85)  # Eq. (7.13)
DC_GAIN = arx_dcgain(CH7_A, CH7_B)  # kΩ per kPa of the published model (the finger's calibration)
T_CONSTANT, T_PERIODIC = 4.0, 22.0  # §7.5.2 / §7.5.3–7.5.4 thresholds (kΩ)
PERIOD_S = free_motion.PERIOD_S  # the §7.5.2 triangle of ch7_free_motion: its T = 22 kΩ applies
TOUCH_LOW, TRI_SPAN = free_motion.TRI_LOW, free_motion.TRI_SPAN
LEAD_S = 4.0  # touch: cosine lead-in from the rest reading
EDGE_LEAD_S = 8.0  # drags: cosine lead-in from the rest reading to the 38 kPa level
LIGHT_LAMBDA = 1.0  # λ of Eq. (7.16), 1/s
TOUCH_DURATION_S = 16.0
EDGE_PRESSURE_KPA = 38.0  # §7.6: "an inflation value of roughly 38 kPa (5.5 PSI)"
EDGE_LEVEL = DC_GAIN * EDGE_PRESSURE_KPA
SWEEP_SPEED, SWEEP_ACCEL = 0.01, 0.02  # m/s (§7.6), m/s² (chosen, as ch7_free_motion)
SWEEP_T0_S, SWEEP_M = EDGE_LEAD_S + 4.0, 0.50  # sweep start (the block is armed here), length
SAVE_BELOW = 0.25  # the Ch. 6 save/freeze/restore variant: save the command while |e| < 0.25 (§6.5)
TOUCH_PITCH_DEG = 0.0  # §5.3.2 / §7.5.3 setup: the finger leaves its base horizontally
DRAG_PITCH_DEG = 30.0  # §7.5.2: the mount angles the finger 30° below the horizontal
DRAG_DEPTH_M = 0.005  # chosen: the free finger at 38 kPa reaches 5 mm below the lowest box top
EDGE_SCENES = scenes.CH7_EDGE_GAPS_M  # scene name → gap [m]
#: the closed-loop log of every Ch. 7 run (kinesthetic.io.runs), without and with the base position
LOOP_COLUMNS = log_columns("kpa", "touch", "contact_truth")
RUN_COLUMNS = [*LOOP_COLUMNS, "x_m", "y_m", "z_m"]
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
UNPUBLISHED = soft_physics.UNPUBLISHED  #: the finger's unprinted parameters (sensitivity)


def finger(scene: str | Scene, seed: int, *, touch: bool = False) -> SoftFinger:
    """The soft finger in ``scene``: the touch mount (horizontal, extending along +x) or the
    drag mount (30° below the horizontal, extending along −x: trailing the +x sweep)."""
    if touch:
        return soft_finger(scene, direction=1, mount_pitch_deg=TOUCH_PITCH_DEG, seed=seed)
    return soft_finger(scene, direction=-1, mount_pitch_deg=DRAG_PITCH_DEG, seed=seed)


@cached
def rest_pose(touch: bool) -> dict:
    """The deflated finger settled in free air, noise-free: its reading [kΩ] and resting tip
    (x, z) relative to the base [m] (base 0.3 m above the table, far from it)."""
    f = finger("free", 0, touch=touch)
    f.set_base(0.0, 0.0, 0.3)
    f.reset()
    tip = f.truth["tip_xyz_m"]
    return {"y": round(f.truth["y_clean"], 6), "tip_dx_m": tip[0], "tip_dz_m": tip[2] - 0.3}


@cached
def lowest_point_at_edge_level() -> float:
    """How far below its base the free drag-mounted finger's underside reaches at the 38 kPa
    level (settled 9 s at 38 kPa, open loop) [m]."""
    f = finger("free", 0)
    f.set_base(0.0, 0.0, 0.3)
    f.reset()
    for _ in range(60):
        f.step(EDGE_PRESSURE_KPA)
    m, d = f.model, f.data
    zs = [
        d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"seg{i}")][2]
        for i in range(1, f.physics.n_segments + 1)
    ] + [f.truth["tip_xyz_m"][2]]
    return round(0.3 - min(zs) + f.physics.radius_m, 6)


def drag_base_z() -> float:
    """Base height of the drags [m]: the underside at the 38 kPa level DRAG_DEPTH_M below the
    lowest box top."""
    return round(min(scenes.CH7_BOX_HEIGHTS_M) - DRAG_DEPTH_M + lowest_point_at_edge_level(), 4)


def touch_scene() -> Scene:
    """§5.3.2 / §7.5.3: the 0.03 m cube, its far face 0.0174 m short of the physics finger's
    resting tip (towards the base), base 0.057 m above the table — the printed sizes as in
    :func:`kinesthetic.sim.scenes.get_scene` ``("touch_box")``, the box moved to this finger's tip."""
    printed = get_scene("touch_box")
    part = printed.objects[0].parts[0]
    side = part.size[0]
    tip_to_edge = scenes.CH5_TIP_REST_X_M - printed.objects[0].footprint[1]
    x_edge = round(rest_pose(True)["tip_dx_m"] - tip_to_edge, 6)
    box = SceneObject("box", (BoxPart((x_edge - side / 2, 0.0), (side, side, side)),))
    return Scene(
        "touch_box",
        (box,),
        printed.start,
        "the §5.3.2 box under the soft finger's curling tip (Ch. 7 uses the Ch. 5 setup)",
    )


def free_scene() -> Scene:
    """No objects, the base at the drags' height."""
    return Scene("free", (), BasePose(0.0, 0.0, drag_base_z()), "no objects")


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


def touch_reference() -> LeadIn:
    """Cosine lead-in from the rest reading to TOUCH_LOW in LEAD_S, then the §7.5.2 triangle."""
    return LeadIn(Triangle(TOUCH_LOW, TOUCH_LOW + TRI_SPAN, PERIOD_S), rest_pose(True)["y"], LEAD_S)


def edge_reference() -> LeadIn:
    """Cosine lead-in from the rest reading to the DC signal of 38 kPa in EDGE_LEAD_S."""
    return LeadIn(Constant(EDGE_LEVEL), rest_pose(False)["y"], EDGE_LEAD_S)


def sweep(t: float) -> dict:
    """Base target at t: along +x from 0 over SWEEP_M from SWEEP_T0_S, trapezoidal velocity profile."""
    x, _ = motion.trapezoid(t, SWEEP_T0_S, SWEEP_M, SWEEP_SPEED, SWEEP_ACCEL)
    return {"x": x, "y": 0.0, "z": drag_base_z()}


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


SWEEP_S = SWEEP_T0_S + SWEEP_M / SWEEP_SPEED + SWEEP_SPEED / SWEEP_ACCEL + 1.0


def drag_run(scene: str | Scene, seed: int, antiwindup: str, y_m: float = 0.0) -> pd.DataFrame:
    """One drag: the constant reference, the sweep along +x at across-position ``y_m``."""
    k_arm = int(round(SWEEP_T0_S / CH7_DT_S))

    def path(t: float) -> dict:
        return {**sweep(t), "y": y_m}

    return run_loop(
        finger(scene, seed),
        drag_controller(antiwindup),
        edge_reference(),
        duration_s=SWEEP_S,
        detector=ArmedEdgeDetector(T_CONSTANT, k_arm),
        base_path=path,
    )


def _runs() -> list[tuple[dict, pd.DataFrame]]:
    out = []
    ts = touch_scene()
    base = ts.start

    def add(meta: dict, log: pd.DataFrame) -> None:
        out.append(({**{c: "" for c in META_COLUMNS}, **meta, "controller": CONTROLLER_LABEL}, log))

    def touch_plant(scene: str | Scene, seed: int) -> SoftFinger:
        f = finger(scene, seed, touch=True)
        f.set_base(base.x, base.y, base.z)
        return f

    seed = SEED * 100
    log = run_loop(
        touch_plant("free", seed),
        controller(),
        touch_reference(),
        duration_s=TOUCH_DURATION_S,
        detector=ThresholdDetector(T_PERIODIC),
    )
    common = {
        "reference_kind": "triangle",
        "period_s": PERIOD_S,
        "reference_level": TOUCH_LOW + TRI_SPAN,
        "threshold": T_PERIODIC,
        "antiwindup": "saturation",
    }
    add(
        {"run": "free_triangle", "task": "free_motion", "scene": "free", **common, "seed": seed},
        log,
    )
    for rule in ("light", "firm"):
        seed = SEED * 100 + 1  # the same finger noise: the runs differ only after the detection
        ref = TouchSwitched(touch_reference(), rule, CH7_DT_S, lam=LIGHT_LAMBDA)
        log = run_loop(
            touch_plant(ts, seed),
            controller(),
            ref,
            duration_s=TOUCH_DURATION_S,
            detector=ThresholdDetector(T_PERIODIC),
        )
        add(
            {
                "run": f"touch_{rule}",
                "task": f"touch_{rule}",
                "scene": ts.name,
                **common,
                "seed": seed,
            },
            log,
        )
    for i, name in enumerate(("free", *EDGE_SCENES)):
        seed = SEED * 100 + 10 + i
        for aw in ("saturation",) if name == "free" else ("saturation", "save_freeze_restore"):
            log = drag_run(free_scene() if name == "free" else name, seed, aw)
            run = "free_constant" if name == "free" else f"drag_{name.removeprefix('boxes_')}"
            add(
                {
                    "run": run + ("_sfr" if aw == "save_freeze_restore" else ""),
                    "task": "free_motion" if name == "free" else "drag",
                    "scene": name,
                    "reference_kind": "constant",
                    "reference_level": EDGE_LEVEL,
                    "threshold": T_CONSTANT,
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


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write setup.json, runs.csv, runs_meta.csv and README.md into ``out_dir`` (``physics``: other
    values of :data:`UNPUBLISHED`, a sensitivity sample)."""
    with soft_physics.varied(physics):
        return _generate(Path(out_dir))


def _generate(out_dir: Path) -> list[Path]:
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


def kinematics(direction: int = -1, pitch_deg: float = DRAG_PITCH_DEG) -> dict:
    """The soft finger's true constant-curvature kinematics (the ``kinematics`` seam of notebook
    08): κ = curvature_per_unit·(y − y_flat), an arc of ``length_m`` and radius ``radius_m``
    from the base position (the chain's root is the base: ``mount.origin_m`` 0)."""
    ph = soft_finger("free").physics
    return {
        "model": "constant_curvature",
        "length_m": ph.length_m,
        "y_flat": ph.sign * ph.sensor_offset_kohm,
        "curvature_per_unit": 1.0 / (ph.sign * ph.sensor_gain_kohm_m),
        "radius_m": ph.radius_m,
        "mount": {
            "origin_m": [0.0, 0.0, 0.0],
            "pitch_deg": pitch_deg,
            "heading_deg": 0.0 if direction == 1 else 180.0,
            "curl": "down",
        },
    }


def physics_block() -> dict:
    """setup.json ``extra.physics``: the finger's parameters and the two mounts, as simulated."""
    meta = soft_finger("free").meta()
    return {
        "plant": "kinesthetic.sim.plants.soft_finger.SoftFinger",
        **{k: v for k, v in meta.items() if k not in ("scene", "curl", "seed", "direction")},
        "touch_mount": {"direction": 1, "pitch_deg": TOUCH_PITCH_DEG, "curl": "down"},
        "drag_mount": {"direction": -1, "pitch_deg": DRAG_PITCH_DEG, "curl": "down"},
        "rest_reading_touch_kohm": rest_pose(True)["y"],
        "rest_reading_drag_kohm": rest_pose(False)["y"],
        "drag_base_z_m": drag_base_z(),
        "drag_depth_m": DRAG_DEPTH_M,
        "drag_reach_below_base_m": lowest_point_at_edge_level(),
    }


def contact_sign() -> int:
    """setup.json ``contact_sign``: the simulated sensor's direction (its ``sign``), declared as a
    user declares the sensor they built; the closed-loop slope alone gives no clear direction on
    every finger of the sensitivity study (§7.5, e = r − y)."""
    return soft_finger("free").physics.sign


def setup_data() -> dict:
    """setup.json: the controllers (keyed by the runs' ``controller`` label), the §7.5 thresholds, the
    references, every scene's true geometry and the constants notebook 07 checks the runs against."""
    label_sfr = f"{CONTROLLER_LABEL}, save/freeze/restore"
    touch = touch_scene()
    rest = rest_pose(True)
    scene_of = {"free": free_scene(), "touch_box": touch}
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED Ch. 7 contact tasks: the MuJoCo soft finger "
        "(kinesthetic.sim.virtual_lab.ch7_contact)",
        "contact_sign": contact_sign(),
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
                "start": rest["y"],
                "low": TOUCH_LOW,
                "high": TOUCH_LOW + TRI_SPAN,
                "period_s": PERIOD_S,
            },
            "drag": {
                "kind": "constant",
                "lead_in_s": EDGE_LEAD_S,
                "start": rest_pose(False)["y"],
                "level": EDGE_LEVEL,
                "pressure_kpa": EDGE_PRESSURE_KPA,
            },
        },
        "scenes": {
            name: {"frame": "world", **scene_to_dict(scene_of.get(name) or get_scene(name))}
            for name in ("free", "touch_box", *EDGE_SCENES)
        },
        "extra": {
            "paper_inputs": paper_inputs("ch7_contact"),
            "light_lambda_per_s": LIGHT_LAMBDA,
            "dc_gain_kohm_per_kpa": DC_GAIN,
            "finger_geometry": {
                "length_m": soft_finger("free").physics.length_m,
                "base_height_m": touch.start.z,
                "tip_height_m": round(touch.start.z + rest["tip_dz_m"], 6),
                "tip_rest_x_m": round(rest["tip_dx_m"], 6),
            },
            "physics": physics_block(),
            "kinematics_drag": kinematics(),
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
    ph = soft_finger("free").physics
    box = touch_scene().objects[0].footprint
    rest = rest_pose(True)
    # verbatim README text: its long lines cannot be wrapped without changing the file
    return f"""# ch7_contact — SIMULATED Ch. 7 contact tasks: compliant touch and edges (MuJoCo soft finger)

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_contact` (`lib/kinesthetic/sim/virtual_lab/ch7_contact.py`),
master seed {SEED} (each run's measurement-noise seed is in `runs_meta.csv`), MuJoCo {soft_finger("free").meta()["mujoco_version"]},
single-threaded; regenerating gives byte-identical files on one machine (`tests/test_regeneration.py`
compares setup.json, runs_meta.csv and this README byte for byte and every run statistically: release snaps
are sensitive to floating-point details).

## Model — physics, not tuned to any printed result of §7.5.3–7.6
- Finger: `kinesthetic.sim.plants.soft_finger.SoftFinger`, a soft pneumatic finger in MuJoCo: {ph.n_segments} capsule
  segments (radius {ph.radius_m} m, length {ph.length_m} m, mass {ph.mass_kg} kg) joined by compliant hinges, the pressure a
  uniform bending moment behind the regulator's first-order lag, gravity on its mass, implicitfast at {ph.timestep_s} s.
  Its unpublished parameters were **calibrated once**, in free space curling down on the 30° mount, so that its
  p → y response matches the printed ARX (7.10)–(7.11) (`soft_finger_calibration`); nothing was fitted to
  the contact tasks. Reading y = {ph.sensor_offset_kohm:g} + {ph.sensor_gain_kohm_m:g}·κ [kΩ] (κ the mean curvature, 1/m) plus white
  noise σ = {ph.noise_std_kohm:g} kΩ. `contact_truth`: the finger's touch sensors report a force > 0 (any finger–scene contact).
- Controller: Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15 s (Eq. 7.13 with the Kc·h reading of
  Eq. 7.14), commands clamped to 0–50 kPa with conditional-integration anti-windup (integration stops while
  the pressure is saturated, §7.6); `kinesthetic.control.loop.run_loop`.

## Runs (runs_meta.csv)
- `free_triangle`: the touch reference in free air, latched block T = {T_PERIODIC:g} kΩ.
- `touch_light`, `touch_firm` (§7.5.3): the finger leaves its base horizontally (the Ch. 5 setup: the base
  0.057 m above the table; the deflated finger's tip then rests {rest["tip_dz_m"] + 0.057:.4f} m above the table, printed 0.0358 m,
  and {rest["tip_dx_m"]:.4f} m ahead of the base), the 0.03 m cube with its far face 0.0174 m short of the resting tip
  (box x ∈ [{box[0]:.4f}, {box[1]:.4f}] m). Reference: a {LEAD_S:g} s cosine lead-in from the rest reading
  {rest["y"]:.1f} kΩ to {TOUCH_LOW:g} kΩ, then the {PERIOD_S:g} s triangle {TOUCH_LOW:g} → {TOUCH_LOW + TRI_SPAN:g} kΩ — the §7.5.2 triangle of
  `ch7_free_motion`, unchanged (its T = 22 kΩ applies; the text does not print the touch reference). At the
  first |e| > {T_PERIODIC:g} kΩ (Eq. 7.15) the reference switches: light, Eq. (7.16) with λ = {LIGHT_LAMBDA:g} 1/s; firm, Eq. (7.17).
  `blocked_gain` is empty: there is no blocked gain in the physics (it was the ARX cap's κ).
- `free_constant`, `drag_gap_0mm`, `drag_gap_60mm`, `drag_gap_90mm` and their `_sfr` twins (§7.5.4, §7.6): the finger on the
  30° mount (§7.5.2), extending along −x (trailing the sweep), curling down; constant reference {EDGE_LEVEL:.1f} kΩ = the
  DC signal of {EDGE_PRESSURE_KPA:g} kPa (printed) after an {EDGE_LEAD_S:g} s lead-in from the rest reading; the base at
  z = {drag_base_z()} m — **chosen**: the free finger's underside at that level reaches {1e3 * DRAG_DEPTH_M:g} mm below the top
  of the lowest box (the text does not print the height) —, swept along +x over {SWEEP_M} m at {SWEEP_SPEED} m/s from
  t = {SWEEP_T0_S:g} s (trapezoidal profile, {SWEEP_ACCEL} m/s²); edge block T = {T_CONSTANT:g} kΩ with the 4-sample debounce,
  armed when the sweep starts. Boxes {", ".join(f"{1e3 * h:g}" for h in scenes.CH7_BOX_HEIGHTS_M)} mm high in the order met,
  {scenes.CH7_BOX_LEN_M} m along the sweep × {scenes.CH7_BOX_WIDTH_M} m, the first front edge at x = {scenes.CH7_BOX_X0_M} m, gaps 0, 60, 90 mm;
  each scene run with the text's anti-windup (`saturation`) and Ch. 6's save/freeze/restore (`_sfr`). The
  dissertation's sweep is along the Stretch's z; here it is x. True geometry: `setup.json` (`scenes`).

## runs.csv (contract `kinesthetic.io.runs`)
`run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ], `p_cmd_kpa`, `p_meas_kpa` [kPa] (commanded, applied), `mode`
(track | light | firm), `touch` (detector output), `contact_truth` (touch sensors), `x_m`, `y_m`, `z_m` [m] (base
position, world frame). Values rounded to 1e-3 kΩ, 1e-4 kPa, 1 µm.
Meta: `run`, `task` (free_motion | touch_light | touch_firm | drag), `scene`, `reference_kind`, `period_s`,
`reference_level` [kΩ], `threshold` [kΩ], `blocked_gain` (empty), `antiwindup` (saturation | save_freeze_restore),
`controller`, `seed`.

## setup.json — what the notebooks need to know about these experiments
Read by `kinesthetic.io.load_setup`: `reproduces: "ch7"`, `contact_sign` (the simulated sensor rises as the finger
curls), units kΩ / kPa, h = {CH7_DT_S} s, the actuator range 0–50 kPa,
the two on-board controllers (`extra.controller_by_antiwindup` maps the `antiwindup` column to them), the
thresholds per reference kind (triangle {T_PERIODIC:g} kΩ, constant {T_CONSTANT:g} kΩ), the references, the true geometry of
every scene in the world frame (table z = 0), and in `extra` the light-touch λ, the DC gain, the touch finger's
resting geometry (`finger_geometry`), the physics (`physics`: every SoftFinger parameter, the mounts, the drag
height), the drag finger's constant-curvature kinematics (`kinematics_drag`), the time the edge block is armed and
the sweep speed.
"""  # noqa: E501
