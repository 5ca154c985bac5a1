"""The part the two run contracts share (``runs`` and ``error_runs``): samples + a meta table.

:class:`RunTable` holds the validated samples and the meta table indexed by run, with the one
``select`` of both contracts; the functions check what both loaders check.

Dissertation: §5.3, §6.4–§6.5, §7.5 (the closed-loop experiments these files record).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd

from kinesthetic.io._validate import DataError, require_step, require_uniform_time
from kinesthetic.io.setup import Setup
from kinesthetic.io.tasks import ALIASES
from kinesthetic.io.time_stamps import check_time_units

TRUE_TEXT = frozenset({"1", "true", "True", "TRUE", "1.0"})
FALSE_TEXT = frozenset({"0", "false", "False", "FALSE", "0.0"})


@dataclass
class RunTable:
    """Validated samples of many runs and their meta table (one row per run, indexed by run).

    Attributes:
        samples: every sample row (flags such as contact_truth as bool).
        meta: the meta table, indexed by ``run``.
    """

    samples: pd.DataFrame
    meta: pd.DataFrame
    META_FILE: ClassVar[str] = "runs_meta"  #: the meta table's file stem, named in errors

    @property
    def has_contact_truth(self) -> bool:
        """True when the samples carry ``contact_truth`` (a simulator or force sensor knows it)."""
        return "contact_truth" in self.samples.columns

    def select(self, **criteria) -> list:
        """Runs whose meta columns equal the given values, e.g. ``select(task="free_motion")``
        (a task alias such as ``"free"`` selects its canonical task, :mod:`kinesthetic.io.tasks`).

        Raises:
            KeyError: a criterion names no meta column (the message lists the columns).
        """
        m = self.meta
        for col, val in criteria.items():
            if col not in m.columns:
                raise KeyError(
                    f"{self.META_FILE} has no column {col!r}; columns: {list(m.columns)}"
                )
            if col == "task":
                val = ALIASES.get(val, val)
            m = m[m[col] == val]
        return m.index.tolist()


def parse_bool(df: pd.DataFrame, col: str, path: Path) -> pd.Series:
    """``df[col]`` as bool from 0/1 or True/False text; DataError naming the first bad row."""
    text = df[col].astype(str).str.strip()
    bad = ~text.isin(TRUE_TEXT | FALSE_TEXT)
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        raise DataError(
            f"{path}: column {col!r} has {text.iloc[row]!r} at data row {row + 1}; "
            f"expected 0/1 or True/False"
        )
    return text.isin(TRUE_TEXT)


def numeric_or_empty(meta: pd.DataFrame, col: str, path: Path, expected: str) -> None:
    """Convert meta[col] in place to float64 (empty text → NaN); DataError naming the bad row."""
    text = meta[col].astype(str).str.strip()
    values = pd.to_numeric(text.where(text != "", None), errors="coerce")
    bad = values.isna() & (text != "")
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        raise DataError(
            f"{path}: column {col!r} has a non-numeric value {text.iloc[row]!r} at data row "
            f"{row + 1} (expected {expected})"
        )
    meta[col] = values.astype("float64")


def check_runs(
    samples: pd.DataFrame,
    meta: pd.DataFrame,
    s_path: Path,
    m_path: Path,
    setup: Setup | None = None,
) -> None:
    """One meta row per run, the same runs in both files, uniform increasing t_s within each run,
    in seconds (:func:`kinesthetic.io.time_stamps.check_time_units`) and, when ``setup`` declares
    a sample time — the ``h_s`` of the controller a run's ``controller`` column names, else the
    top-level ``h_s`` —, at that step or a whole multiple of it. Errors name the file's data rows."""

    def name(run) -> str:
        return repr(run) if isinstance(run, str) else str(int(run))

    dup = meta["run"][meta["run"].duplicated()]
    if len(dup):
        raise DataError(f"{m_path}: run {name(dup.iloc[0])} appears twice")
    runs_s, runs_m = set(samples["run"]), set(meta["run"])
    if runs_s - runs_m:
        raise DataError(
            f"{s_path}: run {name(sorted(runs_s - runs_m)[0])} has no row in {m_path.name}"
        )
    if runs_m - runs_s:
        raise DataError(
            f"{m_path}: run {name(sorted(runs_m - runs_s)[0])} has no samples in {s_path.name}"
        )
    controller_of = (
        dict(zip(meta["run"], meta["controller"].astype(str), strict=True))
        if "controller" in meta.columns
        else {}
    )
    for run, grp in samples.groupby("run", sort=False):
        where = f"{s_path} (run {name(run)})"
        t = grp["t_s"].to_numpy()
        try:
            check_time_units(t, f"{where}: column 't_s'")
        except ValueError as exc:
            raise DataError(str(exc)) from None
        h = require_uniform_time(t, where, rows=grp.index.to_numpy() + 1)
        if setup is not None:
            label = controller_of.get(run, "")
            declared = setup.controllers.get(label, {}).get("h_s", setup.h_s)
            source = f"controller {label!r} h_s" if label in setup.controllers else "h_s"
            require_step(h, declared, where, source)
