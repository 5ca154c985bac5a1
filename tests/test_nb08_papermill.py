"""notebooks/08_workspace_mapping.ipynb run by papermill on a tiny synthetic raster of one box.

The scene is ``tap_box`` (one 0.1 × 0.1 × 0.03 m box centred at the origin; its truth written into
the dataset's setup.json from kinesthetic.sim.scenes; no ``reproduces``, so the notebook summarises
instead of comparing with the dissertation). The synthetic arm makes passes along +x at
y = −0.0775 … 0.0775 m, 0.005 m apart (no pass on a box edge), a sample every 4 mm (0.2 s at
0.02 m/s) after 3 s at rest. The "finger" is blocked — error 5 mm — while the base is in
[x0 + 0.05, x1 + 0.07] and the pass crosses the box: a contact seen 50 mm behind the base at the
front edge and 70 mm at the back edge, as a trailing finger would.

Expected by hand: the detection is 0.12 m (31 cells of 4 mm, x_base = 0 … 0.12 m) long, the box
0.1 m (25 cells), so every shift that puts the box inside it gives IoU 25/31 and the middle one
is ≈ 0.06 m (± a cell, depending on which ends fall on cell centres); the front edge is then
≈ 12 mm early and the back edge ≈ 12 mm late (± one cell between them).
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.io.scenes import scene_to_dict
from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import report
from kinesthetic.paths import RAW_DIR, ROOT
from kinesthetic.sim.scenes import get_scene

NOTEBOOK = ROOT / "notebooks" / "08_workspace_mapping.ipynb"
X0, X1, HALF_Y = -0.05, 0.05, 0.05  # tap_box footprint


def write_dataset(raw, raster=True):
    rng = np.random.default_rng(8)
    rows, meta = [], []
    ys = -0.0775 + 0.005 * np.arange(32)
    for k, yp in enumerate(ys):
        t = 0.2 * np.arange(15 + 88)
        x = np.where(t < 3.0, -0.1, -0.1 + 0.02 * (t - 3.0))
        contact = (np.abs(yp) < HALF_Y) & (x >= X0 + 0.05 - 1e-9) & (x <= X1 + 0.07 + 1e-9)
        error = np.where(contact, 5.0, 0.0) + rng.normal(0.0, 0.05, t.size)
        ref = np.full(t.size, 24.0)
        run = f"raster_{k:02d}"
        rows.append(
            pd.DataFrame(
                {
                    "run": run,
                    "t_s": t,
                    "ref": ref,
                    "y": ref - error,
                    "error": error,
                    "p_cmd": 0.6,
                    "p_meas": 0.6,
                    "mode": "track",
                    "touch": contact.astype(int),
                    "contact_truth": contact.astype(int),
                    "contact_force_n": 0.05 * contact,
                    "x_m": x,
                    "y_m": yp,
                    "z_m": 0.075,
                }
            )
        )
        meta.append(
            {
                "run": run,
                "task": "raster" if raster else "drag",
                "scene": "tap_box",
                "reference_kind": "constant",
                "period_s": "",
                "threshold": 1.0,
                "seed": k,
            }
        )
    raw.mkdir()
    pd.concat(rows).to_csv(raw / "runs.csv", index=False, float_format="%.6g")
    pd.DataFrame(meta).to_csv(raw / "runs_meta.csv", index=False)
    (raw / "setup.json").write_text(
        json.dumps(
            {
                "units": {"y": "mm"},
                "contact_sign": 1,  # a constant logged command: the logs cannot give the sign
                "scenes": {"tap_box": scene_to_dict(get_scene("tap_box"))},
            }
        )
    )


def write_ch7_dataset(raw):
    """Two scenes of data/raw/ch7_maps (60 and 90 mm gaps), all 18 passes."""
    runs = pd.read_csv(RAW_DIR / "ch7_maps" / "runs.csv")
    meta = pd.read_csv(RAW_DIR / "ch7_maps" / "runs_meta.csv")
    meta = meta[meta["scene"].isin(["boxes_gap_60mm", "boxes_gap_90mm"])]
    runs = runs[runs["run"].isin(meta["run"])]
    raw.mkdir()
    runs.to_csv(raw / "runs.csv", index=False, float_format="%.10g")
    meta.to_csv(raw / "runs_meta.csv", index=False)
    shutil.copy(RAW_DIR / "ch7_maps" / "setup.json", raw / "setup.json")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nb08")
    write_dataset(tmp / "raw")
    write_ch7_dataset(tmp / "raw7")
    pm.execute_notebook(
        NOTEBOOK,
        tmp / "out.ipynb",
        kernel_name="python3",
        cwd=str(tmp),
        progress_bar=False,
        parameters={
            "raw_dir": str(tmp / "raw"),
            "processed_dir": str(tmp / "processed"),
            "figures_dir": str(tmp / "figures"),
            "ch7_raw_dir": str(tmp / "raw7"),
        },
    )
    return tmp, json.loads((tmp / "processed" / "08_workspace_mapping.json").read_text())


def test_iou_shift_and_edge_errors_of_the_one_box(run):
    _, res = run
    assert list(res["iou"]) == ["tap_box", "boxes_gap_60mm", "boxes_gap_90mm"]
    # 0.1 m spans 25 cells of 4 mm, or 26 cell centres when both ends fall on centres (inclusive bounds)
    assert min(abs(res["iou"]["tap_box"] - 25 / 31), abs(res["iou"]["tap_box"] - 26 / 31)) < 1e-9
    assert res["shift_m"]["tap_box"] == pytest.approx(0.06, abs=0.003)
    assert res["iou_base_frame"]["tap_box"] < 0.5
    assert res["edge_error_mm"]["tap_box"] == pytest.approx(12.0, abs=3.0)
    e = res["edge_errors_mm"]["tap_box"]["box"]
    assert e["front_mean"] == pytest.approx(-12.0, abs=3.0) and e["back_mean"] == pytest.approx(
        12.0, abs=3.0
    )
    assert e["passes"] == 20  # the passes with |y| < 0.05 m
    assert res["components"]["tap_box"] == 1 and res["pass_step_m"]["tap_box"] == pytest.approx(
        0.005
    )
    length, width = res["extracted_size_m"]["tap_box"]["box"].values()
    assert length == pytest.approx(0.124, abs=1e-6) and width == pytest.approx(0.1, abs=1e-6)
    assert res["error_level"]["tap_box"]["box"] == pytest.approx(5.0, abs=0.05)


def test_one_box_has_no_height_correlation_and_no_wheel(run):
    tmp, res = run
    assert res["height_error_correlation"] is None and res["valve_wheel"] is None
    assert (
        res["iou_vs_threshold"]["tap_box"]["10.0"] == 0.0
    )  # above the 5 mm plateau nothing is left
    names = {p.name for p in (tmp / "figures").glob("*.png")}
    assert {
        "08_fig6_13_maps.png",
        "08_footprints_edges.png",
        "08_edge_errors.png",
        "08_iou_vs_threshold.png",
    } <= names
    assert "08_fig6_13d_wheel_parts.png" not in names


def test_a_dataset_without_raster_runs_is_rejected(tmp_path):
    write_dataset(tmp_path / "raw", raster=False)
    with pytest.raises(pm.PapermillExecutionError, match="task == 'raster'"):
        pm.execute_notebook(
            NOTEBOOK,
            tmp_path / "out.ipynb",
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
            parameters={
                "raw_dir": str(tmp_path / "raw"),
                "processed_dir": str(tmp_path / "p"),
                "figures_dir": str(tmp_path / "f"),
            },
        )


def test_ch7_scans_of_the_gap_scenes(run):
    """Ch. 7 part on the two scenes with gaps (the MuJoCo soft finger). The boxes (y ∈ ±0.0475 m) are
    touched by every pass whose 16 mm wide finger (±0.008 m) overlaps them: the passes at y = −0.068 +
    0.008 k with |y| < 0.0555 m, k = 2 … 15, so the extracted width is 14 × 0.008 = 0.112 m. Trailing on
    the 30° mount and curled, the finger touches a box over about 70 mm of sweep (notebook 07's drags):
    a 60 mm gap is bridged (two blocks), a 90 mm gap is resolved (three). Taller box, larger error."""
    _, res = run
    ch7 = res["ch7"]
    assert ch7["scenes"] == ["boxes_gap_60mm", "boxes_gap_90mm"]
    for sc, resolved in (("boxes_gap_60mm", False), ("boxes_gap_90mm", True)):
        assert ch7["pass_step_m"][sc] == pytest.approx(0.008)
        assert (
            ch7["gaps"][sc]["separated"] is resolved and ch7["gaps"][sc]["merged"] is not resolved
        )
        assert ch7["components"][sc] == (3 if resolved else 2)
        widths = [w["width_m"] for w in ch7["extracted_size_m"][sc].values()]
        assert widths.count(None) == (
            0 if resolved else 1
        )  # a merged box has no footprint of its own
        assert all(w == pytest.approx(0.112, abs=1e-6) for w in widths if w is not None)
        assert ch7["height_error_correlation"]["per_scene"][sc]["spearman"] == pytest.approx(
            1.0, abs=1e-12
        )  # ranks in order
        assert 0.0 < ch7["shift_m"][sc] < 0.2
        levels = list(ch7["error_level_kohm"][sc].values())
        assert (
            levels == sorted(levels) and min(levels) > 4.0
        )  # box1 (40.9 mm) < box2 < box3 (55.4 mm), all above T


def test_committed_ledger_of_the_maps():
    """The committed run's closing tables (notebook 08 on the shipped scans). The boxes_table passes lie at
    y = −0.095 + 0.005 k; a pass touches a box when the 12 mm finger (±6 mm) overlaps its y-extent, so each
    0.075 m box (box_c at |y| < 0.0375, box_a/b at 0.0075 … 0.0825) is crossed by 17 passes: 0.085 m, two
    pass steps more than printed and beyond the one-step tolerance. The text's 'Figures 7.9G-H' (two maps)
    is a count that differs from the three maps made, not a printing error."""
    tables = {t["table"]: t["checks"] for t in ledger.tables_of(NOTEBOOK)}
    width = {r["key"]: r for r in tables["Ch. 6"]}["ch6.map_box_footprint_m[1]"]
    assert width["tolerance"] == "±0.005"
    assert width["reproduced"] == pytest.approx(0.085, abs=0.0025)
    assert width["status"] == report.STATUS_DIFFERS
    panels = [r for r in tables["Ch. 7"] if r["key"] == "ch7.map_panels"]
    assert [(r["reproduced"], r["status"]) for r in panels] == [(3, report.STATUS_DIFFERS)]
    assert not any(
        r["status"] == report.STATUS_PRINTING_ERROR for rows in tables.values() for r in rows
    )
