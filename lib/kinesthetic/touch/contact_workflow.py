"""Notebook 07's plumbing around the Ch. 6 contact tasks (firm touch, edges by dragging,
tapping) on any finger's closed-loop logs: what a dataset holds, the measures of each task,
the results file and the summary of a finger of your own (as
:mod:`kinesthetic.touch.detection_workflow` is notebook 03's; the Ch. 7 soft finger is
:mod:`kinesthetic.touch.soft_contact_workflow`, the dissertation's rows
:mod:`kinesthetic.touch.published_contact`).

The computations the notebook shows — Eq. (6.16) by hand, the §6.5 debounce by hand, the
reach calibration, the error level against the box height, the tap ratio — stay in the
notebook; the detectors and edge pairing are :mod:`kinesthetic.touch.contact_tasks`.

Dissertation: §6.4.3–6.5 (Eq. 6.16–6.17, Fig. 6.11, 6.12, 6.14).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from kinesthetic.io import DataError, contact_sign, units
from kinesthetic.io.results import read_results
from kinesthetic.ledger import paper
from kinesthetic.touch import contact_tasks as ctk
from kinesthetic.touch.detection import DEBOUNCE

__all__ = [
    "ANTIWINDUP_COLUMNS",
    "TASKS",
    "Contact",
    "Drags",
    "FirmTouch",
    "antiwindup_table",
    "check_data",
    "describe",
    "drag_report",
    "drag_truth",
    "drags",
    "edge_report",
    "far_edge",
    "figure_titles",
    "firm_touch",
    "height_levels",
    "lag_behind_truth",
    "calibration_object",
    "results",
    "summary_text",
    "tap_entry",
    "your_finger_table",
]

TASKS = ("firm_touch", "drag", "tap")
#: the columns of :func:`antiwindup_table`
ANTIWINDUP_COLUMNS = [
    "run",
    "t_front_s",
    "saved_p",
    "held_p_min",
    "held_p_max",
    "max_abs_error_after_release",
    "abs_error_at_save",
    "min_abs_error_unsaved",
]
#: the dissertation's figure numbers in the titles of notebook 07's Ch. 6 figures
FIGURE_NUMBERS = {"firm": "Fig. 6.11c — ", "drag": "Fig. 6.12b — ", "tap": "Fig. 6.14b — "}


def figure_titles(reproduction: bool) -> dict[str, str]:
    """Title prefixes of the Ch. 6 figures: the dissertation's numbers on a reproduction."""
    return {k: (v if reproduction else "") for k, v in FIGURE_NUMBERS.items()}


@dataclass(frozen=True)
class Contact:
    """A dataset of contact-task logs as notebook 07 reads it.

    Attributes:
        runs, setup: :func:`kinesthetic.io.load_runs`, :func:`kinesthetic.io.load_setup`;
        unit: the signal unit; names: task → its runs; T: run → (offline threshold, source);
        sign: the contact sign; reproduction: setup.json says ``"reproduces": "ch6"``;
        drag_controller: the drags' controller entry of setup.json (None when not declared).
    """

    runs: object
    setup: object
    unit: str
    names: dict
    T: dict
    sign: contact_sign.ContactSign
    reproduction: bool
    drag_controller: dict | None

    @property
    def truth(self) -> bool:
        return self.runs.has_contact_truth

    def mode(self) -> str:
        mode = (
            "reproduction of " + self.setup.reproduces if self.setup.reproduces else "your finger"
        )
        return (
            f"mode: {mode}; contact_truth in the logs: {self.truth}; scene truth in setup.json: "
            f"{self.setup.has_truth}; runs: "
            + ", ".join(f"{t} {len(v)}" for t, v in self.names.items())
        )

    def table(self) -> pd.DataFrame:
        """The contact runs, with the columns of runs_meta a reader needs."""
        meta = self.runs.meta
        cols = ("task", "scene", "reference_kind", "period_s", "reference_level")
        rows = meta[meta.task.isin(TASKS)]
        return rows[[c for c in (*cols, "arm_motion", "threshold", "seed") if c in rows.columns]]


