"""kinesthetic.touch.mapping on synthetic maps whose answers are known by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from kinesthetic.io.scenes import BoxPart, SceneObject
from kinesthetic.touch import mapping as mp

DX, DY = 0.004, 0.005


def lattice(nx=50, ny=20, x0=0.0, y0=-0.05):
    """Sample positions on a regular lattice (one sample per cell centre)."""
    xs = x0 + DX * np.arange(nx)
    ys = y0 + DY * np.arange(ny)
    gx, gy = np.meshgrid(xs, ys)
    return gx.ravel(), gy.ravel(), xs, ys


def box(name, x0, x1, y0, y1, h):
    return SceneObject(name, (BoxPart(((x0 + x1) / 2, (y0 + y1) / 2), (x1 - x0, y1 - y0, h)),))


def rect_map(rects, nx=50, ny=20, background=0.0):
    """A map of cell-aligned rectangles: rects = [(i0, i1, j0, j1, value)] in cell indices (end exclusive)."""
    x, y, xs, ys = lattice(nx, ny)
    v = np.full((ny, nx), background)
    for i0, i1, j0, j1, val in rects:
        v[j0:j1, i0:i1] = val
    return mp.grid_map(x, y, v.ravel(), dx=DX, dy=DY)


# --- scan planning ------------------------------------------------------------------------------
def test_raster_passes_cover_the_range_in_steps():
    p = mp.raster_passes(0.02, 0.41, (-0.095, 0.095), 0.005)
    assert len(p) == 39  # (0.19 / 0.005) + 1, as the Ch. 6 boxes_table raster
    np.testing.assert_allclose(np.diff(p["y0_m"]), 0.005)
    assert (
        (p["x0_m"] == 0.02).all()
        and np.allclose(p["x1_m"], 0.43)
        and (p["y0_m"] == p["y1_m"]).all()
    )


def test_serpentine_and_y_axis_passes():
    p = mp.raster_passes(0.0, 0.1, (0.0, 0.024), 0.008, axis="y", serpentine=True)
    assert len(p) == 4
    np.testing.assert_allclose(p["x0_m"], [0, 0.008, 0.016, 0.024])
    assert list(p["y0_m"]) == [0.0, 0.1, 0.0, 0.1] and list(p["y1_m"]) == [0.1, 0.0, 0.1, 0.0]


def test_pass_positions_and_step():
    y = np.repeat([-0.01, -0.005, 0.0, 0.005], 7) + np.tile(np.linspace(-2e-6, 2e-6, 7), 4)
    pos, step = mp.pass_positions(y)
    np.testing.assert_allclose(pos, [-0.01, -0.005, 0.0, 0.005], atol=1e-9)
    assert step == pytest.approx(0.005)


# --- gridding -----------------------------------------------------------------------------------
def test_grid_map_puts_each_sample_in_its_cell_and_averages():
    x, y, xs, ys = lattice(10, 4)
    v = np.arange(x.size, dtype=float)
    m = mp.grid_map(np.r_[x, x[:1]], np.r_[y, y[:1]], np.r_[v, 10.0], dx=DX, dy=DY)
    assert m.values.shape == (4, 10)
    np.testing.assert_allclose(m.x_centers, xs, atol=1e-12)
    np.testing.assert_allclose(m.y_centers, ys, atol=1e-12)
    assert m.values[0, 0] == pytest.approx(5.0)  # mean of 0 and 10
    assert m.count[0, 0] == 2 and m.count.sum() == x.size + 1
    np.testing.assert_allclose(m.values.ravel()[1:], v[1:])
    assert m.cell_area == pytest.approx(DX * DY)


def test_grid_map_max_statistic_and_empty_cells_are_nan():
    m = mp.grid_map(
        [0.0, 0.0, 0.008], [0.0, 0.0, 0.0], [1.0, 3.0, 2.0], dx=DX, dy=DY, statistic="max"
    )
    assert m.values.shape == (1, 3)
    assert m.values[0, 0] == 3.0 and math.isnan(m.values[0, 1]) and m.values[0, 2] == 2.0


# --- footprints ---------------------------------------------------------------------------------
def test_two_rectangles_give_two_components_with_their_boxes():
    m = rect_map(
        [(5, 15, 2, 8, 5.0), (30, 40, 10, 16, 2.0), (45, 46, 0, 1, 9.0)]
    )  # last: 1-cell speck
    fp = mp.extract_footprints(m, 1.0, min_cells=3)
    c = fp.components
    assert len(c) == 2 and list(c["cells"]) == [60, 60]
    r0 = c.iloc[0]
    assert r0["x0_m"] == pytest.approx(5 * DX - DX / 2) and r0["x1_m"] == pytest.approx(
        15 * DX - DX / 2
    )
    assert r0["y0_m"] == pytest.approx(-0.05 + 2 * DY - DY / 2) and r0["y1_m"] == pytest.approx(
        -0.05 + 8 * DY - DY / 2
    )
    assert r0["mean_value"] == 5.0 and c.iloc[1]["mean_value"] == 2.0
    assert r0["area_m2"] == pytest.approx(60 * DX * DY)
    assert fp.mask.sum() == 120  # the speck is dropped
    assert len(mp.extract_footprints(m, 1.0, min_cells=1).components) == 3
    assert len(mp.extract_footprints(m, 3.0).components) == 1  # only the 5.0 rectangle is above 3


def test_diagonal_cells_are_not_connected_and_absolute_threshold():
    m = rect_map([(2, 4, 2, 4, 5.0), (4, 6, 4, 6, -5.0)])
    assert len(mp.extract_footprints(m, 1.0, min_cells=1).components) == 1
    assert (
        len(mp.extract_footprints(m, 1.0, min_cells=1, absolute=True).components) == 2
    )  # 4-connectivity


def test_edge_image_marks_the_outline_only():
    m = rect_map([(10, 30, 5, 15, 4.0)])
    g = mp.edge_image(m)
    assert g[10, 20] == 0 and g[0, 0] == 0  # interior and far background
    assert g[10, 10] > 0 and g[10, 9] > 0 and g[5, 20] > 0 and g[4, 20] > 0
    # a unit step across x: Sobel/8dx gives (v/2)/dx on each side of the edge, mid-row
    assert g[10, 10] == pytest.approx(4.0 / 2 / DX)


# --- comparison with the truth ------------------------------------------------------------------
def test_iou_by_hand():
    a = np.zeros((10, 10), bool)
    b = np.zeros((10, 10), bool)
    a[0:4, 0:10] = True  # 40 cells
    b[0:4, 2:10] = True  # 32 cells, all inside a
    b[4:6, 2:10] = True  # +16 outside a
    assert mp.iou(a, b) == pytest.approx(32 / (40 + 16))
    assert mp.iou(a, a) == 1.0 and mp.iou(a, ~a) == 0.0


def test_truth_mask_best_shift_and_object_scores():
    obj = box(
        "b", 0.05, 0.09, -0.0225, 0.0075, 0.03
    )  # on cell edges: 10 cells along x, 6 rows across
    m0 = rect_map([])
    truth0 = mp.truth_mask([obj], m0)
    assert truth0.sum() == 60
    shifted = mp.truth_mask([obj], m0, 0.032)  # 8 cells further along x
    assert shifted.sum() == 60 and np.array_equal(np.roll(truth0, 8, axis=1), shifted)
    v = np.where(shifted, 7.0, 0.0)
    x, y, _, _ = lattice()
    m = mp.grid_map(x, y, v.ravel(), dx=DX, dy=DY)
    fp = mp.extract_footprints(m, 1.0)
    shift, score = mp.best_shift(fp.mask, [obj], m, np.round(np.arange(0, 0.06, 0.004), 9))
    assert shift == pytest.approx(0.032) and score == 1.0
    assert mp.iou(fp.mask, truth0) == pytest.approx(
        12 / 108
    )  # without the shift 2 of 10 columns overlap: 12 of 60 + 60 − 12
    sc = mp.object_scores(fp, m, [obj], shift)
    row = sc.loc["b"]
    assert row["iou"] == 1.0 and row["components"] == 1 and row["mean_value"] == 7.0
    assert row["length_m"] == pytest.approx(0.04) and row["width_m"] == pytest.approx(0.03)
    assert row["true_length_m"] == pytest.approx(0.04) and row["height_m"] == 0.03
    assert row["dx_center_mm"] == pytest.approx(0.0, abs=1e-9) and row[
        "dy_center_mm"
    ] == pytest.approx(0.0, abs=1e-9)


def test_best_shift_splits_a_stretched_detection_in_the_middle():
    obj = box("b", 0.05, 0.09, -0.0225, 0.0075, 0.03)  # 10 columns (i = 13 … 22), rows 6 … 11
    m = rect_map(
        [(13 + 5, 22 + 1 + 5 + 4, 6, 12, 5.0)]
    )  # 14 columns, starting 5 cells further along x
    fp = mp.extract_footprints(m, 1.0)
    shifts = np.round(np.arange(0, 0.06, 0.004), 9)  # IoU 10/14 for shifts of 5 … 9 cells
    shift, score = mp.best_shift(fp.mask, [obj], m, shifts)
    assert score == pytest.approx(10 / 14) and shift == pytest.approx(7 * DX)
    e = mp.footprint_edge_errors(fp, m, obj, shift)
    np.testing.assert_allclose(e["front_error_mm"], -2e3 * DX, atol=0.2 + 1e-9)
    np.testing.assert_allclose(e["back_error_mm"], 2e3 * DX, atol=0.2 + 1e-9)


def test_footprint_edge_errors_of_a_stretched_detection():
    obj = box(
        "b", 0.05, 0.09, -0.0225, 0.0075, 0.03
    )  # its edges lie on cell edges (centres at k·DX, −0.05 + k·DY)
    # detected: starts 1 cell early and ends 3 cells late along x, same rows
    truth = mp.truth_mask([obj], rect_map([]))
    jj, ii = np.nonzero(truth)
    m = rect_map([(ii.min() - 1, ii.max() + 1 + 3, jj.min(), jj.max() + 1, 5.0)])
    fp = mp.extract_footprints(m, 1.0)
    e = mp.footprint_edge_errors(fp, m, obj, 0.0)
    assert len(e) == 6
    np.testing.assert_allclose(
        e["front_error_mm"], -1e3 * DX, atol=0.2 + 1e-9
    )  # true edge sampled every 0.2 mm
    np.testing.assert_allclose(e["back_error_mm"], 3e3 * DX, atol=0.2 + 1e-9)
    sc = mp.object_scores(fp, m, [obj], 0.0)
    assert sc.loc["b", "iou"] == pytest.approx(60 / 84)  # 10 → 14 columns, 6 rows
    assert sc.loc["b", "length_m"] == pytest.approx(0.04 + 4 * DX)


def test_components_away_from_objects_are_false_positives():
    obj = box("b", 0.05, 0.09, -0.02, 0.01, 0.03)
    m = rect_map([(40, 45, 15, 19, 3.0)])
    fp = mp.extract_footprints(m, 1.0)
    assert mp.assign_components(fp, [obj], ["b"], m, 0.0) == {1: None}
    sc = mp.object_scores(fp, m, [obj], 0.0)
    assert (
        sc.loc["b", "iou"] == 0.0
        and sc.loc["b", "components"] == 0
        and math.isnan(sc.loc["b", "length_m"])
    )
    assert mp.footprint_edge_errors(fp, m, obj, 0.0)["front_error_mm"].isna().all()


def test_scene_scores_in_m_with_a_false_component():
    """The stretched detection above (1 cell early, 3 late) plus a speck away from the box: the
    scene's IoU, the edge errors in m, and one false component."""
    obj = box("b", 0.05, 0.09, -0.0225, 0.0075, 0.03)
    jj, ii = np.nonzero(mp.truth_mask([obj], rect_map([])))
    m = rect_map([(ii.min() - 1, ii.max() + 4, jj.min(), jj.max() + 1, 5.0), (40, 45, 15, 19, 3.0)])
    fp = mp.extract_footprints(m, 1.0)
    s = mp.scene_scores(fp, m, [obj])
    assert s["iou"] == pytest.approx(60 / (84 + 20)) and s["components"] == 2
    assert s["false_components"] == 1
    assert s["front_mean_m"] == pytest.approx(-DX, abs=2e-4 + 1e-12)
    assert s["back_mean_m"] == pytest.approx(3 * DX, abs=2e-4 + 1e-12)
    assert s["edge_mae_m"] == pytest.approx(2 * DX, abs=2e-4 + 1e-12)
    assert s["objects"].loc["b", "iou"] == pytest.approx(60 / 84)


