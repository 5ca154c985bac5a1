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

``DATASET`` is a generator with ``UNPUBLISHED`` parameters, or a study of :data:`STUDIES`. ``ch6``,
the multi-link finger of Chapter 6: a sample regenerates ``ch6_multilink`` and ``ch6_free_errors``
(each tuning its controller on the sample's own records), runs the chain on the first, notebook
04 on the shipped ``ch7_soft_finger`` with the sample's records beside it (the 1 % rule and
Fig. 6.6) and 06 on the shipped ``ch7_free_motion`` with both beside it; only the Chapter 6 keys
are compared. ``ch7``, the soft finger of Chapter 7, which several datasets share and notebooks read beside another
chapter's main dataset ("auto" secondary folders, resolved only for the shipped folder). A sample
regenerates each of its datasets with the same values and runs its passes: notebook 06 on the
sample's ``ch7_free_motion`` (the soft finger runs its contact error runs; the free runs are the
ARX finger's, unchanged) with the sample's ``ch7_orientations``, 07 and 08 on the shipped
``ch6_multilink`` with the sample's ``ch7_contact`` and ``ch7_maps`` (``ch7_raw_dir``); only the
Chapter 7 keys are compared (``ch7.*`` and the beyond-the-paper ``other.ch7_*``).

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
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
import pandas as pd
from scipy.stats import qmc

from kinesthetic.io import load_setup
from kinesthetic.io.results import write_csv
from kinesthetic.ledger.sensitivity import COLUMNS, verdicts
from kinesthetic.paths import RAW_DIR
from kinesthetic.run.execute import RunError, execute, prepare

__all__ = [
    "COLUMNS",
    "STUDIES",
    "Pass",
    "Study",
    "study",
    "unpublished",
    "factors",
    "run_study",
    "verdicts",
]


@dataclass(frozen=True)
class Pass:
    """One chain run of a sample: on ``dataset`` (a dataset the study generates, else the shipped
    one), the notebooks ``only`` (None: all that apply), ``params`` naming datasets the same way."""

    dataset: str
    only: tuple[str, ...] | None = None
    params: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    """The datasets one finger's sample regenerates, the passes run on them, the chapter compared."""

    generates: tuple[str, ...]
    passes: tuple[Pass, ...]
    chapter: str


#: studies of several datasets (a study of one dataset: :func:`study`)
STUDIES: dict[str, Study] = {
    "ch6": Study(
        ("ch6_multilink", "ch6_free_errors"),
        (
            Pass("ch6_multilink"),
            Pass("ch7_soft_finger", ("04",), {"ch6_raw_dir": "ch6_multilink"}),
            Pass(
                "ch7_free_motion",
                ("06",),
                {"raw_dir_ch6": "ch6_multilink", "raw_dir_ch6_errors": "ch6_free_errors"},
            ),
        ),
        "ch6",
    ),
    "ch7": Study(
        ("ch7_free_motion", "ch7_orientations", "ch7_contact", "ch7_maps"),
        (
            Pass(
                "ch7_free_motion",
                ("06",),
                {
                    "raw_dir_ch6": "ch6_multilink",
                    "raw_dir_ch6_errors": "ch6_free_errors",
                    "raw_dir_ch7_orientations": "ch7_orientations",
                },
            ),
            Pass("ch6_multilink", ("07",), {"ch7_raw_dir": "ch7_contact"}),
            Pass("ch6_multilink", ("08",), {"ch7_raw_dir": "ch7_maps"}),
        ),
        "ch7",
    ),
}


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
    run: Pass, folders: dict[str, Path], out: Path, keep_failed: Path | None = None
) -> dict[tuple[str, str], str]:
    """One pass of the chain, in smoke sizes (``KINESTHETIC_SMOKE=1``, as ``make test``), a dataset
    name read as ``folders[name]`` when the sample has it, else as the shipped folder.

    A notebook that fails on a sample (an assert cell that no longer holds) stops the chain: every
    key of it and of the notebooks after it gets the status ``failed in NN``, and the failed
    notebook is copied to ``keep_failed`` to be read."""

    def folder(name: str) -> Path:
        return folders.get(name, RAW_DIR / name)

    params = [(k, str(folder(v))) for k, v in run.params.items()]
    before = os.environ.get("KINESTHETIC_SMOKE")
    os.environ["KINESTHETIC_SMOKE"] = "1"
    try:
        done = execute(prepare(folder(run.dataset), out, params, run.only), progress=False)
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