def describe(runs, setup, raw_dir: str, processed_dir: str, detect_threshold: float) -> Contact:
    """The :class:`Contact` of a loaded dataset: its contact runs, each run's offline threshold
    (:func:`kinesthetic.touch.contact_tasks.detection_threshold`: the parameter, runs_meta,
    setup.json, notebook 06's table) and the contact sign (setup.json, notebooks 04/01, the
    on-board controller's sign read off the logs).

    Raises:
        DataError: runs_meta.csv has no run with a contact task (names the tasks found).
    """
    names = {t: runs.select(task=t) for t in TASKS}
    if not any(names.values()):
        raise DataError(
            f"raw_dir={raw_dir!r}: runs_meta.csv has no run with task 'firm_touch', 'drag' or 'tap' "
            f"(tasks found: {sorted(set(runs.meta.task))})"
        )
    table06 = (read_results(processed_dir, "06_error_distributions_thresholds") or {}).get(
        "threshold"
    )
    contact = [n for t in TASKS for n in names[t]]
    T = {
        n: ctk.detection_threshold(runs.meta, n, setup.thresholds, table06, detect_threshold)
        for n in contact
    }
    slopes = {
        ctk.SIGN_SOURCE: ctk.controller_samples(runs, contact, {n: t for n, (t, _) in T.items()})
    }
    drag = names["drag"]
    declared = (
        drag
        and "controller" in runs.meta.columns
        and runs.meta.loc[drag[0], "controller"] in setup.controllers
    )
    return Contact(
        runs=runs,
        setup=setup,
        unit=units.signal_unit(setup, "signal unit"),
        names=names,
        T=T,
        sign=contact_sign.for_dataset(setup, processed_dir, slopes),
        reproduction=setup.reproduces == "ch6",
        drag_controller=setup.controller_entry(runs.meta.loc[drag[0], "controller"])
        if declared
        else None,
    )


def _when(t: float | None) -> str:
    return "never" if t is None else f"{t:.2f} s"


@dataclass(frozen=True)
class FirmTouch:
    """The firm-touch run of §6.4.3: Eq. (6.16) by hand (``k_hand``), the on-board block's
    detections (the offline one when none is logged), the firm hold, and with
    ``contact_truth`` the impeded time and the share of samples after ``hold_after_s`` in
    contact and in the firm mode."""

    run: str
    log: pd.DataFrame
    threshold: float
    k_hand: int | None
    detections: np.ndarray
    t_firm_mode: float | None
    t_impeded: float | None
    held_fraction: float | None
    hold_after_s: float
    scene: object

    @property
    def t_detect(self) -> float | None:
        return float(self.detections[0]) if self.detections.size else None

    @property
    def t_hand(self) -> float | None:
        return None if self.k_hand is None else float(self.log.t_s[self.k_hand])

    def report(self, unit: str) -> str:
        """What the log shows: Eq. (6.16) by hand against the logged block (which runs on |e|),
        the firm hold and, with contact_truth, the impeded time and the held contact."""
        logged = (
            ", no detection in the log"
            if self.t_detect is None
            else (" = " if self.t_detect == self.t_hand else ", the logged block (|e| > T) at ")
            + f"{self.t_detect:.2f} s (log)"
        )
        hold = (
            "no firm mode in the log"
            if self.t_firm_mode is None
            else f"firm hold from {self.t_firm_mode:.2f} s"
        )
        lines = [
            f"{self.run}: sign·e > T = {self.threshold:g} {unit} first at {_when(self.t_hand)} (by hand)"
            f"{logged}, {hold}"
        ]
        if self.held_fraction is not None:  # contact_truth logged
            lines.append(
                f"impeded at {_when(self.t_impeded)}; contact and firm mode at {100 * self.held_fraction:.0f} % "
                f"of the samples t > {self.hold_after_s} s"
            )
        else:
            lines.append(
                "no contact_truth in the logs: the delay behind the true contact and the held contact are not scored"
            )
        if self.scene is not None and self.scene.objects:
            box = self.scene.objects[0]
            lines.append(
                f"base yaw {np.degrees(self.scene.start.yaw):.1f}°, base {self.scene.start.z - box.height:.3f} m "
                f"above the {' × '.join(f'{s:.2f}' for s in box.parts[0].size)} m box"
            )
        return "\n".join(lines)

    def to_json(self) -> dict:
        return {
            "run": self.run,
            "threshold": self.threshold,
            "impeded_s": self.t_impeded,
            "detection_times_s": self.detections.tolist(),
            "firm_hold_from_s": self.t_firm_mode,
            "contact_held_fraction_after_s": None
            if self.held_fraction is None
            else {"t_s": self.hold_after_s, "fraction": self.held_fraction},
        }


