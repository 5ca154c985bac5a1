"""Validation primitives shared by the dataset loaders: one clear error per problem."""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

#: reference kinds a log may declare (``reference_kind`` column); :mod:`kinesthetic.references`
#: implements exactly these (tested).
REFERENCE_KINDS = ("constant", "ramp", "ramp_hold", "sinusoid", "triangle")


class DataError(ValueError):
    """A raw dataset violates its contract; the message names the file and the column."""


def read_table(
    path: str | os.PathLike,
    required: Mapping[str, str],
    optional: Mapping[str, str] | None = None,
    *,
    one_of: Iterable[Iterable[str]] = (),
) -> pd.DataFrame:
    """Read a CSV and check its columns.

    Args:
        path: the CSV file.
        required: column → kind (``"number"``, ``"text"``); each must be present.
        optional: columns that may be present, same kinds.
        one_of: groups of which at least one column must be present (e.g. R or f).
    Returns:
        The DataFrame, numeric columns as float64, text columns as str ("" for empty cells).
    Raises:
        DataError: missing file, missing/misspelled column (with the nearest known name),
            NaN or non-numeric values in a numeric column.
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: file not found")
    optional = dict(optional or {})
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False)
    except pd.errors.EmptyDataError as exc:
        raise DataError(f"{path}: file is empty") from exc
    known = {**required, **optional}
    for group in one_of:
        group = list(group)
        if not any(c in df.columns for c in group):
            near = [m for c in group for m in difflib.get_close_matches(c, list(df.columns), n=1)]
            hint = f" (found {near[0]!r} — misspelled?)" if near else ""
            raise DataError(
                f"{path}: needs one of the columns {group}{hint}; found {list(df.columns)}"
            )
    missing = [c for c in required if c not in df.columns]
    if missing:
        col = missing[0]
        near = difflib.get_close_matches(col, list(df.columns), n=1)
        hint = f" (found {near[0]!r} — misspelled?)" if near else ""
        raise DataError(f"{path}: missing column {col!r}{hint}; expected columns {list(required)}")
    unknown = [c for c in df.columns if c not in known]
    for col in unknown:
        near = difflib.get_close_matches(col, list(known), n=1, cutoff=0.75)
        if near:
            raise DataError(
                f"{path}: column {col!r} is not part of the format — did you mean {near[0]!r}?"
            )
    if len(df) == 0:
        raise DataError(f"{path}: no data rows")
    for col, kind in known.items():
        if col not in df.columns:
            continue
        if kind == "number":
            df[col] = _numeric(df[col], path, col)
        elif kind == "text":
            df[col] = df[col].astype(str).str.strip()
        else:
            raise ValueError(f"read_table: unknown kind {kind!r} for column {col!r}")
    return df


def _numeric(series: pd.Series, path: Path, col: str) -> pd.Series:
    text = series.astype(str).str.strip()
    empty = text.eq("") | text.str.lower().isin(["nan", "na", "null"])
    if empty.any():
        row = int(np.flatnonzero(empty.to_numpy())[0])
        raise DataError(f"{path}: column {col!r} has a missing/NaN value at data row {row + 1}")
    values = pd.to_numeric(text, errors="coerce")
    bad = values.isna()
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        raise DataError(
            f"{path}: column {col!r} has a non-numeric value {text.iloc[row]!r} at data row {row + 1}"
        )
    if not np.isfinite(values.to_numpy(dtype=float)).all():
        raise DataError(f"{path}: column {col!r} has an infinite value")
    return values.astype("float64")


def require_choice(
    df: pd.DataFrame, col: str, allowed: Iterable[str], path: str | os.PathLike
) -> None:
    """Raise DataError if column ``col`` holds a value outside ``allowed``."""
    allowed = list(allowed)
    bad = ~df[col].isin(allowed)
    if bad.any():
        value = df[col][bad].iloc[0]
        raise DataError(
            f"{path}: column {col!r} has unknown value {value!r}; expected one of {allowed}"
        )


def require_uniform_time(
    t: np.ndarray, path: str | os.PathLike, col: str = "t_s", rtol: float = 1e-3
) -> float:
    """Check that ``t`` increases with a constant step; return the step in seconds."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise DataError(f"{path}: column {col!r} needs at least two samples")
    dt = np.diff(t)
    if not (dt > 0).all():
        k = int(np.flatnonzero(dt <= 0)[0])
        raise DataError(f"{path}: column {col!r} is not increasing at data row {k + 2}")
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > rtol * h + 1e-9:
        k = int(np.argmax(np.abs(dt - h)))
        raise DataError(
            f"{path}: column {col!r} has an irregular sample time ({dt[k]:.6g} s at data row {k + 2}, "
            f"median {h:.6g} s)"
        )
    return h
