"""Notebook 08's results file and the summary of a finger of your own, from the maps, their
scores and the world-frame maps (:mod:`kinesthetic.touch.map_scoring`), Ch. 6 and §7.6.

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9G–I).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from kinesthetic.io import contact_sign
from kinesthetic.touch import mapping
from kinesthetic.touch.mapping_workflow import Scans

__all__ = [
    "COMPONENT_COLUMNS",
    "ch7_results",
    "results",
    "your_finger_table",
]

#: the columns of a component that the results file keeps
COMPONENT_COLUMNS = ["cells", "x0_m", "x1_m", "y0_m", "y1_m", "cx_m", "cy_m", "mean_value"]


def _edge_means(edges: pd.DataFrame, passes: bool) -> dict:
    out = {}
    for o, g in edges.groupby(level="object"):
        out[o] = {
            "front_mean": float(g["front_error_mm"].mean()),
            "back_mean": float(g["back_error_mm"].mean()),
        }
        if passes:
            out[o]["passes"] = int(g["front_error_mm"].notna().sum())
    return out


def _world_common(world: Mapping) -> dict:
    return {
        "iou": {sc: float(w["iou"]) for sc, w in world.items()},
        "edge_error_m": {sc: w["edge_mae_m"] for sc, w in world.items()},
        "front_mean_m": {sc: w["front_mean_m"] for sc, w in world.items()},
        "back_mean_m": {sc: w["back_mean_m"] for sc, w in world.items()},
        "front_predicted_m": {
            sc: w["objects"]["front_predicted_m"].to_dict() for sc, w in world.items()
        },
    }


def ch7_results(
    scans7: Scans,
    *,
    reg7: pd.DataFrame,
    scores7: Mapping,
    edges7: Mapping,
    edge_mae7: Mapping,
    gaps7: Mapping,
    corr7: Mapping,
    pooled7: Mapping,
    pattern7: pd.DataFrame,
    cell_x_m: float,
    kin7,
    kin7_source: str,
    world7: Mapping,
) -> dict:
    """The §7.6 part of the results: ``iou`` and ``edge_error_mm`` per scene (merged into the
    Ch. 6 entries) and ``detail`` (the results' ``ch7``)."""
    scenes7 = scans7.scenes
    detail = {
        "scenes": scenes7,
        "shift_m": reg7["shift_m"].astype(float).to_dict(),
        "iou_base_frame": reg7["iou_base_frame"].astype(float).to_dict(),
        "iou_contact_truth_map": reg7["iou_contact_truth_map"].astype(float).to_dict(),
        "components": reg7["components"].astype(int).to_dict(),
        "gaps": gaps7,
        "iou_per_object": {sc: scores7[sc]["iou"].to_dict() for sc in scenes7},
        "error_level_kohm": {sc: scores7[sc]["level_kohm"].to_dict() for sc in scenes7},
        "extracted_size_m": {
            sc: scores7[sc][["length_m", "width_m"]].T.to_dict() for sc in scenes7
        },
        "edge_errors_mm": {sc: _edge_means(edges7[sc], passes=False) for sc in scenes7},
        "height_error_correlation": {"per_scene": corr7, "pooled": pooled7},
        "pass_step_m": pattern7["step_m"].astype(float).to_dict(),
        "map_threshold_kohm": scans7.threshold,
        "cell_x_m": cell_x_m,
        "world": {
            "point": "the lowest point of the finger's constant-curvature arc",
            "kinematics": kin7.to_dict(),
            "kinematics_source": kin7_source,
            **_world_common(world7),
            "components": {sc: int(w["components"]) for sc, w in world7.items()},
            "false_components": {sc: int(w["false_components"]) for sc, w in world7.items()},
            "separated": {sc: w["separated"] for sc, w in world7.items()},
            "detected_gap_m": {sc: w["detected_gap_m"] for sc, w in world7.items()},
            "extracted_size_m": {
                sc: w["objects"][["length_m", "width_m"]].T.to_dict() for sc, w in world7.items()
            },
            "free_reach_m": {sc: w["reach_m"] for sc, w in world7.items()},
        },
    }
    return {
        "iou": {sc: float(reg7.loc[sc, "iou"]) for sc in scenes7},
        "edge_error_mm": dict(edge_mae7),
        "detail": detail,
    }


def _world_results(world: Mapping, kin) -> dict | None:
    if not world:
        return None
    scored = {sc: w for sc, w in world.items() if "iou" in w}
    return {
        "point": "the lowest point of the finger's constant-curvature arc (setup.json kinematics)",
        "kinematics": kin.to_dict(),
        **_world_common(scored),
        "components": {sc: len(w["foot"].components) for sc, w in world.items()},
        "false_components": {sc: int(w["false_components"]) for sc, w in scored.items()},
        "extracted_size_m": {
            sc: w["objects"][["length_m", "width_m"]].T.to_dict() for sc, w in scored.items()
        },
        "free_reach_m": {sc: w["reach_m"] for sc, w in world.items()},
        "footprints": {
            sc: w["foot"].components[COMPONENT_COLUMNS].to_dict("records")
            for sc, w in world.items()
        },
    }


def results(
    scans: Scans,
    *,
    foot: Mapping,
    opposite: Mapping,
    reg: pd.DataFrame,
    scores: pd.DataFrame | None,
    edges: pd.DataFrame | None,
    edge_mae: Mapping,
    corr: Mapping,
    corr_scene: str | None,
    clearance: tuple | None,
    pooled: pd.DataFrame | None,
    agreement: Mapping,
    disagreeing: list,
    pattern: pd.DataFrame,
    sens: pd.DataFrame,
    thresholds: Sequence,
    wheel: dict | None,
    cell_x_m: float,
    world_reason: str | None,
    world: Mapping,
    kin,
    ch7: dict | None,
) -> dict:
    """Notebook 08's results file: ``iou`` / ``edge_error_mm`` of the Ch. 6 and §7.6 scenes,
    ``height_error_correlation`` of Ch. 6 (the §7.6 values under ``ch7``), and the summary."""
    scenes, scored = scans.scenes, scans.scored
    ch7 = ch7 or {"iou": {}, "edge_error_mm": {}, "detail": None}
    out = {
        "mode": "reproduction" if scans.reproduction else "your finger",
        contact_sign.RESULTS_KEY: scans.sign.to_json(),
        "signal_unit": scans.unit,
        "map_value": "contact-direction error sign·e (signal unit), mean per cell",
        "scored_scenes": scored,
        "footprints": {
            sc: foot[sc].components[COMPONENT_COLUMNS].to_dict("records") for sc in scenes
        },
        "iou": {**{sc: float(reg.loc[sc, "iou"]) for sc in scored}, **ch7["iou"]},
        "edge_error_mm": {**edge_mae, **ch7["edge_error_mm"]},
        "height_error_correlation": None if corr_scene is None else corr[corr_scene]["pearson"],
        "height_error_correlation_detail": None
        if corr_scene is None
        else {"scene": corr_scene, **corr[corr_scene]},
        "clearance_error_correlation": None
        if clearance is None
        else {"pearson": clearance[0], "spearman": clearance[1], "n_objects": len(pooled)},
        "iou_base_frame": {sc: float(reg.loc[sc, "iou_base_frame"]) for sc in scored},
        "iou_contact_truth_map": {sc: float(reg.loc[sc, "iou_contact_truth_map"]) for sc in scored},
        "shift_m": {sc: float(reg.loc[sc, "shift_m"]) for sc in scored},
        "iou_per_object": {sc: scores.loc[sc, "iou"].to_dict() for sc in scored},
        "edge_errors_mm": {sc: _edge_means(edges.loc[sc], passes=True) for sc in scored},
        "extracted_size_m": {
            sc: scores.loc[sc, ["length_m", "width_m"]].T.to_dict() for sc in scored
        },
        "error_level": {sc: scores.loc[sc, "mean_value"].to_dict() for sc in scored},
        "components": {sc: len(foot[sc].components) for sc in scenes},
        "opposite_sign_regions": {
            sc: opposite[sc]
            .components[["cells", "x0_m", "x1_m", "y0_m", "y1_m", "max_value"]]
            .rename(columns={"max_value": "peak"})
            .to_dict("records")
            for sc in scenes
        },
        "agreement_with_touch": None  # no on-board flag logged
        if not agreement
        else {
            "sample_fraction": float(np.mean([a["sample_fraction"] for a in agreement.values()])),
            "passes": agreement,
            "passes_disagreeing": disagreeing,
        },
        "pass_step_m": {sc: float(pattern.loc[sc, "step_m"]) for sc in scenes},
        "iou_vs_threshold": {
            sc: {str(T): float(sens.loc[(sc, T), "iou"]) for T in thresholds} for sc in scored
        },
        "valve_wheel": wheel,
        "map_threshold": scans.threshold,
        "map_threshold_source": scans.threshold_source,
        "cell_x_m": cell_x_m,
        "position": "base (flange) position x_m, y_m; map x = world x + shift_m",
        "world_reason": world_reason,
        "world": _world_results(world, kin),
        "ch7": ch7["detail"],
    }
    out["summary"] = [
        {
            "label": f"{sc}: objects mapped (bounding boxes)",
            "value": mapping.footprint_summary(
                foot[sc],
                scans.unit,
                *((reg.loc[sc, "shift_m"], reg.loc[sc, "iou"]) if sc in scored else ()),
            ),
            "figure": "08_footprints_edges.png",
        }
        for sc in scenes
    ]
    return out


def your_finger_table(
    scans: Scans,
    *,
    pattern: pd.DataFrame,
    foot: Mapping,
    opposite: Mapping,
    reg: pd.DataFrame,
    edge_mae: Mapping,
    world: Mapping,
    world_reason: str | None,
) -> pd.DataFrame:
    """The summary of a finger of your own: per scene, what the scans found (scene, what, value)."""
    T, unit, rows = scans.threshold, scans.unit, []
    for sc in scans.scenes:
        rows.append(
            {
                "scene": sc,
                "what": "passes × step (m)",
                "value": f"{int(pattern.loc[sc, 'passes'])} × {pattern.loc[sc, 'step_m']:.4f}",
            }
        )
        rows.append(
            {
                "scene": sc,
                "what": f"components above {T:g} {unit}",
                "value": len(foot[sc].components),
            }
        )
        rows += [
            {
                "scene": sc,
                "what": f"component {int(c.label)}: x, y extent (base frame, m)",
                "value": f"{c.x0_m:.3f} … {c.x1_m:.3f}, {c.y0_m:.3f} … {c.y1_m:.3f}",
            }
            for _, c in foot[sc].components.iterrows()
        ]
        opp = opposite[sc].components
        peak = f"{opp.max_value.max():.3g}" if len(opp) else "–"
        rows.append(
            {
                "scene": sc,
                "what": f"opposite-sign regions, not footprints: count, peak ({unit})",
                "value": f"{len(opp)}, {peak}",
            }
        )
        if sc in scans.scored:
            rows += [
                {
                    "scene": sc,
                    "what": "IoU with the setup.json truth (registered)",
                    "value": round(float(reg.loc[sc, "iou"]), 3),
                },
                {"scene": sc, "what": "mean |edge error| (mm)", "value": round(edge_mae[sc], 1)},
            ]
        if "iou" in world.get(sc, {}):
            rows += [
                {
                    "scene": sc,
                    "what": "IoU with the setup.json truth, world frame (contact point, no shift)",
                    "value": round(float(world[sc]["iou"]), 3),
                },
                {
                    "scene": sc,
                    "what": "mean |edge error|, world frame (m)",
                    "value": round(world[sc]["edge_mae_m"], 4),
                },
            ]
        elif world_reason is not None and sc == scans.scenes[0]:
            rows.append({"scene": sc, "what": "world-frame map", "value": world_reason})
    return pd.DataFrame(rows, columns=["scene", "what", "value"])
