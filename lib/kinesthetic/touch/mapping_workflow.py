"""Notebook 08's plumbing around the workspace maps: what a dataset of raster scans holds (Ch. 6
and the §7.6 scans), the passes and their pattern, the registration, the world-frame maps, the
valve wheel's parts, the results file and the summary of a finger of your own (as
:mod:`kinesthetic.touch.detection_workflow` is notebook 03's).

The computations the notebook shows — the gridding by hand, the threshold and connected
components, the searched shift, IoU and edge errors against the scene truth, the contact point
from the kinematics — stay in the notebook, on the functions of :mod:`kinesthetic.touch.mapping`
and :mod:`kinesthetic.touch.kinematics`.

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9G–I).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import ndimage

from kinesthetic import paths
from kinesthetic.io import DataError, contact_sign, load_runs, load_setup, units
from kinesthetic.io.results import read_results
from kinesthetic.io.scenes import SceneObject
from kinesthetic.touch import contact_tasks as ctk
from kinesthetic.touch import kinematics, mapping

__all__ = [
    "COMPONENT_COLUMNS",
    "Scans",
    "load",
    "load_ch7",
    "ch7_selection",
    "scene_passes",
    "flag_agreement",
    "pattern_row",
    "pattern_table",
    "gridding_line",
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
    "world_reason",
    "world_map",
    "world_scores",
    "world_row",
    "outline",
    "figure_prefix",
    "ch7_results",
    "results",
    "your_finger_table",
]

#: the columns of a component that the results file keeps
COMPONENT_COLUMNS = ["cells", "x0_m", "x1_m", "y0_m", "y1_m", "cx_m", "cy_m", "mean_value"]
#: the Fig. 6.13 panel of each shipped scene (titles of a reproduction)
FIG_6_13 = {"boxes_table": "b", "valve_wheel": "d"}


@dataclass(frozen=True)
class Scans:
    """A dataset of raster scans as notebook 08 reads it.

    Attributes:
        raw_dir: the folder; runs, setup: :func:`kinesthetic.io.load_runs`, :func:`load_setup`;
        raster: the runs_meta rows with ``task == raster``; scenes: their scenes, in file order;
        truth: scene → its setup.json truth (the scenes that can be scored); scored: those scenes;
        unit: the signal unit; threshold, threshold_source: the map threshold and where it came
        from; sign: the contact sign; reproduction: setup.json reproduces ``chapter``.
    """

    raw_dir: str
    runs: object
    setup: object
    raster: pd.DataFrame
    scenes: list
    truth: dict
    scored: list
    unit: str
    threshold: float
    threshold_source: str
    sign: contact_sign.ContactSign
    reproduction: bool

    def mode(self) -> str:
        """The line that says the mode, the sign, the threshold and the scored scenes."""
        s, unscored = self.setup, [sc for sc in self.scenes if sc not in self.truth]
        return (
            f"mode: {'reproduction of ' + s.reproduces if s.reproduces else 'your finger'}; "
            f"contact sign {self.sign.sign:+d} (a {self.sign.word} sensor, from {self.sign.source}); "
            f"map threshold {self.threshold:g} {self.unit} ({self.threshold_source}); "
            f"scenes scored against setup.json truth: {self.scored or 'none'}"
            + (f"; not scored (no truth): {unscored}" if unscored else "")
        )

    def table(self) -> pd.DataFrame:
        """Per scene: the number of passes and the first reference kind and threshold."""
        cols = [c for c in ("reference_kind", "threshold") if c in self.raster]
        return self.raster.groupby("scene")[cols].agg(["count", "first"])


def _raster(runs, parameter: str, raw_dir: str) -> pd.DataFrame:
    """The raster runs of a dataset (DataError naming the parameter when it has none)."""
    if "scene" not in runs.meta.columns or not {"x_m", "y_m"} <= set(runs.samples.columns):
        raise DataError(
            f"{parameter}={raw_dir!r}: mapping needs a 'scene' column in runs_meta.csv and base "
            "positions x_m, y_m in runs.csv"
        )
    raster = runs.meta[runs.meta["task"] == "raster"]
    if raster.empty:
        raise DataError(f"{parameter}={raw_dir!r}: runs_meta.csv has no run with task == 'raster'")
    return raster


def load(raw_dir: str, processed_dir: str, map_threshold: float) -> Scans:
    """The Ch. 6 (or your finger's) scans of ``raw_dir``: the map threshold is the parameter
    when > 0, else the first pass's runs_meta threshold, setup.json ``thresholds`` for its
    reference kind, or notebook 06's table; the contact sign from setup.json, 04/01 or the
    on-board controller's sign read off the logs.

    Raises:
        DataError: no scene column, no base positions, or no raster run (naming ``raw_dir``).
    """
    runs, setup = load_runs(paths.input_dir(raw_dir)), load_setup(raw_dir)
    unit = units.signal_unit(setup, "signal unit")
    raster = _raster(runs, "raw_dir", raw_dir)
    scenes = list(dict.fromkeys(raster["scene"]))
    truth = {sc: setup.scene(sc) for sc in scenes if sc in setup.scenes}
    table06 = (read_results(processed_dir, "06_error_distributions_thresholds") or {}).get(
        "threshold"
    )
    T, source = ctk.detection_threshold(
        runs.meta, raster.index[0], setup.thresholds, table06, map_threshold
    )
    slopes = ctk.controller_samples(runs, list(raster.index), dict.fromkeys(raster.index, T))
    sign = contact_sign.for_dataset(setup, processed_dir, {ctk.SIGN_SOURCE: slopes})
    return Scans(
        raw_dir=raw_dir,
        runs=runs,
        setup=setup,
        raster=raster,
        scenes=scenes,
        truth=truth,
        scored=[sc for sc in scenes if sc in truth],
        unit=unit,
        threshold=T,
        threshold_source=source,
        sign=sign,
        reproduction=setup.reproduces == "ch6",
    )


def ch7_selection(ch7_raw_dir: str) -> tuple[bool, str, object]:
    """Whether the §7.6 section runs on ``ch7_raw_dir``, why not, and its setup (None without a
    folder): it reproduces §7.6 on the shipped scans (setup.json ``reproduces: ch7``); a finger's
    own scans go to ``raw_dir``."""
    if not ch7_raw_dir:
        return (
            False,
            "no ch7_raw_dir (auto follows a shipped raw_dir only): §7.6 not reproduced",
            None,
        )
    setup = load_setup(ch7_raw_dir)
    if setup.reproduces == "ch7":
        return True, "", setup
    return (
        False,
        f"ch7_raw_dir={ch7_raw_dir!r} does not declare reproduces 'ch7' in its setup.json: this "
        "section reproduces §7.6 on the shipped scans; a finger's own scans go to raw_dir (any "
        "unit, truth optional)",
        setup,
    )


def load_ch7(ch7_raw_dir: str, processed_dir: str, ch7_map_threshold: float) -> Scans:
    """The §7.6 scans: every scene must have its truth in setup.json (the section scores them);
    the map threshold is the parameter when > 0, else the first pass's on-board T.

    Raises:
        DataError: no scene column, base positions or raster run, or a scene without truth.
    """
    runs, setup = (
        load_runs(paths.input_dir(ch7_raw_dir, parameter="ch7_raw_dir")),
        load_setup(ch7_raw_dir),
    )
    raster = _raster(runs, "ch7_raw_dir", ch7_raw_dir)
    scenes = list(dict.fromkeys(raster["scene"]))
    missing = [sc for sc in scenes if sc not in setup.scenes]
    if missing:
        raise DataError(
            f"ch7_raw_dir={ch7_raw_dir!r}: the Ch. 7 section scores the scans; setup.json has no "
            f"truth for {missing}"
        )
    T_run = {n: ctk.detection_threshold(runs.meta, n, setup.thresholds)[0] for n in raster.index}
    sign = contact_sign.for_dataset(
        setup, processed_dir, {ctk.SIGN_SOURCE: ctk.controller_samples(runs, list(T_run), T_run)}
    )
    T, source = (
        (ch7_map_threshold, "parameter")
        if ch7_map_threshold
        else (ctk.run_threshold(runs.meta, raster.index[0], setup.thresholds), "on-board T")
    )
    return Scans(
        raw_dir=ch7_raw_dir,
        runs=runs,
        setup=setup,
        raster=raster,
        scenes=scenes,
        truth={sc: setup.scene(sc) for sc in scenes},
        scored=scenes,
        unit="kΩ",
        threshold=T,
        threshold_source=source,
        sign=sign,
        reproduction=True,
    )


def scene_passes(scans: Scans, settle_s: float) -> dict[str, pd.DataFrame]:
    """Scene → its raster samples from ``settle_s`` on, with ``contact_error`` = sign · e."""
    s = scans.runs.samples
    return {
        sc: s[
            s["run"].isin(scans.runs.select(task="raster", scene=sc)) & (s["t_s"] >= settle_s)
        ].assign(contact_error=lambda d: scans.sign.sign * d["error"])
        for sc in scans.scenes
    }


def flag_agreement(scans: Scans, threshold: float) -> tuple[dict, list, str]:
    """The §6.5 block replayed offline on every pass (sign · e > T, the debounce in logged
    samples) against the on-board flag: (pass → agreement, the passes that disagree, the line
    that says so); ({}, [], why) when no flag is logged."""
    runs, setup = scans.runs, scans.setup
    samples = runs.samples[runs.samples["run"].isin(scans.raster.index)]
    agreement = {
        n: ctk.flag_agreement(
            ctk.contact_block(
                g["error"], threshold, scans.sign.sign, ctk.log_debounce(g["t_s"], setup.h_s)
            ),
            g["touch"],
            g["t_s"],
        )
        for n, g in samples.groupby("run")
        if runs.has_touch_flag
    }
    bad = [n for n, a in agreement.items() if not a["agree"]]
    if not agreement:
        return (
            agreement,
            bad,
            "no on-board touch flag in the log: the map stands on the offline detection alone",
        )
    named = f" ({', '.join(bad[:8])}{' …' if len(bad) > 8 else ''})" if bad else ""
    share = np.mean([a["sample_fraction"] for a in agreement.values()])
    return (
        agreement,
        bad,
        f"offline block = on-board touch on {share:.1%} of the samples; passes whose events "
        f"differ by more than one sample period: {len(bad)} of {len(agreement)}{named}",
    )


def pattern_row(d: pd.DataFrame, moving: bool = False) -> dict:
    """What the logs say about a scene's passes: their number and step (from the logged base
    positions), extent, base height and speed — Ch. 6: the 90th percentile of the speed along
    a pass (its cruise); ``moving`` (Ch. 7): the median while the base moves forward."""
    ys, step = mapping.pass_positions(d["y_m"])
    same = d["run"] == d["run"].shift()
    v = (d["x_m"].diff() / d["t_s"].diff())[same & (d["x_m"].diff() > 0) if moving else same]
    return {
        "passes": len(ys),
        "step_m": step,
        "y_first_m": ys[0],
        "y_last_m": ys[-1],
        "x_start_m": d["x_m"].min(),
        "x_end_m": d["x_m"].max(),
        "base_z_m": d["z_m"].median() if "z_m" in d else np.nan,
        "cruise_speed_m_s": v.median() if moving else v.quantile(0.9),
    }


def pattern_table(passes: Mapping, scans7: Scans | None = None) -> pd.DataFrame:
    """:func:`pattern_row` per scene; for the §7.6 scans (``scans7``) the speed while moving and
    each scene's on-board threshold (``threshold_kohm``)."""
    rows = {}
    for sc, d in passes.items():
        rows[sc] = pattern_row(d, moving=scans7 is not None)
        if scans7 is not None:
            first = scans7.raster[scans7.raster["scene"] == sc].index[0]
            rows[sc]["threshold_kohm"] = ctk.run_threshold(
                scans7.runs.meta, first, scans7.setup.thresholds
            )
    return pd.DataFrame(rows).T


