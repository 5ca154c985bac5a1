"""Which notebooks a dataset folder allows, in chain order, and why the others are left out.

The rule reads only the folder: which data contracts it satisfies (the files of
``data/raw/README.md``), the tasks named in ``runs_meta.csv``, the position columns of
``runs.csv`` and the ``reproduces`` field of ``setup.json``:

========  =====================================================================================
notebook  runs when the folder holds
========  =====================================================================================
01        ``characterization.csv``
02        ``characterization.csv`` and setup.json ``reproduces: "ch4"`` (its plant is the published
          Ch. 4 SSA model; the data give only the curvature peak)
04        ``identification.csv``
05        ``identification.csv`` (it reads 04's results from the same processed folder)
03        closed-loop logs (``runs.csv`` + ``runs_meta.csv``) with a task of :data:`NB03_TASKS`
          (``tracking``, ``saturation``, ``free_motion``, ``light_touch``, ``firm_touch``)
06        free-motion runs in the closed-loop logs (task ``free_motion``, or notebook 06's
          ``free_task`` parameter), or ``error_runs.csv`` + ``error_runs_meta.csv`` with a ``free`` run
07        closed-loop logs with a contact task (:data:`kinesthetic.io.tasks.CONTACT_TASKS`:
          ``light_touch``, ``firm_touch``, ``drag``, ``tap``)
08        closed-loop logs with ``raster`` runs, a ``scene`` column and base positions ``x_m``, ``y_m``
09        a setup.json that declares the finger model (``extra.plant``, ``extra.noise``), a controller
          and, for some reference kind, both a threshold and the reference (it simulates the experiment)
========  =====================================================================================

Tasks are read in the one vocabulary of :mod:`kinesthetic.io.tasks` (an alias such as
``touch_firm`` counts as ``firm_touch``); a run whose task no notebook knows stops the plan with
the runs named and the accepted names (:func:`unknown_tasks`). A dataset that reproduces a chapter
(``reproduces`` set) runs only the notebooks whose closing tables cover that chapter with it as
their main dataset (:data:`CHAPTERS`); the others would compare it with numbers of another
chapter. A "your finger" dataset (no ``reproduces``) runs every notebook its files allow, except 02.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from kinesthetic.io import DataError, Setup, tasks
from kinesthetic.io._validate import read_csv, read_header
from kinesthetic.paths import ROOT

__all__ = [
    "Step",
    "plan",
    "unknown_tasks",
    "NOTEBOOKS",
    "CHAPTERS",
    "NB03_TASKS",
    "FREE_TASK",
    "RASTER_TASK",
]

NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = (
    "01_static_fits_lyapunov",
    "02_firm_touch_force_control",
    "04_arx_identification",
    "05_root_locus_tuning",
    "03_touch_detection_curvature_only",
    "06_error_distributions_thresholds",
    "07_contact_tasks",
    "08_workspace_mapping",
    "09_monte_carlo_detection",
)  #: chain order
CHAPTERS = {
    "01": {"ch4", "ch5"},
    "02": {"ch4"},
    "03": {"ch5"},
    "04": {"ch6", "ch7"},
    "05": {"ch6", "ch7"},
    "06": {"ch7"},
    "07": {"ch6"},
    "08": {"ch6"},
    "09": {"ch7"},
}  #: chapters a notebook reproduces on its main dataset
NB03_TASKS = ("tracking", "saturation", "free_motion", "light_touch", "firm_touch")  #: notebook 03
FREE_TASK = "free_motion"  #: notebook 06's default free_task
RASTER_TASK = "raster"  #: notebook 08 (notebook 07: kinesthetic.io.tasks.CONTACT_TASKS)


@dataclass(frozen=True)
class Step:
    """One notebook of the chain: its path, whether it runs, and why (or why not)."""

    name: str
    applies: bool
    reason: str

    @property
    def path(self) -> Path:
        return NOTEBOOK_DIR / f"{self.name}.ipynb"

    @property
    def key(self) -> str:
        return self.name[:2]


def _column(path: Path, column: str) -> list[str]:
    if not path.is_file():
        return []
    table = read_csv(path, dtype=str, keep_default_na=False)
    return [str(v).strip() for v in table[column]] if column in table.columns else []


def _header(path: Path) -> set[str]:
    return set(read_header(path))


def _tasks(folder: Path) -> set[str]:
    """The canonical tasks of ``runs_meta.csv`` (names no notebook knows left out)."""
    return {tasks.ALIASES.get(t, t) for t in _column(folder / "runs_meta.csv", "task")} & set(
        tasks.TASKS
    )


def unknown_tasks(folder: Path) -> None:
    """Stop on runs of ``runs_meta.csv`` whose task no notebook knows (:mod:`kinesthetic.io.tasks`).

    Raises:
        DataError: naming the file, every such run with its data row and task, and the accepted names.
    """
    path = folder / "runs_meta.csv"
    names = _column(path, "task")
    runs = _column(path, "run") or [""] * len(names)
    bad = [
        f"run {r!r} (data row {i + 1}): {t!r}"
        for i, (r, t) in enumerate(zip(runs, names, strict=True))
        if t not in tasks.TASKS and t not in tasks.ALIASES
    ]
    if bad:
        shown = "; ".join(bad[:10]) + (f"; … and {len(bad) - 10} more" if len(bad) > 10 else "")
        raise DataError(
            f"{path}: column 'task' names a task no notebook knows — {shown}; accepted: "
            f"{', '.join(tasks.accepted())} (kinesthetic.io.tasks)"
        )


def _contracts(folder: Path, free_task: str) -> dict[str, str]:
    """Reason strings of the contracts the folder satisfies (empty string: not satisfied)."""
    runs = (folder / "runs.csv").is_file() and (folder / "runs_meta.csv").is_file()
    errs = (folder / "error_runs.csv").is_file() and (folder / "error_runs_meta.csv").is_file()
    logged = _tasks(folder) if runs else set()
    roles = set(_column(folder / "error_runs_meta.csv", "role")) if errs else set()
    ch5 = [t for t in NB03_TASKS if t in logged]
    contact = [t for t in tasks.CONTACT_TASKS if t in logged]
    mapping = (
        RASTER_TASK in logged
        and "scene" in _header(folder / "runs_meta.csv")
        and {"x_m", "y_m"} <= _header(folder / "runs.csv")
    )
    char = "characterization.csv" if (folder / "characterization.csv").is_file() else ""
    ident = "identification.csv" if (folder / "identification.csv").is_file() else ""
    free_logs = [f"runs with task {free_task}"] if free_task in logged else []
    free_logs += ["error_runs with role free"] if "free" in roles else []
    return {
        "01": char,
        "02": char,
        "04": ident,
        "05": f"{ident} (after 04)" if ident else "",
        "03": f"runs with task {', '.join(ch5)}" if ch5 else "",
        "06": " and ".join(free_logs),
        "07": f"runs with task {', '.join(contact)}" if contact else "",
        "08": "raster runs with scene, x_m, y_m" if mapping else "",
    }


def _needs(free_task: str) -> dict[str, str]:
    return {
        "01": "characterization.csv",
        "02": "characterization.csv and setup.json reproduces 'ch4'",
        "04": "identification.csv",
        "05": "identification.csv",
        "03": f"runs.csv + runs_meta.csv with a task {', '.join(NB03_TASKS)}",
        "06": f"runs with task {free_task}, or error_runs.csv + error_runs_meta.csv with role free",
        "07": f"runs.csv + runs_meta.csv with a task {', '.join(tasks.CONTACT_TASKS)}",
        "08": "runs.csv with x_m, y_m + runs_meta.csv with a scene column and task raster",
        "09": "setup.json with extra.plant, extra.noise, a controller and a reference kind "
        "with threshold and reference",
    }


def _simulable(setup: Setup) -> str:
    """Notebook 09's contract: the setup declares what it needs to simulate the experiment."""
    kinds = sorted(set(setup.thresholds) & set(setup.references))
    if {"plant", "noise"} <= set(setup.extra) and setup.controllers and kinds:
        return f"setup.json declares the finger model, a controller and the {', '.join(kinds)} reference"
    return ""


