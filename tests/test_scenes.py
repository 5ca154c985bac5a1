"""kinesthetic.sim.scenes: the Ch. 6 scene definitions against the dissertation's sizes (§6.4.3, §6.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.io.scenes import scene_from_dict, scene_to_dict
from kinesthetic.sim.scenes import SCENES, UnknownSceneError, get_scene


def _dims(fp):
    x0, x1, y0, y1 = fp
    return x1 - x0, y1 - y0


def test_known_scenes():
    assert set(SCENES) == {
        "free",
        "firm_touch_box",
        "three_boxes",
        "tap_box",
        "boxes_table",
        "valve_wheel",
        "touch_box",
        "boxes_gap_0mm",
        "boxes_gap_60mm",
        "boxes_gap_90mm",
    }
    assert get_scene("free").objects == ()


def test_three_boxes_heights_and_gaps():
    s = get_scene("three_boxes")
    assert [round(h, 9) for h in s.heights().values()] == [0.045, 0.035, 0.025]  # §6.5
    fp = list(s.footprints().values())
    gaps = [fp[i + 1][0] - fp[i][1] for i in range(2)]
    assert gaps == pytest.approx([0.115, 0.105], abs=1e-12)  # §6.5


def test_firm_touch_box_and_base_pose():
    s = get_scene("firm_touch_box")
    box = s.object("box")
    assert _dims(box.footprint) == pytest.approx((0.10, 0.10), abs=1e-12)
    assert box.height == pytest.approx(0.08)
    assert s.start.z - box.height == pytest.approx(0.05)  # 0.05 m above the top
    assert math.degrees(s.start.yaw) == pytest.approx(60.0)  # rotated 60°


def test_tap_and_table_boxes():
    box = get_scene("tap_box").object("box")
    assert (*_dims(box.footprint), box.height) == pytest.approx((0.1, 0.1, 0.03), abs=1e-12)
    table = get_scene("boxes_table").objects
    assert len(table) == 3  # the loops below must not pass on an empty scene
    for obj in table:
        assert _dims(obj.footprint) == pytest.approx((0.1, 0.075), abs=1e-12)
    fps = list(get_scene("boxes_table").footprints().values())
    for i in range(len(fps)):  # footprints do not overlap
        for j in range(i + 1, len(fps)):
            a, b = fps[i], fps[j]
            assert a[1] <= b[0] or b[1] <= a[0] or a[3] <= b[2] or b[3] <= a[2]


def test_valve_wheel_size_and_height_map():
    s = get_scene("valve_wheel")
    w = s.object("valve_wheel")
    assert _dims(w.footprint) == pytest.approx((0.208, 0.209), abs=1e-9)
    assert w.height == pytest.approx(0.019)
    cx, cy = w.center_xy
    hm = s.height_map(np.array([cx, cx + 0.104 - 0.0095, cx - 0.05]), np.array([cy]))
    # hub top, rim crest (on the x semi-axis), empty between hub and rim off the spokes (spokes at 90°, 210°, 330°)
    assert hm[0] == pytest.approx([0.019, 0.019, 0.0], abs=1e-9)


def test_height_map_of_boxes():
    s = get_scene("three_boxes")
    xs = np.array([c.center_xy[0] for c in s.objects] + [0.0])
    hm = s.height_map(xs, np.array([0.0, 0.2]))
    assert hm[0] == pytest.approx([0.045, 0.035, 0.025, 0.0])
    assert np.all(hm[1] == 0.0)


def test_unknown_scene_raises():
    with pytest.raises(ValueError, match="scene='nope'"):
        get_scene("nope")


def test_one_error_type_for_an_unknown_scene():
    with pytest.raises(
        UnknownSceneError, match="scene='boxes_gap_1mm' is not a known scene"
    ) as exc:
        get_scene("boxes_gap_1mm")
    assert isinstance(exc.value, KeyError) and isinstance(exc.value, ValueError)


def test_ch7_touch_box_is_the_ch5_setup():
    s = get_scene("touch_box")
    (box,) = s.objects
    assert box.height == pytest.approx(0.03) and s.start.z == pytest.approx(0.057)  # §5.3.2
    x0, x1, y0, y1 = box.footprint
    assert x1 - x0 == pytest.approx(0.03) and y1 - y0 == pytest.approx(0.03)
    # the resting tip of the default finger geometry lies 0.0174 m beyond the box's far face (§5.3.2)
    from kinesthetic.sim.plants.static_map import FingerGeometry, contact_level_for_box

    tip_x = contact_level_for_box(FingerGeometry(), 1.0)["tip_rest_xz_m"][0]
    assert tip_x - x1 == pytest.approx(0.0174, abs=1e-12)


def test_ch7_edge_scenes_heights_gaps_footprints():
    for name, gap in (("boxes_gap_0mm", 0.0), ("boxes_gap_60mm", 0.06), ("boxes_gap_90mm", 0.09)):
        s = get_scene(name)
        assert [round(1e3 * o.height, 1) for o in s.objects] == [40.9, 49.3, 55.4]  # §7.6
        fp = [o.footprint for o in s.objects]
        assert all(
            f[1] - f[0] == pytest.approx(0.03) and f[3] - f[2] == pytest.approx(0.095) for f in fp
        )
        assert [fp[i + 1][0] - fp[i][1] for i in range(2)] == pytest.approx([gap, gap], abs=1e-12)


def test_dict_round_trip_keeps_parts_and_start_pose():
    for name in ("firm_touch_box", "valve_wheel", "boxes_gap_60mm"):
        s = get_scene(name)
        back = scene_from_dict(name, scene_to_dict(s))
        assert back.start == s.start
        for a, b in zip(back.objects, s.objects):
            assert a.name == b.name and np.allclose(a.footprint, b.footprint, atol=1e-12)
            assert a.height == pytest.approx(b.height, abs=1e-12)


def test_bad_start_pose_is_named():
    with pytest.raises(ValueError, match=r"here\.start"):
        scene_from_dict("x", {"objects": [], "start": {"x": 0.0}}, where="here")
