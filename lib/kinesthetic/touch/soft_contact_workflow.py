"""Notebook 07's plumbing around the Ch. 7 contact tasks on the MuJoCo soft finger: the
dataset (``ch7_raw_dir``), the light and firm touches (§7.5.3), the drags over three boxes
with either anti-windup (§7.5.4) and the results they add (as
:mod:`kinesthetic.touch.contact_workflow` is the Ch. 6 part's).

Eq. (7.16)/(7.17) by hand and the error level against the box height stay in the notebook.

Dissertation: §7.5.3–7.5.4 (Eq. 7.15–7.18, Fig. 7.8, 7.9D–F).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from kinesthetic import paths
from kinesthetic.io import DataError, contact_sign, load_runs, load_setup
from kinesthetic.ledger import paper
from kinesthetic.touch import contact_tasks as ctk

__all__ = [
    "light_detected",
    "SoftContact",
    "SoftDrags",
    "SoftTouch",
    "add_results",
    "drags",
    "height_levels",
    "load",
    "touch",
]


@dataclass(frozen=True)
class SoftContact:
    """The Ch. 7 contact dataset: its logs, setup, the thresholds of the triangle (touch) and
    constant (drag) references, the free runs and the touch runs."""

    raw_dir: str
    runs: object
    setup: object
    T_tri: float
    T_const: float
    free_names: list
    touch_names: list

    @property
    def x(self) -> dict:
        return self.setup.extra

    def free_run(self, kind: str) -> pd.DataFrame:
        """The first free run with reference kind ``kind``."""
        return self.runs.run(
            [n for n in self.free_names if self.runs.meta.loc[n, "reference_kind"] == kind][0]
        )


def load(ch7_raw_dir: str) -> tuple[SoftContact | None, str]:
    """(the dataset, "") or (None, why the Ch. 7 section is skipped).

    Raises:
        DataError: a Ch. 7 reproduction whose logs lack ``contact_truth`` (the section scores
            against it).
    """
    if not ch7_raw_dir:
        return (
            None,
            "ch7_raw_dir is empty (a raw_dir of your own): the Ch. 7 soft finger is not analysed",
        )
    runs = load_runs(paths.input_dir(ch7_raw_dir, parameter="ch7_raw_dir"))
    setup = load_setup(ch7_raw_dir)
    if setup.reproduces != "ch7":
        return None, (
            f"ch7_raw_dir={ch7_raw_dir!r} does not declare reproduces 'ch7' in its setup.json: this "
            "section reproduces §7.5 on the shipped runs; a finger's own logs go to raw_dir (tasks "
            "firm_touch, drag, tap)"
        )
    if not runs.has_contact_truth:
        raise DataError(
            f"ch7_raw_dir={ch7_raw_dir!r}: the Ch. 7 section scores against contact_truth, which the logs lack"
        )
    return SoftContact(
        raw_dir=ch7_raw_dir,
        runs=runs,
        setup=setup,
        T_tri=setup.threshold("triangle"),
        T_const=setup.threshold("constant"),
        free_names=runs.select(task="free_motion"),
        touch_names=runs.select(task="touch_light") + runs.select(task="touch_firm"),
    ), ""


@dataclass(frozen=True)
class SoftTouch:
    """The touch runs of §7.5.3: per run (``rows``) the impeded time, the detection, its delay,
    the reference and pressure held over the last 1.5 s, whether contact was kept and the error
    at detection; the reading at the first contact and the free triangle's largest |e|."""

    rows: dict
    first_contact: pd.Series | None
    level: float | None
    max_free_tri: float
    free_detections: int
    scene: object

    def report(self, s: SoftContact) -> str:
        g, fc = s.x["finger_geometry"], self.first_contact
        met = (
            "the box is never met"
            if fc is None
            else f"box met at t = {fc.t_s:.2f} s, ΔR_c = {self.level:.1f} kΩ (reference {fc.ref:.1f} kΩ)"
        )
        return (
            f"resting tip {g['tip_height_m']:.4f} m above the table (printed {paper.value('ch5.tip_height_m')}), "
            f"{g['tip_rest_x_m']:.4f} m ahead of the base; {met}\n"
            f"the touch reference in free air: max |e| = {self.max_free_tri:.2f} kΩ < T = {s.T_tri:g} kΩ, "
            f"detections: {self.free_detections}"
        )


