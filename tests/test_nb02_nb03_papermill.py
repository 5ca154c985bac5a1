"""Notebooks 02 and 03 run by papermill on small datasets in a temporary folder.

Notebook 03 runs on a subset of the shipped Ch. 5 runs (reproduction mode) and on a finger the
repository never simulated, written here by its own small generator (no virtual lab): a
first-order finger read in mV, driven in bar by a PI controller that its own setup.json
declares, other run names, no contact_truth and no ``reproduces``.
"""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pandas as pd
import papermill as pm
import pytest

from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import report
from kinesthetic.paths import RAW_DIR, ROOT

NB = ROOT / "notebooks"
NB03 = "03_touch_detection_curvature_only"


def _run(name, tmp_path, raw, **extra):
    out_nb = tmp_path / f"{name}.ipynb"
    params = {
        "raw_dir": str(raw),
        "processed_dir": str(tmp_path / "processed"),
        "figures_dir": str(tmp_path / "figures"),
        **extra,
    }
    pm.execute_notebook(
        str(NB / f"{name}.ipynb"),
        str(out_nb),
        parameters=params,
        kernel_name="python3",
        cwd=str(tmp_path),
        progress_bar=False,
    )
    return json.loads((tmp_path / "processed" / f"{name}.json").read_text())


def test_nb02_on_a_small_characterization(tmp_path):
    raw = tmp_path / "ch4_small"
    raw.mkdir()
    df = pd.read_csv(
        RAW_DIR / "ch4_harvard_ssa" / "characterization.csv", dtype=str, keep_default_na=False
    )
    small = df[df["pressure_kpa"].astype(float).isin([0.0, 80.0, 165.0])]
    small.to_csv(raw / "characterization.csv", index=False)
    (raw / "setup.json").write_bytes(
        (RAW_DIR / "ch4_harvard_ssa" / "setup.json").read_bytes()
    )  # a Ch. 4 reproduction
    res = _run("02_firm_touch_force_control", tmp_path, raw)
    assert res["threshold_kohm"] == 5.0
    assert 3.0 < res["max_free_error_kohm"] < 5.0  # below T (Fig. 4.8)
    assert res["contact_start_s"] == pytest.approx(2.0, abs=1e-3)
    assert res["switch_time_s"] == pytest.approx(3.95, abs=0.3)
    assert len(list((tmp_path / "figures").glob("02_*.png"))) == 4
    (table,) = ledger.tables_of(tmp_path / "02_firm_touch_force_control.ipynb")
    checks = {(r["key"], r["status"]): r for r in table["checks"]}
    claim = checks[
        ("ch4.threshold_above_free_errors", "reproduced")
    ]  # computed: largest free error < T
    assert f"{res['max_free_error_kohm']:.2f} kΩ" in claim["note"]
    # the slope bounds of (4.8) and (4.15) are 01's rows (#25: one notebook per printed number)
    assert {k for k, _ in checks} == {"ch4.threshold_above_free_errors", "ch4.switch_time_s"}
    assert checks[("ch4.switch_time_s", "calibrated to it")]["evidence"] == "calibrated"
    assert {"ch4.threshold_kohm", "ch4.Kc", "ch4.Kt"} <= {r["key"] for r in table["inputs"]}


