"""Notebook 03's plumbing around touch detection with the curvature sensor only: what a
dataset of closed-loop logs holds, the replay of its on-board controller, the tracking,
saturation, free-motion and touch measures, the results file and the summary of a finger of
your own (as :mod:`kinesthetic.ident.arx_workflow` is notebook 04's).

The computations the notebook shows — the controller's difference equation by hand, the
least squares of Kc and zc, the threshold rule, the root loci — stay in the notebook; the
detectors themselves are :mod:`kinesthetic.touch.detection`.

Dissertation: §5.3 (Fig. 5.6, Fig. 5.7, Eq. 5.7–5.11).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from kinesthetic.control.controllers import from_entry
from kinesthetic.control.loop import settling_time
from kinesthetic.io import contact_sign
from kinesthetic.touch.detection import contact_events, opposite_events

__all__ = [
    "FIGURE_NUMBERS",
    "TASKS",
    "FreeMotion",
    "Logs",
    "add_reproduction",
    "check_consistency",
    "check_replay",
    "describe",
    "figure_numbers",
    "free_detections",
    "free_motion",
    "ramp_medians",
    "reach_table",
    "replay_all",
    "results",
    "rising",
    "saturation_stats",
    "saturation_variants",
    "scalars",
    "sign_of",
    "touch_kind",
    "touch_summary",
    "tracking_runs",
    "your_finger_table",
]

TASKS = ("tracking", "saturation", "free_motion", "light_touch", "firm_touch")
#: the dissertation's figure numbers in the titles of notebook 03's figures
FIGURE_NUMBERS = {
    "tracking": "Fig. 5.6A–C: ",
    "saturation": "Fig. 5.6D: ",
    "free": "Fig. 5.6A vs 5.7B: ",
    "touch": "Fig. 5.7D/F: ",
    "touch_eqs": "; Eq. 5.10 light, 5.11 firm)",
}


def figure_numbers(reproduction: bool) -> dict[str, str]:
    """Title parts of the figures: the dissertation's numbers on a reproduction, plain else."""
    return {
        k: (v if reproduction else ("" if k != "touch_eqs" else ")"))
        for k, v in FIGURE_NUMBERS.items()
    }


@dataclass(frozen=True)
class Logs:
    """A dataset of closed-loop logs as notebook 03 reads it.

    Attributes:
        runs, setup: :func:`kinesthetic.io.load_runs`, :func:`kinesthetic.io.load_setup`;
        meta: runs_meta with ``orientation`` and ``controller`` filled ("" when absent);
        h: sample time (s; setup.json, else the first run's median step); found: task → runs;
        label: run → its controller label (None: the default); touch_names: the touch runs;
        reproduction: setup.json says ``"reproduces": "ch5"``.
    """

    runs: object
    setup: object
    meta: pd.DataFrame
    h: float
    found: dict
    label: dict
    touch_names: list
    reproduction: bool

    @property
    def p_cmd(self) -> str:
        return self.runs.p_cmd

    @property
    def p_meas(self) -> str:
        return self.runs.p_meas

    def table(self) -> pd.DataFrame:
        """The runs, with the columns of runs_meta a reader needs."""
        cols = ("task", "reference_kind", "period_s", "orientation", "controller", "threshold")
        return self.meta[[c for c in (*cols, "seed") if c in self.meta]]

    def mode(self) -> str:
        what = (
            "reproduction of Ch. 5 (closing table against the dissertation)"
            if self.reproduction
            else "your finger (summary, no comparison with the dissertation)"
        )
        truth = "present (scored)" if self.runs.has_contact_truth else "absent (scoring skipped)"
        return f"mode: {what} | contact_truth: {truth}"


