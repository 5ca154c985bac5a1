"""Dataset ``ch6_multilink``: the Ch. 6 experiments on the MuJoCo compliant multi-link finger.

Files written by :func:`generate` (all SIMULATED with :class:`kinesthetic.sim.plants.MujocoFinger`):

- ``identification.csv`` (contract of :mod:`kinesthetic.io.identification`): open-loop biased
  PRBS p = 1 ± 1 (p ∈ {0, 2}, sign flip probability 0.5, h = 0.05 s; §6.3 Eq. (6.7)), an
  estimation and a validation record for the finger horizontal/curling down and for the finger
  vertical. The column ``p_kpa`` holds the dimensionless input p (the contract's name is kept).
- ``controller.json``: the design used by every closed-loop run: ARX(2, 2) fitted by
  :func:`kinesthetic.ident.sysid.fit_arx` on the (mean-removed) horizontal estimation record, then
  :func:`kinesthetic.control.tuning.tune` for ζ ≥ 0.707 and t_s < 1.5 s (§6.4.1) — the one-zero
  structure of Eq. (6.15) first, the two-zero structure when no one-zero design meets the spec.
- ``runs.csv`` / ``runs_meta.csv``: closed-loop records run by :func:`kinesthetic.control.loop.run_loop`
  — the 20-run free-motion suite (§6.4.2), the firm touch (§6.4.3), drags over three boxes at
  23/24/25 mm (§6.5), tapping with 2 s and 4 s triangles (§6.5) and raster scans of
  ``boxes_table`` and ``valve_wheel`` in 0.005 m passes (§6.5, Fig. 6.13).
- ``README.md``: simulator and version, physics parameters, seeds, columns, units.

On-board logic comes from the library: :class:`kinesthetic.touch.detection.EdgeDetector` (the §6.4.4
edge block with the §6.5 four-sample debounce), :class:`kinesthetic.control.controllers.SaveFreezeRestore`
with ``hold="saved"`` (§6.5's anti-windup as worded: hold the saved pre-contact command in
contact) and :class:`kinesthetic.touch.references.LeadIn` (a smooth lead-in from the finger's rest
signal into the reference, so runs do not start with a corner in the reference).

Dissertation: §6.3–§6.5, Fig. 6.8–6.14.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.control import design_spec, plant_forms, tuning
from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore, to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.ident import sysid
from kinesthetic.io import results
from kinesthetic.io.runs import log_columns
from kinesthetic.io.scenes import scene_to_dict
from kinesthetic.sim.plants.mujoco_finger import PHYSICS_NAMES, FingerPhysics, MujocoFinger
from kinesthetic.sim.scenes import get_scene
from kinesthetic.sim.virtual_lab import motion, paper_inputs, write_setup
from kinesthetic.touch.detection import EdgeDetector, ThresholdDetector
from kinesthetic.touch.mapping import raster_passes
from kinesthetic.touch.references import Constant, LeadIn, TouchSwitched, Triangle

SEED = 6
DT_S = 0.05  # §6.3: t_{k+1} − t_k = 0.05 s
P_BIAS, P_B = 1.0, 1.0  # §6.3 Eq. (6.7): p_bias = 1, u_b = ±1
N_ESTIMATION, N_VALIDATION = 1200, 600  # 60 s and 30 s
IDENT_EXPERIMENTS = {
    "multilink_horizontal_down": ("horizontal", "down"),
    "multilink_vertical_down": ("vertical", "down"),
}
DESIGN_EXPERIMENT = "multilink_horizontal_down"
SPEC = design_spec.Spec(zeta_min=0.707, settling_s=1.5)  # §6.4.1
P_LIMITS = (0.0, 2.0)
SAVE_BELOW = 0.25  # §6.5: save the control while |e| < 0.25
T_CONSTANT, T_RAMP = 1.0, 3.0  # §6.4.2 thresholds
T_TAP = {2.0: 3.0, 4.0: 2.0}  # §6.5 tapping: period → threshold
DRAG_LEVELS = (23.0, 24.0, 25.0)  # §6.5 references in mm
FREE_LEVEL, TRI_LOW, TRI_HIGH = 30.0, 20.0, 29.0  # free-motion references (mm; chosen, see README)
TAP_LOW, TAP_HIGH = 20.0, 29.0
FIRM_HIGH = 25.0  # firm touch: 2 s triangle from rest up to 25 mm
LEAD_FREE_S, LEAD_TASK_S = 4.0, 3.0  # smooth lead-in from the rest signal
DRAG_SPEED = 0.02  # §6.5: roughly 0.02 m/s
BASE_ACCEL = 0.05  # m/s² of the base moves (trapezoidal profile; chosen)
PASS_STEP = 0.005  # §6.5: passes 0.005 m apart
RASTER_DECIMATE = 4  # raster rows kept: every 4th sample (0.2 s, 4 mm of travel)
#: the finger's parameters §6.2 does not print (the sensitivity study varies them; shipped values)
UNPUBLISHED = {
    k: float(getattr(FingerPhysics(), k))
    for k in (
        "joint_stiffness_nm_rad",
        "joint_damping_nms_rad",
        "torque_per_p_nm",
        "pressure_tau_s",
        "density_kg_m3",
        "friction",
        "noise_std_mm",
    )
}
RASTER = {  # scene → (base z, pass y range, pass x start, pass length) [m]
    "boxes_table": (0.075, (-0.095, 0.095), 0.02, 0.41),
    "valve_wheel": (0.0675, (-0.115, 0.115), 0.0, 0.40),
}


# ---------------------------------------------------------------------------------------------
# on-board logic
# ---------------------------------------------------------------------------------------------
# ---------------------------------------------------------------------------------------------
# identification and design
# ---------------------------------------------------------------------------------------------
def identification_records(seed: int = SEED, physics: dict | None = None) -> pd.DataFrame:
    """The PRBS records (columns experiment, role, t_s, p_kpa = p, y), y(k) measured at t_k while
    p(k) is applied from t_k on; each record starts from rest in free air (scene ``free``).
    ``physics``: :class:`~kinesthetic.sim.plants.mujoco_finger.FingerPhysics` values other than
    the defaults (the sensitivity study, :mod:`kinesthetic.run.sensitivity`)."""
    rng = np.random.default_rng(seed)
    frames = []
    for i, (name, (mount, curl)) in enumerate(IDENT_EXPERIMENTS.items()):
        finger = MujocoFinger("free", mount, curl, dt=DT_S, seed=seed * 100 + i, **(physics or {}))
        for role, n in (("estimation", N_ESTIMATION), ("validation", N_VALIDATION)):
            p = sysid.prbs(n, P_BIAS, P_B, p_flip=0.5, rng=rng)
            y = [finger.reset()] + [finger.step(float(x)) for x in p[:-1]]
            frames.append(
                pd.DataFrame(
                    {
                        "experiment": name,
                        "role": role,
                        "t_s": DT_S * np.arange(n),
                        "p_kpa": p,
                        "y": np.asarray(y),
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def design_controller(ident: pd.DataFrame) -> dict:
    """ARX(2, 2) on the mean-removed estimation record of :data:`DESIGN_EXPERIMENT`, then the
    root-locus tuner; returns a JSON-ready dict (model, fit, design)."""

    def record(role: str) -> tuple[np.ndarray, np.ndarray]:
        r = ident[(ident.experiment == DESIGN_EXPERIMENT) & (ident.role == role)]
        return r["y"].to_numpy(), r["p_kpa"].to_numpy()

    ye, pe = record("estimation")
    yv, pv = record("validation")
    y_mean, p_mean = float(ye.mean()), float(pe.mean())
    model = sysid.fit_arx(ye - y_mean, pe - p_mean, 2, dt=DT_S)
    sim = model.simulate(pv - p_mean, (yv - y_mean)[:2])
    fit = sysid.fit_percent(yv - y_mean, sim, skip=2)
    plant = plant_forms.arx_plant(model.A, model.B, DT_S)
    tried = {}
    for structure in ("one_zero", "two_zeros"):
        res = tuning.tune(plant, structure, SPEC)
        tried[structure] = res.message
        if res.feasible:
            break
    if not res.feasible:
        raise RuntimeError(
            f"ch6_multilink: no controller meets {SPEC} on the identified model: {tried}"
        )
    d = res.best
    return {
        "experiment": DESIGN_EXPERIMENT,
        "arx_A": model.A.tolist(),
        "arx_B": model.B.tolist(),
        "arx_param_std": model.param_std.tolist(),
        "y_mean_mm": y_mean,
        "p_mean": p_mean,
        "dcgain_mm_per_p": model.dcgain(),
        "fit_percent_validation": float(fit),
        "structure": d.structure,
        "gain": d.gain,
        "zeros": list(d.zeros),
        "closed_loop_poles": [[float(p.real), float(p.imag)] for p in d.poles],
        "zeta_min": d.zeta_min,
        "settling_s": d.settling_s,
        "overshoot_pct": d.overshoot_pct,
        "spec": {"zeta_min": SPEC.zeta_min, "settling_s": SPEC.settling_s},
        "tuner_messages": tried,
        "p_limits": list(P_LIMITS),
        "dt_s": DT_S,
    }


def _controller(design: dict, contact: bool):
    inner = DiscreteController.double_integrator(
        design["gain"], design["zeros"], DT_S, u_min=P_LIMITS[0], u_max=P_LIMITS[1]
    )
    return SaveFreezeRestore(inner, SAVE_BELOW, hold="saved") if contact else inner


def _controller_label(design: dict, contact: bool) -> str:
    zs = "".join(f"(z-{z:.4f})" for z in design["zeros"])
    return f"Kc={design['gain']:.5g} {zs}/(z-1)^2, p in [0,2]" + (
        ", save/relax/restore" if contact else ""
    )


# ---------------------------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------------------------
@dataclass
class RunSpec:
    """One closed-loop run: everything needed to build and simulate it, and its meta row."""

    run: str
    task: str
    scene: str
    reference_kind: str
    period_s: float
    reference_level: float
    mount: str
    curl: str
    arm_motion: str
    threshold: float
    duration_s: float
    seed: int
    build: Callable[[MujocoFinger, float, dict], dict] = field(repr=False)
    contact_control: bool = False
    decimate: int = 1


def _up_path(
    start: dict, t0: float = LEAD_FREE_S, dist: float = 0.15, v: float = 0.02
) -> Callable[[float], dict]:
    return motion.sweep(start, "z", t0, dist, v, BASE_ACCEL)


def _roll_path(
    start: dict, t0: float = LEAD_FREE_S, v: float = 2 * math.pi / 8
) -> Callable[[float], dict]:
    half = 8.0 + v / 0.5  # duration of one 2π move with a = 0.5 rad/s²

    def path(t: float) -> dict:
        return {**start, "roll": motion.out_and_back(t, t0, t0 + half, 2 * math.pi, v, 0.5)[0]}

    return path


def _free_specs() -> list[RunSpec]:
    specs = []
    start = {"x": 0.0, "y": 0.0, "z": 0.25, "roll": 0.0, "yaw": 0.0}
    k = 0
    for mount in ("vertical", "horizontal"):
        for curl in ("down", "side", "up"):

            def build(f, y0, d, _s=start):
                return {
                    "reference": LeadIn(Constant(FREE_LEVEL), y0, LEAD_FREE_S),
                    "base_path": _up_path(_s),
                    "detector": ThresholdDetector(T_CONSTANT),
                }

            specs.append(
                RunSpec(
                    f"free_const_{mount}_{curl}",
                    "free_motion",
                    "free",
                    "constant",
                    math.nan,
                    FREE_LEVEL,
                    mount,
                    curl,
                    "up",
                    T_CONSTANT,
                    14.0,
                    600 + k,
                    build,
                )
            )
            k += 1
    for period in (4.0, 2.0):
        for mount in ("vertical", "horizontal"):
            for curl in ("down", "side", "up"):

                def build(f, y0, d, _p=period, _s=start):
                    return {
                        "reference": LeadIn(Triangle(TRI_LOW, TRI_HIGH, _p), y0, LEAD_FREE_S),
                        "base_path": _up_path(_s),
                        "detector": ThresholdDetector(T_RAMP),
                    }

                specs.append(
                    RunSpec(
                        f"free_tri{period:.0f}_{mount}_{curl}",
                        "free_motion",
                        "free",
                        "triangle",
                        period,
                        TRI_HIGH,
                        mount,
                        curl,
                        "up",
                        T_RAMP,
                        16.0,
                        600 + k,
                        build,
                    )
                )
                k += 1
    for period in (4.0, 2.0):

        def build(f, y0, d, _p=period, _s=start):
            return {
                "reference": LeadIn(Triangle(TRI_LOW, TRI_HIGH, _p), y0, LEAD_FREE_S),
                "base_path": _roll_path(_s),
                "detector": ThresholdDetector(T_RAMP),
            }

        specs.append(
            RunSpec(
                f"free_tri{period:.0f}_wrist_roll",
                "free_motion",
                "free",
                "triangle",
                period,
                TRI_HIGH,
                "horizontal",
                "down",
                "wrist_roll_0_360_0",
                T_RAMP,
                24.0,
                600 + k,
                build,
            )
        )
        k += 1
    return specs


def _firm_spec() -> RunSpec:
    pose = get_scene("firm_touch_box").start.as_dict()

    def build(f, y0, d):
        return {
            "reference": TouchSwitched(Triangle(y0, FIRM_HIGH, 2.0), "firm", DT_S),
            "base_path": lambda t: pose,
            "detector": ThresholdDetector(T_RAMP),
        }

    return RunSpec(
        "firm_touch",
        "firm_touch",
        "firm_touch_box",
        "triangle",
        2.0,
        FIRM_HIGH,
        "horizontal",
        "down",
        "static_yaw_60deg",
        T_RAMP,
        5.0,
        700,
        build,
    )


def _drag_specs() -> list[RunSpec]:
    specs = []
    t0 = LEAD_TASK_S + 1.0
    for i, level in enumerate(DRAG_LEVELS):

        def build(f, y0, d, _l=level):
            return {
                "reference": LeadIn(Constant(_l), y0, LEAD_TASK_S),
                "base_path": motion.sweep(
                    {"x": 0.0, "y": 0.0, "z": 0.075}, "x", t0, 0.72, DRAG_SPEED, BASE_ACCEL
                ),
                "detector": EdgeDetector(T_CONSTANT),
            }

        specs.append(
            RunSpec(
                f"drag_{level:.0f}mm",
                "drag",
                "three_boxes",
                "constant",
                math.nan,
                level,
                "horizontal",
                "down",
                "drag_+x_0.02m/s",
                T_CONSTANT,
                t0 + 0.72 / DRAG_SPEED + 2.0,
                710 + i,
                build,
                True,
            )
        )
    return specs


def _tap_specs() -> list[RunSpec]:
    specs = []
    start = get_scene("tap_box").start.as_dict()
    for i, period in enumerate((2.0, 4.0)):

        def build(f, y0, d, _p=period):
            det = EdgeDetector(T_TAP[_p])
            return {
                "reference": LeadIn(Triangle(TAP_LOW, TAP_HIGH, _p), y0, LEAD_TASK_S),
                "base_path": motion.TapPath(det, start, LEAD_TASK_S),
                "detector": det,
            }

        specs.append(
            RunSpec(
                f"tap_{period:.0f}s",
                "tap",
                "tap_box",
                "triangle",
                period,
                TAP_HIGH,
                "horizontal",
                "down",
                "approach_-y_0.002m/s_then_+x_0.003m/s",
                T_TAP[period],
                65.0,
                720 + i,
                build,
            )
        )
    return specs


def raster_specs(scene: str) -> list[RunSpec]:
    """The raster passes over ``scene`` (a key of RASTER): one constant-curvature drag along +x
    per y in [y_lo, y_hi] every PASS_STEP m, with the debounced edge detector.

    Dissertation: §6.5, Fig. 6.13.
    """
    z, across, x0, length = RASTER[scene]
    ys = np.round(raster_passes(x0, length, across, PASS_STEP)["y0_m"].to_numpy(), 6)
    specs = []
    for i, yp in enumerate(ys):

        def build(f, y0, d, _y=float(yp)):
            return {
                "reference": LeadIn(Constant(DRAG_LEVELS[1]), y0, LEAD_TASK_S),
                "base_path": motion.sweep(
                    {"x": x0, "y": _y, "z": z}, "x", LEAD_TASK_S, length, DRAG_SPEED, BASE_ACCEL
                ),
                "detector": EdgeDetector(T_CONSTANT),
            }

        specs.append(
            RunSpec(
                f"raster_{scene}_{i:02d}",
                "raster",
                scene,
                "constant",
                math.nan,
                DRAG_LEVELS[1],
                "horizontal",
                "down",
                f"pass_+x_0.02m/s_y={yp:+.3f}",
                T_CONSTANT,
                LEAD_TASK_S + length / DRAG_SPEED + 1.0,
                800 + 100 * list(RASTER).index(scene) + i,
                build,
                True,
                RASTER_DECIMATE,
            )
        )
    return specs


def run_specs() -> list[RunSpec]:
    """Every closed-loop run of the dataset, in file order."""
    return (
        _free_specs()
        + [_firm_spec()]
        + _drag_specs()
        + _tap_specs()
        + raster_specs("boxes_table")
        + raster_specs("valve_wheel")
    )


RUN_COLUMNS = log_columns(
    "", "touch", "contact_truth", "contact_force_n", "x_m", "y_m", "z_m", "roll_rad"
)
#: decimals kept per column (µm for positions, 1e-4 mm for the signal, 1e-4 N, 1e-5 for p)
ROUNDING = {
    "t_s": 3,
    "ref": 4,
    "y": 4,
    "error": 4,
    "p_cmd": 5,
    "p_meas": 5,
    "contact_force_n": 4,
    "x_m": 6,
    "y_m": 6,
    "z_m": 6,
    "roll_rad": 5,
}
META_COLUMNS = [
    "run",
    "task",
    "scene",
    "reference_kind",
    "period_s",
    "reference_level",
    "mount",
    "curl",
    "arm_motion",
    "threshold",
    "controller",
    "seed",
]


def simulate_run(
    spec: RunSpec, design: dict, finger: MujocoFinger | None = None
) -> tuple[pd.DataFrame, dict]:
    """Run one spec; returns its log (RUN_COLUMNS) and its meta row.

    ``finger`` may be a MujocoFinger of the same scene/mount/curl to reuse (its seed is reset)."""
    if finger is None or (finger.scene.name, finger.mount, finger.curl) != (
        spec.scene,
        spec.mount,
        spec.curl,
    ):
        finger = MujocoFinger(spec.scene, spec.mount, spec.curl, dt=DT_S, seed=spec.seed)
    finger.seed = spec.seed
    probe = spec.build(finger, 0.0, design)
    finger.set_base(**probe["base_path"](0.0))
    y0 = round(finger.reset(), 3)
    parts = spec.build(finger, y0, design)
    controller = _controller(design, spec.contact_control)
    log = run_loop(
        finger,
        controller,
        parts["reference"],
        duration_s=spec.duration_s,
        detector=parts["detector"],
        base_path=parts["base_path"],
    )
    log.insert(0, "run", spec.run)
    log = log[RUN_COLUMNS].iloc[:: spec.decimate].round(ROUNDING).reset_index(drop=True)
    log["error"] = (log["ref"] - log["y"]).round(
        ROUNDING["error"]
    )  # keep error = ref − y after rounding
    log[list(ROUNDING)] += 0.0  # no "-0" in the files
    return log, meta_row(spec, design)


def meta_row(spec: RunSpec, design: dict) -> dict:
    """The runs_meta.csv row of ``spec``."""
    return {
        "run": spec.run,
        "task": spec.task,
        "scene": spec.scene,
        "reference_kind": spec.reference_kind,
        "period_s": spec.period_s,
        "reference_level": spec.reference_level,
        "mount": spec.mount,
        "curl": spec.curl,
        "arm_motion": spec.arm_motion,
        "threshold": spec.threshold,
        "controller": _controller_label(design, spec.contact_control),
        "seed": spec.seed,
    }


def simulate_runs(
    specs: list[RunSpec], design: dict, physics: dict | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Simulate ``specs`` in order (reusing one finger per scene/mount/curl, of ``physics``)."""
    logs, metas, fingers = [], [], {}
    for spec in specs:
        key = (spec.scene, spec.mount, spec.curl)
        if key not in fingers:
            fingers[key] = MujocoFinger(
                spec.scene, spec.mount, spec.curl, dt=DT_S, seed=spec.seed, **(physics or {})
            )
        log, meta = simulate_run(spec, design, fingers[key])
        logs.append(log)
        metas.append(meta)
    return pd.concat(logs, ignore_index=True), pd.DataFrame(metas, columns=META_COLUMNS)


