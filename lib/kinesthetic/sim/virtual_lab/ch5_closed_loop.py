"""Virtual lab, Ch. 5 closed loop: the static-map finger driven by the on-board controller and detector.

Writes ``runs.csv`` (one row per sample, column ``run``) and ``runs_meta.csv`` (one row per run)
in the format of :mod:`kinesthetic.io.runs`, the dataset's ``setup.json``
(:mod:`kinesthetic.io.setup`) and a README. Everything is SIMULATED with
:class:`kinesthetic.sim.plants.static_map.StaticMapFinger` (Eq. 5.2 free, Eq. 5.4 blocked, regulator
and bending lags of Fig. S1–S2), the published controller Dc(z) of Eq. (5.7)
(:mod:`kinesthetic.sim.published_ch5`: sign corrected to (z − zc), Kc read as PSI per kΩ), written
as the difference equation p(k) = 2p(k−1) − p(k−2) + Kc·(e(k) − zc·e(k−1)) with the 50 kPa
limit and anti-windup, and the threshold block with T = 33 kΩ.

Runs (task): tracking — 5 s triangles curling down, side, up (Fig. 5.6A–C); saturation — a
triangle beyond the working range, with and without anti-windup (Fig. 5.6D); free — 4 s
sinusoids and 4 s triangles over the same span, five seeds each, detector on (Fig. 5.7B);
touch_light / touch_firm — the 0.03 m box of §5.3.2, light (Eq. 5.10) and firm (Eq. 5.11) holds
(Fig. 5.7C–F).

Dissertation: §5.3, Fig. 5.6–5.7, Eq. (5.7), (5.9)–(5.11); Supplementary Fig. S1–S2.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import pandas as pd

from kinesthetic.control.controllers import to_entry
from kinesthetic.control.loop import run_loop
from kinesthetic.io.results import atomic_path
from kinesthetic.ledger import paper
from kinesthetic.sim.plants.static_map import StaticMapFinger
from kinesthetic.sim.published_ch5 import (
    FREE,
    GEOMETRY,
    H_S,
    KC,
    P_MAX_KPA,
    PSI_KPA,
    THRESHOLD_KOHM,
    ZC,
    box_contact,
    controller,
)
from kinesthetic.sim.virtual_lab import paper_inputs, write_setup
from kinesthetic.touch.detection import ThresholdDetector
from kinesthetic.touch.references import Sinusoid, TouchSwitched, Triangle

#: reference spans in kΩ, as free-relation values at pressures (kPa) inside 0–50 kPa
TRACK_SPAN = (FREE(2.0), FREE(46.0))  # Fig. 5.6A–C triangle (the top needs 46 kPa curling down)
SATURATION_SPAN = (FREE(2.0), 190.0)  # Fig. 5.6D: beyond ΔR_free(50 kPa) = 145 kΩ
TOUCH_SPAN = (FREE(2.0), FREE(43.0))  # Fig. 5.7 sinusoid (and the free triangles compared with it)
TRACK_PERIOD_S = 5.0
SINE_PERIOD_S = paper.value("ch5.sine_period_s")
LIGHT_LAMBDA = (
    0.25  #: λ of Eq. (5.10) in 1/s (a = e^(−λh) = 0.951; faster λ lets the finger lose the box)
)
#: the finger's parameters §5.3 does not print (read off Fig. S1–S2 or chosen; the sensitivity
#: study varies them; shipped values: StaticMapFinger's defaults)
UNPUBLISHED = {
    k: float(inspect.signature(StaticMapFinger).parameters[k].default)
    for k in (
        "regulator_settle_s",
        "ripple_inflate_kpa",
        "ripple_deflate_kpa",
        "sensor_rise_settle_s",
        "sensor_fall_settle_s",
        "sensor_noise_kohm",
    )
}
SEEDS_FREE = (0, 1, 2, 3, 4)
ORIENTATIONS = ("down", "side", "up")
FLOAT_FORMAT = "%.10g"  # enough digits to replay the controller on the logged errors
#: the runs' ``controller`` label → anti-windup on
CONTROLLER_LABELS = {"psi_antiwindup": True, "psi_no_antiwindup": False}


def plant(
    orientation: str = "down",
    seed: int = 0,
    contact_level_kohm: float | None = None,
    physics: dict | None = None,
) -> StaticMapFinger:
    """The simulated Ch. 5 finger (defaults of StaticMapFinger: Fig. S1–S2 lags, 50 kPa limit;
    ``physics``: other values of its keyword parameters, for the sensitivity study)."""
    return StaticMapFinger(
        dt=H_S,
        p_max_kpa=P_MAX_KPA,
        orientation=orientation,
        seed=seed,
        contact_level_kohm=contact_level_kohm,
        **(physics or {}),
    )


def _runs(physics: dict | None = None) -> list[tuple[dict, pd.DataFrame]]:
    out = []

    def add(meta: dict, log: pd.DataFrame) -> None:
        out.append((meta, log))

    for i, o in enumerate(ORIENTATIONS):
        log = run_loop(
            plant(o, seed=10 + i, physics=physics),
            controller(),
            Triangle(*TRACK_SPAN, TRACK_PERIOD_S),
            duration_s=20.0,
        )
        add(
            dict(
                run=f"tracking_{o}",
                task="tracking",
                reference_kind="triangle",
                period_s=TRACK_PERIOD_S,
                orientation=o,
                controller="psi_antiwindup",
                threshold="",
                seed=10 + i,
                low_kohm=TRACK_SPAN[0],
                high_kohm=TRACK_SPAN[1],
                contact_level_kohm="",
                lambda_per_s="",
            ),
            log,
        )
    for aw in (True, False):
        log = run_loop(
            plant("down", seed=20, physics=physics),
            controller(antiwindup=aw),
            Triangle(*SATURATION_SPAN, TRACK_PERIOD_S),
            duration_s=20.0,
        )
        add(
            dict(
                run="saturation" + ("" if aw else "_no_antiwindup"),
                task="saturation",
                reference_kind="triangle",
                period_s=TRACK_PERIOD_S,
                orientation="down",
                controller="psi_antiwindup" if aw else "psi_no_antiwindup",
                threshold="",
                seed=20,
                low_kohm=SATURATION_SPAN[0],
                high_kohm=SATURATION_SPAN[1],
                contact_level_kohm="",
                lambda_per_s="",
            ),
            log,
        )
    for kind, ref_cls in (("sinusoid", Sinusoid), ("triangle", Triangle)):
        for seed in SEEDS_FREE:
            log = run_loop(
                plant("down", seed=seed, physics=physics),
                controller(),
                ref_cls(*TOUCH_SPAN, SINE_PERIOD_S),
                duration_s=12.0,
                detector=ThresholdDetector(THRESHOLD_KOHM),
            )
            add(
                dict(
                    run=f"free_{kind}_{seed}",
                    task="free",
                    reference_kind=kind,
                    period_s=SINE_PERIOD_S,
                    orientation="down",
                    controller="psi_antiwindup",
                    threshold=THRESHOLD_KOHM,
                    seed=seed,
                    low_kohm=TOUCH_SPAN[0],
                    high_kohm=TOUCH_SPAN[1],
                    contact_level_kohm="",
                    lambda_per_s="",
                ),
                log,
            )
    level = box_contact()["level_kohm"]
    for rule in ("light", "firm"):
        ref = TouchSwitched(Sinusoid(*TOUCH_SPAN, SINE_PERIOD_S), rule, dt=H_S, lam=LIGHT_LAMBDA)
        log = run_loop(
            plant("down", seed=30, contact_level_kohm=level, physics=physics),
            controller(),
            ref,
            duration_s=10.0,
            detector=ThresholdDetector(THRESHOLD_KOHM),
        )
        add(
            dict(
                run=f"touch_{rule}",
                task=f"touch_{rule}",
                reference_kind="sinusoid",
                period_s=SINE_PERIOD_S,
                orientation="down",
                controller="psi_antiwindup",
                threshold=THRESHOLD_KOHM,
                seed=30,
                low_kohm=TOUCH_SPAN[0],
                high_kohm=TOUCH_SPAN[1],
                contact_level_kohm=level,
                lambda_per_s=LIGHT_LAMBDA if rule == "light" else "",
            ),
            log,
        )
    return out


README = """# ch5_closed_loop — SIMULATED closed-loop runs of the Ch. 5 finger (virtual lab)

