"""Dataset ``ch7_free_motion``: the Ch. 7 free-motion suite and many free/contact runs, simulated.

The finger is :class:`kinesthetic.sim.plants.arx.ArxFinger` with the published Ch. 7 model
(7.10)–(7.11), h = 0.15 s, under the library's controller
``DiscreteController.double_integrator(0.25, [0.35, 0.85], h, gain_scale=h)`` — Eq. (7.13) with
the Kc·h (N = 1) reading of Eq. (7.14) that notebook 05 shows is the stable one — run by
:func:`kinesthetic.control.loop.run_loop`. Pressure commands are clamped to the regulator's 0–50 kPa.

The Stretch RE1 arm (§7.5.2) is not simulated as a mechanism: ArxFinger has no arm. Its motion
enters as a pressure-equivalent disturbance (see :class:`StretchFinger`): the base acceleration
component in the finger's bending plane acts like a change of gravity, and gravity costs the
finger ``GRAVITY_KPA_PER_G`` = 3 kPa per g (half the 6 kPa "up" vs "down" shift of the Ch. 5
static-map finger, :data:`kinesthetic.sim.plants.static_map.ORIENTATION_SHIFT_KPA`, over its 2 g
swing). At 0.01 m/s with a trapezoidal profile of 0.02 m/s² the disturbance is at most
3 · 0.02/9.81 ≈ 0.006 kPa, i.e. ≈ 0.27 kΩ through the 43.5 kΩ/kPa DC gain — small, as the text
finds ("the motion of the arm has little effect on the error").

Files:
- ``runs.csv`` / ``runs_meta.csv`` (contract of :mod:`kinesthetic.io.runs`): the 6-run suite of
  §7.5.2 — constant curvature and the 6 s triangle, each while the arm telescopes (z), the lift
  moves (y), the base drives (x); every sample of :func:`run_loop`'s log.
- ``error_runs.csv`` / ``error_runs_meta.csv`` (contract of :mod:`kinesthetic.io.error_runs`):
  ``N_FREE`` more free runs per reference kind (seeds differ, arm axis cycles z, y, x) for
  false-alarm estimation and ``N_CONTACT`` contact runs per kind for detection delays — on
  the MuJoCo soft finger moved by the arm into an object
  (:mod:`kinesthetic.sim.virtual_lab.ch7_pressing`) —, stored compactly as run id, t_s, ref,
  error, contact_truth only (keeps the folder < 2 MB).
- ``setup.json`` (contract of :mod:`kinesthetic.io.setup`, :func:`setup_data`): ``reproduces``
  "ch7", the controller, the published thresholds per reference kind, the references, units, h,
  and in ``extra.plant`` the published G(z) the model-residual detector needs.
- ``README.md``.

Dissertation: §7.5.1–7.5.2, Eq. (7.10)–(7.14), Fig. 7.7.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kinesthetic.control.controllers import DiscreteController, to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.io import results
from kinesthetic.sim.plants.arx import CH7_A, CH7_B, CH7_DT_S, ArxFinger
from kinesthetic.sim.virtual_lab import (
    ch7_pressing,
    motion,
    paper_inputs,
    soft_physics,
    write_setup,
)
from kinesthetic.touch.references import Constant, LeadIn, Triangle

SEED = 75
KC, ZEROS = 0.25, (0.35, 0.85)  # Eq. (7.13)
P_RANGE_KPA = (0.0, 50.0)
# noise of ch7_soft_finger (σ_e = 2, ripple 0.1/0.03 kPa) scaled by NOISE_SCALE: calibrated so that
# the largest constant-reference free error of the 6-run suite is ≈ 2.7 kΩ (§7.5.2)
NOISE_SCALE = 0.2
NOISE_STD, RIPPLE_INFLATE_KPA, RIPPLE_DEFLATE_KPA = (
    2.0 * NOISE_SCALE,
    0.1 * NOISE_SCALE,
    0.03 * NOISE_SCALE,
)
CONSTANT_LEVEL = 200.0  # kΩ (≈ 4.6 kPa at DC)
TRI_LOW, TRI_SPAN = 100.0, 193.0  # kΩ; span calibrated: largest free triangle error ≈ 20.4 kΩ
PERIOD_S = 6.0  # §7.5.2
LEAD_S, SETTLE_S = 4.0, 2.0  # cosine lead-in from rest; errors are taken for t > LEAD_S + SETTLE_S
DURATION_S = 30.0
ARM_SPEED, ARM_ACCEL = 0.01, 0.02  # m/s (§7.5.2), m/s² (chosen)
ARM_T0_S = LEAD_S + SETTLE_S
ARM_MOVES = {
    "z": (0.10, True),
    "y": (0.10, True),
    "x": (0.20, False),
}  # axis → (distance m, and back)
MOUNT_DEG = 30.0  # §7.5.2: the finger points 30° below the horizontal, curling down
GRAVITY_KPA_PER_G = 3.0
G = 9.81
T_CONSTANT, T_PERIODIC = 4.0, 22.0  # §7.5.2 thresholds (kΩ)
N_FREE, N_CONTACT = 100, 50  # per reference kind
UNPUBLISHED = soft_physics.UNPUBLISHED  #: the contact runs' soft finger (the sensitivity study's)
CONTACT_WINDOW_S = (8.0, 26.0)  # contact onset drawn uniformly in this window
CONTACT_RATE = {
    "constant": 2.0,
    "triangle": -30.0,
}  # kΩ/s taken from the allowed signal (< 0: it still rises)
SUITE_KINDS = ("constant", "triangle")
CONTROLLER_LABEL = (
    "Kc*h*(z-0.35)(z-0.85)/(z-1)^2, Kc=0.25, h=0.15"  # the runs_meta ``controller`` label
)


def arm_motion(axis: str, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Base position offset and acceleration (x, y, z) [m, m/s²] at t for the move along ``axis``:
    out ``distance`` from ARM_T0_S and (z, y) back again, 0.01 m/s, trapezoidal profile."""
    if axis not in ARM_MOVES:
        raise ValueError(f"arm_motion(axis={axis!r}): expected one of {sorted(ARM_MOVES)}")
    distance, back = ARM_MOVES[axis]
    if back:
        move_s = distance / ARM_SPEED + ARM_SPEED / ARM_ACCEL
        t_back = ARM_T0_S + move_s
        pos, acc = motion.out_and_back(t, ARM_T0_S, t_back, distance, ARM_SPEED, ARM_ACCEL)
    else:
        pos, acc = motion.trapezoid(t, ARM_T0_S, distance, ARM_SPEED, ARM_ACCEL)
    i = "xyz".index(axis)
    xyz, axyz = np.zeros(3), np.zeros(3)
    xyz[i], axyz[i] = pos, acc
    return xyz, axyz