CSV_OPTS = {"float_format": "%.6g", "lineterminator": "\n"}


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write identification.csv, controller.json, setup.json, runs.csv, runs_meta.csv and README.md
    (``physics``: parameter values other than the defaults, stated in the README)."""
    out_dir = Path(out_dir)
    ident = identification_records(physics=physics)
    paths = [results.write_csv(ident, out_dir / "identification.csv", **CSV_OPTS)]
    design = design_controller(ident)
    paths.append(results.write_json(out_dir / "controller.json", design))
    paths.append(write_setup(out_dir, setup_data(design)))
    runs, meta = simulate_runs(run_specs(), design, physics)
    paths.append(results.write_csv(runs, out_dir / "runs.csv", **CSV_OPTS))
    paths.append(results.write_csv(meta, out_dir / "runs_meta.csv", **CSV_OPTS))
    readme = out_dir / "README.md"
    with results.atomic_path(readme) as tmp:
        tmp.write_text(readme_text(design, meta, physics), encoding="utf-8")
    return paths + [readme]


def finger_kinematics(
    physics: FingerPhysics | None = None, level_mm: float = DRAG_LEVELS[1]
) -> dict:
    """setup.json ``kinematics``: the constant-curvature arc that stands in for the four-link finger.

    The finger (``kinesthetic.sim.plants.mujoco_finger``, horizontal mount) points −x from the
    flange: a rigid mount and link 1, three hinges one link length L apart, link 4 ending in the
    ``tip`` site (capsule end). The arc starts in the middle of link 1 (mount + L/2 from the flange)
    and ends at the tip site; for equal hinge angles θ its curvature κ = 2 Σ dᵢ θ / Lc² (dᵢ: hinge
    i to the tip, Lc the arc length) makes the arc's tip drop equal the chain's to first order in θ
    (the equal-angle chain). The reading y = 1000 K Σ(sᵢ − 2l)
    (Eq. 6.1, y = 0 straight) is nearly linear in θ; the relation is the secant from the straight
    finger to the drag/raster reference ``level_mm`` (exact at both, < 1 % between). Against the
    equal-angle chain the arc's tip is 0.2 mm off at the reference and 1.7 mm at most over 0–90°
    of bend; against the MuJoCo finger in free air, whose gravity bends the root hinge most, 3–5 mm
    (tests/test_touch_kinematics.py). Gravity and unequal hinge angles in contact are not in the
    block; the links' radius is (``radius_m``).

    Dissertation: §6.2 (Eq. 6.1, the finger), §6.5 (the maps).
    """
    ph = physics or FingerPhysics()
    L, K, gap, d = ph.link_length_m, ph.sensor_gain, ph.sensor_half_gap_m, ph.sensor_offset_m
    root = ph.mount_length_m + L / 2
    hinges = ph.mount_length_m + L * np.arange(1, 4)
    tip = ph.mount_length_m + 4 * L + ph.link_radius_m  # the tip site: link 4's end + radius
    length = tip - root
    kappa_per_theta = 2 * float(np.sum(tip - hinges)) / length**2

    def reading(theta: float) -> float:
        return 3000.0 * K * (theta * (gap / math.tan(theta / 2) + d) - 2 * gap)  # mm, 3 hinges

    lo, hi = 1e-6, 1.5
    for _ in range(100):  # bisection: θ at the reference level (reading rises with θ)
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if reading(mid) < level_mm else (lo, mid)
    theta_ref = 0.5 * (lo + hi)
    return {
        "model": "constant_curvature",
        "length_m": round(length, 6),
        "y_flat": 0.0,
        "curvature_per_unit": float(f"{kappa_per_theta * theta_ref / level_mm:.6g}"),
        "radius_m": ph.link_radius_m,
        "mount": {
            "origin_m": [round(-root, 6), 0.0, 0.0],
            "pitch_deg": 0.0,
            "heading_deg": 180.0,
            "curl": "down",
        },
    }


def setup_data(design: dict) -> dict:
    """setup.json: the two on-board controllers (keyed by the runs' ``controller`` label), the
    §6.4.2 thresholds, the actuator range and every scene's true geometry."""
    scenes = ("free", "firm_touch_box", "three_boxes", "tap_box", "boxes_table", "valve_wheel")
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch6",
        "description": "SIMULATED Ch. 6 experiments: MuJoCo compliant multi-link finger "
        "(kinesthetic.sim.virtual_lab.ch6_multilink)",
        "units": {"y": "mm", "p": "dimensionless command"},
        "h_s": DT_S,
        "actuator": {"p_min": P_LIMITS[0], "p_max": P_LIMITS[1]},
        "controllers": {
            _controller_label(design, c): to_entry(
                _controller(design, c),
                "tuned on the identified ARX(2,2)" + (" with save/relax/restore" if c else ""),
            )
            for c in (False, True)
        },
        "default_controller": _controller_label(design, False),
        "thresholds": {"constant": T_CONSTANT, "triangle": T_RAMP, "ramp": T_RAMP},
        "references": {
            "drag_levels_mm": list(DRAG_LEVELS),
            "tap_thresholds_by_period_s": {str(k): v for k, v in T_TAP.items()},
        },
        "scenes": {name: {"frame": "world", **scene_to_dict(get_scene(name))} for name in scenes},
        "kinematics": finger_kinematics(),
        "extra": {
            "paper_inputs": paper_inputs("ch6_multilink"),
            "save_below": SAVE_BELOW,
            "pass_step_m": PASS_STEP,
            "drag_speed_mps": DRAG_SPEED,
        },
    }


