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