class StretchFinger:
    """ArxFinger on a moving Stretch arm, with an optional obstacle.

    Arm: the applied pressure is p + GRAVITY_KPA_PER_G · (a · n)/g, with a the base acceleration
    and n = (0, cos 30°, sin 30°) the in-plane normal of a finger that points 30° below the
    horizontal along z and curls down in the (y, z) plane; the base drive (x) accelerates it out
    of that plane and does not change its curvature to first order.
    Obstacle (contact events, from ``contact_onset_s`` on): the signal cannot exceed the level
    y_c(t) = y(t_on) − rate·(t − t_on), y(t_on) the free signal at onset: ``rate`` < 0 is a
    compliant object in the path of a flexing finger (the signal still rises, more slowly),
    ``rate`` = 0 a rigid one, ``rate`` > 0 the arm pressing the finger onto an object.
    ``truth["contact"]`` is True while blocked.
    """

    pressure_unit = "kpa"

    def __init__(
        self,
        finger: ArxFinger,
        axis: str,
        contact_onset_s: float | None = None,
        contact_rate: float = 0.0,
    ) -> None:
        self.finger, self.axis, self.dt = finger, axis, finger.dt
        self.onset, self.rate = contact_onset_s, float(contact_rate)
        s = math.radians(MOUNT_DEG)
        self.normal = np.array([0.0, math.cos(s), math.sin(s)])
        self.truth: dict[str, Any] = {}
        self.reset()

    def _truth(self, contact: bool) -> None:
        xyz, _ = arm_motion(self.axis, self._k * self.dt)
        self.truth = {"contact": contact, "p_meas": self.finger.truth["p_meas"], "base_xyz_m": xyz}

    def reset(self) -> float:
        self._k, self._y_on = 0, None
        y = self.finger.reset()
        self._truth(False)
        return y

    def step(self, p: float) -> float:
        _, acc = arm_motion(self.axis, self._k * self.dt)
        y = self.finger.step(float(p) + GRAVITY_KPA_PER_G * float(acc @ self.normal) / G)
        self._k += 1
        t = self._k * self.dt
        contact = False
        if self.onset is not None and t >= self.onset - 1e-9:
            if self._y_on is None:
                self._y_on = y
            level = self._y_on - self.rate * (t - self.onset)
            contact = y > level
            y = min(y, level)
        self._truth(contact)
        return y


