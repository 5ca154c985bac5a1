"""notebooks/09_monte_carlo_detection.ipynb on a finger the repository never simulated (its own setup.json)."""

from __future__ import annotations

import json

import numpy as np
import papermill as pm
import pytest
from scipy import stats

from kinesthetic.control.controllers import DiscreteController, to_entry
from kinesthetic.io import load_setup
from kinesthetic.ledger import collect as ledger
from kinesthetic.paths import ROOT
from kinesthetic.run import montecarlo as mc

NOTEBOOK = ROOT / "notebooks" / "09_monte_carlo_detection.ipynb"
T_SINE = 9.0  # mV, the finger's declared threshold for its sinusoid


def finger_setup() -> dict:
    """A first-order finger read in mV (G = 0.8/(z − 0.9), h = 0.1 s) under a PI controller, in bar."""
    pi = DiscreteController([0.15, -0.12], [1.0, -1.0], 0.1, u_min=0.0, u_max=3.0)
    return {
        "description": "test finger, first order, mV and bar",
        "units": {"y": "mV", "p": "bar"},
        "h_s": 0.1,
        "actuator": {"p_min": 0.0, "p_max": 3.0},
        "controllers": {"pi": to_entry(pi)},
        "thresholds": {"sinusoid": T_SINE},
        "references": {"sinusoid": {"low": 5.0, "high": 20.0, "period_s": 3.0, "lead_in_s": 1.0}},
        "extra": {
            "plant": {"num": [0.8], "den": [1.0, -0.9], "h_s": 0.1},
            "noise": {"noise_std": 0.6, "ripple_inflate_kpa": 0.0, "ripple_deflate_kpa": 0.0},
            "contact_rate_kohm_s": {"sinusoid": 0.0},
        },
    }


def _write(raw, setup: dict):
    raw.mkdir(exist_ok=True)
    (raw / "setup.json").write_text(json.dumps(setup))
    return raw


def run(tmp_path, setup: dict, **extra):
    raw = _write(tmp_path / "my_finger", setup)
    parameters = {
        "raw_dir": str(raw),
        "processed_dir": str(tmp_path / "processed"),
        "figures_dir": str(tmp_path / "figures"),
        "smoke": False,
        "runs": 300,
        "contact_runs": 100,
        "chunk_runs": 150,
        "workers": 2,
        "fingers": 3,
        "duration_s": 12.0,
        "settled_after_s": 3.0,
        "contact_window_s": [5.0, 10.0],
        "operating_points": 6,
        # the CUSUM's simulated run lengths are checked in the notebook within 4 standard errors
        # of the Markov chain, whatever the stream count; the assertions here read the chain
        "arl_streams": 500,
    }
    parameters.update(extra)
    pm.execute_notebook(
        NOTEBOOK,
        tmp_path / "out.ipynb",
        kernel_name="python3",
        cwd=str(ROOT),
        progress_bar=False,
        parameters=parameters,
    )
    return json.loads((tmp_path / "processed" / "09_monte_carlo_detection.json").read_text())


def test_monte_carlo_on_a_finger_of_its_own(tmp_path):
    res = run(tmp_path, finger_setup())
    assert res["runs_per_kind"] == 300 and res["reproduces"] is None
    fa = res["false_alarm_rate"]["sinusoid"]
    assert fa["runs"] == 300 and fa["rate"] == pytest.approx(fa["alarms"] / 300)
    lo, hi = stats.binomtest(int(fa["alarms"]), 300).proportion_ci(0.95, method="exact")
    assert fa["ci_low"] == pytest.approx(lo) and fa["ci_high"] == pytest.approx(hi)
    # the textbook ARLs (Montgomery, Table 9.3), independent of the notebook's computation
    assert res["cusum_arl"]["ARL0 two-sided, h = 4"]["Markov chain"] == pytest.approx(168, rel=0.01)
    assert res["cusum_arl"]["ARL1 one-sided, 1 sigma shift, h = 4"][
        "Markov chain"
    ] == pytest.approx(8.38, rel=0.01)
    # the residual of a first-order loop with equation noise 0.6 mV has about that spread
    assert 0.3 < res["residual_sigma"]["sinusoid"] < 1.5
    rows = [
        r
        for r in res["thresholds_at_rate"]
        if r["detector"] == "fixed" and r["alpha"] in (0.01, 0.001)
    ]
    assert rows[0]["estimate"] <= rows[1]["estimate"]
    curves = [c for c in res["operating_curves"] if c["detector"] == "fixed"]
    assert len(curves) == 6 and all(0 <= c["missed"] <= 1 for c in curves)
    assert len(res["fabrication"]) == 3
    figures = {p.name for p in (tmp_path / "figures").glob("*.png")}
    assert {
        "09_free_error_maxima.png",
        "09_delay_vs_false_alarm.png",
        "09_fabrication_sweep.png",
    } <= figures
    assert not (ROOT / "data" / "processed" / "my_finger").exists()
    assert ledger.tables_of(tmp_path / "out.ipynb") == []  # a finger of its own: no ledger table
    # no twin.json for a dataset of its own: the twin's sections print one line each
    assert res["sections"]["twin"].startswith("skipped: no twin.json") and res["twin"] == {}
    out = (tmp_path / "out.ipynb").read_text()
    assert "skipped (twin): no twin.json" in out and "skipped (twin_scenes)" in out


