"""§6.4.2 and §7.5.2 as printed against notebook 06's computations: the printed thresholds and
maxima, the Ch. 6 suite by group, the Fig. 7.6 measures per run, the look-up table and false
alarms of both chapters, their results keys and the closing-table rows.

Dissertation: §6.4.2 (Fig. 6.9, 6.10), §7.5.1–7.5.2 (Fig. 7.6, 7.7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from kinesthetic.ledger import paper, report
from kinesthetic.touch import detection

__all__ = [
    "P6",
    "P7",
    "PUBLISHED_T",
    "INPUTS6",
    "INPUTS7",
    "PANELS_69",
    "GROUPS_610",
    "Ch6Suite",
    "ch6_suite",
    "max_line",
    "orientation_table",
    "rule_thresholds",
    "lookup_table",
    "chapter_sets",
    "chapter_false_alarms",
    "chapter_results",
    "suite_lines",
    "ch6_rows",
    "ch7_rows",
    "orientation_rows",
    "prediction_rows",
]

P6 = {
    k: paper.value(f"ch6.{k}")
    for k in ("free_motion_runs", "threshold_constant", "threshold_ramp", "max_free_error_ramp")
}
P7 = {
    k: paper.value(f"ch7.{k}")
    for k in (
        "free_motion_runs",
        "threshold_constant_kohm",
        "max_free_error_constant_kohm",
        "threshold_periodic_kohm",
        "max_free_error_periodic_kohm",
        "reference_period_s",
        "arm_speed_mps",
        "A",
        "B",
        "Kc",
        "zc1",
        "zc2",
        "h_s",
    )
}
#: chapter → reference kind → the printed T
PUBLISHED_T = {
    "ch6": {"constant": P6["threshold_constant"], "triangle": P6["threshold_ramp"]},
    "ch7": {"constant": P7["threshold_constant_kohm"], "triangle": P7["threshold_periodic_kohm"]},
}
#: the printed values the simulations and the analysis were built from (inputs, not checks)
INPUTS6 = ["ch6.free_motion_runs", "ch6.threshold_constant", "ch6.threshold_ramp"]
INPUTS7 = [
    "ch7.free_motion_runs",
    "ch7.reference_period_s",
    "ch7.arm_speed_mps",
    "ch7.threshold_constant_kohm",
    "ch7.threshold_periodic_kohm",
    "ch7.A",
    "ch7.B",
    "ch7.h_s",
    "ch7.Kc",
    "ch7.zc1",
    "ch7.zc2",
]
#: Fig. 6.9's panels: letter, group, mount
PANELS_69 = [
    ("a₁", "constant", "horizontal"),
    ("a₂", "constant", "vertical"),
    ("b₁", "triangle 4 s", "horizontal"),
    ("b₂", "triangle 4 s", "vertical"),
    ("c₁", "triangle 2 s", "horizontal"),
    ("c₂", "triangle 2 s", "vertical"),
    ("d", "wrist roll (4 s + 2 s)", "horizontal"),
]
#: the groups of Fig. 6.10b–e
GROUPS_610 = ["constant", "triangle 4 s", "triangle 2 s", "wrist roll (4 s + 2 s)"]
_NOT_READ_BACK = (
    "the rule reads the free runs' errors; the simulation uses the printed T only for its "
    "on-board detection flag, which no free run raises (0 false alarms below), so those errors "
    "do not depend on it"
)


@dataclass
class Ch6Suite:
    """The 20 free runs of the Ch. 6 suite: meta with its group (constant, triangle 4 s / 2 s,
    wrist roll), the watched errors, per group and per kind the largest |e|, per run the
    largest, and the spread within a reference against the gap between references."""

    free: pd.DataFrame
    errors: pd.DataFrame
    by_group: pd.DataFrame
    max_by_kind: pd.Series
    run_max: pd.Series
    periods: list
    spread: float
    gap: float

    def line(self) -> str:
        return (
            f"{len(self.free)} free-motion runs; max |e| constant {self.max_by_kind['constant']:.3f} mm, "
            f"ramp (triangles) {self.max_by_kind['triangle']:.3f} mm"
        )

    def spread_line(self) -> str:
        return (
            f"largest |e| per run: spread within a reference {self.spread:.3f} mm (arm motion, "
            f"mount, curl direction), smallest gap between the references' means {self.gap:.3f} mm"
        )


def ch6_suite(ch6, settled_after_s: float) -> Ch6Suite:
    """The Ch. 6 suite's free runs by group (from ``period_s`` and ``arm_motion``), t > settled."""
    free6 = ch6.meta[ch6.meta.task == "free_motion"].copy()
    free6["group"] = np.where(
        free6.reference_kind == "constant",
        "constant",
        np.where(
            free6.arm_motion.str.startswith("wrist"),
            "wrist roll (4 s + 2 s)",
            "triangle " + free6.period_s.map("{:g} s".format),
        ),
    )
    e6 = ch6.samples[ch6.samples.run.isin(free6.index) & (ch6.samples.t_s > settled_after_s)].merge(
        free6[["group", "reference_kind"]], left_on="run", right_index=True
    )
    by_group = e6.groupby("group").error.agg(
        runs=lambda e: e6.loc[e.index, "run"].nunique(),
        samples="size",
        max_abs=lambda e: e.abs().max(),
        std="std",
    )
    max6 = e6.groupby("reference_kind").error.apply(lambda e: e.abs().max())
    run_max = e6.groupby("run").error.apply(lambda e: e.abs().max())
    groups = {
        g: run_max[free6.index[free6.group == g]]
        for g in ("constant", "triangle 4 s", "triangle 2 s")
    }
    periods = sorted(free6.loc[free6.reference_kind == "triangle", "period_s"].unique())
    for p in periods:  # the wrist-roll runs join the arm-up runs of their period
        wrist = free6.index[free6.group.str.startswith("wrist") & (free6.period_s == p)]
        groups[f"triangle {p:g} s"] = pd.concat([groups[f"triangle {p:g} s"], run_max[wrist]])
    spread = max(float(m.max() - m.min()) for m in groups.values())  # arm motion, mount, curl
    means = sorted(float(m.mean()) for m in groups.values())
    gap = min(b - a for a, b in zip(means, means[1:]))  # between references
    return Ch6Suite(free6, e6, by_group, max6, run_max, periods, spread, gap)