def describe(runs, setup) -> Logs:
    """The :class:`Logs` of a loaded dataset."""
    meta = runs.meta.assign(
        **{
            c: runs.meta.get(c, pd.Series("", index=runs.meta.index)).fillna("")
            for c in ("orientation", "controller")
        }
    )
    h = setup.h_s or float(np.median(np.diff(runs.run(runs.meta.index[0]).t_s)))
    return Logs(
        runs=runs,
        setup=setup,
        meta=meta,
        h=h,
        found={t: len(runs.select(task=t)) for t in TASKS},
        label={r: meta.loc[r, "controller"] or None for r in meta.index},
        touch_names=[r for r in meta.index if meta.loc[r, "task"] in ("light_touch", "firm_touch")],
        reproduction=setup.reproduces == "ch5",
    )


def sign_of(logs: Logs, processed_dir: str) -> contact_sign.ContactSign:
    """The contact sign: setup.json, notebooks 04/01's results, or the slope of y on the
    measured pressure over the free and tracking runs (all that give one must agree)."""
    runs = logs.runs
    free_like = runs.samples[
        runs.samples.run.isin(runs.select(task="free_motion") + runs.select(task="tracking"))
    ]
    return contact_sign.for_dataset(
        logs.setup,
        processed_dir,
        {"slope of y on p over the free runs": (free_like[runs.p_meas], free_like.y)},
    )


def replay_all(logs: Logs) -> tuple[dict, list[str]]:
    """Every run's logged errors through its declared controller: run → max |replay − logged
    command|, and the runs not replayed (save/freeze/restore needs the contact signal)."""
    replay, skipped = {}, []
    for r in logs.meta.index:
        entry = logs.setup.controller_entry(logs.label[r])
        if entry["antiwindup"] == "save_freeze_restore":
            skipped.append(
                f"run {r}: save/freeze/restore needs the contact signal the controller saw; not replayed"
            )
            continue
        ctrl, g = from_entry(entry), logs.runs.run(r)
        replay[r] = float(np.max(np.abs(np.array([ctrl.step(e) for e in g.error]) - g[logs.p_cmd])))
    return replay, skipped


def check_replay(logs: Logs, replay: Mapping, unit: str) -> str:
    """The line that says how close the replays came to the logged commands.

    Raises:
        ValueError: a run's logged command differs from its controller's by more than 1e-3 of
            the command span (setup.json does not describe that run's controller), naming both.
    """
    span = float(np.ptp(logs.runs.samples[logs.p_cmd])) or 1.0
    for r, d in replay.items():
        if d > 1e-3 * span:
            raise ValueError(
                f"run {r}: the logged {logs.p_cmd} differs from controller "
                f"{logs.label[r] or 'default'!r} of {logs.setup.path} by up to {d:.3g} {unit}: "
                "setup.json does not describe this run's controller"
            )
    return (
        f"largest |replay − logged {logs.p_cmd}| over {len(replay)} runs: "
        f"{max(replay.values()):.2e} {unit} (the log's rounding, summed by the integrators; "
        f"tolerance 1e-3 × the command span {span:.3g} {unit})"
    )


def tracking_runs(logs: Logs) -> tuple[list, bool, dict]:
    """The tracking runs: (names, whether each has its own orientation, key → log)."""
    names = logs.runs.select(task="tracking")
    o = logs.meta.loc[names, "orientation"]
    by_orientation = len(set(o)) == len(names) and all(o)
    return names, by_orientation, {(o[r] if by_orientation else r): logs.runs.run(r) for r in names}


def reach_table(track: Mapping, p_cmd: str) -> pd.DataFrame:
    """Per tracking run: max |error|, max y, the top of the reference and max p."""
    return pd.DataFrame(
        {
            o: {
                "max |error|": g.error.abs().max(),
                "max y": g.y.max(),
                "reference top": g.ref.max(),
                "max p": g[p_cmd].max(),
            }
            for o, g in track.items()
        }
    ).T


def _period(meta, r) -> float:
    return float(meta.loc[r, "period_s"]) if "period_s" in meta else np.nan


