"""Dataset ``ch6_free_errors``: more Ch. 6 free-motion runs for false-alarm estimation, simulated.

The 20 free-motion runs of ``ch6_multilink`` (§6.4.2: constant curvature, 4 s and 2 s triangles
while the arm moves up, two mounts × three curls, and the wrist roll) are repeated ``REPEATS``
times with new noise seeds on :class:`kinesthetic.sim.plants.MujocoFinger`, using the same run
definitions and controller (:func:`kinesthetic.sim.virtual_lab.ch6_multilink.run_specs`,
:func:`~kinesthetic.sim.virtual_lab.ch6_multilink.simulate_run`, the design of
``ch6_multilink/controller.json``). Only the reference, the error and the contact flag are kept,
in the compact contract of :mod:`kinesthetic.io.error_runs` (``role`` = free). ``setup.json``
(:func:`setup_data`) declares the controller, the §6.4.2 thresholds, the references, units, h
and in ``extra.plant`` the identified ARX(2, 2) of ``controller.json``.

Dissertation: §6.4.2.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pandas as pd

from kinesthetic.io import results
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.plants.mujoco_finger import MujocoFinger
from kinesthetic.sim.virtual_lab import ch6_multilink as lab6
from kinesthetic.sim.virtual_lab import paper_inputs, write_setup

SEED = 61
REPEATS = 5  # 5 × 20 = 100 free runs
#: the finger's parameters §6.2 does not print: those of ``ch6_multilink`` (the same finger)
UNPUBLISHED = lab6.UNPUBLISHED


def generate(out_dir: Path, physics: dict | None = None) -> list[Path]:
    """Write error_runs.csv, error_runs_meta.csv, setup.json and README.md into ``out_dir``.

    ``physics``: other values of :data:`UNPUBLISHED` (a sensitivity sample): the finger of those
    values, under the controller ``ch6_multilink``'s generator tunes on its own records (as the
    sample's ``ch6_multilink`` does), and a README that says so."""
    out_dir = Path(out_dir)
    design = controller(physics)
    runs = run_specs()
    logs = [error_run(rid, spec, design, physics) for rid, spec in runs]
    fmt = {"float_format": "%.6g", "lineterminator": "\n"}
    paths = [
        results.write_csv(pd.concat(logs, ignore_index=True), out_dir / "error_runs.csv", **fmt),
        results.write_csv(meta_table(runs), out_dir / "error_runs_meta.csv", **fmt),
        write_setup(out_dir, setup_data(design)),
    ]
    readme = out_dir / "README.md"
    with results.atomic_path(readme) as tmp:
        tmp.write_text(readme_text(physics), encoding="utf-8")
    return paths + [readme]


def controller(physics: dict | None = None) -> dict:
    """The design of the runs: ``ch6_multilink/controller.json``, or for a sensitivity sample the
    one ``ch6_multilink``'s generator tunes on the sample finger's own records."""
    if physics:
        return lab6.design_controller(lab6.identification_records(physics=physics))
    return json.loads((RAW_DIR / "ch6_multilink" / "controller.json").read_text())


def run_specs() -> list[tuple[int, lab6.RunSpec]]:
    """(run id, spec) of every run: the free-motion specs of ``ch6_multilink``, ``REPEATS`` times,
    each with its own seed ``SEED``·1000 + run id."""
    specs = [s for s in lab6.run_specs() if s.task == "free_motion"]
    runs = [spec for _ in range(REPEATS) for spec in specs]
    return [
        (rid, dataclasses.replace(spec, seed=SEED * 1000 + rid)) for rid, spec in enumerate(runs)
    ]


def error_run(
    rid: int, spec: lab6.RunSpec, design: dict, physics: dict | None = None
) -> pd.DataFrame:
    """Run ``rid`` simulated: ``run``, ``t_s``, ``ref``, ``error`` and ``contact_truth``."""
    finger = MujocoFinger(
        spec.scene, spec.mount, spec.curl, dt=lab6.DT_S, seed=spec.seed, **(physics or {})
    )
    log, _ = lab6.simulate_run(spec, design, finger)
    return pd.DataFrame(
        {
            "run": rid,
            "t_s": log["t_s"],
            "ref": log["ref"],
            "error": log["error"],
            "contact_truth": log["contact_truth"].astype(int),
        }
    )