def gridding_line(by_hand: np.ndarray, emap: mapping.ErrorMap, strict: bool) -> str:
    """Whether the gridding by hand equals :func:`mapping.grid_map`, in one line.

    Raises:
        ValueError: ``strict`` (a reproduction: no sample lies on a cell edge) and they differ.
    """
    agree = by_hand.shape == emap.values.shape and np.allclose(
        by_hand, emap.values, rtol=1e-12, atol=1e-12, equal_nan=True
    )
    if strict and not agree:
        raise ValueError("the gridding by hand differs from mapping.grid_map on the shipped scans")
    why = " (samples that lie exactly on cell edges are binned differently; the library's map is used)"
    return f"gridding by hand = mapping.grid_map: {agree}" + ("" if agree else why)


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
        for T in thresholds:
            fT = mapping.extract_footprints(m, T, min_cells=min_cells)
            iou_T = (
                mapping.best_shift(fT.mask, truth[sc].objects, m, shifts)[1]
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


def world_reason(scans: Scans) -> str | None:
    """Why the maps stay in the base frame (None: setup.json declares the kinematics and the
    logs the base height)."""
    if scans.setup.kinematics is None:
        return (
            f"raw_dir={scans.raw_dir!r}: setup.json declares no 'kinematics' (finger length, "
            "curvature per unit of the reading, mount), so where the finger touched is unknown: "
            "the maps stay in the base frame"
            + (", registered by the searched shift" if scans.scored else "")
        )
    if "z_m" not in scans.runs.samples.columns:
        return (
            f"raw_dir={scans.raw_dir!r}: setup.json declares 'kinematics' but runs.csv has no base "
            "height z_m: the maps stay in the base frame"
        )
    return None


def world_map(
    d: pd.DataFrame, kin, *, threshold: float, dx: float, dy: float, min_cells: int
) -> dict:
    """The map of the contact points ``d`` (from :func:`kinematics.world_positions`, with
    ``contact_error``): the map, its footprints and the free finger's reach (median base x −
    contact x over the free samples)."""
    free = d["contact_error"].abs() < threshold
    m = mapping.grid_map(d["xw_m"], d["yw_m"], d["contact_error"], dx=dx, dy=dy)
    f = mapping.extract_footprints(m, threshold, min_cells=min_cells)
    return {"map": m, "foot": f, "reach_m": float(np.median((d["x_m"] - d["xw_m"])[free]))}


def world_scores(
    w: dict, d: pd.DataFrame, kin, objs: Sequence, base_z: float, threshold: float, ch7: bool
) -> dict:
    """A world map scored against the scene truth, no shift (:func:`mapping.scene_scores`), with
    the front-edge offset the free arc predicts per object (:func:`kinematics.first_touch_offset`);
    Ch. 6 adds the measured front and back edges per object, Ch. 7 (``ch7``) the edges per
    block, whether the boxes are separated and the detected gaps (m)."""
    m, f = w["map"], w["foot"]
    free = d["contact_error"].abs() < threshold
    blocks = blocks_of(objs) if ch7 else None
    w = w | mapping.scene_scores(f, m, objs, edge_objects=blocks)
    y_free, base_free = float(d.loc[free, "y"].median()), [0.0, 0.0, base_z]
    w["objects"]["front_predicted_m"] = [
        kinematics.first_touch_offset(kin, y_free, base_free, o.height) for o in objs
    ]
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


def outline(ax, components: pd.DataFrame, style: str, lw: float) -> None:
    """Draw each component's bounding box."""
    for _, c in components.iterrows():
        ax.plot(
            [c.x0_m, c.x1_m, c.x1_m, c.x0_m, c.x0_m],
            [c.y0_m, c.y0_m, c.y1_m, c.y1_m, c.y0_m],
            style,
            lw=lw,
        )


def figure_prefix(scene: str, reproduction: bool) -> str:
    """The dissertation's figure number before a map's title, on a reproduction."""
    return f"Fig. 6.13{FIG_6_13.get(scene, '')} — " if reproduction else ""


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
