"""Tests of kinesthetic.touch.contact_tasks: events from hand-made logs, edges of a hand-made scene."""

import numpy as np
import pandas as pd
import pytest

from generated_finger import GeneratedFinger, drag_positions
from kinesthetic.sim.scenes import get_scene
from kinesthetic.touch import contact_tasks as ctk


def test_transitions_rises_and_falls():
    rises, falls = ctk.transitions([True, True, False, False, True, False, True])
    assert rises.tolist() == [0, 4, 6]
    assert falls.tolist() == [2, 5]


def test_transitions_rejects_non_boolean():
    with pytest.raises(ValueError, match="booleans"):
        ctk.transitions([0, 2, 1])


def test_detection_times_and_missing_column():
    log = pd.DataFrame({"t_s": 0.05 * np.arange(6), "touch": [0, 1, 1, 0, 1, 1]})
    assert np.allclose(ctk.detection_times(log), [0.05, 0.20])
    with pytest.raises(KeyError, match="'hit'"):
        ctk.detection_times(log, column="hit")


def test_replay_edges_debounce_suppresses_short_crossings():
    # T = 1: a 3-sample excursion is ignored with debounce 4, a 5-sample one is accepted at its 4th sample
    e = [0, 2, 2, 2, 0, 0, 2, 2, 2, 2, 2, 0, 0, 0, 0, 0]
    out = ctk.replay_edges(e, 1.0)
    assert out.tolist() == [False] * 9 + [True] * 5 + [False] * 2
    assert ctk.replay_edges(e, 1.0, debounce=1).tolist() == [abs(x) > 1 for x in e]


def _drag_log(fronts, backs, v=0.02, dt=0.05, n=800):
    t = dt * np.arange(n)
    x = v * t
    touch = np.zeros(n, bool)
    for a, b in zip(fronts, backs):
        touch[(x >= a) & (x < b)] = True
    return pd.DataFrame({"t_s": t, "x_m": x, "touch": touch})


def test_edge_event_errors_on_three_boxes_with_known_reach():
    scene = get_scene("three_boxes")
    edges = ctk.true_edges(scene)
    assert edges["object"].tolist() == ["box1", "box2", "box3"]
    # true edges (m): box1 0.100–0.175, box2 0.290–0.365, box3 0.470–0.545 (scenes.py: gaps 0.115, 0.105)
    assert np.allclose(edges["front_m"], [0.100, 0.290, 0.470])
    assert np.allclose(edges["back_m"], [0.175, 0.365, 0.545])
    reach = {"front": 0.08, "back": 0.11}
    # detections 2 mm late on every front, 3 mm early on every back (base positions)
    log = _drag_log([0.182, 0.372, 0.552], [0.282, 0.472, 0.652])
    ev = ctk.edge_events(log)
    assert ev["edge"].tolist() == ["front", "back"] * 3
    err = ctk.edge_event_errors(ev, edges, reach)
    fr = err[err.edge == "front"]["error_mm"].to_numpy()
    bk = err[err.edge == "back"]["error_mm"].to_numpy()
    assert np.allclose(fr, 2.0, atol=1.01)  # sampled every 1 mm of travel
    assert np.allclose(bk, -3.0, atol=1.01)
    got = ctk.reach_from(ev, edges, "box1")
    assert got["front"] == pytest.approx(0.082, abs=1e-3)
    assert got["back"] == pytest.approx(0.107, abs=1e-3)


def test_edge_event_errors_bad_input():
    edges = ctk.true_edges(get_scene("three_boxes"))
    ev = ctk.edge_events(_drag_log([0.18, 0.37], [0.28, 0.47]))
    with pytest.raises(ValueError, match="2 front and 2 back events for 3 objects"):
        ctk.edge_event_errors(ev, edges, {"front": 0.0, "back": 0.0})
    ev3 = ctk.edge_events(_drag_log([0.18, 0.37, 0.55], [0.28, 0.47, 0.65]))
    with pytest.raises(ValueError, match="'back'"):
        ctk.edge_event_errors(ev3, edges, {"front": 0.0})
    with pytest.raises(ValueError, match="box9"):
        ctk.reach_from(ev3, edges, "box9")
    with pytest.raises(ValueError, match="axis"):
        ctk.true_edges(get_scene("three_boxes"), axis="z")


def test_true_edges_merges_touching_boxes():
    from kinesthetic.io.scenes import BasePose, BoxPart, Scene, SceneObject

    def box(name, x0, h):
        return SceneObject(name, (BoxPart((x0 + 0.015, 0.0), (0.03, 0.095, h)),))

    scene = Scene(
        "s",
        (box("b2", 0.13, 0.05), box("b1", 0.10, 0.04), box("b3", 0.25, 0.06)),
        BasePose(0, 0, 0.1),
    )
    sep = ctk.true_edges(scene)
    assert sep["object"].tolist() == ["b1", "b2", "b3"]
    merged = ctk.true_edges(scene, merge_touching=True)
    assert merged["object"].tolist() == ["b1+b2", "b3"]
    assert np.allclose(merged[["front_m", "back_m"]].to_numpy(), [[0.10, 0.16], [0.25, 0.28]])
    assert merged["height_m"].tolist() == [0.05, 0.06]


