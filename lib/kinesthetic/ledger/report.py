"""A notebook's outputs (results, figures, tables), and the closing table of checks against the dissertation.

Every output is written whole or not at all (:mod:`kinesthetic.io.results`).

A closing table holds only checks (:func:`check`, :func:`claim`): a value computed from data, or
from printed inputs by an independent path, against a printed one, with the tolerance that
:mod:`kinesthetic.ledger.paper` decided for it. What a simulation was built from is listed apart
(:func:`inputs_table`). :func:`show_ledger` displays both and carries them, machine-readable,
in the notebook's output for the repository's ledger (:mod:`kinesthetic.ledger.collect`).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from kinesthetic import style
from kinesthetic.io.results import atomic_path, to_jsonable, write_json
from kinesthetic.ledger import paper as _paper
from kinesthetic.paths import output_dir, resolve

STATUS_OK = "reproduced"
STATUS_DIFFERS = "DIFFERS"
STATUS_PRINTING_ERROR = "printing error shown"
STATUS_NO_ERROR = "NO DISCREPANCY"
STATUS_INPUT = "used as printed"
STATUS_CALIBRATED = "calibrated to it"
ROW_KINDS = ("match", "printing_error", "input", "calibrated")
#: the kinds of evidence a check row is (the ledger counts rows per status and evidence)
EVIDENCE = {
    "computed": "independent computation from printed inputs (errata, stability, reductions)",
    "recovered": "recovered from data simulated with the printed value (a pipeline check)",
    "calibrated": "an unpublished model parameter was chosen so that this comes out",
    "physics": "reproduced from simulated physics that was not tuned to it",
}
#: evidence kinds a row may carry when its key is also an input of the data behind it: a printed
#: value the simulation was built from can only be read back (``recovered``), or recomputed from
#: printed inputs (``computed``, which uses no simulated data)
EVIDENCE_FOR_AN_INPUT = ("recovered", "computed")
#: a tolerance wider than this share of |printed| needs an explicit reason (``Tolerance.wide``)
WIDE_TOLERANCE = 0.5
CLAIM_HOLDS = "holds"
CLAIM_FAILS = "does not hold"
#: the MIME type under which show_ledger stores its tables in a notebook's outputs
LEDGER_MIME = "application/vnd.kinesthetic.ledger+json"


def write_results(processed_dir: str | os.PathLike, stem: str, data: Mapping) -> Path:
    """Write a notebook's results file ``<processed_dir>/<stem>.json`` atomically."""
    return write_json(output_dir(processed_dir) / f"{stem}.json", data)


def save_figure(fig, figures_dir: str | os.PathLike, name: str) -> Path:
    """Save ``fig`` as ``<figures_dir>/<name>.png`` atomically and return the path; in a notebook
    (full mode) also show it, from the same draw (:func:`kinesthetic.style.render`)."""
    path = output_dir(figures_dir) / f"{name}.png"
    png, shown = style.render(fig)
    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(png)
    if shown is not None:
        style.show_inline(fig, shown)
    return path


def compare(
    quantity: str,
    paper: float,
    reproduced: float,
    tol: float,
    *,
    rel: bool = False,
    kind: str = "match",
    source: str = "",
    note: str = "",
) -> dict:
    """One row of the closing table.

    Args:
        quantity: what is compared, with its unit.
        paper: the value printed in the dissertation.
        reproduced: the value this repository computes.
        tol: accepted |reproduced − paper| (absolute, or relative to |paper| if ``rel``).
        kind: ``"match"`` — the reproduction should agree within ``tol``;
            ``"printing_error"`` — the printed value is wrong and the row shows that the correct
            computation differs from it by more than ``tol``; ``note`` must give that computation,
            and a missing or non-finite reproduced value makes the row DIFFERS, not a printing error;
            ``"input"`` — a printed parameter the simulation uses (the row checks it was used);
            ``"calibrated"`` — an unpublished model parameter was chosen so that this number
            comes out (agreement is by construction, not a prediction; say which in ``note``).
        source: equation/figure of the dissertation.
        note: why the values differ, or what the row shows.
    Returns:
        dict with quantity, source, dissertation, reproduced, tolerance, status, note.
    """
    if kind not in ROW_KINDS:
        raise ValueError(f"compare(kind={kind!r}): expected one of {ROW_KINDS}")
    if not tol >= 0:
        raise ValueError(f"compare(tol={tol!r}) for {quantity!r}: expected a tolerance >= 0")
    if kind == "printing_error" and not note:
        raise ValueError(
            f"compare({quantity!r}, kind='printing_error'): the note must give the computation "
            "that shows the printed value is wrong"
        )
    computed = reproduced is not None and math.isfinite(float(reproduced))
    diff = abs(float(reproduced) - float(paper)) if computed else math.inf
    limit = tol * abs(float(paper)) if rel else tol
    within = diff <= limit
    if kind == "printing_error":
        # a printing error needs a computed value that differs; no value (None, NaN) is no evidence
        status = (
            STATUS_DIFFERS
            if not computed
            else (STATUS_PRINTING_ERROR if not within else STATUS_NO_ERROR)
        )
    elif not within:
        status = STATUS_DIFFERS
    else:
        status = {"match": STATUS_OK, "input": STATUS_INPUT, "calibrated": STATUS_CALIBRATED}[kind]
    return {
        "quantity": quantity,
        "source": source,
        "dissertation": paper,
        "reproduced": None if reproduced is None else float(reproduced),
        "tolerance": f"±{tol:g}" + (" (rel.)" if rel else ""),
        "status": status,
        "note": note,
    }


