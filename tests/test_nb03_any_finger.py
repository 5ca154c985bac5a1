"""Notebook 03 on a finger unlike the dissertation's (issue 21): 06/07-style task names
(free_motion, light_touch, firm_touch), a sensor read in V whose reading *falls* as the finger
curls, no on-board detector (no touch column), no declared contact sign. Its own small
generator (a first-order finger under a PI whose gain has the finger's sign); the truth is
computed here from the logs and from the finger's rising mirror image."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from kinesthetic.paths import ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "03_touch_detection_curvature_only.ipynb"
H, TAU, K, NOISE = 0.05, 0.3, 0.04, 0.002  # s, s, V/kPa, V
KP, KI_H, U_MAX = (
    20.0,
    15.0,
    50.0,
)  # PI in kPa/V: u(k) = u(k−1) + sign·((KP + KI_H)e(k) − KP e(k−1))
REST, LOW, HIGH, PERIOD = 2.5, 0.2, 1.4, 4.0  # V at rest; the reference's curl span (V); s
WALL = 0.9  # curl (V) beyond which the object keeps half of each free step
T = 0.28  # threshold (V): above the free error (≈ 0.2 V), below the blocked one (≈ 0.35 V)
RUNS = {  # run → (task, seed, samples, object in the way)
    **{f"free_{i}": ("free_motion", i, 200, False) for i in range(3)},
    "press_light": ("light_touch", 7, 240, True),
    "press_firm": ("firm_touch", 9, 240, True),
}


def _curl_ref(t: float) -> float:
    return LOW + (HIGH - LOW) * 0.5 * (1 - math.cos(2 * math.pi * ((t / PERIOD) % 1.0)))


def _simulate(sign: int, seed: int, n: int, wall: bool) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    a = math.exp(-H / TAU)
    c = u1 = e1 = p_meas = 0.0
    rows = []
    for k in range(n):
        ref = REST + sign * _curl_ref(k * H)
        y = REST + sign * c + NOISE * rng.standard_normal()
        e = ref - y
        u = min(max(u1 + sign * ((KP + KI_H) * e - KP * e1), 0.0), U_MAX)
        rows.append(
            {
                "t_s": round(k * H, 6),
                "ref": ref,
                "y": y,
                "error": e,
                "p_cmd_kpa": u,
                "p_meas_kpa": p_meas,
                "mode": "track",
            }  # no touch column: the logger has no on-board detector
        )
        free = a * c + (1 - a) * K * p_meas
        c = free if not wall or free <= WALL else WALL + 0.5 * (free - WALL)
        p_meas += 0.5 * (u - p_meas)
        u1, e1 = u, e
    return pd.DataFrame(rows)


def _write(raw, sign: int) -> dict:
    raw.mkdir()
    logs = {r: _simulate(sign, s, n, w) for r, (_, s, n, w) in RUNS.items()}
    runs = pd.concat([log.assign(run=r) for r, log in logs.items()])
    runs[["run", *logs["free_0"].columns]].to_csv(
        raw / "runs.csv", index=False, float_format="%.10g"
    )
    pd.DataFrame(
        [
            {"run": r, "task": task, "reference_kind": "sinusoid", "seed": s, "period_s": PERIOD}
            for r, (task, s, _, _) in RUNS.items()
        ]
    ).to_csv(raw / "runs_meta.csv", index=False)
    setup = {
        "description": "a falling-sensor finger read in V",
        "units": {"y": "V", "p": "kPa"},
        "h_s": H,
        "actuator": {"p_min": 0.0, "p_max": U_MAX},
        "controllers": {
            "pi": {
                "num": [sign * (KP + KI_H), -sign * KP],
                "den": [1.0, -1.0],
                "h_s": H,
                "limits": [0.0, U_MAX],
                "antiwindup": "clamp",
            }
        },
        "thresholds": {"sinusoid": T},
    }
    (raw / "setup.json").write_text(json.dumps(setup))
    return {r: pd.read_csv(raw / "runs.csv").query("run == @r") for r in RUNS}


def test_nb03_on_a_falling_finger_with_06_07_task_names(tmp_path):
    logs = _write(tmp_path / "falling", -1)
    res = execute(
        NB,
        tmp_path,
        raw_dir=str(tmp_path / "falling"),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        settle_band=0.02,
    )
    assert res["mode"] == "your finger" and res["units"] == {"y": "V", "p": "kPa"}
    assert res["contact_sign"]["sign"] == -1 and "slope" in res["contact_sign"]["source"]
    assert res["runs_by_task"] == {
        "tracking": 0,
        "saturation": 0,
        "free_motion": 3,
        "light_touch": 1,
        "firm_touch": 1,
    }
    free_abs = pd.concat([logs[f"free_{i}"].error for i in range(3)]).abs()
    assert res["max_free_error"] == pytest.approx(free_abs.max(), rel=1e-9)
    assert res["selected_threshold"] == pytest.approx(1.1 * free_abs.max(), rel=1e-9)
    assert res["threshold"] == T and res["false_detections_free"] == 0
    assert res["false_detections_free_reapplied"] == 0
    assert res["max_replay_error"] < 1e-6  # the declared (negative-gain) PI replays the logs
    for key, run in (("light", "press_light"), ("firm", "press_firm")):
        log = logs[run]
        k_fall = int(np.argmax((-log.error).to_numpy() > T))  # the contact direction: −e > T
        mirror = _simulate(+1, RUNS[run][1], RUNS[run][2], True)
        k_rise = int(np.argmax(mirror.error.to_numpy() > T))
        assert 0 < k_fall and abs(k_fall - k_rise) <= 1  # the same contact as the mirror image
        assert res["touch"][key]["detected_s"] == pytest.approx(k_fall * H, abs=1e-9)
        assert res["touch"][key]["opposite events"] == len(res["opposite_events"]["touch"][key])
    # a falling sensor's free and blocked errors are negative: |e| would count nothing else here
    assert all(not v for v in res["opposite_events"]["free"].values())
    figures = {p.name for p in (tmp_path / "figures").glob("03_*.png")}
    labels = {s["label"]: s for s in res["summary"]}
    assert "threshold, sinusoid reference" in labels and "firm touch" in labels
    assert {s["figure"] for s in res["summary"] if s["figure"]} <= figures
