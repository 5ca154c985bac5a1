"""``python -m kinesthetic run`` on a falling generated finger and on its rising mirror image.

Issue 21's acceptance, through the command a user runs: tests/generated_finger.py's ARX(3,3,3)
finger (records from rest, a 3-sample delay, a PI with clamp anti-windup whose release overshoots,
one box 0.080–0.140 m × −0.030–0.030 m under the base). The falling finger logs no on-board
``touch`` column and has a characterization; the rising one logs its on-board flag. Both give the
same (n, m, nk), mirror-signed stable controllers exported as C (only the finger's), the same edges
and the same footprint, and a summary that states them. The expected values are the generator's
truth, not the code's output: the box's edges plus the §6.5 debounce (the change is accepted on its
4th sample: 3 samples, 3 mm, after the edge), within one position step.

The command is its ``main`` called in this process, as a user's ``python -m kinesthetic run``
calls it (the same arguments, exit status and folders); tests/test_run_command.py starts the
interpreter itself once. A new interpreter per chain would import pandas, matplotlib and
papermill again, which this process has already imported.
"""

from __future__ import annotations

import contextlib
import io
import json

import control as ct
import numpy as np
import pytest

from generated_finger import CELL_STEP, PASS_Y, GeneratedFinger, write_dataset
from kinesthetic.__main__ import main
from kinesthetic.control.controllers import DiscreteController
from test_codegen import CC, build, run_c, run_py

NK = 3
BOX = (0.080, 0.140, -0.030, 0.030)  # the generator's box [m], base frame
MAP_CELL, PASS_STEP = 0.004, 0.008  # notebook 08's default cell along the passes; the pass step
FAST = ("max_order", "4", "max_delay_s", "0.6", "robust_draws", "100")  # time, not answers


def run(tmp, sign: int, touch: bool) -> dict:
    raw = write_dataset(
        tmp / "raw",
        GeneratedFinger(sign=sign, nk=NK),
        characterization=sign < 0,
        drag=True,
        raster=True,
        touch=touch,
    )
    out = tmp / "out"
    params = [a for k, v in zip(FAST[::2], FAST[1::2]) for a in ("-p", k, v)]
    printed, errors = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(errors):
        code = main(["run", str(raw), "--out", str(out), "--no-progress", *params])
    assert code == 0, printed.getvalue()[-3000:] + errors.getvalue()[-3000:]
    res = {p.stem[:2]: json.loads(p.read_text()) for p in (out / "processed").glob("0*.json")}
    return {"res": res, "out": out, "summary": (out / "summary.md").read_text()}


@pytest.fixture(scope="module")
def falling(tmp_path_factory):
    return run(tmp_path_factory.mktemp("falling"), -1, touch=False)


@pytest.fixture(scope="module")
def rising(tmp_path_factory):
    return run(tmp_path_factory.mktemp("rising"), 1, touch=True)


def test_the_chain_ran_what_the_folders_allow(falling, rising):
    assert sorted(falling["res"]) == ["01", "04", "05", "07", "08"]
    assert sorted(rising["res"]) == ["04", "05", "07", "08"]


def test_both_fingers_identify_the_true_structure_from_rest(falling, rising):
    for chain in (falling, rising):
        (m,) = chain["res"]["04"]["models"].values()
        assert (m["selected_order"], m["m"], m["nk"]) == (3, 3, NK)
        assert m["offsets"]["method"] == "intercept" and m["verdict"] == "ok"


@pytest.mark.parametrize("sign", [-1, 1])
def test_the_contact_sign_in_every_results_file(falling, rising, sign):
    chain = falling if sign < 0 else rising
    assert {k: r["contact_sign"]["sign"] for k, r in chain["res"].items()} == dict.fromkeys(
        chain["res"], sign
    )


def test_mirror_signed_stable_controllers_exported_as_c(falling, rising):
    (down,), (up,) = (c["res"]["05"]["tuned"].values() for c in (falling, rising))
    assert down["gain"] < 0 < up["gain"] and down["gain"] == pytest.approx(-up["gain"], rel=0.05)
    assert down["zeros"] == pytest.approx(up["zeros"], abs=0.02)
    for t, chain, sign in ((down, falling, -1), (up, rising, 1)):
        (m,) = chain["res"]["04"]["models"].values()
        n = max(len(m["A"]) - 1, len(m["B"]))
        G = ct.tf(
            np.r_[m["B"], np.zeros(n - len(m["B"]))],
            np.r_[m["A"], np.zeros(n + 1 - len(m["A"]))],
            m["dt_s"],
        )
        cl = ct.feedback(ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], m["dt_s"]) * G, 1)
        assert np.abs(ct.poles(cl)).max() < 1  # stable on the full identified G
        processed = chain["out"] / "processed"
        assert f"_CONTACT_SIGN ({sign:+d})" in (processed / t["c_header"]).read_text()
        # your folder holds your finger: no C file of a published design
        assert sorted(p.name for p in processed.glob("*.c")) == ["dc_id_prbs.c"]