def readme_text(design: dict, meta: pd.DataFrame, physics: dict | None = None) -> str:
    """README.md of the dataset for this design and runs_meta table."""
    finger = MujocoFinger(
        **(physics or {})
    ).meta()  # the values every run uses, and MuJoCo's version
    phys = "\n".join(f"| `{k}` | {finger[k]} |" for k in PHYSICS_NAMES)
    if physics:  # a sensitivity sample, not the shipped dataset
        phys = f"| (sensitivity sample: {sorted(physics)} differ from the defaults) | |\n{phys}"
    counts = meta.groupby("task", sort=False).size()
    kin = finger_kinematics()
    return README.format(
        version=finger["mujoco_version"],
        phys=phys,
        seed=SEED,
        step_ms=finger["timestep_s"] * 1e3,
        lead_free=LEAD_FREE_S,
        lead_task=LEAD_TASK_S,
        settled=LEAD_FREE_S + 2.0,
        free_level=FREE_LEVEL,
        tri_low=TRI_LOW,
        tri_high=TRI_HIGH,
        firm_high=FIRM_HIGH,
        tap_low=TAP_LOW,
        tap_high=TAP_HIGH,
        drag_t0=LEAD_TASK_S + 1.0,
        counts=", ".join(f"{t}: {n}" for t, n in counts.items()),
        kin_origin=-kin["mount"]["origin_m"][0],
        kin_length=kin["length_m"],
        kin_c=kin["curvature_per_unit"],
        kin_r=kin["radius_m"],
        **_fmt(design),
    )