def light_detected(s: SoftContact | None) -> bool:
    """Whether the light-touch run's on-board block fires (Eq. 7.16 needs its sample k_T)."""
    return s is not None and bool(s.runs.run(s.runs.select(task="touch_light")[0]).touch.any())


def touch(s: SoftContact) -> SoftTouch:
    """:class:`SoftTouch` of the dataset; a touch never detected (or a box never met) gives
    None for what needs it."""
    runs = s.runs
    met = runs.run(s.touch_names[0]).query("contact_truth")
    first = met.iloc[0] if len(met) else None
    free = s.free_run("triangle")
    rows = {}
    for n in s.touch_names:
        log = runs.run(n)
        det, touched = ctk.detection_times(log), log.t_s[log.contact_truth]
        t_d = float(det[0]) if det.size else None
        imp = float(touched.iloc[0]) if len(touched) else None
        end = log[log.t_s > log.t_s.iloc[-1] - 1.5]
        rows[n] = {
            "impeded_s": imp,
            "detection_times_s": [] if t_d is None else [t_d],
            "delay_s": None if t_d is None or imp is None else t_d - imp,
            "held_ref_kohm": float(end.ref.mean()),
            "held_p_kpa": float(end[runs.p_cmd].mean()),
            "contact_kept": None if t_d is None else bool(log.contact_truth[log.t_s >= t_d].all()),
            "error_at_detection": None if t_d is None else float(log.error[log.t_s == t_d].iloc[0]),
        }
    return SoftTouch(
        rows=rows,
        first_contact=first,
        level=None if first is None else float(first.y),  # the reading at the first contact
        max_free_tri=float(free.error.abs().max()),
        free_detections=int(free.touch.sum()),
        scene=s.setup.scene(runs.meta.loc[s.touch_names[0], "scene"]),
    )


@dataclass(frozen=True)
class SoftDrags:
    """The drags of §7.5.4: per run (``rows``) the gap, the anti-windup, the true blocks, the
    fronts found on board and offline, the detection and release times, the opposite-sign events,
    the agreement with the on-board flag and, where every block is found, the reach, the edge
    errors and each edge's lag behind the true contact change; ``tables`` the edge errors; the
    contact sign; the free constant run's largest |e| after the block is armed."""

    rows: dict
    tables: list
    sign: contact_sign.ContactSign
    max_free_const: float
    free_const: pd.DataFrame

    def report(self, s: SoftContact) -> str:
        return (
            f"Ch. 7 contact sign {self.sign.sign:+d}, from {self.sign.source}\n"
            f"free constant reference, after the lead-in: max |e| = {self.max_free_const:.2f} kΩ < "
            f"T = {s.T_const:g} kΩ"
        )

    def table(self) -> pd.DataFrame:
        cols = [
            "gap_mm",
            "antiwindup",
            "blocks_true",
            "fronts_found",
            "fronts_found_offline",
            "detection_times_s",
        ]
        return pd.DataFrame(self.rows).T[cols]

    def edges(self) -> pd.DataFrame:
        """The edge errors of the runs whose every block was found, one table."""
        if not self.tables:
            cols = [
                "object",
                "height_m",
                "edge",
                "t_s",
                "base_m",
                "detected_m",
                "true_m",
                "error_mm",
            ]
            return pd.DataFrame(columns=[*cols, "run"])
        return pd.concat(self.tables, ignore_index=True)

    def lags(self) -> str:
        return (
            "lag of each detected edge behind the true contact change (mm of base travel):\n"
            + "\n".join(
                f"  {n:20s} {np.round(d['lag_behind_contact_mm'], 1).tolist()}"
                for n, d in self.rows.items()
                if "lag_behind_contact_mm" in d
            )
        )


