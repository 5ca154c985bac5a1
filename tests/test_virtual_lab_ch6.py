"""virtual_lab ch6_multilink: the identification contract, the design and the records' statistics.

Traces of a contact-rich simulation are sensitive to floating-point details (the notes), so the
record tests compare statistics with the dissertation's qualitative claims (§6.4.2–§6.5);
tests/test_regeneration.py checks that the dataset regenerates.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("mujoco")

from kinesthetic.control import design_spec, plant_forms  # noqa: E402
from kinesthetic.io import load_identification, load_runs  # noqa: E402
from kinesthetic.paths import RAW_DIR  # noqa: E402
from kinesthetic.sim.plants.mujoco_finger import MujocoFinger  # noqa: E402
from kinesthetic.sim.scenes import get_scene  # noqa: E402
from kinesthetic.sim.virtual_lab import DATASETS  # noqa: E402
from kinesthetic.sim.virtual_lab import ch6_multilink as lab  # noqa: E402

COMMITTED = RAW_DIR / "ch6_multilink"


@pytest.fixture(scope="module")
def design():
    # the committed design (tests/test_regeneration.py checks that it regenerates)
    return json.loads((COMMITTED / "controller.json").read_text())


@pytest.fixture(scope="module")
def runs():
    return load_runs(COMMITTED)


def test_registered():
    assert DATASETS["ch6_multilink"] == "ch6_multilink"


def test_identification_contract():
    data = load_identification(COMMITTED)
    assert set(data) == set(lab.IDENT_EXPERIMENTS)
    for exp in data.values():
        est, val = exp["estimation"], exp["validation"]
        assert (len(est), len(val)) == (1200, 600)
        for rec in (est, val):
            assert rec.dt_s == pytest.approx(0.05)
            assert set(np.unique(rec.p)) == {0.0, 2.0}  # p_bias = 1, ±1 (Eq. 6.7)
            flips = np.mean(np.diff(rec.p) != 0)
            assert flips == pytest.approx(0.5, abs=0.06)  # π = 0.5


def test_design_meets_spec_and_matches_static_gain(design):
    plant = plant_forms.arx_plant(design["arx_A"], design["arx_B"], 0.05)
    d = design_spec.evaluate(
        plant, design["gain"], design["zeros"], lab.SPEC
    )  # python-control re-check
    assert d.stable and d.zeta_min >= 0.707 and d.settling_s < 1.5
    assert design["fit_percent_validation"] > 90.0
    f = MujocoFinger("free", noise_std_mm=0.0)  # finite-difference static gain on the plant
    f.reset()
    ys = []
    for p in (0.5, 1.5):
        for _ in range(60):
            y = f.step(p)
        ys.append(y)
    assert design["dcgain_mm_per_p"] == pytest.approx(ys[1] - ys[0], rel=0.15)


def _rises(g: pd.DataFrame) -> pd.DataFrame:
    return g[g["touch"].astype(int).diff() == 1]


def test_free_motion_suite(runs):
    names = runs.select(task="free_motion")
    assert len(names) == 20
    meta = runs.meta.loc[names]
    assert (meta["reference_kind"] == "constant").sum() == 6
    assert (
        sorted(meta.loc[meta["reference_kind"] == "triangle", "period_s"].astype(float))
        == [2.0] * 7 + [4.0] * 7
    )
    assert (meta["arm_motion"] == "wrist_roll_0_360_0").sum() == 2
    worst: dict[str, float] = {}
    for name in names:
        g = runs.run(name)
        assert not g["contact_truth"].any() and not g["touch"].any()
        late = g[g["t_s"] > lab.LEAD_FREE_S + 2.0]  # "once the finger reached equilibrium"
        e = float(late["error"].abs().max())
        assert e < float(meta.loc[name, "threshold"])  # below T = 1 / T = 3
        kind = (
            "constant"
            if meta.loc[name, "reference_kind"] == "constant"
            else f"tri{float(meta.loc[name, 'period_s']):.0f}"
        )
        worst[kind] = max(worst.get(kind, 0.0), e)
    const, tri4, tri2 = worst["constant"], worst["tri4"], worst["tri2"]
    assert 10 * const < tri2 and tri4 < tri2  # §6.4.2: ramps ≫ constant, 2 s > 4 s
    assert tri2 == pytest.approx(2.5, abs=0.5)  # the text's |e_max| = 2.5


def _away(t: np.ndarray, flag: np.ndarray, margin_s: float) -> np.ndarray:
    """Samples farther than margin_s from any change of ``flag``."""
    edges = t[1:][np.diff(flag.astype(int)) != 0]
    if edges.size == 0:
        return np.ones(len(t), bool)
    return np.min(np.abs(t[:, None] - edges[None, :]), axis=1) > margin_s


def test_drag_records(runs):
    names = runs.select(task="drag")
    assert sorted(runs.meta.loc[names, "reference_level"].astype(float)) == [23.0, 24.0, 25.0]
    for name in names:
        g = runs.run(name)
        t, c = g["t_s"].to_numpy(), g["contact_truth"].to_numpy()
        T = float(runs.meta.loc[name, "threshold"])
        away = _away(t, c, 0.5) & (t > lab.LEAD_TASK_S)
        e = g["error"].to_numpy()
        assert np.mean(np.abs(e[c & away]) > T) > 0.95  # in contact: above the threshold
        assert np.all(np.abs(e[~c & away]) < T)  # free stretches: below it
        assert len(_rises(g)) == 3  # one edge per box (debounced)
        # error level orders the box heights 45 > 35 > 25 mm (§6.5, Fig. 6.12b)
        scene = get_scene("three_boxes")
        levels = []
        for obj in scene.objects:
            x0, x1, _, _ = obj.footprint
            over = c & away & (g["x_m"].to_numpy() > x0) & (g["x_m"].to_numpy() < x1 + 0.1)
            levels.append(float(np.median(e[over])))
        assert levels[0] > levels[1] > levels[2] > T


def test_tap_records(runs):
    n = {}
    for name in runs.select(task="tap"):
        g = runs.run(name)
        r = _rises(g)
        n[float(runs.meta.loc[name, "period_s"])] = len(r)
        assert g["contact_truth"].any()
        x_last = float(r["x_m"].iloc[-1])
        assert (
            x_last < get_scene("tap_box").object("box").footprint[1] + 0.02
        )  # stops past the far edge
    assert n[2.0] >= 8 and 0.35 < n[4.0] / n[2.0] < 0.7  # the 4 s run: about half the detections


def test_firm_touch_record(runs):
    g = runs.run("firm_touch")
    first_contact = float(g.loc[g["contact_truth"], "t_s"].iloc[0])
    detect = float(_rises(g)["t_s"].iloc[0]) if not g["touch"].iloc[0] else 0.0
    assert 0.3 < first_contact < detect < 2.0  # impeded, then detected (T = 3)
    after = g[g["t_s"] > detect]
    assert (after["mode"] == "firm").all() and after["contact_truth"].mean() > 0.95


def test_raster_records(runs):
    for scene in ("boxes_table", "valve_wheel"):
        names = runs.select(task="raster", scene=scene)
        ys = np.array([runs.run(n)["y_m"].median() for n in names])
        assert np.diff(ys) == pytest.approx(0.005, abs=2e-4)  # 0.005 m passes
        fps = list(get_scene(scene).footprints().values())
        touched = np.array([runs.run(n)["contact_truth"].any() for n in names])
        crosses = np.array([any(f[2] - 0.006 < y < f[3] + 0.006 for f in fps) for y in ys])
        assert np.all(touched <= crosses)  # no contact on passes beside all objects
        assert touched.sum() > 0.5 * crosses.sum()


def test_dataset_is_small():
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 5e6


def test_setup_declares_the_committed_design():
    from kinesthetic.io import load_setup

    committed = json.loads((COMMITTED / "controller.json").read_text())
    setup = load_setup(COMMITTED)
    free = setup.controller_entry()
    assert (
        free["num"][0] == pytest.approx(committed["gain"], rel=1e-12)
        and free["limits"] == committed["p_limits"]
    )
    assert setup.thresholds == {"constant": 1.0, "triangle": 3.0, "ramp": 3.0}
