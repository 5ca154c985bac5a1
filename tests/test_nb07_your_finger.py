"""Notebook 07 on a finger the repository never simulated: its own small generator, no virtual lab.

The "finger" is a signal in degrees of bend with a constant reference; its tracking error is
ERR_ON = 6 deg (plus noise σ = 0.2) while the logged base x lies over one of the two boxes placed
here (the contact is under the base: reach 0), else noise only. The on-board block is the §6.5
rule written out below (|e| > T for four samples sets it, |e| < T for four samples resets it),
T = 2 deg, declared in setup.json per reference kind (runs_meta has no threshold column). The
base moves 1.5 mm per sample (0.015 m/s, h = 0.1 s), so a debounced edge is found 3 samples =
4.5 mm after the true edge. Run names, units and the scan step differ from every shipped dataset;
the logs carry no contact_truth and setup.json declares no `reproduces`; it declares the contact sign
(rising), which constant-command logs cannot give.

Also a firm-touch run (the signal stops following a 10 deg/s ramp at T_BLOCK = 1.2 s: the latched
block must fire at the first |e| > T, T/slope later) and a tap run (NTAP error pulses).

Either sign (issue 21): tests/test_any_finger.py, through the run command.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.paths import ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "07_contact_tasks.ipynb"
H, SPEED, T, ERR_ON = 0.1, 0.015, 2.0, 6.0
BOXES = {"box1": (0.050, 0.090), "box2": (0.170, 0.230)}  # x extents along the drag [m]
T_BLOCK, SLOPE = 1.2, 10.0  # firm touch: blocked from 1.2 s on a 10 deg/s ramp
NTAP = 5


def debounce(error: np.ndarray, threshold: float, n: int = 4) -> np.ndarray:
    state, count, out = False, 0, []
    for e in error:
        count = count + 1 if (abs(e) > threshold) != state else 0
        if count >= n:
            state, count = not state, 0
        out.append(state)
    return np.array(out)


def frame(run: str, t, ref, err, touch, x, y, mode="track") -> pd.DataFrame:
    return pd.DataFrame(
        {
            "run": run,
            "t_s": np.round(t, 3),
            "ref": ref,
            "y": ref - err,
            "error": err,
            "p_cmd_kpa": 20.0,
            "p_meas_kpa": 20.0,
            "mode": mode,
            "touch": touch.astype(int),
            "x_m": np.round(x, 6),
            "y_m": np.round(y, 6),
            "z_m": 0.12,
        }
    )


def write_dataset(raw, with_truth: bool) -> None:
    rng = np.random.default_rng(7)
    logs, meta = [], []
    for i, run in enumerate(("sweep_a", "sweep_b")):
        t = H * np.arange(300)
        x = -0.05 + SPEED * t
        over = np.any([(x >= a) & (x <= b) for a, b in BOXES.values()], axis=0)
        err = np.where(over, ERR_ON, 0.0) + rng.normal(0.0, 0.2, t.size)
        logs.append(
            frame(run, t, np.full(t.size, 40.0), err, debounce(err, T), x, np.zeros(t.size))
        )
        meta.append(
            {"run": run, "task": "drag", "scene": "bench", "reference_kind": "constant", "seed": i}
        )
    # firm touch: ramp reference, the signal stops at T_BLOCK; latched block, firm hold after it
    t = H * np.arange(40)
    ref = SLOPE * t
    y = np.minimum(ref, SLOPE * T_BLOCK) + rng.normal(0.0, 0.05, t.size)
    err = ref - y
    k = int(np.argmax(np.abs(err) > T))
    ref[k + 1 :] = ref[k]
    err = ref - y
    touch = np.arange(t.size) >= k
    logs.append(
        frame(
            "press",
            t,
            ref,
            err,
            touch,
            np.zeros(t.size),
            np.zeros(t.size),
            np.where(touch, "firm", "track"),
        )
    )
    meta.append(
        {
            "run": "press",
            "task": "firm_touch",
            "scene": "bench",
            "reference_kind": "ramp",
            "seed": 9,
        }
    )
    # taps: the base approaches along -y for 3 s, then moves along +x; NTAP error pulses of 0.6 s
    t = H * np.arange(160)
    pulses = np.zeros(t.size, bool)
    for j in range(NTAP):
        pulses |= (t >= 3.0 + 2.5 * j) & (t < 3.6 + 2.5 * j)
    err = np.where(pulses, 4.0, 0.0) + rng.normal(0.0, 0.2, t.size)
    logs.append(
        frame(
            "taps",
            t,
            30 + 5 * np.sin(t),
            err,
            debounce(err, T),
            np.where(t < 3, 0.0, 0.004 * (t - 3)),
            np.where(t < 3, 0.05 - 0.003 * t, 0.041),
        )
    )
    meta.append(
        {
            "run": "taps",
            "task": "tap",
            "scene": "bench",
            "reference_kind": "triangle",
            "period_s": 2.5,
            "seed": 10,
        }
    )
    raw.mkdir()
    pd.concat(logs).to_csv(raw / "runs.csv", index=False)
    pd.DataFrame(meta).to_csv(raw / "runs_meta.csv", index=False)
    setup = {
        "description": "a test finger",
        "units": {"y": "deg", "p": "kPa"},
        "h_s": H,
        "thresholds": {"constant": T, "ramp": T, "triangle": T},
        "contact_sign": "rising",  # the logged command is constant: the logs cannot tell the sign
    }
    if with_truth:
        setup["scenes"] = {
            "bench": {
                "frame": "world",
                "objects": [
                    {"name": n, "x_m": [a, b], "y_m": [-0.05, 0.05], "height_m": 0.03}
                    for n, (a, b) in BOXES.items()
                ],
            }
        }
    (raw / "setup.json").write_text(json.dumps(setup))


@pytest.mark.parametrize("with_truth", [False, True])
def test_nb07_on_a_new_finger(tmp_path, with_truth):
    write_dataset(tmp_path / "raw", with_truth)
    # ch7_raw_dir: "auto" (skipped for a user's raw_dir), or a folder that is no Ch. 7 reproduction (skipped, said so)
    extra = {} if with_truth else {"ch7_raw_dir": str(tmp_path / "raw")}
    res = execute(
        NB,
        tmp_path,
        raw_dir=str(tmp_path / "raw"),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        **extra,
    )
    assert res["mode"] == "your finger" and "ch7_touch" not in res
    assert (
        res["scored"]["contact_truth"] is False
        and res["scored"]["scene_truth"]["drag"] is with_truth
    )
    lag = 3 * SPEED * H  # the debounce accepts a change on the 4th sample: 4.5 mm of base travel
    for run in ("sweep_a", "sweep_b"):
        d = res["drag"][run]
        assert d["threshold"] == T  # from setup.json (no threshold column)
        assert len(d["blocks"]) == 2
        for blk, (a, b) in zip(d["blocks"], BOXES.values()):
            # the true edge + 3 samples, within one sample (1.5 mm)
            assert blk["front_m"] == pytest.approx(a + lag, abs=SPEED * H + 1e-9)
            assert blk["back_m"] == pytest.approx(b + lag, abs=SPEED * H + 1e-9)
            n_set = (b - a) / (SPEED * H)  # samples while set; its last 3 are already off the box
            assert blk["mean_error"] == pytest.approx(ERR_ON * (n_set - 3) / n_set, abs=0.3)
        assert ("edges" in d) is with_truth and "lag_behind_contact_mm" not in d
        if (
            with_truth
        ):  # reach calibrated on box1 (4.5 mm), box2's edges predicted within one sample
            assert d["reach_m"]["front"] == pytest.approx(lag, abs=SPEED * H + 1e-9)
            assert all(abs(e["error_mm"]) <= 1e3 * SPEED * H * 2 + 1e-6 for e in d["edges"])
    assert res["drag_summary"]["debounce_replay_matches_log"] is True
    ft = res["firm_touch"]
    assert (
        ft["impeded_s"] is None and ft["contact_held_fraction_after_s"] is None
    )  # no truth: not scored
    assert ft["detection_times_s"][0] == pytest.approx(T_BLOCK + T / SLOPE, abs=H + 1e-9)
    tap = res["tap"]["taps"]
    assert len(tap["detection_times_s"]) == NTAP and tap["lateral_detections"] == NTAP - 1
    assert ("far_edge_error_mm" in tap) is with_truth
    figs = {p.name for p in (tmp_path / "figures").glob("07_*.png")}
    assert figs == {
        "07_fig6_11_firm_touch.png",
        "07_fig6_12_drag_edges.png",
        "07_drag_antiwindup_command.png",
        "07_fig6_14_tapping.png",
    }


def test_nb07_parameter_typo_names_the_parameter(tmp_path):
    write_dataset(tmp_path / "raw", False)
    with pytest.raises(
        pm.PapermillExecutionError, match="reach_objekt.*did you mean 'reach_object'"
    ):
        execute(NB, tmp_path, raw_dir=str(tmp_path / "raw"), reach_objekt="box2")
    assert not (tmp_path / "processed").exists()
