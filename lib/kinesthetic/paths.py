"""Repository paths: every notebook resolves its folders here, never with ``..``.

papermill runs the kernel in the caller's working directory, nbval and JupyterLab in the
notebook's folder; resolving relative paths from the repository root makes both work.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RAW_DIR = ROOT / "data" / "raw"
PROCESSED_DIR = ROOT / "data" / "processed"
FIGURES_DIR = ROOT / "figures"


def resolve(path: str | os.PathLike) -> Path:
    """Return ``path`` as an absolute path; relative paths are taken from the repository root."""
    p = Path(path).expanduser()
    return p if p.is_absolute() else ROOT / p


def input_dir(path: str | os.PathLike, parameter: str = "raw_dir") -> Path:
    """Resolve an input folder and check that it exists.

    Raises:
        FileNotFoundError: naming the notebook parameter and the resolved folder.
    """
    p = resolve(path)
    if not p.is_dir():
        raise FileNotFoundError(f"parameter {parameter}={str(path)!r}: folder {p} does not exist")
    return p


def output_dir(path: str | os.PathLike) -> Path:
    """Resolve an output folder and create it (with parents) if missing."""
    p = resolve(path)
    p.mkdir(parents=True, exist_ok=True)
    return p


def smoke() -> bool:
    """True when ``KINESTHETIC_SMOKE=1`` (set by ``make test``): notebooks run shortened simulations."""
    return os.environ.get("KINESTHETIC_SMOKE", "0") == "1"