def ramp_medians(logs: Logs, track: Mapping, names: list) -> pd.DataFrame:
    """|e| over the last third of each ramp of a triangle reference, the first (start-up)
    ramp left out: per ramp its median and max. Dissertation: §5.3.1 ("settled around zero
    between direction changes")."""
    ramps = []
    for (o, g), r in zip(track.items(), names):
        period = _period(logs.meta, r)
        if logs.meta.loc[r, "reference_kind"] != "triangle" or not np.isfinite(period):
            continue
        phase = g.t_s / (period / 2) + 1e-9  # corners at multiples of half a period
        last = (phase % 1 >= 2 / 3) & (phase >= 1)
        for k, seg in g[last].groupby(np.floor(phase[last]).astype(int)):
            ramps.append(
                {
                    "run": o,
                    "ramp": int(k),
                    "median |e|": float(seg.error.abs().median()),
                    "max |e|": float(seg.error.abs().max()),
                }
            )
    return pd.DataFrame(ramps, columns=["run", "ramp", "median |e|", "max |e|"])


def saturation_variants(logs: Logs) -> tuple[dict, dict]:
    """The saturation runs: (run → "anti-windup" / "no anti-windup", variant → log)."""
    names = logs.runs.select(task="saturation")
    variant = {
        r: (
            "no anti-windup"
            if logs.setup.controller_entry(logs.label[r])["antiwindup"] == "none"
            else "anti-windup"
        )
        if logs.setup.controllers
        else r
        for r in names
    }
    return variant, {variant[r]: logs.runs.run(r) for r in names}


def saturation_stats(logs: Logs, variant: Mapping, unit: str) -> dict:
    """Per saturation run: the largest |e| once the reference is back in range (the falling
    part of a triangle) and the time spent at the upper actuator limit."""
    runs, meta, p_cmd = logs.runs, logs.meta, logs.p_cmd
    limits = logs.setup.actuator_limits
    p_hi = limits[1] if limits else float(runs.samples[p_cmd].max())  # declared, or the largest
    stats = {}
    for r in variant:
        g, period = runs.run(r), _period(meta, r)
        triangle = meta.loc[r, "reference_kind"] == "triangle" and np.isfinite(period)
        falling = (g.t_s % period > 0.6 * period) & (g.t_s > period) if triangle else g.t_s > 0
        where = "falling" if triangle else "over the run"
        stats[f"max |e| {where}, {variant[r]}"] = float(g.error[falling].abs().max())
        stats[f"time at {p_hi:g} {unit}, {variant[r]} (s)"] = float(
            (g[p_cmd] >= p_hi).sum() * logs.h
        )
    return stats


@dataclass(frozen=True)
class FreeMotion:
    """The contact-free runs: names, reference kinds, the pooled log per kind, the on-board
    threshold per kind (setup.json ``thresholds``, else runs_meta ``threshold``) and the
    distribution measures per kind."""

    names: list
    kinds: list
    pooled: dict
    T_onboard: dict
    dist: pd.DataFrame


def free_motion(logs: Logs) -> FreeMotion:
    """:class:`FreeMotion` of a dataset (empty without free runs)."""
    runs, meta, setup = logs.runs, logs.meta, logs.setup
    names = runs.select(task="free_motion")
    kinds = list(dict.fromkeys(meta.loc[names, "reference_kind"]))
    pooled = {
        k: pd.concat([runs.run(r) for r in runs.select(task="free_motion", reference_kind=k)])
        for k in kinds
    }
    logged = {
        k: meta.loc[meta.reference_kind == k, "threshold"].dropna()
        if "threshold" in meta
        else pd.Series(dtype=float)
        for k in dict.fromkeys(meta.reference_kind)  # file order (a set's order varies by run)
    }
    T_onboard = {
        k: float(setup.thresholds[k]) if k in setup.thresholds else float(logged[k].iloc[0])
        for k in logged
        if k in setup.thresholds or len(logged[k])
    }
    dist = pd.DataFrame(
        {
            k: {
                "max |e|": g.error.abs().max(),
                "std": g.error.std(),
                "95th pct |e|": g.error.abs().quantile(0.95),
                "time with |e| > max/2 (%)": 100 * (g.error.abs() > g.error.abs().max() / 2).mean(),
                "crest factor max/rms": g.error.abs().max() / np.sqrt((g.error**2).mean()),
            }
            for k, g in pooled.items()
        }
    ).T
    return FreeMotion(names, kinds, pooled, T_onboard, dist)