def contact_onset(kind: str, rng: np.random.Generator) -> float:
    """Contact onset (s): constant reference uniform in CONTACT_WINDOW_S; triangle on a rise
    (the 2nd–4th after the lead-in) at a uniform 10–90 % of it, so the object sits in the range."""
    if kind == "constant":
        return float(rng.uniform(*CONTACT_WINDOW_S))
    return (
        LEAD_S
        + PERIOD_S * float(rng.integers(1, 4))
        + 0.5 * PERIOD_S * float(rng.uniform(0.1, 0.9))
    )


def controller() -> DiscreteController:
    """Eq. (7.13) with Kc·h (Eq. 7.14, N = 1), clamped to the regulator's range, anti-windup."""
    return DiscreteController.double_integrator(
        KC, list(ZEROS), CH7_DT_S, gain_scale=CH7_DT_S, u_min=P_RANGE_KPA[0], u_max=P_RANGE_KPA[1]
    )


def reference(kind: str, start: float = 0.0) -> LeadIn:
    """The suite's reference: a 4 s cosine lead-in from the rest signal ``start`` (the ARX
    finger's 0), then constant or the 6 s triangle."""
    if kind == "constant":
        return LeadIn(Constant(CONSTANT_LEVEL), start, LEAD_S)
    if kind == "triangle":
        return LeadIn(Triangle(TRI_LOW, TRI_LOW + TRI_SPAN, PERIOD_S), start, LEAD_S)
    raise ValueError(f"reference(kind={kind!r}): expected one of {SUITE_KINDS}")


def arx_finger(seed: int) -> ArxFinger:
    """The printed Ch. 7 model (7.10)–(7.11) with this dataset's calibrated noise, commands limited
    to ``P_RANGE_KPA`` (also the finger of ch7_orientations and ch7_contact); deterministic per seed."""
    return ArxFinger(
        CH7_A,
        CH7_B,
        CH7_DT_S,
        noise_std=NOISE_STD,
        ripple_inflate_kpa=RIPPLE_INFLATE_KPA,
        ripple_deflate_kpa=RIPPLE_DEFLATE_KPA,
        p_range_kpa=P_RANGE_KPA,
        rng=seed,
    )


def simulate(kind: str, axis: str, seed: int, contact_onset_s: float | None = None) -> pd.DataFrame:
    """One closed-loop run (the log of :func:`run_loop`); deterministic per seed."""
    finger = arx_finger(seed)
    plant = StretchFinger(finger, axis, contact_onset_s, CONTACT_RATE[kind])
    return run_loop(plant, controller(), reference(kind), duration_s=DURATION_S)


