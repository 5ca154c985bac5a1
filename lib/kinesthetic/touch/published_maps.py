"""§6.5 and §7.6 as printed against notebook 08's maps: the printed inputs the shipped scans were
built from (checked on the logs and scenes, not counted as checks) and the closing-table rows of
the Ch. 6 and Ch. 7 maps.

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9G–I), §7.5.4 (the gaps).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from kinesthetic.ledger import paper, report

__all__ = [
    "PRINTED",
    "INPUTS_CH6",
    "INPUTS_CH7",
    "printed",
    "check_inputs_ch6",
    "check_inputs_ch7",
    "gap_note",
    "closing_ch6",
    "closing_ch7",
]

#: the printed §6.5 values notebook 08 reads (``ch6.<name>``)
PRINTED = ("raster_step_m", "map_box_footprint_m", "valve_wheel_m", "threshold_constant")
#: the printed values the Ch. 6 scans were built from (inputs, not checks)
INPUTS_CH6 = (
    "ch6.raster_step_m",
    "ch6.threshold_constant",
    "ch6.map_box_footprint_m",
    "ch6.valve_wheel_m",
)
#: the printed values the §7.6 scans were built from
INPUTS_CH7 = tuple(
    f"ch7.{k}"
    for k in (
        "A",
        "B",
        "h_s",
        "Kc",
        "zc1",
        "zc2",
        "map_step_m",
        "arm_speed_mps",
        "edge_pressure_kpa",
        "edge_threshold_kohm",
        "debounce_samples",
        "box_heights_mm",
        "box_gaps_mm",
        "map_box_footprint_m",
    )
)


def printed() -> dict:
    """name → the printed §6.5 value, for :data:`PRINTED`."""
    return {k: paper.value(f"ch6.{k}") for k in PRINTED}


def _require(ok: bool, what: str) -> None:
    if not ok:
        raise ValueError(f"the scans were not built from the printed inputs: {what}")


def check_inputs_ch6(
    P: Mapping,
    pattern: pd.DataFrame,
    raster: pd.DataFrame,
    scores: pd.DataFrame | None,
    truth: Mapping,
) -> None:
    """The Ch. 6 scans carry the printed inputs: the raster step measured from the logged base
    positions, the edge block's runs_meta threshold, the boxes' and the wheel's true sizes.

    Raises:
        ValueError: naming the input that differs.
    """
    _require(
        np.allclose(pattern["step_m"].astype(float), P["raster_step_m"], atol=1e-4),
        f"pass steps {pattern['step_m'].tolist()} m, printed {P['raster_step_m']} m",
    )
    _require(
        np.allclose(raster["threshold"].astype(float), P["threshold_constant"]),
        f"runs_meta.csv thresholds differ from the printed T = {P['threshold_constant']}",
    )
    if "boxes_table" in truth:
        b = scores.loc["boxes_table"]
        size = [b["true_length_m"].mean(), b["true_width_m"].mean()]
        _require(
            np.allclose(size, P["map_box_footprint_m"]),
            f"boxes_table footprints {size} m, printed {P['map_box_footprint_m']}",
        )
    if "valve_wheel" in truth:
        w = truth["valve_wheel"].object("valve_wheel")
        x0, x1, y0, y1 = w.footprint
        _require(
            np.allclose([x1 - x0, y1 - y0, w.height], P["valve_wheel_m"]),
            f"valve wheel {[x1 - x0, y1 - y0, w.height]} m, printed {P['valve_wheel_m']}",
        )


def check_inputs_ch7(
    pattern7: pd.DataFrame, truth7: Mapping, scores7: Mapping, gaps7: Mapping
) -> None:
    """The §7.6 scans carry the printed inputs: pass step, arm speed (median while moving),
    edge threshold, box heights, one of the printed gaps, the boxes' footprint.

    Raises:
        ValueError: naming the scene and the input that differs.
    """
    gaps = paper.value("ch7.box_gaps_mm")
    for sc, p in pattern7.iterrows():
        _require(abs(p["step_m"] - paper.value("ch7.map_step_m")) < 1e-4, f"{sc}: pass step")
        _require(
            abs(p["cruise_speed_m_s"] - paper.value("ch7.arm_speed_mps")) < 5e-4, f"{sc}: speed"
        )
        _require(p["threshold_kohm"] == paper.value("ch7.edge_threshold_kohm"), f"{sc}: T")
        _require(
            np.allclose(
                [1e3 * o.height for o in truth7[sc].objects], paper.value("ch7.box_heights_mm")
            ),
            f"{sc}: box heights",
        )
        g0 = gaps7[sc]["true_gap_mm"][0]
        _require(min(gaps, key=lambda g: abs(g - g0)) == g0, f"{sc}: gap {g0} mm")
        _require(
            np.allclose(
                [scores7[sc]["true_width_m"].mean(), scores7[sc]["true_length_m"].mean()],
                paper.value("ch7.map_box_footprint_m"),
            ),
            f"{sc}: box footprint",
        )


def gap_note(found: int, boxes: int) -> str:
    """What a detected gap is: between boxes told apart, or between components that merge boxes."""
    if found >= boxes:
        return "resolved; narrowed by the stretched detections"
    return f"not resolved: {found:.0f} blocks for {boxes} boxes (the value spans merged boxes)"


def _map_rows(sc: str, reg_row: pd.Series, components: pd.Series, edge_mae_mm: float) -> list[dict]:
    """A scored scene's predictions: one shift registers it, the detector does not limit it,
    every object has a footprint, the edges land within 30 mm."""
    s, iou, base = reg_row["shift_m"], reg_row["iou"], reg_row["iou_base_frame"]
    truth_iou = reg_row["iou_contact_truth_map"]
    return [
        report.claim(
            f"map {sc}: one shift along the passes registers it (IoU > 0.5, above the unregistered)",
            "ch6.map_reconstruction_accurate",
            s > 0 and iou > 0.5 and iou > base,
            evidence="physics",
            note=f"predicted: the finger trails the base, so one shift s > 0 registers the map to "
            f"more than half overlap; here s = {1e3 * s:.0f} mm, IoU {iou:.2f} (unregistered {base:.2f})",
        ),
        report.claim(
            f"map {sc}: as good as the ground-truth contact map (IoU within 0.1)",
            "ch6.map_reconstruction_accurate",
            iou >= truth_iou - 0.1,
            evidence="physics",
            note=f"predicted: the threshold detector does not limit the map, the trailing finger's "
            f"geometry does: IoU {iou:.2f} vs {truth_iou:.2f} for the simulator's contact flag "
            "gridded and registered the same way",
        ),
        report.claim(
            f"map {sc}: every object has a footprint",
            "ch6.map_detects_objects",
            bool((components >= 1).all()),
            evidence="physics",
            note=f"predicted: each object's error plateau exceeds T; components per object "
            f"{', '.join(f'{o} {int(n)}' for o, n in components.items())}",
        ),
        report.claim(
            f"map {sc}: edges within 30 mm along the passes (registered)",
            "ch6.map_reconstruction_accurate",
            edge_mae_mm < 30.0,
            evidence="physics",
            note=f"predicted: well below a finger length; mean |front and back edge error| "
            f"{edge_mae_mm:.1f} mm after the shift",
        ),
    ]


def _boxes_rows(b: pd.DataFrame, corr: Mapping | None) -> list[dict]:
    how = (
        "fewer than three boxes with a level: no correlation"
        if corr is None
        else f"Spearman ρ = {corr['spearman']:.2f}, Pearson r = {corr['pearson']:.3f} over "
        f"{corr['n_objects']} boxes"
    )
    return [
        report.check(
            "map boxes, extracted length along the passes (mean) [m]",
            "ch6.map_box_footprint_m",
            b["length_m"].mean(),
            item=0,
            evidence="recovered",  # the scene is built from the printed footprint
            note="stretched: front edges early, back edges late (the trailing finger); see the edge errors",
        ),
        report.check(
            "map boxes, extracted width across the passes (mean) [m]",
            "ch6.map_box_footprint_m",
            b["width_m"].mean(),
            item=1,
            evidence="recovered",
            note="a pass touches a box when any part of the 12 mm-wide simulated finger overlaps it",
        ),
        report.claim(
            "map boxes: taller box → larger error",
            "ch6.map_height_by_error",
            corr is not None and corr["spearman"] > 0.99,
            evidence="physics",
            note=how,
        ),
    ]


def _wheel_rows(wheel: Mapping) -> list[dict]:
    rec = wheel["part_recall"]
    return [
        report.check(
            "valve wheel, extracted length along the passes [m]",
            "ch6.valve_wheel_m",
            wheel["length_m"],
            item=0,
            evidence="recovered",  # the wheel is built 0.208 × 0.209 m: read back from the map
            note="the low wheel (19 mm) is met near the fingertip at both ends",
        ),
        report.check(
            "valve wheel, extracted width across the passes [m]",
            "ch6.valve_wheel_m",
            wheel["width_m"],
            item=1,
            evidence="recovered",
            note="the span of the passes that touch the rim",
        ),
        report.claim(
            "valve wheel: the circular rim resolved",
            "ch6.wheel_circle_reconstructed",
            rec["rim"] > 0.9 and wheel["open_inside_cells"] > 0,
            evidence="physics",
            note=f"{rec['rim']:.0%} of the rim's cells touched (claim: ≥ 90 %), "
            f"{wheel['open_inside_cells']} cells inside the ring stay open",
        ),
        report.claim(
            "valve wheel: the inner detail (hub and spokes) resolved",
            "ch6.wheel_inner_detail_reconstructed",
            rec["hub"] > 0.9 and rec["spokes"] > 0.9,
            evidence="physics",
            note=f"hub {rec['hub']:.0%}, spokes {rec['spokes']:.0%} of their own cells touched (claim: ≥ 90 % "
            "each): the spoke tops (12 mm) barely reach the free finger (≈ 8 mm above the table)",
        ),
        report.claim(
            "valve wheel: the hub a component of its own, inside an open ring",
            "ch6.wheel_inner_detail_reconstructed",
            wheel["components"] >= 2 and wheel["open_inside_cells"] > 100,
            evidence="physics",
            note=f"predicted: the hub comes out apart from the rim and the ring is not filled in: "
            f"{wheel['components']} components, {wheel['open_inside_cells']} open cells inside the "
            "ring (more than 100 predicted)",
        ),
    ]


def _world_note(w: Mapping, reg_row: pd.Series) -> str:
    return (
        f"IoU {w['iou']:.2f} (base frame {reg_row['iou_base_frame']:.2f}, {reg_row['iou']:.2f} "
        "with the searched shift)"
    )


def _world_predictions(world: Mapping, reg: pd.DataFrame) -> list[dict]:
    """The world-frame maps' predictions: better than the unregistered base frame by 0.3 IoU with
    edges within 12 mm, and the boxes' front edges where the free arc puts them (5 mm)."""
    rows = [
        report.claim(
            f"world frame, {sc}: IoU 0.3 above the unregistered base-frame map's, edges within 12 mm",
            "ch6.map_reconstruction_accurate",
            w["iou"] > reg.loc[sc, "iou_base_frame"] + 0.3 and w["edge_mae_m"] < 0.012,
            evidence="physics",
            note=f"predicted from the kinematics alone (no shift, no truth): IoU {w['iou']:.2f} vs "
            f"{reg.loc[sc, 'iou_base_frame']:.2f} unregistered, mean |edge error| "
            f"{1e3 * w['edge_mae_m']:.1f} mm",
        )
        for sc, w in world.items()
    ]
    if "boxes_table" in world:
        o = world["boxes_table"]["objects"]
        miss = 1e3 * (o["front_mean_m"] - o["front_predicted_m"])
        rows.append(
            report.claim(
                "world frame, boxes_table: front edges where the free arc predicts (within 5 mm)",
                "ch6.map_reconstruction_accurate",
                bool(np.allclose(o["front_mean_m"], o["front_predicted_m"], atol=0.005)),
                evidence="physics",
                note="predicted: a face is met higher up the finger than its lowest point, by the "
                "free arc's offset at the box's height (kinematics.first_touch_offset); measured − "
                f"predicted {', '.join(f'{v:+.1f}' for v in miss)} mm",
            )
        )
    return rows


