"""The plumbing of notebook 08 (issue 23 item 2; issue 25 item 5): touch.mapping_workflow,
touch.map_scoring and touch.published_maps, on small inputs whose answers are worked out here by
hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from kinesthetic.io.scenes import BoxPart, SceneObject
from kinesthetic.ledger import report
from kinesthetic.touch import map_scoring, mapping
from kinesthetic.touch import mapping_workflow as mw
from kinesthetic.touch import published_maps as pm


def _box(name: str, x0: float, x1: float) -> SceneObject:
    return SceneObject(name, (BoxPart(((x0 + x1) / 2, 0.0), (x1 - x0, 0.1, 0.03)),))


def test_pattern_of_three_passes_measured_from_the_base_positions():
    # three passes at y = 0, 0.005, 0.01 m; along each the base moves 0.02 m/s, a sample every 0.2 s
    t = 0.2 * np.arange(11)
    d = pd.concat(
        pd.DataFrame({"run": f"p{k}", "t_s": t, "x_m": 0.004 * np.arange(11), "y_m": 0.005 * k})
        for k in range(3)
    )
    row = mw.pattern_row(d)
    assert row["passes"] == 3 and row["step_m"] == pytest.approx(0.005, abs=1e-9)
    assert (row["x_start_m"], row["x_end_m"]) == pytest.approx((0.0, 0.04))
    assert row["cruise_speed_m_s"] == pytest.approx(0.02, rel=1e-9)  # 0.004 m per 0.2 s
    assert np.isnan(row["base_z_m"])  # no z_m logged


def test_the_threshold_study_scales_the_map_threshold():
    assert map_scoring.threshold_grid(2.0) == [0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 20.0]


def test_gridding_that_differs_is_refused_on_a_reproduction_and_said_otherwise():
    m = mapping.grid_map([0.0, 0.01], [0.0, 0.0], [1.0, 2.0], dx=0.01, dy=0.005)
    assert mw.gridding_line(m.values.copy(), m, strict=True).endswith("True")
    other = m.values + 1.0
    with pytest.raises(ValueError, match="gridding by hand differs"):
        mw.gridding_line(other, m, strict=True)
    assert "binned differently" in mw.gridding_line(other, m, strict=False)


def test_touching_boxes_are_one_block_and_boxes_apart_stay_apart():
    touching = [_box("a", 0.0, 0.03), _box("b", 0.03, 0.06)]
    (block,) = map_scoring.blocks_of(touching)
    assert block.name == "block" and len(block.parts) == 2
    assert [
        o.name for o in map_scoring.blocks_of([_box("a", 0.0, 0.03), _box("b", 0.09, 0.12)])
    ] == [
        "a",
        "b",
    ]


def test_a_gap_between_merged_boxes_says_it_is_not_resolved():
    assert pm.gap_note(2, 3) == (
        "not resolved: 2 blocks for 3 boxes (the value spans merged boxes)"
    )
    assert pm.gap_note(3, 3).startswith("resolved")


def test_scans_not_built_from_the_printed_step_are_refused():
    P = pm.printed()  # the printed raster step is 0.005 m
    pattern = pd.DataFrame({"step_m": [0.006]}, index=["boxes_table"])
    raster = pd.DataFrame({"threshold": [P["threshold_constant"]]})
    with pytest.raises(ValueError, match=r"pass steps \[0.006\] m, printed 0.005"):
        pm.check_inputs_ch6(P, pattern, raster, None, {})


def test_failed_predictions_are_rows_that_differ_not_errors():
    """A finger that does not trail (s = 0), a map no better than unregistered (IoU 0.3 both),
    far below the contact-truth map (0.7), an object without a footprint and 40 mm edges: each
    prediction row DIFFERS with its note; nothing raises."""
    reg = pd.DataFrame(
        {"shift_m": [0.0], "iou": [0.3], "iou_base_frame": [0.3], "iou_contact_truth_map": [0.7]},
        index=["s"],
    )
    scores = pd.DataFrame(
        {"components": [1, 0]},
        index=pd.MultiIndex.from_tuples([("s", "a"), ("s", "b")], names=["scene", "object"]),
    )
    table, _ = pm.closing_ch6(
        scored=["s"], scores=scores, corr={}, wheel=None, world={}, reg=reg, edge_mae={"s": 40.0}
    )
    assert len(table) == 4 and (table["status"] == report.STATUS_DIFFERS).all()
    assert (table["evidence"] == "physics").all() and (table["note"].str.len() > 0).all()
    assert "a 1, b 0" in table.loc[table.key == "ch6.map_detects_objects", "note"].iloc[0]


def test_a_world_map_without_a_free_sample_predicts_no_front_edge_instead_of_failing():
    """A loop saturated all along (|e| ≥ T at every sample, as a sensitivity sample's finger with
    too little sensor gain for the reference): no free arc, so no predicted front edge and no
    reach — NaN, which makes the prediction rows DIFFERS rather than stop the notebook."""
    from kinesthetic.io.setup import Kinematics

    kin = Kinematics(0.1, 0.0, 1.0, (0.0, 0.0, 0.0), 0.0, 0.0, "down")
    x = np.linspace(0.0, 0.1, 21)
    d = pd.DataFrame(
        {"x_m": x, "xw_m": x + 0.05, "yw_m": 0.0, "y": 2.0, "contact_error": 5.0}
    )  # every sample 5 > T = 2
    kw = dict(threshold=2.0, dx=0.01, dy=0.01, min_cells=1)
    w = map_scoring.world_map(d, kin, **kw)
    assert np.isnan(w["reach_m"])
    scored = map_scoring.world_scores(w, d, kin, [_box("a", 0.06, 0.09)], 0.05, 2.0, ch7=False)
    assert np.isnan(scored["objects"]["front_predicted_m"]).all()
    # one free sample is enough for both (the base 0.03 m up: the arc, 0.01 m of drop, meets the
    # 0.03 m box)
    d.loc[0, "contact_error"] = 0.0
    w = map_scoring.world_map(d, kin, **kw)
    assert w["reach_m"] == pytest.approx(-0.05)
    scored = map_scoring.world_scores(w, d, kin, [_box("a", 0.06, 0.09)], 0.03, 2.0, ch7=False)
    assert np.isfinite(scored["objects"]["front_predicted_m"]).all()