def firm_touch(c: Contact, run: str, k_hand: int | None, hold_after_s: float) -> FirmTouch:
    """:class:`FirmTouch` of ``run``, given the first sample of Eq. (6.16) found by hand."""
    log = c.runs.run(run)
    det = ctk.detection_times(log)  # the on-board (latched) block's detections
    if not det.size and k_hand is not None:  # no on-board detection logged: the offline one
        det = log.t_s.to_numpy()[[k_hand]]
    firm_mode = log.loc[log["mode"] == "firm", "t_s"]
    t_impeded = held = None
    if c.truth:
        touched = log.loc[log.contact_truth, "t_s"]  # none: the finger never reached the box
        t_impeded = float(touched.iloc[0]) if len(touched) else None
        after = log[log.t_s > hold_after_s]
        held = float((after.contact_truth & (after["mode"] == "firm")).mean())
    return FirmTouch(
        run=run,
        log=log,
        threshold=c.T[run][0],
        k_hand=k_hand,
        detections=det,
        t_firm_mode=float(firm_mode.iloc[0]) if len(firm_mode) else None,
        t_impeded=t_impeded,
        held_fraction=held,
        hold_after_s=hold_after_s,
        scene=ctk.run_scene(c.runs.meta, run, c.setup),
    )


@dataclass(frozen=True)
class Drags:
    """The drag runs of §6.4.4–6.5 with the offline block on sign · e > T (debounced as on board,
    :func:`kinesthetic.touch.contact_tasks.with_detection`): per run its threshold, its log with
    ``contact_error``/``contact``/``opposite``, the front edges without debounce, the agreement
    with the on-board ``touch`` flag (where logged), the blocks found and the opposite-sign events.
    """

    names: list
    T: dict
    logs: dict
    raw_edges: dict
    agreement: dict
    blocks: dict
    opposite: dict


def drags(c: Contact) -> Drags:
    """:class:`Drags` of the dataset's drag runs."""
    names = c.names["drag"]
    T = {n: c.T[n][0] for n in names}
    logs = {
        n: ctk.with_detection(log, T[n], c.sign.sign, ctk.log_debounce(log.t_s, c.setup.h_s))
        for n, log in ((n, c.runs.run(n)) for n in names)
    }
    return Drags(
        names=names,
        T=T,
        logs=logs,
        raw_edges={
            n: int(
                ctk.transitions(ctk.contact_block(log.error, T[n], c.sign.sign, debounce=1))[0].size
            )
            for n, log in logs.items()
        },
        agreement={  # only where the logger recorded an on-board flag
            n: ctk.flag_agreement(log.contact, log.touch, log.t_s)
            for n, log in logs.items()
            if c.runs.has_touch_flag
        },
        blocks={n: ctk.detected_blocks(log, column="contact") for n, log in logs.items()},
        opposite={n: ctk.opposite_events(log) for n, log in logs.items()},
    )


def drag_report(c: Contact, d: Drags, debounce_fits: list, debounce_ok: bool) -> str:
    """What the drags' blocks say: the debounce lengths the logs admit, the agreement with the
    on-board flag (and the runs that disagree), the edges with and without debounce, the blocks
    (front and back base positions) and the opposite-sign excursions."""
    agree = {
        n: f"{a['sample_fraction']:.3f}, {a['events_matched']}/{a['onboard_events']} on-board, "
        f"{a['offline_events']} offline events"
        for n, a in d.agreement.items()
    }
    opp = pd.concat(d.opposite, names=["run", "event"])
    return "\n".join(
        [
            f"debounce lengths (1 … 12 samples) whose replay gives the on-board block of every drag: {debounce_fits}",
            f"hand-written debounce = contact_block replay = on-board touch: {debounce_ok}",
            " ".join(
                map(
                    str,
                    (
                        "offline vs on-board touch (share of samples; events within one sample period):"
                        if c.runs.has_touch_flag
                        else "no on-board touch flag in the log: the offline detection stands alone",
                        agree,
                        "| disagreeing runs:",
                        [n for n, a in d.agreement.items() if not a["agree"]] or "none",
                    ),
                )
            ),
            f"front edges without debounce (T crossings taken as they come): {d.raw_edges} "
            f"| with the 4-sample debounce: { {n: len(b) for n, b in d.blocks.items()} }",
            pd.concat(d.blocks, names=["run", "block"]).round(4).to_string(),
            f"opposite-sign excursions (sign·e < −T, not contacts; peak in {c.unit}): "
            + ("none" if opp.empty else "\n" + opp.round(4).to_string()),
        ]
    )


