"""Every notebook's parameters cell: the params import first, then typed lines papermill can list.

papermill --help-notebook (papermill.inspect_notebook) silently drops a parameter line it cannot
parse, e.g. one with a second "=" in its value or comment; papermill then calls ``-p name`` an
unknown parameter. So every parameter line must have exactly one "=", and every parameter
declared with a type annotation must be listed with that type and its comment as help.
"""

from __future__ import annotations

import ast

import nbformat
import papermill as pm
import pytest

from kinesthetic.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
PARAMS_LINE = (
    "from kinesthetic.run import params  # parameter checks (names, types, ranges, output folders)"
)


def _cells(path):
    nb = nbformat.read(path, as_version=4)
    i = next(i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", []))
    return nb.cells[i].source, nb.cells[i + 1].source


def _typed_lines(source: str) -> dict[str, tuple[str, str]]:
    """{name: (annotation, source line)} of the annotated assignments of the parameters cell."""
    lines = source.splitlines()
    return {
        node.target.id: (ast.unparse(node.annotation), lines[node.lineno - 1])
        for node in ast.parse(source).body
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
    }


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem[:2])
def test_parameters_cell_starts_with_the_params_import_and_the_next_cell_checks(path):
    params_cell, next_cell = _cells(path)
    assert params_cell.splitlines()[0] == PARAMS_LINE, (
        f"{path.name}: first line of the parameters cell"
    )
    # whitespace removed: ruff format may break the call after "params.check("
    assert "".join(next_cell.split()).startswith("params.check(globals()"), (
        f"{path.name}: the cell after the parameters cell"
    )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem[:2])
def test_every_parameter_line_has_one_equals_sign_and_is_listed_by_papermill(path):
    params_cell, _ = _cells(path)
    typed = _typed_lines(params_cell)
    assert typed, f"{path.name}: no typed parameter"
    listed = pm.inspect_notebook(str(path))
    problems = []
    for name, (annotation, line) in typed.items():
        if line.count("=") != 1:
            problems.append(f"{name}: {line.count('=')} '=' in {line!r}")
        if name not in listed:
            problems.append(f"{name}: not listed by papermill --help-notebook")
        elif listed[name]["inferred_type_name"] != annotation or not listed[name]["help"].strip():
            problems.append(
                f"{name}: listed as {listed[name]['inferred_type_name']!r} with help "
                f"{listed[name]['help']!r} (declared {annotation})"
            )
    assert not problems, f"{path.name}:\n" + "\n".join(problems)
