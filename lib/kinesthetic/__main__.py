"""``python -m kinesthetic run DATASET_DIR [--out DIR] [-p NAME VALUE ...]`` (console script ``kinesthetic``).

Runs every notebook the dataset folder allows, in chain order, into one output folder; see
:mod:`kinesthetic.run` and the README section "Run the notebooks on your own finger".
``python -m kinesthetic batch run DATASET_DIR ...`` runs the same chain over several datasets,
``python -m kinesthetic batch montecarlo DATASET_DIR`` simulates many free runs of the experiment
a setup.json declares, both on a Dask cluster (:mod:`kinesthetic.run.batch`, ``--scheduler``).
``python -m kinesthetic ledger [PATH ...]`` collects the closing tables of executed notebooks
(:mod:`kinesthetic.ledger.collect`).
``python -m kinesthetic twin DATASET_DIR [--out DIR]`` calibrates the MuJoCo soft finger to the
dataset's identification records and writes ``twin.json`` (:mod:`kinesthetic.sim.twin`).
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from kinesthetic.io import DataError
from kinesthetic.run.execute import RunError, execute, prepare
from kinesthetic.run.params import ParameterError

EPILOG = """\
notebooks and when they run (chain order):
  01  characterization.csv
  02  characterization.csv, setup.json reproduces "ch4"
  04  identification.csv
  05  identification.csv (reads 04's results)
  03  runs.csv + runs_meta.csv with a task tracking, saturation, free_motion, light_touch or firm_touch
  06  runs with task free_motion (or -p free_task), or error_runs.csv + error_runs_meta.csv with role free
  07  runs with a task light_touch, firm_touch, drag or tap
  08  runs with task raster, a scene column and x_m, y_m
Task names are those of kinesthetic.io.tasks (the aliases free, touch_light, touch_firm count);
a run with a task no notebook knows stops the plan, naming it and the accepted names.
A dataset whose setup.json reproduces a chapter runs only the notebooks of that chapter.

output folder (default runs/<dataset name>/ under the repository):
  processed/  results JSON and C controllers    figures/  PNG figures
  notebooks/  executed notebooks                manifest.json, summary.md
It is built in <out>.partial/ and renamed at the end; a failed run leaves <out> unchanged
and keeps its executed notebooks in <out>.failed/.

--out must be new, empty or an earlier run's output: it is replaced only when its manifest.json
lists every file in it, unchanged, and only when the run succeeds; anything else in it (a file
you added, a dataset) stops the run before any notebook starts. The dataset and --out must not
lie inside each other.

exit status: 0 done, 1 a notebook failed, 2 bad arguments, parameters or dataset."""


TWIN_EPILOG = """\
writes <out>/twin.json (default out: runs/<dataset name>-twin/ under the repository), whole or
not at all: the fitted physics (SoftFinger parameters), what was fixed, the fit bounds, the input
delay, the sensor sign, the sample time, the dataset and experiment, the MuJoCo version, and
  fit.twin_validation_percent  the twin's free-run simulation fit % on held-out data
  fit.arx_validation_percent   the ARX model's (notebook 04's workflow) on the same samples
(fit % = 100 (1 - |y - y_sim| / |y - mean y|): 100 is perfect, 0 is as good as the mean).
Held out: the experiment's validation record, or else the last --holdout of its estimation
record. --out must be new, empty or hold only a twin.json this command wrote; it must not lie
in or around the dataset, which is never written to.

