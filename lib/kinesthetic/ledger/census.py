"""A census of the numbers the dissertation prints in Chapters 3–7, and the fate of each (issue #25).

:func:`extract` reads the dissertation's text (the seed beside the repository, not shipped) and lists
every number printed in Chapters 3–7 — equations' coefficients, stated results, thresholds, times,
sizes, gains, and the counts, periods and orders printed in words ("four consecutive samples", "a
six second periodic signal", "half", "a second order model") — with the chapter and section it
stands in, the number as printed, its unit when one is printed, the context, and the paper keys
that stand for it (:func:`match`). It skips what is no quantity: section, figure, table and equation
numbers, citations, years, list enumerations, sub- and superscripts (indices and integer powers),
function arguments such as G(1), the structural constants of formulas (the 1 of 1 + D(z)G(z), the 0
of V̇ < 0, the 1 of (z − 1)), product and chemical names (Ecoflex 00-30, 1E3MES). The result is the
committed :data:`CENSUS_CSV` (CI has no seed; tests/test_census.py re-extracts when it is there).

Mechanically, a key stands for a number when its quote (``Published.quote``) covers the number and
its value (or an item of it) is the number, in the key's unit (9.9 kΩ is ch5.osc_R2_ohm = 9900).
What becomes of each number — check, input, not checkable — and the coverage are
:mod:`kinesthetic.ledger.census_fates`.

``python -m kinesthetic.ledger.census [SEED_TXT]`` re-extracts the census from the text when given,
then rewrites the fates (:mod:`kinesthetic.ledger.census_fates`) from it and the committed
notebooks' ledger.
"""

from __future__ import annotations

import csv
import math
import re
import sys
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from kinesthetic.ledger import paper as _paper

CENSUS_CSV = Path(__file__).resolve().parent / "census.csv"
FIRST_CHAPTER, LAST_CHAPTER = 3, 7


@dataclass(frozen=True)
class Number:
    """One printed number: where it stands and what surrounds it."""

    id: str
    chapter: int
    section: str
    line: int
    column: int
    number: str
    value: float
    unit: str
    context: str
    #: the paper keys (with item) that stand for it, found by :func:`match` (";"-separated)
    keys: str = ""


