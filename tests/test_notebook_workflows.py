"""The plumbing of notebooks 02–05 (issue 23 item 2), on numbers computed here independently:
touch.detection_workflow, touch.published_touch, touch.firm_touch_workflow, ident.tap_workflow,
ident.dataset_workflow, control.plant_set, control.export_workflow."""

from __future__ import annotations

from types import SimpleNamespace

import control as ct
import numpy as np
import pytest

from kinesthetic.control import export_workflow, plant_set
from kinesthetic.control.design_spec import Spec
from kinesthetic.ident import dataset_workflow, sysid, tap_workflow
from kinesthetic.ledger import paper
from kinesthetic.touch import detection_workflow, firm_touch_workflow, published_touch


def test_rising_counts_the_zero_to_one_steps():
    assert detection_workflow.rising([0, 1, 1, 0, 1, 0, 0, 1]) == 3
    assert detection_workflow.rising([1, 1, 0]) == 1  # a leading 1 counts
    assert detection_workflow.rising([]) == 0


def test_printed_zero_sign_of_eq_5_7_is_unstable_and_the_other_one_is_not():
    P = published_touch.printed()
    g_grid = np.geomspace(0.1988, 10.7293, 12)
    stab = published_touch.stability_table(P, g_grid, np.exp(-4 * P["h_s"] / 1.5), 6.894757)
    plus, minus = stab[stab.zero == "(z + zc)"], stab[stab.zero == "(z − zc)"]
    assert (plus["max|pole| static"] > 1).all() and (minus["max|pole| with bending lag"] < 1).all()
    # one entry by hand: the characteristic polynomial (z − 1)² + K g (z − zc), kPa reading
    K, zc = P["Kc"], P["zc"]
    by_hand = max(np.abs(np.roots([1, -2 + K * g, 1 - K * g * zc])).max() for g in g_grid)
    row = stab.set_index(["Kc unit", "zero"]).loc[("kPa/kΩ", "(z − zc)")]
    assert row["max|pole| static"] == pytest.approx(by_hand, rel=1e-9)


def test_firm_touch_refuses_a_dataset_that_does_not_reproduce_ch4():
    setup = SimpleNamespace(reproduces="ch5", path="x/setup.json")
    with pytest.raises(ValueError, match=r"raw_dir='x'.*reproduces 'ch4'.*'ch5'"):
        firm_touch_workflow.require_ch4(setup, "x")
    assert firm_touch_workflow.printed()["threshold_kohm"] == paper.value("ch4.threshold_kohm")


def test_tap_analysis_finds_two_poles_and_the_damping_of_a_ringing_decay():
    dt, zeta, f_n = 0.01, 0.08, 2.0
    t = np.arange(0, 8, dt)
    wd = 2 * np.pi * f_n * np.sqrt(1 - zeta**2)
    y = np.where(t >= 1.0, np.exp(-zeta * 2 * np.pi * f_n * (t - 1)) * np.cos(wd * (t - 1)), 0.0)
    y = 5.0 + y + np.random.default_rng(3).normal(0, 1e-4, t.size)
    tap = SimpleNamespace(t_s=t, y=y, dt_s=dt)
    result, row = tap_workflow.analyse(
        tap, window_s=3.0, max_order=5, stop_improvement=0.01, min_snr=10.0
    )
    assert result["order"] == 2 and row["selected n"] == 2
    assert result["zeta"] == pytest.approx(zeta, abs=0.01)
    assert result["f_n_hz"] == pytest.approx(f_n, rel=0.02)


def test_one_step_of_a_transfer_function_is_the_arx_prediction():
    rng = np.random.default_rng(4)
    u = rng.normal(size=300)
    A, B = [1.0, -1.2, 0.4], [0.5, 0.2]
    y = np.zeros_like(u)
    for k in range(2, len(u)):
        y[k] = 1.2 * y[k - 1] - 0.4 * y[k - 2] + 0.5 * u[k - 1] + 0.2 * u[k - 2]
    y += rng.normal(0, 0.01, y.size)
    model = sysid.fit_arx(y, u, 2, delay=1, dt=0.1)
    G = model.to_tf()
    yhat = dataset_workflow.one_step(np.ravel(G.num[0][0]), np.ravel(G.den[0][0]), y, u)
    assert np.allclose(yhat, model.predict(y, u), atol=1e-9)
    assert not np.allclose(A, 0) and not np.allclose(B, 0)


def test_paper_model_and_missing_identification_name_their_parameter(tmp_path):
    assert dataset_workflow.paper_model_of("") == "none"
    with pytest.raises(ValueError, match="parameter paper_model='ch8'"):
        dataset_workflow.paper_model_of("ch8")
    with pytest.raises(FileNotFoundError, match="identification_stem='nope'"):
        plant_set.read_identification(str(tmp_path), "nope", "raw")
    assert plant_set.read_identification(str(tmp_path), "", "raw") is None


def test_recheck_recomputes_a_design_from_its_gain_and_zeros():
    G = ct.tf([0.1], [1, -0.9], 0.1)  # first-order plant, h = 0.1 s
    unstable = export_workflow.recheck({"gain": 50.0, "zeros": [0.5]}, G, Spec(0.5, 5.0))
    assert not unstable["stable"] and not unstable["ok"]
    design = {"gain": 0.2, "zeros": [0.9]}
    r = export_workflow.recheck(design, G, Spec(0.01, 100.0))
    # by hand: closed-loop poles are the roots of (z − 1)²(z − 0.9) + 0.2·0.1·(z − 0.9)
    poles = np.roots(np.polyadd(np.polymul([1, -2, 1], [1, -0.9]), [0.02, -0.018]))
    assert r["max_pole"] == pytest.approx(np.abs(poles).max(), rel=1e-9)
    assert r["stable"] == bool(np.abs(poles).max() < 1)


def _logs(touch, error, p_cmd, limits=(0.0, 50.0)):
    import pandas as pd

    g = pd.DataFrame(
        {"t_s": np.arange(len(error)) * 0.2, "error": error, "touch": touch, "p": p_cmd}
    )
    runs = SimpleNamespace(samples=g, p_cmd="p", p_meas="p", run=lambda r: g)
    meta = pd.DataFrame({"reference_kind": ["sinusoid"]}, index=["r1"])
    setup = SimpleNamespace(actuator_limits=limits)
    return detection_workflow.Logs(runs, setup, meta, 0.2, {}, {"r1": None}, [], False)


def test_consistency_check_names_the_run_whose_touch_rises_before_the_threshold():
    T = {"sinusoid": 3.0}
    ok = _logs([False, False, True], [1.0, 2.0, 4.0], [1.0, 2.0, 3.0])
    assert detection_workflow.check_consistency(ok, T, "raw", "kΩ") is None
    early = _logs([False, True, True], [1.0, 2.0, 4.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"run r1: the logged touch rises at 0\.2 s.*3 kΩ"):
        detection_workflow.check_consistency(early, T, "raw", "kΩ")
    beyond = _logs([False, False, False], [1.0, 2.0, 2.0], [1.0, 60.0, 3.0])
    with pytest.raises(
        ValueError, match=r"raw/runs.csv: p leaves the actuator range \[0.0, 50.0\]"
    ):
        detection_workflow.check_consistency(beyond, T, "raw", "kΩ")