def _fmt(d: dict) -> dict:
    return {
        "A": ", ".join(f"{a:.5g}" for a in d["arx_A"]),
        "B": ", ".join(f"{b:.5g}" for b in d["arx_B"]),
        "fit": f"{d['fit_percent_validation']:.1f}",
        "dc": f"{d['dcgain_mm_per_p']:.2f}",
        "ymean": f"{d['y_mean_mm']:.3f}",
        "pmean": f"{d['p_mean']:.4f}",
        "structure": d["structure"],
        "gain": f"{d['gain']:.5g}",
        "zeros": ", ".join(f"{z:.4f}" for z in d["zeros"]),
        "zeta": f"{d['zeta_min']:.3f}",
        "ts": f"{d['settling_s']:.2f}",
        "os": f"{d['overshoot_pct']:.1f}",
        "one_zero": d["tuner_messages"].get("one_zero", ""),
    }


# verbatim README text: its long lines cannot be wrapped without changing the file
README = """# ch6_multilink — SIMULATED Ch. 6 experiments on a MuJoCo compliant multi-link finger

**These data are simulated.** No recording of the dissertation's V-REP finger was published;
every file here is written by `python -m kinesthetic.sim.virtual_lab ch6_multilink`
(`kinesthetic/sim/virtual_lab/ch6_multilink.py`) with `kinesthetic.sim.plants.MujocoFinger`, MuJoCo
{version} (`mujoco-core`), integrator implicitfast, {step_ms:g} ms physics step, sample period h = 0.05 s.
Regeneration is byte-identical on the same MuJoCo version and machine; tests compare statistics.
Master seed {seed}; each run's noise seed is in `runs_meta.csv` (`seed`).

## The finger (§6.2)
Four capsule links joined by three compliant hinges; one dimensionless input p ∈ [0, 2] gives
the torque `torque_per_p_nm · p` at every hinge (a fixed tendon) through a first-order lag
(`pressure_tau_s`); gravity on. Its base (the UR5 flange) is servo-driven toward the commanded
pose at a bounded speed. The signal y [mm] follows Eq. (6.1) as the change from the straight
finger: y = K·Σ(s_i − 2l), s_i = θ_i (l / tan(θ_i/2) + d) — the text's "length difference …
and 2l"; the printed formula without the −2l gives y + 6Kl (= y + 54 mm here).
Mounts: `horizontal` (finger parallel to the table, pointing −x at yaw 0, trailing a base that
moves +x) and `vertical` (hanging); curls `down` / `side` / `up` rotate the bending direction
by 0°, 90°, 180° about the finger axis (Fig. 6.8–6.10).

| physics parameter | default |
|---|---|
{phys}

## identification.csv (contract of `kinesthetic.io.identification`)
Columns: `experiment`, `role` (`estimation` | `validation`), `t_s` [s], `p_kpa`, `y` [mm].
**`p_kpa` holds the dimensionless input p ∈ {{0, 2}}**, not kPa (the contract's column name is
kept). Open-loop biased PRBS p = 1 ± 1, sign flip probability 0.5 (Eq. 6.7), h = 0.05 s;
estimation 1200 samples (60 s), validation 600 (30 s), each from rest in free air;
experiments `multilink_horizontal_down` and `multilink_vertical_down`. y(k) is measured at
t_k while p(k) is applied from t_k on.

## setup.json — what the notebooks need to know about these experiments
`reproduces: "ch6"` (the notebooks compare with the dissertation), the two on-board controllers
above keyed by the `controller` label of `runs_meta.csv`, the §6.4.2 thresholds per reference
kind (constant 1 mm, triangle/ramp 3 mm), the command range [0, 2], the true geometry of every
scene (`kinesthetic.sim.scenes`), read by `kinesthetic.io.load_setup`, and `kinematics`: the
constant-curvature arc standing in for the four-link finger, so that notebook 08 can place contacts
in the world (`ch6_multilink.finger_kinematics`: from the middle of link 1, {kin_origin:g} m behind the
flange along −x, to the tip site, {kin_length:g} m; κ = {kin_c:g} 1/m per mm of y, y = 0 straight; radius
{kin_r:g} m; its tip is within 5 mm of the MuJoCo finger's in free air, whose gravity bends the root hinge most).

## controller.json — the design used by every closed-loop run
ARX(2, 2) (`kinesthetic.ident.sysid.fit_arx`) on the mean-removed estimation record of
`multilink_horizontal_down` (y mean {ymean} mm, p mean {pmean}): A = [{A}], B = [{B}]
(z⁻¹, z⁻²), DC gain {dc} mm per unit p, validation fit {fit} % (simulation, NRMSE).
`kinesthetic.control.tuning.tune` for ζ ≥ 0.707 and t_s < 1.5 s (§6.4.1): one zero: "{one_zero}";
used: {structure}, Dc(z) = {gain} · ∏(z − z_i)/(z − 1)², zeros [{zeros}], worst ζ {zeta},
t_s {ts} s, step overshoot {os} %. Commands clamped to [0, 2] with conditional-integration
anti-windup (`DiscreteController`). In drags and raster passes the controller is wrapped in the
§6.5 rule as the text words it (`SaveFreezeRestore(hold="saved")`): save the
command while |e| < 0.25, stop integrating in contact and hold the saved (pre-contact) command
there — "the curvature of the finger was allowed to relax" — and resume from it on release.
Holding the *last* command instead (`SaveFreezeRestore` as is) keeps the effort wound up during
the 4-sample detection delay; on this finger that leaves it 1–2 mm past the reference after it
drops off a box, |e| stays above T = 1 and the release is never detected.

## runs.csv — a row per sample
| column | unit | meaning |
|---|---|---|
| `run` | | run name (key of runs_meta.csv) |
| `t_s` | s | time from the start of the run |
| `ref`, `y`, `error` | mm | reference, signal, ref − y |
| `p_cmd`, `p_meas` | 1 | commanded p and the lagged p acting on the finger |
| `mode` | | `track`, or `firm` after the firm-touch switch |
| `touch` | bool | detector output (firm touch and free runs: latched threshold block; drags, taps, rasters: §6.4.4 edge block with 4-sample debounce) |
| `contact_truth` | bool | simulator ground truth: any finger–object (or table) pair closer than 0.2 mm |
| `contact_force_n` | N | total normal contact force |
| `x_m`, `y_m`, `z_m` | m | base (flange) position, world frame (table top z = 0) |
| `roll_rad` | rad | wrist roll |

Raster passes are stored at every 4th sample (0.2 s, 4 mm of travel; passes are 5 mm apart) to
keep the file small;
all other runs at every sample (0.05 s). Values are rounded (positions to 1 µm, y/ref/error to
1e-4 mm, p to 1e-5, forces to 1e-4 N) before writing.

## runs_meta.csv — a row per run ({counts})
`run`, `task` (free_motion | firm_touch | drag | tap | raster), `scene`, `reference_kind`
(`constant`: a lead-in from the rest signal to the level, then hold; `triangle`), `period_s`,
`reference_level` (constant level, or the triangle's peak) [mm], `mount`, `curl`, `arm_motion`,
`threshold` [mm], `controller`, `seed`.
- free_motion (§6.4.2, 20 runs): base at (0, 0, 0.25) m rising 0.15 m at 0.02 m/s from
  t = {lead_free:g} s (trapezoidal velocity, 0.05 m/s²); constant {free_level:g} mm (T = 1) for 2 mounts × 3 curls;
  triangles {tri_low:g} → {tri_high:g} mm with 4 s and 2 s periods (T = 3) for 2 mounts × 3 curls; wrist roll
  0 → 360° → 0 (8 s each way) with the 4 s and 2 s triangles, horizontal. Every reference starts
  with a smooth {lead_free:g} s cosine lead-in from the rest signal, which settles within 2 s: take the
  free-motion error distributions for t > {settled:g} s ("once the finger reached equilibrium",
  §6.4.2). The triangles' range is not given in the text; it was chosen so that the largest
  free error of the 2 s triangle is the text's |e_max| ≈ 2.5 mm (the loop is nearly linear:
  the corner error scales with span/period).
- firm_touch (§6.4.3): scene `firm_touch_box`, base yawed 60°, 0.05 m above the box top, the
  finger reaching over it; 2 s triangle from the rest signal to {firm_high:g} mm, latched block T = 3,
  then the firm hold (hold the reference of the detection sample, Eq. 5.11).
- drag (§6.5): scene `three_boxes`, base z = 0.075 m, x 0 → 0.72 m at 0.02 m/s from
  t = {drag_t0:g} s, references 23/24/25 mm ({lead_task:g} s lead-in), edge block T = 1.
- tap (§6.5): scene `tap_box`, base z = 0.085 m, finger pointing −y; approach along −y at
  0.002 m/s until the edge block first sets, then along +x at 0.003 m/s; triangles
  {tap_low:g} → {tap_high:g} mm with 2 s (T = 3) and 4 s (T = 2) periods ({lead_task:g} s lead-in).
- raster (§6.5, Fig. 6.13): passes along +x at 0.02 m/s, 0.005 m apart in y, reference 24 mm
  ({lead_task:g} s lead-in, motion from t = {lead_task:g} s), edge block T = 1; `boxes_table` base z = 0.075 m,
  y ∈ [−0.095, 0.095] m, x from 0.02 m over 0.41 m; `valve_wheel` base z = 0.0675 m,
  y ∈ [−0.115, 0.115] m, x from 0 over 0.40 m. The
  true footprints and heights are in `kinesthetic.sim.scenes` (`get_scene(name)`). The map
  is offset from the objects by the base-to-contact distance (the finger trails the base by
  ≈ 0.06–0.1 m along −x). At the wheel's base height the free finger's lowest point is ≈ 8 mm
  above the table, so the rim and hub (19 mm) show clearly and the spokes (12 mm) barely; a
  lower base lets the trailing finger hook inside the rim.
"""  # noqa: E501
