"""The ledger's rules (issue #25): each refuses a synthetic row of the kind it forbids.

- evidence ``calibrated`` is never status "reproduced";
- a row whose key is an input of its data (the notebook's inputs, or the datasets' declared
  ``PAPER_INPUTS``) is ``recovered`` (or ``computed``), unless it says why it does not read it back;
- a printed number is checked in one notebook only; a quantity is not given twice for a key;
- a tolerance wider than half the printed value needs its reason, which LEDGER.md lists.

The citations of kinesthetic.ledger.paper (published means printed): tests/test_paper_citations.py.
"""

from __future__ import annotations

import ast
from pathlib import Path

import nbformat
import pandas as pd
import pytest

from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import paper, report
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim import virtual_lab


@pytest.fixture
def published(monkeypatch):
    """A private copy of the paper's registries with test keys and their tolerances."""
    monkeypatch.setattr(paper, "PAPER", dict(paper.PAPER))
    monkeypatch.setattr(paper, "TOLERANCES", dict(paper.TOLERANCES))
    paper._add(
        published={
            "ch6.test_width": paper.Published(0.1, "§X"),
            "ch6.test_small": paper.Published(-0.26, "Eq. (X)"),
            "ch6.test_claim": paper.Published("the error is an order of magnitude larger", "§X"),
        },
        tolerances={
            "ch6.test_width": paper.Tolerance(0.005, "one pass step"),
            "ch6.test_small": paper.Tolerance(0.27, "3 s.e.", wide="b2 is barely excited"),
        },
    )


def _notebook(tmp_path: Path, name: str, *ledgers: report.Ledger) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell(
            "x",
            outputs=[
                nbformat.v4.new_output(
                    "display_data",
                    data={
                        "text/plain": "t",
                        report.LEDGER_MIME: led._repr_mimebundle_()[report.LEDGER_MIME],
                    },
                )
            ],
        )
        for led in ledgers
    ]
    path = tmp_path / f"{name}.ipynb"
    nbformat.write(nb, path)
    return path


def test_a_calibrated_row_is_never_reproduced(published):
    held = report.claim(
        "order larger", "ch6.test_claim", True, evidence="calibrated", note="span chosen for it"
    )
    assert held["status"] == report.STATUS_CALIBRATED
    assert (
        report.claim("x", "ch6.test_claim", False, evidence="calibrated", note="n")["status"]
        == report.STATUS_DIFFERS
    )
    forged = {**held, "status": report.STATUS_OK}
    with pytest.raises(ValueError, match="'calibrated' cannot be status 'reproduced'"):
        report.verify_rows([forged])
    with pytest.raises(ValueError, match="cannot be status"):
        report.show_ledger("06", "t", report.closing_table([forged]))


def test_a_row_reading_back_an_input_of_its_data_must_be_recovered(published):
    physics = report.check("box width", "ch6.test_width", 0.1, evidence="physics")
    inputs = report.inputs_table(["ch6.test_width"])
    with pytest.raises(ValueError, match="reads it back"):
        report.show_ledger("08", "t", report.closing_table([physics]), inputs)
    for ok in (
        report.check("box width", "ch6.test_width", 0.1, evidence="recovered"),
        report.check(
            "box width",
            "ch6.test_width",
            0.1,
            evidence="physics",
            not_read_back="the input only sets a flag the checked errors never see",
        ),
    ):
        report.show_ledger("08", "t", report.closing_table([ok]), inputs)  # no error


def test_the_datasets_declared_inputs_are_read_mechanically():
    # 08's map-box width: the ch7_maps scenes are built from the printed footprint
    assert "ch7.map_box_footprint_m" in report.dataset_inputs("data/raw/ch7_maps")
    assert report.dataset_inputs("/somewhere/my_finger") == ()  # no setup.json: declares nothing
    row = report.check(
        "width", "ch7.map_box_footprint_m", 0.095, item=0, evidence="physics", note="n"
    )
    with pytest.raises(ValueError, match="ch7.map_box_footprint_m"):
        report.show_ledger("08", "t", report.closing_table([row]), datasets=["data/raw/ch7_maps"])
    report.show_ledger("08", "t", report.closing_table([row]), datasets=["data/raw/ch5_fingers"])