def test_a_setup_without_the_finger_model_names_what_is_missing(tmp_path):
    setup = finger_setup()
    del setup["extra"]["noise"]
    with pytest.raises(
        pm.PapermillExecutionError,
        match=r"setup.json: simulating the declared finger needs \['noise'\]",
    ):
        run(tmp_path, setup)


def test_a_parameter_typo_stops_the_notebook(tmp_path):
    with pytest.raises(pm.PapermillExecutionError, match="unknown parameter 'runz'"):
        run(tmp_path, finger_setup(), runz=10)


def test_monte_carlo_on_a_falling_finger(tmp_path):
    """The mirror image of finger_setup (plant, controller and references negated): the sign comes
    from the declared plant's DC gain; its declared threshold alarms on as many free runs as on the
    rising finger's (simulated here by the library, within 3 binomial σ); the mirrored obstacles are
    detected; the summary states the thresholds."""
    setup = finger_setup()
    setup["extra"]["plant"]["num"] = [-0.8]
    pi = setup["controllers"]["pi"]
    pi["num"] = [-c for c in pi["num"]]
    ref = setup["references"]["sinusoid"]
    ref["low"], ref["high"] = -ref["low"], -ref["high"]
    res = run(tmp_path, setup, operating_points=4, fingers=2)
    assert res["contact_sign"] == {"sign": -1, "source": "DC gain of setup.json extra.plant"}
    assert res["unit_y"] == "mV"
    fa = res["false_alarm_rate"]["sinusoid"]
    (rising,) = mc.jobs_from_setup(  # the rising mirror's free runs, as the notebook simulates them
        load_setup(_write(tmp_path / "rising", finger_setup())),
        duration_s=12.0,
        settled_after_s=3.0,
        seed=9,
        runs_per_chunk=150,
        sign=1,
    ).values()
    alarms = sum(
        int((np.asarray(mc.free_maxima_chunk(rising, c)["fixed"]) > T_SINE).sum()) for c in (0, 1)
    )
    p = alarms / 300
    assert fa["runs"] == 300 and abs(fa["alarms"] - alarms) <= 3 * np.sqrt(2 * 300 * p * (1 - p))
    fixed = [c for c in res["operating_curves"] if c["detector"] == "fixed"]
    assert (
        len(fixed) == 4 and fixed[-1]["missed"] < fixed[0]["missed"] < 1
    )  # detected, more at α = 0.3
    labels = [s["label"] for s in res["summary"]]
    assert labels[0] == "declared threshold, sinusoid reference"
    assert "threshold for a per-run rate 0.001, sinusoid reference" in labels


def test_the_section_on_the_twin(tmp_path):
    """The Ch. 7 experiment (ch7_free_motion's setup.json, copied: not the shipped folder, so
    ``auto`` resolves to nothing) with a generated twin (the shipped Ch. 7 soft finger's physics,
    0.4 kΩ noise) and a declared box near the base: the twin's free runs, its contact runs and the
    predicted drag over the box run, and the results say so."""
    from kinesthetic.paths import RAW_DIR
    from kinesthetic.sim import twin as tw

    setup = json.loads((RAW_DIR / "ch7_free_motion" / "setup.json").read_text())
    box = {"name": "box1", "x_m": [0.10, 0.13], "y_m": [-0.0475, 0.0475], "height_m": 0.0409}
    setup["scenes"] = {"near_box": {"start": {"x": 0.08, "y": 0.0, "z": 0.08}, "objects": [box]}}
    fit = {"twin_validation_percent": 99.0, "arx_validation_percent": 99.0, "arx_structure": "-"}
    generated = {
        "physics": {"noise_std_kohm": 0.4, "sign": 1},
        "h_s": 0.15,
        "fit": fit,
        "dataset": "generated",
        "experiment": "prbs",
        "fitted": ["sign"],
    }
    twin_json = tw.write_twin(tmp_path / "twin" / "twin.json", generated)
    res = run(
        tmp_path, setup, runs=100, contact_runs=40, chunk_runs=100, fingers=2, operating_points=3,
        duration_s=12.0, contact_window_s=[5.0, 8.0], twin_json=str(twin_json), twin_runs=10,
        twin_contact_runs=4, twin_scene="near_box", raster_step_m=0.06,
    )  # fmt: skip
    assert res["sections"] == {"twin": "runs", "twin_scenes": "runs"}
    twin = res["twin"]
    assert twin["runs"] == 10 and set(twin["false_alarm_rate"]) == {"constant", "triangle"}
    for k, fa in twin["false_alarm_rate"].items():
        assert 0 <= fa["ci_low"] <= fa["rate"] <= fa["ci_high"] <= 1, k
    points = [p for p in twin["operating_points"] if p["detector"] == "fixed"]
    assert points and all(0 <= p["missed"] <= 1 for p in points)
    passes = twin["scene_predictions"]
    assert [p["scene"] for p in passes] == ["near_box"] * len(passes) and len(passes) >= 3
    # the pass over the box touches it and the threshold fires no earlier than the touch
    centre = min(passes, key=lambda p: abs(p["y_m"]))
    assert centre["touch_samples"] > 0 and centre["first_alarm_s"] >= centre["first_touch_s"]
    assert "09_twin_scene_predictions.png" in {p.name for p in (tmp_path / "figures").glob("*.png")}
