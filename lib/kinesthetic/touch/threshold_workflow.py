"""Notebook 06's plumbing for any dataset: the free-motion logs and the loop model it reads, the
free errors per reference kind, the false-alarm sets, the contact runs, the detector comparison,
the results file and the your-finger summary. The threshold rule, the Clopper–Pearson interval,
the model residual and the CUSUM are spelled out in the notebook.

Dissertation: §6.4.2, §7.5.2 (error distributions, the look-up table reference kind → T).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from kinesthetic import paths
from kinesthetic.control.controllers import from_entry
from kinesthetic.io import REFERENCE_KINDS, contact_sign, load_error_runs, load_runs, load_setup
from kinesthetic.io.tasks import canonical
from kinesthetic.io.units import signal_unit
from kinesthetic.touch import detection
from kinesthetic.touch import residual_detectors as rd

__all__ = [
    "ErrorData",
    "FreeErrors",
    "load",
    "free_errors",
    "max_line",
    "figure_labels",
    "trace_description",
    "lookup_table",
    "finger_sets",
    "false_alarm_table",
    "finger_false_alarms",
    "run_max_line",
    "contact_runs",
    "opposite_events",
    "residuals",
    "contact_starts",
    "compare_detectors",
    "delay_curve",
    "results",
    "finger_results",
    "summary",
    "finger_table",
]

DETECTORS = ("fixed", "model", "cusum")


@dataclass
class ErrorData:
    """What notebook 06 reads: the dataset's logs (``suite``: runs.csv, ``err``: error_runs.csv),
    its set-up, the contact sign, the sample time, the loop model (G, D, S = 1/(1 + DG), Eq. 7.12)
    and, in a reproduction, the Ch. 6 suite, its repeats and the Ch. 7 orientations."""

    folder: Path
    setup: Any
    suite: Any
    err: Any
    reproduction: bool
    unit: str
    free_task: str
    csign: Any
    h: float
    smoke: bool
    G: Any = None
    D: Any = None
    S: Any = None
    model_why: str = ""
    notes: list = field(default_factory=list)
    ch6: Any = None
    err6: Any = None
    orient: Any = None
    orient_setup: Any = None

    @property
    def side(self) -> dict:
        """Contact alarms sign·e > T when the sign is known, else |e| > T."""
        return {"absolute": False, "sign": self.csign.sign} if self.csign else {}

    @property
    def n_free(self) -> int | None:
        return 20 if self.smoke else None  # None: every run of the dataset

    @property
    def n_contact(self) -> int | None:
        return 10 if self.smoke else None

    @property
    def scored(self) -> bool:
        return self.err is not None and self.err.has_contact_truth

    def describe(self) -> str:
        """One line: the mode, the files found, the unit, h, the model and the contact sign."""
        yes = {True: "yes", False: "no"}
        mode = (
            "reproduction of §6.4.2 and §7.5.2"
            if self.reproduction
            else "your finger: summary of " + self.folder.name
        )
        sign = (
            f"{self.csign.sign:+d} ({self.csign.word} sensor; {self.csign.source}): contacts are "
            f"{self.csign.sign:+d}·e > T"
            if self.csign
            else "unknown (declare setup.json contact_sign): contact alarms on |e| > T"
        )
        return (
            f"{mode}; runs.csv {yes[self.suite is not None]}, error_runs.csv "
            f"{yes[self.err is not None]}, contact_truth {yes[self.scored]}; y in {self.unit}, "
            f"h = {self.h:g} s; thresholds declared for {sorted(self.setup.thresholds) or 'no kind'}; "
            f"model {'G(z) and D(z)' if self.S is not None else 'none'}; contact sign " + sign
        )


def _loop_model(setup) -> tuple[Any, Any, Any, str]:
    """G(z) from ``extra.plant``, D(z) from the controllers, S(z); or Nones and why not."""
    if "plant" not in setup.extra or not setup.controllers:
        missing = "extra.plant" if "plant" not in setup.extra else "controller"
        return None, None, None, f"setup.json declares no {missing}"
    G = rd.plant_from_entry(setup.extra["plant"], f"{setup.path}: extra.plant")
    try:
        D = from_entry(setup.controller_entry()).transfer_function()
        return G, D, rd.error_transfer_function(D, G), ""
    except (KeyError, ValueError) as exc:  # no default controller; an unstable loop
        return None, None, None, str(exc)


def _sample_time(setup, logs, raw_dir: str) -> float:
    steps = [
        g.t_s.iloc[1] - g.t_s.iloc[0]
        for d in logs
        if d is not None
        for _, g in d.samples.groupby("run")
        if len(g) > 1
    ]
    h_data = float(np.median(steps))
    if setup.h_s is not None and not np.isclose(setup.h_s, h_data, rtol=1e-6):
        raise ValueError(
            f"{setup.path}: h_s = {setup.h_s} s, but the logs of {raw_dir} are sampled every {h_data:g} s"
        )
    return setup.h_s if setup.h_s is not None else h_data


def load(
    raw_dir: str,
    *,
    raw_dir_ch6: str,
    raw_dir_ch6_errors: str,
    raw_dir_ch7_orientations: str,
    processed_dir: str,
    free_task: str,
    smoke: bool,
) -> ErrorData:
    """Read the dataset (runs.csv and/or error_runs.csv, setup.json); a reproduction when
    setup.json says ``reproduces: ch7``, both logs are there and the Ch. 6 folders are given.

    Raises:
        FileNotFoundError: neither runs.csv nor error_runs.csv in ``raw_dir``.
        ValueError: setup.json's h_s disagrees with the logs' sample time.
    """
    folder = paths.input_dir(raw_dir)
    setup = load_setup(folder)
    suite = load_runs(folder) if (folder / "runs.csv").is_file() else None
    err = load_error_runs(folder) if (folder / "error_runs.csv").is_file() else None
    if suite is None and err is None:
        raise FileNotFoundError(
            f"raw_dir {raw_dir!r}: neither runs.csv (with runs_meta.csv) nor error_runs.csv (with "
            f"error_runs_meta.csv); notebook 06 needs free-motion runs in one of them"
        )
    reproduction = (
        setup.reproduces == "ch7"
        and bool(raw_dir_ch6)
        and bool(raw_dir_ch6_errors)
        and None not in (suite, err)
    )
    notes = []
    if setup.reproduces and not reproduction:
        notes.append(
            f"setup.json says reproduces {setup.reproduces!r}, but the §6.4.2/§7.5.2 reproduction "
            "needs the Ch. 7 suite and error runs in raw_dir (reproduces 'ch7') and the Ch. 6 "
            "folders raw_dir_ch6, raw_dir_ch6_errors: summary only"
        )
    if not reproduction and (raw_dir_ch6 or raw_dir_ch6_errors or raw_dir_ch7_orientations):
        notes.append(
            "raw_dir_ch6, raw_dir_ch6_errors, raw_dir_ch7_orientations: read by the reproduction "
            "only; ignored here"
        )
    free_task = canonical(free_task, "parameter free_task")  # an alias (free) names its task
    free_log = (
        suite.samples[suite.samples.run.isin(suite.select(task=free_task))]
        if suite is not None
        else None
    )  # the free runs of runs.csv: the slope of y on p gives the contact sign
    csign = contact_sign.for_dataset(
        setup,
        processed_dir,
        {}
        if free_log is None
        else {"slope of y on p over the free runs": (free_log[suite.p_meas], free_log.y)},
        required=False,
    )
    G, D, S, why = _loop_model(setup)
    data = ErrorData(
        folder=folder,
        setup=setup,
        suite=suite,
        err=err,
        reproduction=reproduction,
        unit=signal_unit(setup, "signal unit"),
        free_task=free_task,
        csign=csign,
        h=_sample_time(setup, (suite, err), raw_dir),
        smoke=smoke,
        G=G,
        D=D,
        S=S,
        model_why=why,
        notes=notes,
    )
    if reproduction:
        data.ch6 = load_runs(paths.input_dir(raw_dir_ch6, parameter="raw_dir_ch6"))
        data.err6 = load_error_runs(
            paths.input_dir(raw_dir_ch6_errors, parameter="raw_dir_ch6_errors")
        )
        if raw_dir_ch7_orientations:  # Fig. 7.6: none skips that section
            o_dir = paths.input_dir(raw_dir_ch7_orientations, parameter="raw_dir_ch7_orientations")
            data.orient, data.orient_setup = load_runs(o_dir), load_setup(o_dir)
    return data


@dataclass
class FreeErrors:
    """The free runs per reference kind and source ("runs.csv" the suite, "error_runs.csv"), the
    look-up table's source (the suite when it has the kind), the false alarms' source (the error
    runs when there are any), the watched errors (t > ``settled_after_s``) and their maxima."""

    settled_after_s: float
    free: dict
    kinds: list
    table_src: dict = field(default_factory=dict)
    fa_src: dict = field(default_factory=dict)
    table_errors: dict = field(default_factory=dict)
    max_free: pd.Series = field(default_factory=lambda: pd.Series(dtype=float))
    declared_T: dict = field(default_factory=dict)
    by_run: pd.DataFrame = field(default_factory=pd.DataFrame)
    base_speed: float = float("nan")
    has_positions: bool = False

    def watched(self, df: pd.DataFrame) -> np.ndarray:
        """The errors a detector watches: t > settled_after_s."""
        return df.loc[df.t_s > self.settled_after_s, "error"].to_numpy()

    def fa_errors(self) -> dict:
        """Kind → the watched errors of each run false alarms are counted on."""
        return {
            k: [self.watched(df) for df in self.free[k][self.fa_src[k]].values()]
            for k in self.kinds
        }

    def in_sample_notes(self) -> list[str]:
        return [
            f"{k}: false alarms counted on the runs the table comes from ({self.fa_src[k]}): "
            "in-sample, the rule's rate is 0 by construction; only the interval's upper bound "
            "says something"
            for k in self.kinds
            if self.fa_src[k] == self.table_src[k]
        ]


def _free_runs(data: ErrorData) -> dict:
    free = {}  # reference kind → source → {run: samples}
    suite, err = data.suite, data.err
    if suite is not None:
        m = suite.meta[suite.meta.task == data.free_task]
        groups = dict(
            tuple(suite.samples[suite.samples.run.isin(m.index)].groupby("run", sort=False))
        )
        for kind, g in m.groupby("reference_kind", sort=False):
            free.setdefault(kind, {})["runs.csv"] = {r: groups[r] for r in g.index}
    if err is not None:
        groups = dict(tuple(err.samples.groupby("run", sort=False)))
        for kind in err.meta.reference_kind.unique():
            ids = err.select(role="free", reference_kind=kind)[: data.n_free]
            if ids:
                free.setdefault(kind, {})["error_runs.csv"] = {r: groups[r] for r in ids}
    return free


def free_errors(data: ErrorData, settled_after_s: float) -> FreeErrors:
    """The free errors of the dataset per reference kind (module docstring).

    Raises:
        ValueError: no free run, or a free run with no sample after ``settled_after_s``.
    """
    free = _free_runs(data)
    kinds = [k for k in REFERENCE_KINDS if k in free]
    if not kinds:
        raise ValueError(
            f"raw_dir {data.folder.name!r}: no free runs (runs_meta.csv task {data.free_task!r}, "
            "parameter free_task, or error_runs_meta.csv role 'free'); notebook 06 estimates "
            "thresholds from free motion"
        )
    fe = FreeErrors(settled_after_s, free, kinds)
    for kind in kinds:
        for source, runs in free[kind].items():
            short = [r for r, df in runs.items() if fe.watched(df).size == 0]
            if short:
                raise ValueError(
                    f"{data.folder / source}: run {short[0]!r} has no sample after "
                    f"settled_after_s = {settled_after_s} s"
                )
    fe.table_src = {k: "runs.csv" if "runs.csv" in free[k] else "error_runs.csv" for k in kinds}
    fe.fa_src = {k: "error_runs.csv" if "error_runs.csv" in free[k] else "runs.csv" for k in kinds}
    fe.table_errors = {
        k: np.concatenate([fe.watched(df) for df in free[k][fe.table_src[k]].values()])
        for k in kinds
    }
    fe.max_free = pd.Series({k: float(np.abs(e).max()) for k, e in fe.table_errors.items()})
    fe.declared_T = {k: data.setup.thresholds[k] for k in kinds if k in data.setup.thresholds}
    meta_of = {
        "runs.csv": data.suite.meta if data.suite is not None else None,
        "error_runs.csv": data.err.meta if data.err is not None else None,
    }
    fe.by_run = pd.DataFrame(
        [
            {
                "reference_kind": k,
                "run": r,
                "source": fe.table_src[k],
                **{
                    c: meta_of[fe.table_src[k]].loc[r, c]
                    for c in ("period_s", "arm_motion")
                    if c in meta_of[fe.table_src[k]].columns
                },
                "max_abs": float(np.abs(fe.watched(df)).max()),
                "std": float(np.std(fe.watched(df), ddof=1)),
            }
            for k in kinds
            for r, df in free[k][fe.table_src[k]].items()
        ]
    ).set_index(["reference_kind", "run"])
    pos = [c for c in ("x_m", "y_m", "z_m") if data.suite is not None and c in data.suite.samples]
    fe.has_positions = bool(pos)
    fe.base_speed = max(
        (
            float(np.abs(np.diff(df[c])).max()) / data.h
            for k in kinds
            for df in free[k].get("runs.csv", {}).values()
            for c in pos
        ),
        default=float("nan"),
    )  # largest base speed of the free runs, when logged
    return fe


def max_line(fe: FreeErrors, unit: str) -> str:
    """The largest free error per reference kind, with its runs (a finger of your own)."""
    return (
        "max |e| per reference kind: "
        + "; ".join(
            f"{k} {fe.max_free[k]:.3g} {unit} ({len(fe.free[k][fe.table_src[k]])} runs of {fe.table_src[k]})"
            for k in fe.kinds
        )
        + (f"; largest base speed {fe.base_speed:.4f} m/s" if fe.has_positions else "")
    )


def figure_labels(fe: FreeErrors, unit: str, rule_margin: float, reproduction: bool) -> dict:
    """Titles, unit, threshold lines and file name of the error histograms (Fig. 7.7b–c in a
    reproduction, with the declared T only; a finger of your own also gets the rule's T), and the
    titles of the residual, contact and delay figures."""
    lines = {}
    for k in fe.kinds:
        lines[k] = []
        if k in fe.declared_T:
            lines[k].append((fe.declared_T[k], "C6", "--", "T (setup.json)"))
        if not reproduction:
            lines[k].append(
                (fe.max_free[k] * (1 + rule_margin), "C3", ":", f"max·(1 + {rule_margin:g})")
            )
    trace_kind = max(fe.kinds, key=lambda k: fe.max_free[k])  # the largest free error
    return {
        "titles": [
            f"Fig. 7.7{'BC'[i]}: {k}"
            if reproduction
            else f"{k}: {len(fe.free[k][fe.table_src[k]])} free runs"
            for i, k in enumerate(fe.kinds)
        ],
        "unit": "kΩ" if reproduction else unit,
        "trace_unit": "ΔR (kΩ)" if reproduction else unit,
        "lines": lines,
        "legend": not reproduction,
        "name": "06_fig7_7_error_histograms" if reproduction else "06_error_histograms",
        "trace_kind": trace_kind,
        "residual": "beyond the paper: one free 6 s triangle run (Ch. 7)"
        if reproduction
        else f"one free {trace_kind} run",
        "contact": "beyond the paper: Ch. 7 contact run" if reproduction else "contact run",
        "curve": "Ch. 7 " if reproduction else "",
    }


def trace_description(data: ErrorData, fe: FreeErrors, kind: str) -> tuple[str, Any, str]:
    """The first free run of ``kind`` (the suite's if any): its id, samples and '<period> s '."""
    src = "runs.csv" if "runs.csv" in fe.free[kind] else "error_runs.csv"
    run, trace = next(iter(fe.free[kind][src].items()))
    meta = data.suite.meta if src == "runs.csv" else None
    desc = (
        f"{meta.loc[run, 'period_s']:g} s "
        if meta is not None
        and "period_s" in meta.columns
        and np.isfinite(meta.loc[run, "period_s"])
        else ""
    )
    return run, trace, desc


def lookup_table(fe: FreeErrors, rule_T: dict, rule_margin: float, unit: str) -> pd.DataFrame:
    """The look-up table of a finger of your own: the rule's and the declared T per kind."""
    return pd.DataFrame(
        [
            {
                "reference kind": k,
                "unit": unit,
                "from": fe.table_src[k],
                "runs": len(fe.free[k][fe.table_src[k]]),
                "max |e|": fe.max_free[k],
                f"T rule (+{rule_margin:.0%})": detection.lookup_threshold(rule_T, k),
                "T declared (setup.json)": fe.declared_T.get(k, np.nan),
                "T declared / max": fe.declared_T.get(k, np.nan) / fe.max_free[k],
            }
            for k in fe.kinds
        ]
    )


FINGER_LABELS = ("declared T", "rule T", "max (no margin)")


def finger_sets(fe: FreeErrors, rule_T: dict) -> dict:
    """(data, kind) → (runs, {label: T}): the declared T, the rule's and the maximum itself."""
    free_e = fe.fa_errors()
    return {
        ("this dataset", k): (
            free_e[k],
            dict(zip(FINGER_LABELS, (fe.declared_T.get(k), rule_T[k], fe.max_free[k]))),
        )
        for k in fe.kinds
    }


def _fa_entry(fa, confidence: float) -> dict:
    return {
        "threshold": fa.threshold,
        "per_run": asdict(fa.per_run),
        "per_sample": asdict(fa.per_sample),
        "confidence": confidence,
    }


def false_alarm_table(fa_sets: dict, confidence: float) -> tuple[pd.DataFrame, dict]:
    """Per set and threshold the false-alarm rates, per run and per sample, with their
    Clopper–Pearson intervals: the table and (data, kind, label) → the results entry."""
    rows, entries = [], {}
    for (ch, kind), (runs, thresholds) in fa_sets.items():
        for label, thr in thresholds.items():
            if thr is None:
                continue
            fa = detection.false_alarm_rate(runs, thr, confidence=confidence)
            entries[(ch, kind, label)] = _fa_entry(fa, confidence)
            rows.append(
                {
                    "data": ch,
                    "kind": kind,
                    "threshold": label,
                    "T": thr,
                    "runs alarmed": f"{fa.per_run.k}/{fa.per_run.n}",
                    "per-run rate": fa.per_run.rate,
                    "per-run CI high": fa.per_run.high,
                    "per-sample rate": fa.per_sample.rate,
                    "per-sample CI high": fa.per_sample.high,
                }
            )
    return pd.DataFrame(rows), entries


def finger_false_alarms(entries: dict, fe: FreeErrors) -> dict:
    """Kind → the runs counted on and the entries of the rule's T, the max and the declared T."""
    return {
        k: {
            "runs": fe.fa_src[k],
            "rule": entries[("this dataset", k, "rule T")],
            "max": entries[("this dataset", k, "max (no margin)")],
        }
        | ({"declared": entries[("this dataset", k, "declared T")]} if k in fe.declared_T else {})
        for k in fe.kinds
    }


def run_max_line(free_e: dict, unit: str, chapter7: bool) -> str:
    """Mean, σ and largest of the per-run maxima of |e| per kind."""
    return ("Ch. 7 " if chapter7 else "") + (
        "per-run maxima of |e|: "
        + "; ".join(
            f"{k} mean {m.mean():.2f} {unit}, σ {m.std():.2f} {unit}, largest {m.max():.2f} {unit}"
            for k, m in ((k, np.array([np.abs(e).max() for e in v])) for k, v in free_e.items())
        )
    )


def contact_runs(data: ErrorData, fe: FreeErrors) -> dict:
    """Reference kind → {run: samples} of the contact error runs."""
    if data.err is None:
        return {}
    groups = dict(tuple(data.err.samples.groupby("run", sort=False)))
    contact = {}
    for kind in fe.kinds:
        ids = data.err.select(role="contact", reference_kind=kind)[: data.n_contact]
        if ids:
            contact[kind] = {r: groups[r] for r in ids}
    return contact


def opposite_events(data: ErrorData, fe: FreeErrors, contact: dict, rule_T: dict) -> dict:
    """In the contact runs: excursions beyond T of the opposite sign, never a contact (each as
    its JSON); {} when the contact sign is unknown."""
    if not data.csign:
        return {}
    return {
        k: {
            r: [
                x.to_json()
                for x in detection.opposite_events(
                    fe.watched(df),
                    fe.declared_T.get(k, rule_T[k]),
                    data.csign.sign,
                    df.t_s[df.t_s > fe.settled_after_s],
                )
            ]
            for r, df in runs_k.items()
        }
        for k, runs_k in contact.items()
    }


def residuals(runs: dict, S, settled_after_s: float) -> list[np.ndarray]:
    """e − ê, ê = S(z)·r, on the watched samples of each run."""
    return [
        (df.error.to_numpy() - rd.predicted_error(S, df.ref.to_numpy()))[
            df.t_s.to_numpy() > settled_after_s
        ]
        for df in runs.values()
    ]


def contact_starts(runs: dict, settled_after_s: float) -> list[int]:
    """Per contact run the index of its first blocked watched sample (``contact_truth``)."""
    return [
        int(np.argmax(df.contact_truth.to_numpy()[df.t_s.to_numpy() > settled_after_s]))
        for df in runs.values()
    ]


def _delay_fields(out: dict, h: float, contacts: int) -> dict:
    d = out["delays"] * h
    return {
        "median_delay_s": float(np.median(d)) if d.size else np.nan,
        "p90_delay_s": float(np.percentile(d, 90)) if d.size else np.nan,
        "max_delay_s": float(d.max()) if d.size else np.nan,
        "missed": out["missed"],
        "early": out["early"],
        "contacts": contacts,
    }


_ROW_NAMES = {"median_delay_s": "median delay (s)", "p90_delay_s": "p90 delay (s)"}
_ROW_NAMES |= {"max_delay_s": "max delay (s)"}


def compare_detectors(
    stat: dict,
    kinds: list,
    contact: dict,
    scored: bool,
    h: float,
    settled_after_s: float,
    confidence: float,
) -> tuple[dict, pd.DataFrame]:
    """Each detector's threshold from the first half of the free runs (none alarms), its
    false-alarm rate on the other half, and on the contact runs the delays (with
    ``contact_truth``) or the share of runs that alarm: kind → detector → entry, and the table."""
    detectors, rows = {}, []
    for kind in kinds:
        half = len(stat[(kind, "free")]["fixed"]) // 2
        k_contact = (
            contact_starts(contact[kind], settled_after_s) if scored and kind in contact else None
        )
        detectors[kind] = {}
        for name in DETECTORS:
            thr = detection.rate_threshold(stat[(kind, "free")][name][:half], 0.0)
            held = detection.false_alarm_rate(
                stat[(kind, "free")][name][half:], thr, confidence=confidence
            )
            row = {
                "kind": kind,
                "detector": name,
                "threshold": thr,
                "held-out FA": f"{held.per_run.k}/{held.per_run.n}",
                "FA CI high": held.per_run.high,
            }
            entry = {"threshold": thr, "held_out_false_alarm": asdict(held)}
            if k_contact is not None:
                out = rd.detection_delays(stat[(kind, "contact")][name], k_contact, thr)
                fields = _delay_fields(out, h, len(k_contact))
                row |= {_ROW_NAMES.get(c, c): v for c, v in fields.items()}
                entry |= fields
            elif kind in contact:
                alarmed = sum(
                    rd.first_alarm(s, thr) is not None for s in stat[(kind, "contact")][name]
                )
                row["contact runs alarmed"] = f"{alarmed}/{len(contact[kind])}"
                entry["contact_runs_alarmed"] = {"k": alarmed, "n": len(contact[kind])}
            rows.append(row)
            detectors[kind][name] = entry
    return detectors, pd.DataFrame(rows)


CURVE_COLUMNS = ["kind", "detector", "alpha", "threshold", "false_alarm", "median_delay_s"]


def delay_curve(
    stat: dict, contact: dict, shown: list, alphas: list, h: float, settled_after_s: float
) -> pd.DataFrame:
    """The operating curve: per kind, detector and per-run false-alarm rate α (the threshold from
    all free runs) the median delay on the contact runs; empty when no kind is ``shown``."""
    rows = []
    for kind in shown:
        free_stats, contact_stats = stat[(kind, "free")], stat[(kind, "contact")]
        k_contact = contact_starts(contact[kind], settled_after_s)
        for name in DETECTORS:
            for alpha in alphas:
                thr = detection.rate_threshold(free_stats[name], alpha)
                out = rd.detection_delays(contact_stats[name], k_contact, thr)
                rows.append(
                    {
                        "kind": kind,
                        "detector": name,
                        "alpha": alpha,
                        "threshold": thr,
                        "false_alarm": detection.false_alarm_rate(
                            free_stats[name], thr
                        ).per_run.rate,
                        "median_delay_s": float(np.median(out["delays"])) * h
                        if out["delays"].size
                        else np.nan,
                    }
                )
    return pd.DataFrame(rows, columns=CURVE_COLUMNS)


def results(
    data: ErrorData,
    *,
    opposite: dict,
    rule_margin: float,
    detectors: dict,
    sigma: dict,
    curve: pd.DataFrame,
    settled_after_s: float,
) -> dict:
    """The results keys of every dataset (the mode-specific ones are added to them)."""
    csign = data.csign
    return {
        "mode": "reproduction" if data.reproduction else "your finger",
        "dataset": data.folder.name,
        "unit_y": data.unit,
        "contact_sign": csign.to_json()
        if csign
        else {"sign": None, "source": "none declared or derived: contact alarms on |e|"},
        "opposite_events": opposite,
        "h_s": data.h,
        "rule_margin": rule_margin,
        "detectors": detectors,
        "residual_sigma": sigma,
        "delay_curve": curve.to_dict(orient="records"),
        "settled_after_s": settled_after_s,
        "smoke": data.smoke,
    }


def finger_results(data: ErrorData, fe: FreeErrors, rule_T: dict, false_alarm: dict) -> dict:
    """The results keys of a finger of your own: per reference kind."""
    return {
        "max_free_error": {k: float(v) for k, v in fe.max_free.items()},
        "threshold": {k: float(v) for k, v in rule_T.items()},
        "threshold_declared": {k: float(v) for k, v in fe.declared_T.items()},
        "table_from": fe.table_src,
        "false_alarm_rate": false_alarm,
        "has_contact_truth": bool(data.scored),
    }


def summary(data: ErrorData, fe: FreeErrors, false_alarm: dict, confidence: float) -> list[dict]:
    """The run command's summary: per kind the threshold with its false-alarm rate (in a
    reproduction the published Ch. 7 T), and the contact sign."""
    rows = []
    for k in fe.kinds:
        fa_k = (
            false_alarm["ch7"].get(k)
            if data.reproduction
            else false_alarm[k].get("declared", false_alarm[k]["rule"])
        )
        if fa_k:
            rows.append(
                {
                    "label": f"threshold, {k} reference ({'declared' if k in fe.declared_T else 'rule'})",
                    "value": f"T = {fa_k['threshold']:.3g} {data.unit}: {fa_k['per_run']['k']}/"
                    f"{fa_k['per_run']['n']} free runs alarm (per-run rate ≤ "
                    f"{fa_k['per_run']['high']:.2g} at {confidence:.0%})",
                    "figure": "06_fig7_7_error_histograms.png"
                    if data.reproduction
                    else "06_error_histograms.png",
                }
            )
    csign = data.csign
    sign = f"{csign.sign:+d} ({csign.word} sensor; {csign.source})" if csign else "unknown"
    return rows + [{"label": "contact sign", "value": sign, "figure": ""}]


def finger_table(
    fe: FreeErrors, rule_T: dict, false_alarm: dict, detectors: dict, unit: str
) -> pd.DataFrame:
    """The your-finger summary per reference kind: max, thresholds, their false alarms."""

    def fa(k, which, field):
        return false_alarm[k][which]["per_run"][field]

    return pd.DataFrame(
        [
            {
                "reference kind": k,
                "unit": unit,
                "free runs (table)": len(fe.free[k][fe.table_src[k]]),
                "max |e|": fe.max_free[k],
                "T rule": rule_T[k],
                "rule FA per run": f"{fa(k, 'rule', 'k')}/{fa(k, 'rule', 'n')}",
                "rule FA CI high": fa(k, "rule", "high"),
                "T declared": fe.declared_T.get(k, np.nan),
                "declared FA CI high": fa(k, "declared", "high") if k in fe.declared_T else np.nan,
                "T model (residual)": detectors.get(k, {})
                .get("model", {})
                .get("threshold", np.nan),
            }
            for k in fe.kinds
        ]
    ).round(4)