def _passes(
    s: Study, folders: dict[str, Path], out: Path, kept: Path | None
) -> dict[tuple[str, str], str]:
    """Every pass of the study on one sample (``folders``: its generated datasets). A pass that
    fails stands for its own notebooks (``(notebook, "")`` holds its error; every notebook when it
    runs them all: :data:`FAILED`); the passes are separate chains, the others still run."""
    statuses: dict[tuple[str, str], str] = {}
    for j, run in enumerate(s.passes):
        kept_j = kept.with_name(f"{kept.stem}-pass{j}{kept.suffix}") if kept and run.only else kept
        got = _run(run, folders, out / f"pass{j}", kept_j)
        if FAILED in got and run.only:
            statuses.update({(nb, ""): got[FAILED] for nb in run.only})
        else:
            statuses.update(got)
    return statuses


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
    for failed in (FAILED, (notebook, "")):
        if failed in statuses:
            return f"failed: {statuses[failed]}"[:200]
    return statuses.get((notebook, key), "missing")


def study(dataset: str) -> Study:
    """The study named ``dataset``: one of :data:`STUDIES`, else its generator's alone (every
    notebook that applies to the shipped folder, the chapter its setup.json reproduces)."""
    if dataset in STUDIES:
        return STUDIES[dataset]
    return Study((dataset,), (Pass(dataset),), load_setup(RAW_DIR / dataset).reproduces)


def _unpublished(s: Study, name: str) -> dict[str, float]:
    """The parameters the study's datasets share (each generator's list must be the same)."""
    lists = {d: unpublished(d) for d in s.generates}
    first = lists[s.generates[0]]
    if not first:
        raise ValueError(f"dataset {name!r}: its generator declares no unpublished parameters")
    odd = [d for d, v in lists.items() if v != first]
    if odd:
        raise ValueError(
            f"study {name!r}: {odd} declare other unpublished parameters than {s.generates[0]}"
        )
    return first


def _studied(key: str, chapter: str) -> bool:
    """Whether a physics key belongs to the study's chapter: the shipped chain also checks the
    rows of other chapters' datasets its notebooks read beside it ("auto"), which a sample lacks.
    The chapter's keys are ``ch7.*`` and its predictions beyond the paper, ``other.ch7_*``."""
    return not chapter or key.startswith((f"{chapter}.", f"other.{chapter}_"))


def run_study(
    dataset: str,
    out_csv: Path,
    n: int = 8,
    seed: int = 25,
    spread: float = 0.2,
) -> pd.DataFrame:
    """Run the study of ``dataset`` (a generator with ``UNPUBLISHED`` parameters, or a name of
    :data:`STUDIES`); write and return its table."""
    s = study(dataset)
    nominal_values = _unpublished(s, dataset)
    names = sorted(nominal_values)
    rows = []
    with tempfile.TemporaryDirectory(prefix=f"sensitivity-{dataset}-") as tmp:
        nominal = _passes(s, {}, Path(tmp) / "nominal", None)
        failed = {k: v for k, v in nominal.items() if not k[1]}
        if failed:
            raise RuntimeError(f"{dataset}: the chain fails on the shipped datasets: {failed}")
        nominal = {k: v for k, v in nominal.items() if _studied(k[1], s.chapter)}
        for i, f in enumerate(factors(names, n, seed, spread)):
            physics = json.dumps({k: nominal_values[k] * f[k] for k in names})
            sample = Path(tmp) / f"sample{i}"
            for d in s.generates:
                _lab(d, "--out", str(sample), "--physics", physics)
            kept = out_csv.parent / f"{dataset}-sample{i}-failed.ipynb"
            statuses = _passes(s, {d: sample / d for d in s.generates}, sample / "run", kept)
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
            shutil.rmtree(sample)
    table = pd.DataFrame(rows, columns=COLUMNS)
    write_csv(table, out_csv)
    return table
