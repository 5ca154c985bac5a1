"""Closed-loop run logs: ``runs.csv`` (one row per sample) + ``runs_meta.csv`` (one row per run).

``runs.csv`` columns (the log of :func:`kinesthetic.control.loop.run_loop` plus ``run``):
    run (text), t_s (s), ref, y, error (= ref − y, sensor unit), p_cmd_kpa and p_meas_kpa —
    or p_cmd and p_meas for a dimensionless input —, mode (text); optional touch (0/1 or
    True/False: the on-board detector's flag; absent: the logger had none, read as all False
    with ``RunSet.has_touch_flag`` False), contact_truth (0/1: ground truth, only a simulator
    or a force sensor knows it),
    contact_force_n (N), x_m, y_m, z_m (m), roll_rad (rad), and any further columns
    (e.g. contact_sensor_kohm).
``runs_meta.csv`` columns: run, task (:mod:`kinesthetic.io.tasks`: read in its canonical name,
    the logged one kept as ``task_logged``), reference_kind (a kind of :mod:`kinesthetic.touch.references`),
    seed; optional period_s, orientation, controller, threshold (numbers, empty when not
    applicable, e.g. no detector) and any further columns (read as text).

Dissertation: §5.3, §6.4–§6.5, §7.5 (the closed-loop experiments these logs record).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pandas as pd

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
from kinesthetic.io.tasks import canonical
from kinesthetic.paths import input_dir

__all__ = ["RunSet", "load_runs", "log_columns"]

_SAMPLES_REQUIRED = {
    "run": "text",
    "t_s": "number",
    "ref": "number",
    "y": "number",
    "error": "number",
    "mode": "text",
}
_SAMPLES_OPTIONAL = {
    "touch": "text",
    "contact_truth": "text",
    "contact_force_n": "number",
    "x_m": "number",
    "y_m": "number",
    "z_m": "number",
    "roll_rad": "number",
    "contact_sensor_kohm": "number",
}
_PRESSURE = {"kpa": ("p_cmd_kpa", "p_meas_kpa"), "": ("p_cmd", "p_meas")}
_META_REQUIRED = {"run": "text", "task": "text", "reference_kind": "text", "seed": "number"}
_META_OPTIONAL = {
    "period_s": "text",
    "orientation": "text",
    "controller": "text",
    "threshold": "text",
}
_META_NUMERIC_OR_EMPTY = ("period_s", "threshold")  # empty = not applicable (e.g. no detector)


def log_columns(pressure: str = "kpa", *optional: str) -> list[str]:
    """The columns of a ``runs.csv`` in the documented order: the required ones, the pressures
    (``pressure="kpa"``: p_cmd_kpa, p_meas_kpa; ``""``: p_cmd, p_meas) before ``mode``, then the
    ``optional`` ones asked for, in this module's order (the virtual lab's generators write
    their logs with these columns).

    Raises:
        ValueError: an unknown pressure naming or optional column.
    """
    if pressure not in _PRESSURE:
        raise ValueError(f"log_columns(pressure={pressure!r}): expected one of {sorted(_PRESSURE)}")
    unknown = sorted(set(optional) - set(_SAMPLES_OPTIONAL))
    if unknown:
        raise ValueError(f"log_columns: {unknown} are not optional columns of runs.csv")
    *head, mode = _SAMPLES_REQUIRED
    return [*head, *_PRESSURE[pressure], mode, *(c for c in _SAMPLES_OPTIONAL if c in optional)]


def _canonical_tasks(tasks: pd.Series, path) -> pd.Series:
    """The ``task`` column in the one vocabulary (:mod:`kinesthetic.io.tasks`); the file's rows."""
    out = []
    for i, task in enumerate(tasks):
        try:
            out.append(canonical(task, f"{path}: data row {i + 1}, column 'task'"))
        except ValueError as exc:
            raise DataError(str(exc)) from None
    return pd.Series(out, index=tasks.index)