def drag_truth(c: Contact) -> tuple[object, pd.DataFrame | None]:
    """The first drag's scene and its objects' front/back edges along x (None, None without a
    drag run or scene truth in setup.json)."""
    names = c.names["drag"]
    scene = ctk.run_scene(c.runs.meta, names[0], c.setup) if names else None
    return scene, (ctk.true_edges(scene) if scene is not None and scene.objects else None)


def calibration_object(edges_true: pd.DataFrame, name: str, scene_name: str) -> str:
    """The object the reach is calibrated on: ``name``, else the first object (said so)."""
    if name in set(edges_true.object):
        return name
    first = str(edges_true.object[0])
    print(f"reach_object {name!r} is not an object of {scene_name}: calibrating on {first!r}")
    return first


def lag_behind_truth(log: pd.DataFrame, events: pd.DataFrame) -> np.ndarray | None:
    """Base travel (mm) from each true contact change (``contact_truth``: where the finger
    really met or left each box) to its detected edge; None when the counts differ."""
    truth = ctk.edge_events(log, column="contact_truth")
    if len(truth) != len(events):
        return None
    return 1e3 * (events["position_m"].to_numpy() - truth["position_m"].to_numpy())


def edge_report(
    c: Contact, reach: Mapping, lag: Mapping, predicted: pd.DataFrame, reach_object: str
) -> str:
    """The calibrated reach per run, the detection lag behind the true contact change (and in
    seconds at the drag speed: setup.json ``extra.drag_speed_mps``, on a reproduction the printed
    one) and the errors of the predicted edges."""
    lines = [
        "reach (m): " + str({n: {k: round(v, 4) for k, v in r.items()} for n, r in reach.items()})
    ]
    if lag:
        lag_mm = np.concatenate(list(lag.values()))
        printed = paper.value("ch6.drag_speed_mps") if c.reproduction else None
        speed = c.setup.extra.get("drag_speed_mps", printed)
        lines.append(
            f"detection lag behind the true contact change: {lag_mm.min():.1f} … {lag_mm.max():.1f} mm of base travel"
            + (
                f" ({lag_mm.min() / 1e3 / speed:.2f} … {lag_mm.max() / 1e3 / speed:.2f} s at {speed:g} m/s)"
                if speed
                else ""
            )
        )
        if (lag_mm <= 0).any():
            lines.append(
                f"{int((lag_mm <= 0).sum())} detected edge(s) at or before the true contact change"
            )
    if len(predicted):
        lines.append(
            f"predicted edges (objects other than {reach_object}): |error| ≤ "
            f"{predicted.error_mm.abs().max():.1f} mm, mean {predicted.error_mm.abs().mean():.1f} mm"
        )
    return "\n".join(lines)


def height_levels(d: Drags, edges_true: pd.DataFrame, reach: Mapping, p_cmd: str) -> pd.DataFrame:
    """Per scored drag and box: the mean contact-direction error while the block is set over
    the box (seen from the base through the calibrated reach) and the spread of the command.
    Dissertation: §6.5 (the error level "gives some insight into the height difference")."""
    rows = []
    for n in reach:
        log = d.logs[n]
        for _, b in edges_true.iterrows():
            on = log[
                (log.x_m >= b.front_m + reach[n]["front"])
                & (log.x_m < b.back_m + reach[n]["back"])
                & log.contact
            ]
            rows.append(
                {
                    "run": n,
                    "object": b.object,
                    "height_m": b.height_m,
                    "mean_contact_error": float(on.contact_error.mean()),
                    "p_cmd_spread": float(on[p_cmd].max() - on[p_cmd].min()),
                }
            )
    return pd.DataFrame(rows)