def test_detected_blocks_pairs_rises_with_falls():
    # set over samples 2–4 and 7–end: two blocks, the second still open at the end of the log
    touch = [0, 0, 1, 1, 1, 0, 0, 1, 1]
    log = pd.DataFrame(
        {
            "t_s": 0.5 * np.arange(9),
            "x_m": 0.01 * np.arange(9),
            "touch": touch,
            "error": [0, 0, 2, 4, 6, 0, 0, 3, 5],
        }
    )
    b = ctk.detected_blocks(log)
    assert len(b) == 2
    assert b.front_m.tolist() == pytest.approx(
        [0.02, 0.07]
    ) and b.t_front_s.tolist() == pytest.approx([1.0, 3.5])
    assert (
        b.back_m[0] == pytest.approx(0.05)
        and np.isnan(b.back_m[1])
        and b.length_m[0] == pytest.approx(0.03)
    )
    assert b.mean_error.tolist() == pytest.approx([4.0, 4.0])  # (2 + 4 + 6) / 3 and (3 + 5) / 2
    with pytest.raises(KeyError, match="'error'"):
        ctk.detected_blocks(log.drop(columns="error"))


def test_run_threshold_falls_back_to_the_setup_kind():
    meta = pd.DataFrame(
        {"reference_kind": ["constant", "triangle"], "threshold": [1.5, np.nan]}, index=["a", "b"]
    )
    assert ctk.run_threshold(meta, "a", {"triangle": 3.0}) == 1.5
    assert ctk.run_threshold(meta, "b", {"triangle": 3.0}) == 3.0
    with pytest.raises(KeyError, match="run 'b'.*'triangle'"):
        ctk.run_threshold(meta, "b", {"constant": 1.0})


def test_run_scene_reads_the_setup_truth(tmp_path):
    from kinesthetic.io import load_setup

    (tmp_path / "setup.json").write_text(
        '{"scenes": {"bench": {"objects": [{"name": "b", "x_m": [0.1, 0.2], '
        '"y_m": [-0.05, 0.05], "height_m": 0.03}]}}}'
    )
    setup = load_setup(tmp_path)
    meta = pd.DataFrame({"scene": ["bench", "elsewhere"]}, index=["r1", "r2"])
    assert ctk.run_scene(meta, "r1", setup).object("b").footprint == pytest.approx(
        (0.1, 0.2, -0.05, 0.05)
    )
    assert ctk.run_scene(meta, "r2", setup) is None
    assert ctk.run_scene(meta.drop(columns="scene"), "r1", setup) is None


# --- either sign (issue 21): the contact-direction error, opposite-sign events, the on-board flag ---
def _mirror_logs():
    """The generated finger's drag (tests/generated_finger.py) for both signs, same seed."""
    out = {}
    for sign in (1, -1):
        f = GeneratedFinger(sign=sign, nk=3)
        log = f.closed_loop(drag_positions(h=f.h_s), 0.0, np.random.default_rng(3))
        out[sign] = (f, log)
    return out


class _Runs:
    """The two attributes of a RunSet that controller_slope reads."""

    p_cmd = "p_cmd_kpa"

    def __init__(self, logs):
        self.logs = logs

    def run(self, name):
        return self.logs[name]


def test_contact_block_is_one_sided_and_mirrors():
    e = np.array([0, 2, 2, 2, 2, 2, 0, 0, 0, 0, -3, -3, -3, -3, -3, 0, 0, 0, 0, 0], float)
    up = ctk.contact_block(e, 1.0, 1)
    assert up.tolist() == ctk.contact_block(-e, 1.0, -1).tolist()
    assert ctk.transitions(up)[0].tolist() == [4]  # the positive excursion, at its 4th sample
    assert ctk.transitions(ctk.contact_block(e, 1.0, -1))[0].tolist() == [13]  # the negative one
    assert ctk.replay_edges(e, 1.0).sum() > up.sum()  # |e| > T would take both
    with pytest.raises(ValueError, match="sign"):
        ctk.contact_block(e, 1.0, 0)


def test_mirror_drags_give_one_block_and_a_release_transient():
    # box x in [0.080, 0.140], 1 mm per sample, contact under the base: the debounce accepts each
    # change on the 4th sample, 3 mm after the edge (the back: 4 mm, the first sample off the box
    # is at 0.141); so detected − (true + 3 mm) lies within one position step
    step = 0.001
    blocks = {}
    for sign, (f, log) in _mirror_logs().items():
        det = ctk.with_detection(log, f.threshold, sign)
        b = ctk.detected_blocks(det, column="contact")
        assert len(b) == 1, sign
        assert b.front_m[0] == pytest.approx(0.080 + 3 * step, abs=step + 1e-9)
        assert b.back_m[0] == pytest.approx(0.140 + 3 * step, abs=step + 1e-9)
        opp = ctk.opposite_events(det)
        assert opp.kind.tolist() == ["release transient"]
        assert opp.start_m[0] >= 0.140 and opp.peak[0] > 2 * f.threshold
        assert ctk.flag_agreement(det.contact, det.touch, det.t_s, f.h_s)["agree"]
        blocks[sign] = b
    assert np.allclose(blocks[1][["front_m", "back_m"]], blocks[-1][["front_m", "back_m"]])