# --- extraction -----------------------------------------------------------------------------------
_HEADING = re.compile(r"^(\d)\.(\d+)(?:\.(\d+))?\s+\S")
_CHAPTER = re.compile(r"^Chapter (\d)$")
_NUM = re.compile(r"(?<![\w.])[-−]?\d+(?:\.\d+)?(?:e-\d+)?(?![\d])")
_REF_NUM = r"\$?\s*\d+(?:\.\d+)*[A-Za-z]?(?:\s*\$)?(?:[-–][A-Za-z]\b)?"
#: (pattern, what it removes) — applied in this order to each line before numbers are read
_SKIP = [
    (r"\\tag\{[^}]*\}", "equation number"),
    (r"\[\d+(?:\s*[,–-]\s*\d+)*\]", "citation"),
    (
        r"\b(?:Figs?\.|Figures?|Tables?|Sections?|section|Chapters?|Eqs?\.|equations?|expressions?"
        r"|relations?|Movies?|Video)\s*(?:" + _REF_NUM + r"|S\d+)"
        r"(?:\s*(?:,|-|–|and|or)\s*(?:" + _REF_NUM + r"|[A-Z]\b|\$?[a-z]\b))*",
        "section, figure, table or equation number",
    ),
    (r"\(\s*[3-7]\.\d{1,2}\s*\)(?:\s*[-–]\s*\(\s*[3-7]\.\d{1,2}\s*\))?", "equation number"),
    (r"(?<![\d.])(?:19[5-9]\d|20[0-2]\d)(?![\d.])", "year"),
    (r"^\s*(?:-\s*)?\d+\.\s", "list enumeration"),
    (r"\((?:\d|i+v?|v)\)", "list enumeration"),
    (r"\b\d+\s*,\s*\d+\s*,\s*(?:\.\.\.|\\dots|…)", "index range"),
    (r"\b\d+\s*,?\s*(?:\.\.\.|\\dots|…)", "index range"),
    (r"\b\d+D\b", "3D, 2D"),
]
#: product, chemical and robot names that carry digits
_NAMES = [
    r"Ecoflex[-\s*]*\d+(?:-\d+)?",
    r"Dragon Skin\s*\d+",
    r"\d-ethyl-\d-methylimidazolium",
    r"1E3MES",
    r"Stretch RE\d",
]
#: in formulas: what is an index, a power or a structural constant, not a printed value
_MATH_SKIP = [
    r"_\{[^{}]*\}",
    r"_\\?[A-Za-z0-9]+",
    r"\^\{(?:[-+]?\d+|[A-Za-z]+|[-+]?[A-Za-z]+\s*[-+]?\s*\d?|\\[A-Za-z]+)\}",
    r"\^[0-9A-Za-z]",
    r"[A-Za-z]'?\(\d+\)",
    r"\\frac\{\d+\}\{\d+\}",
    r"\\frac\{\d+\}",
    r"[\(\{]\s*\d\s*[-+]\s*[A-Za-z]\s*[\)\}]",
    r"[\(\{]\s*[A-Za-z]\s*[-+]\s*\d\s*[\)\}]",
    r"(?:[<>]|\\le|\\ge|\\neq|\\lt|\\gt|\\to|\\rightarrow)\s*0(?![.\d])",
]
#: units, longest first; a number followed by one of them carries it
_UNITS = [
    "kPa",
    "PSI",
    "k\\Omega",
    "kΩ",
    "\\Omega",
    "Ω",
    "nF",
    "m/s",
    "mm",
    "cm",
    "rad/sec",
    "rad/s",
    "seconds",
    "second",
    "sec",
    "kg",
    "N",
    "Hz",
    "%",
    "°",
    "s",
    "m",
]
_UNIT = re.compile(
    r"\s*-?(?:\\[ ,;!]|\*|\$|\()*\s*("
    + "|".join(re.escape(u) for u in _UNITS)
    + r")(?:(?![A-Za-z])|(?<=m)(?=x|and))"
)
#: numbers printed in words: a count or a period before the noun it counts, "half", an order
_WORD_VALUES = {
    w: float(i)
    for i, w in enumerate(
        "zero one two three four five six seven eight nine ten eleven twelve".split()
    )
    if i
} | {"twenty": 20.0, "half": 0.5}
_ORDINAL_VALUES = {"first": 1.0, "second": 2.0, "third": 3.0, "fourth": 4.0, "sixth": 6.0}
_NOUNS = (
    "seconds?|samples?|boxe?s?|experiments?|runs?|poles?|zeros?|layers?|periods?|orientations?"
    "|types?|times|fingers?|thresholds?|controllers?|sensors?|pairs?|cases?|directions?"
    "|references?|links|joints|positions|tests|signals"
)
_WORD = re.compile(
    r"(?<![\w-])(?:(?P<count>" + "|".join(w for w in _WORD_VALUES if w != "half") + r")"
    r"(?=[ -](?:[a-z]+[ -]){0,2}(?:" + _NOUNS + r")\b)"
    r"(?P<noun>[ -](?:[a-z]+[ -]){0,2}(?:" + _NOUNS + r")\b)?"
    r"|(?P<half>half)\b|(?P<ordinal>" + "|".join(_ORDINAL_VALUES) + r")(?= order\b))",
    re.IGNORECASE,
)
_ORDINAL = re.compile(r"\s*(?:\^\{)?(?:st|nd|rd|th)\b")
_UNIT_NAME = {"k\\Omega": "kΩ", "\\Omega": "Ω", "seconds": "s", "second": "s", "sec": "s"}


def _blank(text: str, pattern: str, flags: int = 0) -> str:
    """``text`` with each match of ``pattern`` replaced by spaces of the same length (positions kept)."""
    return re.sub(pattern, lambda m: " " * len(m.group()), text, flags=flags)


