"""Writing results and the closing "dissertation | reproduced | tolerance | status" table.

Every output is written whole or not at all: it goes to a temporary file in the target
folder first and is moved into place with :func:`os.replace` (atomic on POSIX).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterable, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kinesthetic.paths import output_dir, resolve

STATUS_OK = "reproduced"
STATUS_DIFFERS = "DIFFERS"
STATUS_PRINTING_ERROR = "printing error shown"
STATUS_NO_ERROR = "NO DISCREPANCY"
STATUS_INPUT = "used as printed"
STATUS_CALIBRATED = "calibrated to it"
KINDS = ("match", "printing_error", "input", "calibrated")


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; move it onto ``path`` only if the block succeeds."""
    target = resolve(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; outputs are ordinary readable files
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples, Paths and nested containers to JSON types."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, complex | np.complexfloating):
        return [to_jsonable(obj.real), to_jsonable(obj.imag)]
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | os.PathLike, data: Mapping) -> Path:
    """Write ``data`` as indented JSON atomically; NaN/inf become null, complex → [re, im]."""
    text = json.dumps(to_jsonable(data), indent=2, sort_keys=False, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text + "\n", encoding="utf-8")
    return resolve(path)


def write_results(processed_dir: str | os.PathLike, stem: str, data: Mapping) -> Path:
    """Write a notebook's results file ``<processed_dir>/<stem>.json`` atomically."""
    return write_json(output_dir(processed_dir) / f"{stem}.json", data)


def read_results(processed_dir: str | os.PathLike, stem: str) -> dict | None:
    """Read ``<processed_dir>/<stem>.json`` written by an earlier notebook, or None if absent."""
    path = resolve(processed_dir) / f"{stem}.json"
    if not path.is_file():
        return None
    return json.loads(path.read_text(encoding="utf-8"))


def write_csv(df: pd.DataFrame, path: str | os.PathLike, **kwargs) -> Path:
    """Write a DataFrame to CSV atomically (``index=False`` unless given)."""
    kwargs.setdefault("index", False)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, **kwargs)
    return resolve(path)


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
    if kind not in KINDS:
        raise ValueError(f"compare(kind={kind!r}): expected one of {KINDS}")
    if not tol >= 0:
        raise ValueError(f"compare(tol={tol!r}) for {quantity!r}: expected a tolerance >= 0")
    if kind == "printing_error" and not note:
        raise ValueError(f"compare({quantity!r}, kind='printing_error'): the note must give the computation "
                         "that shows the printed value is wrong")
    computed = reproduced is not None and math.isfinite(float(reproduced))
    diff = abs(float(reproduced) - float(paper)) if computed else math.inf
    limit = tol * abs(float(paper)) if rel else tol
    within = diff <= limit
    if kind == "printing_error":
        # a printing error needs a computed value that differs; no value (None, NaN) is no evidence
        status = STATUS_DIFFERS if not computed else (STATUS_PRINTING_ERROR if not within else STATUS_NO_ERROR)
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


def closing_table(rows: Iterable[Mapping]) -> pd.DataFrame:
    """The closing table of a notebook: one row per published number (see :func:`compare`)."""
    cols = ["quantity", "source", "dissertation", "reproduced", "tolerance", "status", "note"]
    return pd.DataFrame(list(rows), columns=cols)


def all_reproduced(table: pd.DataFrame) -> bool:
    """True when no row DIFFERS or misses its printing error (for assert cells)."""
    return bool(table["status"].isin([STATUS_OK, STATUS_PRINTING_ERROR, STATUS_INPUT, STATUS_CALIBRATED]).all())
