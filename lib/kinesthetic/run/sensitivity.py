"""Does a physics prediction survive the simulator's unpublished parameters? (issue 25 item 5)

A ``physics`` row of the ledger is a prediction of a simulated finger whose parameters the
dissertation does not print (stiffness, damping, lag, mass, friction, noise). This study varies
them together over a stated range (default ±20 % of the shipped values), seeded, in a Latin
hypercube of ``n`` samples; for each sample it regenerates the dataset with those values, runs
the chain on it (``python -m kinesthetic run``, smoke sizes: ``KINESTHETIC_SMOKE=1``) and reads
each physics row's status from its ``ledger.csv``. A row whose status on some sample differs
from the shipped dataset's is **fragile**; the others hold over the range.

``python -m kinesthetic sensitivity DATASET [--samples N] [--seed S] [--spread 0.2] [--out DIR]``
writes ``DIR/<dataset>.csv`` (one row per sample and physics key) whole or not at all; the
ledger (:mod:`kinesthetic.ledger.sensitivity`) reads it beside the closing tables.

Dissertation: §5.3 (the static-map finger's lags and noise), §6.2 (the V-REP finger's parameters
are not printed).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from scipy.stats import qmc

from kinesthetic.io.results import write_csv
from kinesthetic.ledger.sensitivity import COLUMNS, verdicts
from kinesthetic.run.execute import RunError, execute, prepare

__all__ = ["Study", "STUDIES", "COLUMNS", "factors", "run_study", "verdicts"]


@dataclass(frozen=True)
class Study:
    """A dataset's generator and the unpublished parameters it is studied over.

    Attributes:
        generate: ``generate(out_dir, physics={name: value})`` of the dataset's virtual-lab module.
        nominal: the shipped values of the varied parameters.
    """

    generate: Callable[..., object]
    nominal: dict[str, float]


def _ch6_multilink() -> Study:
    from kinesthetic.sim.plants.mujoco_finger import FingerPhysics
    from kinesthetic.sim.virtual_lab import ch6_multilink

    shipped = FingerPhysics()
    varied = (  # §6.2 prints none of these
        "joint_stiffness_nm_rad",
        "joint_damping_nms_rad",
        "torque_per_p_nm",
        "pressure_tau_s",
        "density_kg_m3",
        "friction",
        "noise_std_mm",
    )
    return Study(ch6_multilink.generate, {k: float(getattr(shipped, k)) for k in varied})


def _ch5_closed_loop() -> Study:
    import inspect

    from kinesthetic.sim.plants.static_map import StaticMapFinger
    from kinesthetic.sim.virtual_lab import ch5_closed_loop

    defaults = inspect.signature(StaticMapFinger).parameters
    varied = (  # read off Fig. S1–S2 or chosen (§5.3 prints none of them)
        "regulator_settle_s",
        "ripple_inflate_kpa",
        "ripple_deflate_kpa",
        "sensor_rise_settle_s",
        "sensor_fall_settle_s",
        "sensor_noise_kohm",
    )
    return Study(ch5_closed_loop.generate, {k: float(defaults[k].default) for k in varied})


#: dataset name → the study of its physics rows
STUDIES: dict[str, Callable[[], Study]] = {
    "ch5_closed_loop": _ch5_closed_loop,
    "ch6_multilink": _ch6_multilink,
}


def factors(names: list[str], n: int, seed: int, spread: float) -> list[dict[str, float]]:
    """``n`` Latin-hypercube samples of multiplicative factors in [1 − spread, 1 + spread]."""
    if not 0 < spread < 1:
        raise ValueError(f"spread={spread!r}: expected a fraction in (0, 1)")
    if n < 1:
        raise ValueError(f"samples={n!r}: expected at least 1")
    unit = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    return [dict(zip(names, 1 - spread + 2 * spread * row)) for row in unit]


def _physics_statuses(ledger_csv: Path) -> dict[tuple[str, str], str]:
    """(notebook, key) → the statuses of its physics rows (a key may have one row per experiment)."""
    rows = pd.read_csv(ledger_csv, dtype=str).fillna("")
    rows = rows[rows.evidence == "physics"]
    return rows.groupby(["notebook", "key"]).status.agg(lambda s: ",".join(sorted(s))).to_dict()


def _run(
    dataset_dir: Path, out: Path, keep_failed: Path | None = None
) -> dict[tuple[str, str], str]:
    """The chain on one folder, in smoke sizes (``KINESTHETIC_SMOKE=1``, as ``make test``).

    A notebook that fails on a sample (an assert cell that no longer holds) stops the chain: every
    key of it and of the notebooks after it gets the status ``failed in NN``, and the failed
    notebook is copied to ``keep_failed`` to be read."""
    before = os.environ.get("KINESTHETIC_SMOKE")
    os.environ["KINESTHETIC_SMOKE"] = "1"
    try:
        done = execute(prepare(dataset_dir, out), progress=False)
    except RunError as exc:
        failed = sorted((out.parent / f"{out.name}.failed" / "notebooks").glob("*.ipynb"))
        if keep_failed is not None and failed:
            keep_failed.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(failed[-1], keep_failed)
        return {FAILED: str(exc).splitlines()[0]}
    finally:
        if before is None:
            del os.environ["KINESTHETIC_SMOKE"]
        else:
            os.environ["KINESTHETIC_SMOKE"] = before
    return _physics_statuses(done / "processed" / "ledger.csv")


FAILED = ("", "")  # the key of _run's result that holds a failed chain's error


def _status(statuses: dict, notebook: str, key: str) -> str:
    if FAILED in statuses:
        return f"failed: {statuses[FAILED]}"[:200]
    return statuses.get((notebook, key), "missing")


def run_study(
    dataset: str,
    shipped_dir: Path,
    out_csv: Path,
    n: int = 8,
    seed: int = 25,
    spread: float = 0.2,
) -> pd.DataFrame:
    """Run the study of ``dataset`` (a key of :data:`STUDIES`); write and return its table."""
    if dataset not in STUDIES:
        raise ValueError(f"dataset {dataset!r}: no sensitivity study; known: {sorted(STUDIES)}")
    study = STUDIES[dataset]()
    names = sorted(study.nominal)
    rows = []
    with tempfile.TemporaryDirectory(prefix=f"sensitivity-{dataset}-") as tmp:
        nominal = _run(shipped_dir, Path(tmp) / "nominal")
        if FAILED in nominal:
            raise RuntimeError(
                f"{shipped_dir}: the chain fails on the shipped dataset: {nominal[FAILED]}"
            )
        for i, f in enumerate(factors(names, n, seed, spread)):
            physics = {k: study.nominal[k] * f[k] for k in names}
            folder = Path(tmp) / f"sample{i}" / dataset
            study.generate(folder, physics=physics)
            kept = out_csv.parent / f"{dataset}-sample{i}-failed.ipynb"
            statuses = _run(folder, Path(tmp) / f"sample{i}" / "run", kept)
            label = "; ".join(f"{k}×{f[k]:.3f}" for k in names)
            for (notebook, key), status in sorted(nominal.items()):
                rows.append(
                    {
                        "dataset": dataset,
                        "sample": i,
                        "parameters": label,
                        "key": key,
                        "notebook": notebook,
                        "status": _status(statuses, notebook, key),
                        "nominal_status": status,
                    }
                )
            shutil.rmtree(folder.parent)
    table = pd.DataFrame(rows, columns=COLUMNS)
    write_csv(table, out_csv)
    return table