def _math_spans(line: str) -> list[tuple[int, int]]:
    """The spans of a line inside $…$ or $$…$$ (a line that opens display math and does not close it
    is math to its end)."""
    spans, inside, start = [], False, 0
    for m in re.finditer(r"\$\$?", line):
        if inside:
            spans.append((start, m.end()))
        else:
            start = m.start()
        inside = not inside
    if inside:
        spans.append((start, len(line)))
    return spans


def _structural(math: str, pos: int, token: str) -> bool:
    """An integer in a formula that is a structure of it, not a printed value: kept when it is the
    right side of ``=`` or ``\\approx``, an item of a set ``\\{…\\}`` or an interval ``[…]``, a factor
    of ``\\times``, and is not a term ``1 ± symbol``."""
    if "." in token or "e" in token:
        return False
    before = math[:pos].rstrip()
    after = math[pos + len(token) :].lstrip()
    if re.match(r"[-+]\s*(?:[A-Za-z\\(]|\\)", after):
        return True
    if re.search(r"[A-Za-z)}]\s*[-+]\s*$", before):
        return True
    return not re.search(r"(?:=|\\approx|\\\{|\[|,|\\times)\s*(?:\\\s)?$", before)


def _clean(line: str) -> str:
    """The line with what is no quantity blanked (positions kept, so contexts can be cut)."""
    text = re.sub(
        r"(\d+(?:\.\d+)?)\s*\\cdot\s*10\^\{(-?\d+)\}",
        lambda m: (m.group(1) + "e" + m.group(2)).ljust(len(m.group())),
        line,
    )
    text = re.sub(r"(?<=\dm)x(?=\d)", " ", text)  # 0.1mx0.1m: a product of sizes
    for pattern in _NAMES:
        text = _blank(text, pattern)
    for pattern, _why in _SKIP:
        text = _blank(text, pattern)
    for pattern in _MATH_SKIP:
        text = _blank(text, pattern)
    return text


def _unit(text: str, end: int) -> str:
    m = _UNIT.match(text, end)
    if not m:
        return ""
    return _UNIT_NAME.get(m.group(1), m.group(1))


def _context(line: str, start: int, end: int, width: int = 60) -> str:
    a, b = max(0, start - width), min(len(line), end + width)
    return re.sub(r"\s+", " ", line[a:b]).strip()


def _words(text: str) -> list[tuple[int, int, str, float, str]]:
    """The numbers of ``text`` printed in words: "four consecutive samples", "two seconds",
    "half", "second order" (column, end, word, value, unit)."""
    out = []
    for m in _WORD.finditer(text):
        word = m.group("count") or m.group("half") or m.group("ordinal")
        if m.group("ordinal"):
            value, unit = _ORDINAL_VALUES[word.lower()], "order"
        else:
            value = _WORD_VALUES[word.lower()]
            noun = (m.group("noun") or "").strip(" -")
            if word.lower() == "one" and " " in noun:
                continue  # "the first one is the …", "one of the fingers": a pronoun, not a count
            unit = "s" if re.search(r"\bseconds?\b", noun) else ""
        out.append((m.start(), m.start() + len(word), word, value, unit))
    return out