@dataclass
class RunSet(RunTable):
    """A validated set of runs (:class:`~kinesthetic.io._table.RunTable`: ``select``,
    ``has_contact_truth``).

    Attributes:
        samples: all rows of runs.csv (touch and, when present, contact_truth as bool).
        meta: runs_meta.csv, one row per run, indexed by ``run``.
        pressure_unit: "kpa" or "" (from the pressure column names).
        has_touch_flag: the log has an on-board ``touch`` column (else ``touch`` is all False).
    """

    pressure_unit: str
    has_touch_flag: bool = True

    @property
    def p_cmd(self) -> str:
        return _PRESSURE[self.pressure_unit][0]

    @property
    def p_meas(self) -> str:
        return _PRESSURE[self.pressure_unit][1]

    def run(self, name: str) -> pd.DataFrame:
        """The samples of run ``name`` (KeyError listing the runs if unknown)."""
        if name not in self.meta.index:
            raise KeyError(f"no run {name!r}; runs: {list(self.meta.index)}")
        return self.samples[self.samples["run"] == name].reset_index(drop=True)


def load_runs(raw_dir: str | os.PathLike) -> RunSet:
    """Read and validate ``<raw_dir>/runs.csv`` and ``<raw_dir>/runs_meta.csv``.

    Raises:
        FileNotFoundError: raw_dir does not exist (names the parameter).
        DataError: a missing/misspelled column, NaN, non-boolean touch/contact flags, no or two
            pressure-column namings, an unknown reference kind, a run without meta (or meta
            without samples), duplicate meta rows, non-increasing or irregular t_s within a run
            (at the file's data row), t_s in milliseconds or at a step other than setup.json
            ``h_s`` or the run's controller's (or a whole multiple), a value of ref, y, error or
            the pressures far outside its column's robust range, error ≠ ref − y, a file that is
            empty or not UTF-8.
    """
    folder = input_dir(raw_dir)
    s_path, m_path = folder / "runs.csv", folder / "runs_meta.csv"
    header = read_header(s_path)
    units = [u for u, cols in _PRESSURE.items() if all(c in header for c in cols)]
    if s_path.is_file() and len(units) != 1:
        raise DataError(
            f"{s_path}: expected the pressure columns p_cmd_kpa, p_meas_kpa (or p_cmd, p_meas for a "
            f"dimensionless input), exactly one naming; found {list(header)}"
        )
    unit = units[0] if units else "kpa"
    required = {**_SAMPLES_REQUIRED, **{c: "number" for c in _PRESSURE[unit]}}
    optional = dict(_SAMPLES_OPTIONAL)
    optional.update({c: "number" for c in header if c not in required and c not in optional})
    samples = read_table(s_path, required, optional)
    m_header = read_header(m_path)
    extra_meta = {
        c: "text" for c in m_header if c not in _META_REQUIRED and c not in _META_OPTIONAL
    }
    meta = read_table(m_path, _META_REQUIRED, {**_META_OPTIONAL, **extra_meta})
    for col in ("touch", "contact_truth"):
        if col in samples.columns:
            samples[col] = parse_bool(samples, col, s_path)
    has_touch_flag = "touch" in samples.columns
    if not has_touch_flag:
        samples["touch"] = False
    for col in _META_NUMERIC_OR_EMPTY:
        if col in meta.columns:
            numeric_or_empty(meta, col, m_path, "a number, or empty when not applicable")
    require_choice(meta, "reference_kind", list(REFERENCE_KINDS), m_path)
    meta["task_logged"] = meta["task"]
    meta["task"] = _canonical_tasks(meta["task"], m_path)
    check_runs(samples, meta, s_path, m_path, load_setup(folder))
    require_no_outliers(samples, ["ref", "y", "error", *_PRESSURE[unit]], s_path)
    scale = np.maximum(1.0, np.maximum(samples["ref"].abs(), samples["y"].abs()))
    off = np.abs(samples["error"] - (samples["ref"] - samples["y"])) > 1e-4 * scale
    if off.any():
        row = int(np.flatnonzero(off.to_numpy())[0])
        raise DataError(f"{s_path}: column 'error' is not ref − y at data row {row + 1}")
    return RunSet(
        samples=samples,
        meta=meta.set_index("run", drop=False),
        pressure_unit=unit,
        has_touch_flag=has_touch_flag,
    )
