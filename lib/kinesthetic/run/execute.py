"""Run the applicable notebooks of the chain on one dataset folder, atomically.

Everything is checked before the first notebook starts: the folder, its ``setup.json``, which
notebooks apply (:mod:`kinesthetic.run.chain`) and every ``-p`` parameter
(:mod:`kinesthetic.run.overrides`). The notebooks then run with papermill, in chain order (in
warm kernels, :func:`kinesthetic.run.warm_kernel.ensure_server`),
into ``<out>.partial/`` (``processed/``, ``figures/``, ``notebooks/``); at the end
``processed/ledger.csv`` (the closing tables), ``summary.md`` and, last, ``manifest.json`` (the
list of every file the run wrote, with its sha256) are written and the folder is renamed to
``<out>``. A notebook that fails (or an interrupt) stops the chain; the partial folder, with the
failed executed notebook and a manifest saying ``failed``, is renamed to ``<out>.failed/`` and
``<out>`` is left as it was.

The output folder is the run's own: an existing ``<out>`` is replaced only when its manifest says
the command wrote it and lists every file in it unchanged (:func:`kinesthetic.run.manifest.foreign`);
otherwise, or when the dataset and ``<out>`` overlap, the run stops before any notebook starts.
The previous output is moved aside first and then emptied by
:func:`kinesthetic.run.manifest.remove_written`, which removes only the files its manifest
lists; no folder is ever removed as a whole.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import papermill as pm
from tqdm import tqdm

from kinesthetic.io import load_setup
from kinesthetic.io.results import write_csv
from kinesthetic.ledger import collect as ledger
from kinesthetic.paths import RAW_DIR, ROOT, input_dir, resolve
from kinesthetic.run import chain, checkpoint, manifest, warm_kernel
from kinesthetic.run.overrides import resolve as resolve_overrides
from kinesthetic.run.summary import write_summary

__all__ = ["RunError", "Prepared", "prepare", "execute", "default_out", "check_out"]

KERNEL = "python3"
KERNEL_START_S = 300  # a kernel's start on a loaded machine (papermill's default: 60 s)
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
        kinesthetic.run.params.ParameterError: an unknown or ill-typed ``-p`` parameter.
        ValueError: the folder satisfies no contract (or ``only`` leaves nothing), ``only`` names an
            unknown notebook or 05 without 04, or ``out`` cannot be the run's own
            (:func:`check_out`).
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
    check_out(target, dataset)
    params = resolve_overrides(overrides, [s.path for s in todo])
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


def _siblings(target: Path) -> dict[str, Path]:
    return {k: target.with_name(f"{target.name}.{k}") for k in ("partial", "failed")}


def _overlap(a: Path, b: Path) -> bool:
    return a == b or a in b.parents or b in a.parents


def check_out(target: Path, dataset: Path) -> None:
    """Refuse an output folder the run could not make its own, before anything runs.

    Raises:
        ValueError: ``target`` (or its ``.partial`` / ``.failed`` sibling) and the dataset overlap
            (one inside the other, or the same folder); ``target`` exists and is a file, a mount
            point, or a folder holding anything its manifest does not list (naming those files);
            ``<out>.partial`` holds files of an interrupted run; the nearest existing parent of
            ``target`` is not a writable folder.
    """
    real_dataset = dataset.resolve()  # links and ".." resolved: the folders as they are on disk
    for folder in (target, *_siblings(target).values()):
        real = folder.resolve()
        if _overlap(real, real_dataset):
            where = (
                "is the dataset folder"
                if real == real_dataset
                else "lies inside the dataset folder"
                if real_dataset in real.parents
                else "holds the dataset folder"
            )
            raise ValueError(
                f"--out {folder} {where} {dataset}: raw data are never written to or replaced; "
                "choose an output folder outside the dataset"
            )
    if RAW_DIR.resolve() in target.resolve().parents or target.resolve() == RAW_DIR.resolve():
        raise ValueError(
            f"--out {target} lies inside {RAW_DIR}, the shipped datasets' folder (read-only "
            "input); choose an output folder elsewhere"
        )
    if target.is_symlink() or (target.exists() and not target.is_dir()):
        raise ValueError(f"--out {target} exists and is not a folder; choose another folder")
    if target.is_dir() and os.path.ismount(target):
        raise ValueError(
            f"--out {target} is a mount point: the run replaces its output folder by renaming, "
            "which a mount point does not allow; give a folder inside it"
        )
    if target.is_dir() and any(target.iterdir()):
        unknown = manifest.foreign(target)
        if unknown:
            shown = "\n  ".join(unknown[:10])
            more = f"\n  … and {len(unknown) - 10} more" if len(unknown) > 10 else ""
            raise ValueError(
                f"--out {target} exists and is not only an earlier run's output: replacing it "
                f"would delete what the run did not write:\n  {shown}{more}\n"
                "choose another folder, or move these files away"
            )
    partial = _siblings(target)["partial"]
    if partial.is_symlink() or (
        partial.exists()
        and (not partial.is_dir() or (any(partial.iterdir()) and manifest.foreign(partial)))
    ):
        raise ValueError(
            f"{partial} exists (left by an interrupted run, or not the command's): its files are "
            "listed in no manifest; move or remove it, or choose another --out"
        )
    parent = next(p for p in target.parents if p.exists())
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(
            f"--out {target}: cannot write into {parent} (not a writable folder, or a read-only "
            "file system); choose an output folder where you can write"
        )


def _seal(folder: Path, run: Prepared, records: list[dict], started: str, status: str) -> None:
    """Write ``manifest.json`` last: what the run used and every file it wrote (sha256)."""
    manifest.seal(folder, {**_manifest(run, records, started), "status": status})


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
        RunError: a notebook failed or was interrupted (its error, and the ``<out>.failed/``
            folder holding it), or the complete output could not be moved to ``<out>``.
        ValueError: ``<out>`` is no longer the run's own (:func:`check_out`, checked again here),
            or its partial folder cannot be created.
    """
    partial, failed = _siblings(run.out).values()
    check_out(run.out, run.dataset)  # again: the folder may have changed since prepare
    if partial.is_dir():
        manifest.remove_written(partial)  # an earlier failed install: only its listed files
    try:
        for sub in ("processed", "figures", "notebooks"):
            (partial / sub).mkdir(parents=True)
    except OSError as exc:
        raise ValueError(f"cannot create the run's folder {partial}: {exc}") from None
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
    if len(run.to_run) > 1:  # a chain: its kernels are forked from one warm server
        warm_kernel.ensure_server()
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
                start_timeout=KERNEL_START_S,
                # saved as it runs (at most once a second, and at the end): a timed-out or
                # killed run still leaves what it executed
                request_save_on_cell_execute=True,
                engine_name=checkpoint.ENGINE,
            )
        except (Exception, KeyboardInterrupt) as exc:  # a failed cell, a timeout, a dead kernel, ^C
            what = (
                f"{exc.ename}: {exc.evalue}"
                if isinstance(exc, pm.PapermillExecutionError)
                else f"{type(exc).__name__}: {exc}"
            )
            status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
            rec.update(status=status, wall_s=time.perf_counter() - t0, error=what)
            bar.close()
            _seal(partial, run, records, started, status)
            try:
                manifest.install(partial, failed)  # an older .failed is moved aside and emptied
                kept = failed
            except OSError:
                kept = partial
            raise RunError(
                f"notebook {step.name} {status}: {what}\n"
                f"executed notebook kept: {kept / 'notebooks' / step.path.name}; "
                f"{run.out} is unchanged"
            ) from None
        rec.update(status="ok", wall_s=time.perf_counter() - t0)
    bar.close()
    try:
        write_csv(
            ledger.collect(sorted((partial / "notebooks").glob("*.ipynb")), run=run.dataset.name),
            partial / "processed" / "ledger.csv",
        )
        write_summary(partial, run.dataset, run.setup_line, records, run.reproduction)
    except (Exception, KeyboardInterrupt) as exc:  # e.g. a results file that is not JSON
        (partial / "summary.md").unlink(missing_ok=True)
        _seal(partial, run, records, started, f"failed: {type(exc).__name__}: {exc}")
        manifest.install(partial, failed)
        raise RunError(
            f"the ledger or summary of the run failed ({type(exc).__name__}: {exc}); the executed "
            f"notebooks are kept in {failed}; {run.out} is unchanged"
        ) from None
    _seal(partial, run, records, started, "complete")
    try:
        aside, left = manifest.install(partial, run.out)
    except OSError as exc:
        (partial / "summary.md").unlink()  # what is left is not a complete output
        _seal(partial, run, records, started, f"not moved to {run.out}: {exc}")
        raise RunError(
            f"the run is complete in {partial} but could not be moved to {run.out} ({exc}); "
            f"{run.out} is unchanged"
        ) from None
    if left:
        warnings.warn(
            f"the previous output was moved to {aside} and kept there: it holds "
            f"{', '.join(left[:5])}, which its manifest does not list",
            stacklevel=2,
        )
    if failed.exists():
        manifest.remove_written(failed)
    return run.out
