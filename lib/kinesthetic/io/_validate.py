"""Validation primitives shared by the dataset loaders: one clear error per problem."""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np
import pandas as pd

#: reference kinds a log may declare (``reference_kind`` column); :mod:`kinesthetic.touch.references`
#: implements exactly these (tested).
REFERENCE_KINDS = ("constant", "ramp", "ramp_hold", "sinusoid", "triangle")


OUTLIER_MADS = 1e6  #: a value beyond this many robust scales (MADs) from its column's median
MAX_DECIMATION = 50  #: largest integer ratio of a log's step to setup.json ``h_s`` (decimated logs)


class DataError(ValueError):
    """A raw dataset violates its contract; the message names the file and the column."""


def read_csv(path: str | os.PathLike, **kwargs) -> pd.DataFrame:
    """:func:`pandas.read_csv` whose encoding and empty-file errors name the file.

    Raises:
        DataError: the file is not UTF-8 text (with the byte and the fix) or is empty.
    """
    try:
        return pd.read_csv(path, **kwargs)
    except UnicodeDecodeError as exc:
        raise DataError(
            f"{path}: not UTF-8 text ({exc.reason}: byte 0x{exc.object[exc.start]:02x} at "
            f"position {exc.start}); save the file as UTF-8 (e.g. 'CSV UTF-8' in a spreadsheet, "
            f"or iconv -f cp1252 -t utf-8)"
        ) from None
    except pd.errors.EmptyDataError:
        raise DataError(f"{path}: file is empty (not even a header line)") from None


def read_header(path: str | os.PathLike) -> list[str]:
    """The column names of a CSV (``[]`` when the file does not exist)."""
    return list(read_csv(path, nrows=0).columns) if Path(path).is_file() else []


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
    df = read_csv(path, dtype=str, keep_default_na=False)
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
    finite = np.isfinite(values.to_numpy(dtype=float))
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        raise DataError(
            f"{path}: column {col!r} has an infinite value {text.iloc[row]!r} at data row {row + 1}"
        )
    return values.astype("float64")


def require_no_outliers(
    df: pd.DataFrame, columns: Iterable[str], path: str | os.PathLike, mads: float = OUTLIER_MADS
) -> None:
    """Refuse a value beyond ``mads`` robust scales from its column's median.

    Such a value (a typo of the exponent, a logger glitch) would dominate any least-squares fit
    and make the numerical steps after it meaningless; it is named before the fit. The robust
    scale is the median absolute deviation (MAD), or 10⁻³ of the median's size when that is
    larger (a column that mostly holds one value: a settled output, a PRBS that dwells on one
    level), so such a value is also over 1000 times the column's typical size; a column whose
    MAD and median are both 0 is left alone.

    Raises:
        DataError: naming the file, the column, the value, its data row and the robust scale.
    """
    for col in columns:
        if col not in df.columns:
            continue
        x = df[col].to_numpy(dtype=float)
        med = float(np.median(x))
        mad = float(np.median(np.abs(x - med)))
        scale = max(mad, 1e-3 * abs(med))
        if not scale > 0:
            continue
        far = np.abs(x - med) > mads * scale
        if far.any():
            row = int(np.flatnonzero(far)[0])
            raise DataError(
                f"{path}: column {col!r} has the value {x[row]:g} at data row {row + 1}, "
                f"{abs(x[row] - med) / scale:.3g} robust scales from the column's median {med:g} "
                f"(MAD {mad:g}); more than {mads:g} is taken for an error: a wrong exponent or "
                "unit, a logger glitch"
            )


def require_step(h: float, h_s: float | None, where: str, source: str = "h_s") -> None:
    """Compare a log's sample step ``h`` with the ``h_s`` its setup.json declares (``source``:
    which one, for the message).

    The step must be ``h_s`` or an integer multiple of it up to :data:`MAX_DECIMATION` (a log
    that keeps every k-th sample), within 1 %.

    Raises:
        DataError: naming ``where`` (file and run), both values and the likely cause.
    """
    if h_s is None:
        return
    k = round(h / h_s)
    if 1 <= k <= MAX_DECIMATION and abs(h - k * h_s) <= 0.01 * h_s:
        return
    ratio = h / h_s
    hint = (
        "; the time column looks like milliseconds: divide it by 1000"
        if 500 <= ratio <= 2000
        else ""
    )
    raise DataError(
        f"{where}: column 't_s' has the sample step {h:.6g} s but setup.json declares "
        f"{source} = {h_s:g} s (expected it or a whole multiple of it up to {MAX_DECIMATION}){hint}"
    )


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
    t: np.ndarray,
    path: str | os.PathLike,
    col: str = "t_s",
    rtol: float = 1e-3,
    rows: np.ndarray | None = None,
) -> float:
    """Check that ``t`` increases with a constant step; return the step in seconds.

    ``rows``: the file's data-row number of each sample (default 1, 2, …), named in errors.
    """
    t = np.asarray(t, dtype=float)
    rows = np.arange(1, t.size + 1) if rows is None else np.asarray(rows)
    if t.size < 2:
        raise DataError(f"{path}: column {col!r} needs at least two samples")
    dt = np.diff(t)
    if not (dt > 0).all():
        k = int(np.flatnonzero(dt <= 0)[0])
        what = "repeats the time" if dt[k] == 0 else "goes back in time"
        raise DataError(
            f"{path}: column {col!r} is not increasing at data row {rows[k + 1]} ({what} "
            f"{t[k + 1]:g} s of data row {rows[k]})"
        )
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > rtol * h + 1e-9:
        k = int(np.argmax(np.abs(dt - h)))
        raise DataError(
            f"{path}: column {col!r} has an irregular sample time ({dt[k]:.6g} s at data row "
            f"{rows[k + 1]}, median {h:.6g} s)"
        )
    return h
