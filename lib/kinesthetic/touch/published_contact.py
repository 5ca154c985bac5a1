"""The contact tasks of Ch. 6 and Ch. 7 as printed against notebook 07's computations: the
check that the runs were built from the printed scene and task parameters (inputs, not
checks), and the closing-table rows of §6.4.3–6.5 and §7.5.3–7.5.4.

Dissertation: §6.4.3–6.5 (Fig. 6.11, 6.12, 6.14), §7.5.3–7.5.4 (Fig. 7.8, 7.9D–F).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from kinesthetic.ledger import paper, report
from kinesthetic.touch import contact_tasks as ctk
from kinesthetic.touch.detection import DEBOUNCE

__all__ = [
    "INPUTS_CH6",
    "INPUTS_CH7",
    "check_ch6_inputs",
    "check_ch7_inputs",
    "check_notes",
    "closing_ch6",
    "closing_ch7",
    "free_errors_line",
]

#: the printed values the Ch. 6 runs were built from (inputs, not checks)
INPUTS_CH6 = tuple(
    f"ch6.{k}"
    for k in (
        "h_s",
        "firm_yaw_deg",
        "firm_height_above_box_m",
        "firm_box_m",
        "firm_period_s",
        "threshold_ramp",
        "firm_hold_s",
        "box_heights_m",
        "box_gaps_m",
        "drag_speed_mps",
        "drag_refs_mm",
        "drag_threshold_mm",
        "tap_box_m",
        "tap_approach_mps",
        "tap_lateral_mps",
        "tap_periods_s",
        "tap_thresholds_mm",
    )
)
#: the printed values the Ch. 7 runs were built from (inputs, not checks)
INPUTS_CH7 = (
    *(
        f"ch7.{k}"
        for k in (
            "h_s",
            "A",
            "B",
            "Kc",
            "zc1",
            "zc2",
            "threshold_periodic_kohm",
            "box_heights_mm",
            "box_gaps_mm",
            "map_box_footprint_m",
            "arm_speed_mps",
            "edge_pressure_kpa",
            "edge_threshold_kohm",
            "debounce_samples",
        )
    ),
    *(f"ch5.{k}" for k in ("box_side_m", "base_height_m", "tip_height_m", "tip_to_edge_m")),
)


def _p(key: str):
    return paper.value(key)


def _require(checks: list[tuple[str, bool, object, object]], dataset: str) -> None:
    """Raise one ValueError naming every input the runs do not carry as printed."""
    bad = [
        f"{what}: the runs give {got!r}, printed {printed!r}"
        for what, ok, got, printed in checks
        if not ok
    ]
    if bad:
        raise ValueError(
            f"{dataset}: the runs were not built from the printed inputs of a reproduction — "
            + "; ".join(bad)
        )


def _slope(log: pd.DataFrame, query: str, column: str) -> float:
    part = log.query(query)
    return float(np.polyfit(part.t_s, part[column], 1)[0])


def check_ch6_inputs(
    c, ft, drag, edges_true: pd.DataFrame, tap: Mapping, hand_ok: bool, raw_dir: str
) -> None:
    """A Ch. 6 reproduction's pipeline and inputs: the hand-written debounce = the library's
    replay (``hand_ok``; whether both give the on-board block is a result, not a check: the
    on-board block runs on |e|, the offline one on sign · e), and the runs use the printed
    scenes, speeds, references and thresholds listed under the closing table (the base speeds
    are fitted to the logged base motion).

    Raises:
        ValueError: naming each quantity whose runs differ from the printed value.
    """
    runs, P = c.runs, {k: _p(f"ch6.{k}") for k in ("firm_box_m", "tap_box_m")}
    scene, box = ft.scene, ft.scene.objects[0]
    tap_box = ctk.run_scene(runs.meta, next(iter(tap)), c.setup).objects[0]
    by_period = {t["period_s"]: t for t in tap.values()}
    gaps = edges_true.front_m.to_numpy()[1:] - edges_true.back_m.to_numpy()[:-1]
    refs = runs.meta.loc[drag.names, "reference_level"].astype(float).to_numpy()
    detected = [t for t in tap.values() if "approach_speed_mps" in t]  # the speeds need a tap
    drag_speed = _slope(runs.run(drag.names[0]), "0.1 < x_m < 0.6", "x_m")
    T_drag, yaw = drag.T[drag.names[0]], float(np.degrees(scene.start.yaw))
    tap_T = [by_period[p]["threshold"] for p in _p("ch6.tap_periods_s") if p in by_period]
    tap_size = [*tap_box.parts[0].size[:2], tap_box.height]
    checks = [
        ("hand-written debounce = contact_block replay", hand_ok, hand_ok, True),
        (
            "firm touch: base yaw (deg)",
            np.isclose(yaw, _p("ch6.firm_yaw_deg")),
            yaw,
            _p("ch6.firm_yaw_deg"),
        ),
        (
            "firm touch: base height above the box (m)",
            np.isclose(scene.start.z - box.height, _p("ch6.firm_height_above_box_m")),
            scene.start.z - box.height,
            _p("ch6.firm_height_above_box_m"),
        ),
        (
            "firm touch: box (m)",
            np.allclose(box.parts[0].size, P["firm_box_m"]),
            box.parts[0].size,
            P["firm_box_m"],
        ),
        (
            "firm touch: T",
            ft.threshold == _p("ch6.threshold_ramp"),
            ft.threshold,
            _p("ch6.threshold_ramp"),
        ),
        (
            "firm touch: ramp period (s)",
            runs.meta.loc[ft.run, "period_s"] == _p("ch6.firm_period_s"),
            runs.meta.loc[ft.run, "period_s"],
            _p("ch6.firm_period_s"),
        ),
        (
            "drag: box heights (m)",
            np.allclose(edges_true.height_m, _p("ch6.box_heights_m")),
            edges_true.height_m.tolist(),
            _p("ch6.box_heights_m"),
        ),
        ("drag: T", T_drag == _p("ch6.drag_threshold_mm"), T_drag, _p("ch6.drag_threshold_mm")),
        (
            "drag: gaps (m)",
            np.allclose(gaps, _p("ch6.box_gaps_m")),
            gaps.tolist(),
            _p("ch6.box_gaps_m"),
        ),
        (
            "drag: references",
            np.allclose(refs, _p("ch6.drag_refs_mm")),
            refs.tolist(),
            _p("ch6.drag_refs_mm"),
        ),
        (
            "drag: base speed, slope of the logged x (m/s)",
            abs(drag_speed - _p("ch6.drag_speed_mps")) < 1e-3,
            drag_speed,
            _p("ch6.drag_speed_mps"),
        ),
        ("tap: box (m)", np.allclose(tap_size, P["tap_box_m"]), tap_size, P["tap_box_m"]),
        (
            "tap: T per period",
            tap_T == _p("ch6.tap_thresholds_mm"),
            tap_T,
            _p("ch6.tap_thresholds_mm"),
        ),
    ]
    for what, key, tol in (
        ("approach", "tap_approach_mps", 2e-4),
        ("lateral", "tap_lateral_mps", 3e-4),
    ):
        if detected:  # fitted to the base motion before / after the first detection
            v = float(np.mean([t[f"{what}_speed_mps"] for t in detected]))
            checks.append(
                (f"tap: {what} speed (m/s)", abs(v - _p(f"ch6.{key}")) < tol, v, _p(f"ch6.{key}"))
            )
    _require(checks, f"raw_dir={raw_dir!r}")


def closing_ch6(
    c,
    *,
    ft,
    drag,
    height_corr: Mapping,
    debounce_fits: list,
    antiwindup: pd.DataFrame,
    save_lo: float,
    save_hi: float,
    holds_saved: bool,
    tap: Mapping,
    ratio: float,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 07's Ch. 6 closing table and its inputs.

    Args:
        c, ft, drag: the dataset, its firm touch and drags (:mod:`kinesthetic.touch.contact_workflow`);
        height_corr: run → correlation of the in-contact
        error with the box height; debounce_fits: the debounce lengths whose replay gives the
        on-board block; antiwindup, save_lo, save_hi, holds_saved: the anti-windup per box, the
        bracket of the save level, whether the saved command is held; tap: run → its taps;
        ratio: lateral detections 4 s / 2 s (None: not measured).

    A prediction the finger does not make (no contact, no tap detected, no scored drag) is a
    DIFFERS row saying so, not an error.
    """
    by_period = {t["period_s"]: t for t in tap.values()}
    t2, t4 = by_period.get(2.0, {}), by_period.get(4.0, {})
    a2, a4 = (t.get("approach_detection_s", np.nan) for t in (t2, t4))  # NaN: never detected
    d2, d4 = (t.get("detected_distance_m", np.nan) for t in (t2, t4))
    lateral = {p: t.get("lateral_detections", 0) for p, t in ((4.0, t4), (2.0, t2))}
    save_below, printed_save = c.drag_controller["save_below"], _p("ch6.antiwindup_save_below")
    when = "never" if ft.t_detect is None else f"{ft.t_detect:.2f} s"
    firm_mode = "never" if ft.t_firm_mode is None else f"{ft.t_firm_mode:.2f} s"
    hold = ft.hold_after_s
    rows = [
        report.check(
            "firm touch: impeded at (s)",
            "ch6.firm_impeded_s",
            ft.t_impeded,
            evidence="physics",
            note=(
                f"first simulated contact, {round((ft.t_impeded - _p('ch6.firm_impeded_s')) / c.setup.h_s)} "
                "samples after the figure: the MuJoCo finger and the dataset's ramp level (not printed) "
                f"set it; the block fires at {when}"
                if ft.t_impeded is not None
                else f"the simulated finger never touches the box; the block fires at {when}"
            ),
        ),
        report.claim(
            f"firm touch: contact held at every sample t > {hold:g} s",
            "ch6.firm_contact_held",
            ft.held_fraction == 1.0,
            evidence="physics",
            note=f"contact and firm mode at {100 * ft.held_fraction:.0f} % of the samples t > {hold:g} s; "
            f"the firm hold starts at {firm_mode}",
        ),
        report.check(
            "boxes found per drag (fewest over the runs)",
            "ch6.drag_boxes_found",
            min(len(drag.blocks[n]) for n in drag.names),
            evidence="physics",
            note="debounced blocks (one front and one back edge each) per drag: "
            + ", ".join(f"{n} {len(b)}" for n, b in drag.blocks.items()),
        ),
        report.claim(
            "drag: the in-contact error rises with the box height",
            "ch6.drag_error_by_height",
            bool(height_corr) and min(height_corr.values()) > 0.9,
            evidence="physics",
            note="correlation of the mean in-contact error with height: "
            + (
                ", ".join(f"{n} {v:.3f}" for n, v in height_corr.items())
                or "not measured (no drag found one block per box)"
            ),
        ),
        report.check(
            "debounce read back from the drags' logs (samples)",
            "ch6.debounce_samples",
            debounce_fits[0] if len(debounce_fits) == 1 else np.nan,
            evidence="recovered",
            note=f"the debounce lengths in 1 … 12 whose replay gives the on-board block: {debounce_fits}",
        ),
        report.check(
            "anti-windup: largest |e| at which a command was saved (mm)",
            "ch6.antiwindup_save_below",
            save_lo,
            evidence="recovered",
            note=f"the logs bracket the save level in ({save_lo:.3f}, {save_hi:.3f}] mm over {len(antiwindup)} boxes "
            f"(last saved sample vs the next ones): the printed value is "
            f"{'inside' if save_lo < printed_save <= save_hi else 'outside'}, but one sample's "
            "rise of the error at a front edge keeps the bracket wider than the printed precision",
        ),
        report.claim(
            "anti-windup: the saved command is held over each box",
            "ch6.antiwindup_holds_saved",
            holds_saved,
            evidence="recovered",
            note=f"held command = the last command with |e| < {save_below:g} mm (setup.json) before each of the "
            f"{len(antiwindup)} boxes; max |e| within 20 samples after release "
            f"{antiwindup.max_abs_error_after_release.max():.2f} mm",
        ),
        report.check(
            "tap: detections 4 s / 2 s",
            "ch6.tap_detection_ratio",
            ratio,
            evidence="physics",
            note=f"{lateral[4.0]} vs {lateral[2.0]}: one per period",
        ),
        report.claim(
            "tap: the 4 s run (lower T) detects the box quicker on the approach",
            "ch6.tap_slow_detects_quicker",
            a4 < a2,
            evidence="physics",
            note=f"first detection: 4 s run at {a4:.2f} s, 2 s run at {a2:.2f} s — the slower first flexion "
            "reaches the box later and the lower T does not make up for it",
        ),
        report.claim(
            "tap: the 4 s run detects the box for a shorter distance",
            "ch6.tap_slow_shorter_distance",
            d4 < d2,
            evidence="physics",
            note=f"base x from the first detection to the end of the last one: 4 s run {1e3 * d4:.1f} mm, "
            f"2 s run {1e3 * d2:.1f} mm — both last detections end within a mm of the far edge",
        ),
    ]
    table = report.closing_table(rows)
    check_notes(table)
    return table, report.inputs_table(list(INPUTS_CH6))


