"""Notebooks never import the virtual lab: everything they know about an experiment comes from the dataset."""

from __future__ import annotations

import ast

import nbformat
import pytest

from kinesthetic.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _imports(source: str) -> list[str]:
    """Modules imported by a code cell (IPython magics and shell lines left out)."""
    code = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines())
    found = []
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            found += [node.module] + [f"{node.module}.{a.name}" for a in node.names]
    return found


def test_the_import_finder_sees_every_form():
    cell = "%matplotlib inline\nimport kinesthetic.virtual_lab as lab\nfrom kinesthetic import virtual_lab\n" \
           "from kinesthetic.virtual_lab.ch7_maps import get_scene\nif True:\n    import os\n"
    assert _imports(cell) == ["kinesthetic.virtual_lab", "kinesthetic", "kinesthetic.virtual_lab",
                              "kinesthetic.virtual_lab.ch7_maps", "kinesthetic.virtual_lab.ch7_maps.get_scene", "os"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem[:2])
def test_notebook_does_not_import_the_virtual_lab(path):
    nb = nbformat.read(path, as_version=4)
    bad = [m for c in nb.cells if c.cell_type == "code" for m in _imports(c.source)
           if m == "kinesthetic.virtual_lab" or m.startswith("kinesthetic.virtual_lab.")]
    assert not bad, f"{path.name} imports {sorted(set(bad))}"
