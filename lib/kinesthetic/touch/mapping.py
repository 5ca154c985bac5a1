"""Workspace maps by touch: raster passes, (position, error) → map, footprints, scores.

The dissertation drags the finger at constant curvature along parallel passes half a finger
width apart and colours each end-effector position by the tracking error (§6.5, Fig. 6.13b/d;
§7.6, Fig. 7.9G–I: "composed only of the end-effector position and curvature error at the same
time point"). The map here is made the same way, from the **base (flange) position** logged
with each sample (``x_m``, ``y_m``), not from the fingertip: a real arm knows its flange, not
where along the soft finger the contact is. The map is therefore displaced from the objects by
the base-to-contact distance along the pass; :func:`best_shift` estimates that displacement.
Beyond the paper, the same functions grid the contact points that the finger's kinematics puts
in the world (:mod:`kinesthetic.touch.kinematics`); such a map is scored with ``shift_x = 0``.

Beyond the paper (hand-written here, no library does this scoring): footprints extracted by a
threshold and connected components (``scipy.ndimage.label``), an edge image (Sobel), each
component assigned to the true object it overlaps most, intersection-over-union per object and
per scene, the edge position error along the pass direction in mm, and the error level vs
object height (the paper notes that taller boxes give a larger error). Gridding uses
``scipy.stats.binned_statistic_2d``.

Either sign: the map is gridded from the contact-direction error ``sign · e``
(:mod:`kinesthetic.io.contact_sign`), positive in contact for a rising or a falling sensor; cells of the
opposite sign beyond T (release transients behind an object, a finger rubbing along a rim) are
:func:`opposite_regions`, reported with their size and never footprints.

Conventions: maps are arrays of shape (n_y, n_x) — rows are passes (y), columns the pass
direction (x); a "shift" s means an object point at world x appears in the map at x + s.

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pandas as pd
from scipy import ndimage, stats

__all__ = [
    "ErrorMap",
    "Footprints",
    "raster_passes",
    "pass_positions",
    "grid_map",
    "extract_footprints",
    "opposite_regions",
    "footprint_summary",
    "edge_image",
    "truth_mask",
    "iou",
    "best_shift",
    "best_of_shifted",
    "shifted_truths",
    "assign_components",
    "object_scores",
    "footprint_edge_errors",
    "scene_scores",
    "height_error_correlation",
    "plot_map",
]


class HasHeight(Protocol):
    """An object (or part) of a scene: ``height_at(x, y)`` > 0 where it covers the table."""

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...


def _positive(value: float, name: str) -> float:
    if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r}: expected a finite number > 0")
    return float(value)


# ---------------------------------------------------------------------------------------------
# scan planning
# ---------------------------------------------------------------------------------------------
def raster_passes(
    start: float,
    length: float,
    across: tuple[float, float],
    step: float,
    *,
    axis: str = "x",
    serpentine: bool = False,
) -> pd.DataFrame:
    """Parallel straight passes covering a rectangle, ``step`` apart (§6.5: 0.005 m; §7.6: 0.008 m).

    Args:
        start: coordinate where each pass starts along ``axis`` [m].
        length: pass length [m] (signed: negative runs towards smaller coordinates).
        across: (first, last) pass position on the other axis [m]; passes at first, first ± step, …
            up to and including last (within 1e-9 m).
        step: distance between passes [m], > 0 (half the finger width in the dissertation).
        axis: "x" or "y", the pass direction.
        serpentine: alternate the direction of every other pass (the dissertation's passes all run
            the same way; a serpentine path saves the return travel).
    Returns:
        DataFrame, one row per pass: ``pass``, ``x0_m``, ``y0_m``, ``x1_m``, ``y1_m``.
    Raises:
        ValueError: non-positive step, zero length, or an unknown axis.
    """
    step = _positive(step, "step")
    if not (math.isfinite(length) and length != 0):
        raise ValueError(f"length={length!r}: expected a finite non-zero pass length [m]")
    if axis not in ("x", "y"):
        raise ValueError(f"axis={axis!r}: expected 'x' or 'y'")
    a0, a1 = float(across[0]), float(across[1])
    n = int(math.floor(abs(a1 - a0) / step + 1e-9)) + 1
    pos = a0 + math.copysign(step, a1 - a0 if a1 != a0 else 1.0) * np.arange(n)
    rows = []
    for i, c in enumerate(pos):
        s0, s1 = (start, start + length) if not (serpentine and i % 2) else (start + length, start)
        p0, p1 = ((s0, c), (s1, c)) if axis == "x" else ((c, s0), (c, s1))
        rows.append({"pass": i, "x0_m": p0[0], "y0_m": p0[1], "x1_m": p1[0], "y1_m": p1[1]})
    return pd.DataFrame(rows)


def pass_positions(across: np.ndarray, tol: float = 1e-4) -> tuple[np.ndarray, float]:
    """The distinct pass positions in logged across-pass coordinates, and their median step.

    Args:
        across: the across-pass coordinate of every sample [m] (``y_m`` for passes along x).
        tol: positions closer than this are one pass [m].
    Returns:
        (sorted pass positions [m], median spacing [m]).
    Raises:
        ValueError: fewer than two passes, or non-finite values.
    """
    a = np.asarray(across, float)
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError("pass_positions: expected finite across-pass coordinates")
    a = np.sort(a)
    starts = np.r_[0, np.flatnonzero(np.diff(a) > tol) + 1]
    centers = np.array([np.median(g) for g in np.split(a, starts[1:])])
    if centers.size < 2:
        raise ValueError(f"pass_positions: found {centers.size} pass; expected at least two")
    return centers, float(np.median(np.diff(centers)))


# ---------------------------------------------------------------------------------------------
# gridding
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ErrorMap:
    """A gridded map: ``values[j, i]`` over cell ``[x_edges[i], x_edges[i+1]) × [y_edges[j], y_edges[j+1])``.

    Attributes:
        values: statistic of the samples in each cell (NaN where no sample fell) [error unit].
        count: number of samples per cell.
        x_edges, y_edges: cell boundaries [m] (base position frame).
    """

    values: np.ndarray
    count: np.ndarray
    x_edges: np.ndarray
    y_edges: np.ndarray

    @property
    def x_centers(self) -> np.ndarray:
        return 0.5 * (self.x_edges[1:] + self.x_edges[:-1])

    @property
    def y_centers(self) -> np.ndarray:
        return 0.5 * (self.y_edges[1:] + self.y_edges[:-1])

    @property
    def cell_area(self) -> float:
        """Area of one cell [m²] (the grid is regular)."""
        return float((self.x_edges[1] - self.x_edges[0]) * (self.y_edges[1] - self.y_edges[0]))


def _edges(lo: float, hi: float, step: float) -> np.ndarray:
    n = int(math.floor((hi - lo) / step + 1e-6)) + 1
    return lo - step / 2 + step * np.arange(n + 1)


def grid_map(
    x: np.ndarray,
    y: np.ndarray,
    value: np.ndarray,
    *,
    dx: float,
    dy: float,
    statistic: str = "mean",
) -> ErrorMap:
    """Grid scattered (position, value) samples into a regular map (``binned_statistic_2d``).

    Cells are centred on min(x) + k·dx and min(y) + k·dy, so with dy equal to the pass step each
    row holds one pass. Use the base (end-effector) position as the dissertation does.

    Args:
        x, y: sample positions [m] (base frame; x along the passes).
        value: the tracking error (or any per-sample value) at those positions.
        dx, dy: cell size along and across the passes [m], > 0.
        statistic: "mean", "median", "max" or "min" of the samples in a cell.
    Returns:
        :class:`ErrorMap`.
    Raises:
        ValueError: arrays of different lengths, empty or non-finite input, non-positive cells,
            an unknown statistic.
    """
    x, y, v = (np.asarray(a, float).ravel() for a in (x, y, value))
    if not (x.size == y.size == v.size) or x.size == 0:
        raise ValueError(
            f"grid_map: x, y and value must be non-empty and of equal length; got "
            f"{x.size}, {y.size}, {v.size}"
        )
    for name, a in (("x", x), ("y", y), ("value", v)):
        if not np.all(np.isfinite(a)):
            raise ValueError(
                f"grid_map: {name} has {int(np.sum(~np.isfinite(a)))} non-finite values"
            )
    dx, dy = _positive(dx, "dx"), _positive(dy, "dy")
    if statistic not in ("mean", "median", "max", "min"):
        raise ValueError(
            f"grid_map(statistic={statistic!r}): expected 'mean', 'median', 'max' or 'min'"
        )
    xe, ye = _edges(x.min(), x.max(), dx), _edges(y.min(), y.max(), dy)
    res = stats.binned_statistic_2d(y, x, v, statistic=statistic, bins=[ye, xe])
    count = stats.binned_statistic_2d(y, x, v, statistic="count", bins=[ye, xe]).statistic.astype(
        int
    )
    vals = np.where(count > 0, res.statistic, np.nan)
    return ErrorMap(vals, count, xe, ye)


# ---------------------------------------------------------------------------------------------
# image processing
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Footprints:
    """Connected components of a thresholded map.

    Attributes:
        mask: cells above the threshold that belong to a kept component (n_y, n_x).
        labels: component label per cell (0 = background), 1 … n.
        components: one row per kept component: ``label``, ``cells``, ``area_m2``, ``x0_m``,
            ``x1_m``, ``y0_m``, ``y1_m`` (bounding box from cell edges), ``cx_m``, ``cy_m``
            (centroid), ``mean_value``, ``max_value``.
    """

    mask: np.ndarray
    labels: np.ndarray
    components: pd.DataFrame


def extract_footprints(
    emap: ErrorMap, threshold: float, *, min_cells: int = 3, absolute: bool = False
) -> Footprints:
    """Threshold a map and split it into 4-connected components (``scipy.ndimage.label``).

    Args:
        emap: the map.
        threshold: cells with value > threshold (|value| if ``absolute``) are "touched"; the
            dissertation's detector uses T = 1 mm for a constant reference (§6.4.2).
        min_cells: components smaller than this are dropped as specks.
        absolute: threshold |value| (the detector's |e| > T) instead of the signed value (a
            blocked finger has e = ref − y > 0).
    Returns:
        :class:`Footprints` (labels renumbered 1 … n after dropping specks).
    Raises:
        ValueError: a non-finite threshold or min_cells < 1.
    """
    if not math.isfinite(threshold):
        raise ValueError(f"extract_footprints(threshold={threshold!r}): expected a finite number")
    if int(min_cells) != min_cells or min_cells < 1:
        raise ValueError(f"extract_footprints(min_cells={min_cells!r}): expected an integer ≥ 1")
    vals = np.abs(emap.values) if absolute else emap.values
    above = np.nan_to_num(vals, nan=-np.inf) > threshold
    raw, n = ndimage.label(above)
    sizes = ndimage.sum_labels(above, raw, index=np.arange(1, n + 1)) if n else np.array([])
    keep = np.flatnonzero(sizes >= min_cells) + 1
    labels = np.zeros_like(raw)
    for new, old in enumerate(keep, start=1):
        labels[raw == old] = new
    xe, ye, xc, yc = emap.x_edges, emap.y_edges, emap.x_centers, emap.y_centers
    rows = []
    for lab, sl in enumerate(ndimage.find_objects(labels), start=1):
        sel = labels == lab
        jj, ii = np.nonzero(sel)
        rows.append(
            {
                "label": lab,
                "cells": int(sel.sum()),
                "area_m2": float(sel.sum() * emap.cell_area),
                "x0_m": float(xe[sl[1].start]),
                "x1_m": float(xe[sl[1].stop]),
                "y0_m": float(ye[sl[0].start]),
                "y1_m": float(ye[sl[0].stop]),
                "cx_m": float(xc[ii].mean()),
                "cy_m": float(yc[jj].mean()),
                "mean_value": float(np.nanmean(emap.values[sel])),
                "max_value": float(np.nanmax(emap.values[sel])),
            }
        )
    cols = [
        "label",
        "cells",
        "area_m2",
        "x0_m",
        "x1_m",
        "y0_m",
        "y1_m",
        "cx_m",
        "cy_m",
        "mean_value",
        "max_value",
    ]
    return Footprints(labels > 0, labels, pd.DataFrame(rows, columns=cols))


def opposite_regions(emap: ErrorMap, threshold: float, *, min_cells: int = 3) -> Footprints:
    """Components of the cells whose value is below −``threshold``: the opposite-sign regions of a
    contact-direction map (release transients, rubbing), never footprints.

    Returns:
        :class:`Footprints` of the negated map (``mean_value``/``max_value`` are of −value, so
        ``max_value`` is the region's peak size, > threshold).

    Dissertation: §6.5 (the release after a box), beyond the paper.
    """
    flipped = ErrorMap(-emap.values, emap.count, emap.x_edges, emap.y_edges)
    return extract_footprints(flipped, threshold, min_cells=min_cells)


def footprint_summary(
    fp: Footprints, unit: str, shift_x: float | None = None, iou_value: float | None = None
) -> str:
    """One line: the number of footprints and each bounding box (base frame, m), with the
    registration shift and IoU when the scene was scored.
    """
    boxes = "; ".join(
        f"x {c.x0_m:.3f} … {c.x1_m:.3f} m, y {c.y0_m:.3f} … {c.y1_m:.3f} m "
        f"(mean {c.mean_value:.3g} {unit})"
        for c in fp.components.itertuples()
    )
    line = f"{len(fp.components)} object(s)" + (f": {boxes}" if boxes else "") + " (base frame)"
    if shift_x is not None and iou_value is not None:
        line += f"; IoU {iou_value:.2f} with the truth shifted by {1e3 * shift_x:.0f} mm"
    return line


def edge_image(emap: ErrorMap) -> np.ndarray:
    """Sobel gradient magnitude of the map [value unit per m] (empty cells taken as 0).

    The optional edge-detection view of §7.7's "combined with image processing techniques,
    object edges … can be achieved": large where the error jumps, i.e. along object outlines.
    """
    v = np.nan_to_num(emap.values, nan=0.0)
    dx = emap.x_edges[1] - emap.x_edges[0]
    dy = emap.y_edges[1] - emap.y_edges[0]
    gx = ndimage.sobel(v, axis=1) / (8 * dx)
    gy = ndimage.sobel(v, axis=0) / (8 * dy)
    return np.hypot(gx, gy)


# ---------------------------------------------------------------------------------------------
# comparison with the ground truth
# ---------------------------------------------------------------------------------------------
def truth_mask(objects: Sequence[HasHeight], emap: ErrorMap, shift_x: float = 0.0) -> np.ndarray:
    """Cells of ``emap`` whose centre lies over one of ``objects``, displaced by ``shift_x``.

    Args:
        objects: scene objects or parts (anything with ``height_at(x, y)``).
        emap: the map whose grid is used.
        shift_x: the base-to-contact displacement along the passes [m] (map x = world x + shift).
    Returns:
        bool array (n_y, n_x).
    """
    gx, gy = np.meshgrid(emap.x_centers - shift_x, emap.y_centers)
    out = np.zeros(gx.shape, bool)
    for obj in objects:
        out |= np.asarray(obj.height_at(gx, gy)) > 0
    return out


def iou(detected: np.ndarray, truth: np.ndarray) -> float | np.ndarray:
    """Intersection over union |A ∧ B| / |A ∨ B| of two boolean masks of the same shape; with
    ``truth`` stacked (…, n_y, n_x), the IoU of ``detected`` with each of its masks.

    Raises:
        ValueError: different shapes, or both masks empty (IoU undefined).
    """
    a, b = np.asarray(detected, bool), np.asarray(truth, bool)
    if a.shape != b.shape[b.ndim - a.ndim :]:
        raise ValueError(f"iou: masks of different shapes {a.shape} and {b.shape}")
    union = np.count_nonzero(a | b, axis=(-2, -1))
    if not np.all(union):
        raise ValueError("iou: both masks are empty; IoU is undefined")
    ratio = np.count_nonzero(a & b, axis=(-2, -1)) / union
    return float(ratio) if np.ndim(ratio) == 0 else ratio


def best_shift(
    mask: np.ndarray, objects: Sequence[HasHeight], emap: ErrorMap, shifts: np.ndarray
) -> tuple[float, float]:
    """The displacement along the passes that maximises the IoU of ``mask`` with the shifted truth.

    A one-parameter registration between the base-position map and the world (hand-written):
    the finger trails the base, so the map is the scene displaced by the base-to-contact
    distance. When the detection is longer than the object, a range of shifts gives the same
    IoU (the object fits anywhere inside it); the middle one of the tied maximisers is returned,
    which splits the excess between the front and the back edge.

    Args:
        mask: detected cells (n_y, n_x).
        objects: the scene's objects.
        emap: the map's grid.
        shifts: candidate displacements [m].
    Returns:
        (shift [m], IoU at that shift).
    Raises:
        ValueError: no candidate shifts.
    """
    shifts = np.asarray(shifts, float)
    if shifts.size == 0:
        raise ValueError("best_shift: expected at least one candidate shift")
    return best_of_shifted(mask, shifted_truths(objects, emap, shifts), shifts)


def shifted_truths(objects: Sequence[HasHeight], emap: ErrorMap, shifts: np.ndarray) -> np.ndarray:
    """:func:`truth_mask` for every displacement of ``shifts``, stacked (n_shifts, n_y, n_x):
    computed once, scored against many masks by :func:`best_of_shifted`."""
    return np.array([truth_mask(objects, emap, s) for s in np.asarray(shifts, float)], bool)


def best_of_shifted(
    mask: np.ndarray, truths: np.ndarray, shifts: np.ndarray
) -> tuple[float, float]:
    """:func:`best_shift` on truth masks already displaced (``truths[k]`` by ``shifts[k]``):
    each IoU as :func:`iou` computes it, the middle of the tied maximisers."""
    shifts, scores = np.asarray(shifts, float), iou(mask, truths)
    tied = np.flatnonzero(scores >= scores.max() - 1e-12)
    k = int(tied[len(tied) // 2])
    return float(shifts[k]), float(scores[k])


def assign_components(
    fp: Footprints,
    objects: Sequence[HasHeight],
    names: Sequence[str],
    emap: ErrorMap,
    shift_x: float,
) -> dict[int, str | None]:
    """Component label → name of the object it overlaps most (None: overlaps none, a false positive)."""
    if len(names) != len(objects):
        raise ValueError(f"assign_components: {len(objects)} objects but {len(names)} names")
    masks = [truth_mask([o], emap, shift_x) for o in objects]
    out: dict[int, str | None] = {}
    for lab in fp.components["label"]:
        sel = fp.labels == lab
        overlap = [np.count_nonzero(sel & m) for m in masks]
        out[int(lab)] = names[int(np.argmax(overlap))] if max(overlap, default=0) > 0 else None
    return out


def object_scores(
    fp: Footprints, emap: ErrorMap, objects: Sequence, shift_x: float
) -> pd.DataFrame:
    """Per true object: IoU, components, extracted size vs true size, mean map value, height.

    Args:
        fp: the extracted footprints.
        emap: the map they come from.
        objects: scene objects with ``name``, ``footprint`` (x0, x1, y0, y1), ``height`` and
            ``height_at`` (:class:`kinesthetic.io.scenes.SceneObject`).
        shift_x: the registration displacement [m].
    Returns:
        DataFrame indexed by object name: ``iou``, ``components``, ``length_m``/``width_m``
        (extent along/across the passes of its components, bounding box), ``true_length_m``,
        ``true_width_m``, ``dx_center_mm``/``dy_center_mm`` (extracted − true centre, after the
        shift), ``mean_value`` (mean map value over its components), ``height_m``.
    """
    names = [o.name for o in objects]
    owner = assign_components(fp, objects, names, emap, shift_x)
    rows = []
    for obj in objects:
        labs = [lab for lab, n in owner.items() if n == obj.name]
        sel = np.isin(fp.labels, labs) & (fp.labels > 0)
        x0, x1, y0, y1 = obj.footprint
        row = {
            "object": obj.name,
            "iou": iou(sel, truth_mask([obj], emap, shift_x)),
            "components": len(labs),
            "true_length_m": x1 - x0,
            "true_width_m": y1 - y0,
            "height_m": obj.height,
        }
        if labs:
            comp = fp.components[fp.components["label"].isin(labs)]
            jj, ii = np.nonzero(sel)
            row.update(
                length_m=comp["x1_m"].max() - comp["x0_m"].min(),
                width_m=comp["y1_m"].max() - comp["y0_m"].min(),
                dx_center_mm=1e3
                * ((comp["x0_m"].min() + comp["x1_m"].max()) / 2 - shift_x - (x0 + x1) / 2),
                dy_center_mm=1e3 * ((comp["y0_m"].min() + comp["y1_m"].max()) / 2 - (y0 + y1) / 2),
                mean_value=float(np.nanmean(emap.values[sel])),
            )
        else:
            row.update(
                length_m=np.nan,
                width_m=np.nan,
                dx_center_mm=np.nan,
                dy_center_mm=np.nan,
                mean_value=np.nan,
            )
        rows.append(row)
    return pd.DataFrame(rows).set_index("object")


def footprint_edge_errors(
    fp: Footprints, emap: ErrorMap, obj, shift_x: float, resolution: float = 2e-4
) -> pd.DataFrame:
    """Front and back edge errors along the passes, one row per pass (map row) over the object.

    For each row whose centre line crosses the object, the true front/back edges are the first
    and last x where the object covers that line (sampled every ``resolution`` m), displaced by
    ``shift_x``; the detected ones are the left edge of the first and the right edge of the last
    cell of the object's components on that row. Errors are detected − true, in mm (positive =
    further along the pass direction).

    Args:
        fp, emap: extracted footprints and their map.
        obj: a scene object (``name``, ``footprint``, ``height_at``).
        shift_x: the registration displacement [m].
        resolution: sampling step of the true edge along the row [m], > 0.
    Returns:
        DataFrame with ``y_m``, ``true_front_m``, ``true_back_m``, ``front_m``, ``back_m``,
        ``front_error_mm``, ``back_error_mm``; rows where the object is not detected have NaN
        detected edges and errors.
    """
    resolution = _positive(resolution, "resolution")
    owner = assign_components(fp, [obj], [obj.name], emap, shift_x)
    labs = [lab for lab, n in owner.items() if n == obj.name]
    x0, x1, _, _ = obj.footprint
    line = np.arange(x0 - resolution, x1 + 2 * resolution, resolution)
    rows = []
    for j, yc in enumerate(emap.y_centers):
        covered = np.asarray(obj.height_at(line, np.full_like(line, yc))) > 0
        if not covered.any():
            continue
        tf, tb = line[covered][0] + shift_x, line[covered][-1] + shift_x
        on = np.flatnonzero(np.isin(fp.labels[j], labs) & (fp.labels[j] > 0))
        f, b = (emap.x_edges[on[0]], emap.x_edges[on[-1] + 1]) if on.size else (np.nan, np.nan)
        rows.append(
            {
                "y_m": float(yc),
                "true_front_m": tf,
                "true_back_m": tb,
                "front_m": f,
                "back_m": b,
                "front_error_mm": 1e3 * (f - tf),
                "back_error_mm": 1e3 * (b - tb),
            }
        )
    return pd.DataFrame(
        rows,
        columns=[
            "y_m",
            "true_front_m",
            "true_back_m",
            "front_m",
            "back_m",
            "front_error_mm",
            "back_error_mm",
        ],
    )


def scene_scores(
    fp: Footprints,
    emap: ErrorMap,
    objects: Sequence,
    shift_x: float = 0.0,
    edge_objects: Sequence | None = None,
) -> dict:
    """A map's scores against a scene's truth: IoU, per-object scores, edge errors in m.

    Args:
        fp, emap: extracted footprints and their map.
        objects: the scene's objects (:class:`kinesthetic.io.scenes.SceneObject`).
        shift_x: the registration displacement [m]; 0 for a map already in world coordinates.
        edge_objects: the objects whose front/back edges are scored (default ``objects``; pass
            one object holding all parts for boxes that touch, which have one front and one back).
    Returns:
        dict: ``iou`` (scene), ``objects`` (:func:`object_scores`), ``edges``
        (:func:`footprint_edge_errors` per edge object, indexed (object, row)), ``edge_mae_m``
        (mean |front and back error|), ``front_mean_m``, ``back_mean_m``, ``components``,
        ``false_components`` (components overlapping no object).
    """
    edge_objects = list(objects) if edge_objects is None else list(edge_objects)
    owner = assign_components(fp, objects, [o.name for o in objects], emap, shift_x)
    edges = pd.concat(
        {o.name: footprint_edge_errors(fp, emap, o, shift_x) for o in edge_objects},
        names=["object", "row"],
    )
    front, back = (1e-3 * edges[c].to_numpy() for c in ("front_error_mm", "back_error_mm"))
    both = np.r_[front, back]
    finite = both[np.isfinite(both)]
    return {
        "iou": iou(fp.mask, truth_mask(objects, emap, shift_x)),
        "objects": object_scores(fp, emap, objects, shift_x),
        "edges": edges,
        "edge_mae_m": float(np.mean(np.abs(finite))) if finite.size else math.nan,
        "front_mean_m": float(np.nanmean(front)) if np.isfinite(front).any() else math.nan,
        "back_mean_m": float(np.nanmean(back)) if np.isfinite(back).any() else math.nan,
        "components": len(fp.components),
        "false_components": sum(v is None for v in owner.values()),
    }


def height_error_correlation(
    heights: Sequence[float], levels: Sequence[float]
) -> tuple[float, float]:
    """Pearson r and Spearman ρ between object heights and their map error levels.

    Raises:
        ValueError: fewer than three finite pairs (a correlation of two points is always ±1),
            different lengths, or constant input.
    """
    h, v = np.asarray(heights, float), np.asarray(levels, float)
    if h.shape != v.shape:
        raise ValueError(f"height_error_correlation: {h.size} heights but {v.size} levels")
    ok = np.isfinite(h) & np.isfinite(v)
    if ok.sum() < 3:
        raise ValueError(
            f"height_error_correlation: {int(ok.sum())} finite (height, level) pairs; expected ≥ 3"
        )
    if np.ptp(h[ok]) == 0 or np.ptp(v[ok]) == 0:
        raise ValueError(
            "height_error_correlation: heights or levels are constant; correlation undefined"
        )
    return float(stats.pearsonr(h[ok], v[ok]).statistic), float(
        stats.spearmanr(h[ok], v[ok]).statistic
    )


# ---------------------------------------------------------------------------------------------
# plotting
# ---------------------------------------------------------------------------------------------
def plot_map(
    emap: ErrorMap,
    ax=None,
    *,
    objects: Sequence = (),
    shift_x: float = 0.0,
    vmin: float | None = None,
    vmax: float | None = None,
    cmap: str = "viridis",
    label: str = "contact-direction error sign·e",
    colorbar: bool = True,
    frame: str = "base",
):
    """Fig. 6.13b/d-style map coloured by the tracking error, with true outlines and centres.

    Args:
        emap: the map.
        ax: matplotlib axes (a new figure if None).
        objects: scene objects whose footprint rectangles (displaced by ``shift_x``) are drawn in
            red, with their centres marked as in Fig. 6.13.
        shift_x: displacement of the true outlines [m].
        vmin, vmax, cmap, label: colour scale and its label.
        colorbar: add a colour bar.
        frame: names the axes: "base" (the map of base positions) or "world" (contact points
            placed by :mod:`kinesthetic.touch.kinematics`).
    Returns:
        the axes.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    mesh = ax.pcolormesh(
        emap.x_edges,
        emap.y_edges,
        np.ma.masked_invalid(emap.values),
        cmap=cmap,
        vmin=vmin,
        vmax=vmax,
        shading="flat",
    )
    for obj in objects:
        x0, x1, y0, y1 = obj.footprint
        ax.plot(np.r_[x0, x1, x1, x0, x0] + shift_x, [y0, y0, y1, y1, y0], color="red", lw=1.0)
        ax.plot((x0 + x1) / 2 + shift_x, (y0 + y1) / 2, "r+", ms=8)
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=label, shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{frame} x [m] (pass direction)")
    ax.set_ylabel(f"{frame} y [m]")
    return ax
