"""kinesthetic.touch.kinematics: the finger's constant-curvature shape and contact point in the world,
against independent computations (a chain of short straight segments; the MuJoCo finger's true tip)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.io.setup import Kinematics
from kinesthetic.touch import kinematics as km


def chain(kin: Kinematics, y: float, base, n: int = 2000) -> np.ndarray:
    """The arc as n straight segments (chords) of length ds: segment i points along the root
    tangent turned about the bending axis by κ·ds·(i + ½) (Rodrigues), the points their running
    sum — independent of the closed form."""
    t, nrm = km.root_frame(kin)
    axis = np.cross(t, nrm)
    ds = kin.length_m / n
    angle = float(kin.curvature(y)) * ds * (np.arange(n) + 0.5)
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    tangents = t * c + np.cross(axis, t) * s + axis * (axis @ t) * (1 - c)
    p = np.asarray(base, float) + np.asarray(kin.origin_m)
    return np.vstack([p, p + np.cumsum(ds * tangents, axis=0)])


KINS = [
    Kinematics(0.08, -298.666, 0.011255, (0.0, 0.0, 0.0), 30.0, 0.0, "down"),  # the seam's example
    Kinematics(0.0934, 0.2, 0.556, (-0.0246, 0.0, 0.0), 0.0, 180.0, "down"),  # the Ch. 6 finger
    Kinematics(0.1, 0.0, -2.0, (0.01, -0.02, 0.005), 15.0, 60.0, "side"),  # a falling sensor
    Kinematics(0.07, 10.0, 0.5, (0.0, 0.0, 0.0), -20.0, 270.0, "up"),
]


@pytest.mark.parametrize("kin", KINS)
@pytest.mark.parametrize("y", [-250.0, 0.0, 3.0, 30.0, 400.0])
def test_the_arc_and_its_lowest_point_match_a_chain_of_short_segments(kin, y):
    base = np.array([0.3, -0.1, 0.12])
    ref = chain(kin, y, base)
    arc = km.arc_points(kin, [y], base[None, :], np.linspace(0, kin.length_m, 11))[0]
    assert np.allclose(arc, ref[::200], atol=1e-7)  # closed form = integrated chain, to 0.1 µm
    tip = km.contact_points(kin, [y], base[None, :], "tip")[0]
    assert np.allclose(tip, ref[-1], atol=1e-7)
    low = km.contact_points(kin, [y], base[None, :], "lowest")[0]
    k = int(np.argmin(ref[:, 2]))  # the chain's lowest vertex, 40 µm apart along the arc
    assert low[2] == pytest.approx(ref[k, 2], abs=1e-7) and np.allclose(low, ref[k], atol=4e-5)


def test_vectorised_over_samples_and_the_lowest_point_is_the_tip_when_curling_down():
    kin = KINS[0]
    y = np.linspace(-298.666, 1500.0, 500)  # κ from 0 to 20 1/m: bend 0 … 92° (+30° pitch)
    base = np.column_stack([np.linspace(0, 0.5, 500), np.zeros(500), np.full(500, 0.1)])
    low, tip = (km.contact_points(kin, y, base, p) for p in ("lowest", "tip"))
    assert low.shape == (500, 3) and np.allclose(low, tip, atol=1e-12)
    single = np.array([km.contact_points(kin, y[i : i + 1], base[i : i + 1])[0] for i in (0, 250)])
    assert np.allclose(single, low[[0, 250]], atol=1e-12)
    # a straight finger pitched 30° down: the tip L·(cos 30°, 0, −sin 30°) from the root
    assert np.allclose(tip[0] - base[0], [0.08 * math.cos(math.pi / 6), 0, -0.04], atol=1e-12)


def test_a_finger_curled_past_the_vertical_touches_with_the_bottom_of_its_arc():
    kin = Kinematics(0.1, 0.0, 1.0, (0.0, 0.0, 0.0), 0.0, 0.0, "down")
    y = np.array([4 * math.pi / 3 / 0.1])  # bend 240°: the tip comes back up
    low = km.contact_points(kin, y, np.zeros((1, 3)))[0]
    r = 1 / float(kin.curvature(y[0]))
    assert np.allclose(low, [0.0, 0.0, -2 * r], atol=1e-12)  # the circle's bottom, s = π r


def test_first_touch_offset_of_a_straight_finger_pointing_back_and_down():
    """Straight (κ = 0), 0.1 m, pointing −x pitched 45° down from z = 0.1 m, moving +x: an object
    0.05 m high is met where the finger crosses z = 0.05 (s* = √2·0.05), the map puts it at the
    tip: offset −0.1/√2 + 0.05 m; a radius r meets it earlier (the crossing at 0.05 + r, r ahead)."""
    kin = Kinematics(0.1, 0.0, 1.0, (0.0, 0.0, 0.0), 45.0, 180.0, "down")
    off = km.first_touch_offset(kin, 0.0, [0.2, 0.0, 0.1], 0.05)
    assert off == pytest.approx(-0.1 / math.sqrt(2) + 0.05, abs=2e-4)  # arc sampled every 0.125 mm
    fat = Kinematics(0.1, 0.0, 1.0, (0.0, 0.0, 0.0), 45.0, 180.0, "down", radius_m=0.005)
    off_r = km.first_touch_offset(fat, 0.0, [0.2, 0.0, 0.1], 0.05)
    assert off_r == pytest.approx(-0.1 / math.sqrt(2) + 0.045 - 0.005, abs=2e-4)
    assert math.isnan(km.first_touch_offset(kin, 0.0, [0.2, 0.0, 0.5], 0.05))  # out of reach
    ahead = Kinematics(0.1, 0.0, 1.0, (0.0, 0.0, 0.0), 45.0, 0.0, "down")  # pointing forward
    assert km.first_touch_offset(ahead, 0.0, [0.2, 0.0, 0.1], 0.05) == pytest.approx(0.0, abs=1e-12)


def test_world_positions_names_a_missing_column():
    import pandas as pd

    with pytest.raises(ValueError, match=r"runs.csv: .*missing \['z_m'\]"):
        km.world_positions(pd.DataFrame({"y": [1.0], "x_m": [0.0], "y_m": [0.0]}), KINS[0])
    with pytest.raises(ValueError, match="point='middle'"):
        km.contact_points(KINS[0], [1.0], np.zeros((1, 3)), "middle")


def test_the_ch6_block_puts_the_tip_where_the_mujoco_finger_has_it():
    """The generator's kinematics block against the MuJoCo finger's true tip site in free air, over
    the readings of the maps (rest 7 mm … 34 mm): gravity bends the root hinge most, so the
    equal-angle arc is off by 3–5 mm; stated tolerance 5 mm (0.7 mm per link would be the chain)."""
    pytest.importorskip("mujoco")
    from kinesthetic.io.setup import kinematics_from_dict
    from kinesthetic.sim.plants.mujoco_finger import MujocoFinger
    from kinesthetic.sim.virtual_lab.ch6_multilink import finger_kinematics

    kin = kinematics_from_dict(finger_kinematics(), "ch6_multilink setup.json: kinematics")
    f = MujocoFinger("free", noise_std_mm=0.0)
    f.set_base(0.1, -0.05, 0.3)
    f.reset()
    errors, readings = [], []
    for p in (0.0, 0.25, 0.5, 0.75, 1.0):
        for _ in range(40):  # 2 s: settled (b/k = 0.15 s)
            f.step(p)
        tr = f.truth
        q = km.contact_points(kin, [tr["y_clean"]], np.array([tr["base_xyz_m"]]), "tip")[0]
        errors.append(np.linalg.norm(np.array(tr["tip_xyz_m"]) - q))
        readings.append(tr["y_clean"])
    assert 5.0 < readings[0] < 9.0 and readings[-1] > 30.0  # mm: the range the rasters read
    assert max(errors) < 0.005 and np.mean(errors) > 0.001  # m; the gravity sag is seen