def rising(flags) -> int:
    """Number of 0 → 1 steps of a 0/1 sequence (a leading 1 counts as one)."""
    return int(np.diff(np.r_[0, np.asarray(flags, dtype=int)]).clip(min=0).sum())


def free_detections(logs: Logs, free: FreeMotion, sign: int) -> tuple[dict, dict, dict]:
    """In every free run: the rising edges of the logged ``touch`` flag; the contacts
    sign·e > T with the on-board threshold re-applied; the excursions beyond T of the
    opposite sign (with their size). Returns (events, reapplied, opposite)."""
    events = {r: rising(logs.runs.run(r).touch) for r in free.names}
    reapplied, opposite = {}, {}
    for r in [r for r in free.names if logs.meta.loc[r, "reference_kind"] in free.T_onboard]:
        g, T = logs.runs.run(r), free.T_onboard[logs.meta.loc[r, "reference_kind"]]
        reapplied[r] = len(contact_events(g.error, T, sign))
        opposite[r] = [x.to_json() for x in opposite_events(g.error, T, sign, g.t_s)]
    return events, reapplied, opposite


def touch_kind(logs: Logs, free: FreeMotion, max_free: Mapping) -> str | None:
    """The reference kind whose threshold the touch runs use."""
    names = logs.touch_names
    if names and logs.meta.loc[names[0], "reference_kind"] in max_free:
        return logs.meta.loc[names[0], "reference_kind"]
    return free.kinds[0] if free.kinds else None


def touch_summary(
    logs: Logs, T_onboard: Mapping, csign, settle_band: float, unit_y: str
) -> tuple[dict, dict, dict, list[str]]:
    """Per touch run (keyed ``light`` / ``firm``, or the run name when a rule repeats): when the
    touch was detected (the first logged ``touch``, else the first sign·e > T), how many touch
    events, when y settled within ±``settle_band``, the reference and pressure held over the
    last 2 s, the mode after detection, the opposite-sign events; with ``contact_truth`` also
    the impedance time, the delay in samples and whether contact was kept.

    Returns:
        (touch rows, key → run, key → opposite events, notes on runs with no detection).
    Dissertation: §5.3.2, Fig. 5.7, Eq. (5.9)–(5.11).
    """
    runs, meta = logs.runs, logs.meta
    touch, touch_run, opposite, notes = {}, {}, {}, []
    rules = [meta.loc[r, "task"].removesuffix("_touch") for r in logs.touch_names]
    for r, rule in zip(logs.touch_names, rules):
        key, g = (rule if rules.count(rule) == 1 else r), runs.run(r)
        T = T_onboard.get(meta.loc[r, "reference_kind"], np.nan)
        flags = g.touch if g.touch.any() else csign.contact_error(g.error) > T
        opposite[key] = [x.to_json() for x in opposite_events(g.error, T, csign.sign, g.t_s)]
        if not flags.any():
            notes.append(
                f"run {r}: no touch detected (neither the logged flag nor {csign.sign:+d}·e > "
                f"T = {T:g} {unit_y}); not summarised"
            )
            continue
        det = float(g.t_s[flags].min())
        late = g[g.t_s >= g.t_s.iloc[-1] - 2.0]
        row = {
            "detected_s": det,
            "touch events": rising(g.touch),
            "settle_s": settling_time(g.t_s, g.y, settle_band, t_from=det),
            "held_ref": float(late.ref.mean()),
            "held_p": float(late[logs.p_meas].mean()),
            "mode after": "/".join(sorted(set(g["mode"][g.t_s > det]))),
            "opposite events": len(opposite[key]),
        }
        if runs.has_contact_truth:
            imp = float(g.t_s[g.contact_truth].min())
            row = {
                "impeded_s": imp,
                **row,
                "delay_samples": round((det - imp) / logs.h),
                "keeps_contact": bool(g.contact_truth[g.t_s >= det].all()),
            }
        touch[key], touch_run[key] = row, r
    return touch, touch_run, opposite, notes