def antiwindup_table(d: Drags, p_cmd: str, save_below: float) -> pd.DataFrame:
    """Per box of every drag: the command saved the last time |e| < ``save_below`` before the
    front edge, the range of the command held while the block is set, the largest |e| in the 20
    samples after release, and the bracket of the save level the log gives: |e| of the last
    sample whose command is the held one, and the smallest |e| of the samples after it.
    Dissertation: §6.5 (save / freeze / restore)."""
    rows = []
    for n in d.names:
        log = d.logs[n]
        rises, falls = ctk.transitions(log.contact.to_numpy())
        p, abs_e = log[p_cmd].to_numpy(), log.error.abs().to_numpy()
        for a, b in zip(rises, falls):
            before = log.iloc[:a]
            saved = before.loc[before.error.abs() < save_below, p_cmd]
            held = log[p_cmd].iloc[a:b]
            same = np.flatnonzero(np.abs(p[:a] - p[a]) < 1e-9)  # samples with the held command
            k = int(same[-1]) if same.size else a  # the last of them (none: NaN below)
            rows.append(
                {
                    "run": n,
                    "t_front_s": log.t_s[a],
                    "saved_p": float(saved.iloc[-1]) if len(saved) else np.nan,
                    "held_p_min": held.min(),
                    "held_p_max": held.max(),
                    "max_abs_error_after_release": float(log.error.iloc[b : b + 20].abs().max()),
                    "abs_error_at_save": float(abs_e[k]) if k < a else np.nan,
                    "min_abs_error_unsaved": float(abs_e[k + 1 : a].min()) if a > k + 1 else np.nan,
                }
            )
    return pd.DataFrame(rows, columns=ANTIWINDUP_COLUMNS)


def far_edge(c: Contact, names: list) -> float | None:
    """The far edge (base x) of the tap runs' box, from the first run's scene truth (or None)."""
    scene = ctk.run_scene(c.runs.meta, names[0], c.setup) if names else None
    return scene.objects[0].footprint[1] if scene is not None and scene.objects else None


def tap_entry(c: Contact, run: str, far_edge_true: float | None) -> dict:
    """The taps of ``run`` (§6.5): the block replayed offline on |e| > T with the debounce, the
    detections (the on-board ones where logged, else the offline ones), the agreement with the
    flag, the approach and lateral speeds fitted to the base motion, the first detection, the
    detected distance and (with scene truth) the far edge's error."""
    T = c.T[run][0]
    log = c.runs.run(run)
    log = log.assign(offline=ctk.replay_edges(log.error, T))  # §6.5: |e| > T, debounced
    col = "touch" if log.touch.any() else "offline"
    ev = ctk.edge_events(log, column=col)
    det = ctk.detection_times(log, column=col)
    meta = c.runs.meta
    entry = {
        "period_s": float(meta.loc[run, "period_s"]) if "period_s" in meta.columns else None,
        "threshold": T,
        "threshold_source": c.T[run][1],
        "detected_from": "on-board touch" if col == "touch" else "offline |e| > T",
        "agreement_with_touch": ctk.flag_agreement(log.offline, log.touch, log.t_s)
        if c.runs.has_touch_flag
        else None,
        "detection_times_s": det.tolist(),
        "lateral_detections": max(int(det.size) - 1, 0),
        "detections_without_debounce": int(
            ctk.transitions(ctk.replay_edges(log.error, T, debounce=1))[0].size
        ),
    }
    if det.size:
        moved = log.t_s[(log.y_m - log.y_m.iloc[0]).abs() > 0]
        t_move = float(moved.iloc[0]) if len(moved) else 0.0
        approach = log[(log.t_s >= t_move) & (log.t_s < det[0])]
        lateral = log[log.t_s > det[0] + 0.5]
        entry.update(
            approach_detection_s=float(det[0]),
            approach_detection_base_y_m=float(log.y_m[ev.k[0]]),
            approach_speed_mps=float(-np.polyfit(approach.t_s, approach.y_m, 1)[0])
            if len(approach) > 1
            else None,
            lateral_speed_mps=float(np.polyfit(lateral.t_s, lateral.x_m, 1)[0])
            if len(lateral) > 1
            else None,
            far_edge_detected_m=float(ev.position_m.iloc[-1]),
            detected_distance_m=float(ev.position_m.iloc[-1] - log.x_m[ev.k[0]]),
        )
        if far_edge_true is not None:
            entry.update(
                far_edge_true_m=float(far_edge_true),
                far_edge_error_mm=float(1e3 * (ev.position_m.iloc[-1] - far_edge_true)),
            )
    return entry


