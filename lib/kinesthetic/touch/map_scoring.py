"""Notebook 08's maps scored against the scene truth: the registration by one shift and the
contact-truth yardstick, the edge and height summaries, the valve wheel's parts, IoU against the
threshold, the §7.6 scenes' boxes, blocks and gaps, and the maps at the finger's contact point
(world frame, no shift).

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9G–I); beyond the paper (§7.7: "object edges and
object detection can be achieved").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy import ndimage

from kinesthetic.io.scenes import SceneObject
from kinesthetic.touch import kinematics, mapping

__all__ = [
    "register",
    "contact_truth_iou",
    "edge_summary",
    "height_correlations",
    "clearance_correlation",
    "wheel_part_masks",
    "wheel_measures",
    "threshold_grid",
    "iou_vs_threshold",
    "blocks_of",
    "ch7_scores",
    "correlations_ch7",
    "world_map",
    "world_scores",
    "world_row",
]


def register(
    foot: Mapping, maps: Mapping, truth: Mapping, scored: Sequence, shifts
) -> pd.DataFrame:
    """Per scored scene: the shift s along the passes that maximises its IoU with the true
    footprints (:func:`mapping.best_shift`), that IoU, the IoU without a shift, the components
    and the objects."""
    reg = {}
    for sc in scored:
        objs = truth[sc].objects
        s, best = mapping.best_shift(foot[sc].mask, objs, maps[sc], shifts)
        reg[sc] = {
            "shift_m": s,
            "iou": best,
            "iou_base_frame": mapping.iou(foot[sc].mask, mapping.truth_mask(objs, maps[sc], 0.0)),
            "components": len(foot[sc].components),
            "objects": len(objs),
        }
    return pd.DataFrame(reg, index=["shift_m", "iou", "iou_base_frame", "components", "objects"]).T


def contact_truth_iou(
    passes: Mapping, truth: Mapping, scored: Sequence, dx: float, steps: Mapping, shifts
) -> pd.Series:
    """The yardstick: the simulator's contact flag gridded like the map, registered by its own
    best shift — the IoU of a perfect contact detector on a base-position map, per scene."""
    out = {}
    for sc in scored:
        d = passes[sc]
        cm = mapping.grid_map(
            d["x_m"], d["y_m"], d["contact_truth"].astype(float), dx=dx, dy=steps[sc]
        )
        out[sc] = mapping.best_shift(cm.values > 0.5, truth[sc].objects, cm, shifts)[1]
    return pd.Series(out, dtype=float)


def edge_summary(edges: pd.DataFrame) -> pd.DataFrame:
    """Mean, std and count of the front and back edge errors per scene and object."""
    return edges.groupby(["scene", "object"])[["front_error_mm", "back_error_mm"]].agg(
        ["mean", "std", "count"]
    )


def height_correlations(scores: pd.DataFrame | None) -> tuple[dict, str | None]:
    """Per scene with ≥ 3 objects of different heights: Pearson r, Spearman ρ, the number of
    objects and the slope of the level on the height (per mm); and the scene with most objects."""
    corr = {}
    if scores is None:
        return corr, None
    lev = scores[["height_m", "mean_value"]].dropna()
    for sc, g in lev.groupby(level="scene"):
        if len(g) >= 3 and g["height_m"].nunique() > 1:
            r, rho = mapping.height_error_correlation(g["height_m"], g["mean_value"])
            slope = np.polyfit(1e3 * g["height_m"], g["mean_value"], 1)[0]
            corr[sc] = {
                "pearson": r,
                "spearman": rho,
                "n_objects": len(g),
                "slope_mm_per_mm": slope,
            }
    return corr, (max(corr, key=lambda sc: corr[sc]["n_objects"]) if corr else None)


def clearance_correlation(
    scores: pd.DataFrame | None, pattern: pd.DataFrame
) -> tuple[pd.DataFrame | None, tuple | None]:
    """The levels of all scenes' objects against their clearance (base height − object height):
    (the pooled table, its Pearson r and Spearman ρ with −clearance, or None for < 3 points)."""
    if scores is None:
        return None, None
    lev = scores[["height_m", "mean_value"]].dropna()
    clear = pd.Series(
        {(sc, o): pattern.loc[sc, "base_z_m"] - h for (sc, o), h in lev["height_m"].items()},
        name="clearance_m",
    )
    pooled = lev.join(clear.rename_axis(["scene", "object"]))
    corr = (
        mapping.height_error_correlation(-pooled["clearance_m"], pooled["mean_value"])
        if len(pooled) >= 3 and pooled["clearance_m"].nunique() > 1
        else None
    )
    return pooled, corr


def wheel_part_masks(wheel: SceneObject, emap: mapping.ErrorMap, shift_x: float) -> dict:
    """The true cells (shifted) of the valve wheel's rim, spokes and hub; a spoke's own cells
    only, at least two cells away from the rim and the hub (the extracted ring and hub are a
    finger-width wider than the true ones)."""
    kinds = {
        "rim": [p for p in wheel.parts if type(p).__name__ == "CapsulePart" and p.radius > 0.008],
        "spokes": [
            p for p in wheel.parts if type(p).__name__ == "CapsulePart" and p.radius <= 0.008
        ],
        "hub": [p for p in wheel.parts if type(p).__name__ == "BoxPart"],
    }
    part = {k: mapping.truth_mask(v, emap, shift_x) for k, v in kinds.items()}
    part["spokes"] &= ~ndimage.binary_dilation(part["rim"] | part["hub"], iterations=2)
    return part


def wheel_measures(
    wheel: SceneObject,
    emap: mapping.ErrorMap,
    foot: mapping.Footprints,
    shift_x: float,
    part: Mapping,
    recall: Mapping,
    inside: np.ndarray,
    score: pd.Series,
    threshold: float,
) -> dict:
    """The results entry of the valve wheel: part recall, open cells inside the ring, its
    components and extracted size, the negative strips, and the spokes' mean error against the
    free cells' (mean and std)."""
    free = ~mapping.truth_mask([wheel], emap, shift_x) & ~foot.mask
    free_values = emap.values[free & (np.abs(emap.values) < threshold)]
    return {
        "part_recall": dict(recall),
        "open_inside_cells": int(inside.sum()),
        "components": int(score["components"]),
        "length_m": float(score["length_m"]),
        "width_m": float(score["width_m"]),
        "negative_strip_cells": int((np.nan_to_num(emap.values) < -threshold).sum()),
        "spoke_mean_error_mm": float(np.nanmean(emap.values[part["spokes"]])),
        "free_mean_error_mm": float(np.nanmean(free_values)),
        "free_std_error_mm": float(np.nanstd(free_values)),
    }


