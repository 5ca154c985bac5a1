"""Loader of the sensor-characterization contract: ``<raw_dir>/characterization.csv``.

Columns (one row per sample; several samples per pressure step are allowed):

=============== ======= ===========================================================================
column          unit    meaning
=============== ======= ===========================================================================
finger          text    finger name (one file may hold several fingers)
condition       text    ``free`` | ``blocked``
object          text    empty when free; the blocking object when blocked (``flat``, ``post``, …)
pressure_kpa    kPa     inflation pressure (commanded step), ≥ 0
R_curv_kohm     kΩ      curvature-sensor resistance — or instead ``f_curv_hz`` (oscillator, Hz)
R_force_kohm    kΩ      optional force/contact-sensor resistance — or instead ``f_force_hz``
=============== ======= ===========================================================================

Frequencies are converted to resistances with Eq. (5.1) (:mod:`kinesthetic.io.oscillator`).
The loader adds ``dR_curv_kohm`` (and ``dR_force_kohm``): R minus that finger's mean
free-condition R at p = 0, as ΔR_co(p) = R_co(p) − R_cf(0) in Eq. (5.4). Raw files are never
modified.

Dissertation: §3.1, §4.3, §5.2.3, Eq. (5.1), (5.4).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from kinesthetic.io._validate import DataError, read_table, require_choice, require_no_outliers
from kinesthetic.io.oscillator import resistance_kohm_from_hz
from kinesthetic.paths import resolve

FILENAME = "characterization.csv"
CONDITIONS = ("free", "blocked")
SENSORS = {"curvature": "curv", "force": "force"}  #: relation prefix → column infix

_REQUIRED = {"finger": "text", "condition": "text", "pressure_kpa": "number"}
_OPTIONAL = {
    "object": "text",
    "R_curv_kohm": "number",
    "f_curv_hz": "number",
    "R_force_kohm": "number",
    "f_force_hz": "number",
}


def load_characterization(raw_dir: str | os.PathLike) -> pd.DataFrame:
    """Read and validate ``<raw_dir>/characterization.csv`` and add the ΔR columns.

    Args:
        raw_dir: the dataset folder.
    Returns:
        DataFrame with ``finger``, ``condition``, ``object`` ("" when free), ``pressure_kpa``,
        ``R_curv_kohm`` and ``dR_curv_kohm`` (kΩ), and when the file has a force sensor
        ``R_force_kohm`` and ``dR_force_kohm``; frequency columns are kept as given.
    Raises:
        DataError: naming the file and the column — missing file, missing/misspelled column,
            NaN or non-numeric values, negative pressure, non-positive frequency or resistance,
            a value far outside its column's robust range (1e6 median absolute deviations),
            both R and f given for one sensor, unknown condition, an object given for a free row
            or missing for a blocked row, empty finger name, or a finger without free samples at
            p = 0 to take R0 from.
    Dissertation: §5.2.3, Eq. (5.1), (5.4).
    """
    path = resolve(raw_dir) / FILENAME  # relative folders are taken from the repository root
    df = read_table(path, _REQUIRED, _OPTIONAL, one_of=[["R_curv_kohm", "f_curv_hz"]])
    if "object" not in df.columns:
        df["object"] = ""
    require_choice(df, "condition", CONDITIONS, path)
    _check_rows(df, path)
    require_no_outliers(df, ["pressure_kpa", *(c for c in _OPTIONAL if c != "object")], path)
    for sensor, infix in SENSORS.items():
        r_col, f_col = f"R_{infix}_kohm", f"f_{infix}_hz"
        if r_col in df.columns and f_col in df.columns:
            raise DataError(
                f"{path}: give either column {r_col!r} or {f_col!r} for the {sensor} sensor, not both"
            )
        if f_col in df.columns:
            _positive(df, f_col, path)
            df[r_col] = resistance_kohm_from_hz(df[f_col].to_numpy())
        elif r_col in df.columns:
            _positive(df, r_col, path)
        else:
            continue
        df[f"dR_{infix}_kohm"] = (
            df[r_col] - _free_r0(df, r_col, path).reindex(df["finger"]).to_numpy()
        )
    return df


def relations(df: pd.DataFrame) -> Iterator[tuple[str, str, np.ndarray, np.ndarray]]:
    """Split a loaded characterization table into its ΔR(p) relations.

    Args:
        df: the output of :func:`load_characterization`.
    Yields:
        ``(finger, relation, pressure_kpa, dR_kohm)`` in file order of fingers, with relation
        names ``curvature/free``, ``curvature/blocked/<object>``, ``force/free``,
        ``force/blocked/<object>`` (force only when the file has a force sensor).
    """
    for finger, rows in df.groupby("finger", sort=False):
        for sensor, infix in SENSORS.items():
            col = f"dR_{infix}_kohm"
            if col not in rows.columns:
                continue
            for (condition, obj), part in rows.groupby(["condition", "object"], sort=False):
                name = f"{sensor}/free" if condition == "free" else f"{sensor}/blocked/{obj}"
                yield str(finger), name, part["pressure_kpa"].to_numpy(), part[col].to_numpy()


def _check_rows(df: pd.DataFrame, path: Path) -> None:
    if (df["finger"] == "").any():
        row = int(np.flatnonzero(df["finger"] == "")[0]) + 1
        raise DataError(f"{path}: column 'finger' is empty at data row {row}")
    negative = df["pressure_kpa"] < 0
    if negative.any():
        row = int(np.flatnonzero(negative)[0])
        raise DataError(
            f"{path}: column 'pressure_kpa' has a negative pressure "
            f"{df['pressure_kpa'].iloc[row]:g} at data row {row + 1}; expected p ≥ 0 kPa"
        )
    free = df["condition"] == "free"
    bad = free & (df["object"] != "")
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise DataError(
            f"{path}: column 'object' is {df['object'].iloc[row]!r} for a free row "
            f"(data row {row + 1}); expected empty when condition is 'free'"
        )
    bad = ~free & (df["object"] == "")
    if bad.any():
        row = int(np.flatnonzero(bad)[0]) + 1
        raise DataError(
            f"{path}: column 'object' is empty for a blocked row (data row {row}); "
            "expected the blocking object, e.g. 'flat', 'post', 'tube'"
        )


def _positive(df: pd.DataFrame, col: str, path: Path) -> None:
    bad = ~(df[col] > 0)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise DataError(
            f"{path}: column {col!r} has a non-positive value {df[col].iloc[row]:g} "
            f"at data row {row + 1}; expected > 0"
        )


def _free_r0(df: pd.DataFrame, r_col: str, path: Path) -> pd.Series:
    """Mean free-condition resistance at p = 0 per finger (R_cf(0) of Eq. 5.4)."""
    at_zero = df[(df["condition"] == "free") & (df["pressure_kpa"] == 0.0)]
    r0 = at_zero.groupby("finger")[r_col].mean()
    missing = [f for f in df["finger"].unique() if f not in r0.index]
    if missing:
        raise DataError(
            f"{path}: finger {missing[0]!r} has no free samples at pressure_kpa = 0 to take "
            f"R0 from (column {r_col!r}); ΔR = R − mean free R at p = 0 (Eq. 5.4)"
        )
    return r0
