"""Published means printed (issue #25, item 2): every entry of kinesthetic.ledger.paper cites where
its number stands (an equation, a table, a section, or a figure's printed annotation) and quotes
the text; the quote must occur in the dissertation's text (whitespace normalized). The text is
looked up in $KINESTHETIC_SEED or ../shared/seed/ beside the repository; the structural test runs
without it. Textbook values (keys "other.…") cite their book, which is not here.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from kinesthetic.ledger import paper
from kinesthetic.paths import ROOT

_CITED = re.compile(r"(Eq\.|Table|Fig\.|§)")


def _seed() -> Path | None:
    given = os.environ.get("KINESTHETIC_SEED")
    candidates = [Path(given)] if given else []
    candidates.append(ROOT.parent / "shared" / "seed" / "000_cbb52caebbac0d8d.txt")
    return next((p for p in candidates if p.is_file()), None)


def _norm(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def uncited(entries: dict[str, paper.Published]) -> list[str]:
    """Keys whose source names no equation, table, section or figure, or that quote nothing."""
    return [k for k, e in entries.items() if not (_CITED.search(e.source) and e.quote.strip())]


def not_in(entries: dict[str, paper.Published], text: str) -> list[tuple[str, str]]:
    """(key, quote) of the dissertation's entries whose quote does not occur in ``text``."""
    text = _norm(text)
    return [
        (k, e.quote)
        for k, e in entries.items()
        if not k.startswith("other.") and not (e.quote.strip() and _norm(e.quote) in text)
    ]


def test_every_published_entry_cites_where_it_stands():
    assert uncited(paper.PAPER) == []


def test_the_citation_rules_refuse_synthetic_entries():
    entries = {
        "ch6.ok": paper.Published(1.9502, "Eq. (6.13)", quote="G'(z) = 1.9502 \\frac{z"),
        "ch6.no_quote": paper.Published(28.0, "Fig. 6.5"),
        "ch6.no_place": paper.Published(28.0, "somewhere", quote="28"),
        "ch6.misquoted": paper.Published(0.2634, "Fig. 6.4", quote="the pole at 0.2634"),
    }
    assert uncited(entries) == ["ch6.no_quote", "ch6.no_place"]
    printed = "n = 2, which is $$G'(z) = 1.9502\n \\frac{z - 0.9937}"  # a line break inside
    assert [k for k, _ in not_in(entries, printed)] == [
        "ch6.no_quote",
        "ch6.no_place",
        "ch6.misquoted",
    ]


@pytest.mark.skipif(_seed() is None, reason="the dissertation text (../shared/seed/) is not here")
def test_every_quote_stands_in_the_dissertation():
    assert not_in(paper.PAPER, _seed().read_text(encoding="utf-8")) == []