def _world_ch6_rows(world: Mapping, reg: pd.DataFrame) -> list[dict]:
    rows = []
    if "boxes_table" in world:
        wb, ob = world["boxes_table"], world["boxes_table"]["objects"]
        rows += [
            report.check(
                "map boxes, extracted length along the passes, world frame (mean) [m]",
                "ch6.map_box_footprint_m",
                ob["length_m"].mean(),
                item=0,
                evidence="recovered",  # the scene is built from the printed footprint
                note=f"contact point from the kinematics, no shift: "
                f"{_world_note(wb, reg.loc['boxes_table'])}; edges front "
                f"{1e3 * wb['front_mean_m']:+.0f} mm (the face is met higher up "
                f"the finger), back {1e3 * wb['back_mean_m']:+.0f} mm",
            ),
            report.check(
                "map boxes, extracted width across the passes, world frame (mean) [m]",
                "ch6.map_box_footprint_m",
                ob["width_m"].mean(),
                item=1,
                evidence="recovered",
                note="the same passes touch a box in both frames (the 12 mm-wide finger)",
            ),
        ]
    if "valve_wheel" in world:
        ww, ow = world["valve_wheel"], world["valve_wheel"]["objects"].loc["valve_wheel"]
        rows += [
            report.check(
                "valve wheel, extracted length along the passes, world frame [m]",
                "ch6.valve_wheel_m",
                ow["length_m"],
                item=0,
                evidence="recovered",
                note=f"no shift: {_world_note(ww, reg.loc['valve_wheel'])}; edges front "
                f"{1e3 * ww['front_mean_m']:+.0f} mm, back {1e3 * ww['back_mean_m']:+.0f} mm",
            ),
            report.check(
                "valve wheel, extracted width across the passes, world frame [m]",
                "ch6.valve_wheel_m",
                ow["width_m"],
                item=1,
                evidence="recovered",
                note="the span of the passes that touch the rim",
            ),
        ]
    return rows


