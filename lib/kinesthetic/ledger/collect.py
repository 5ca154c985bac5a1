"""The repository's ledger: every notebook's closing table and inputs, from executed notebooks.

:func:`kinesthetic.ledger.report.show_ledger` stores each table in the notebook's output under
:data:`kinesthetic.ledger.report.LEDGER_MIME`. :func:`collect` reads them back from ``.ipynb`` files
(the committed notebooks, or a run command's executed ones) into one frame and refuses one that
breaks the ledger's rules (:func:`verify`: a printed number checked in two notebooks, a row reading
back an input of its data as ``physics`` or ``calibrated``, a calibrated row "reproduced");
:func:`markdown` writes ``LEDGER.md``: the coverage of the census of printed numbers
(:mod:`kinesthetic.ledger.census_fates`, :func:`coverage_lines`), the distinct printed numbers per
kind of evidence, then per chapter the count of checks per status and kind of evidence, each
printing error with its computation, each DIFFERS row with its reason, the tolerances wider than
half their value and the rows whose key is an input they do not read back, each with its reason.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import nbformat
import pandas as pd

from kinesthetic.ledger import census, census_fates, report, sensitivity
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


def verify(ledger: pd.DataFrame) -> None:
    """Refuse a collected ledger that breaks the rules (ValueError naming every offending row).

    Per table, :func:`kinesthetic.ledger.report.verify_rows` against the table's inputs and its
    datasets' declared inputs; per run, a printed number (key, with its item) is checked in one
    notebook only — another notebook that uses it cross-references that row instead.
    """
    bad = []
    checks = ledger[ledger["part"] == "check"]
    for (_run, notebook, table), rows in ledger.groupby(["run", "notebook", "table"], sort=False):
        inputs = set(rows.loc[rows["part"] == "input", "key"]) | set(
            rows["dataset_inputs"].dropna().iloc[0] if rows["dataset_inputs"].notna().any() else []
        )
        part = rows[rows["part"] == "check"]
        try:
            report.verify_rows(part.to_dict(orient="records"), inputs)
        except ValueError as exc:
            bad.append(f"{notebook} · {table}: {exc}")
    for (run, key), rows in checks.groupby(["run", "key"], sort=False):
        if rows["notebook"].nunique() > 1:
            bad.append(
                f"{key!r} is checked in notebooks {sorted(rows['notebook'].unique())}"
                f"{f' of run {run!r}' if run else ''}: one row, in one notebook; the others "
                "cross-reference it"
            )
    if bad:
        raise ValueError("the ledger breaks its rules:\n" + "\n".join(bad))


def collect(paths: Iterable[str | Path], run: str = "", *, check: bool = True) -> pd.DataFrame:
    """One row per check and per input of every ledger table in the notebooks ``paths``.

    ``check``: refuse a ledger that breaks the rules (:func:`verify`)."""
    rows = []
    for path in paths:
        for table in tables_of(path):
            base = {
                "run": run,
                "notebook": table["notebook"],
                "table": table["table"],
                "dataset_inputs": table.get("dataset_inputs", []),
            }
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
    ledger = pd.DataFrame(rows, columns=[*COLUMNS, "dataset_inputs"])
    if check:
        verify(ledger)
    return ledger.drop(columns="dataset_inputs")


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _is_statement(value) -> bool:
    return isinstance(value, str)


def headline(ledger: pd.DataFrame) -> pd.DataFrame:
    """Distinct printed numbers and statements checked, per kind of evidence, beside the rows.

    A printed number is a key with its item (``ch6.valve_wheel_m[1]``); checked under two kinds of
    evidence it counts under each, once in the total. A statement of no chapter (``other.``: a
    prediction beyond the paper) is a row, not a printed statement."""
    checks = ledger[ledger["part"] == "check"]
    out = []
    for evidence, rows in [*checks.groupby("evidence", sort=True), ("total", checks)]:
        statement = rows["dissertation"].map(_is_statement)
        printed = statement & (rows["key"].map(_chapter) != "other")
        out.append(
            {
                "evidence": evidence,
                "printed numbers": rows.loc[~statement, "key"].nunique(),
                "printed statements": rows.loc[printed, "key"].nunique(),
                "rows": len(rows),
            }
        )
    return pd.DataFrame(out, columns=["evidence", "printed numbers", "printed statements", "rows"])


#: what each coverage category of :func:`coverage_lines` means
_COVERAGE_WHAT = {
    "checked independently": "a `computed` row recomputes it from printed inputs",
    "checked by physics": "a `physics` row, none `computed`",
    "pipeline checks": "only `recovered` or `calibrated` rows: agreement by construction",
    "inputs only": "a simulation or a computation is built from it; nothing checks it",
    "not checkable": "each with its reason in census_fates.csv (no data, hardware only, …)",
    "check without a ledger row": "its fate names keys no ledger row checks: rerun the census",
}


def coverage_lines(ledger: pd.DataFrame) -> list[str]:
    """The coverage of the census (:mod:`kinesthetic.ledger.census_fates`) by ``ledger``: distinct printed
    numbers of Chapters 3–7 per category, computed from the ledger's rows."""
    numbers = census.read_census()
    fates = census_fates.assign(numbers, ledger, shipped_dataset_inputs())
    counts = census_fates.coverage(fates, ledger)
    found = counts["printed numbers found"]
    lines = [
        "## Coverage of the printed numbers (Chapters 3–7)\n",
        f"The census (`lib/kinesthetic/ledger/census.csv`, `python -m kinesthetic.ledger.census`) "
        f"finds {found} distinct printed numbers ({len(numbers)} prints; a number printed again, or "
        "named by the same paper keys, counts once). Each has one fate "
        "(`census_fates.csv`), counted here under the strongest evidence of its ledger rows:\n",
        "| coverage | printed numbers | what it means |",
        "|---|---|---|",
        f"| printed numbers found | {found} | Chapters 3–7, section and figure numbers aside |",
    ]
    lines += [
        f"| {c} | {counts[c]} | {_COVERAGE_WHAT[c]} |"
        for c in census_fates.COVERAGE
        if counts[c] or c != "check without a ledger row"
    ]
    return [*lines, ""]