def check_data(ft: FirmTouch | None, d: Drags | None, reproduction: bool) -> None:
    """The data's own consistency (pipeline checks, whatever the finger does): on a
    reproduction the latched on-board block first fires at the first |e| > T (its rule,
    Eq. 6.16 on |e|); every block has a front edge.

    Raises:
        ValueError: naming the run and what disagrees.
    """
    if reproduction and ft is not None and ft.t_detect is not None:
        over = np.flatnonzero(ft.log.error.abs().to_numpy() > ft.threshold)
        first = float(ft.log.t_s[over[0]]) if over.size else None
        if first != ft.t_detect:
            raise ValueError(
                f"run {ft.run}: the latched block's first detection ({ft.t_detect} s) is not the "
                f"first |e| > T = {ft.threshold:g} ({first} s): the logged block is not Eq. (6.16) "
                "with this T"
            )
    for n, b in (d.blocks if d is not None else {}).items():
        if not b.front_m.notna().all():
            raise ValueError(f"run {n}: a block without a front edge")


def results(
    c: Contact,
    *,
    ft: FirmTouch | None,
    drag: Drags | None,
    tap: Mapping,
    edges: Mapping,
    reach: Mapping,
    reach_object: str,
    lag: Mapping,
    predicted: pd.DataFrame | None,
    debounce_ok: bool | None,
    height_corr: Mapping,
    holds_saved: bool | None,
    edges_true: pd.DataFrame | None,
    far_edge_true: float | None,
    ratio: float | None,
) -> dict:
    """The contents of ``07_contact_tasks.json`` without the Ch. 7 parts and the summary (the
    papermill contract)."""
    scene_truth = {
        "firm_touch": ft is not None and ft.scene is not None,
        "drag": edges_true is not None,
        "tap": far_edge_true is not None,
    }
    runs, meta = c.runs, c.runs.meta
    agreement = drag.agreement if drag is not None else {}
    scored = predicted is not None and len(predicted)
    return {
        "mode": "reproduction" if c.reproduction else "your finger",
        contact_sign.RESULTS_KEY: c.sign.to_json(),
        "signal_unit": c.unit,
        "detection": {
            "debounce_samples": DEBOUNCE,
            "threshold": {n: T for n, (T, _) in c.T.items()},
            "threshold_source": {n: src for n, (_, src) in c.T.items()},
            "agreement_with_touch": None  # no on-board flag logged
            if not runs.has_touch_flag
            else {**agreement, **{n: t["agreement_with_touch"] for n, t in tap.items()}},
            "runs_disagreeing_with_touch": None
            if not runs.has_touch_flag
            else [n for n, a in agreement.items() if not a["agree"]]
            + [n for n, t in tap.items() if not t["agreement_with_touch"]["agree"]],
        },
        "scored": {"contact_truth": c.truth, "scene_truth": dict(scene_truth)},
        "firm_touch": None if ft is None else ft.to_json(),
        "drag": {
            n: {
                "reference": float(meta.loc[n, "reference_level"])
                if "reference_level" in meta.columns
                else None,
                "threshold": drag.T[n],
                "detected_from": "offline sign·e > T, debounced",
                "detection_times_s": drag.blocks[n]["t_front_s"].tolist(),
                "release_times_s": drag.blocks[n]["t_back_s"].dropna().tolist(),
                "blocks": drag.blocks[n][["front_m", "back_m", "length_m", "mean_error"]].to_dict(
                    "records"
                ),
                **(
                    {}
                    if n not in edges
                    else {
                        "reach_m": reach[n],
                        "reach_object": reach_object,
                        "edges": edges[n][
                            ["object", "edge", "detected_m", "true_m", "error_mm"]
                        ].to_dict("records"),
                    }
                ),
                "opposite_events": drag.opposite[n].to_dict("records"),
                "agreement_with_touch": agreement.get(n),
                **({"lag_behind_contact_mm": lag[n].tolist()} if n in lag else {}),
            }
            for n in (drag.names if drag is not None else [])
        },
        "drag_summary": None
        if drag is None or not drag.names
        else {
            "debounce_replay_matches_log": debounce_ok,
            "max_abs_edge_error_mm_predicted": float(predicted.error_mm.abs().max())
            if scored
            else None,
            "mean_abs_edge_error_mm_predicted": float(predicted.error_mm.abs().mean())
            if scored
            else None,
            "height_error_correlation": dict(height_corr),
            "antiwindup_holds_saved_command": holds_saved,
        },
        "tap": {n: dict(t) for n, t in tap.items()},
        "tap_detection_ratio_4s_2s": ratio,
    }


