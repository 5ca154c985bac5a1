"""Running one notebook in a test: papermill into ``<tmp>/out.ipynb``, its results read back."""

from __future__ import annotations

import json
from pathlib import Path

import papermill as pm


def execute(notebook: Path, tmp: Path, **parameters) -> dict:
    """Execute ``notebook`` with ``parameters`` (working folder ``tmp``) and return the results
    JSON it wrote to ``<tmp>/processed/<notebook stem>.json``; a failing cell raises
    ``papermill.PapermillExecutionError``."""
    pm.execute_notebook(
        str(notebook),
        str(tmp / "out.ipynb"),
        parameters=parameters,
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
    )
    return json.loads((tmp / "processed" / f"{notebook.stem}.json").read_text())