def threshold_grid(map_threshold: float) -> list[float]:
    """The thresholds of the IoU-vs-threshold study: 0.25 … 10 times the map threshold."""
    factors = np.array([0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 10])
    return [float(v) for v in np.round(map_threshold * factors, 6)]


def iou_vs_threshold(
    maps: Mapping, truth: Mapping, thresholds: Sequence, shifts, min_cells: int
) -> pd.DataFrame:
    """Per scene and threshold: the scene IoU re-extracted and re-registered (0 when nothing is
    left; NaN without truth) and the number of components."""
    sens = {}
    for sc, m in maps.items():
        truths = mapping.shifted_truths(truth[sc].objects, m, shifts) if sc in truth else None
        for T in thresholds:
            fT = mapping.extract_footprints(m, T, min_cells=min_cells)
            iou_T = (
                mapping.best_of_shifted(fT.mask, truths, shifts)[1]
                if sc in truth and fT.mask.any()
                else (0.0 if sc in truth else np.nan)
            )
            sens[(sc, T)] = {"iou": iou_T, "components": len(fT.components)}
    return pd.DataFrame(sens).T.rename_axis(["scene", "threshold"])


def _gaps(objs: Sequence) -> list[float]:
    fp = [o.footprint for o in objs]
    return [fp[i + 1][0] - fp[i][1] for i in range(len(fp) - 1)]


def blocks_of(objs: Sequence) -> list:
    """The objects whose edges are scored: touching boxes are one block (one front, one back)."""
    if max(_gaps(objs)) < 1e-9:
        return [SceneObject("block", tuple(p for o in objs for p in o.parts))]
    return list(objs)


def _detected_gaps(edges: pd.DataFrame, objs: Sequence, scale: float) -> list[float]:
    """The mean gap between each box's detected back edge and the next box's front edge."""
    return [
        float(
            np.nanmean(
                scale
                * (
                    edges.loc[objs[i + 1].name, "front_m"].to_numpy()
                    - edges.loc[objs[i].name, "back_m"].to_numpy()
                )
            )
        )
        for i in range(len(objs) - 1)
    ]


def ch7_scores(
    emap: mapping.ErrorMap, foot: mapping.Footprints, objs: Sequence, shift_x: float, components
) -> tuple[pd.DataFrame, pd.DataFrame, float, dict]:
    """A §7.6 scene's scores: per box (its own components, its level over its touched true
    cells — defined when boxes merge), the edge errors (per block), their mean |error| (mm),
    and the gaps: true, detected, whether the boxes are separated or merged."""
    own = mapping.assign_components(foot, objs, [o.name for o in objs], emap, shift_x)
    s = mapping.object_scores(foot, emap, objs, shift_x)
    s["own_components"] = [sum(n == o.name for n in own.values()) for o in objs]
    s["level_kohm"] = [
        float(np.nanmean(emap.values[mapping.truth_mask([o], emap, shift_x) & foot.mask]))
        for o in objs
    ]
    blocks = blocks_of(objs)
    edges = pd.concat(
        {b.name: mapping.footprint_edge_errors(foot, emap, b, shift_x) for b in blocks},
        names=["object", "row"],
    )
    mae = float(np.nanmean(np.abs(edges[["front_error_mm", "back_error_mm"]].to_numpy())))
    gaps = {
        "true_gap_mm": [round(1e3 * g, 6) + 0.0 for g in _gaps(objs)],
        "detected_gap_mm": _detected_gaps(edges, objs, 1e3) if len(blocks) > 1 else [],
        "separated": bool(components == len(objs) and (s["own_components"] == 1).all()),
        "merged": bool(components < len(objs)),
    }
    return s, edges, mae, gaps


