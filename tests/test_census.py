"""The census of printed numbers (issue #25, item 3): extraction rules, one fate per number, coverage.

The committed census (lib/kinesthetic/ledger/census.csv) is re-extracted from the dissertation's
text only when the text is here ($KINESTHETIC_SEED or ../shared/seed/); every other test works on
the committed files.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd
import pytest

from kinesthetic.ledger import census, census_hand, collect, paper, report
from kinesthetic.ledger import census_fates as fates_of
from kinesthetic.paths import ROOT


def _seed() -> Path | None:
    given = os.environ.get("KINESTHETIC_SEED")
    candidates = [Path(given)] if given else []
    candidates.append(ROOT.parent / "shared" / "seed" / "000_cbb52caebbac0d8d.txt")
    return next((p for p in candidates if p.is_file()), None)


@pytest.fixture(scope="module")
def ledger() -> pd.DataFrame:
    return collect.collect(collect.committed_notebooks(), run="committed")


# --- extraction ---------------------------------------------------------------------------------
_TEXT = "\n".join(
    [
        "Chapter 2",
        "A number of another chapter, 12.5 kPa, is not counted.",
        "Chapter 4",
        "4.3 Data and Preliminary Control Analysis",
        "As in [118, 12], Fig. 4.3a-b and Section 4.4 show, in 2019 (see (4.1)-(4.3)):",
        r"$$\Delta R_{\rm cf}(p) = 0.0064p^2 + 0.93p + 1.1 \tag{4.1}$$",
        r"$$A(z) = 1 - 0.2956z^{-1}, \quad (6.12)$$ for $\dot{V} < 0$ and $K > 0$ with $L = 1 + D(s)$",
        r"The threshold $T = 5k\Omega$ at t = 3.95seconds; a box 0.1mx0.2m, 6th order, 3D printing.",
        r"$$\Delta R = 4.964 \cdot 10^{-5} p^4$$ in Ecoflex 00-30 with 1E3MES, k = 1, 2, ...",
        "- 1. a list item with 7.5 s",
        "In words: four consecutive samples, a second order model, half the width; it goes to zero,"
        " the first one is the reference.",
        "Chapter 8",
        "After the last chapter, 3.3 s is not counted.",
    ]
)


def test_extract_lists_the_printed_numbers_and_skips_references_indices_and_names():
    found = [(n.number, n.unit, n.section) for n in census.extract(_TEXT)]
    assert found == [
        ("0.0064", "", "4.3"),
        ("0.93", "", "4.3"),
        ("1.1", "", "4.3"),
        ("1", "", "4.3"),  # A(z) = 1 − …: a printed coefficient, not a "1 + symbol" structure
        ("0.2956", "", "4.3"),
        ("5", "kΩ", "4.3"),
        ("3.95", "s", "4.3"),
        ("0.1", "m", "4.3"),
        ("0.2", "m", "4.3"),
        ("6", "order", "4.3"),
        ("4.964e-5", "", "4.3"),
        ("7.5", "s", "4.3"),
        ("four", "", "4.3"),  # a count before the noun it counts
        ("second", "order", "4.3"),
        ("half", "", "4.3"),  # "to zero" is no count, "one is the …" a pronoun
    ]


def test_extract_ids_are_chapter_line_and_rank():
    ids = [n.id for n in census.extract(_TEXT)]
    assert ids[:3] == ["ch4.L6.1", "ch4.L6.2", "ch4.L6.3"]
    assert len(set(ids)) == len(ids)


@pytest.mark.skipif(_seed() is None, reason="the dissertation text (../shared/seed/) is not here")
def test_the_committed_census_is_what_the_text_gives():
    extracted = census.extract(_seed().read_text(encoding="utf-8"))
    assert extracted == census.read_census(), (
        "census.csv is stale: run `python -m kinesthetic.ledger.census SEED_TXT` and commit it"
    )


# --- mechanical matching --------------------------------------------------------------------------
def test_match_needs_the_quote_at_the_number_the_value_and_the_dimension(monkeypatch):
    monkeypatch.setattr(paper, "PAPER", dict(paper.PAPER))
    paper.PAPER.update(
        {
            "ch4.test_R_ohm": paper.Published(9900.0, "Eq. (5.1)", quote="R_2 = 9.9 kΩ"),
            "ch4.test_period_s": paper.Published(3.0, "§4.5", quote="T = 3 mm and 3 s"),
            "ch4.test_gap_mm": paper.Published(3.0, "§4.5", quote="T = 3 mm and 3 s"),
        }
    )
    text = "Chapter 4\nwith R_2 = 9.9 kΩ here; elsewhere 9.9 kΩ, and T = 3 mm and 3 s.\nChapter 8"
    numbers = census.extract(text)
    assert [(n.number, n.unit, n.keys) for n in numbers] == [
        ("9.9", "kΩ", "ch4.test_R_ohm"),  # 9.9 kΩ is 9900 Ω, where the quote stands
        ("9.9", "kΩ", "ch4.test_R_ohm"),  # printed again in the same section with its unit
        ("3", "mm", "ch4.test_gap_mm"),  # 3 mm is no period
        ("3", "s", "ch4.test_period_s"),
    ]


# --- fates ---------------------------------------------------------------------------------------
def _number(i: str, value: float = 1.0, keys: str = "") -> census.Number:
    return census.Number(i, 6, "6.3", 1, 0, str(value), value, "", "context", keys)


def _fate(i: str, fate: str, keys: str = "", reason: str = "") -> dict:
    return {"id": i, "chapter": "6", "section": "6.3", "number": "1", "value": "1.0", "unit": "",
            "fate": fate, "keys": keys, "reason": reason, "how": "hand", "context": ""}  # fmt: skip


def test_problems_refuse_synthetic_fates_of_each_kind():
    numbers = [_number(f"ch6.L1.{k}") for k in range(1, 8)]
    fates = pd.DataFrame(
        [
            _fate("ch6.L1.1", "check", "ch6.A[1]"),  # fine
            # ch6.L1.2 has no fate
            _fate("ch6.L1.3", "check", "ch6.no_such_key"),
            _fate("ch6.L1.4", "check", "ch6.A[9]"),  # (6.12) has 7 coefficients
            _fate("ch6.L1.5", "not checkable"),  # no reason
            _fate("ch6.L1.6", "maybe", reason="?"),
            _fate("ch6.L1.7", "input", "ch6.h_s"),
            _fate("ch6.L1.7", "not checkable", reason="twice"),
            _fate("ch6.L9.9", "input", "ch6.h_s"),  # of no census number
            _fate("ch6.L1.8", "check"),  # no key
        ]
    )
    bad = fates_of.problems(numbers, fates)
    assert bad == [
        "ch6.L1.2: no fate",
        "ch6.L1.7: 2 fates, one expected",
        "ch6.L1.8: a fate for no census number",
        "ch6.L9.9: a fate for no census number",
        "ch6.L1.3 (1): names 'ch6.no_such_key', which paper.py does not have",
        "ch6.L1.4 (1): names 'ch6.A[9]', which paper.py does not have",
        "ch6.L1.5 (1): 'not checkable' needs its reason",
        "ch6.L1.6 (1): fate 'maybe', expected one of ('check', 'input', 'not checkable')",
        "ch6.L1.8 (1): fate 'check' names no paper key",
    ]


def test_the_ledger_bears_out_each_fate(ledger):
    fates = fates_of.read_fates()
    assert fates_of.ledger_problems(fates, ledger, collect.shipped_dataset_inputs()) == []
    synthetic = pd.DataFrame(
        [
            _fate("a", "input", "ch6.h_s"),  # an input of ch6_multilink: fine
            _fate("b", "input", "ch6.reduced_gain"),  # checked, never an input
            _fate("c", "check", "ch4.Kc"),  # an input, never checked
        ]
    )
    led = _ledger([("check", "ch6.reduced_gain", "computed"), ("input", "ch4.Kc", "")])
    assert fates_of.ledger_problems(synthetic, led, {"ch6.h_s"}) == [
        "b (1): input 'ch6.reduced_gain' is no input of the ledger",
        "c (1): no ledger row checks ['ch4.Kc']",
    ]


def test_every_census_number_has_exactly_one_fate():
    assert fates_of.problems(census.read_census(), fates_of.read_fates()) == []


def test_the_committed_fates_are_current(ledger):
    expected = fates_of.current_fates(ledger)
    committed = fates_of.read_fates()
    assert committed.to_dict(orient="records") == expected.astype(str).to_dict(orient="records"), (
        "census_fates.csv is stale: run `python -m kinesthetic.ledger.census` and commit it"
    )


def test_every_published_number_is_in_the_census_or_explained():
    assert fates_of.unexplained_entries(fates_of.read_fates()) == []
    assert [k for k in census_hand.NOT_IN_CENSUS if report.base_key(k) not in paper.PAPER] == []


def test_no_explanation_is_stale():
    """An entry of NOT_IN_CENSUS that a census row names is no longer missing: drop it."""
    named = {k for ks in fates_of.read_fates()["keys"] for k in ks.split(";") if k}
    named |= {report.base_key(k) for k in named}
    assert sorted(set(census_hand.NOT_IN_CENSUS) & named) == []


def test_an_unexplained_published_number_is_reported(monkeypatch):
    monkeypatch.setattr(paper, "PAPER", dict(paper.PAPER))
    paper.PAPER["ch6.test_gain"] = paper.Published([28.0, 3.0], "Fig. X")
    fates = fates_of.read_fates()
    assert fates_of.unexplained_entries(fates) == ["ch6.test_gain[0]", "ch6.test_gain[1]"]
    named = pd.concat([fates, pd.DataFrame([_fate("x", "check", "ch6.test_gain[0]")])])
    assert fates_of.unexplained_entries(named) == ["ch6.test_gain[1]"]


def test_every_hand_rule_is_used_and_names_known_keys():
    fates = fates_of.read_fates()
    used = {h.removeprefix("hand: ") for h in fates["how"] if h.startswith("hand: ")}
    assert sorted({r.name for r in census_hand.RULES} - used) == []
    assert [k for r in census_hand.RULES for k in r.keys if not fates_of._known(k)] == []


# --- coverage ------------------------------------------------------------------------------------
def _ledger(rows: list[tuple[str, str, str]]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["part", "key", "evidence"])


def test_coverage_counts_distinct_numbers_under_their_strongest_evidence():
    fates = pd.DataFrame(
        [
            _fate("a", "check", "ch6.A[1]"),
            _fate("b", "check", "ch6.A[1]"),  # printed again: one number
            _fate("c", "check", "ch6.B[0]"),
            _fate("d", "check", "ch6.h_s"),  # no ledger row checks it
            _fate("e", "input", "ch6.prbs_bias"),
            _fate("f", "not checkable", reason="hardware only"),
        ]
    )
    led = _ledger(
        [
            ("check", "ch6.A[1]", "physics"),
            ("check", "ch6.A", "computed"),  # a whole-list row stands for each item
            ("check", "ch6.B[0]", "recovered"),
            ("input", "ch6.h_s", ""),
        ]
    )
    counts = fates_of.coverage(fates, led)
    assert counts == {
        "printed numbers found": 5,
        "checked independently": 1,
        "checked by physics": 0,
        "pipeline checks": 1,
        "inputs only": 1,
        "not checkable": 1,
        "check without a ledger row": 1,
    }
    assert fates_of.adds_up(counts)
    # the same fates, once the ledger's rows change, count differently: coverage follows the rows
    assert fates_of.coverage(fates, led[led["evidence"] != "computed"])["checked by physics"] == 1


def test_a_coverage_that_does_not_add_up_is_refused():
    counts = dict.fromkeys(fates_of.COVERAGE, 1) | {"printed numbers found": 7}
    assert not fates_of.adds_up(counts)
    assert fates_of.adds_up(counts | {"printed numbers found": 6})


def test_the_committed_coverage_adds_up_and_every_check_has_a_ledger_row(ledger):
    counts = fates_of.coverage(fates_of.read_fates(), ledger)
    assert fates_of.adds_up(counts)
    assert counts["check without a ledger row"] == 0
    assert counts["printed numbers found"] > 150
