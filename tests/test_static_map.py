"""StaticMapFinger: static relations, regulator/sensor lags, orientation, limits, contact, seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.ledger import paper
from kinesthetic.sensing.static import relation
from kinesthetic.sim.plants.base import Plant
from kinesthetic.sim.plants.static_map import (
    FingerGeometry,
    StaticMapFinger,
    contact_level_for_box,
)

IDEAL = dict(
    regulator_settle_s=0,
    ripple_inflate_kpa=0,
    ripple_deflate_kpa=0,
    sensor_rise_settle_s=0,
    sensor_fall_settle_s=0,
    sensor_noise_kohm=0,
)


def eq52(p):
    return 4.964e-5 * p**4 - 0.002687 * p**3 + 0.05297 * p**2 + 0.7648 * p + 0.1988


def test_is_a_plant_and_static_map_is_eq_5_2():
    f = StaticMapFinger(**IDEAL)
    assert isinstance(f, Plant) and f.pressure_unit == "kpa"
    f.reset()
    for p in (0.0, 10.0, 25.0, 50.0):
        assert f.step(p) == pytest.approx(eq52(p), rel=1e-12)
    assert eq52(50.0) == pytest.approx(145.2, abs=0.1)


def test_pressure_limit():
    f = StaticMapFinger(**IDEAL)
    f.reset()
    assert f.step(80.0) == pytest.approx(eq52(50.0))
    assert f.truth["p_meas"] == pytest.approx(50.0) and f.truth["p_cmd"] == 50.0
    assert f.step(-5.0) == pytest.approx(eq52(0.0))


def test_regulator_settles_in_0_15_s():
    f = StaticMapFinger(dt=0.01, **{**IDEAL, "regulator_settle_s": 0.15})
    f.reset()
    p = [(f.step(40.0), f.truth["p_meas"])[1] for _ in range(15)]
    assert p[13] < 0.98 * 40.0 <= p[14]  # 2 % band reached at 0.15 s (1 − e^-4 = 0.9817)


def test_sensor_rises_in_1_5_s_and_falls_faster():
    kw = {**IDEAL, "sensor_rise_settle_s": 1.5, "sensor_fall_settle_s": 0.6}
    f = StaticMapFinger(dt=0.05, **kw)
    f.reset()
    up = [f.step(30.0) for _ in range(30)]
    target = eq52(30.0)
    rest = eq52(0.0)
    frac = (np.array(up) - rest) / (target - rest)
    assert frac[28] < 0.98 <= frac[29]  # 1.5 s
    down = [f.step(0.0) for _ in range(12)]
    frac_dn = (np.array(down) - rest) / (up[-1] - rest)
    assert frac_dn[11] <= 0.02 + 1e-12  # fully down after 0.6 s
    assert frac[11] < 0.98  # while the rise is not done at 0.6 s


def test_orientation_up_needs_more_pressure_and_cannot_reach_the_top():
    y = {}
    for o in ("down", "side", "up"):
        f = StaticMapFinger(orientation=o, **IDEAL)
        f.reset()
        y[o] = f.step(30.0)
    assert y["down"] > y["side"] > y["up"]
    up = StaticMapFinger(orientation="up", **IDEAL)
    up.reset()
    assert up.step(50.0) == pytest.approx(eq52(44.0)) and up.step(50.0) < eq52(46.0)


def test_level_contact_uses_the_blocked_slope_ratio():
    L = 40.0
    f = StaticMapFinger(contact_level_kohm=L, **IDEAL)
    p_c = f.contact_pressure_kpa
    assert eq52(p_c) == pytest.approx(L, abs=1e-8)
    d52 = 4 * 4.964e-5 * p_c**3 - 3 * 0.002687 * p_c**2 + 2 * 0.05297 * p_c + 0.7648
    d54 = 4 * 2.27e-5 * p_c**3 - 3 * 0.001145 * p_c**2 + 2 * 0.02184 * p_c - 0.4481
    assert f.kappa == pytest.approx(d54 / d52, rel=1e-9)
    f.reset()
    assert f.step(20.0) == pytest.approx(eq52(20.0)) and not f.truth["contact"]
    assert f.step(45.0) == pytest.approx(L + f.kappa * (eq52(45.0) - L)) and f.truth["contact"]
    g = StaticMapFinger(contact_level_kohm=L, blocked_gain=0.0, **IDEAL)
    g.reset()
    assert g.step(50.0) == pytest.approx(L)


def test_schedule_contact_moves_from_free_to_blocked_relation_eq_4_1_to_4_3():
    f = StaticMapFinger(
        paper.value("ch4.curv_free"),
        paper.value("ch4.curv_blocked"),
        dt=0.5,
        p_max_kpa=165,
        contact_schedule=(1.0, 2.0),
        contact_sensor=("exp", 0.4619, 0.03763),
        **IDEAL,
    )
    free = lambda p: 0.0064 * p**2 + 0.93 * p + 1.1  # noqa: E731
    blocked = lambda p: 0.0055 * p**2 + 0.019 * p + 5.5  # noqa: E731
    f.reset()
    assert f.step(100.0) == pytest.approx(free(100.0))  # t = 0.5
    assert f.truth["contact_sensor_kohm"] == 0.0 and not f.truth["contact"]
    assert f.step(100.0) == pytest.approx(free(100.0))  # t = 1.0: w = 0
    assert f.truth["contact"] and f.truth["contact_sensor_kohm"] == pytest.approx(
        0.4619 * math.exp(3.763)
    )
    assert f.step(100.0) == pytest.approx(0.75 * free(100.0) + 0.25 * blocked(100.0))  # t = 1.5
    f.step(100.0), f.step(100.0)
    assert f.step(100.0) == pytest.approx(blocked(100.0))  # t = 3.0 >= 1 + 2


def test_contact_sensor_output():
    f = StaticMapFinger(
        contact_schedule=(0.0, 0.0),
        contact_sensor=("exp", 0.4619, 0.03763),
        output="contact_sensor",
        p_max_kpa=165,
        **IDEAL,
    )
    f.reset()
    assert f.step(150.0) == pytest.approx(0.4619 * math.exp(0.03763 * 150.0))


def test_same_seed_same_run_and_reset_reseeds():
    a, b, c = StaticMapFinger(seed=5), StaticMapFinger(seed=5), StaticMapFinger(seed=6)
    runs = []
    for f in (a, b, c):
        f.reset()
        runs.append([f.step(20.0) for _ in range(20)])
    assert runs[0] == runs[1] and runs[0] != runs[2]
    a.reset()
    assert [a.step(20.0) for _ in range(20)] == runs[0]


def test_geometry_rest_pose_and_contact_level():
    g = FingerGeometry(0.08, 0.75 * math.pi)
    tip = g.arc(g.theta_rest)[-1]
    assert tip[1] + 0.057 == pytest.approx(0.0358, abs=1e-9)
    out = contact_level_for_box(g, eq52(50.0))
    assert 0 < out["level_fraction"] < 1
    assert out["theta_contact_rad"] > g.theta_rest
    assert out["level_kohm"] == pytest.approx(out["level_fraction"] * eq52(50.0))


def test_first_contact_is_the_box_front_top_corner_on_the_arc():
    # By hand: bent by θ, the finger is an arc of the circle of radius r = L/θ centred at (0, −r)
    # (base frame, z up). Rest: the tip z = −r(1 − cos θ) = −(0.057 − 0.0358) m. The box's
    # front-top corner sits 0.0174 m behind the rest tip, 0.030 − 0.057 m below the base; the
    # finger first touches it when the corner lies on the circle: hypot(x_c, z_c + r) = r.
    from scipy.optimize import brentq

    L, drop = 0.08, 0.057 - 0.0358
    th_rest = brentq(lambda th: (L / th) * (1 - math.cos(th)) - drop, 1e-6, math.pi)
    x_c, z_c = (L / th_rest) * math.sin(th_rest) - 0.0174, 0.030 - 0.057
    th_c = brentq(lambda th: math.hypot(x_c, z_c + L / th) - L / th, th_rest, 0.75 * math.pi)
    assert math.atan2(x_c, z_c + L / th_c) < th_c  # the corner is on the finger, not beyond its tip
    out = contact_level_for_box(FingerGeometry(L, 0.75 * math.pi), 100.0)
    assert out["theta_rest_rad"] == pytest.approx(th_rest, abs=1e-9)
    # the library samples the arc at 400 points (0.2 mm apart): contact found up to ~5 mrad late
    assert (
        out["theta_contact_rad"] == pytest.approx(th_c, abs=5e-3)
        and out["theta_contact_rad"] >= th_c - 1e-9
    )
    assert out["level_fraction"] == pytest.approx(
        (th_c - th_rest) / (0.75 * math.pi - th_rest), abs=3e-3
    )


def test_relation_inverse_and_exp():
    r = relation(paper.value("ch5.curv_free"))
    assert r.inverse(eq52(33.0), 0, 50) == pytest.approx(33.0, abs=1e-8)
    e = relation(("exp", 0.4619, 0.03763))
    assert e.derivative(165.0) == pytest.approx(
        8.641, abs=2e-3
    )  # the bound printed under Eq. (4.15)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(orientation="sideways"), "orientation"),
        (dict(dt=0.0), "dt"),
        (dict(contact_level_kohm=30.0, contact_schedule=(1.0, 1.0)), "not both"),
        (dict(output="contact_sensor"), "contact_sensor"),
        (dict(contact_level_kohm=30.0, blocked_gain=2.0), "blocked_gain"),
        (dict(sensor_noise_kohm=-1.0), "sensor_noise_kohm"),
        (dict(free=[[1, 2]]), "relation"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        StaticMapFinger(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(length_m=0.0), "length_m=0.0"),
        (dict(base_height_m=0.03, tip_height_m=0.04), "base_height_m > tip_height_m"),
        (dict(length_m=0.02), r"tip drop .*0\.0212 m .*length_m = 0\.02 m"),
    ],
)
def test_bad_geometry(kwargs, match):
    with pytest.raises(ValueError, match=match):
        FingerGeometry(**kwargs)


def test_box_out_of_reach():
    with pytest.raises(ValueError, match="never reaches the box"):
        contact_level_for_box(FingerGeometry(), 100.0, tip_to_edge_m=0.5)


def test_nan_command():
    f = StaticMapFinger()
    with pytest.raises(ValueError, match="finite"):
        f.step(float("nan"))


def test_closed_loop_run_is_identical_for_the_same_seed():
    from kinesthetic.control.loop import run_loop
    from kinesthetic.sim.virtual_lab import ch5_closed_loop as lab
    from kinesthetic.touch.references import Sinusoid

    runs = [
        run_loop(
            lab.plant("side", seed=s),
            lab.controller(),
            Sinusoid(*lab.TOUCH_SPAN, 4.0),
            duration_s=4.0,
        )
        for s in (7, 7, 8)
    ]
    assert runs[0].equals(runs[1]) and not runs[0].equals(runs[2])
