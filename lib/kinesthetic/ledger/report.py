"""A notebook's outputs (results, figures, tables), and the closing table of checks against the dissertation.

Every output is written whole or not at all (:mod:`kinesthetic.io.results`).

A closing table holds only checks (:func:`check`, :func:`claim`): a value computed from data, or
from printed inputs by an independent path, against a printed one, with the tolerance that
:mod:`kinesthetic.ledger.paper` decided for it. What a simulation was built from is listed apart
(:func:`inputs_table`). :func:`show_ledger` displays both and carries them, machine-readable,
in the notebook's output for the repository's ledger (:mod:`kinesthetic.ledger.collect`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from kinesthetic.io.results import atomic_path, to_jsonable, write_json
from kinesthetic.ledger import paper as _paper
from kinesthetic.paths import output_dir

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
CLAIM_HOLDS = "holds"
CLAIM_FAILS = "does not hold"
#: the MIME type under which show_ledger stores its tables in a notebook's outputs
LEDGER_MIME = "application/vnd.kinesthetic.ledger+json"


def write_results(processed_dir: str | os.PathLike, stem: str, data: Mapping) -> Path:
    """Write a notebook's results file ``<processed_dir>/<stem>.json`` atomically."""
    return write_json(output_dir(processed_dir) / f"{stem}.json", data)


def save_figure(fig, figures_dir: str | os.PathLike, name: str) -> Path:
    """Save ``fig`` as ``<figures_dir>/<name>.png`` atomically and return the path."""
    path = output_dir(figures_dir) / f"{name}.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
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
) -> dict:
    """One check row: ``reproduced`` against the printed ``paper.value(key)`` (``[item]``).

    The tolerance is the one :mod:`kinesthetic.ledger.paper` decided for ``key``, with its reason.
    ``evidence`` is one of :data:`EVIDENCE`; ``"calibrated"`` rows agree by construction.
    ``printing_error=True``: the printed value is wrong and ``reproduced`` is the computation
    that shows it (``note`` gives that computation in one line); the row is "printing error
    shown" only when the two differ beyond the tolerance, DIFFERS when nothing was computed.
    """
    _require_evidence(evidence, key)
    if printing_error and evidence == "calibrated":
        raise ValueError(f"check({key!r}): a calibrated value cannot show a printing error")
    tol = _paper.tolerance(key)
    kind = (
        "printing_error"
        if printing_error
        else ("calibrated" if evidence == "calibrated" else "match")
    )
    row = compare(
        quantity,
        _printed(key, item),
        reproduced,
        tol.tol,
        rel=tol.rel,
        kind=kind,
        source=_paper.PAPER[key].source,
        note=note,
    )
    name = key if item is None else f"{key}[{item}]"
    return {**row, "key": name, "evidence": evidence, "tolerance_why": tol.why}


def claim(quantity: str, key: str, holds: bool, *, evidence: str, note: str) -> dict:
    """One check row for a qualitative claim of the text (``paper.value(key)`` is the statement).

    ``holds`` must be computed from data; ``note`` says how (what was measured, against what).
    A claim that does not hold DIFFERS, with ``note`` as its reason.
    """
    _require_evidence(evidence, key)
    if not note:
        raise ValueError(f"claim({key!r}): the note must say what was measured")
    return {
        "quantity": quantity,
        "source": _paper.PAPER[key].source,
        "dissertation": _paper.value(key),
        "reproduced": CLAIM_HOLDS if bool(holds) else CLAIM_FAILS,
        "tolerance": "—",
        "status": STATUS_OK if bool(holds) else STATUS_DIFFERS,
        "note": note,
        "key": key,
        "evidence": evidence,
        "tolerance_why": "a statement: it holds or it does not",
    }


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
LEDGER_COLUMNS = [*CHECK_COLUMNS, "key", "tolerance_why"]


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
        self, notebook: str, title: str, checks: pd.DataFrame, inputs: pd.DataFrame | None
    ):
        self.notebook, self.title, self.checks = notebook, title, checks
        self.inputs = inputs if inputs is not None else inputs_table([])

    def _payload(self) -> dict:
        return to_jsonable(
            {
                "notebook": self.notebook,
                "table": self.title,
                "checks": self.checks.to_dict(orient="records"),
                "inputs": self.inputs.to_dict(orient="records"),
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


def show_ledger(
    notebook: str, title: str, checks: pd.DataFrame, inputs: pd.DataFrame | None = None
) -> Ledger:
    """Display ``checks`` (from :func:`closing_table`) and ``inputs`` (from :func:`inputs_table`)
    as the notebook's ledger entry named ``title``; make it the last expression of the cell."""
    return Ledger(notebook, title, checks, inputs)


def all_reproduced(table: pd.DataFrame) -> bool:
    """True when no row DIFFERS or misses its printing error (for assert cells)."""
    return bool(
        table["status"]
        .isin([STATUS_OK, STATUS_PRINTING_ERROR, STATUS_INPUT, STATUS_CALIBRATED])
        .all()
    )
