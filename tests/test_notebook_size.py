"""Notebooks show the science (issue 23): size targets of every notebook.

Per notebook: ≤ 600 code lines (non-blank lines of code cells), median code cell ≤ 15 lines,
no code cell over 60, no branch on the mode (``if reproduce``: sections are selected by
:class:`kinesthetic.run.sections.Sections`), and an opening markdown of ≤ 200 words that
links its ledger section.
"""

from __future__ import annotations

import re
import statistics

import nbformat
import pytest

from kinesthetic.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def measure(path) -> dict:
    nb = nbformat.read(path, as_version=4)
    code = [
        [ln for ln in c.source.splitlines() if ln.strip()]
        for c in nb.cells
        if c.cell_type == "code"
    ]
    first_md = next(c.source for c in nb.cells if c.cell_type == "markdown")
    return {
        "code_lines": sum(map(len, code)),
        "median_cell": statistics.median(map(len, code)),
        "longest_cell": max(map(len, code)),
        "mode_branches": sum(
            bool(re.search(r"\bif\s+(not\s+)?reproduc", ln)) for c in code for ln in c
        ),
        "opening_words": len(re.findall(r"\w+", first_md)),
        "opening_links_ledger": "LEDGER.md" in first_md,
    }


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem[:2])
def test_every_notebook_meets_the_targets(path):
    m = measure(path)
    assert m["code_lines"] <= 600, m
    assert m["median_cell"] <= 15, m
    assert m["longest_cell"] <= 60, m
    assert m["mode_branches"] == 0, m
    assert m["opening_words"] <= 200 and m["opening_links_ledger"], m


def test_measure_counts_what_it_says(tmp_path):
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# T\n\n**Question.** Why? See [LEDGER.md](../LEDGER.md)."),
        nbformat.v4.new_code_cell("a = 1\n\nif reproduce:\n    b = 2"),
        nbformat.v4.new_code_cell("c = 3"),
    ]
    p = tmp_path / "99_t.ipynb"
    nbformat.write(nb, p)
    m = measure(p)
    assert (m["code_lines"], m["median_cell"], m["longest_cell"], m["mode_branches"]) == (
        4,
        2,
        3,
        1,
    )
    assert (
        m["opening_links_ledger"] and m["opening_words"] == 8
    )  # T Question Why See LEDGER md LEDGER md
