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


def generate(name: str, out_dir: str | Path | None = None) -> list[Path]:
    """Generate dataset ``name`` into ``out_dir`` (default ``data/raw/<name>``)."""
    if name not in DATASETS:
        raise KeyError(f"unknown virtual-lab dataset {name!r}; known: {sorted(DATASETS)}")
    module_name, _, function = DATASETS[name].partition(":")  # "module" or "module:function"
    module = importlib.import_module(f"kinesthetic.sim.virtual_lab.{module_name}")
    target = Path(out_dir) if out_dir is not None else RAW_DIR / name
    target.mkdir(parents=True, exist_ok=True)
    return getattr(module, function or "generate")(target)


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