def markdown(ledger: pd.DataFrame, verdicts: pd.DataFrame | None = None) -> str:
    """``LEDGER.md`` for a collected ledger (see the module docstring); ``verdicts``: the physics
    rows' sensitivity (default: :func:`kinesthetic.ledger.sensitivity.read_verdicts`)."""
    lines = [INTRO, *coverage_lines(ledger), "## Checks\n"]
    checks = ledger[ledger["part"] == "check"]
    inputs = ledger[ledger["part"] == "input"]
    head = headline(ledger)
    total = head.iloc[-1]
    lines.append(
        f"{int(total['printed numbers'])} distinct printed numbers and "
        f"{int(total['printed statements'])} printed statements checked ({len(checks)} rows); "
        f"{inputs['key'].nunique()} distinct printed values used as inputs ({len(inputs)} rows), in "
        f"{ledger['notebook'].nunique()} notebooks. Per kind of evidence (a number checked under "
        "two kinds counts under each, once in the total):\n"
    )
    lines += [
        "| evidence | printed numbers | printed statements | rows |",
        "|---|---|---|---|",
        *("| " + " | ".join(str(v) for v in r) + " |" for r in head.itertuples(index=False)),
        "",
    ]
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
    for column, heading in [
        (
            "tolerance_wide",
            "## Tolerances wider than half the printed value\n\nEach with the reason it cannot "
            "be tighter (such a check can hardly fail):\n",
        ),
        (
            "not_read_back",
            "## Keys that are inputs of their data, not read back\n\nThe data behind these rows "
            "were built with the printed value of the key; each row says why what it checks does not "
            "depend on that input:\n",
        ),
    ]:
        sel = checks[checks[column].map(report.text_of) != ""] if column in checks else checks[:0]
        if sel.empty:
            continue
        lines.append(heading)
        for _, r in sel.iterrows():
            lines.append(
                f"- {r['notebook']} · {r['key']} · {r['quantity']} ({r['evidence']}, "
                f"{r['tolerance']}): {report.text_of(r[column])}"
            )
        lines.append("")
    physics = checks[checks["evidence"] == "physics"]
    lines.append(
        sensitivity.markdown(physics, sensitivity.read_verdicts() if verdicts is None else verdicts)
    )
    return "\n".join(lines).rstrip() + "\n"


def committed_notebooks() -> list[Path]:
    """The repository's notebooks, in order."""
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def shipped_dataset_inputs() -> set[str]:
    """The paper keys the shipped datasets (``data/raw/*``) declare they were simulated from
    (:func:`kinesthetic.ledger.report.dataset_inputs`)."""
    return {
        key
        for folder in sorted((ROOT / "data" / "raw").glob("*"))
        if folder.is_dir()
        for key in report.dataset_inputs(folder)
    }
