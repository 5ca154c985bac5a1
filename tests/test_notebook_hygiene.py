"""Committed notebooks: kernel python3, one parameters cell, outputs of one sequential run,
at most 1 MB each, closing tables built with report.check/claim (never report.compare)."""

from __future__ import annotations

import nbformat
import pytest

from kinesthetic.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
MAX_BYTES = 1_000_000  # a notebook's outputs stay light enough to review and to clone


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_notebook_hygiene(nb_path):
    nb = nbformat.read(nb_path, as_version=4)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    assert "papermill" not in nb.metadata, "commit sources, not papermill outputs"
    params = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1, "exactly one cell tagged 'parameters'"
    for line in params[0].source.splitlines():
        if "=" in line and not line.lstrip().startswith(("#", "import", "from")):
            assert ":" in line.split("=")[0] and "#" in line, (
                f"parameter line not typed/commented: {line!r}"
            )
    code = [c for c in nb.cells if c.cell_type == "code"]
    counts = [c.execution_count for c in code]
    assert counts == list(range(1, len(code) + 1)), "outputs must come from one top-to-bottom run"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, "a committed notebook has an error output"
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# ")


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_notebook_stays_below_1_mb(nb_path):
    assert nb_path.stat().st_size < MAX_BYTES, f"{nb_path.name} is {nb_path.stat().st_size:,} bytes"


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=lambda p: p.name)
def test_closing_tables_use_check_and_claim(nb_path):
    code = "\n".join(
        c.source for c in nbformat.read(nb_path, as_version=4).cells if c.cell_type == "code"
    )
    assert "report.compare(" not in code, "closing-table rows are report.check / report.claim rows"
    assert 'rcParams["figure.dpi"]' not in code, "the inline dpi is set once, in kinesthetic.style"


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks found under notebooks/"
