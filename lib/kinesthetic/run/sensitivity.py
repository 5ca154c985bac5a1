"""Does a physics prediction survive the simulator's unpublished parameters? (issue 25 item 5)

A ``physics`` row of the ledger is a prediction of a simulated finger whose parameters the
dissertation does not print (stiffness, damping, lag, mass, friction, noise). This study varies
them together over a stated range (default ±20 % of the shipped values), seeded, in a Latin
hypercube of ``n`` samples; for each sample it regenerates the dataset with those values (the
virtual lab's command, ``--physics``), runs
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

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat
import pandas as pd
from scipy.stats import qmc

from kinesthetic.io import load_setup
from kinesthetic.io.results import write_csv
from kinesthetic.ledger.sensitivity import COLUMNS, verdicts
from kinesthetic.run.execute import RunError, execute, prepare

__all__ = ["COLUMNS", "unpublished", "factors", "run_study", "verdicts"]


def _lab(*args: str) -> str:
    """The virtual lab's command (``python -m kinesthetic.sim.virtual_lab``; the runner does not
    import the lab); its standard output."""
    done = subprocess.run(
        [sys.executable, "-m", "kinesthetic.sim.virtual_lab", *args], capture_output=True, text=True
    )
    if done.returncode:
        raise RuntimeError(f"virtual lab {' '.join(args)}: {done.stderr.strip().splitlines()[-1:]}")
    return done.stdout


def unpublished(dataset: str) -> dict[str, float]:
    """The dataset's unpublished simulator parameters and their shipped values (the lab's list)."""
    return json.loads(_lab("--unpublished", dataset))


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
        return {FAILED: _failure(str(exc), failed[-1] if failed else None)}
    finally:
        if before is None:
            del os.environ["KINESTHETIC_SMOKE"]
        else:
            os.environ["KINESTHETIC_SMOKE"] = before
    return _physics_statuses(done / "processed" / "ledger.csv")


FAILED = ("", "")  # the key of _run's result that holds a failed chain's error
_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_ARROW = re.compile(r"^-+>\s*\d+\s+(.*)$")  # IPython's "---> 15     code" line


def _failure(error: str, notebook: Path | None) -> str:
    """The failed notebook's error and the line that raised it (IPython's ``--->`` line)."""
    what = error.splitlines()[0]
    if notebook is None:
        return what
    for cell in nbformat.read(notebook, as_version=4).cells:
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                lines = _ANSI.sub("", "\n".join(out["traceback"])).splitlines()
                raised = [m[1] for ln in lines if (m := _ARROW.match(ln))]
                if raised:
                    return f"{what} at `{raised[-1].strip()}`"
    return what


def _status(statuses: dict, notebook: str, key: str) -> str:
    if FAILED in statuses:
        return f"failed: {statuses[FAILED]}"[:200]
    return statuses.get((notebook, key), "missing")


def _studied(key: str, shipped_dir: Path) -> bool:
    """Whether a physics key belongs to the dataset's chapter: the shipped chain also checks the
    rows of other chapters' datasets its notebooks read beside it ("auto"), which a sample lacks."""
    chapter = load_setup(shipped_dir).reproduces
    return not chapter or key.startswith(f"{chapter}.")


def run_study(
    dataset: str,
    shipped_dir: Path,
    out_csv: Path,
    n: int = 8,
    seed: int = 25,
    spread: float = 0.2,
) -> pd.DataFrame:
    """Run the study of ``dataset`` (a generator with ``UNPUBLISHED`` parameters); write and return
    its table."""
    nominal_values = unpublished(dataset)
    if not nominal_values:
        raise ValueError(f"dataset {dataset!r}: its generator declares no unpublished parameters")
    names = sorted(nominal_values)
    rows = []
    with tempfile.TemporaryDirectory(prefix=f"sensitivity-{dataset}-") as tmp:
        nominal = _run(shipped_dir, Path(tmp) / "nominal")
        if FAILED in nominal:
            raise RuntimeError(
                f"{shipped_dir}: the chain fails on the shipped dataset: {nominal[FAILED]}"
            )
        nominal = {k: v for k, v in nominal.items() if _studied(k[1], shipped_dir)}
        for i, f in enumerate(factors(names, n, seed, spread)):
            physics = {k: nominal_values[k] * f[k] for k in names}
            _lab(dataset, "--out", str(Path(tmp) / f"sample{i}"), "--physics", json.dumps(physics))
            folder = Path(tmp) / f"sample{i}" / dataset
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
