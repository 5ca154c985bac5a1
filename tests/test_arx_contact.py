"""Tests of kinesthetic.sim.plants.arx_contact: the geometric contact model around ArxFinger."""

import math

import numpy as np
import pytest

from kinesthetic.io.scenes import BasePose, BoxPart, CapsulePart, Scene, SceneObject
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.plants.arx_contact import ArxContactFinger
from kinesthetic.sim.plants.static_map import FingerGeometry, contact_level_for_box


def _box_scene(x0, length, height, base_z, width=0.1):
    obj = SceneObject("box", (BoxPart((x0 + length / 2, 0.0), (length, width, height)),))
    return Scene("s", (obj,), BasePose(0.0, 0.0, base_z))


def _quiet(**kw):
    return ArxFinger(
        noise_std=0.0, ripple_inflate_kpa=0.0, ripple_deflate_kpa=0.0, regulator_settle_s=0.0, **kw
    )


def test_level_agrees_with_the_ch5_box_geometry():
    # the §5.3.2 box: the same geometry as static_map.contact_level_for_box (independent implementation)
    g = FingerGeometry()
    ref = contact_level_for_box(g, 1.0)
    x_edge = ref["tip_rest_xz_m"][0] - 0.0174
    f = ArxContactFinger(
        _quiet(), _box_scene(x_edge - 0.03, 0.03, 0.03, 0.057), 1.0, geometry=g, direction=1
    )
    assert f.contact_level() == pytest.approx(ref["level_fraction"], abs=2e-3)


def test_level_from_hand_geometry_of_a_box_top():
    # a finger bent by θ: lowest point r(1 − cos θ) below the base for θ ≤ 90°, r = l/θ.
    # With a wide box top under the whole finger, contact starts when that drop = base_z − top.
    g = FingerGeometry()
    base_z, top = 0.08, 0.05
    f = ArxContactFinger(_quiet(), _box_scene(-0.2, 0.4, top, base_z), 100.0, geometry=g)
    theta = f.theta(f.contact_level())
    r = g.length_m / theta
    assert r * (1 - math.cos(theta)) == pytest.approx(base_z - top, abs=2e-4)


def test_signal_is_capped_at_the_level_and_free_elsewhere():
    scene = _box_scene(-0.2, 0.4, 0.05, 0.08)
    f = ArxContactFinger(_quiet(), scene, 2000.0, blocked_gain=0.0)
    level = f.contact_level()
    f.reset()
    ys = [f.step(40.0) for _ in range(30)]  # DC ≈ 43.5·40 ≫ level
    assert max(ys) == pytest.approx(level, rel=1e-9)
    assert f.truth["contact"] and f.truth["free_signal"] > level
    f.set_base(1.0, 0.0, 0.08)  # away from the box: free again
    y = f.step(40.0)
    assert not f.truth["contact"] and y == pytest.approx(f.truth["free_signal"])
    assert f.truth["base_xyz_m"] == (1.0, 0.0, 0.08)


def test_blocked_gain_lets_the_signal_rise_at_kappa_times_the_free_rate():
    scene = _box_scene(-0.2, 0.4, 0.05, 0.08)
    f = ArxContactFinger(_quiet(), scene, 2000.0, blocked_gain=0.25)
    level = f.contact_level()
    f.reset()
    for _ in range(30):
        y = f.step(40.0)
    assert y == pytest.approx(level + 0.25 * (f.truth["free_signal"] - level), rel=1e-12)


def test_no_box_under_the_finger_means_no_cap():
    f = ArxContactFinger(_quiet(), _box_scene(0.5, 0.03, 0.05, 0.08), 2000.0)
    assert math.isinf(f.contact_level())  # the box is beyond the finger's reach
    f.set_base(0.0, 0.2, 0.08)  # box width 0.1 m: y = 0.2 m is beside it
    assert math.isinf(f.contact_level())


def test_bad_input():
    scene = _box_scene(0.0, 0.03, 0.05, 0.08)
    with pytest.raises(ValueError, match="full_scale"):
        ArxContactFinger(_quiet(), scene, 0.0)
    with pytest.raises(ValueError, match="direction"):
        ArxContactFinger(_quiet(), scene, 1.0, direction=0)
    with pytest.raises(ValueError, match="blocked_gain"):
        ArxContactFinger(_quiet(), scene, 1.0, blocked_gain=1.5)
    rod = Scene(
        "r",
        (SceneObject("rod", (CapsulePart((0, 0), (0.1, 0), 0.01, 0.01),)),),
        BasePose(0, 0, 0.1),
    )
    with pytest.raises(ValueError, match="CapsulePart"):
        ArxContactFinger(_quiet(), rod, 1.0)
    f = ArxContactFinger(_quiet(), scene, 1.0)
    with pytest.raises(ValueError, match="z > 0"):
        f.set_base(0.0, 0.0, -0.01)
    with pytest.raises(ValueError, match="planar"):
        f.set_base(0.0, 0.0, 0.1, yaw=0.5)
    assert np.isfinite(f.step(1.0))