def test_nb03_on_a_subset_of_the_runs(tmp_path):
    raw = tmp_path / "ch5_small"
    raw.mkdir()
    keep = [
        "tracking_down",
        "tracking_side",
        "tracking_up",
        "saturation",
        "saturation_no_antiwindup",
        "free_sinusoid_0",
        "free_sinusoid_1",
        "free_triangle_0",
        "touch_light",
        "touch_firm",
    ]
    for name in ("runs.csv", "runs_meta.csv"):
        df = pd.read_csv(RAW_DIR / "ch5_closed_loop" / name, dtype=str, keep_default_na=False)
        df[df["run"].isin(keep)].to_csv(raw / name, index=False)
    shutil.copy(RAW_DIR / "ch5_closed_loop" / "setup.json", raw / "setup.json")  # reproduces ch5
    res = _run(NB03, tmp_path, raw)
    assert res["mode"] == "reproduction of ch5"
    assert res["contact_sign"]["sign"] == 1  # the dissertation's sensor rises as it curls
    assert res["threshold"] == 33.0
    assert res["false_detections_free"] == 0
    assert res["impeded_s"] < res["detected_s"]
    assert 0.2 - 1e-9 <= res["detection_delay_s"] <= 0.4 + 1e-9  # one or two samples of h = 0.2 s
    assert res["firm_touch_settle_s"] < res["light_touch_settle_s"]
    assert (
        res["free_error_by_kc_unit_kohm"]["kpa"] > 33.0 > res["free_error_by_kc_unit_kohm"]["psi"]
    )
    assert len(list((tmp_path / "figures").glob("03_*.png"))) == 5
    # the virtual lab ran Kc = 0.07 PSI/kΩ, zc = 0.955: recovered from the 10-digit logs alone
    assert res["kc_from_logs_psi_per_kohm"] == pytest.approx(0.07, abs=1e-5)
    assert res["zc_from_logs"] == pytest.approx(0.955, abs=1e-5)
    # the two claims of the text, measured on the runs (neither holds on the simulated finger)
    settled, ramps = res["tracking_ramps_settled"]
    assert ramps == 3 * 7 and settled <= 3  # 20 s of 5 s triangles: 8 ramps a run, less the first
    down = pd.read_csv(raw / "runs.csv").query("run == 'tracking_down'")
    last_third = down[(down.t_s >= 5.0 + 2.5 * 2 / 3 - 1e-9) & (down.t_s < 7.5 - 1e-9)]
    assert last_third.error.abs().median() > 2.0 + 1.0  # a falling ramp ends far outside ±2 kΩ
    spread = res["free_time_above_half_max_pct"]
    assert spread["sinusoid"] + 10.0 < spread["triangle"]  # the sinusoid's error is the more peaked
    statuses = _ledger_statuses(tmp_path / f"{NB03}.ipynb")
    assert {k for k, s in statuses.items() if s == report.STATUS_DIFFERS} == {
        "ch5.error_settles_between_corners",
        "ch5.sinusoid_error_evenly_spread",
        "ch5.detection_delay_s",
        "ch5.light_settle_s",
        "ch5.firm_settle_s",
    }
    # (5.3)'s bounds are checked in 01 (#25: one notebook per printed number)
    assert {k for k, s in statuses.items() if s == report.STATUS_PRINTING_ERROR} == {"ch5.zero_z"}
    assert statuses["ch5.threshold_slightly_above_free"] == report.STATUS_OK
    for key in ("ch5.Kc", "ch5.zc", "ch5.impeded_s", "ch5.detected_s", "ch5.threshold_kohm"):
        assert statuses[key] == report.STATUS_OK, key


def _ledger_statuses(notebook) -> dict:
    """key → status of the Ch. 5 closing table that the executed notebook carries."""
    (table,) = [t for t in ledger.tables_of(notebook) if t["table"] == "Ch. 5"]
    assert table["inputs"] and all(r["key"].startswith("ch5.") for r in table["inputs"])
    return {r["key"]: r["status"] for r in table["checks"]}


# --- a finger of its own -----------------------------------------------------------------
H_S, TAU_S, GAIN_MV_PER_BAR, NOISE_MV = 0.05, 0.3, 400.0, 1.5
KP, KI_H = 0.002, 0.0015  # PI in bar/mV: u(k) = u(k−1) + (KP + KI_H)·e(k) − KP·e(k−1)
U_MAX_BAR = 2.0
LOW_MV, HIGH_MV, PERIOD_S = 40.0, 520.0, 4.0
THRESHOLD_MV = 60.0  # the on-board detector's threshold (declared in setup.json)
WALL_MV = (
    300.0  # the object impedes the bending here: beyond it each step keeps half of the free rise
)