def _printed(key: str, item: int | None) -> Any:
    printed = _paper.value(key)
    if item is None:
        return printed
    if not isinstance(printed, (list, tuple)) or not -len(printed) <= item < len(printed):
        raise ValueError(
            f"check({key!r}, item={item!r}): the printed value {printed!r} has no such item"
        )
    return printed[item]


def _require_evidence(evidence: str, key: str) -> None:
    if evidence not in EVIDENCE:
        raise ValueError(
            f"check({key!r}, evidence={evidence!r}): expected one of {sorted(EVIDENCE)}"
        )


def check(
    quantity: str,
    key: str,
    reproduced: float | None,
    *,
    evidence: str,
    item: int | None = None,
    printing_error: bool = False,
    note: str = "",
    not_read_back: str = "",
) -> dict:
    """One check row: ``reproduced`` against the printed ``paper.value(key)`` (``[item]``).

    The tolerance is the one :mod:`kinesthetic.ledger.paper` decided for ``key``, with its reason.
    ``evidence`` is one of :data:`EVIDENCE`; ``"calibrated"`` rows agree by construction.
    ``printing_error=True``: the printed value is wrong and ``reproduced`` is the computation
    that shows it (``note`` gives that computation in one line); the row is "printing error
    shown" only when the two differ beyond the tolerance, DIFFERS when nothing was computed.

    Rules (each refuses a row that would overstate its evidence):

    - evidence ``calibrated`` never gives status "reproduced" (it gives "calibrated to it");
    - a tolerance wider than :data:`WIDE_TOLERANCE` of |printed| needs ``Tolerance.wide``, its
      reason, which the row carries (``tolerance_wide``) and LEDGER.md lists;
    - ``not_read_back``: when ``key`` is also an input of the data (the notebook's inputs table or a
      dataset's declared inputs, see :func:`show_ledger`), a ``physics`` or ``calibrated`` row is
      refused unless this says why the checked quantity does not depend on that input.
    """
    _require_evidence(evidence, key)
    if printing_error and evidence == "calibrated":
        raise ValueError(f"check({key!r}): a calibrated value cannot show a printing error")
    tol = _paper.tolerance(key)
    printed = _printed(key, item)
    limit = tol.tol * abs(float(printed)) if tol.rel else tol.tol
    if limit > WIDE_TOLERANCE * abs(float(printed)) and not tol.wide:
        raise ValueError(
            f"check({key!r}): the tolerance ±{limit:g} is wider than {WIDE_TOLERANCE:.0%} of the "
            f"printed {printed!r}; give paper.Tolerance(wide=...) the reason it cannot be tighter"
        )
    kind = (
        "printing_error"
        if printing_error
        else ("calibrated" if evidence == "calibrated" else "match")
    )
    row = compare(
        quantity,
        printed,
        reproduced,
        tol.tol,
        rel=tol.rel,
        kind=kind,
        source=_paper.PAPER[key].source,
        note=note,
    )
    name = key if item is None else f"{key}[{item}]"
    return _verified(
        {
            **row,
            "key": name,
            "evidence": evidence,
            "tolerance_why": tol.why,
            "tolerance_wide": tol.wide if limit > WIDE_TOLERANCE * abs(float(printed)) else "",
            "not_read_back": not_read_back,
        }
    )