def results(
    logs: Logs,
    *,
    units: Mapping,
    csign,
    free: FreeMotion,
    kind: str | None,
    max_free: Mapping,
    T_sel: Mapping,
    events: Mapping,
    reapplied: Mapping,
    opposite: Mapping,
    replay: Mapping,
    reach: pd.DataFrame,
    sat_stats: Mapping,
    touch: Mapping,
    ramps: pd.DataFrame,
    settled: pd.Series,
    threshold_margin: float,
) -> dict:
    """The contents of ``03_touch_detection_curvature_only.json`` (the papermill contract);
    a Ch. 5 reproduction adds its Eq. (5.7) answers with :func:`add_reproduction`."""
    Y, T_onboard = units["y"], free.T_onboard
    out = {
        "mode": "reproduction of ch5" if logs.reproduction else "your finger",
        "units": dict(units),
        "h_s": logs.h,
        "runs_by_task": logs.found,
        "contact_sign": csign.to_json(),
        "threshold": T_onboard.get(kind),
        "thresholds_onboard": T_onboard,
        "max_free_error": max_free.get(kind),
        "selected_threshold": T_sel.get(kind),
        "threshold_kind": kind,
        "max_free_error_by_kind": dict(max_free),
        "selected_threshold_by_kind": dict(T_sel),
        "false_detections_free": sum(events.values()),
        "false_detections_free_reapplied": sum(reapplied.values()),
        "opposite_events": {"free": opposite["free"], "touch": opposite["touch"]},
        "max_replay_error": max(replay.values()) if replay else None,
        "tracking": reach.to_dict("index"),
        "saturation": dict(sat_stats),
        "touch": dict(touch),
        "tracking_ramps_settled": [int(settled.sum()), len(ramps)],
        "free_time_above_half_max_pct": free.dist.get(
            "time with |e| > max/2 (%)", pd.Series(dtype=float)
        ).to_dict(),
        "scoring": "scored against contact_truth"
        if logs.runs.has_contact_truth
        else "skipped: runs.csv has no contact_truth",
        "summary": [
            {
                "label": f"threshold, {k} reference",
                "value": f"{T_sel[k]:.3g} {Y} ({1 + threshold_margin:g} × largest free |e| "
                f"{max_free[k]:.3g}); on-board {T_onboard.get(k, 'none')}",
                "figure": "03_fig5_7b_error_distributions.png",
            }
            for k in free.kinds
        ]
        + [
            {
                "label": f"{key} touch",
                "value": f"detected at {row['detected_s']:.2f} s, settled at {row['settle_s']:.2f} s, "
                f"{row['opposite events']} opposite-sign events",
                "figure": "03_fig5_7_light_firm_touch.png",
            }
            for key, row in touch.items()
        ]
        + [
            {
                "label": "contact sign",
                "value": f"{csign.sign:+d} ({csign.word}; {csign.source})",
                "figure": "",
            }
        ],
    }
    for key, row in touch.items():
        out[f"{key}_touch_settle_s"] = row["settle_s"]
    firm = touch.get("firm", {})
    if "impeded_s" in firm:
        out.update(
            impeded_s=firm["impeded_s"],
            detected_s=firm["detected_s"],
            detection_delay_s=firm["detected_s"] - firm["impeded_s"],
        )
    return out


def add_reproduction(results: dict, *, units_free: Mapping, kc_unit: str, Kc_log, zc_log) -> dict:
    """A Ch. 5 reproduction's additions to the results: the largest free error under each
    reading of the unit of Kc, the declared unit, and Kc, zc recovered from the logs."""
    results.update(
        free_error_by_kc_unit_kohm=dict(units_free),
        kc_unit=kc_unit,
        threshold_kohm=results["threshold"],
        kc_from_logs_psi_per_kohm=Kc_log,
        zc_from_logs=zc_log,
    )
    return results


def scalars(results: Mapping) -> str:
    """The results' scalar entries on one line (rounded)."""
    return ", ".join(
        f"{k} = {v:.3g}" if isinstance(v, float) else f"{k} = {v}"
        for k, v in results.items()
        if not isinstance(v, dict)
    )


