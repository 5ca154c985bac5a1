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


def test_every_published_entry_cites_where_it_stands():
    missing = [
        k for k, e in paper.PAPER.items() if not (_CITED.search(e.source) and e.quote.strip())
    ]
    assert missing == []


@pytest.mark.skipif(_seed() is None, reason="the dissertation text (../shared/seed/) is not here")
def test_every_quote_stands_in_the_dissertation():
    text = _norm(_seed().read_text(encoding="utf-8"))
    absent = [
        (k, e.quote)
        for k, e in paper.PAPER.items()
        if not k.startswith("other.") and _norm(e.quote) not in text
    ]
    assert absent == []