def claim(
    quantity: str,
    key: str,
    holds: bool,
    *,
    evidence: str,
    note: str,
    printing_error: bool = False,
    not_read_back: str = "",
) -> dict:
    """One check row for a qualitative claim of the text (``paper.value(key)`` is the statement).

    ``holds`` must be computed from data; ``note`` says how (what was measured, against what).
    A claim that does not hold DIFFERS, with ``note`` as its reason. Evidence ``calibrated``: a claim
    that holds is "calibrated to it", never "reproduced". ``printing_error=True``: the statement
    fails on the printed numbers because of how they were printed (rounding, a sign); the row is
    "printing error shown" when it fails, "NO DISCREPANCY" when it holds (``note`` gives the
    computation). ``not_read_back`` as in :func:`check`.
    """
    _require_evidence(evidence, key)
    if not note:
        raise ValueError(f"claim({key!r}): the note must say what was measured")
    if printing_error and evidence == "calibrated":
        raise ValueError(f"claim({key!r}): a calibrated statement cannot show a printing error")
    if printing_error:
        status = STATUS_NO_ERROR if bool(holds) else STATUS_PRINTING_ERROR
    elif not bool(holds):
        status = STATUS_DIFFERS
    else:
        status = STATUS_CALIBRATED if evidence == "calibrated" else STATUS_OK
    return _verified(
        {
            "quantity": quantity,
            "source": _paper.PAPER[key].source,
            "dissertation": _paper.value(key),
            "reproduced": CLAIM_HOLDS if bool(holds) else CLAIM_FAILS,
            "tolerance": "—",
            "status": status,
            "note": note,
            "key": key,
            "evidence": evidence,
            "tolerance_why": "a statement: it holds or it does not",
            "tolerance_wide": "",
            "not_read_back": not_read_back,
        }
    )


def base_key(key: str) -> str:
    """The paper key of a row's key ("ch6.valve_wheel_m[1]" → "ch6.valve_wheel_m")."""
    return str(key).split("[", 1)[0]


