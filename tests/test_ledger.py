"""The repository's ledger: collected from notebooks' outputs; LEDGER.md is current."""

from __future__ import annotations

import nbformat
import pandas as pd
import pytest

from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import paper, report
from kinesthetic.paths import ROOT


def _notebook_with(tmp_path, payloads) -> str:
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell(
            "x",
            outputs=[
                nbformat.v4.new_output(
                    "display_data", data={"text/plain": "t", report.LEDGER_MIME: p}
                )
            ],
        )
        for p in payloads
    ]
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    return path


def test_collect_and_markdown_count_statuses_and_give_reasons(tmp_path, monkeypatch):
    monkeypatch.setattr(paper, "PAPER", dict(paper.PAPER))
    monkeypatch.setattr(paper, "TOLERANCES", dict(paper.TOLERANCES))
    paper._add(
        published={"ch6.test_gain": paper.Published(28.0, "Fig. X")},
        tolerances={"ch6.test_gain": paper.Tolerance(0.5, "printed to integers")},
    )
    rows = [
        report.check("gain", "ch6.test_gain", 28.2, evidence="recovered"),
        report.check(
            "G′ gain",
            "ch6.test_gain",
            61.0,
            evidence="computed",
            printing_error=True,
            note="rounded denominator sums to 0.0002",
        ),
        report.check(
            "free-run gain", "ch6.test_gain", 20.0, evidence="physics", note="link friction"
        ),
    ]
    led = report.show_ledger(
        "04", "Ch. 6", report.closing_table(rows), report.inputs_table(["ch6.A", "ch6.B"])
    )
    path = _notebook_with(tmp_path, [led._repr_mimebundle_()[report.LEDGER_MIME]])
    table = ledger.collect([path], run="t")
    assert list(table["part"]) == ["check"] * 3 + ["input"] * 2
    assert set(table["chapter"]) == {"ch6"}
    text = ledger.markdown(table)
    # one printed number, three rows: the headline counts the number once
    assert "1 distinct printed numbers and 0 printed statements checked (3 rows)" in text
    assert "2 distinct printed values used as inputs (2 rows), in 1 notebooks" in text
    assert "| total | 1 | 0 | 3 |" in text
    assert (
        "| printing error shown | 1 | 0 | 0 | 1 |" in text
    )  # columns: computed, physics, recovered
    assert "printed 28, here 61 — rounded denominator sums to 0.0002" in text
    assert "printed 28, here 20 — link friction" in text


def test_committed_ledger_is_current():
    expected = ledger.markdown(ledger.collect(ledger.committed_notebooks(), run="committed"))
    path = ROOT / "LEDGER.md"
    assert path.is_file(), "LEDGER.md is missing: run `make ledger`"
    assert path.read_text(encoding="utf-8") == expected, (
        "LEDGER.md is stale: run `make ledger` and commit it"
    )


def test_every_printing_error_and_differs_row_gives_its_reason():
    table = ledger.collect(ledger.committed_notebooks(), run="committed")
    flagged = table[table["status"].isin([report.STATUS_PRINTING_ERROR, report.STATUS_DIFFERS])]
    assert [
        f"{r.notebook}: {r.quantity}" for r in flagged.itertuples() if not str(r.note or "").strip()
    ] == []


@pytest.mark.parametrize("path", ledger.committed_notebooks(), ids=lambda p: p.name)
def test_each_notebook_publishes_its_closing_table(path):
    assert ledger.tables_of(path), f"{path.name} shows no report.show_ledger table"


def test_the_ledger_command_reads_run_folders_and_refuses_a_missing_path(tmp_path, capsys):
    from kinesthetic.__main__ import main

    payload = {
        "notebook": "07",
        "table": "Ch. 7",
        "checks": [],
        "inputs": [{"key": "ch7.h_s", "value": 0.15, "source": "§7.4", "note": ""}],
    }
    run = tmp_path / "my_finger"
    (run / "notebooks").mkdir(parents=True)
    _notebook_with(run / "notebooks", [payload])
    assert main(["ledger", str(run), "--csv", str(tmp_path / "ledger.csv")]) == 0
    table = pd.read_csv(tmp_path / "ledger.csv")
    assert list(table[["run", "notebook", "part", "key"]].iloc[0]) == [
        "my_finger",
        7,
        "input",
        "ch7.h_s",
    ]
    assert main(["ledger", str(tmp_path / "nothing")]) == 2
    assert "neither a notebook nor a run folder" in capsys.readouterr().err


def test_a_key_of_no_chapter_is_counted_under_other():
    assert ledger._chapter("ch6.dcgain") == "ch6"
    assert ledger._chapter("cusum.arl0") == "other"
    assert ledger._chapter(None) == "other"


def test_ledger_md_opens_with_the_coverage_computed_from_the_rows():
    table = ledger.collect(ledger.committed_notebooks(), run="committed")
    text = ledger.markdown(table)
    assert text.index("## Coverage of the printed numbers") < text.index("## Checks")
    found = int(text.split("| printed numbers found | ")[1].split(" |")[0])
    parts = [
        int(text.split(f"| {c} | ")[1].split(" |")[0])
        for c in ("checked independently", "checked by physics", "pipeline checks")
        + ("inputs only", "not checkable")
    ]
    assert sum(parts) == found
    # the rows decide: relabel every physics row as recovered and the physics count moves
    relabelled = table.assign(evidence=table["evidence"].replace("physics", "recovered"))
    moved = ledger.markdown(relabelled)
    assert "| checked by physics | 0 |" in moved
    pipeline = int(moved.split("| pipeline checks | ")[1].split(" |")[0])
    assert pipeline == parts[1] + parts[2]
