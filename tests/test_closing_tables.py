"""The closing tables compare computations with the dissertation, never a value with itself.

Reads every ``report.compare(quantity, dissertation, reproduced, ...)``,
``report.check(quantity, key, reproduced, ...)`` and ``report.claim(quantity, key, holds, ...)``
call in the notebooks' code (``ast``) and fails on a reproduced value that is a literal (a typed
number, a bool, or None), the same expression as the published one, or built from the same
``paper.value(...)`` key.
"""

from __future__ import annotations

import ast

import nbformat
import pytest

from kinesthetic.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
ROW_FUNCTIONS = ("compare", "check", "claim")


def _name(call: ast.Call) -> str:
    return getattr(call.func, "attr", getattr(call.func, "id", ""))


def row_calls_in(source: str) -> list[ast.Call]:
    """The closing-table row calls in a piece of code."""
    return [
        n
        for n in ast.walk(ast.parse(source))
        if isinstance(n, ast.Call) and _name(n) in ROW_FUNCTIONS and len(n.args) >= 3
    ]


def row_calls(path) -> list[ast.Call]:
    calls = []
    for cell in nbformat.read(path, as_version=4).cells:
        if cell.cell_type != "code" or not any(f"{f}(" in cell.source for f in ROW_FUNCTIONS):
            continue
        source = "\n".join(
            line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!"))
        )
        calls += row_calls_in(source)
    return calls


def paper_keys(node: ast.AST) -> set[str]:
    return {
        ast.unparse(n.args[0])
        for n in ast.walk(node)
        if isinstance(n, ast.Call) and n.args and ast.unparse(n.func).endswith("paper.value")
    }


def problems(call: ast.Call) -> list[str]:
    published, reproduced = call.args[1], call.args[2]
    what = ast.unparse(call.args[0])
    out = []
    value = reproduced.operand if isinstance(reproduced, ast.UnaryOp) else reproduced
    if isinstance(value, ast.Constant):
        out.append(f"{what}: the reproduced value is the literal {ast.unparse(reproduced)}")
    if ast.dump(published) == ast.dump(reproduced):
        out.append(f"{what}: the reproduced value is the published expression itself")
    keys = {ast.unparse(published)} if _name(call) in ("check", "claim") else paper_keys(published)
    if keys & paper_keys(reproduced):
        out.append(
            f"{what}: both sides come from paper.value({sorted(keys & paper_keys(reproduced))[0]})"
        )
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_row_compares_a_value_with_itself_or_a_literal(path):
    assert [p for call in row_calls(path) for p in problems(call)] == []


#: library modules that build a notebook's closing-table rows (issue 23: the plumbing left the
#: notebook, the scan follows it)
ROW_MODULES = sorted(
    p
    for p in (ROOT / "lib" / "kinesthetic").rglob("*.py")
    if any(f"report.{f}(" in p.read_text(encoding="utf-8") for f in ROW_FUNCTIONS)
)


@pytest.mark.parametrize("path", ROW_MODULES, ids=lambda p: p.stem)
def test_no_library_row_compares_a_value_with_itself_or_a_literal(path):
    calls = row_calls_in(path.read_text(encoding="utf-8"))
    assert calls, f"{path.name}: no row call found"
    assert [p for call in calls for p in problems(call)] == []


@pytest.mark.parametrize(
    "source, expected",
    [
        ('report.compare("T", paper.value("ch5.T"), 33.0, 1)', "literal 33.0"),
        ('report.compare("d", 0.0174, None, 0, kind="printing_error", note="n")', "literal None"),
        ('report.compare("T", P["T"], P["T"], 1)', "published expression itself"),
        (
            'report.compare("T", paper.value("ch7.T"), min(paper.value("ch7.T"), x), 1)',
            "both sides come from paper.value",
        ),
        ('report.check("T", "ch5.T", 33.0, evidence="physics")', "literal 33.0"),
        ('report.check("T", "ch5.T", -1, evidence="physics")', "literal -1"),
        (
            'report.check("T", "ch5.T", max(t, paper.value("ch5.T")), evidence="physics")',
            "both sides come from paper.value",
        ),
        (
            'report.claim("settles", "ch5.settles", True, evidence="physics", note="n")',
            "literal True",
        ),
    ],
)
def test_the_scan_catches_each_kind_of_self_comparison(source, expected):
    calls = row_calls_in(source)
    assert len(calls) == 1
    assert any(expected in p for p in problems(calls[0]))


def test_the_scan_passes_a_computed_row():
    calls = row_calls_in('report.check("T", "ch5.T", float(errors.max()), evidence="physics")')
    assert problems(calls[0]) == []