def closing_ch6(
    *,
    scored: list,
    scores: pd.DataFrame | None,
    corr: Mapping,
    wheel: Mapping | None,
    world: Mapping,
    reg: pd.DataFrame,
    edge_mae: Mapping,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 08's Ch. 6 closing table and its inputs: per scene the registration, the
    detector against the contact truth, the footprints and the edges; the boxes' sizes and the
    height relation, the valve wheel's size, rim and inner detail, and the world-frame maps."""
    rows = []
    for sc in scored:
        rows += _map_rows(sc, reg.loc[sc], scores.loc[sc, "components"], edge_mae[sc])
    if "boxes_table" in scored:
        rows += _boxes_rows(scores.loc["boxes_table"], corr.get("boxes_table"))
    if wheel is not None:
        rows += _wheel_rows(wheel)
    scored_world = {sc: w for sc, w in world.items() if "iou" in w}
    rows += _world_ch6_rows(scored_world, reg) + _world_predictions(scored_world, reg)
    return report.closing_table(rows), report.inputs_table(list(INPUTS_CH6))


def _ch7_scene_rows(sc, s, gaps, reg_row, step_m, boxes, gap_item) -> list[dict]:
    crossing = int(round(s["width_m"].mean() / step_m))
    rows = [
        report.check(
            f"Ch. 7 extracted width across the passes (mean), {sc} [m]",
            "ch7.map_box_footprint_m",
            s["width_m"].mean(),
            item=0,
            evidence="recovered",  # the boxes are built 0.095 m wide
            note=f"'all the boxes have a width of 0.095m': the span of the {crossing} passes that cross a box",
        ),
        report.claim(
            f"Ch. 7 taller box → larger error, {sc}",
            "ch7.map_height_by_color",
            gaps["corr"]["spearman"] > 0.99,
            evidence="physics",
            note=f"Spearman ρ = {gaps['corr']['spearman']:.2f}, Pearson r = {gaps['corr']['pearson']:.3f}; "
            f"levels {', '.join(f'{v:.0f}' for v in s['level_kohm'])} kΩ",
        ),
    ]
    if gap_item is None:  # touching boxes: no gap to find
        return rows
    return rows + [
        report.check(
            f"Ch. 7 boxes found separately, {sc} (components)",
            "ch7.map_boxes_found",
            reg_row["components"],
            evidence="physics",
            note="'used to create a mapping of the workspace … to detect multiple objects'",
        ),
        report.check(
            f"Ch. 7 extracted length along the passes (mean), {sc} [m]",
            "ch7.map_box_footprint_m",
            s["length_m"].mean(),
            item=1,
            evidence="recovered",
            note="stretched: front edges early, back edges late (the trailing, curled finger)",
        ),
        *[
            report.check(
                f"Ch. 7 gap {j + 1} on the map, {sc} [mm]",
                "ch7.box_gaps_mm",
                gd,
                item=gap_item,
                evidence="recovered",  # the scenes are built with the printed gaps
                note=gap_note(reg_row["components"], boxes),
            )
            for j, gd in enumerate(gaps["detected_gap_mm"])
        ],
    ]


def _ch7_world_rows(sc, w, reg_row, kin_from, boxes, gap_item) -> list[dict]:
    return [
        report.check(
            f"Ch. 7 boxes found separately, world frame, {sc} (components)",
            "ch7.map_boxes_found",
            w["components"],
            evidence="physics",
            note=f"contact point from the kinematics ({kin_from}), "
            f"no shift: {_world_note(w, reg_row)}; edges front "
            f"{1e3 * w['front_mean_m']:+.0f} mm, "
            f"back {1e3 * w['back_mean_m']:+.0f} mm",
        ),
        report.check(
            f"Ch. 7 extracted length along the passes (mean), world frame, {sc} [m]",
            "ch7.map_box_footprint_m",
            w["objects"]["length_m"].mean(),
            item=1,
            evidence="recovered",
            note=f"front edges {1e3 * w['front_mean_m']:+.0f} mm, "
            f"back edges {1e3 * w['back_mean_m']:+.0f} mm on average; "
            f"{w['false_components']} components overlap no box",
        ),
        *[
            report.check(
                f"Ch. 7 gap {j + 1} on the world map, {sc} [mm]",
                "ch7.box_gaps_mm",
                1e3 * gd,
                item=gap_item,
                evidence="recovered",
                note=gap_note(w["components"] - w["false_components"], boxes),
            )
            for j, gd in enumerate(w["detected_gap_m"])
        ],
    ]


def closing_ch7(
    *,
    scenes7: list,
    scores7: Mapping,
    gaps7: Mapping,
    corr7: Mapping,
    reg7: pd.DataFrame,
    pattern7: pd.DataFrame,
    truth7: Mapping,
    world7: Mapping,
    kin_from: str,
    n_maps: int,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 08's Ch. 7 closing table and its inputs: per scene the width, the height
    relation and — where the boxes stand apart — the boxes found, the length and the gaps, in
    the base and the world frame; the world map against the unregistered base-frame map; and
    the text's panel count of the maps."""
    rows, printed_gaps = [], paper.value("ch7.box_gaps_mm")
    for sc in scenes7:
        g_true, boxes = gaps7[sc]["true_gap_mm"], len(truth7[sc].objects)
        gap_item = (
            min(range(len(printed_gaps)), key=lambda i: abs(printed_gaps[i] - g_true[0]))
            if min(g_true) > 0  # the scenes whose boxes stand apart: this scene's printed gap
            else None
        )
        info = {**gaps7[sc], "corr": corr7[sc]}
        step = pattern7.loc[sc, "step_m"]
        rows += _ch7_scene_rows(sc, scores7[sc], info, reg7.loc[sc], step, boxes, gap_item)
        if sc in world7 and gap_item is not None:  # the same rows in the world frame
            rows += _ch7_world_rows(sc, world7[sc], reg7.loc[sc], kin_from, boxes, gap_item)
        if sc in world7:
            base = reg7.loc[sc, "iou_base_frame"]
            rows.append(
                report.claim(
                    f"Ch. 7 world frame, {sc}: the boxes placed better than on the unregistered map",
                    "ch7.map_shows_where_objects_are",
                    world7[sc]["iou"] > base,
                    evidence="physics",
                    note=f"predicted from the kinematics ({kin_from}), no shift: IoU "
                    f"{world7[sc]['iou']:.2f} vs {base:.2f} for the base-frame map unregistered",
                )
            )
    rows.append(
        report.check(
            "maps of §7.6 named 'Figures 7.9G-H' (panels)",
            "ch7.map_panels",
            n_maps,
            evidence="recovered",
            note="a figure-panel slip of the text, not a computation: three scans (gaps 0, 60, 90 mm), "
            "three maps here; 'Figures 7.9G-I' two sentences later and in the caption",
        )
    )
    return report.closing_table(rows), report.inputs_table(list(INPUTS_CH7))
