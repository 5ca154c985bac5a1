"""What becomes of each printed number of the census (:mod:`kinesthetic.ledger.census`): its fate,
and the coverage of the census by the ledger (issue #25, item 3).

:func:`assign` gives each census number one fate, from the ledger's rows (the committed
:data:`FATES_CSV`, one row per number, reviewable):

- ``check`` — a paper key that stands for it is checked by a ledger row;
- ``input`` — a paper key that stands for it is only an input (a notebook's inputs table or a
  dataset's declared ``extra.paper_inputs``), or a hand rule says which computation uses it;
- ``not checkable`` — with the reason (no data, hardware only, a literature value, a definition…).

A number no paper key stands for gets the first rule of :mod:`kinesthetic.ledger.census_hand` that
fits it. :func:`problems`, :func:`ledger_problems` and :func:`unexplained_entries` refuse a fates
table with a number without a fate, an unknown key, a fate the ledger does not bear out, or a
published number the census neither lists nor explains. :func:`coverage` counts distinct printed
numbers (the same keys, or without keys the same chapter, value, unit and rule, count once):
checked independently (evidence ``computed``), by physics, by the pipeline (``recovered``,
``calibrated``), inputs only, not checkable — a number checked under several kinds counts under the
strongest, so the counts add up to the numbers found.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import pandas as pd

from kinesthetic.ledger import census as _census
from kinesthetic.ledger import census_hand as _hand
from kinesthetic.ledger import paper as _paper
from kinesthetic.ledger import report as _report

FATES_CSV = Path(__file__).resolve().parent / "census_fates.csv"
FATES = ("check", "input", "not checkable")
#: coverage categories, in the order LEDGER.md gives them; each distinct printed number is in one
COVERAGE = (
    "checked independently",
    "checked by physics",
    "pipeline checks",
    "inputs only",
    "not checkable",
    "check without a ledger row",
)
#: evidence kind → coverage category, strongest first
_EVIDENCE_RANK = (
    ("computed", "checked independently"),
    ("physics", "checked by physics"),
    ("recovered", "pipeline checks"),
    ("calibrated", "pipeline checks"),
)


FATE_COLUMNS = [
    "id",
    "chapter",
    "section",
    "number",
    "value",
    "unit",
    "fate",
    "keys",
    "reason",
    "how",
    "context",
]


def read_fates(path: str | Path = FATES_CSV) -> pd.DataFrame:
    """The committed fates table (one row per census number)."""
    return pd.read_csv(path, dtype=str, keep_default_na=False)


def _ledger_use(ledger: pd.DataFrame) -> tuple[dict[str, set[str]], set[str]]:
    """(key with item → evidence kinds of its check rows, paper keys used as inputs) of a ledger;
    a row checking a whole list key stands for each of its items."""
    checks = ledger[ledger["part"] == "check"]
    evidence: dict[str, set[str]] = {}
    for key, ev in zip(checks["key"], checks["evidence"]):
        evidence.setdefault(str(key), set()).add(str(ev))
    inputs = set(ledger.loc[ledger["part"] == "input", "key"].astype(str))
    return evidence, inputs


def _evidence_of(key: str, evidence: Mapping[str, set[str]]) -> set[str]:
    base = _report.base_key(key)
    return set(evidence.get(key, set())) | (
        set(evidence.get(base, set())) if base != key else set()
    )


def assign(
    numbers: Iterable[_census.Number],
    ledger: pd.DataFrame,
    dataset_inputs: Iterable[str] = (),
) -> pd.DataFrame:
    """The fates table: mechanical where a paper key stands for the number (``check`` when the
    ledger checks a key of it, ``input`` when it only uses it as an input), otherwise the first hand
    rule of :data:`kinesthetic.ledger.census_hand.RULES` that fits, otherwise no fate (the test fails)."""
    numbers = list(numbers)
    evidence, inputs = _ledger_use(ledger)
    inputs |= set(dataset_inputs)
    rows = []
    for n in numbers:
        keys = [k for k in n.keys.split(";") if k]
        checked = [k for k in keys if _evidence_of(k, evidence)]
        used = [k for k in keys if _report.base_key(k) in inputs]
        base = {"id": n.id, "chapter": n.chapter, "section": n.section, "number": n.number}
        base.update(value=repr(n.value), unit=n.unit, context=n.context)
        if checked or used:
            rows.append(
                {
                    **base,
                    "fate": "check" if checked else "input",
                    "keys": ";".join(checked + [k for k in keys if k not in checked]),
                    "reason": "",
                    "how": "mechanical: quote and value"
                    + ("" if checked else ", an input of the ledger"),
                }
            )
            continue
        rule = _hand.rule_for(n, keys)
        if rule is None:
            rows.append({**base, "fate": "", "keys": ";".join(keys), "reason": "", "how": ""})
            continue
        rows.append(
            {
                **base,
                "fate": rule.fate,
                "keys": ";".join(rule.keys or keys),
                "reason": rule.reason,
                "how": f"hand: {rule.name}",
            }
        )
    return pd.DataFrame(rows, columns=FATE_COLUMNS)


# --- checks of the tables -------------------------------------------------------------------------
def _known(key: str) -> bool:
    base = _report.base_key(key)
    if base not in _paper.PAPER:
        return False
    if "[" not in key:
        return True
    try:
        item = int(key.split("[", 1)[1].rstrip("]"))
    except ValueError:
        return False
    value = _paper.PAPER[base].value
    return isinstance(value, (list, tuple)) and -len(value) <= item < len(value)


def problems(numbers: Iterable[_census.Number], fates: pd.DataFrame) -> list[str]:
    """What is wrong with a fates table for ``numbers`` (empty when nothing): a number without a
    fate or with two, a fate of no census number, an unknown fate, a ``check`` or ``input`` naming a
    key paper.py does not have (or none), a ``not checkable`` without its reason."""
    ids = [n.id for n in numbers]
    bad = []
    counts = fates["id"].value_counts()
    for i in ids:
        if i not in counts:
            bad.append(f"{i}: no fate")
        elif counts[i] > 1:
            bad.append(f"{i}: {counts[i]} fates, one expected")
    for i in sorted(set(fates["id"]) - set(ids)):
        bad.append(f"{i}: a fate for no census number")
    for r in fates.itertuples(index=False):
        keys = [k for k in str(r.keys).split(";") if k]
        if r.fate not in FATES:
            bad.append(f"{r.id} ({r.number}): fate {r.fate!r}, expected one of {FATES}")
        elif r.fate in ("check", "input") and not keys and not (r.fate == "input" and r.reason):
            bad.append(f"{r.id} ({r.number}): fate {r.fate!r} names no paper key")
        elif r.fate == "not checkable" and not str(r.reason).strip():
            bad.append(f"{r.id} ({r.number}): 'not checkable' needs its reason")
        for k in keys:
            if not _known(k):
                bad.append(f"{r.id} ({r.number}): names {k!r}, which paper.py does not have")
    return bad


def ledger_problems(
    fates: pd.DataFrame, ledger: pd.DataFrame, dataset_inputs: Iterable[str] = ()
) -> list[str]:
    """Fates the ledger does not bear out: an ``input`` naming a key that is no input of the ledger
    (a notebook's inputs table, ``dataset_inputs``), a ``check`` none of whose keys a row checks."""
    evidence, inputs = _ledger_use(ledger)
    inputs |= set(dataset_inputs)
    bad = []
    for r in fates.itertuples(index=False):
        keys = [k for k in str(r.keys).split(";") if k]
        if r.fate == "input":
            bad += [
                f"{r.id} ({r.number}): input {k!r} is no input of the ledger"
                for k in keys
                if _report.base_key(k) not in inputs
            ]
        elif r.fate == "check" and not any(_evidence_of(k, evidence) for k in keys):
            bad.append(f"{r.id} ({r.number}): no ledger row checks {keys}")
    return bad


def unexplained_entries(fates: pd.DataFrame) -> list[str]:
    """Published numbers (key with item) of Chapters 3–7 that no census number names and
    :data:`kinesthetic.ledger.census_hand.NOT_IN_CENSUS` does not explain."""
    named = {k for ks in fates["keys"] for k in str(ks).split(";") if k}
    named_base = {_report.base_key(k) for k in named if "[" not in k}
    missing = []
    for key, entry in _paper.PAPER.items():
        if key.startswith("other.") or key in _hand.NOT_IN_CENSUS or key in named_base:
            continue
        for item, _v in _census._items(entry.value):
            name = _census._name(key, item)
            if name not in named and f"{key}[*]" not in _hand.NOT_IN_CENSUS:
                if item is None or name not in _hand.NOT_IN_CENSUS:
                    missing.append(name)
    return missing


# --- coverage -------------------------------------------------------------------------------------
def identity(row: Mapping) -> tuple:
    """What makes census rows one printed number: the same paper keys; for a number without keys,
    the same chapter, value, unit and hand rule (a number printed again for the same reason)."""
    keys = tuple(sorted(k for k in str(row["keys"]).split(";") if k))
    if keys:
        return ("keys", keys)
    return ("value", str(row["chapter"]), float(row["value"]), row["unit"], row["how"])


def categorize(fates: pd.DataFrame, ledger: pd.DataFrame) -> pd.DataFrame:
    """``fates`` with the coverage ``category`` of each row, from the ledger's rows (the strongest
    evidence among its keys' check rows; see :data:`COVERAGE`)."""
    evidence, _inputs = _ledger_use(ledger)
    cats = []
    for r in fates.to_dict(orient="records"):
        if r["fate"] == "input":
            cats.append("inputs only")
            continue
        if r["fate"] == "not checkable":
            cats.append("not checkable")
            continue
        kinds = set().union(*(_evidence_of(k, evidence) for k in str(r["keys"]).split(";") if k))
        cats.append(
            next((c for ev, c in _EVIDENCE_RANK if ev in kinds), "check without a ledger row")
        )
    return fates.assign(category=cats)


def coverage(fates: pd.DataFrame, ledger: pd.DataFrame) -> dict[str, int]:
    """Distinct printed numbers found and per coverage category (they add up to the found ones:
    rows of one printed number in different categories count under the first of :data:`COVERAGE`)."""
    cat = categorize(fates, ledger)
    order = {c: i for i, c in enumerate(COVERAGE)}
    best: dict[tuple, str] = {}
    for r in cat.to_dict(orient="records"):
        ident = identity(r)
        if ident not in best or order[r["category"]] < order[best[ident]]:
            best[ident] = r["category"]
    out = {"printed numbers found": len(best)}
    for c in COVERAGE:
        out[c] = sum(1 for v in best.values() if v == c)
    return out


def adds_up(counts: Mapping[str, int]) -> bool:
    """The categories of a coverage add up to the printed numbers found."""
    return sum(int(counts[c]) for c in COVERAGE) == int(counts["printed numbers found"])


def current_fates(ledger: pd.DataFrame) -> pd.DataFrame:
    """The fates of the committed census for a collected ``ledger`` and the shipped datasets'
    declared inputs (what :data:`FATES_CSV` must hold for the committed notebooks)."""
    from kinesthetic.ledger import collect

    return assign(_census.read_census(), ledger, collect.shipped_dataset_inputs())


def main() -> int:
    """Rewrite :data:`FATES_CSV` from the committed census and notebooks; print the coverage and
    what is wrong (exit status 1 then)."""
    from kinesthetic.ledger import collect

    numbers = _census.read_census()
    ledger = collect.collect(collect.committed_notebooks(), run="committed")
    fates = current_fates(ledger)
    fates.to_csv(FATES_CSV, index=False, lineterminator="\n")
    bad = (
        problems(numbers, fates)
        + ledger_problems(fates, ledger, collect.shipped_dataset_inputs())
        + [
            f"{k}: a published number no census row names (explain it in census_hand.NOT_IN_CENSUS)"
            for k in unexplained_entries(fates)
        ]
    )
    print(f"{_census.CENSUS_CSV.name}: {len(numbers)} printed numbers; {FATES_CSV.name} written")
    if not bad:
        print(", ".join(f"{k}: {v}" for k, v in coverage(fates, ledger).items()))
    for b in bad:
        print("  ", b)
    return 1 if bad else 0