def test_controller_samples_give_the_sign_of_either_finger():
    from kinesthetic.io.contact_sign import SignError, for_dataset
    from kinesthetic.io.setup import Setup

    for sign, (f, log) in _mirror_logs().items():
        runs = _Runs({"d": log})
        slopes = {ctk.SIGN_SOURCE: ctk.controller_samples(runs, ["d"], {"d": f.threshold})}
        assert for_dataset(Setup(), "/nonexistent", slopes).sign == sign
        with pytest.raises(SignError, match="disagrees"):
            for_dataset(Setup(contact_sign=-sign), "/nonexistent", slopes)
    flat = _Runs({"d": log.assign(p_cmd_kpa=20.0)})  # a constant command tells nothing
    flat_slopes = {ctk.SIGN_SOURCE: ctk.controller_samples(flat, ["d"], {"d": 1.0})}
    with pytest.raises(SignError, match="declare setup.json contact_sign.*does not vary"):
        for_dataset(Setup(), "/nonexistent", flat_slopes)


def test_detection_threshold_order_and_log_debounce():
    meta = pd.DataFrame(
        {"reference_kind": ["constant", "triangle", "ramp"], "threshold": [1.5, np.nan, np.nan]},
        index=["a", "b", "c"],
    )
    assert ctk.detection_threshold(meta, "a", {"constant": 9.0}) == (1.5, "runs_meta threshold")
    assert ctk.detection_threshold(meta, "a", {}, override=2.0) == (2.0, "parameter")
    assert ctk.detection_threshold(meta, "b", {"triangle": 3.0}, {"triangle": 4.0})[0] == 3.0
    assert ctk.detection_threshold(meta, "b", {}, {"triangle": 4.0}) == (4.0, "notebook 06 table")
    with pytest.raises(KeyError, match="run 'c'.*'ramp'"):
        ctk.detection_threshold(meta, "c", {"triangle": 3.0}, {"ch6": {"ramp": 3.0}})
    assert ctk.log_debounce(0.05 * np.arange(10), 0.05) == 4
    assert ctk.log_debounce(0.2 * np.arange(10), 0.05) == 1  # a log kept every 4th control sample
    assert ctk.log_debounce(0.2 * np.arange(10), None) == 4


def test_flag_agreement_counts_events_within_one_sample():
    t = 0.1 * np.arange(12)
    flag = np.array([0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0], bool)
    late = np.roll(flag, 1)  # one sample late: agrees on the events, not on every sample
    a = ctk.flag_agreement(late, flag, t)
    assert (
        a["agree"] and a["events_matched"] == 2 and a["sample_fraction"] == pytest.approx(10 / 12)
    )
    b = ctk.flag_agreement(np.roll(flag, 2), flag, t)
    assert not b["agree"] and b["events_matched"] == 0
    c = ctk.flag_agreement(flag, np.zeros(12, bool), t)  # no on-board detections logged
    assert not c["agree"] and c["onboard_events"] == 0 and c["offline_events"] == 2


def test_summary_lines_name_edges_and_opposite_events():
    res = {
        "drag": {
            "d1": {
                "blocks": [{"front_m": 0.083, "back_m": 0.144}],
                "opposite_events": [{"peak": 14.3}],
            }
        },
        "tap": {},
    }
    (line,) = ctk.summary_lines(res, "kΩ")
    assert line["figure"] == "07_fig6_12_drag_edges.png" and "d1" in line["label"]
    assert "front 0.083 m, back 0.144 m" in line["value"] and "14.3 kΩ" in line["value"]
    edges = [{"object": o, "error_mm": v} for o, v in (("a", 0.0), ("a", 0.0), ("b", -2.5))]
    res["drag"]["d1"].update(edges=edges, reach_object="a", reach_m={"front": 0.003, "back": 0.004})
    assert "≤ 2.5 mm" in ctk.summary_lines(res, "kΩ")[0]["value"]  # b's edges: predicted
    res["drag"]["d1"]["edges"] = edges[:2]  # the calibration object alone: its reach, no error
    assert "reach front 3.0 mm, back 4.0 mm" in ctk.summary_lines(res, "kΩ")[0]["value"]


def test_pairs_with_one_front_and_one_back_per_object():
    edges = pd.DataFrame({"object": ["a", "b"], "height_m": 0.03, "front_m": [0.1, 0.3]})
    ev = pd.DataFrame({"edge": ["front", "back", "front", "back"]})
    assert ctk.pairs_with(ev, edges)
    assert not ctk.pairs_with(ev.iloc[:2], edges)  # a missed box: reported, not scored
    assert not ctk.pairs_with(ev.iloc[:3], edges.iloc[:1])