def check_consistency(logs: Logs, T_onboard: Mapping, raw_dir: str, unit_y: str) -> None:
    """The data's own consistency (any dataset): the command stays inside the declared
    actuator range, and no logged touch rises before |error| exceeds the declared threshold.

    Raises:
        ValueError: naming the file, the run and the declared value that disagree.
    """
    runs, meta = logs.runs, logs.meta
    lo, hi = logs.setup.actuator_limits or (-np.inf, np.inf)
    if not runs.samples[logs.p_cmd].between(lo - 1e-9, hi + 1e-9).all():
        raise ValueError(
            f"{raw_dir}/runs.csv: {logs.p_cmd} leaves the actuator range [{lo}, {hi}] declared "
            "in setup.json"
        )
    for r in meta.index:  # a detector cannot fire before the error crosses its threshold
        g, T = runs.run(r), T_onboard.get(meta.loc[r, "reference_kind"])
        if (
            T is not None
            and g.touch.any()
            and not (g.error.abs() > T)[: int(np.argmax(g.touch)) + 1].any()
        ):
            raise ValueError(
                f"run {r}: the logged touch rises at {g.t_s[g.touch].min():g} s before |error| "
                f"exceeds the on-board threshold {T:g} {unit_y} of setup.json / runs_meta.csv: "
                "the declared threshold is not the detector's"
            )


def your_finger_table(
    logs: Logs,
    raw_dir: str,
    units: Mapping,
    results: Mapping,
    *,
    free: FreeMotion,
    max_free: Mapping,
    T_sel: Mapping,
    threshold_margin: float,
    reach: pd.DataFrame,
    sat_stats: Mapping,
    touch: Mapping,
    opposite: Mapping,
    csign,
    replay: Mapping,
) -> pd.DataFrame:
    """The summary of a finger of your own: quantity, value, unit."""
    Y, PU = units["y"], units["p"]
    rows = [
        ("dataset", raw_dir, ""),
        ("sample time h", logs.h, "s"),
        ("controllers declared", ", ".join(logs.setup.controllers) or "none", ""),
        (
            "largest |replay − log| of the command",
            max(replay.values()) if replay else "not replayed",
            PU,
        ),
    ]
    rows += [
        (f"tracking {o}: max |error|", v["max |error|"], Y)
        for o, v in reach.to_dict("index").items()
    ]
    rows += [(f"saturation: {k}", v, "s" if k.endswith("(s)") else Y) for k, v in sat_stats.items()]
    for k in free.kinds:
        rows += [
            (f"free {k}: largest |error|", max_free[k], Y),
            (f"free {k}: selected threshold (1 + {threshold_margin:g}) × max", T_sel[k], Y),
            (f"free {k}: on-board threshold", free.T_onboard.get(k, "none"), Y),
        ]
    rows += [
        (
            "touch events in free runs (logged / re-applied)",
            f"{results['false_detections_free']} / {results['false_detections_free_reapplied']}",
            f"of {len(free.names)} runs",
        )
    ]
    for key, row in touch.items():
        rows += [
            (f"{key} touch: detected", row["detected_s"], "s"),
            (f"{key} touch: settled", row["settle_s"], "s"),
            (f"{key} touch: held reference", row["held_ref"], Y),
            (f"{key} touch: held pressure", row["held_p"], PU),
            (f"{key} touch: mode after detection", row["mode after"], ""),
        ]
    n_free, n_touch = (sum(map(len, opposite[k].values())) for k in ("free", "touch"))
    rows += [
        ("contact sign", f"{csign.sign:+d} ({csign.word} sensor; {csign.source})", ""),
        (
            "opposite-sign excursions beyond T (free / touch runs)",
            f"{n_free} / {n_touch}",
            "events",
        ),
        ("scoring (impedance, delay)", results["scoring"], ""),
    ]
    table = pd.DataFrame(rows, columns=["quantity", "value", "unit"])
    table["value"] = [f"{v:.4g}" if isinstance(v, float) else v for v in table["value"]]
    return table