def plan(folder: Path, setup: Setup, free_task: str = FREE_TASK) -> list[Step]:
    """Every notebook of the chain, in order, marked applicable or not with the reason.

    Args:
        folder: the dataset folder (already resolved and checked to exist).
        setup: its validated setup.json (``Setup()`` when absent).
        free_task: the task of the free-motion runs notebook 06 reads (its ``free_task`` parameter;
            an alias counts as its task).

    Raises:
        DataError: a run of ``runs_meta.csv`` has a task no notebook knows (:func:`unknown_tasks`),
            or a file the plan reads is empty or not UTF-8.
    """
    if (folder / "runs.csv").is_file():
        unknown_tasks(folder)
    free_task = tasks.ALIASES.get(free_task, free_task)
    found, needs = {**_contracts(folder, free_task), "09": _simulable(setup)}, _needs(free_task)
    steps = []
    for name in NOTEBOOKS:
        key = name[:2]
        if not found[key]:
            steps.append(Step(name, False, f"needs {needs[key]}"))
        elif setup.reproduces and setup.reproduces not in CHAPTERS[key]:
            steps.append(
                Step(
                    name,
                    False,
                    f"the dataset reproduces {setup.reproduces}; this notebook reproduces "
                    f"{' / '.join(sorted(CHAPTERS[key]))} on its main dataset",
                )
            )
        elif key == "02" and setup.reproduces != "ch4":
            steps.append(
                Step(
                    name,
                    False,
                    "simulates the published Ch. 4 SSA; runs only on a dataset whose "
                    "setup.json reproduces 'ch4'",
                )
            )
        else:
            steps.append(Step(name, True, found[key]))
    return steps