def test_every_generator_declares_the_printed_values_it_reads():
    keys = {k for v in virtual_lab.PAPER_INPUTS.values() for k in v}
    assert sorted(keys - set(paper.PAPER)) == []
    assert set(virtual_lab.PAPER_INPUTS) == set(virtual_lab.DATASETS)
    # the committed setup.json of each dataset carries its generator's list, where the ledger reads it
    for name in virtual_lab.DATASETS:
        has_setup = (RAW_DIR / name / "setup.json").is_file()
        expected = virtual_lab.PAPER_INPUTS[name] if has_setup else ()
        assert report.dataset_inputs(RAW_DIR / name) == tuple(expected), name
    lab = Path(virtual_lab.__file__).parent
    for name, target in virtual_lab.DATASETS.items():
        source = (lab / f"{target.partition(':')[0]}.py").read_text(encoding="utf-8")
        read = {
            node.args[0].value
            for node in ast.walk(ast.parse(source))
            if isinstance(node, ast.Call)
            and getattr(node.func, "attr", "") == "value"
            and node.args
            and isinstance(node.args[0], ast.Constant)
        }
        # characterization.py makes two datasets: each reads its own chapter's keys
        mine = {k for k in read if k.startswith(name.split("_")[0] + ".")}
        assert mine or not read, name  # the chapter prefix matched what the generator reads
        assert sorted(mine - set(virtual_lab.PAPER_INPUTS[name])) == [], name


def test_a_printed_number_is_checked_in_one_notebook(tmp_path, published):
    row = report.check("width", "ch6.test_width", 0.1, evidence="recovered")
    table = report.closing_table([row])
    one = _notebook(tmp_path, "a", report.show_ledger("01", "t", table))
    two = _notebook(tmp_path, "b", report.show_ledger("02", "t", table))
    assert len(ledger.collect([one])) == 1
    with pytest.raises(ValueError, match=r"checked in notebooks \['01', '02'\]"):
        ledger.collect([one, two])
    assert len(ledger.collect([one, two], check=False)) == 2
    # the same number in two runs of the run command is not a duplicate
    both = pd.concat([ledger.collect([one], run="x"), ledger.collect([two], run="y")])
    ledger.verify(both.assign(dataset_inputs=[[]] * len(both)))  # no error
    # within a notebook: two cases of a key are rows with different quantities; the same twice is not
    again = report.check("width", "ch6.test_width", 0.1, evidence="recovered")
    with pytest.raises(ValueError, match="given twice"):
        report.show_ledger("01", "t", report.closing_table([row, again]))
    case = report.check("width, second scene", "ch6.test_width", 0.1, evidence="recovered")
    report.show_ledger("01", "t", report.closing_table([row, case]))


def test_a_tolerance_wider_than_half_its_value_needs_a_reason(published, tmp_path):
    with pytest.raises(ValueError, match="wider than half"):
        paper._add(
            published={"ch6.test_loose": paper.Published(0.2, "§X")},
            tolerances={"ch6.test_loose": paper.Tolerance(0.15, "3 s.e.")},
        )
    paper._add(published={"ch6.test_items": paper.Published([0.0, 60.0], "§X")})
    paper._add(tolerances={"ch6.test_items": paper.Tolerance(1.5, "one sample")})
    assert report.check("gap", "ch6.test_items", 60.5, item=1, evidence="physics")["status"] == (
        report.STATUS_OK
    )
    with pytest.raises(ValueError, match="wider than 50%"):  # ±1.5 around a printed 0
        report.check("gap", "ch6.test_items", 0.5, item=0, evidence="physics")
    wide = report.check("b2", "ch6.test_small", -0.2, evidence="recovered")
    assert wide["tolerance_wide"] == "b2 is barely excited"
    tight = report.check("w", "ch6.test_width", 0.1, evidence="recovered")
    assert tight["tolerance_wide"] == ""
    nb = _notebook(
        tmp_path, "nb", report.show_ledger("04", "t", report.closing_table([wide, tight]))
    )
    frame = ledger.collect([nb])
    text = ledger.markdown(frame)
    assert "## Tolerances wider than half the printed value" in text
    assert "ch6.test_small · b2 (recovered, ±0.27): b2 is barely excited" in text
    assert "ch6.test_width · w" not in text.split("## Tolerances wider")[1]


def test_a_statement_failing_on_the_printed_numbers_is_a_printing_error(published):
    row = report.claim(
        "G'(1) = G(1) on (6.13) as printed",
        "ch6.test_claim",
        False,
        evidence="computed",
        printing_error=True,
        note="61 vs 28",
    )
    assert row["status"] == report.STATUS_PRINTING_ERROR
    assert (
        report.claim(
            "x", "ch6.test_claim", True, evidence="computed", printing_error=True, note="n"
        )["status"]
        == report.STATUS_NO_ERROR
    )


def test_the_committed_ledger_keeps_the_rules():
    # collect() verifies; the keys the audit found unprinted are no targets any more
    table = ledger.collect(ledger.committed_notebooks(), run="committed")
    keys = set(table["key"].map(report.base_key))
    assert keys.isdisjoint({"ch6.poles_real", "ch6.zeros_real", "ch6.dcgain", "ch6.reduced_dcgain"})
    checks = table[table["part"] == "check"]
    assert not ((checks.evidence == "calibrated") & (checks.status == report.STATUS_OK)).any()
    errata = checks[checks.status == report.STATUS_PRINTING_ERROR]
    assert errata["key"].is_unique  # one row per printing error shown