These data are **simulated**, not recorded: `kinesthetic.sim.virtual_lab.ch5_closed_loop` drives
`kinesthetic.sim.plants.static_map.StaticMapFinger` with the on-board controller and detector, as the
Arduino Nano of Fig. 5.1C did. Regenerate (byte-identical) with
`python -m kinesthetic.sim.virtual_lab ch5_closed_loop`.

## Model and parameters
- finger: free relation Eq. (5.2), blocked relation Eq. (5.4) (tube); sample time h = {h} s;
  pressure limit {pmax} kPa; regulator 2 % settling 0.15 s with valve ripple (std 0.3 kPa rising /
  0.1 kPa falling); bending lag settling 1.5 s rising / 0.6 s falling (Fig. S1–S2); sensor noise
  0.3 kΩ; gravity as a pressure offset of 0 / 2.5 / 6 kPa curling down / side / up;
- controller: Dc(z) = Kc (z − zc)/(z − 1)², Kc = {kc} read as PSI/kΩ (= {kck:.4f} kPa/kΩ),
  zc = {zc}, run as p(k) = 2p(k−1) − p(k−2) + Kc(e(k) − zc e(k−1)), output clamped to 0–{pmax} kPa,
  anti-windup by conditional integration (clamped command in the history) unless the run's
  `controller` says `no_antiwindup`;