def _reference(kind: str, t: float) -> float:
    phase = (t / PERIOD_S) % 1.0
    shape = (
        0.5 * (1 - math.cos(2 * math.pi * phase)) if kind == "sinusoid" else 1 - abs(2 * phase - 1)
    )
    return LOW_MV + (HIGH_MV - LOW_MV) * shape


def _simulate(
    kind: str, seed: int, n: int, *, detector: bool, wall: float | None = None
) -> pd.DataFrame:
    """The loop, sample by sample: measure, PI with clamping, latched |e| > T detector, firm hold."""
    rng = np.random.default_rng(seed)
    a = math.exp(-H_S / TAU_S)
    y_true = u1 = e1 = p_meas = 0.0
    held, touch, rows = None, False, []
    for k in range(n):
        t = k * H_S
        ref = held if held is not None else _reference(kind, t)
        y = y_true + NOISE_MV * rng.standard_normal()
        e = ref - y
        u = min(max(u1 + (KP + KI_H) * e - KP * e1, 0.0), U_MAX_BAR)
        touch = touch or (detector and abs(e) > THRESHOLD_MV)
        rows.append(
            {
                "t_s": t,
                "ref": ref,
                "y": y,
                "error": e,
                "p_cmd": u,
                "p_meas": p_meas,
                "mode": "firm" if held is not None else "track",
                "touch": int(touch),
            }
        )
        if touch and wall is not None and held is None:
            held = ref  # firm hold: keep the reference of the detection sample
        y_free = a * y_true + (1 - a) * GAIN_MV_PER_BAR * p_meas
        y_true = y_free if wall is None or y_free <= wall else wall + 0.5 * (y_free - wall)
        p_meas += 0.5 * (u - p_meas)  # the regulator's lag
        u1, e1 = u, e
    return pd.DataFrame(rows)


RUNS = {  # run → (task, reference kind, seed, samples, detector on, wall)
    "sweep_a": ("tracking", "triangle", 11, 160, False, None),
    **{f"calib_{i}": ("free", "sinusoid", i, 160, True, None) for i in range(1, 5)},
    "poke_1": ("touch_firm", "sinusoid", 9, 200, True, WALL_MV),
}


def _write_your_finger(raw) -> dict:
    raw.mkdir()
    logs = {
        name: _simulate(kind, seed, n, detector=det, wall=wall)
        for name, (_, kind, seed, n, det, wall) in RUNS.items()
    }
    samples = pd.concat([log.assign(run=name) for name, log in logs.items()])[
        ["run", *logs["poke_1"].columns]
    ]
    samples.to_csv(raw / "runs.csv", index=False, float_format="%.10g")
    pd.DataFrame(
        [
            {
                "run": name,
                "task": task,
                "reference_kind": kind,
                "seed": seed,
                "period_s": PERIOD_S,
                "controller": "pi_bench",
                "threshold": THRESHOLD_MV if det else "",
            }
            for name, (task, kind, seed, _, det, _) in RUNS.items()
        ]
    ).to_csv(raw / "runs_meta.csv", index=False)
    setup = {
        "description": "bench finger, PI on board",
        "units": {"y": "mV", "p": "bar"},
        "h_s": H_S,
        "actuator": {"p_min": 0.0, "p_max": U_MAX_BAR},
        "controllers": {
            "pi_bench": {
                "num": [KP + KI_H, -KP],
                "den": [1.0, -1.0],
                "h_s": H_S,
                "limits": [0.0, U_MAX_BAR],
                "antiwindup": "clamp",
            }
        },
        "thresholds": {"sinusoid": THRESHOLD_MV},
    }
    (raw / "setup.json").write_text(json.dumps(setup))
    return {
        name: pd.read_csv(raw / "runs.csv").query("run == @name") for name in RUNS
    }  # as written (rounded)


