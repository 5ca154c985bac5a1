"""The repository's ledger: every notebook's closing table and inputs, from executed notebooks.

:func:`kinesthetic.ledger.report.show_ledger` stores each table in the notebook's output under
:data:`kinesthetic.ledger.report.LEDGER_MIME`. :func:`collect` reads them back from ``.ipynb`` files
(the committed notebooks, or a run command's executed ones) into one frame;
:func:`markdown` writes ``LEDGER.md``: per chapter, the count of checks per status and kind of
evidence, each printing error with its computation and each DIFFERS row with its reason.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import nbformat
import pandas as pd

from kinesthetic.ledger import report
from kinesthetic.paths import ROOT

#: columns of ledger.csv: where a row comes from, then the closing-table columns
COLUMNS = ["run", "notebook", "table", "part", "chapter", *report.LEDGER_COLUMNS]
CHAPTERS = {
    "ch3": "Chapter 3",
    "ch4": "Chapter 4",
    "ch5": "Chapter 5",
    "ch6": "Chapter 6",
    "ch7": "Chapter 7",
}
INTRO = """\
# Ledger of the reproduction

Generated from the committed notebooks' closing tables by `make ledger`
(`python -m kinesthetic ledger`); `tests/test_ledger.py` fails when it is stale. Do not edit.

All data behind these rows are simulated by the virtual lab, not recorded: a row says the
repository's computation agrees with a printed number, not that a physical finger did. Rows of
evidence `recovered` and `calibrated` agree by construction (the simulation was built from, or
tuned to, the printed value) and check the pipeline; `computed` rows recompute a printed result
from printed inputs by an independent path; `physics` rows come from a simulated physics that
was not tuned to them.
"""


def _chapter(key: str) -> str:
    """The chapter a key belongs to ("ch6.dcgain" → "ch6"); keys of no chapter go to "other"."""
    prefix = key.split(".", 1)[0] if isinstance(key, str) else ""
    return prefix if prefix in CHAPTERS else "other"


def tables_of(path: str | Path) -> list[dict]:
    """The ledger payloads a notebook's outputs hold, in cell order."""
    nb = nbformat.read(path, as_version=4)
    found = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if report.LEDGER_MIME in data:
                found.append(data[report.LEDGER_MIME])
    return found


def collect(paths: Iterable[str | Path], run: str = "") -> pd.DataFrame:
    """One row per check and per input of every ledger table in the notebooks ``paths``."""
    rows = []
    for path in paths:
        for table in tables_of(path):
            base = {"run": run, "notebook": table["notebook"], "table": table["table"]}
            for row in table["checks"]:
                rows.append({**base, "part": "check", "chapter": _chapter(row.get("key")), **row})
            for row in table["inputs"]:
                rows.append(
                    {
                        **base,
                        "part": "input",
                        "chapter": _chapter(row["key"]),
                        "key": row["key"],
                        "dissertation": row["value"],
                        "source": row["source"],
                        "note": row["note"],
                        "status": report.STATUS_INPUT,
                    }
                )
    return pd.DataFrame(rows, columns=COLUMNS)


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def markdown(ledger: pd.DataFrame) -> str:
    """``LEDGER.md`` for a collected ledger (see the module docstring)."""
    lines = [INTRO]
    checks = ledger[ledger["part"] == "check"]
    inputs = ledger[ledger["part"] == "input"]
    lines.append(
        f"{len(checks)} checks and {len(inputs)} inputs used as printed, in "
        f"{ledger['notebook'].nunique()} notebooks.\n"
    )
    for chapter, title in [*CHAPTERS.items(), ("other", "Other")]:
        rows = checks[checks["chapter"] == chapter]
        n_inputs = int((inputs["chapter"] == chapter).sum())
        if rows.empty and not n_inputs:
            continue
        lines.append(f"## {title}\n")
        if not rows.empty:
            counts = pd.crosstab(
                rows["status"], rows["evidence"], margins=True, margins_name="total"
            )
            head = "| status | " + " | ".join(counts.columns) + " |"
            lines += [head, "|" + "---|" * (len(counts.columns) + 1)]
            lines += [
                f"| {s} | " + " | ".join(str(int(v)) for v in counts.loc[s]) + " |"
                for s in counts.index
            ]
            lines.append("")
        lines.append(f"Inputs used as printed (not checks): {n_inputs}.\n")
        for status, heading in [
            (report.STATUS_PRINTING_ERROR, "Printing errors, with the computation"),
            (report.STATUS_DIFFERS, "DIFFERS, with the reason"),
        ]:
            sel = rows[rows["status"] == status]
            if sel.empty:
                continue
            lines.append(f"{heading}:\n")
            for _, r in sel.iterrows():
                lines.append(
                    f"- {r['notebook']} · {r['source']} · {r['quantity']}: printed "
                    f"{_fmt(r['dissertation'])}, here {_fmt(r['reproduced'])} — {r['note']}"
                )
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def committed_notebooks() -> list[Path]:
    """The repository's notebooks, in order."""
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
