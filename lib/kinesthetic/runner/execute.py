"""Run the applicable notebooks of the chain on one dataset folder, atomically.

Everything is checked before the first notebook starts: the folder, its ``setup.json``, which
notebooks apply (:mod:`kinesthetic.runner.chain`) and every ``-p`` parameter
(:mod:`kinesthetic.runner.parameters`). The notebooks then run with papermill, in chain order,
into ``<out>.partial/`` (``processed/``, ``figures/``, ``notebooks/``); at the end
``manifest.json``, ``processed/ledger.csv`` (the closing tables) and ``summary.md`` are
written and the folder is renamed to ``<out>`` (an existing ``<out>`` is replaced only then).
A notebook that fails stops the chain; the partial
folder, with the failed executed notebook and a manifest, is renamed to ``<out>.failed/`` and
``<out>`` is left as it was.

Used in: ``python -m kinesthetic run`` (kinesthetic.__main__), ``make reproduce``.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import papermill as pm
from tqdm import tqdm

from kinesthetic.io import load_setup
from kinesthetic.paths import RAW_DIR, ROOT, input_dir, resolve
from kinesthetic.report import write_csv, write_json
from kinesthetic.runner import chain, ledger, manifest, parameters
from kinesthetic.runner.summary import write_summary

__all__ = ["RunError", "Prepared", "prepare", "execute", "default_out"]

KERNEL = "python3"
NOT_SELECTED = "not selected (--only)"


class RunError(RuntimeError):
    """A notebook of the chain failed; names it, its error and where its executed copy is kept."""


@dataclass(frozen=True)
class Prepared:
    """A checked run: the dataset, where it goes, the notebooks and their parameters."""

    dataset: Path
    out: Path
    steps: list[chain.Step]
    params: dict[str, dict]
    setup_line: str
    reproduction: bool

    @property
    def to_run(self) -> list[chain.Step]:
        return [s for s in self.steps if s.applies]


def default_out(dataset: Path) -> Path:
    """``runs/<dataset folder name>`` under the repository root (git-ignored)."""
    return ROOT / "runs" / dataset.name


def _initial_status(step: chain.Step) -> str:
    if step.applies:
        return "pending"
    return "not selected" if step.reason == NOT_SELECTED else "not applicable"


def _select(steps: list[chain.Step], only: Iterable[str]) -> list[chain.Step]:
    """Keep the applicable steps whose number is in ``only`` (``"01"``, ``"04"``, ...)."""
    keys = set(only)
    unknown = keys - {s.key for s in steps}
    if unknown:
        raise ValueError(
            f"--only {', '.join(sorted(unknown))}: no such notebook; the chain has "
            f"{', '.join(s.key for s in steps)}"
        )
    kept = [
        s if s.key in keys or not s.applies else chain.Step(s.name, False, NOT_SELECTED)
        for s in steps
    ]
    chosen = {s.key for s in kept if s.applies}
    if "05" in chosen and "04" not in chosen:
        raise ValueError(
            "--only: notebook 05 reads the results of 04 from the same run; select 04 too"
        )
    return kept


def prepare(
    dataset_dir: str | Path,
    out: str | Path | None = None,
    overrides: Iterable[Sequence[str]] = (),
    only: Iterable[str] | None = None,
) -> Prepared:
    """Check the folder, its setup.json, the applicable notebooks and the parameters; run nothing.

    ``only`` restricts the run to these notebook numbers among the applicable ones.

    Raises:
        FileNotFoundError: the dataset folder does not exist.
        kinesthetic.io.DataError: an invalid setup.json (names the file and the key).
        kinesthetic.params.ParameterError: an unknown or ill-typed ``-p`` parameter.
        ValueError: the folder satisfies no contract (or ``only`` leaves nothing), ``only`` names an
            unknown notebook or 05 without 04, ``out`` lies inside the dataset, or ``out`` exists and
            is neither empty nor an earlier run's output (it would be replaced).
    """
    dataset = input_dir(dataset_dir, parameter="DATASET_DIR")
    setup = load_setup(dataset)
    overrides = [tuple(o) for o in overrides]
    free_task = dict(overrides).get(
        "free_task", chain.FREE_TASK
    )  # notebook 06's parameter decides what it reads
    steps = chain.plan(dataset, setup, free_task)
    if only is not None:
        steps = _select(steps, only)
    todo = [s for s in steps if s.applies]
    if not todo:
        raise ValueError(
            f"{dataset}: no notebook applies; the folder holds none of characterization.csv, "
            "identification.csv, runs.csv + runs_meta.csv, error_runs.csv + error_runs_meta.csv "
            "in a form a notebook uses:\n" + "\n".join(f"  {s.name}: {s.reason}" for s in steps)
        )
    target = resolve(out) if out is not None else default_out(dataset)
    if target == dataset or dataset in target.parents:
        raise ValueError(
            f"--out {target} lies inside the dataset folder {dataset}: raw data are never written to"
        )
    if target.exists() and not (
        target.is_dir() and (not any(target.iterdir()) or (target / "manifest.json").is_file())
    ):
        raise ValueError(
            f"--out {target} exists and is not the output of an earlier run (no manifest.json): "
            "it would be replaced; choose another folder"
        )
    params = parameters.resolve(overrides, [s.path for s in todo])
    shipped = (
        dataset.parent == RAW_DIR
    )  # notebooks without a setup.json reproduce on their shipped default
    if setup.reproduces:
        line = f"{setup.path.name} reproduces {setup.reproduces}: closing tables against the dissertation"
    elif shipped:
        line = f"shipped dataset {dataset.name}: each notebook compares with the dissertation on its shipped default"
    else:
        line = (
            f'{setup.path.name if setup.path else "no setup.json"}, no "reproduces": '
            '"your finger" mode (no comparison with the dissertation)'
        )
    return Prepared(dataset, target, steps, params, line, bool(setup.reproduces) or shipped)


def _replace_dir(src: Path, dst: Path) -> None:
    """Move folder ``src`` to ``dst``, replacing ``dst``; a complete ``dst`` exists until the swap."""
    old = dst.with_name(dst.name + ".previous")
    shutil.rmtree(old, ignore_errors=True)
    if dst.exists():
        dst.rename(old)
    src.rename(dst)
    shutil.rmtree(old, ignore_errors=True)


def _manifest(run: Prepared, records: list[dict], started: str) -> dict:
    return {
        "dataset": str(run.dataset),
        "output": str(run.out),
        "started_utc": started,
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "setup": run.setup_line,
        "git": manifest.git_state(),
        "packages": manifest.versions(),
        "inputs": manifest.input_files(run.dataset),
        "notebooks": records,
    }


def execute(run: Prepared, progress: bool = True, timeout_s: float = 1800) -> Path:
    """Run the prepared chain; return ``<out>``.

    Raises:
        RunError: a notebook failed (its error, and the ``<out>.failed/`` folder holding it).
    """
    partial = run.out.with_name(run.out.name + ".partial")
    failed = run.out.with_name(run.out.name + ".failed")
    shutil.rmtree(partial, ignore_errors=True)
    for sub in ("processed", "figures", "notebooks"):
        (partial / sub).mkdir(parents=True)
    started = datetime.now(UTC).isoformat(timespec="seconds")
    records = [
        {
            "name": s.name,
            "status": _initial_status(s),
            "reason": s.reason,
            "parameters": None,
            "wall_s": None,
        }
        for s in run.steps
    ]
    by_name = {r["name"]: r for r in records}
    bar = tqdm(run.to_run, desc=run.dataset.name, unit="notebook", disable=not progress)
    for step in bar:
        bar.set_postfix_str(step.key)
        rec = by_name[step.name]
        rec["parameters"] = {
            "raw_dir": str(run.dataset),
            "processed_dir": str(partial / "processed"),
            "figures_dir": str(partial / "figures"),
            **run.params[step.path.stem],
        }
        executed = partial / "notebooks" / step.path.name
        t0 = time.perf_counter()
        try:
            pm.execute_notebook(
                str(step.path),
                str(executed),
                parameters=rec["parameters"],
                kernel_name=KERNEL,
                cwd=str(ROOT),
                progress_bar=False,
                execution_timeout=timeout_s,
                # saved at every cell: a timed-out or killed run still leaves what it executed
                request_save_on_cell_execute=True,
            )
        except Exception as exc:  # a failed cell, a timeout or a dead kernel: all stop the chain
            what = (
                f"{exc.ename}: {exc.evalue}"
                if isinstance(exc, pm.PapermillExecutionError)
                else f"{type(exc).__name__}: {exc}"
            )
            rec.update(status="failed", wall_s=time.perf_counter() - t0, error=what)
            bar.close()
            write_json(partial / "manifest.json", _manifest(run, records, started))
            _replace_dir(partial, failed)
            raise RunError(
                f"notebook {step.name} failed: {what}\n"
                f"executed notebook kept: {failed / 'notebooks' / step.path.name}; "
                f"{run.out} is unchanged"
            ) from None
        rec.update(status="ok", wall_s=time.perf_counter() - t0)
    bar.close()
    write_json(partial / "manifest.json", _manifest(run, records, started))
    write_csv(
        ledger.collect(sorted((partial / "notebooks").glob("*.ipynb")), run=run.dataset.name),
        partial / "processed" / "ledger.csv",
    )
    write_summary(partial, run.dataset, run.setup_line, records, run.reproduction)
    _replace_dir(partial, run.out)
    shutil.rmtree(failed, ignore_errors=True)
    return run.out