def test_nb03_on_a_finger_of_its_own_without_truth(tmp_path):
    logs = _write_your_finger(tmp_path / "bench_finger")
    res = _run(NB03, tmp_path, tmp_path / "bench_finger", settle_band=8.0)  # mV: about five noise σ
    free_err = pd.concat([logs[f"calib_{i}"].error for i in range(1, 5)]).abs()
    assert 30.0 < free_err.max() < THRESHOLD_MV  # the generator's design: no false alarm
    assert (
        res["mode"] == "your finger"
        and res["units"] == {"y": "mV", "p": "bar"}
        and res["h_s"] == H_S
    )
    assert res["runs_by_task"] == {  # the Ch. 5 names free, touch_firm read as the vocabulary's
        "tracking": 1,
        "saturation": 0,
        "free_motion": 4,
        "light_touch": 0,
        "firm_touch": 1,
    }
    assert res["contact_sign"]["sign"] == 1  # the slope of y on p over the free runs
    assert res["max_free_error"] == pytest.approx(free_err.max(), rel=1e-9)
    assert res["selected_threshold"] == pytest.approx(
        1.1 * free_err.max(), rel=1e-9
    )  # default margin 0.1
    assert res["threshold"] == THRESHOLD_MV and res["false_detections_free"] == 0
    assert res["max_replay_error"] < 1e-6  # the declared PI replays the logged commands
    poke = logs["poke_1"]
    k_T = int(np.argmax(poke.error.abs().to_numpy() > THRESHOLD_MV))
    assert 0 < k_T < len(poke) - 40  # detected, with time left to hold
    firm = res["touch"]["firm"]
    assert firm["detected_s"] == pytest.approx(k_T * H_S, abs=1e-9) and firm["touch events"] == 1
    late = poke[poke.t_s >= poke.t_s.iloc[-1] - 2.0]
    assert firm["held_ref"] == pytest.approx(poke.ref.iloc[k_T], rel=1e-9)
    assert (
        firm["held_p"] == pytest.approx(late.p_meas.mean(), rel=1e-9)
        and firm["mode after"] == "firm"
    )
    final = poke.y[poke.t_s >= poke.t_s.iloc[-1] - 1.0].mean()
    outside = np.flatnonzero(
        (np.abs(poke.y - final) > 8.0).to_numpy() & (poke.t_s >= k_T * H_S).to_numpy()
    )
    assert (
        firm["settle_s"] == pytest.approx(poke.t_s.iloc[outside[-1] + 1], abs=1e-9)
        and firm["settle_s"] > k_T * H_S
    )
    assert (
        "impeded_s" not in res and "impeded_s" not in firm and res["scoring"].startswith("skipped")
    )
    assert "free_error_by_kc_unit_kohm" not in res and "kc_from_logs_psi_per_kohm" not in res
    sweep = logs["sweep_a"]  # the ramp measure on a finger the repository never simulated
    phase = sweep.t_s.to_numpy() / (PERIOD_S / 2)
    in_last_third = [(phase >= k + 2 / 3 - 1e-9) & (phase < k + 1 - 1e-9) for k in (1, 2, 3)]
    medians = [sweep.error.abs()[m].median() for m in in_last_third]
    assert res["tracking_ramps_settled"] == [sum(m <= 8.0 for m in medians), 3]
    assert ledger.tables_of(tmp_path / f"{NB03}.ipynb") == []  # a finger of its own: no ledger
    figures = sorted(p.name for p in (tmp_path / "figures").glob("03_*.png"))
    assert figures == [
        "03_fig5_6abc_tracking.png",
        "03_fig5_7_light_firm_touch.png",
        "03_fig5_7b_error_distributions.png",
    ]
    text = (tmp_path / f"{NB03}.ipynb").read_text()
    for note in (
        "skipped (saturation): no run with task 'saturation'",
        "skipped (truth): runs.csv has no contact_truth column",
        "the checks of the printed Eq. (5.7) are skipped",
    ):
        assert note in text


def test_nb03_stops_on_a_parameter_typo(tmp_path):
    _write_your_finger(tmp_path / "bench_finger")
    with pytest.raises(pm.PapermillExecutionError, match="unknown parameter 'threshold_margn'"):
        _run(NB03, tmp_path, tmp_path / "bench_finger", threshold_margn=0.2)
