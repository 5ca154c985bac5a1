"""report.check / claim / inputs_table / show_ledger and paper's tolerances (the ledger's rows)."""

from __future__ import annotations

import pytest

from kinesthetic.ledger import paper, report


@pytest.fixture
def published(monkeypatch):
    """A private copy of the paper's registries with two test keys and their tolerances."""
    monkeypatch.setattr(paper, "PAPER", dict(paper.PAPER))
    monkeypatch.setattr(paper, "TOLERANCES", dict(paper.TOLERANCES))
    paper._add(
        published={
            "test.gain": paper.Published(28.0, "Fig. X", "DC gain"),
            "test.coeffs": paper.Published([1.0, -0.5], "Eq. (X)"),
            "test.claim": paper.Published("the error settles between corners", "§X"),
        },
        tolerances={
            "test.gain": paper.Tolerance(0.5, "printed to integers: ±0.5"),
            "test.coeffs": paper.Tolerance(0.05, "5 % of the printed value", rel=True),
        },
    )


def test_check_takes_the_printed_value_and_the_decided_tolerance(published):
    ok = report.check("gain", "test.gain", 28.4, evidence="recovered")
    off = report.check("gain", "test.gain", 28.6, evidence="physics", note="model too stiff")
    item = report.check("a1", "test.coeffs", -0.52, evidence="recovered", item=1)
    assert (ok["dissertation"], ok["tolerance"], ok["status"]) == (28.0, "±0.5", report.STATUS_OK)
    assert ok["tolerance_why"] == "printed to integers: ±0.5" and ok["source"] == "Fig. X"
    assert off["status"] == report.STATUS_DIFFERS and off["evidence"] == "physics"
    assert item["key"] == "test.coeffs[1]" and item["dissertation"] == -0.5
    assert item["status"] == report.STATUS_OK  # |−0.52 + 0.5| = 0.02 ≤ 5 % of 0.5 = 0.025


def test_check_statuses_by_rule(published):
    calibrated = report.check(
        "gain", "test.gain", 28.2, evidence="calibrated", note="friction tuned"
    )
    typo = report.check(
        "gain",
        "test.gain",
        61.0,
        evidence="computed",
        printing_error=True,
        note="ΣB/ΣA of the rounded G′: 1.9502·0.0063/0.0002 = 61",
    )
    no_typo = report.check(
        "gain", "test.gain", 28.1, evidence="computed", printing_error=True, note="ΣB/ΣA"
    )
    nothing = report.check(
        "gain", "test.gain", float("nan"), evidence="computed", printing_error=True, note="n"
    )
    assert calibrated["status"] == report.STATUS_CALIBRATED
    assert typo["status"] == report.STATUS_PRINTING_ERROR
    assert no_typo["status"] == report.STATUS_NO_ERROR
    assert nothing["status"] == report.STATUS_DIFFERS


def test_check_rejects_what_it_cannot_judge(published):
    with pytest.raises(ValueError, match="evidence"):
        report.check("gain", "test.gain", 28.0, evidence="guess")
    with pytest.raises(KeyError, match="no tolerance for 'test.claim'"):
        report.check("x", "test.claim", 1.0, evidence="physics")
    with pytest.raises(KeyError, match="no published number 'test.gian'"):
        report.check("x", "test.gian", 1.0, evidence="physics")
    with pytest.raises(ValueError, match="no such item"):
        report.check("a3", "test.coeffs", 1.0, evidence="recovered", item=2)
    with pytest.raises(ValueError, match="the note must give the computation"):
        report.check("gain", "test.gain", 61.0, evidence="computed", printing_error=True)


def test_claim_holds_or_differs_with_its_reason(published):
    holds = report.claim(
        "settles", "test.claim", True, evidence="physics", note="|e| < 0.1 kΩ after 1 s"
    )
    fails = report.claim("settles", "test.claim", False, evidence="physics", note="|e| stays 2 kΩ")
    assert (holds["status"], holds["reproduced"]) == (report.STATUS_OK, report.CLAIM_HOLDS)
    assert (fails["status"], fails["reproduced"]) == (report.STATUS_DIFFERS, report.CLAIM_FAILS)
    assert fails["dissertation"] == "the error settles between corners"
    with pytest.raises(ValueError, match="note"):
        report.claim("settles", "test.claim", True, evidence="physics", note="")


def test_paper_refuses_a_key_or_tolerance_twice_and_unjustified(published):
    with pytest.raises(ValueError, match="published twice"):
        paper._add(published={"test.gain": paper.Published(1.0, "x")})
    with pytest.raises(ValueError, match="given twice"):
        paper._add(tolerances={"test.gain": paper.Tolerance(1.0, "x")})
    with pytest.raises(ValueError, match="unknown key"):
        paper._add(tolerances={"test.none": paper.Tolerance(1.0, "x")})
    with pytest.raises(ValueError, match="needs tol >= 0 and a why"):
        paper._add(tolerances={"test.claim": paper.Tolerance(1.0, "")})


def test_every_decided_tolerance_has_a_reason():
    assert [k for k, t in paper.TOLERANCES.items() if not (t.why and t.tol >= 0)] == []


def test_show_ledger_carries_the_rows_and_collapses_the_inputs(published):
    checks = report.closing_table([report.check("gain", "test.gain", 28.4, evidence="recovered")])
    bundle = report.show_ledger(
        "04", "Ch. X", checks, report.inputs_table(["test.coeffs"])
    )._repr_mimebundle_()
    payload = bundle[report.LEDGER_MIME]
    assert (payload["notebook"], payload["table"]) == ("04", "Ch. X")
    assert payload["checks"][0]["reproduced"] == pytest.approx(28.4, abs=1e-12)
    assert payload["inputs"] == [
        {"key": "test.coeffs", "value": [1.0, -0.5], "source": "Eq. (X)", "note": ""}
    ]
    assert "<details>" in bundle["text/html"] and "Inputs: 1 printed value" in bundle["text/html"]
    with pytest.raises(KeyError, match="test.nothing"):
        report.inputs_table(["test.nothing"])