def test_height_error_correlation_by_hand():
    r, rho = mp.height_error_correlation([1, 2, 3], [2, 4, 7])
    assert r == pytest.approx(5 / math.sqrt(2 * 114 / 9))  # cov 5/2, var 1 and 114/18 (n − 1)
    assert rho == pytest.approx(1.0)
    r2, rho2 = mp.height_error_correlation([0.045, 0.035, 0.025, 0.02], [1.0, 3.0, 2.0, 4.0])
    assert r2 < 0 and rho2 == pytest.approx(-0.8)


def test_plot_map_returns_axes_with_outlines():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = rect_map([(5, 15, 2, 8, 5.0)])
    ax = mp.plot_map(m, objects=[box("b", 0.05, 0.09, -0.02, 0.01, 0.03)], shift_x=0.01)
    assert len(ax.lines) == 2 and ax.lines[0].get_xdata()[0] == pytest.approx(0.06)
    fig, ax2 = plt.subplots()
    assert mp.plot_map(m, ax2, colorbar=False) is ax2
    plt.close("all")


# --- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"x": [0.0, 1.0], "y": [0.0], "value": [1.0, 2.0]}, "equal length"),
        ({"x": [], "y": [], "value": []}, "non-empty"),
        ({"x": [0.0, np.nan], "y": [0.0, 0.0], "value": [1.0, 2.0]}, "x has 1 non-finite"),
        ({"x": [0.0, 1.0], "y": [0.0, 0.0], "value": [1.0, np.inf]}, "value has 1 non-finite"),
        ({"dx": 0.0}, "dx=0.0"),
        ({"dy": -1.0}, "dy=-1.0"),
        ({"statistic": "mode"}, "statistic='mode'"),
    ],
)
def test_grid_map_bad_input(kwargs, match):
    args = {"x": [0.0, 0.004], "y": [0.0, 0.0], "value": [1.0, 2.0], "dx": DX, "dy": DY, **kwargs}
    with pytest.raises(ValueError, match=match):
        mp.grid_map(args.pop("x"), args.pop("y"), args.pop("value"), **args)