exit status: 0 done, 1 the physics diverged during the fit, 2 bad arguments, dataset or
output folder."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m kinesthetic", description="kinesthetic-touch commands"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser(
        "run",
        help="run the applicable notebooks on a dataset folder",
        description="Run the notebooks a dataset folder allows, in chain order, with papermill.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument(
        "dataset", metavar="DATASET_DIR", help="folder holding the data files (data/raw/README.md)"
    )
    run.add_argument("--out", metavar="DIR", help="output folder (default: runs/<dataset name>)")
    run.add_argument(
        "-p",
        "--parameter",
        nargs=2,
        action="append",
        default=[],
        metavar=("NAME", "VALUE"),
        help="notebook parameter, passed to every applicable notebook that declares it "
        "(cast as papermill -p; str parameters keep the text; list/dict are YAML)",
    )
    run.add_argument(
        "--only",
        metavar="NN,NN",
        type=lambda t: [k.strip() for k in t.split(",") if k.strip()],
        help="run only these of the applicable notebooks, e.g. 01,04,05",
    )
    run.add_argument(
        "--dry-run", action="store_true", help="check everything and print the plan; run nothing"
    )
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument(
        "--timeout",
        type=float,
        default=1800,
        metavar="S",
        help="per-cell timeout in s (default 1800)",
    )
    b = sub.add_parser("batch", help="many runs on a Dask cluster (a LocalCluster, or --scheduler)")
    bsub = b.add_subparsers(dest="batch_command", required=True)
    br = bsub.add_parser(
        "run", help="the notebook chain on each dataset folder, one work item each"
    )
    br.add_argument("datasets", metavar="DATASET_DIR", nargs="+")
    br.add_argument(
        "-p", "--parameter", nargs=2, action="append", default=[], metavar=("NAME", "VALUE")
    )
    br.add_argument(
        "--only", metavar="NN,NN", type=lambda t: [k.strip() for k in t.split(",") if k.strip()]
    )
    bm = bsub.add_parser(
        "montecarlo", help="free runs of the experiment a setup.json declares: false-alarm rates"
    )
    bm.add_argument("dataset", metavar="DATASET_DIR")
    bm.add_argument(
        "--runs", type=int, default=10_000, help="free runs per reference kind (default 10000)"
    )
    bm.add_argument("--chunk", type=int, default=1000, help="runs per work item (default 1000)")
    bm.add_argument(
        "--duration",
        type=float,
        default=30.0,
        metavar="S",
        help="length of each run in s (default 30)",
    )
    bm.add_argument(
        "--settled",
        type=float,
        default=6.0,
        metavar="S",
        help="alarms watched after this time (default 6 s)",
    )
    bm.add_argument("--seed", type=int, default=9)
    led = sub.add_parser(
        "ledger",
        help="collect the notebooks' closing tables into ledger.csv / LEDGER.md",
        description="Collect every closing table and inputs table of executed notebooks.",
    )
    led.add_argument(
        "paths",
        metavar="PATH",
        nargs="*",
        help="notebooks, or run-command output folders (their notebooks/); "
        "default: the committed notebooks",
    )
    led.add_argument("--csv", metavar="FILE", help="write the ledger as CSV here")
    led.add_argument("--md", metavar="FILE", help="write the per-chapter summary (LEDGER.md) here")
    tw = sub.add_parser(
        "twin",
        help="calibrate the MuJoCo soft finger to a dataset's identification records",
        description="Calibrate the Ch. 7 MuJoCo soft finger (stiffness, damping, regulator lag, "
        "sensor gain, offset and sign) to one experiment of DATASET_DIR/identification.csv and "
        "score it on held-out data beside the ARX model of the same split.",
        epilog=TWIN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    tw.add_argument(
        "dataset",
        metavar="DATASET_DIR",
        help="folder holding identification.csv (setup.json optional)",
    )
    tw.add_argument(
        "--out", metavar="DIR", help="output folder (default: runs/<dataset name>-twin)"
    )
    tw.add_argument(
        "--experiment", metavar="NAME", help="experiment calibrated to (default: the first)"
    )
    tw.add_argument(
        "--holdout",
        type=float,
        default=1 / 3,
        metavar="F",
        help="without a validation record, the last fraction F of the estimation record is "
        "held out (default 1/3)",
    )
    sens = sub.add_parser(
        "sensitivity",
        help="do the physics rows hold when the simulator's unpublished parameters vary?",
        description="Regenerate DATASET with its unpublished physics parameters varied together "
        "(Latin hypercube, ± SPREAD), run the chain on each sample (smoke sizes) and compare each "
        "physics row's status with the shipped dataset's (kinesthetic.run.sensitivity).",
    )
    sens.add_argument(
        "dataset",
        metavar="DATASET",
        help="a shipped dataset whose generator declares unpublished parameters, or ch7 (the "
        "soft finger of ch7_orientations, ch7_contact and ch7_maps, read by notebooks 06–08)",
    )
    sens.add_argument("--samples", type=int, default=8, metavar="N", help="samples (default 8)")
    sens.add_argument("--seed", type=int, default=25, help="Latin hypercube seed (default 25)")
    sens.add_argument(
        "--spread", type=float, default=0.2, metavar="F", help="± fraction (default 0.2)"
    )
    sens.add_argument(
        "--out", metavar="DIR", help="folder of <dataset>.csv (default: data/sensitivity)"
    )
    for p in (br, bm):
        p.add_argument("--out", metavar="DIR", help="output folder (default: runs/batch-<command>)")
        p.add_argument(
            "--scheduler",
            metavar="tcp://HOST:PORT",
            help="an existing Dask scheduler (default: a LocalCluster)",
        )
        p.add_argument(
            "--workers",
            type=int,
            help="LocalCluster worker processes (default: the machine's cores)",
        )
    return parser


def _batch(args) -> int:
    from kinesthetic.io import load_setup
    from kinesthetic.io.results import write_json
    from kinesthetic.paths import ROOT, resolve
    from kinesthetic.run import batch, montecarlo

    out = resolve(args.out) if args.out else ROOT / "runs" / f"batch-{args.batch_command}"
    if args.batch_command == "run":
        items = [
            batch.dataset_item(resolve(d).name, str(resolve(d)), args.parameter, args.only)
            for d in args.datasets
        ]
        manifests = batch.run_items(items, out, scheduler=args.scheduler, workers=args.workers)
        for m in manifests:
            print(
                f"  {m['name']}: {m['status']}"
                + (f" ({m['error']})" if m["status"] != "ok" else "")
            )
        return 0 if all(m["status"] == "ok" for m in manifests) else 1
    setup = load_setup(args.dataset)
    study = montecarlo.free_run_study(
        setup,
        runs=args.runs,
        chunk=args.chunk,
        out_dir=out / "items",
        scheduler=args.scheduler,
        workers=args.workers,
        duration_s=args.duration,
        settled_after_s=args.settled,
        seed=args.seed,
    )
    write_json(out / "montecarlo.json", {"dataset": str(resolve(args.dataset)), "study": study})
    for k, r in study.items():
        print(
            f"  {k}: T = {r['threshold']:g}: {r['alarms']}/{r['runs']} runs alarm, rate {r['rate']:.2g} "
            f"[{r['ci_low']:.2g}, {r['ci_high']:.2g}]; T at 1e-3: {r['thresholds_at_rate'][-1]['estimate']:.4g}"
        )
    print(f"done: {out / 'montecarlo.json'}")
    return 0


def _ledger(args) -> int:
    from pathlib import Path

    import pandas as pd

    from kinesthetic.io.results import atomic_path, write_csv
    from kinesthetic.ledger import collect as ledger

    frames = []
    for given in args.paths or [None]:
        if given is None:
            frames.append(ledger.collect(ledger.committed_notebooks(), run="committed"))
            continue
        path = Path(given).resolve()
        if path.is_dir():
            frames.append(
                ledger.collect(sorted((path / "notebooks").glob("*.ipynb")), run=path.name)
            )
        elif path.is_file():
            frames.append(ledger.collect([path], run=path.parent.name))
        else:
            raise FileNotFoundError(f"ledger: {given} is neither a notebook nor a run folder")
    table = pd.concat(frames, ignore_index=True)
    if args.csv:
        print(f"{len(table)} rows → {write_csv(table, Path(args.csv).resolve())}")
    if args.md:
        with atomic_path(Path(args.md).resolve()) as tmp:
            tmp.write_text(ledger.markdown(table), encoding="utf-8")
        print(f"→ {Path(args.md).resolve()}")
    if not (args.csv or args.md):
        print(ledger.markdown(table))
    return 0


def _twin(args) -> int:
    """Check the dataset and --out like ``run`` (the folder is new, empty or holds only the
    command's own twin.json; checked again before writing), calibrate, write twin.json atomically."""
    from kinesthetic.paths import ROOT, input_dir, resolve
    from kinesthetic.run.execute import check_out
    from kinesthetic.sim import twin
    from kinesthetic.sim.plants.mujoco_plant import SimulationError

    dataset = input_dir(args.dataset, parameter="DATASET_DIR")
    out = resolve(args.out) if args.out else ROOT / "runs" / f"{dataset.name}-twin"

    def refuse_foreign() -> None:
        if out.is_symlink() or (out.exists() and not out.is_dir()):
            raise ValueError(f"--out {out} exists and is not a folder; choose another folder")
        check_out(out / f".{twin.TWIN_FILE}.new", dataset)  # run's rules on where out may lie
        foreign = sorted(
            p.name
            for p in (out.iterdir() if out.is_dir() else ())
            if p.name != twin.TWIN_FILE or not twin.written_by_twin(p)
        )
        if foreign:
            raise ValueError(
                f"--out {out} holds {', '.join(foreign[:10])}, which {twin.WRITER} did not "
                "write; it writes only into a new or empty folder or over its own twin.json: "
                "choose another folder, or move these files away"
            )

    refuse_foreign()
    try:
        result = twin.calibrate_dataset(dataset, args.experiment, args.holdout)
    except SimulationError as exc:
        print(f"error: the calibration failed: {exc}", file=sys.stderr)
        return 1
    refuse_foreign()
    path = twin.write_twin(out / twin.TWIN_FILE, result)
    fit, declared = result["fit"], result["contact_sign_declared"]
    print(
        f"twin validation fit {fit['twin_validation_percent']:.1f} % beside "
        f"{fit['arx_structure']} {fit['arx_validation_percent']:.1f} % ({fit['validation']})"
    )
    if declared is not None and declared != result["sign"]:
        print(
            f"note: setup.json declares contact_sign {declared}; the records give sign "
            f"{result['sign']} (the twin follows the records)"
        )
    print(f"done: {path}")
    return 0


def _sensitivity(args) -> int:
    from kinesthetic.paths import ROOT
    from kinesthetic.run import sensitivity

    out = Path(args.out) if args.out else ROOT / "data" / "sensitivity"
    table = sensitivity.run_study(
        args.dataset,
        out / f"{args.dataset}.csv",
        args.samples,
        args.seed,
        args.spread,
    )
    print(sensitivity.verdicts(table).to_string(index=False))
    print(f"→ {out / (args.dataset + '.csv')}")
    return 0


def _interrupt(signum, _frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


#: the subcommands besides ``run``: their function and the errors that are bad input (exit 2)
_SUBCOMMANDS = {
    "ledger": (_ledger, (FileNotFoundError, ValueError)),
    "twin": (_twin, (DataError, FileNotFoundError, ValueError)),
    "sensitivity": (_sensitivity, (DataError, FileNotFoundError, ValueError)),
    "batch": (_batch, (DataError, KeyError, FileNotFoundError, ValueError)),
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m kinesthetic`` and the ``kinesthetic`` console script."""
    args = _parser().parse_args(argv)
    if args.command in _SUBCOMMANDS:
        command, bad_input = _SUBCOMMANDS[args.command]
        try:
            return command(args)
        except bad_input as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    try:
        prepared = prepare(args.dataset, args.out, args.parameter, args.only)
    except (ParameterError, DataError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{prepared.dataset} → {prepared.out}\n{prepared.setup_line}")
    for step in prepared.steps:
        given = prepared.params.get(step.path.stem) or {}
        extra = f"  -p {given}" if given else ""
        print(f"  {'run ' if step.applies else 'skip'} {step.name}: {step.reason}{extra}")
    if args.dry_run:
        return 0
    previous = signal.signal(signal.SIGTERM, _interrupt)  # ends like ^C: <out> unchanged
    try:
        out = execute(prepared, progress=not args.no_progress, timeout_s=args.timeout)
    except ValueError as exc:  # the output folder changed since the checks
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGTERM, previous)
    page = (out / "summary.md").read_text(encoding="utf-8")
    print(page.split("## Answers\n\n", 1)[-1].split("\n\n", 1)[0])  # the page's answers
    print(f"done: {out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