def summary_text(results: Mapping, ft: FirmTouch | None) -> str:
    """The results' summary lines, then the firm touch, the edges and the taps in one line each."""
    lines = [f"{s['label']}: {s['value']}  [{s['figure']}]" for s in results["summary"]]
    if ft is not None and ft.t_impeded is not None:
        lines.append(
            f"firm touch: impeded {ft.t_impeded:.2f} s, detected {_when(ft.t_detect)}, firm hold from "
            f"{_when(ft.t_firm_mode)}, contact held after {ft.hold_after_s:g} s: {ft.held_fraction:.0%} of samples"
        )
    ds = results["drag_summary"]
    if ds is not None and ds["max_abs_edge_error_mm_predicted"] is not None:
        lines.append(
            f"drag: edge error (predicted reach) max {ds['max_abs_edge_error_mm_predicted']:.1f} mm, mean "
            f"{ds['mean_abs_edge_error_mm_predicted']:.1f} mm; height–error correlation "
            + ", ".join(f"{n} {v:.3f}" for n, v in ds["height_error_correlation"].items())
            + f"; command held at the saved value: {ds['antiwindup_holds_saved_command']}"
        )
    if results["tap_detection_ratio_4s_2s"] is not None:
        lines.append(f"tap: detections 4 s / 2 s = {results['tap_detection_ratio_4s_2s']:.2f}")
    return "\n".join(lines)


def your_finger_table(
    c: Contact, ft: FirmTouch | None, drag: Drags | None, edges: Mapping, tap: Mapping
) -> pd.DataFrame:
    """The summary of a finger of your own: what the logs show, no dissertation numbers."""
    rows = []
    if ft is not None:
        rows.append(("firm_touch", ft.run, "first detection (s)", ft.t_detect))
        rows.append(("firm_touch", ft.run, "firm hold from (s)", ft.t_firm_mode))
    for n in drag.names if drag is not None else []:
        b, opp = drag.blocks[n], drag.opposite[n]
        rows.append(("drag", n, "objects found (debounced blocks)", len(b)))
        rows += [
            (
                "drag",
                n,
                f"block {i + 1}: front … back base position (m)",
                f"{r.front_m:.4f} … {r.back_m:.4f}",
            )
            for i, r in b.iterrows()
        ]
        rows.append(
            (
                "drag",
                n,
                f"opposite-sign events, not contacts: count, peak ({c.unit})",
                f"{len(opp)}, " + (f"{opp.peak.max():.3g}" if len(opp) else "–"),
            )
        )
        rows.append(
            (
                "drag",
                n,
                "offline block = on-board touch (share of samples)",
                round(drag.agreement[n]["sample_fraction"], 3)
                if n in drag.agreement
                else "no on-board flag logged",
            )
        )
        if n in edges:
            rows.append(
                (
                    "drag",
                    n,
                    "mean |edge error| after the reach calibration (mm)",
                    round(float(edges[n].error_mm.abs().mean()), 1),
                )
            )
    rows += [
        ("tap", n, "detections (approach + lateral)", len(t["detection_times_s"]))
        for n, t in tap.items()
    ]
    return pd.DataFrame(rows, columns=["task", "run", "what", "value"])
