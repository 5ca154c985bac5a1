"""Notebook 06's library plumbing (touch.threshold_workflow, touch.published_thresholds) on small
hand-made inputs whose answers are counted by hand."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from kinesthetic.touch import published_thresholds as pt
from kinesthetic.touch import threshold_workflow as tw


def test_direction_changes_of_a_triangle_are_its_corners():
    t = 0.1 * np.arange(61)  # 6 s, a 2 s triangle: corners at 1, 2, 3, 4, 5 s
    ref = np.abs(((t / 2.0) % 1.0) - 0.5)
    assert pt._turns(t, ref) == pytest.approx([1.0, 2.0, 3.0, 4.0, 5.0])


def test_detectors_are_calibrated_on_the_first_half_and_scored_on_the_rest():
    free = [np.array([0.0, 1.0]), np.array([0.0, 2.0]), np.array([0.0, 3.0]), np.array([5.0])]
    contact = [np.array([0.0, 0.0, 4.0]), np.array([0.0, 0.0, 0.0])]  # alarm at 2; never
    stat = {("k", "free"): {d: free for d in tw.DETECTORS}}
    stat[("k", "contact")] = {d: contact for d in tw.DETECTORS}
    runs = {
        r: pd.DataFrame({"t_s": [1.0, 2.0, 3.0], "contact_truth": [0, 1, 1]}) for r in ("a", "b")
    }
    det, table = tw.compare_detectors(stat, ["k"], {"k": runs}, True, 0.5, 0.0, 0.95)
    fixed = det["k"]["fixed"]
    assert fixed["threshold"] == pytest.approx(2.0)  # the larger maximum of the first two runs
    held = fixed["held_out_false_alarm"]["per_run"]
    assert (held["k"], held["n"]) == (2, 2)  # 3 and 5 both exceed 2
    assert fixed["missed"] == 1 and fixed["early"] == 0 and fixed["contacts"] == 2
    assert fixed["median_delay_s"] == pytest.approx(0.5)  # one sample after the first blocked one
    assert list(table["detector"]) == list(tw.DETECTORS)


def test_ch6_suite_groups_and_the_spread_against_the_gap():
    runs = {  # run: (kind, period, arm motion, largest |e|)
        "c1": ("constant", np.nan, "up", 0.1),
        "c2": ("constant", np.nan, "up", 0.2),
        "t4": ("triangle", 4.0, "up", 1.0),
        "t2": ("triangle", 2.0, "up", 2.0),
        "w2": ("triangle", 2.0, "wrist roll", 2.3),
    }
    meta = pd.DataFrame(
        [
            {"run": r, "task": "free_motion", "reference_kind": k, "period_s": p, "arm_motion": a}
            for r, (k, p, a, _) in runs.items()
        ]
    ).set_index("run")
    samples = pd.DataFrame(
        [
            {"run": r, "t_s": t, "error": m if t > 6 else 9.0}
            for r, v in runs.items()
            for t, m in ((5, 0), (7, v[3]))
        ]
    )
    s6 = pt.ch6_suite(SimpleNamespace(meta=meta, samples=samples), settled_after_s=6.0)
    assert s6.max_by_kind.to_dict() == pytest.approx({"constant": 0.2, "triangle": 2.3})
    assert s6.by_group.loc["wrist roll (4 s + 2 s)", "runs"] == 1
    assert s6.spread == pytest.approx(0.3)  # the 2 s triangles: 2.0 and 2.3 (wrist roll joins)
    assert s6.gap == pytest.approx(0.85)  # means 0.15, 1.0, 2.15


def test_a_free_run_that_ends_before_settling_is_named():
    samples = pd.DataFrame({"run": ["r1", "r1"], "t_s": [0.0, 1.0], "ref": 0.0, "error": 0.1})
    err = SimpleNamespace(
        samples=samples,
        meta=pd.DataFrame({"reference_kind": ["constant"]}, index=["r1"]),
        select=lambda role, reference_kind: ["r1"] if role == "free" else [],
    )
    data = SimpleNamespace(suite=None, err=err, n_free=None, free_task="free_motion")
    data.folder = Path("my_finger")
    with pytest.raises(
        ValueError, match=r"error_runs.csv: run 'r1' has no sample after settled_after_s = 2"
    ):
        tw.free_errors(data, settled_after_s=2.0)


def _detectors(missed: dict, delays: dict) -> dict:
    return {
        k: {
            d: {"missed": missed[d], "median_delay_s": delays[d], "threshold": 1.0, "contacts": 3}
            for d in tw.DETECTORS
        }
        for k in ("constant", "triangle")
    }


def test_prediction_rows_differ_when_the_simulated_finger_breaks_them():
    meta = pd.DataFrame({"arm_motion": ["z", "y", "x", "z", "y", "x"]}, index=list("abcdef"))
    contact = {
        "constant": dict.fromkeys("abc"),
        "triangle": dict.fromkeys("def"),
    }  # one frontal each
    fa = {"ch7": {"triangle_at_suite_max": {"per_run": {"rate": 0.02, "k": 2, "n": 100}}}}
    good = _detectors(
        {"fixed": 1, "model": 1, "cusum": 1}, {"fixed": 0.3, "model": 0.15, "cusum": 0.3}
    )
    bad = _detectors(
        {"fixed": 0, "model": 2, "cusum": 1}, {"fixed": 0.15, "model": 0.3, "cusum": 0.3}
    )
    status = {
        name: [
            (r["key"].split(".")[1], r["status"]) for r in pt.prediction_rows(d, contact, meta, fa)
        ]
        for name, d in (("good", good), ("bad", bad))
    }
    assert status["good"][0] == ("ch7_zero_margin_fires", "DIFFERS")  # 2 % ≤ 5 %
    assert {s for _, s in status["good"][1:]} == {"reproduced"}
    assert {s for _, s in status["bad"][1:]} == {"DIFFERS"}  # each of the three fails


def test_the_suite_maximum_at_or_above_T_breaks_the_thresholds_claim():
    fa = {"ch6": {k: {"per_run": {"k": 0}} for k in ("constant", "triangle")}}
    assert pt._above(fa, "ch6", {"constant": 0.1, "triangle": 2.9})
    assert not pt._above(fa, "ch6", {"constant": 0.1, "triangle": 3.0})  # T = 3 mm


def test_a_prediction_beyond_the_paper_is_a_row_not_a_printed_statement():
    from kinesthetic.ledger import collect

    rows = pd.DataFrame(
        {
            "part": "check",
            "evidence": "physics",
            "key": ["ch7.pressure_within_working_range", "other.ch7_residual_detectors_no_later"],
            "dissertation": ["a printed statement", "a prediction"],
        }
    )
    total = collect.headline(rows).iloc[-1]
    assert (total["printed statements"], total["rows"]) == (1, 2)
