"""The virtual lab: deterministic simulated datasets written to ``data/raw/<name>/``.

Each generator module exposes ``generate(out_dir: Path) -> list[Path]`` and writes every file
of its dataset (CSV files, a ``setup.json`` describing the experiment the notebooks analyse, and
a README saying that the data are simulated, by which model and seed). Regenerating gives
byte-identical files (tests/test_regeneration.py). Run ``python -m kinesthetic.sim.virtual_lab``
(``make data``) to regenerate all, or name datasets to regenerate some.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from kinesthetic.paths import RAW_DIR

#: dataset name → generator module (under kinesthetic.sim.virtual_lab)
DATASETS: dict[str, str] = {
    "ch4_harvard_ssa": "characterization:generate_ch4",  # Ch. 4 SSA characterization
    "ch5_fingers": "characterization:generate_ch5",  # Ch. 5 two-finger characterization
    "ch7_soft_finger": "ch7_soft_finger",  # Ch. 7 PRBS + tap records
    "ch6_multilink": "ch6_multilink",  # Ch. 6 MuJoCo finger: PRBS, closed-loop runs
    "ch5_closed_loop": "ch5_closed_loop",  # Ch. 5 closed-loop tracking and touch runs
    "ch7_free_motion": "ch7_free_motion",  # Ch. 7 free-motion suite, free/contact error runs
    "ch6_free_errors": "ch6_free_errors",  # 100 more Ch. 6 free runs (MuJoCo) for false alarms
    "ch7_contact": "ch7_contact",  # Ch. 7 compliant touch and edges (ARX finger + box geometry)
    "ch7_maps": "ch7_maps",  # Ch. 7.6 workspace scans over the three box scenes (ARX finger)
    "ch7_orientations": "ch7_orientations",  # Fig. 7.6B–D/F–H: Ch. 7 tracking curling down, side, up
    "realistic_finger": "realistic_finger",  # delay, hysteresis, drift, jitter ("your finger" mode)
}


_CH7_LOOP = ("ch7.A", "ch7.B", "ch7.h_s", "ch7.Kc", "ch7.zc1", "ch7.zc2")
_CH5_BOX = ("ch5.box_side_m", "ch5.base_height_m", "ch5.tip_height_m", "ch5.tip_to_edge_m")
#: dataset name → the printed values (paper keys) its generator builds the data from. Each generator
#: writes its list into its ``setup.json`` as ``extra.paper_inputs``, where the ledger reads it
#: (kinesthetic.ledger.report.dataset_inputs): a check of one of these keys on that dataset can only
#: read it back, so kinesthetic.ledger.report.verify_rows refuses it as ``physics`` or ``calibrated``.
#: tests/test_ledger_rules.py checks that every ``paper.value("…")`` of a generator is listed here.
#: The two datasets without a setup.json (ch5_fingers, ch7_soft_finger) are covered by the inputs
#: tables of the notebooks that read them (01, 04).
PAPER_INPUTS: dict[str, tuple[str, ...]] = {
    "ch4_harvard_ssa": ("ch4.curv_free", "ch4.force_blocked", "ch4.curv_blocked", "ch4.p_max_kpa"),
    "ch5_fingers": ("ch5.curv_free", "ch5.curv_blocked_tube", "ch5.p_max_kpa", "ch5.p_step_kpa"),
    "ch7_soft_finger": ("ch7.A", "ch7.B", "ch7.h_s", "ch7.prbs_bias_kpa", "ch7.prbs_amplitude_kpa"),
    "ch6_multilink": tuple(
        f"ch6.{k}"
        for k in (
            "h_s",
            "prbs_bias",
            "prbs_amplitude",
            "zeta",
            "settling_s",
            "free_motion_runs",
            "threshold_constant",
            "threshold_ramp",
            "firm_yaw_deg",
            "firm_height_above_box_m",
            "firm_box_m",
            "firm_period_s",
            "firm_hold_s",
            "box_heights_m",
            "box_gaps_m",
            "drag_speed_mps",
            "drag_refs_mm",
            "drag_threshold_mm",
            "antiwindup_save_below",
            "debounce_samples",
            "tap_box_m",
            "tap_approach_mps",
            "tap_lateral_mps",
            "tap_periods_s",
            "tap_thresholds_mm",
            "raster_step_m",
            "map_box_footprint_m",
            "valve_wheel_m",
        )
    ),
    "ch5_closed_loop": (
        "ch5.h_s",
        "ch5.Kc",
        "ch5.zc",
        "ch5.curv_free",
        "ch5.curv_blocked_tube",
        "ch5.p_max_kpa",
        "ch5.sine_period_s",
        "ch5.threshold_kohm",
        *_CH5_BOX,
    ),
    "ch7_free_motion": (
        *_CH7_LOOP,
        "ch7.threshold_constant_kohm",
        "ch7.threshold_periodic_kohm",
        "ch7.reference_period_s",
        "ch7.arm_speed_mps",
        "ch7.free_motion_runs",
    ),
    "ch6_free_errors": ("ch6.h_s", "ch6.threshold_constant", "ch6.threshold_ramp"),
    "ch7_contact": (
        *_CH7_LOOP,
        "ch7.threshold_constant_kohm",
        "ch7.threshold_periodic_kohm",
        "ch7.box_heights_mm",
        "ch7.box_gaps_mm",
        "ch7.map_box_footprint_m",
        "ch7.arm_speed_mps",
        "ch7.edge_pressure_kpa",
        "ch7.edge_threshold_kohm",
        "ch7.debounce_samples",
        "ch6.antiwindup_save_below",
        *_CH5_BOX,
    ),
    "ch7_maps": (
        *_CH7_LOOP,
        "ch7.threshold_constant_kohm",
        "ch7.map_step_m",
        "ch7.arm_speed_mps",
        "ch7.edge_pressure_kpa",
        "ch7.edge_threshold_kohm",
        "ch7.debounce_samples",
        "ch7.box_heights_mm",
        "ch7.box_gaps_mm",
        "ch7.map_box_footprint_m",
        "ch6.antiwindup_save_below",
    ),
    "ch7_orientations": (*_CH7_LOOP, "ch7.reference_period_s"),
    "realistic_finger": (),  # not a reproduction: no printed value
}


def paper_inputs(name: str) -> list[str]:
    """The paper keys dataset ``name`` is simulated from (for its setup.json ``extra``)."""
    return list(PAPER_INPUTS[name])


def _module(name: str):
    if name not in DATASETS:
        raise KeyError(f"unknown virtual-lab dataset {name!r}; known: {sorted(DATASETS)}")
    module_name, _, function = DATASETS[name].partition(":")  # "module" or "module:function"
    return importlib.import_module(f"kinesthetic.sim.virtual_lab.{module_name}"), function


def unpublished(name: str) -> dict[str, float]:
    """The simulator parameters of dataset ``name`` the dissertation does not print, with their
    shipped values: what the sensitivity study varies (the generator's ``UNPUBLISHED``; none: {})."""
    module, _ = _module(name)
    return dict(getattr(module, "UNPUBLISHED", {}))


def generate(
    name: str, out_dir: str | Path | None = None, physics: dict[str, float] | None = None
) -> list[Path]:
    """Generate dataset ``name`` into ``out_dir`` (default ``data/raw/<name>``); ``physics``:
    other values of its :func:`unpublished` parameters (a sensitivity sample, never data/raw)."""
    module, function = _module(name)
    target = Path(out_dir) if out_dir is not None else RAW_DIR / name
    if physics:
        unknown = sorted(set(physics) - set(unpublished(name)))
        if unknown:
            raise ValueError(
                f"{name}: {unknown} are not its unpublished parameters {sorted(unpublished(name))}"
            )
        if target.resolve() == (RAW_DIR / name).resolve():
            raise ValueError(
                f"{target}: a sensitivity sample is never written over the shipped dataset"
            )
    target.mkdir(parents=True, exist_ok=True)
    make = getattr(module, function or "generate")
    return make(target, physics=physics) if physics else make(target)


def write_setup(out_dir: str | Path, data: dict) -> Path:
    """Write the dataset's ``setup.json`` (the contract of :mod:`kinesthetic.io.setup`) atomically."""
    from kinesthetic.io import results
    from kinesthetic.io.setup import SETUP_FILE

    return results.write_json(Path(out_dir) / SETUP_FILE, data)


def write_runs(
    out_dir: str | Path, logs: list, meta, readme: str, float_format: str = "%.10g"
) -> list[Path]:
    """Write a closed-loop dataset: ``runs.csv`` (the logs, concatenated), ``runs_meta.csv`` and
    ``README.md``, each atomically (the runs contract of :mod:`kinesthetic.io.runs`)."""
    import pandas as pd

    from kinesthetic.io import results

    out_dir = Path(out_dir)
    fmt = {"float_format": float_format, "lineterminator": "\n", "index": False}
    paths = [
        results.write_csv(pd.concat(logs, ignore_index=True), out_dir / "runs.csv", **fmt),
        results.write_csv(meta, out_dir / "runs_meta.csv", **fmt),
    ]
    readme_path = out_dir / "README.md"
    with results.atomic_path(readme_path) as tmp:
        tmp.write_text(readme, encoding="utf-8")
    return paths + [readme_path]