- detector: |ref − y| > T sets `touch` (latched), T = {T} kΩ, in the `free` and `touch_*` runs;
- box (§5.3.2): 0.03 m cube, base 0.057 m and tip 0.0358 m above the surface, tip 0.0174 m from
  the front edge; finger length 0.08 m and 135° of bending at 50 kPa (assumptions, not in the
  text) → contact starts at a free-relation level of {level:.2f} kΩ; once impeded the signal rises
  at κ = {kappa:.3f} of the free rate (slope ratio of Eq. 5.4 to Eq. 5.2 there);
- light touch λ = {lam} 1/s (Eq. 5.10), firm touch Eq. (5.11); seeds in `runs_meta.csv`.

## Files and columns
`runs.csv` — one row per sample: `run`; `t_s` (s); `ref`, `y`, `error` (= ref − y) in kΩ
(ΔR relative to R_cf(0)); `p_cmd_kpa`, `p_meas_kpa` (kPa); `mode` (track / light / firm);
`touch` (detector output, 0/1); `contact_truth` (simulated impedance, 0/1).

`runs_meta.csv` — one row per run: `run`, `task` (tracking, saturation, free, touch_light,
touch_firm), `reference_kind`, `period_s`, `orientation`, `controller`, `threshold` (kΩ, empty
when no detector), `seed`, `low_kohm`, `high_kohm` (reference span), `contact_level_kohm`,
`lambda_per_s`.