def check_ch7_inputs(s, t, d, eq716_err: float | None, eq717_err: float | None) -> None:
    """A Ch. 7 reproduction's pipeline and inputs: Eq. (7.16)/(7.17) hold on the logged
    references (to the log's rounding; None: no light touch detected, not checked), and the runs
    use the printed controller (the Kc·h reading), box and its distance from the resting tip,
    thresholds, heights, gaps, speed and pressure listed under the closing table. (The resting
    tip's height is the soft finger's calibration, which moves with its unpublished parameters:
    printed beside the printed value, not checked.)

    Raises:
        ValueError: naming each quantity whose runs differ from the printed value.
    """
    P = {
        k: _p(f"ch7.{k}")
        for k in ("h_s", "Kc", "zc1", "zc2", "box_heights_mm", "map_box_footprint_m")
    }
    meta, x, c7 = s.runs.meta, s.x, s.setup.controller_entry()
    tbox, geom = t.scene.objects[0], x["finger_geometry"]
    edge_scene = s.setup.scene(meta.loc["drag_gap_90mm", "scene"])
    heights = [1e3 * o.height for o in edge_scene.objects]
    gaps = sorted(
        round(r["gap_mm"]) for r in d.rows.values() if r["antiwindup"] != "save_freeze_restore"
    )
    fp = edge_scene.objects[0].footprint
    speed = _slope(d.free_const, "0.05 < x_m < 0.45", "x_m")
    pressure = float(meta.loc["drag_gap_90mm", "reference_level"]) / x["dc_gain_kohm_per_kpa"]
    T_edge = float(meta.loc["drag_gap_90mm", "threshold"])
    eqs = (("7.16", "light", eq716_err), ("7.17", "firm", eq717_err))
    checks = [
        (f"Eq. ({eq}) on the logged {rule}-touch reference (kΩ)", err < 2e-3, err, "< 2e-3")
        for eq, rule, err in eqs
        if err is not None
    ]
    checks += [
        ("controller h (s)", c7["h_s"] == P["h_s"], c7["h_s"], P["h_s"]),
        (
            "controller Kc (num[0] / h)",
            np.isclose(c7["num"][0] / P["h_s"], P["Kc"]),
            c7["num"][0] / P["h_s"],
            P["Kc"],
        ),
        (
            "controller zeros zc1 + zc2",
            np.isclose(-c7["num"][1] / c7["num"][0], P["zc1"] + P["zc2"]),
            -c7["num"][1] / c7["num"][0],
            P["zc1"] + P["zc2"],
        ),
        (
            "touch box side (m)",
            np.isclose(tbox.parts[0].size[0], _p("ch5.box_side_m")),
            tbox.parts[0].size[0],
            _p("ch5.box_side_m"),
        ),
        (
            "touch base height (m)",
            np.isclose(t.scene.start.z, _p("ch5.base_height_m")),
            t.scene.start.z,
            _p("ch5.base_height_m"),
        ),
        (
            "resting tip to the box edge (m)",
            np.isclose(
                geom["tip_rest_x_m"] - tbox.footprint[1], _p("ch5.tip_to_edge_m"), rtol=0, atol=2e-6
            ),
            geom["tip_rest_x_m"] - tbox.footprint[1],
            _p("ch5.tip_to_edge_m"),
        ),
        (
            "touch T (kΩ)",
            float(meta.loc["touch_firm", "threshold"]) == _p("ch7.threshold_periodic_kohm"),
            float(meta.loc["touch_firm", "threshold"]),
            _p("ch7.threshold_periodic_kohm"),
        ),
        (
            "box heights (mm)",
            np.allclose(heights, P["box_heights_mm"]),
            heights,
            P["box_heights_mm"],
        ),
        ("box gaps (mm)", gaps == _p("ch7.box_gaps_mm"), gaps, _p("ch7.box_gaps_mm")),
        (
            "box footprint (m)",
            np.allclose([fp[3] - fp[2], fp[1] - fp[0]], P["map_box_footprint_m"]),
            [fp[3] - fp[2], fp[1] - fp[0]],
            P["map_box_footprint_m"],
        ),
        (
            "arm speed, slope of the logged x (m/s)",
            abs(speed - _p("ch7.arm_speed_mps")) < 1e-4,
            speed,
            _p("ch7.arm_speed_mps"),
        ),
        (
            "edge pressure (kPa)",
            np.isclose(pressure, _p("ch7.edge_pressure_kpa"), atol=1e-6),
            pressure,
            _p("ch7.edge_pressure_kpa"),
        ),
        (
            "edge T (kΩ)",
            T_edge == _p("ch7.edge_threshold_kohm"),
            T_edge,
            _p("ch7.edge_threshold_kohm"),
        ),
        (
            "debounce (samples)",
            DEBOUNCE == _p("ch7.debounce_samples"),
            DEBOUNCE,
            _p("ch7.debounce_samples"),
        ),
    ]
    _require(checks, f"ch7_raw_dir={s.raw_dir!r}")