def extract(text: str) -> list[Number]:
    """Every number printed in Chapters 3–7 of the dissertation's ``text``, in reading order."""
    lines = text.split("\n")
    chapter, section, out = 0, "", []
    for i, line in enumerate(lines, start=1):
        m = _CHAPTER.match(line.strip())
        if m:
            chapter, section = int(m.group(1)), f"{m.group(1)}"
            continue
        if not FIRST_CHAPTER <= chapter <= LAST_CHAPTER:
            continue
        h = _HEADING.match(line.strip())
        if h and int(h.group(1)) == chapter and len(line) < 120:
            section = ".".join(g for g in h.groups() if g)
            continue
        if re.match(r"^\s*M\. Boivin,", line):  # the reprinted paper's own citation
            continue
        cleaned = _clean(line)
        spans = _math_spans(line)
        found = []  # (column, end, printed, value, unit)
        for m in _NUM.finditer(cleaned):
            token = m.group()
            in_math = next(((a, b) for a, b in spans if a <= m.start() < b), None)
            if in_math and _structural(
                cleaned[in_math[0] : in_math[1]], m.start() - in_math[0], token
            ):
                continue
            unit = "order" if _ORDINAL.match(line, m.end()) else _unit(cleaned, m.end())
            found.append((m.start(), m.end(), token, float(token.replace("−", "-")), unit))
        found += _words(cleaned)
        for k, (start, end, token, value, unit) in enumerate(sorted(found), start=1):
            out.append(
                Number(
                    id=f"ch{chapter}.L{i}.{k}",
                    chapter=chapter,
                    section=section,
                    line=i,
                    column=start,
                    number=token,
                    value=value,
                    unit=unit,
                    context=_context(line, start, end),
                )
            )
    keys = match(out, text)
    return [replace(n, keys=";".join(keys[n.id])) for n in out]


# --- files ----------------------------------------------------------------------------------------
_CENSUS_COLUMNS = [f.name for f in fields(Number)]


def write_census(numbers: Iterable[Number], path: str | Path = CENSUS_CSV) -> Path:
    """Write the census as CSV (one row per printed number)."""
    path = Path(path)
    with path.open("w", encoding="utf-8", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=_CENSUS_COLUMNS, lineterminator="\n")
        w.writeheader()
        for n in numbers:
            w.writerow({**asdict(n), "value": repr(n.value)})
    return path


def read_census(path: str | Path = CENSUS_CSV) -> list[Number]:
    """The committed census."""
    with Path(path).open(encoding="utf-8", newline="") as fh:
        return [
            Number(
                **{
                    **r,
                    "chapter": int(r["chapter"]),
                    "line": int(r["line"]),
                    "column": int(r["column"]),
                    "value": float(r["value"]),
                }
            )
            for r in csv.DictReader(fh)
        ]