@pytest.mark.skipif(CC is None, reason="no system C compiler `cc`")
def test_the_falling_controller_compiles_and_matches_python(falling, tmp_path):
    (t,) = falling["res"]["05"]["tuned"].values()
    lo, hi = t["pressure_limits"]
    ctrl = DiscreteController.double_integrator(t["gain"], t["zeros"], 0.1, u_min=lo, u_max=hi)
    errors = np.random.default_rng(3).normal(0.0, 2.0, 60)
    exe = build(ctrl, "dc_falling", tmp_path, u0=10.0)
    assert np.abs(run_c(exe, errors) - run_py(ctrl, errors, 10.0)).max() <= 1e-4 * (hi - lo)


def test_the_falling_static_relation_is_fitted_in_its_direction(falling):
    res, free = falling["res"]["01"], "curvature/free"
    assert res["sensor_sign"]["gen"][free] == -1
    assert res["monotonic_range_kpa"]["gen"][free] == pytest.approx([0.0, 48.0])
    b = res["derivative_bounds"]["gen"][free]
    assert b["max"] < 0 and b["min"] == pytest.approx(-abs(GeneratedFinger().dcgain) - 0.2, abs=0.1)
    assert res["lyapunov"]["gen"][free]["decreasing"]


@pytest.mark.parametrize("sign", [-1, 1])
def test_one_block_for_one_box_and_the_release_apart(falling, rising, sign):
    d = (falling if sign < 0 else rising)["res"]["07"]["drag"]["drag_1"]
    (blk,) = d["blocks"]
    assert blk["front_m"] == pytest.approx(BOX[0] + 3 * CELL_STEP, abs=CELL_STEP + 1e-9)
    assert blk["back_m"] == pytest.approx(BOX[1] + 3 * CELL_STEP, abs=CELL_STEP + 1e-9)
    (opp,) = d["opposite_events"]  # the PI's release overshoot: its own event, behind the box
    assert opp["kind"] == "release transient" and opp["start_m"] >= BOX[1]
    assert opp["peak"] > 2 * d["threshold"]


def test_the_same_edges_and_the_flag_compared_where_logged(falling, rising):
    a, b = (c["res"]["07"]["drag"]["drag_1"]["blocks"][0] for c in (falling, rising))
    assert a["front_m"] == pytest.approx(b["front_m"], abs=CELL_STEP + 1e-9)
    assert a["back_m"] == pytest.approx(b["back_m"], abs=CELL_STEP + 1e-9)
    assert falling["res"]["07"]["detection"]["agreement_with_touch"] is None  # no flag logged
    flagged = rising["res"]["07"]["detection"]
    assert flagged["agreement_with_touch"]["drag_1"]["agree"] is True
    assert flagged["runs_disagreeing_with_touch"] == []


@pytest.mark.parametrize("sign", [-1, 1])
def test_one_footprint_for_one_box(falling, rising, sign):
    res = (falling if sign < 0 else rising)["res"]["08"]
    assert res["components"]["bench"] == 1 and res["iou"]["bench"] >= 0.5
    (c,) = res["footprints"]["bench"]
    assert c["x0_m"] == pytest.approx(BOX[0], abs=MAP_CELL)
    assert c["x1_m"] == pytest.approx(BOX[1], abs=MAP_CELL)
    assert c["y0_m"] == pytest.approx(BOX[2], abs=PASS_STEP)
    assert c["y1_m"] == pytest.approx(BOX[3], abs=PASS_STEP)
    (o,) = res["opposite_sign_regions"]["bench"]  # the release behind the box, not a footprint
    assert o["x0_m"] >= c["x1_m"] - 1e-9 and o["peak"] > 2 * res["map_threshold"]


def test_the_same_footprint_for_both_signs(falling, rising):
    a, b = (c["res"]["08"]["footprints"]["bench"][0] for c in (falling, rising))
    for k in ("x0_m", "x1_m"):
        assert a[k] == pytest.approx(b[k], abs=MAP_CELL)
    for k in ("y0_m", "y1_m"):
        assert a[k] == pytest.approx(b[k], abs=PASS_STEP)
    assert falling["res"]["08"]["agreement_with_touch"] is None
    over = [f"pass_{k:02d}" for k, y in enumerate(PASS_Y) if BOX[2] <= y <= BOX[3]]
    assert (
        len(over) == 7 and rising["res"]["08"]["agreement_with_touch"]["passes_disagreeing"] == []
    )


@pytest.mark.parametrize("sign", [-1, 1])
def test_the_summary_answers(falling, rising, sign):
    text = (falling if sign < 0 else rising)["summary"]
    answers = text.split("## Answers", 1)[1].split("\n## ", 1)[0]
    word = "falling" if sign < 0 else "rising"
    assert f"ARX(3,3,{NK})" in answers and word in answers
    assert "dc_id_prbs.c" in answers and "edges found" in answers
    assert "objects mapped" in answers and "1 object(s)" in answers