def max_line(max_free: pd.Series, base_speed: float) -> str:
    """The Ch. 7 suite's largest free errors against the printed ones."""
    return (
        f"max |e|: constant {max_free['constant']:.2f} kΩ (text {P7['max_free_error_constant_kohm']:g}), "
        f"6 s triangle {max_free['triangle']:.2f} kΩ (text {P7['max_free_error_periodic_kohm']:g}); "
        f"largest base speed {base_speed:.4f} m/s"
    )


def _turns(t: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The direction changes of a reference: sign changes of its slope."""
    slope = np.sign(np.diff(ref))
    return t[1:-1][(slope[1:] != slope[:-1]) & (slope[1:] != 0) & (slope[:-1] != 0)]


def orientation_table(
    orient, orient_setup, settled_after_s: float, settle_window_s: float
) -> tuple[pd.DataFrame, dict]:
    """Fig. 7.6 per run (triangle and sinusoid, each orientation), for t > settled: the largest
    |e|, the largest |e| in the window before each direction change, the command's range;
    and the columns the figure plots (``p_cmd``, ``p_meas``, the window's column, the limits)."""
    o_meta = orient.meta[orient.meta.reference_kind.isin(["triangle", "sinusoid"])]
    groups = dict(tuple(orient.samples.groupby("run", sort=False)))
    kpa = orient.pressure_unit == "kpa"
    cols = {
        "p_cmd": "p_cmd_kpa" if kpa else "p_cmd",
        "p_meas": "p_meas_kpa" if kpa else "p_meas",
        "before": f"max |e| in the {settle_window_s:g} s before a change (kΩ)",
        "limits": orient_setup.actuator_limits or (-np.inf, np.inf),  # the regulator's range
    }
    rows = []
    for rid, m in o_meta.iterrows():
        df = groups[rid]
        t, ref, e, p = (df[c].to_numpy() for c in ("t_s", "ref", "error", cols["p_cmd"]))
        turns = _turns(t, ref)
        turns = turns[turns > settled_after_s + settle_window_s]
        before = (
            np.concatenate([np.abs(e[(t >= c - settle_window_s) & (t < c)]) for c in turns])
            if turns.size
            else np.array([np.nan])
        )
        w = t > settled_after_s
        rows.append(
            {
                "run": rid,
                "reference_kind": m.reference_kind,
                "orientation": m.orientation,
                "direction changes": turns.size,
                "max |e| (kΩ)": float(np.abs(e[w]).max()),
                cols["before"]: float(before.max()),
                "p min (kPa)": float(p[w].min()),
                "p max (kPa)": float(p[w].max()),
            }
        )
    return pd.DataFrame(rows).set_index("run"), cols


def rule_thresholds(table_errors7: dict, ch6: Ch6Suite, rule_margin: float) -> tuple[dict, dict]:
    """Per chapter the free errors per kind and the rule's look-up table max·(1 + margin)."""
    free_errors = {
        "ch6": {
            k: ch6.errors.loc[ch6.errors.reference_kind == k, "error"]
            for k in ("constant", "triangle")
        },
        "ch7": {k: table_errors7[k] for k in ("constant", "triangle")},
    }
    rule = {
        ch: detection.threshold_table(d, rule_margin, relative=True)
        for ch, d in free_errors.items()
    }
    return free_errors, rule


def lookup_table(free_errors: dict, rule_ch: dict, rule_margin: float) -> pd.DataFrame:
    """Both chapters' look-up tables: the printed T and max beside the reproduced ones."""
    published_max = {
        ("ch6", "triangle"): P6["max_free_error_ramp"],
        ("ch7", "constant"): P7["max_free_error_constant_kohm"],
        ("ch7", "triangle"): P7["max_free_error_periodic_kohm"],
    }
    lookup = pd.DataFrame(
        [
            {
                "chapter": ch,
                "reference kind": k,
                "unit": "mm" if ch == "ch6" else "kΩ",
                "max |e| (text)": published_max.get((ch, k), np.nan),
                "max |e| (reproduced)": float(np.abs(free_errors[ch][k]).max()),
                "T (text)": detection.lookup_threshold(PUBLISHED_T[ch], k),
                f"T rule (+{rule_margin:.0%})": detection.lookup_threshold(rule_ch[ch], k),
            }
            for ch in ("ch6", "ch7")
            for k in ("constant", "triangle")
        ]
    )
    lookup["T (text) / max (reproduced)"] = lookup["T (text)"] / lookup["max |e| (reproduced)"]
    return lookup


LABELS = ("published T", "rule T", "suite max")


def chapter_sets(
    err6, free_e7: dict, free_errors: dict, rule_ch: dict, max_free, n_free, settled_after_s: float
) -> dict:
    """(chapter, kind) → (runs, {label: T}): the published T, the rule's and the suite max, on
    the Ch. 6 repeats of its suite and the Ch. 7 free error runs."""
    ch6 = {
        ("ch6", k): (
            err6.arrays(err6.select(role="free", reference_kind=k)[:n_free], t_min=settled_after_s),
            dict(
                zip(
                    LABELS,
                    (
                        PUBLISHED_T["ch6"][k],
                        rule_ch["ch6"][k],
                        float(np.abs(free_errors["ch6"][k]).max()),
                    ),
                )
            ),
        )
        for k in ("constant", "triangle")
    }
    ch7 = {
        ("ch7", k): (
            free_e7[k],
            dict(zip(LABELS, (PUBLISHED_T["ch7"][k], rule_ch["ch7"][k], max_free[k]))),
        )
        for k in ("constant", "triangle")
    }
    return ch6 | ch7


def chapter_false_alarms(entries: dict) -> dict:
    """Chapter → kind → the published T's entry, and kind_at_suite_max → the suite max's."""
    return {
        ch: {k: entries[(ch, k, "published T")] for k in ("constant", "triangle")}
        | {k + "_at_suite_max": entries[(ch, k, "suite max")] for k in ("constant", "triangle")}
        for ch in ("ch6", "ch7")
    }


def chapter_results(
    *,
    ch6: Ch6Suite,
    max_free,
    rule_ch: dict,
    false_alarm: dict,
    reference: dict,
    sigma: dict,
    orient_table,
) -> dict:
    """The results keys of the reproduction, per chapter."""
    return {
        "max_free_error": {
            "ch6": {k: float(v) for k, v in ch6.max_by_kind.items()},
            "ch7": {k: float(v) for k, v in max_free.items()},
        },
        "threshold": {ch: {k: float(v) for k, v in PUBLISHED_T[ch].items()} for ch in PUBLISHED_T},
        "threshold_rule": {ch: {k: float(v) for k, v in d.items()} for ch, d in rule_ch.items()},
        "false_alarm_rate": false_alarm,
        "ch7_reference": reference,
        "residual_sigma_kohm": sigma,
        "ch7_orientations": orient_table.reset_index().to_dict(orient="records")
        if orient_table is not None
        else None,
    }


def _above(false_alarm: dict, ch: str, suite_max) -> bool:
    """No free run of the repeats exceeds the printed T, nor does the suite's largest |e|."""
    kinds = ("constant", "triangle")
    return all(false_alarm[ch][k]["per_run"]["k"] == 0 for k in kinds) and all(
        suite_max[k] < PUBLISHED_T[ch][k] for k in kinds
    )


def suite_lines(data, s6: Ch6Suite, base_speed: float) -> list[str]:
    """The two suites' run counts against the printed ones, the Ch. 7 period, base speed and Kc."""
    meta, kch = data.suite.meta, float(data.D.num[0][0][0])
    free7 = meta[meta.task == data.free_task]
    period = float(meta.loc[meta.reference_kind == "triangle", "period_s"].iloc[0])
    return [
        f"Ch. 6 free-motion runs in the dataset: {len(s6.free)} (printed {P6['free_motion_runs']})",
        f"Ch. 7 suite: {len(free7)} free-motion runs (printed {P7['free_motion_runs']}), period "
        f"{period:g} s, largest base speed {base_speed:.4f} m/s, controller Kc·h = {kch:.4f} "
        f"(Kc = {kch / data.h:.3f})",
    ]


def _fa_counts(false_alarm: dict, ch: str) -> str:
    return ", ".join(
        f"{k} {false_alarm[ch][k]['per_run']['k']}/{false_alarm[ch][k]['per_run']['n']}"
        for k in ("constant", "triangle")
    )


def ch6_rows(
    s6: Ch6Suite, rule_ch: dict, false_alarm: dict, rule_margin: float, settled_after_s: float
) -> list[dict]:
    """The Ch. 6 closing rows (§6.4.2): the largest ramp error, the rule's thresholds and the
    claims on the errors' shape."""
    max6, T6 = s6.max_by_kind, PUBLISHED_T["ch6"]
    tri6 = {
        p: float(
            s6.run_max[
                s6.free.index[(s6.free.reference_kind == "triangle") & (s6.free.period_s == p)]
            ].max()
        )
        for p in s6.periods
    }
    short, long_ = s6.periods[0], s6.periods[-1]
    arm_up_tri2 = s6.run_max[s6.free.index[(s6.free.group == "triangle 2 s")]]
    return [
        report.check(
            "Ch. 6 max free ramp error |e_max| (mm)",
            "ch6.max_free_error_ramp",
            max6["triangle"],
            evidence="calibrated",
            note=f"the triangles' range (20 → 29 mm) was chosen so that the arm-up 2 s triangles give it "
            f"({arm_up_tri2.min():.2f}–{arm_up_tri2.max():.2f} mm); the largest, {max6['triangle']:.2f} mm, is the "
            f"2 s wrist-roll run",
        ),
        report.check(
            "Ch. 6 T ramp by the rule: max·(1 + margin) (mm)",
            "ch6.threshold_ramp",
            rule_ch["ch6"]["triangle"],
            evidence="calibrated",
            note=f"margin {rule_margin:.0%} on the calibrated max",
            not_read_back=_NOT_READ_BACK,
        ),
        report.check(
            "Ch. 6 T constant by the rule: max·(1 + margin) (mm)",
            "ch6.threshold_constant",
            rule_ch["ch6"]["constant"],
            evidence="physics",
            note=f"max free constant error {max6['constant']:.3f} mm: T = 1 mm is "
            f"{T6['constant'] / max6['constant']:.0f}× it, not 'slightly above' — the text's margin "
            "for the control effort of returning to the reference after a contact ('the threshold can be smaller')",
            not_read_back=_NOT_READ_BACK,
        ),
        report.claim(
            "Ch. 6 constant reference: error very close to zero once settled (Fig. 6.9a)",
            "ch6.constant_error_near_zero",
            max6["constant"] < 0.1 * T6["constant"],
            evidence="physics",
            note=f"max |e| for t > {settled_after_s:g} s over the 6 constant runs {max6['constant']:.3f} mm, "
            f"against a tenth of T = {T6['constant']:g} mm",
        ),
        report.claim(
            "Ch. 6 ramp references: error an order of magnitude larger (Fig. 6.9b–d)",
            "ch6.ramp_error_order_larger",
            round(np.log10(max6["triangle"] / max6["constant"])) >= 1,
            evidence="calibrated",
            note=f"max |e| triangles {max6['triangle']:.2f} mm vs constant {max6['constant']:.3f} mm: "
            f"{max6['triangle'] / max6['constant']:.0f}×, nearest power of ten ≥ 10 — the triangle span "
            "was chosen so that its largest error is the printed 2.5 mm (calibrated), which sets the ratio",
        ),
        report.claim(
            "Ch. 6 shorter period, larger error (Fig. 6.9b–d)",
            "ch6.shorter_period_larger_error",
            tri6[short] > tri6[long_],
            evidence="physics",
            note=f"max |e| of the {short:g} s triangles {tri6[short]:.2f} mm "
            f"vs the {long_:g} s ones "
            f"{tri6[long_]:.2f} mm",
        ),
        report.claim(
            "Ch. 6 the arm's motion has little effect; the reference decides (Fig. 6.9)",
            "ch6.arm_motion_little_effect",
            s6.spread < s6.gap,
            evidence="physics",
            note=f"per-run max |e| spreads by {s6.spread:.3f} mm among runs sharing a reference (arm up or wrist roll, "
            f"mount, curl direction), the references' means are ≥ {s6.gap:.3f} mm apart",
        ),
        report.claim(
            "Ch. 6 the thresholds lie above every free error (the suite and its repeats)",
            "ch6.thresholds_above_free_errors",
            _above(false_alarm, "ch6", max6),
            evidence="calibrated",
            note="true by calibration: the triangle span was chosen so that the largest free error stays "
            "at the printed 2.5 mm, below T = 3 mm. Free runs of ch6_free_errors whose |e| exceeds T: "
            + _fa_counts(false_alarm, "ch6")
            + f"; the suite's largest |e|: constant {max6['constant']:.3f} mm, triangle "
            f"{max6['triangle']:.2f} mm",
        ),
    ]


def ch7_rows(
    *,
    max_free,
    rule_ch: dict,
    false_alarm: dict,
    reference: dict,
    rule_margin: float,
) -> list[dict]:
    """The Ch. 7 closing rows of the suite (§7.5.2): the maxima, the rule's thresholds, the
    order of magnitude between them and the thresholds against the free error runs."""
    T7, span, ratio = PUBLISHED_T["ch7"], reference["span_kohm"], reference["error_to_span"]
    return [
        report.check(
            "Ch. 7 max free constant error (kΩ)",
            "ch7.max_free_error_constant_kohm",
            max_free["constant"],
            evidence="calibrated",
            note="equation-noise level scaled to give it (README)",
        ),
        report.check(
            "Ch. 7 max free periodic error (kΩ)",
            "ch7.max_free_error_periodic_kohm",
            max_free["triangle"],
            evidence="calibrated",
            note=f"triangle span {span:.0f} kΩ chosen to give it: noise-free the max error is {ratio:.3f}·span "
            f"(span {reference['span_implied_kohm']:.0f} kΩ for {P7['max_free_error_periodic_kohm']:g}), "
            f"the noise adds ≈ {max_free['triangle'] - ratio * span:.1f} kΩ; "
            f"≈ {reference['span_kpa_at_dc']:.1f} kPa at DC",
        ),
        report.check(
            "Ch. 7 T periodic by the rule: max·(1 + margin) (kΩ)",
            "ch7.threshold_periodic_kohm",
            rule_ch["ch7"]["triangle"],
            evidence="calibrated",
            note=f"margin {rule_margin:.0%} on the calibrated max",
            not_read_back=_NOT_READ_BACK,
        ),
        report.check(
            "Ch. 7 T constant by the rule: max·(1 + margin) (kΩ)",
            "ch7.threshold_constant_kohm",
            rule_ch["ch7"]["constant"],
            evidence="calibrated",
            note=f"the text calls T = {T7['constant']:g} 'slightly larger' than the max "
            f"{P7['max_free_error_constant_kohm']:g}, but it is "
            f"{T7['constant'] / max_free['constant']:.2f}× the reproduced max, "
            f"while {T7['triangle']:g} is "
            f"{T7['triangle'] / max_free['triangle']:.2f}× the periodic one; "
            "the text gives no reason for the extra margin",
            not_read_back=_NOT_READ_BACK,
        ),
        report.claim(
            "Ch. 7 constant reference: error an order of magnitude smaller than the periodic's (Fig. 7.7b–c)",
            "ch7.constant_error_order_smaller",
            round(np.log10(max_free["triangle"] / max_free["constant"])) >= 1,
            evidence="calibrated",
            note=f"max |e| {max_free['triangle']:.1f} vs {max_free['constant']:.2f} kΩ: "
            f"{max_free['triangle'] / max_free['constant']:.1f}×, nearest power of ten ≥ 10 (both maxima calibrated)",
        ),
        report.claim(
            "Ch. 7 the thresholds lie above every free error (the suite and the free error runs)",
            "ch7.thresholds_above_free_errors",
            _above(false_alarm, "ch7", max_free),
            evidence="calibrated",
            note="true by calibration: the triangle span and the equation noise were chosen for the "
            "printed maxima 20.4 and 2.7 kΩ, below T = 22 and 4. Free error runs whose |e| exceeds T: "
            + _fa_counts(false_alarm, "ch7")
            + f"; the suite's largest |e|: constant {max_free['constant']:.2f} kΩ, triangle "
            f"{max_free['triangle']:.2f} kΩ",
        ),
    ]


def orientation_rows(
    orient, table: pd.DataFrame, cols: dict, settled_after_s: float, settle_window_s: float
) -> list[dict]:
    """Fig. 7.6's two claims per orientation: the error settles between direction changes (each
    reference), the pressure stays within the regulator's range."""
    T_settled = P7["threshold_constant_kohm"]  # the free band of a constant reference (§7.5.2)
    p_lo, p_hi = cols["limits"]
    rows = []
    for o in ("down", "side", "up"):
        for kind in ("triangle", "sinusoid"):
            r = table[(table.reference_kind == kind) & (table.orientation == o)]
            if len(r):
                top = float(r[cols["before"]].iloc[0])
                why = (
                    ""
                    if top < T_settled
                    else " — a type-2 loop's error on a sinusoid follows its second derivative: "
                    "largest at the direction changes, zero half-way between them"
                )
                rows.append(
                    report.claim(
                        f"Ch. 7 {kind}, curling {o}: the error settles to ≈ 0 between direction changes (Fig. 7.6)",
                        "ch7.error_settles_between_direction_changes",
                        top < T_settled,
                        evidence="physics",
                        note=f"max |e| in the {settle_window_s:g} s before each of "
                        f"{int(r['direction changes'].iloc[0])} "
                        f"direction changes {top:.2f} kΩ, against T = {T_settled:g} kΩ{why}",
                    )
                )
        r = table[table.orientation == o]
        if len(r):
            gravity = float(orient.meta.loc[r.index, "gravity_kpa"].astype(float).mean())
            rows.append(
                report.claim(
                    f"Ch. 7 curling {o}: the pressure stays within the working range (Fig. 7.6)",
                    "ch7.pressure_within_working_range",
                    bool((r["p min (kPa)"] > p_lo).all() and (r["p max (kPa)"] < p_hi).all()),
                    evidence="physics",
                    note=f"command {r['p min (kPa)'].min():.1f}–{r['p max (kPa)'].max():.1f} kPa for t > "
                    f"{settled_after_s:g} s (both references) inside the regulator's {p_lo:g}–{p_hi:g} kPa; "
                    "the reference span is this simulation's choice; gravity acts on the physics finger's "
                    f"mass: {gravity:+.1f} kPa of command against curling down (gravity_kpa, measured)",
                )
            )
    return rows


def prediction_rows(
    detectors: dict, contact: dict, err_meta: pd.DataFrame, false_alarm: dict
) -> list[dict]:
    """Beyond the paper, the predictions of the simulated fingers as rows (they hold or not):
    T at the suite's maximum fires on new free runs (1/(m + 1)); per reference kind, on the
    physics contact runs, the one-sided detectors miss exactly the frontal pushes (arm motion z:
    the finger is bent further, an opposite-sign event), the fixed T misses at least those, and a
    residual detector is no later than the fixed T at equal false-alarm rate."""
    at_max = false_alarm["ch7"]["triangle_at_suite_max"]["per_run"]
    rows = [
        report.claim(
            "Ch. 7 a triangle T at the suite's maximum fires on new free runs",
            "other.ch7_zero_margin_fires",
            at_max["rate"] > 0.05,
            evidence="calibrated",
            note=f"{at_max['k']}/{at_max['n']} free error runs exceed the suite's largest triangle "
            f"error (3 runs: 1/(m + 1) = 25 % expected); the margin of T = 22 keeps them at 0 (ARX "
            "finger, its noise calibrated to the 2.7 kΩ, not to this rate)",
        )
    ]
    for kind in ("constant", "triangle"):
        dd = detectors[kind]
        frontal = int((err_meta.loc[list(contact[kind]), "arm_motion"] == "z").sum())
        missed = {d: dd[d]["missed"] for d in ("fixed", "model", "cusum")}
        delay = {d: dd[d]["median_delay_s"] for d in ("fixed", "model", "cusum")}
        of = f"{kind}: of {dd['fixed']['contacts']} physics contact runs {frontal} are frontal pushes"
        rows += [
            report.claim(
                f"Ch. 7 {kind}: the one-sided residual detectors miss exactly the frontal pushes",
                "other.ch7_one_sided_detectors_miss_frontal_pushes",
                missed["model"] == missed["cusum"] == frontal,
                evidence="physics",
                note=f"{of}; missed by the model detector {missed['model']}, its CUSUM "
                f"{missed['cusum']}",
            ),
            report.claim(
                f"Ch. 7 {kind}: the fixed threshold misses at least the frontal pushes",
                "other.ch7_fixed_threshold_misses_frontal_pushes",
                missed["fixed"] >= frontal,
                evidence="physics",
                note=f"{of}; missed by the fixed T = {dd['fixed']['threshold']:.2f} kΩ "
                f"{missed['fixed']}",
            ),
            report.claim(
                f"Ch. 7 {kind}: a residual detector is no later than the fixed threshold",
                "other.ch7_residual_detectors_no_later",
                min(delay["model"], delay["cusum"]) <= delay["fixed"],
                evidence="physics",
                note=f"median delays at zero false alarms on the calibration runs: model "
                f"{delay['model']:.2f} s, CUSUM {delay['cusum']:.2f} s, fixed {delay['fixed']:.2f} s",
            ),
        ]
    return rows