def correlations_ch7(scores7_all: pd.DataFrame) -> tuple[dict, dict]:
    """Level vs height per §7.6 scene (r, ρ, n, slope in kΩ/mm) and pooled over all boxes."""
    corr = {}
    for sc, g in scores7_all.groupby(level="scene"):
        r, rho = mapping.height_error_correlation(g["height_m"], g["level_kohm"])
        corr[sc] = {
            "pearson": r,
            "spearman": rho,
            "n_objects": len(g),
            "slope_kohm_per_mm": float(np.polyfit(1e3 * g["height_m"], g["level_kohm"], 1)[0]),
        }
    r, rho = mapping.height_error_correlation(scores7_all["height_m"], scores7_all["level_kohm"])
    return corr, {"pearson": r, "spearman": rho, "n_objects": len(scores7_all)}


def world_map(
    d: pd.DataFrame, kin, *, threshold: float, dx: float, dy: float, min_cells: int
) -> dict:
    """The map of the contact points ``d`` (from :func:`kinematics.world_positions`, with
    ``contact_error``): the map, its footprints and the free finger's reach (median base x −
    contact x over the free samples; NaN when none is free)."""
    free = d["contact_error"].abs() < threshold
    m = mapping.grid_map(d["xw_m"], d["yw_m"], d["contact_error"], dx=dx, dy=dy)
    f = mapping.extract_footprints(m, threshold, min_cells=min_cells)
    reach = float(np.median((d["x_m"] - d["xw_m"])[free])) if free.any() else math.nan
    return {"map": m, "foot": f, "reach_m": reach}


def world_scores(
    w: dict, d: pd.DataFrame, kin, objs: Sequence, base_z: float, threshold: float, ch7: bool
) -> dict:
    """A world map scored against the scene truth, no shift (:func:`mapping.scene_scores`), with
    the front-edge offset the free arc predicts per object (:func:`kinematics.first_touch_offset`;
    NaN when no sample is free);
    Ch. 6 adds the measured front and back edges per object, Ch. 7 (``ch7``) the edges per
    block, whether the boxes are separated and the detected gaps (m)."""
    m, f = w["map"], w["foot"]
    free = d["contact_error"].abs() < threshold
    blocks = blocks_of(objs) if ch7 else None
    w = w | mapping.scene_scores(f, m, objs, edge_objects=blocks)
    base_free = [0.0, 0.0, base_z]
    if free.any():
        y_free = float(d.loc[free, "y"].median())
        front = [kinematics.first_touch_offset(kin, y_free, base_free, o.height) for o in objs]
    else:  # the error above T all along (e.g. a saturated loop): no free arc to predict from
        front = [math.nan] * len(objs)
    w["objects"]["front_predicted_m"] = front
    if not ch7:
        for side in ("front", "back"):
            w["objects"][f"{side}_mean_m"] = [
                float(np.nanmean(1e-3 * w["edges"].loc[o.name, f"{side}_error_mm"])) for o in objs
            ]
        return w
    own = mapping.assign_components(f, objs, [o.name for o in objs], m, 0.0)
    w["separated"] = bool(
        len(f.components) == len(objs)
        and all(sum(n == o.name for n in own.values()) == 1 for o in objs)
    )
    w["detected_gap_m"] = _detected_gaps(w["edges"], objs, 1.0) if len(blocks) > 1 else []
    return w


def world_row(w: Mapping, reg_row: pd.Series, edge_mae_mm: float) -> dict:
    """A scene's world-frame scores beside the base-frame ones (registered and not)."""
    return {
        "iou_world": w["iou"],
        "iou_base_registered": reg_row["iou"],
        "iou_base_unregistered": reg_row["iou_base_frame"],
        "edge_mae_world_m": w["edge_mae_m"],
        "edge_mae_base_registered_m": 1e-3 * edge_mae_mm,
        "front_mean_world_m": w["front_mean_m"],
        "back_mean_world_m": w["back_mean_m"],
        "components_world": w["components"],
        "false_components_world": w["false_components"],
        "free_reach_m": w["reach_m"],
        "shift_m": reg_row["shift_m"],
    }
