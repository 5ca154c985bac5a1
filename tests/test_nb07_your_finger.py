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

Either sign (issue 21): tests/generated_finger.py's falling finger (on-board flag logged) and its
rising mirror image (an all-false flag), one box, a PI whose release overshoots: one block each,
the same edges, the release transient as its own event, the flag compared.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from generated_finger import CELL_STEP, GeneratedFinger
from generated_finger import write_dataset as write_generated
from kinesthetic import contact_tasks as ctk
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


# --- either sign (issue 21): a falling sensor and its rising mirror image -----------------------
BOX = (0.080, 0.140)  # generated_finger's box, x extent along the drag [m]; contact under the base


def generated(folder, sign: int, touch: bool):
    """tests/generated_finger.py's finger of ``sign`` (drag and raster runs, box truth); without
    on-board detections the log has no touch column."""
    write_generated(
        folder,
        GeneratedFinger(sign=sign, nk=3),
        identification=False,
        drag=True,
        raster=True,
        touch=touch,
        truth=True,
    )
    return folder


@pytest.fixture(scope="module")
def mirror(tmp_path_factory):
    """Notebook 07 on the falling finger with its on-board flag and the rising one without."""
    out = {}
    for sign, touch in ((-1, True), (1, False)):
        tmp = tmp_path_factory.mktemp(f"nb07_sign{sign:+d}")
        raw = generated(tmp / "raw", sign, touch)
        out[sign] = execute(
            NB,
            tmp,
            raw_dir=str(raw),
            processed_dir=str(tmp / "processed"),
            figures_dir=str(tmp / "figures"),
        )
    return out


@pytest.mark.parametrize("sign", [-1, 1])
def test_nb07_mirror_drag_one_block_per_box_and_the_release_apart(mirror, sign):
    res = mirror[sign]
    assert res["contact_sign"] == {"sign": sign, "source": ctk.SIGN_SOURCE}
    d = res["drag"]["drag_1"]
    assert "threshold_mm" not in d and d["threshold"] == pytest.approx(
        GeneratedFinger(sign=sign).threshold, rel=1e-5
    )
    assert res["signal_unit"] == "kΩ" and res["detection"]["threshold_source"]["drag_1"] == (
        "setup.json thresholds"
    )
    # one block for one box; each edge is the accepted change of the 4-sample debounce, 3 samples
    # (3 mm) after the true edge (the back's first sample off the box is 1 mm past it): within
    # one position step (1 mm) of edge + 3 mm
    (blk,) = d["blocks"]
    assert blk["front_m"] == pytest.approx(BOX[0] + 3 * CELL_STEP, abs=CELL_STEP + 1e-9)
    assert blk["back_m"] == pytest.approx(BOX[1] + 3 * CELL_STEP, abs=CELL_STEP + 1e-9)
    assert (
        np.sign(blk["mean_error"]) == sign
    )  # the logged error is negative in contact when falling
    # the PI's release overshoot: its own event, with its size, behind the box
    (opp,) = d["opposite_events"]
    assert opp["kind"] == "release transient" and opp["start_m"] >= BOX[1]
    assert opp["peak"] > 2 * d["threshold"]
    (line,) = [s for s in res["summary"] if s["label"] == "drag drag_1: edges found"]
    assert line["figure"] == "07_fig6_12_drag_edges.png" and "1 object(s)" in line["value"]


def test_nb07_mirror_same_edges_and_the_touch_flag_compared(mirror):
    a, b = (mirror[s]["drag"]["drag_1"]["blocks"][0] for s in (-1, 1))
    assert a["front_m"] == pytest.approx(b["front_m"], abs=CELL_STEP + 1e-9)
    assert a["back_m"] == pytest.approx(b["back_m"], abs=CELL_STEP + 1e-9)
    flagged = mirror[-1]["detection"]  # the on-board flag logged: the offline block agrees
    assert flagged["agreement_with_touch"]["drag_1"]["agree"] is True
    assert flagged["agreement_with_touch"]["drag_1"]["sample_fraction"] == pytest.approx(1.0)
    assert flagged["runs_disagreeing_with_touch"] == []
    unflagged = mirror[1]  # no touch column: the same edges, no agreement to report
    assert unflagged["detection"]["agreement_with_touch"] is None
    assert unflagged["drag"]["drag_1"]["agreement_with_touch"] is None