def _suite() -> tuple[pd.DataFrame, pd.DataFrame]:
    logs, meta = [], []
    for i, (kind, axis) in enumerate((k, a) for k in SUITE_KINDS for a in ("z", "y", "x")):
        seed = SEED * 100 + i
        name = f"free_{kind}_{axis}"
        logs.append(simulate(kind, axis, seed).assign(run=name))
        meta.append(
            {
                "run": name,
                "task": "free_motion",
                "reference_kind": kind,
                "period_s": PERIOD_S if kind == "triangle" else math.nan,
                "reference_level": CONSTANT_LEVEL if kind == "constant" else TRI_LOW + TRI_SPAN,
                "reference_low": CONSTANT_LEVEL if kind == "constant" else TRI_LOW,
                "arm_motion": axis,
                "threshold": T_CONSTANT if kind == "constant" else T_PERIODIC,
                "controller": CONTROLLER_LABEL,
                "seed": seed,
            }
        )
    runs = pd.concat(logs, ignore_index=True)
    runs = runs[["run"] + [c for c in runs.columns if c != "run"]]
    return runs, pd.DataFrame(meta)


def soft_rest_reading() -> float:
    """The soft finger's deflated reading on the 30° mount, curling down (noise-free) [kΩ]."""
    f = soft_physics.soft_finger("free", direction=1, noise_std_kohm=0.0)
    f.set_base(*ch7_pressing.START_M)
    return round(f.reset(), 6)


def contact_run(kind: str, axis: str, seed: int) -> tuple[pd.DataFrame, float]:
    """One contact error run on the MuJoCo soft finger pressed into an object by the arm
    (:mod:`kinesthetic.sim.virtual_lab.ch7_pressing`), the onset drawn by :func:`contact_onset`;
    returns the log and the true onset [s]."""
    onset = CH7_DT_S * round(contact_onset(kind, np.random.default_rng(seed)) / CH7_DT_S)
    start = soft_rest_reading()
    return ch7_pressing.pressing_run(
        axis,
        seed,
        onset,
        controller,
        lambda: reference(kind, start),
        duration_s=DURATION_S,
        t0_s=ARM_T0_S,
        speed=ARM_SPEED,
        accel=ARM_ACCEL,
    )


def error_run_specs() -> list[dict]:
    """Every error run's id, role, reference kind, arm axis and seed, in the order written."""
    specs, rid = [], 0
    for kind in SUITE_KINDS:
        for role, n in (("free", N_FREE), ("contact", N_CONTACT)):
            for j in range(n):
                specs.append(
                    {
                        "run": rid,
                        "role": role,
                        "reference_kind": kind,
                        "arm_motion": "zyx"[j % 3],
                        "seed": SEED * 10000 + rid,
                    }
                )
                rid += 1
    return specs


def error_run(spec: dict) -> tuple[pd.DataFrame, dict]:
    """One error run as written: free on the ARX finger (:func:`simulate`), contact on the soft
    finger (:func:`contact_run`); its compact log and its meta row."""
    kind, axis, seed = spec["reference_kind"], spec["arm_motion"], spec["seed"]
    onset = math.nan
    if spec["role"] == "contact":
        log, onset = contact_run(kind, axis, seed)
    else:
        log = simulate(kind, axis, seed)
    frame = pd.DataFrame(
        {
            "run": spec["run"],
            "t_s": log["t_s"],
            "ref": log["ref"].round(3),
            "error": log["error"].round(3),
            "contact_truth": log["contact_truth"].astype(int),
        }
    )
    return frame, {**spec, "contact_onset_s": onset, "contact_rate_kohm_s": math.nan}


