"""Loader of the identification contract: ``<raw_dir>/identification.csv``.

Columns (one row per sample):

=========== ======= ===============================================================================
column      unit    meaning
=========== ======= ===============================================================================
experiment  text    experiment name; the estimation and validation records of one experiment share it
role        text    optional: ``estimation`` (default when the column is absent) | ``validation`` |
                    ``impulse`` (a tap test of the un-inflated finger: input constant, free decay)
t_s         s       time; within each (experiment, role) record increasing with a constant step
p_kpa       input   the input in the dataset's units — kPa for pneumatic fingers, the dimensionless
                    torque command p ∈ [0, 2] for the Ch. 6 multi-link finger (the name is kept so
                    that one contract serves both)
y           output  curvature signal in the dataset's units (kΩ for ΔR, mm for the multi-link finger)
=========== ======= ===============================================================================

One record per (experiment, role). Checks: the columns (misspelled names are reported), no
NaN, known roles, non-empty experiment names, no value of p_kpa or y far outside its column's
robust range (a wrong exponent), at least ``min_samples`` samples per record, time in seconds
(a median step above ``max_step_s`` is refused, with a hint when the stamps look like
milliseconds) and at the step setup.json ``h_s`` declares (or a whole multiple of it), uniform sample
time per record — or, with ``resample_jitter`` > 0, jitter within that fraction of the step,
then the record is resampled onto its nominal grid by linear interpolation and
``Record.resampling`` says so — the same sample time for an experiment's estimation and
validation records, a validation record only where an estimation record exists, and an input
that is not constant in estimation records. Raw files are never modified.

Dissertation: §3.3, §6.3, §7.4 (PRBS experiments), Fig. 7.3 (tap test).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from kinesthetic.io._validate import (
    DataError,
    read_table,
    require_choice,
    require_no_outliers,
    require_step,
)
from kinesthetic.io.setup import load_setup
from kinesthetic.io.time_stamps import Resampling, check_time_units, uniform_time
from kinesthetic.paths import resolve

FILENAME = "identification.csv"
ROLES = ("estimation", "validation", "impulse")
_REQUIRED = {"experiment": "text", "t_s": "number", "p_kpa": "number", "y": "number"}
_OPTIONAL = {"role": "text"}
MIN_SAMPLES = 30  #: shortest record accepted: an ARX(n, n) fit needs well over 2n + delay samples


@dataclass(frozen=True)
class Record:
    """One identification record.

    Attributes:
        experiment, role: its names; t_s: time (s); p: input (dataset units, column p_kpa);
        y: output (dataset units); dt_s: sample period (s);
        resampling: how the time stamps were made uniform (:class:`kinesthetic.io.time_stamps.Resampling`).
    """

    experiment: str
    role: str
    t_s: np.ndarray
    p: np.ndarray
    y: np.ndarray
    dt_s: float
    resampling: Resampling | None = None

    def __len__(self) -> int:
        return len(self.y)


def load_identification(
    raw_dir: str | os.PathLike,
    resample_jitter: float = 0.0,
    max_step_s: float = 1.0,
    min_samples: int = MIN_SAMPLES,
) -> dict[str, dict[str, Record]]:
    """Read and validate ``<raw_dir>/identification.csv``.

    Args:
        raw_dir: the dataset folder.
        resample_jitter: largest tolerated |step − h|/h of the time stamps; records within it are
            resampled onto t0 + k·h (0: strict, only steps within 0.1 % pass).
        max_step_s: largest plausible median sample step (s); above it the time unit is refused.
        min_samples: fewest samples a record may have (too short for identification otherwise).
    Returns:
        experiment → role → :class:`Record`, experiments in file order.
    Raises:
        DataError: naming the file, the column and the experiment — see the module docstring.
    Dissertation: §7.4, §6.3.
    """
    path = resolve(raw_dir) / FILENAME  # relative folders are taken from the repository root
    df = read_table(path, _REQUIRED, _OPTIONAL)
    if "role" not in df.columns:
        df["role"] = "estimation"
    require_choice(df, "role", ROLES, path)
    require_no_outliers(df, ["p_kpa", "y"], path)
    h_s = load_setup(resolve(raw_dir)).h_s if resolve(raw_dir).is_dir() else None
    empty = df["experiment"].eq("")
    if empty.any():
        row = int(np.flatnonzero(empty.to_numpy())[0]) + 1
        raise DataError(
            f"{path}: column 'experiment' is empty at data row {row}; every row needs a name"
        )
    out: dict[str, dict[str, Record]] = {}
    for (name, role), group in df.groupby(["experiment", "role"], sort=False):
        where = f"{path} (experiment {name!r}, role {role!r})"
        rows = group.index.to_numpy()
        gaps = np.flatnonzero(np.diff(rows) != 1)
        if gaps.size:
            raise DataError(
                f"{where}: the record's rows are not contiguous (split after data row {rows[gaps[0]] + 1})"
            )
        if len(group) < min_samples:
            raise DataError(
                f"{where}: {len(group)} samples (data rows {rows[0] + 1}–{rows[-1] + 1}) are too "
                f"few for identification; a record needs at least {min_samples}"
            )
        try:
            check_time_units(group["t_s"].to_numpy(), f"{where}: column 't_s'", max_step_s)
            t, sig, resampling = uniform_time(
                group["t_s"].to_numpy(),
                {"p": group["p_kpa"].to_numpy(), "y": group["y"].to_numpy()},
                f"{where}: column 't_s'",
                resample_jitter,
                rows=rows + 1,
            )
        except ValueError as err:
            raise DataError(str(err)) from None
        require_step(resampling.h, h_s, where)
        p = sig["p"]
        if role == "estimation" and np.ptp(p) == 0:
            raise DataError(
                f"{where}: column 'p_kpa' is constant ({p[0]:g}); an estimation record needs an exciting input"
            )
        out.setdefault(name, {})[role] = Record(
            name, role, t, p, sig["y"], resampling.h, resampling
        )
    for name, records in out.items():
        if "validation" in records:
            if "estimation" not in records:
                raise DataError(
                    f"{path}: experiment {name!r} has a validation record but no estimation record"
                )
            h_e, h_v = records["estimation"].dt_s, records["validation"].dt_s
            if abs(h_e - h_v) > 1e-3 * h_e:
                raise DataError(
                    f"{path}: experiment {name!r}: column 't_s' gives sample times {h_e:.6g} s (estimation) "
                    f"and {h_v:.6g} s (validation); they must be equal"
                )
    return out
