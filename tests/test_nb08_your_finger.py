"""Notebook 08 on scans of a finger the repository never simulated: its own small generator, no virtual lab.

24 passes along +x at y = −0.045 + 0.006·k m (a 6 mm step, no pass on a box edge), the base at rest for
1 s, then 0.01 m/s with a sample every 0.2 s (2 mm). The "finger" error is 3 deg (noise σ = 0.1 deg)
while the base (x, y) lies over one of the two boxes placed here — the contact is under the base, so
the map is in the world frame — and noise elsewhere. setup.json declares units and T = 1 deg for a
constant reference (runs_meta has no threshold column), no `reproduces`, and once the two boxes as
scene truth. The logs carry no contact_truth.

Either sign (issue 21): tests/test_any_finger.py, through the run command.

Expected by hand: two components; each extends along x over the box to within 2 cells (10 mm, cells of 5 mm) and across
over the passes that cross it, i.e. the box's y-extent to within one pass step (6 mm).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.paths import ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "08_workspace_mapping.ipynb"
STEP, CELL = 0.006, 0.005  # pass step; map cell along the passes (no sample on a cell edge)
BOXES = {
    "crate": (0.060, 0.120, -0.030, 0.030),
    "tin": (0.200, 0.240, 0.048, 0.078),
}  # x0, x1, y0, y1 [m]


def write_dataset(raw, with_truth: bool) -> None:
    rng = np.random.default_rng(11)
    logs, meta = [], []
    for k in range(24):
        yp = -0.045 + STEP * k
        t = 0.2 * np.arange(5 + 160)
        x = np.where(t < 1.0, -0.02, -0.02 + 0.01 * (t - 1.0))
        over = np.any(
            [(x >= a) & (x <= b) & (y0 <= yp <= y1) for a, b, y0, y1 in BOXES.values()], axis=0
        )
        err = np.where(over, 3.0, 0.0) + rng.normal(0.0, 0.1, t.size)
        ref = np.full(t.size, 55.0)
        run = f"line_{k:02d}"
        logs.append(
            pd.DataFrame(
                {
                    "run": run,
                    "t_s": np.round(t, 3),
                    "ref": ref,
                    "y": ref - err,
                    "error": err,
                    "p_cmd": 0.4,
                    "p_meas": 0.4,
                    "mode": "track",
                    "touch": (err > 1.0).astype(int),
                    "x_m": np.round(x, 6),
                    "y_m": round(yp, 6),
                    "z_m": 0.1,
                }
            )
        )
        meta.append(
            {
                "run": run,
                "task": "raster",
                "scene": "bench",
                "reference_kind": "constant",
                "seed": k,
            }
        )
    raw.mkdir()
    pd.concat(logs).to_csv(raw / "runs.csv", index=False, float_format="%.6g")
    pd.DataFrame(meta).to_csv(raw / "runs_meta.csv", index=False)
    setup = {
        "description": "a test finger's scans",
        "units": {"y": "deg", "p": "-"},
        "thresholds": {"constant": 1.0},
        "contact_sign": 1,  # the logged command is constant: the logs cannot tell the sign
    }
    if with_truth:
        setup["scenes"] = {
            "bench": {
                "frame": "world",
                "objects": [
                    {"name": n, "x_m": [a, b], "y_m": [y0, y1], "height_m": 0.02}
                    for n, (a, b, y0, y1) in BOXES.items()
                ],
            }
        }
    (raw / "setup.json").write_text(json.dumps(setup))


@pytest.mark.parametrize("with_truth", [False, True])
def test_nb08_maps_and_footprints_of_a_new_finger(tmp_path, with_truth):
    write_dataset(tmp_path / "raw", with_truth)
    # ch7_raw_dir: "auto" (skipped for a user's raw_dir), or a folder that is no Ch. 7 reproduction (skipped, said so)
    extra = {} if with_truth else {"ch7_raw_dir": str(tmp_path / "raw")}
    res = execute(
        NB,
        tmp_path,
        raw_dir=str(tmp_path / "raw"),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        settle_s=0.5,
        cell_x_m=CELL,
        **extra,
    )
    assert res["mode"] == "your finger" and res["ch7"] is None
    assert (
        res["world"] is None and "declares no 'kinematics'" in res["world_reason"]
    )  # base frame only
    assert res["map_threshold"] == 1.0  # the setup.json threshold of the constant reference
    assert res["pass_step_m"]["bench"] == pytest.approx(STEP, abs=1e-6)
    comps = sorted(res["footprints"]["bench"], key=lambda c: c["x0_m"])
    assert len(comps) == 2 and res["components"]["bench"] == 2
    for c, (x0, x1, y0, y1) in zip(comps, BOXES.values()):
        assert c["x0_m"] == pytest.approx(x0, abs=2 * CELL) and c["x1_m"] == pytest.approx(
            x1, abs=2 * CELL
        )
        assert c["y0_m"] == pytest.approx(y0, abs=STEP) and c["y1_m"] == pytest.approx(y1, abs=STEP)
        assert c["mean_value"] == pytest.approx(3.0, abs=0.5)
    names = {p.name for p in (tmp_path / "figures").glob("08_*.png")}
    assert {"08_fig6_13_maps.png", "08_footprints_edges.png", "08_iou_vs_threshold.png"} <= names
    if with_truth:
        assert res["scored_scenes"] == ["bench"]
        assert res["shift_m"]["bench"] == pytest.approx(0.0, abs=CELL)  # contact under the base
        assert res["iou"]["bench"] > 0.75
        assert res["edge_error_mm"]["bench"] < 1e3 * 2 * CELL
        assert "08_edge_errors.png" in names
    else:
        assert res["scored_scenes"] == [] and res["iou"] == {} and "08_edge_errors.png" not in names


@pytest.mark.parametrize(
    "param, value, message",
    [
        ("map_treshold", 2.0, "map_treshold.*did you mean 'map_threshold'"),
        ("min_cells", 2.5, "min_cells.*must be int"),
    ],
)
def test_nb08_bad_parameter_is_named(tmp_path, param, value, message):
    write_dataset(tmp_path / "raw", False)
    with pytest.raises(pm.PapermillExecutionError, match=message):
        execute(NB, tmp_path, raw_dir=str(tmp_path / "raw"), **{param: value})


# --- a finger with declared kinematics: the world map --------------------------------------------
# A constant-curvature finger (length 0.08 m, κ = 0.25 1/m per unit of y, y_flat = 0) trailing its base
# (heading 180°, horizontal, curling down), base 0.09 m above the table, reference y = 52.36 (κ = 13.09 1/m,
# a 60° bend: the free tip 0.066 m behind the base and 0.038 m below it). One box 0.06 m high under
# x 0.10 … 0.20 m, y −0.03 … 0.03 m. The finger touches with its tip resting on the box top: there the
# reading is the curvature whose arc drops 0.03 m (solved here by bisection on the circle, independently
# of the library), the error ref − y; the contact holds while that flattened tip lies over the box.
KL, KC, REF_Y, BASE_Z, TOP = 0.08, 0.25, 52.36, 0.09, 0.06
BOX = (0.10, 0.20, -0.03, 0.03)


def _flattened_curvature(drop: float) -> float:
    lo, hi = 1e-6, 30.0  # (1 − cos κL)/κ rises with κ over this range (κL < π)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (1 - np.cos(mid * KL)) / mid < drop else (lo, mid)
    return 0.5 * (lo + hi)


def write_kinematic_dataset(raw) -> None:
    rng = np.random.default_rng(24)
    kc = _flattened_curvature(BASE_Z - TOP)
    reach_c = np.sin(kc * KL) / kc  # horizontal base-to-tip distance of the flattened finger
    logs, meta = [], []
    for k in range(24):
        yp = -0.045 + STEP * k
        t = 0.2 * np.arange(5 + 200)
        x = np.where(t < 1.0, -0.05, -0.05 + 0.01 * (t - 1.0))
        on = (x - reach_c >= BOX[0]) & (x - reach_c <= BOX[1]) & (BOX[2] <= yp <= BOX[3])
        y = np.where(on, kc / KC, REF_Y) + rng.normal(0.0, 0.05, t.size)
        logs.append(
            pd.DataFrame(
                {
                    "run": f"line_{k:02d}",
                    "t_s": np.round(t, 3),
                    "ref": REF_Y,
                    "y": y,
                    "error": REF_Y - y,
                    "p_cmd": 0.4,
                    "p_meas": 0.4,
                    "mode": "track",
                    "x_m": np.round(x, 6),
                    "y_m": round(yp, 6),
                    "z_m": BASE_Z,
                }
            )
        )
        meta.append({"run": f"line_{k:02d}", "task": "raster", "scene": "bench", "seed": k})
    raw.mkdir()
    pd.concat(logs).to_csv(raw / "runs.csv", index=False, float_format="%.8g")
    pd.DataFrame(meta).assign(reference_kind="constant").to_csv(raw / "runs_meta.csv", index=False)
    setup = {
        "units": {"y": "deg", "p": "-"},
        "thresholds": {"constant": 1.0},
        "contact_sign": 1,
        "kinematics": {
            "length_m": KL,
            "y_flat": 0.0,
            "curvature_per_unit": KC,
            "mount": {"heading_deg": 180.0, "curl": "down"},
        },
        "scenes": {
            "bench": {
                "frame": "world",
                "objects": [
                    {"name": "box", "x_m": list(BOX[:2]), "y_m": list(BOX[2:]), "height_m": TOP}
                ],
            }
        },
    }
    (raw / "setup.json").write_text(json.dumps(setup))


def test_nb08_world_map_of_a_finger_with_kinematics_lands_on_the_box(tmp_path):
    """Stated error: the world map's edges within one 4 mm cell of the box's (mean |error|), its IoU
    ≥ 0.8 (a pass step of 6 mm across a 60 mm box and a cell at each end); the base-frame map without
    registration is off by the finger's reach (≈ 0.07 m) and its IoU far lower."""
    write_kinematic_dataset(tmp_path / "raw")
    res = execute(
        NB,
        tmp_path,
        raw_dir=str(tmp_path / "raw"),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        settle_s=0.5,
        cell_x_m=0.004,
    )
    w = res["world"]
    assert res["world_reason"] is None and w["kinematics"]["length_m"] == KL
    assert w["iou"]["bench"] >= 0.8 and w["edge_error_m"]["bench"] < 0.004
    assert abs(w["front_mean_m"]["bench"]) < 0.004 and abs(w["back_mean_m"]["bench"]) < 0.004
    assert w["components"]["bench"] == 1 and w["false_components"]["bench"] == 0
    assert res["iou_base_frame"]["bench"] < 0.5 < w["iou"]["bench"]
    assert res["shift_m"]["bench"] == pytest.approx(
        0.07, abs=0.01
    )  # the searched shift ≈ the reach
    assert (tmp_path / "figures" / "08_world_maps.png").is_file()