# --- which paper keys stand for a number ------------------------------------------------------------
def _norm(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def _items(value) -> list[tuple[int | None, float]]:
    """(item, number) of a published value: a number, or the numbers of a list; [] for a statement."""
    if isinstance(value, bool) or isinstance(value, str):
        return []
    if isinstance(value, (int, float)):
        return [(None, float(value))]
    if isinstance(value, (list, tuple)):
        return [
            (i, float(v))
            for i, v in enumerate(value)
            if isinstance(v, (int, float)) and not isinstance(v, bool)
        ]
    return []


#: printed unit → (dimension, factor to the dimension's base unit)
_PRINTED_DIM = {
    "kPa": ("pressure", 1.0),
    "PSI": ("pressure", 6.894757),
    "kΩ": ("resistance", 1e3),
    "Ω": ("resistance", 1.0),
    "nF": ("capacitance", 1e-9),
    "m/s": ("speed", 1.0),
    "mm": ("length", 1e-3),
    "cm": ("length", 1e-2),
    "m": ("length", 1.0),
    "s": ("time", 1.0),
    "kg": ("mass", 1.0),
    "N": ("force", 1.0),
    "°": ("angle", 1.0),
    "%": ("share", 1.0),
    "rad/sec": ("frequency", 1.0),
    "order": ("order", 1.0),
}
#: suffix of a paper key's name → (dimension, factor): the unit the key's value is in
_KEY_DIM = {
    "_kpa": ("pressure", 1.0),
    "_kohm": ("resistance", 1e3),
    "_ohm": ("resistance", 1.0),
    "_F": ("capacitance", 1.0),
    "_mps": ("speed", 1.0),
    "_mm": ("length", 1e-3),
    "_m": ("length", 1.0),
    "_s": ("time", 1.0),
    "_deg": ("angle", 1.0),
    "_order": ("order", 1.0),
    "_runs": ("count", 1.0),
    "_samples": ("count", 1.0),
    "_found": ("count", 1.0),
}


def _key_dim(key: str) -> tuple[str, float] | None:
    if "order" in key:
        return ("order", 1.0)
    return next((d for suffix, d in _KEY_DIM.items() if key.endswith(suffix)), None)


def _same(n: Number, key: str, value: float) -> bool:
    """The printed ``n`` is ``value`` of ``key`` (sign aside: a formula prints "− 0.2956"): in the
    key's unit when both units are known (9.9 kΩ is ch5.osc_R2_ohm = 9900), as printed when the key
    names no unit; never across dimensions (3 mm is no period, a "6th order" no count of runs)."""
    printed, kd = _PRINTED_DIM.get(n.unit), _key_dim(key)
    if bool(printed and printed[0] == "order") != bool(kd and kd[0] == "order"):
        return False
    if printed and kd:
        if printed[0] != kd[0]:
            return False
        return math.isclose(abs(n.value) * printed[1], abs(value) * kd[1], rel_tol=1e-6)
    return math.isclose(abs(n.value), abs(value), rel_tol=1e-9, abs_tol=1e-15)


def quoted_at(text: str) -> dict[str, list[tuple[int, int]]]:
    """key → the character spans where its quote stands in ``text`` (whitespace normalized)."""
    out: dict[str, list[tuple[int, int]]] = {}
    for key, entry in _paper.PAPER.items():
        quote = _norm(entry.quote)
        if not quote or key.startswith("other."):
            continue
        pattern = r"\s+".join(re.escape(w) for w in quote.split(" "))
        out[key] = [(m.start(), m.end()) for m in re.finditer(pattern, text)]
    return out


def _name(key: str, item: int | None) -> str:
    return key if item is None else f"{key}[{item}]"


def match(numbers: Iterable[Number], text: str) -> dict[str, list[str]]:
    """id → the paper keys (with item) that stand for the number, mechanically: a key whose quote
    stands where the number stands and whose value (or an item of it) is the number (:func:`_same`);
    a number printed again in the same section with the same unit (or, without a unit, not an
    integer; printed in digits) takes the keys of the one the quote covers. Empty when none."""
    numbers = list(numbers)
    spans = quoted_at(text)
    starts, pos = [], 0
    for line in text.split("\n"):
        starts.append(pos)
        pos += len(line) + 1
    out: dict[str, list[str]] = {}
    for n in numbers:
        at = starts[n.line - 1] + n.column
        here = [
            _name(key, item)
            for key, entry in _paper.PAPER.items()
            for item, v in _items(entry.value)
            if _same(n, key, v) and any(a <= at < b for a, b in spans.get(key, []))
        ]
        # a sentence printed in two chapters stands for the keys of the chapter it is in
        own = [k for k in here if k.startswith(f"ch{n.chapter}.")]
        out[n.id] = own or here
    by_place: dict[tuple, list[str]] = {}
    for n in numbers:
        if out[n.id]:
            by_place.setdefault((n.chapter, n.section, abs(n.value), n.unit), out[n.id])
    for n in numbers:
        # a bare integer (the 1 of a set {−1, 1}) is too common to stand for a key by place alone
        printed_in_digits = n.number[:1].isdigit() or n.number[:1] in "-−"
        if not out[n.id] and printed_in_digits and (n.unit or not float(n.value).is_integer()):
            out[n.id] = list(by_place.get((n.chapter, n.section, abs(n.value), n.unit), []))
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m kinesthetic.ledger.census [SEED_TXT]``: re-extract census.csv from the
    dissertation's text when given, then rewrite census_fates.csv from it and the committed
    notebooks' ledger; print the coverage and what is wrong (exit status 1 then)."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) > 1 or (argv and not Path(argv[0]).is_file()):
        print("usage: python -m kinesthetic.ledger.census [SEED_TXT] (the dissertation's text)")
        return 2
    from kinesthetic.ledger import census_fates

    if argv:
        write_census(extract(Path(argv[0]).read_text(encoding="utf-8")))
    return census_fates.main()


if __name__ == "__main__":
    raise SystemExit(main())
