"""kinesthetic.scenes: the Ch. 6 scene definitions against the dissertation's sizes (§6.4.3, §6.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.scenes import SCENES, get_scene


def _dims(fp):
    x0, x1, y0, y1 = fp
    return x1 - x0, y1 - y0


def test_known_scenes():
    assert set(SCENES) == {"free", "firm_touch_box", "three_boxes", "tap_box", "boxes_table", "valve_wheel"}
    assert get_scene("free").objects == ()


def test_three_boxes_heights_and_gaps():
    s = get_scene("three_boxes")
    assert [round(h, 9) for h in s.heights().values()] == [0.045, 0.035, 0.025]   # §6.5
    fp = list(s.footprints().values())
    gaps = [fp[i + 1][0] - fp[i][1] for i in range(2)]
    assert gaps == pytest.approx([0.115, 0.105], abs=1e-12)                      # §6.5


def test_firm_touch_box_and_base_pose():
    s = get_scene("firm_touch_box")
    box = s.object("box")
    assert _dims(box.footprint) == pytest.approx((0.10, 0.10), abs=1e-12)
    assert box.height == pytest.approx(0.08)
    assert s.start.z - box.height == pytest.approx(0.05)                          # 0.05 m above the top
    assert math.degrees(s.start.yaw) == pytest.approx(60.0)                       # rotated 60°


def test_tap_and_table_boxes():
    box = get_scene("tap_box").object("box")
    assert (*_dims(box.footprint), box.height) == pytest.approx((0.1, 0.1, 0.03), abs=1e-12)
    table = get_scene("boxes_table").objects
    assert len(table) == 3  # the loops below must not pass on an empty scene
    for obj in table:
        assert _dims(obj.footprint) == pytest.approx((0.1, 0.075), abs=1e-12)
    fps = list(get_scene("boxes_table").footprints().values())
    for i in range(len(fps)):          # footprints do not overlap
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
