"""Compact error records of many runs: ``error_runs.csv`` + ``error_runs_meta.csv``.

For false-alarm and detection-delay estimates a detector only needs the reference and the
tracking error of each run, so many runs are stored as

``error_runs.csv``: run (integer id), t_s (s), ref, error (= ref − y, sensor unit),
    optional contact_truth (0/1 or True/False: the finger is blocked; only a simulator knows it).
``error_runs_meta.csv``: run, role (``free`` | ``contact``), reference_kind (a kind of
    :mod:`kinesthetic.touch.references`), seed; optional contact_onset_s (s, empty for free runs) and
    any further columns (read as text).

Dissertation: §6.4.2, §7.5.2 (false-alarm rates of the threshold from many free runs).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from kinesthetic.io._table import RunTable, check_runs, numeric_or_empty, parse_bool
from kinesthetic.io._validate import (
    REFERENCE_KINDS,
    DataError,
    read_header,
    read_table,
    require_choice,
    require_no_outliers,
)
from kinesthetic.io.setup import load_setup
from kinesthetic.paths import input_dir

__all__ = ["ErrorRuns", "load_error_runs", "ROLES"]

ROLES = ("free", "contact")
_SAMPLES = {"run": "number", "t_s": "number", "ref": "number", "error": "number"}
_SAMPLES_OPTIONAL = {"contact_truth": "text"}
_META = {"run": "number", "role": "text", "reference_kind": "text", "seed": "number"}


@dataclass
class ErrorRuns(RunTable):
    """Validated error records (:class:`~kinesthetic.io._table.RunTable`: ``select``,
    ``has_contact_truth``; runs are integer ids).

    Attributes:
        samples: the rows of error_runs.csv (run as int, contact_truth as bool).
        meta: error_runs_meta.csv indexed by run (contact_onset_s float, NaN when empty).
    """

    META_FILE: ClassVar[str] = "error_runs_meta"

    def arrays(
        self, runs: list[int], column: str = "error", t_min: float = -np.inf
    ) -> list[np.ndarray]:
        """The ``column`` of each run in ``runs`` for t_s > t_min, as a list of arrays."""
        s = self.samples[self.samples["t_s"] > t_min]
        groups = dict(tuple(s.groupby("run", sort=False)))
        return [groups[r][column].to_numpy() for r in runs]


def load_error_runs(raw_dir: str | os.PathLike) -> ErrorRuns:
    """Read and validate ``<raw_dir>/error_runs.csv`` and ``<raw_dir>/error_runs_meta.csv``.

    Raises:
        FileNotFoundError: raw_dir does not exist (names the parameter).
        DataError: missing/misspelled column, NaN, a non-integer run id, an unknown role or
            reference kind, a non-numeric contact_onset_s, runs without meta (or meta without
            samples), non-increasing or irregular t_s within a run (at the file's data row), t_s
            in milliseconds or at a step other than setup.json ``h_s`` or the run's controller's
            (or a whole multiple), a value of ref or error far outside its column's robust range,
            a file that is empty or not UTF-8.

    Dissertation: §6.4.2, §7.5.2.
    """
    folder = input_dir(raw_dir)
    s_path, m_path = folder / "error_runs.csv", folder / "error_runs_meta.csv"
    samples = read_table(s_path, _SAMPLES, _SAMPLES_OPTIONAL)
    m_header = read_header(m_path)
    meta = read_table(m_path, _META, {c: "text" for c in m_header if c not in _META})
    for df, path in ((samples, s_path), (meta, m_path)):
        bad = df["run"] != np.round(df["run"])
        if bad.any():
            raise DataError(
                f"{path}: column 'run' must hold integer ids; found {df['run'][bad].iloc[0]!r}"
            )
        df["run"] = df["run"].astype(int)
    if "contact_truth" in samples.columns:
        samples["contact_truth"] = parse_bool(samples, "contact_truth", s_path)
    require_choice(meta, "role", list(ROLES), m_path)
    require_choice(meta, "reference_kind", list(REFERENCE_KINDS), m_path)
    if "contact_onset_s" in meta.columns:
        numeric_or_empty(meta, "contact_onset_s", m_path, "a time in s, or empty for free runs")
    check_runs(samples, meta, s_path, m_path, load_setup(folder))
    require_no_outliers(samples, ["ref", "error"], s_path)
    return ErrorRuns(samples=samples, meta=meta.set_index("run", drop=False))
