"""The sensitivity verdict of each physics row (issue 25 item 5), read from ``data/sensitivity/``.

:mod:`kinesthetic.run.sensitivity` writes, per studied dataset, one row per sample and physics
key: the row's status on the sample and on the shipped dataset. A key **holds** when every
sample's status equals the shipped one, and is **fragile** otherwise.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from kinesthetic.paths import ROOT

__all__ = ["COLUMNS", "SENSITIVITY_DIR", "verdicts", "read_verdicts", "markdown"]

COLUMNS = ["dataset", "sample", "parameters", "key", "notebook", "status", "nominal_status"]
SENSITIVITY_DIR = ROOT / "data" / "sensitivity"


def verdicts(table: pd.DataFrame) -> pd.DataFrame:
    """Per (dataset, notebook, key): samples, samples whose status equals the shipped one, fragile."""
    missing = sorted(set(COLUMNS) - set(table.columns))
    if missing:
        raise ValueError(f"sensitivity table: missing column(s) {missing}")
    same = table.status == table.nominal_status
    g = same.groupby([table.dataset, table.notebook, table.key])
    out = pd.DataFrame({"samples": g.size(), "holds": g.sum().astype(int)})
    out["fragile"] = out.holds < out.samples
    return out.reset_index()


def read_verdicts(folder: Path = SENSITIVITY_DIR) -> pd.DataFrame:
    """The verdicts of every ``<dataset>.csv`` in ``folder`` (none: an empty table)."""
    tables = [
        pd.read_csv(p, dtype={"notebook": str, "key": str, "status": str, "nominal_status": str})
        for p in sorted(Path(folder).glob("*.csv"))
    ]
    if not tables:
        return pd.DataFrame(columns=["dataset", "notebook", "key", "samples", "holds", "fragile"])
    return verdicts(pd.concat(tables, ignore_index=True))


def markdown(physics: pd.DataFrame, v: pd.DataFrame, spread: str = "±20 %") -> str:
    """The LEDGER.md section: every physics (notebook, key) of the ledger with its verdict, or
    "not studied" when no study has covered it yet."""
    keys = physics[["notebook", "key"]].drop_duplicates().sort_values(["notebook", "key"])
    if keys.empty:
        return ""
    by_key = {(r.notebook, r.key): r for r in v.itertuples()}
    n_studied = sum(k in by_key for k in keys.itertuples(index=False, name=None))
    n_fragile = sum(
        bool(by_key[k].fragile) for k in keys.itertuples(index=False, name=None) if k in by_key
    )
    lines = [
        "## Sensitivity of the physics rows",
        "",
        f"Unpublished simulator parameters varied together over {spread} of their shipped values "
        "(Latin hypercube, seeded; `python -m kinesthetic sensitivity DATASET`, chain in smoke "
        "sizes). A key is fragile when its status on some sample differs from the shipped "
        f"dataset's. {len(keys)} physics keys: {n_studied} studied, {n_fragile} fragile.",
        "",
        "| notebook | key | samples holding | verdict |",
        "|---|---|---|---|",
    ]
    for k in keys.itertuples(index=False, name=None):
        r = by_key.get(k)
        if r is None:
            lines.append(f"| {k[0]} | `{k[1]}` | — | not studied |")
        else:
            verdict = "**fragile**" if r.fragile else "holds"
            lines.append(f"| {k[0]} | `{k[1]}` | {r.holds}/{r.samples} ({r.dataset}) | {verdict} |")
    return "\n".join(lines) + "\n"