def meta_table(runs: list[tuple[int, lab6.RunSpec]]) -> pd.DataFrame:
    """error_runs_meta.csv of ``runs`` (the contract of :mod:`kinesthetic.io.error_runs`)."""
    return pd.DataFrame(
        [
            {
                "run": rid,
                "role": "free",
                "reference_kind": spec.reference_kind,
                "seed": spec.seed,
                "suite_run": spec.run,
                "period_s": spec.period_s,
                "mount": spec.mount,
                "curl": spec.curl,
                "arm_motion": spec.arm_motion,
            }
            for rid, spec in runs
        ]
    )


def readme_text(physics: dict | None = None) -> str:
    """README.md; a sensitivity sample's says which values it uses."""
    return _README + (_SAMPLE_NOTE.format(physics) if physics else "")


def setup_data(design: dict) -> dict:
    """setup.json: the free-motion controller of ``design`` (the ``ch6_multilink/controller.json``
    dict, under the label ``ch6_multilink`` uses), the §6.4.2 thresholds per reference kind, the
    references, units, h, the command range, and the identified ARX(2, 2) G(z) = B/A in
    ``extra.plant`` (z-polynomials, highest power first; fitted on mean-removed records)."""
    ch6 = lab6.setup_data(design)
    label = ch6["default_controller"]
    return {
        "schema": 1,
        "simulated": True,
        "reproduces": "ch6",
        "description": "SIMULATED Ch. 6 free-motion suite repeated with new seeds on the MuJoCo multi-link finger "
        "(kinesthetic.sim.virtual_lab.ch6_free_errors)",
        "units": ch6["units"],
        "h_s": ch6["h_s"],
        "actuator": ch6["actuator"],
        "controllers": {label: ch6["controllers"][label]},
        "default_controller": label,
        "thresholds": {"constant": lab6.T_CONSTANT, "triangle": lab6.T_RAMP},
        "references": {
            "constant": {"level": lab6.FREE_LEVEL, "lead_in_s": lab6.LEAD_FREE_S},
            "triangle": {
                "low": lab6.TRI_LOW,
                "high": lab6.TRI_HIGH,
                "period_s": [4.0, 2.0],
                "lead_in_s": lab6.LEAD_FREE_S,
            },
        },
        "extra": {
            "paper_inputs": paper_inputs("ch6_free_errors"),
            "plant": {
                "num": list(design["arx_B"]),
                "den": list(design["arx_A"]),
                "h_s": design["dt_s"],
                "description": f"identified ARX(2,2) of ch6_multilink/controller.json ({design['experiment']}, "
                "mean-removed records), mm per unit p",
            },
        },
    }


_README = f"""# ch6_free_errors — SIMULATED extra Ch. 6 free-motion runs (false-alarm estimation)

**These data are simulated.** Written by `python -m kinesthetic.sim.virtual_lab ch6_free_errors`
(`lib/kinesthetic/sim/virtual_lab/ch6_free_errors.py`) with `kinesthetic.sim.plants.MujocoFinger`: the 20
free-motion runs of `ch6_multilink` (§6.4.2; see that README for the finger, the controller, the
references and the arm motions) repeated {REPEATS} times with new noise seeds
({SEED}000 + run id; the seed drives the finger's sensor noise, σ = 0.02 mm), same run definitions
and the controller of `ch6_multilink/controller.json`. MuJoCo runs are deterministic per seed on
one machine and version; tests compare statistics.

## error_runs.csv / error_runs_meta.csv (contract `kinesthetic.io.error_runs`)
`run` (integer id), `t_s` [s], `ref`, `error` (= ref − y) [mm], `contact_truth` (0/1; always 0:
free scene). Every sample from t = 0; every reference starts with a 4 s lead-in: take errors for
t > 6 s. Meta: `run`, `role` (free), `reference_kind` (constant | triangle), `seed`, `suite_run` (the
`ch6_multilink` run it repeats), `period_s`, `mount`, `curl`, `arm_motion`.

## setup.json (contract `kinesthetic.io.setup`)
`reproduces: "ch6"`, `units` (y mm, p the dimensionless command), `h_s` 0.05, `actuator` [0, 2],
the free-motion controller of `ch6_multilink` (`controllers`, the same label as its `runs_meta.csv`),
`thresholds` per reference kind (constant 1 mm, triangle 3 mm, §6.4.2), `references` (levels,
triangle range and periods, lead-in) and `extra.plant`: the identified ARX(2, 2) G(z) of
`ch6_multilink/controller.json` (num/den in z, highest power first, `h_s`).
"""

_SAMPLE_NOTE = """
## Sensitivity sample

Not the shipped dataset: the finger's unpublished parameters are {} (the sensitivity study,
`python -m kinesthetic sensitivity ch6`), under the controller tuned on this finger's own records.
"""