## setup.json
What the notebooks need to know about these experiments, read by `kinesthetic.io.load_setup`:
`reproduces: "ch5"` (notebook 03 compares with the dissertation), units kΩ / kPa, h = {h} s,
the actuator range 0–{pmax} kPa, the two on-board controllers keyed by the `controller` label of
`runs_meta.csv` (`psi_antiwindup`, `psi_no_antiwindup`: numerator [Kc, −Kc·zc, 0] in kPa/kΩ,
denominator (z − 1)², limits, anti-windup `clamp` / `none`), the detector threshold per
reference kind (sinusoid and triangle: {T} kΩ), the references (spans and periods of the
tracking, saturation and free/touch runs, the hold rules) and, under `extra`, the Ch. 5 reading
of Kc (PSI/kΩ, 1 PSI = {psi} kPa) and the §5.3.2 box and finger geometry (with the contact level
above).
"""


def setup_data() -> dict:
    """setup.json: the on-board controllers (keyed by the runs' ``controller`` label), the detector
    threshold per reference kind, the references, and the Ch. 5 unit reading and box geometry."""
    contact = box_contact()
    g = GEOMETRY
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch5",
        "description": (
            "SIMULATED Ch. 5 closed-loop runs: static-map finger"
            " (kinesthetic.sim.virtual_lab.ch5_closed_loop)"
        ),
        "units": {"y": "kOhm", "p": "kPa"},
        "h_s": H_S,
        "actuator": {"p_min": 0.0, "p_max": P_MAX_KPA},
        "controllers": {
            label: to_entry(
                controller(antiwindup=aw),
                "Eq. (5.7) as (z - zc), Kc read in PSI/kOhm"
                + ("" if aw else ", without anti-windup"),
            )
            for label, aw in CONTROLLER_LABELS.items()
        },
        "default_controller": "psi_antiwindup",
        "thresholds": {"sinusoid": THRESHOLD_KOHM, "triangle": THRESHOLD_KOHM},
        "references": {
            "tracking": {
                "kind": "triangle",
                "low": TRACK_SPAN[0],
                "high": TRACK_SPAN[1],
                "period_s": TRACK_PERIOD_S,
                "orientations": list(ORIENTATIONS),
            },
            "saturation": {
                "kind": "triangle",
                "low": SATURATION_SPAN[0],
                "high": SATURATION_SPAN[1],
                "period_s": TRACK_PERIOD_S,
            },
            "free_and_touch": {
                "kinds": ["sinusoid", "triangle"],
                "low": TOUCH_SPAN[0],
                "high": TOUCH_SPAN[1],
                "period_s": SINE_PERIOD_S,
            },
            "holds": {
                "touch_light": {
                    "rule": "light",
                    "equation": "Eq. (5.10)",
                    "lambda_per_s": LIGHT_LAMBDA,
                },
                "touch_firm": {"rule": "firm", "equation": "Eq. (5.11)"},
            },
        },
        "extra": {
            "paper_inputs": paper_inputs("ch5_closed_loop"),
            "kc_unit": "PSI/kOhm",
            "psi_kpa": PSI_KPA,
            "finger_geometry": {
                "length_m": g.length_m,
                "theta_full_rad": g.theta_full,
                "base_height_m": g.base_height_m,
                "tip_height_m": g.tip_height_m,
            },
            "box": {
                "side_m": paper.value("ch5.box_side_m"),
                "tip_to_edge_m": paper.value("ch5.tip_to_edge_m"),
                "contact_level_kohm": contact["level_kohm"],
            },
        },
    }


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Simulate every run and write runs.csv, runs_meta.csv, setup.json and README.md into ``out_dir``
    (``physics``: StaticMapFinger keyword values other than the defaults: the sensitivity study)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    metas, logs = [], []
    for meta, log in _runs(physics):
        metas.append(meta)
        log = log.copy()
        log.insert(0, "run", meta["run"])
        log["touch"] = log["touch"].astype(int)
        log["contact_truth"] = log["contact_truth"].astype(int)
        logs.append(log)
    samples = pd.concat(logs, ignore_index=True)
    meta_df = pd.DataFrame(metas)
    paths = [out_dir / "runs.csv", out_dir / "runs_meta.csv", out_dir / "README.md"]
    for df, path in ((samples, paths[0]), (meta_df, paths[1])):
        with atomic_path(path) as tmp:
            df.to_csv(tmp, index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    contact = box_contact()
    kappa = plant(contact_level_kohm=contact["level_kohm"]).kappa
    text = README.format(
        h=H_S,
        pmax=P_MAX_KPA,
        kc=KC,
        kck=KC * PSI_KPA,
        zc=ZC,
        T=THRESHOLD_KOHM,
        level=contact["level_kohm"],
        kappa=kappa,
        lam=LIGHT_LAMBDA,
        psi=PSI_KPA,
    )
    if physics:  # a sensitivity sample, not the shipped dataset
        text += f"\n**Sensitivity sample**: {physics} differ from the defaults stated above.\n"
    with atomic_path(paths[2]) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return paths + [write_setup(out_dir, setup_data())]


__all__ = [
    "generate",
    "setup_data",
    "controller",
    "plant",
    "box_contact",
    "PSI_KPA",
    "TRACK_SPAN",
    "SATURATION_SPAN",
    "TOUCH_SPAN",
    "SINE_PERIOD_S",
    "TRACK_PERIOD_S",
    "LIGHT_LAMBDA",
    "GEOMETRY",
    "H_S",
    "KC",
    "ZC",
    "THRESHOLD_KOHM",
    "P_MAX_KPA",
    "FREE",
    "SEEDS_FREE",
    "ORIENTATIONS",
    "CONTROLLER_LABELS",
]