def free_errors_line(t, d) -> str:
    """The Ch. 7 free runs' largest errors beside the printed ones (20.4, 2.7 kΩ): a
    cross-reference, checked once in notebook 06 on ``ch7_free_motion`` where they were calibrated."""
    return (
        f"max free error here (checked in 06): triangle {t.max_free_tri:.2f} kΩ "
        f"(printed {_p('ch7.max_free_error_periodic_kohm'):g}), constant {d.max_free_const:.2f} kΩ "
        f"(printed {_p('ch7.max_free_error_constant_kohm'):g}) — noise maxima of other runs than 06's"
    )


def closing_ch7(t, d) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 07's Ch. 7 closing table and its inputs, from the touches ``t`` and the drags
    ``d`` of :mod:`kinesthetic.touch.soft_contact_workflow`."""
    tl, tf = t.rows["touch_light"], t.rows["touch_firm"]
    first = {k: (r["detection_times_s"] or [None])[0] for k, r in (("light", tl), ("firm", tf))}
    n_sfr = {g: d.rows[f"drag_gap_{g}mm_sfr"]["fronts_found"] for g in (60, 90)}
    rows = [
        report.check(
            "touch impeded at (s)",
            "ch7.touch_impeded_s",
            tf["impeded_s"],
            evidence="physics",
            note="first contact of the touch sensors; when it comes is set by the touch reference, which "
            "the text does not print (here the §7.5.2 triangle, unchanged) and by where the box meets the "
            f"finger; detection {_f(tf['delay_s'], '.2f')} s later (printed ≈ 1.15 s)",
        ),
        report.check(
            "light touch detected at (s)",
            "ch7.touch_detected_s",
            first["light"],
            evidence="physics",
            note=f"the block fires just after the triangle's top (error {_f(tl['error_at_detection'], '+.1f')} kΩ, "
            f"the free run's largest {t.max_free_tri:.1f} kΩ): bent over the box's edge the finger overshoots "
            "the turn; while flexing into the box it curls around the edge and the error stays under T",
        ),
        report.check(
            "firm touch detected at (s)",
            "ch7.touch_detected_firm_s",
            first["firm"],
            evidence="physics",
            note="same finger and noise as the light run until the detection; detected as the light run",
        ),
        report.claim(
            "firm touch holds a higher pressure than the light touch",
            "ch7.firm_needs_higher_pressure",
            tf["held_p_kpa"] > tl["held_p_kpa"],
            evidence="physics",
            note=f"mean pressure over the last 1.5 s: firm {tf['held_p_kpa']:.1f} kPa, light "
            f"{tl['held_p_kpa']:.1f} kPa (held references {tf['held_ref_kohm']:.0f}, {tl['held_ref_kohm']:.0f} kΩ): "
            "detected with the reading above the reference, so ΔR_T > R_ref(k_T) and the light hold (7.16) "
            "is the higher one",
        ),
        report.check(
            "boxes found, 90 mm gaps (anti-windup at saturation)",
            "ch7.edge_boxes_found",
            d.rows["drag_gap_90mm"]["fronts_found"],
            evidence="physics",
            note="the pressure sits at 50 kPa on a box; the recovery after the first box bridges the 90 mm gap "
            f"to the second (with save/freeze/restore: {n_sfr[90]} boxes)",
        ),
        report.check(
            "boxes found, 60 mm gaps (anti-windup at saturation)",
            "ch7.edge_boxes_found",
            d.rows["drag_gap_60mm"]["fronts_found"],
            evidence="physics",
            note="the curled finger touches a box over ≈ 70 mm of base travel and the recovery from 50 kPa "
            f"bridges the gaps (with save/freeze/restore: {n_sfr[60]} blocks — the finger touches the "
            "second and third boxes at once)",
        ),
    ]
    table = report.closing_table(rows)
    check_notes(table)
    return table, report.inputs_table(list(INPUTS_CH7))


def _f(value: float | None, spec: str) -> str:
    """``value`` formatted by ``spec``, "—" when it was not measured (None)."""
    return "—" if value is None else format(value, spec)


def check_notes(table: pd.DataFrame) -> None:
    """Every row that DIFFERS says why in its note.

    Raises:
        ValueError: naming the rows without a note.
    """
    bare = table.loc[(table.status == report.STATUS_DIFFERS) & (table.note.str.len() == 0), "key"]
    if len(bare):
        raise ValueError(f"closing table: DIFFERS rows without a note: {list(bare)}")