def _error_runs() -> tuple[pd.DataFrame, pd.DataFrame]:
    out = [error_run(spec) for spec in error_run_specs()]
    return pd.concat([f for f, _ in out], ignore_index=True), pd.DataFrame([m for _, m in out])


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write runs.csv, runs_meta.csv, error_runs.csv, error_runs_meta.csv, setup.json and README.md
    (``physics``: other values of :data:`UNPUBLISHED` for the soft finger of the contact runs, a
    sensitivity sample; the ARX finger of the free runs has none)."""
    with soft_physics.varied(physics):
        return _generate(Path(out_dir))


def _generate(out_dir: Path) -> list[Path]:
    runs, meta = _suite()
    err, err_meta = _error_runs()
    fmt = {"float_format": "%.6g", "lineterminator": "\n"}
    paths = [
        results.write_csv(runs, out_dir / "runs.csv", **fmt),
        results.write_csv(meta, out_dir / "runs_meta.csv", **fmt),
        results.write_csv(err, out_dir / "error_runs.csv", **fmt),
        results.write_csv(err_meta, out_dir / "error_runs_meta.csv", **fmt),
        write_setup(out_dir, setup_data()),
    ]
    readme = out_dir / "README.md"
    with results.atomic_path(readme) as tmp:
        tmp.write_text(_readme(), encoding="utf-8")
    return paths + [readme]


def ch7_loop_setup(controllers: dict, default: str) -> dict:
    """The setup.json entries every Ch. 7 dataset shares, in this order: units, sample time,
    actuator range, the controllers (label → entry) and the default one's label."""
    return {
        "units": {"y": "kOhm", "p": "kPa"},
        "h_s": CH7_DT_S,
        "actuator": {"p_min": P_RANGE_KPA[0], "p_max": P_RANGE_KPA[1]},
        "controllers": controllers,
        "default_controller": default,
    }


def setup_data() -> dict:
    """setup.json: the Kc·h controller (keyed by the runs' ``controller`` label), the §7.5.2
    thresholds per reference kind, the references, units, h, the regulator's range, and the
    published plant G(z) = B/A of Eq. (7.10)–(7.11) in ``extra.plant`` (z-polynomials, highest
    power first), from which a notebook predicts the free error S(z)·r, and the finger's noise in
    ``extra.noise`` (what notebook 09 simulates the experiment with)."""
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch7",
        "description": "SIMULATED Ch. 7 free-motion suite and free error runs: the published ARX finger "
        "under the Kc*h controller; contact error runs: the MuJoCo soft finger pressed into objects by the "
        "arm (kinesthetic.sim.virtual_lab.ch7_free_motion, ch7_pressing)",
        **ch7_loop_setup(
            {
                CONTROLLER_LABEL: to_entry(
                    controller(), "Eq. (7.13) with the Kc*h reading of Eq. (7.14), N = 1"
                )
            },
            CONTROLLER_LABEL,
        ),
        "thresholds": {"constant": T_CONSTANT, "triangle": T_PERIODIC},
        "references": {
            "constant": {"level": CONSTANT_LEVEL, "lead_in_s": LEAD_S},
            "triangle": {
                "low": TRI_LOW,
                "high": TRI_LOW + TRI_SPAN,
                "period_s": PERIOD_S,
                "lead_in_s": LEAD_S,
            },
        },
        "extra": {
            "paper_inputs": paper_inputs("ch7_free_motion"),
            "plant": {
                "num": list(CH7_B),
                "den": list(CH7_A),
                "h_s": CH7_DT_S,
                "description": "published ARX model, Eq. (7.10)-(7.11): "
                "G(z) = (26.85 z - 0.2633)/(z^2 - 0.4305 z + 0.04118), kOhm per kPa",
            },
            "contact_rate_kohm_s": dict(CONTACT_RATE),
            "noise": {
                "noise_std": NOISE_STD,
                "ripple_inflate_kpa": RIPPLE_INFLATE_KPA,
                "ripple_deflate_kpa": RIPPLE_DEFLATE_KPA,
                "description": "the simulated finger's equation noise (kOhm) and valve ripple (kPa), "
                "kinesthetic.sim.plants.arx.ArxFinger",
            },
        },
    }