def text_of(value: Any) -> str:
    """A row's text field, "" for a missing one (None, NaN from a frame)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return str(value).strip()


def _verified(row: Mapping) -> dict:
    """``row`` if it passes the rules that do not need the inputs; ValueError naming it otherwise."""
    if row.get("evidence") == "calibrated" and row.get("status") == STATUS_OK:
        raise ValueError(
            f"{row.get('key')!r} ({row.get('quantity')!r}): evidence 'calibrated' cannot be status "
            f"{STATUS_OK!r} — an unpublished parameter was chosen so that it comes out"
        )
    return dict(row)


def verify_rows(rows: Iterable[Mapping], inputs: Iterable[str] = ()) -> None:
    """Refuse rows that break the ledger's rules (ValueError naming each row).

    ``inputs``: the paper keys the data behind the rows were built from. A row of evidence
    ``physics`` or ``calibrated`` whose key is among them would be reading its input back: it must be
    ``recovered`` (or ``computed``), or say in ``not_read_back`` why it does not depend on it.
    Also: ``calibrated`` rows are never "reproduced"; a row's quantity is not given twice for a key.
    """
    inputs = set(inputs)
    bad, seen = [], set()
    for row in rows:
        key, evidence = row.get("key"), row.get("evidence")
        if key is None:
            continue
        try:
            _verified(row)
        except ValueError as exc:
            bad.append(str(exc))
        if (
            base_key(key) in inputs
            and evidence not in EVIDENCE_FOR_AN_INPUT
            and not text_of(row.get("not_read_back"))
        ):
            bad.append(
                f"{key!r} ({row.get('quantity')!r}): the data behind it were built from the printed "
                f"{base_key(key)!r} (an input), so evidence {evidence!r} reads it back — make it "
                "'recovered', or give not_read_back the reason it does not depend on that input"
            )
        if (key, row.get("quantity")) in seen:
            bad.append(f"{key!r}: the row {row.get('quantity')!r} is given twice")
        seen.add((key, row.get("quantity")))
    if bad:
        raise ValueError("ledger rules broken:\n- " + "\n- ".join(bad))


CHECK_COLUMNS = [
    "quantity",
    "source",
    "dissertation",
    "reproduced",
    "tolerance",
    "status",
    "evidence",
    "note",
]
LEDGER_COLUMNS = [*CHECK_COLUMNS, "key", "tolerance_why", "tolerance_wide", "not_read_back"]


def closing_table(rows: Iterable[Mapping]) -> pd.DataFrame:
    """The closing table of a notebook: one row per check (:func:`check`, :func:`claim`)."""
    rows = list(rows)
    cols = LEDGER_COLUMNS if any("key" in r for r in rows) else CHECK_COLUMNS[:-2] + ["note"]
    return pd.DataFrame(rows, columns=cols)


def inputs_table(keys: Iterable[str]) -> pd.DataFrame:
    """The printed values a simulation or an analysis was built from: key, value, source, note."""
    rows = []
    for key in keys:
        entry = _paper.PAPER.get(key)
        if entry is None:
            raise KeyError(f"inputs_table: no published number {key!r} in kinesthetic.ledger.paper")
        rows.append({"key": key, "value": entry.value, "source": entry.source, "note": entry.note})
    return pd.DataFrame(rows, columns=["key", "value", "source", "note"])


class Ledger:
    """A notebook's closing table, with its inputs collapsed below, as one display.

    The rich output is an HTML table plus a ``<details>`` block for the inputs; the same rows go
    under :data:`LEDGER_MIME`, which :mod:`kinesthetic.ledger.collect` collects.
    """

    def __init__(
        self,
        notebook: str,
        title: str,
        checks: pd.DataFrame,
        inputs: pd.DataFrame | None,
        datasets: Iterable[str | os.PathLike] = (),
    ):
        self.notebook, self.title, self.checks = notebook, title, checks
        self.inputs = inputs if inputs is not None else inputs_table([])
        self.datasets = [Path(str(d)).name for d in datasets if d]
        self.dataset_inputs = sorted({k for d in datasets if d for k in dataset_inputs(d)})
        verify_rows(
            self.checks.to_dict(orient="records"),
            set(self.inputs["key"]) | set(self.dataset_inputs),
        )

    def _payload(self) -> dict:
        return to_jsonable(
            {
                "notebook": self.notebook,
                "table": self.title,
                "checks": self.checks.to_dict(orient="records"),
                "inputs": self.inputs.to_dict(orient="records"),
                "datasets": self.datasets,
                "dataset_inputs": self.dataset_inputs,
            }
        )

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        shown = self.checks[[c for c in CHECK_COLUMNS if c in self.checks.columns]]
        html = f"<h4>{self.title}</h4>" + shown.to_html(index=False)
        text = f"{self.title}\n{shown.to_string(index=False)}"
        if len(self.inputs):
            html += (
                f"<details><summary>Inputs: {len(self.inputs)} printed values this notebook's "
                f"data or analysis were built from (used as printed, not checks)</summary>"
                f"{self.inputs.to_html(index=False)}</details>"
            )
            text += f"\n\nInputs ({len(self.inputs)} values used as printed):\n{self.inputs.to_string(index=False)}"
        return {"text/plain": text, "text/html": html, LEDGER_MIME: self._payload()}


def dataset_inputs(raw_dir: str | os.PathLike) -> tuple[str, ...]:
    """The paper keys a dataset was simulated from, as its ``setup.json`` declares them
    (``extra.paper_inputs``, written by the virtual lab's generator); () when it declares none
    (a recorded finger, or a folder without setup.json)."""
    path = resolve(raw_dir) / "setup.json"
    if not path.is_file():
        return ()
    declared = json.loads(path.read_text(encoding="utf-8")).get("extra", {}).get("paper_inputs", [])
    if not isinstance(declared, list) or not all(isinstance(k, str) for k in declared):
        raise ValueError(
            f"{path}: extra.paper_inputs must be a list of paper keys, got {declared!r}"
        )
    unknown = [k for k in declared if k not in _paper.PAPER]
    if unknown:
        raise ValueError(f"{path}: extra.paper_inputs names unknown paper keys {unknown}")
    return tuple(declared)


def show_ledger(
    notebook: str,
    title: str,
    checks: pd.DataFrame,
    inputs: pd.DataFrame | None = None,
    datasets: Iterable[str | os.PathLike] = (),
) -> Ledger:
    """Display ``checks`` (from :func:`closing_table`) and ``inputs`` (from :func:`inputs_table`)
    as the notebook's ledger entry named ``title``; make it the last expression of the cell.

    ``datasets``: the data folders the checks were computed from; their declared inputs
    (:func:`dataset_inputs`) and ``inputs`` are the printed values the rows may not read back as
    ``physics`` or ``calibrated`` (:func:`verify_rows` raises)."""
    return Ledger(notebook, title, checks, inputs, datasets)


def all_reproduced(table: pd.DataFrame) -> bool:
    """True when no row DIFFERS or misses its printing error (for assert cells)."""
    return bool(
        table["status"]
        .isin([STATUS_OK, STATUS_PRINTING_ERROR, STATUS_INPUT, STATUS_CALIBRATED])
        .all()
    )