def drags(s: SoftContact, processed_dir: str) -> SoftDrags:
    """:class:`SoftDrags` of the dataset (the offline block on sign · e > T, armed after the
    reference lead-in ``extra.edge_block_armed_s``; touching boxes form one block)."""
    runs = s.runs
    free_c = s.free_run("constant")
    armed_s = s.x.get("edge_block_armed_s", 0.0)
    T7 = {n: ctk.detection_threshold(runs.meta, n, s.setup.thresholds)[0] for n in runs.meta.index}
    sign = contact_sign.for_dataset(  # all the Ch. 7 runs
        s.setup, processed_dir, {ctk.SIGN_SOURCE: ctk.controller_samples(runs, list(T7), T7)}
    )
    rows, tables = {}, []
    for n in runs.select(task="drag"):
        log = runs.run(n)
        scene = s.setup.scene(runs.meta.loc[n, "scene"])
        blocks, boxes = ctk.true_edges(scene, merge_touching=True), ctk.true_edges(scene)
        ev, truth_ev = ctk.edge_events(log), ctk.edge_events(log, column="contact_truth")
        offline = ctk.with_detection(log, s.T_const, sign.sign, armed_s=armed_s)
        entry = {
            "gap_mm": round(
                1e3 * float((boxes.front_m.to_numpy()[1:] - boxes.back_m.to_numpy()[:-1]).min())
            ),
            "antiwindup": runs.meta.loc[n, "antiwindup"],
            "blocks_true": len(blocks),
            "fronts_found": int((ev.edge == "front").sum()),
            "detection_times_s": ev.loc[ev.edge == "front", "t_s"].tolist(),
            "release_times_s": ev.loc[ev.edge == "back", "t_s"].tolist(),
            "fronts_found_offline": len(ctk.detected_blocks(offline, column="contact")),
            "opposite_events": ctk.opposite_events(offline)[
                ["kind", "start_m", "end_m", "peak"]
            ].to_dict("records"),
            "agreement_with_touch": ctk.flag_agreement(offline.contact, offline.touch, offline.t_s),
        }
        if entry["fronts_found"] == len(blocks) and len(ev) == 2 * len(blocks):
            reach = ctk.reach_from(ev, blocks, blocks.object[0])
            err = ctk.edge_event_errors(ev, blocks, reach).assign(run=n)
            tables.append(err)
            entry.update(
                reach_m=reach,
                edges=err[["object", "edge", "detected_m", "true_m", "error_mm"]].to_dict(
                    "records"
                ),
                lag_behind_contact_mm=[_lag(e, truth_ev) for e in ev.itertuples()],
            )
        rows[n] = entry
    return SoftDrags(
        rows=rows,
        tables=tables,
        sign=sign,
        max_free_const=float(free_c[free_c.t_s >= armed_s].error.abs().max()),
        free_const=free_c,
    )


def _lag(event, truth_ev: pd.DataFrame) -> float:
    """Base travel (mm) from the last true contact change of the same kind (the truth flickers)
    to the detected edge ``event``; NaN when the edge comes before any such change."""
    before = truth_ev[(truth_ev.edge == event.edge) & (truth_ev.t_s <= event.t_s)].position_m
    return 1e3 * (event.position_m - before.iloc[-1]) if len(before) else np.nan


def height_levels(s: SoftContact, d: SoftDrags, edges: pd.DataFrame) -> pd.DataFrame:
    """Per box of the save/freeze/restore drags with gaps (each box found separately): the
    mean error while the on-board block is set over it. Dissertation: §7.5.4."""
    rows = []
    for n, entry in d.rows.items():
        if not (
            entry["antiwindup"] == "save_freeze_restore"
            and entry["gap_mm"] > 0
            and "edges" in entry
        ):
            continue
        log = s.runs.run(n)
        times = (
            edges[edges.run == n]
            .pivot_table(index=["object", "height_m"], columns="edge", values="t_s")
            .reset_index()
        )
        for _, b in times.iterrows():
            on = log[(log.t_s >= b.front) & (log.t_s < b.back) & log.touch]
            rows.append(
                {
                    "run": n,
                    "object": b.object,
                    "height_mm": 1e3 * b.height_m,
                    "mean_error_kohm": float(on.error.mean()),
                }
            )
    return pd.DataFrame(rows, columns=["run", "object", "height_mm", "mean_error_kohm"])


def add_results(
    results: dict, s: SoftContact, t: SoftTouch, d: SoftDrags, height_corr: Mapping
) -> dict:
    """The Ch. 7 parts of ``07_contact_tasks.json``: ``ch7_touch`` and ``ch7_drag``."""
    results["ch7_touch"] = {
        "threshold_kohm": s.T_tri,
        "contact_level_kohm": t.level,
        "max_free_error_kohm": t.max_free_tri,
        **t.rows,
    }
    results["ch7_drag"] = {
        "threshold_kohm": s.T_const,
        "max_free_error_kohm": d.max_free_const,
        **d.rows,
        "height_error_correlation": dict(height_corr),
    }
    return results