def test_bad_inputs_raise():
    m = rect_map([(5, 15, 2, 8, 5.0)])
    with pytest.raises(ValueError, match="threshold=nan"):
        mp.extract_footprints(m, float("nan"))
    with pytest.raises(ValueError, match="min_cells=0"):
        mp.extract_footprints(m, 1.0, min_cells=0)
    with pytest.raises(ValueError, match="different shapes"):
        mp.iou(np.zeros((2, 2), bool), np.zeros((3, 2), bool))
    with pytest.raises(ValueError, match="both masks are empty"):
        mp.iou(np.zeros((2, 2), bool), np.zeros((2, 2), bool))
    with pytest.raises(ValueError, match="at least one candidate shift"):
        mp.best_shift(np.ones((20, 50), bool), [], m, [])
    with pytest.raises(ValueError, match="expected ≥ 3"):
        mp.height_error_correlation([1, 2], [3, 4])
    with pytest.raises(ValueError, match="2 heights but 3 levels"):
        mp.height_error_correlation([1, 2], [3, 4, 5])
    with pytest.raises(ValueError, match="constant"):
        mp.height_error_correlation([1, 1, 1], [3, 4, 5])
    with pytest.raises(ValueError, match="step=0"):
        mp.raster_passes(0.0, 0.4, (0.0, 0.1), 0)
    with pytest.raises(ValueError, match="length=0"):
        mp.raster_passes(0.0, 0.0, (0.0, 0.1), 0.005)
    with pytest.raises(ValueError, match="axis='z'"):
        mp.raster_passes(0.0, 0.4, (0.0, 0.1), 0.005, axis="z")
    with pytest.raises(ValueError, match="expected at least two"):
        mp.pass_positions(np.zeros(5))
    with pytest.raises(ValueError, match="1 objects but 2 names"):
        mp.assign_components(
            mp.extract_footprints(m, 1.0), [box("b", 0, 1, 0, 1, 1)], ["a", "b"], m, 0.0
        )
    with pytest.raises(ValueError, match="resolution=0"):
        mp.footprint_edge_errors(
            mp.extract_footprints(m, 1.0), m, box("b", 0, 1, 0, 1, 1), 0.0, resolution=0
        )
    assert isinstance(mp.raster_passes(0.0, 0.4, (0.0, 0.1), 0.005), pd.DataFrame)


def test_opposite_regions_are_not_footprints():
    # a contact-direction map: one object (+4) and, behind it, a release transient (−6)
    m = rect_map([(10, 20, 5, 12, 4.0), (20, 26, 5, 12, -6.0)])
    fp = mp.extract_footprints(m, 1.0)
    opp = mp.opposite_regions(m, 1.0)
    assert len(fp.components) == 1 and len(opp.components) == 1
    assert not (fp.mask & opp.mask).any()
    assert opp.components.max_value[0] == pytest.approx(6.0)  # its size, as a positive peak
    assert opp.components.x0_m[0] == pytest.approx(fp.components.x1_m[0])  # right behind it
    line = mp.footprint_summary(fp, "kΩ", 0.002, 0.9)
    assert line.startswith("1 object(s): x ") and "IoU 0.90" in line and "2 mm" in line
    assert mp.footprint_summary(mp.extract_footprints(m, 10.0), "kΩ") == "0 object(s) (base frame)"