def _readme() -> str:
    # verbatim README text: its long lines cannot be wrapped without changing the file
    return f"""# ch7_free_motion — SIMULATED Ch. 7 free-motion suite and false-alarm/contact runs

**These data are simulated**, not recorded: the dissertation's recordings are not published.
Generated by `python -m kinesthetic.sim.virtual_lab ch7_free_motion`
(`lib/kinesthetic/sim/virtual_lab/ch7_free_motion.py`), master seed {SEED} (each run's
`numpy.random.default_rng` seed is in its meta row); regenerating gives byte-identical files on one
machine (`tests/test_regeneration.py`: the ARX runs byte for byte, a few MuJoCo contact runs statistically).
Generation: a few minutes on one core, nearly all of it the {2 * N_CONTACT} MuJoCo contact runs.

## Model (§7.4–7.5)
- Finger: `kinesthetic.sim.plants.arx.ArxFinger`, A(z) = 1 − 0.4305 z⁻¹ + 0.04118 z⁻² (7.10),
  B(z) = 26.85 z⁻¹ − 0.2633 z⁻² (7.11), h = 0.15 s, DC gain 43.5 kΩ/kPa. Equation noise
  σ_e = {NOISE_STD:.3g} kΩ and valve ripple {RIPPLE_INFLATE_KPA:.3g} / {RIPPLE_DEFLATE_KPA:.3g} kPa
  (inflating or holding / after a drop): the `ch7_soft_finger` identification noise
  (2 kΩ, 0.1 / 0.03 kPa) scaled by {NOISE_SCALE} — **calibrated** so that the largest
  constant-reference free error of the suite comes out near the published 2.7 kΩ (with the
  identification dataset's noise it would be ≈ 11 kΩ).
- Controller: Dc(z) = Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15 s — Eq. (7.13)
  with the Kc·h (N = 1) reading of Eq. (7.14) (notebook 05: with Kc as printed the loop is
  unstable); commands clamped to 0–50 kPa with conditional-integration anti-windup; run by
  `kinesthetic.control.loop.run_loop`.
- Units of y: **kΩ** (ΔR_c, the unit the text prints its thresholds in: T = 22 kΩ, §7.5.3). The
  reference range is the one that makes the published model, the Kc·h controller and the
  published 20.4 kΩ agree: the loop is linear and the largest free error of the 6 s triangle is
  ≈ 10 % of its span, so the triangle runs {TRI_LOW:g} → {TRI_LOW + TRI_SPAN:g} kΩ (span {TRI_SPAN:g} kΩ,
  **calibrated** to give ≈ 20.4 kΩ), only ≈ {TRI_SPAN / 43.5:.1f} kPa of pressure at DC — much less than the
  identification PRBS's 8.5–46.5 kPa. The constant reference is {CONSTANT_LEVEL:g} kΩ (≈ 4.6 kPa).
- References: a {LEAD_S:g} s cosine lead-in from the rest signal (0) to the reference, then the
  constant or the 6 s triangle (starting at its low value). Take free errors for
  t > {LEAD_S + SETTLE_S:g} s (after the lead-in and 2 s of settling; "once the finger reached
  equilibrium", §7.5.2).
- Arm (Stretch RE1, §7.5.2): from t = {ARM_T0_S:g} s the arm telescopes in z (0.1 m out and back), the lift
  moves in y (0.1 m up and back), or the base drives in x (0.2 m forward), at {ARM_SPEED} m/s with a
  trapezoidal velocity profile ({ARM_ACCEL} m/s², chosen). ArxFinger has no arm, so the motion enters
  as a pressure-equivalent disturbance: the base acceleration component in the finger's bending
  plane, n = (0, cos 30°, sin 30°) for a finger pointing 30° below the horizontal along z and
  curling down, acts like a change of gravity at {GRAVITY_KPA_PER_G:g} kPa per g (half the Ch. 5
  static-map finger's 6 kPa up-vs-down shift over 2 g). At most 3·0.02/9.81 ≈ 0.006 kPa ≈ 0.27 kΩ:
  small, as the text finds. The x drive is out of the bending plane and has no effect to first
  order (assumption).

## runs.csv / runs_meta.csv (contract `kinesthetic.io.runs`; the 6-run suite)
Every sample of `run_loop`'s log: `run`, `t_s` [s], `ref`, `y`, `error` (= ref − y) [kΩ],
`p_cmd_kpa`, `p_meas_kpa` [kPa], `mode`, `touch` (no detector: False), `contact_truth` (False),
`x_m`, `y_m`, `z_m` [m] (base offset from its start). Meta: `run`, `task` (free_motion),
`reference_kind` (constant | triangle), `period_s`, `reference_level` (level or triangle peak, kΩ),
`reference_low` (level or triangle low, kΩ),
`arm_motion` (z | y | x), `threshold` (the published T: 4 and 22 kΩ), `controller`, `seed`.

## error_runs.csv / error_runs_meta.csv (contract `kinesthetic.io.error_runs`)
{N_FREE} free runs and {N_CONTACT} contact runs per reference kind, the same {DURATION_S:g} s runs as the
suite (arm axis cycling z, y, x), stored compactly (values rounded to 1e-3 kΩ):
`run` (integer id), `t_s` [s], `ref`, `error` [kΩ], `contact_truth` (0/1).
Meta: `run`, `role` (free | contact), `reference_kind`, `arm_motion`, `seed`, `contact_onset_s`,
`contact_rate_kohm_s` (empty).

**The contact runs are physics** (`kinesthetic.sim.virtual_lab.ch7_pressing`): the MuJoCo soft finger
(`kinesthetic.sim.plants.soft_finger.SoftFinger`, calibrated once in free space to the printed ARX model;
reading noise σ = 0.4 kΩ; MuJoCo, single-threaded) on the 30° mount, curling down, pointing along the arm,
under the same controller and references (the lead-in from its rest reading), moved by the arm from
t = {ARM_T0_S:g} s one way at {ARM_SPEED} m/s (trapezoidal, {ARM_ACCEL} m/s²) — Stretch z: the arm telescopes out toward
a box face; y: the lift lowers the finger onto a box top; x: the base drives it sideways into a wall —
until the object stops it, then {1e3 * ch7_pressing.PRESS_M:g} mm further (pressing). Each run is simulated twice: free,
recording how far the finger's surface reaches along the motion; then with the object's face at that reach's
running maximum up to an onset drawn as before (constant: uniform in {CONTACT_WINDOW_S[0]:g}–{CONTACT_WINDOW_S[1]:g} s; triangle: at a
uniform 10–90 % of the 2nd, 3rd or 4th rise after the lead-in), so the finger cannot touch it earlier.
`contact_truth` is the finger's touch sensors, from the first sample at which the run departs from its free
twin; `contact_onset_s` is that sample (at or after the drawn onset). The free error runs (and the suite)
stay on the ARX finger with the calibrated noise: 200 free runs of 30 s on the physics would take several
minutes more to generate, and the suite's noise level is calibrated to the printed 2.7 kΩ.
`extra.contact_rate_kohm_s` in setup.json is the ARX obstacle model's severities, used by notebook 09's
Monte Carlo (`kinesthetic.sim.batch_sim`), not by these runs.

## setup.json (contract `kinesthetic.io.setup`)
What notebook 06 needs to know besides the logs: `reproduces: "ch7"` (closing table against the
dissertation), `units` (y kOhm, p kPa), `h_s` {CH7_DT_S}, `actuator` 0–50 kPa, the controller
(`controllers`, keyed by the `controller` label of `runs_meta.csv`: num/den of Dc(z) in z, limits,
anti-windup `clamp`), `thresholds` per reference kind (constant {T_CONSTANT:g}, triangle {T_PERIODIC:g} kΩ, §7.5.2),
`references` (constant level; triangle low, high and period; the lead-in) and in `extra`:
`plant` — the published G(z) = (26.85 z − 0.2633)/(z² − 0.4305 z + 0.04118) (num/den in z, highest power
first, `h_s`), with which the notebook predicts the free error ê = S(z)·r, S = 1/(1 + Dc·G)
(Eq. 7.12) — the contact severities `contact_rate_kohm_s`, and `noise`: the simulated finger's
equation noise and valve ripple, with which notebook 09 simulates the same experiment at 10⁴ runs.
"""  # noqa: E501
