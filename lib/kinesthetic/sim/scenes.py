"""The dissertation's scenes, built from its printed sizes (:mod:`kinesthetic.io.scenes` is the format).

Sizes from the dissertation, §6.4.3 and §6.5: the firm-touch box 0.10 × 0.10 × 0.08 m; the
three drag boxes 0.045, 0.035 and 0.025 m high with gaps of 0.115 and 0.105 m; the tapping box
0.1 × 0.1 × 0.03 m; raster-map boxes with 0.1 × 0.075 m footprints; the valve wheel
0.208 × 0.209 × 0.019 m. Chapter 7 (§7.5.3–7.6): the §5.3.2 touch box (a 0.03 m cube 0.0174 m
from the resting tip, base 0.057 m above the table) and the three edge boxes 40.9, 49.3, 55.4 mm
high, 0.095 × 0.03 m, touching, 60 mm or 90 mm apart. Placements, the drag boxes' footprints, the
map boxes' heights and the wheel's inner detail are not given in the text and are chosen here
(documented per scene).

Dissertation: §6.4.3, §6.5, Fig. 6.11–6.14; §7.5.3–7.6, Fig. 7.8–7.9.
"""

from __future__ import annotations

import math

from kinesthetic.io.scenes import BasePose, BoxPart, CapsulePart, Part, Scene, SceneObject
from kinesthetic.ledger import paper

#: Ch. 7 edge scenes (§7.5.4, §7.6): scene name → gap between neighbouring boxes [m]
CH7_EDGE_GAPS_M: dict[str, float] = {
    "boxes_gap_0mm": 0.0,
    "boxes_gap_60mm": 0.060,
    "boxes_gap_90mm": 0.090,
}
CH7_BOX_HEIGHTS_M = (0.0409, 0.0493, 0.0554)  # §7.6, in the order met along +x
#: first box front [m]; boxes 0.03 m along the sweep (x) × 0.095 m across (y), centred on y = 0
CH7_BOX_X0_M, CH7_BOX_LEN_M, CH7_BOX_WIDTH_M = 0.10, 0.03, 0.095
CH7_DRAG_BASE_Z_M = 0.080  # drag base height: the resting finger clears the 55.4 mm box, the bent one meets all three
#: x of the resting fingertip from the base [m] for the §5.3.2 rest pose of the default 0.08 m arc
#: (kinesthetic.sim.plants.static_map.FingerGeometry(); the value is tested against it)
CH5_TIP_REST_X_M = 0.07612302607042046


def _box(
    name: str, cx: float, cy: float, dx: float, dy: float, dz: float, mass: float | None = None
) -> SceneObject:
    return SceneObject(name, (BoxPart((cx, cy), (dx, dy, dz)),), mass)


def _three_boxes() -> Scene:
    # drag along +x; footprints 0.075 (x) × 0.10 (y) chosen (the text gives only heights and gaps)
    dx, dy = 0.075, 0.10
    x1 = 0.10
    x2 = x1 + dx + 0.115
    x3 = x2 + dx + 0.105
    objs = tuple(
        _box(f"box{i + 1}", x + dx / 2, 0.0, dx, dy, h)
        for i, (x, h) in enumerate([(x1, 0.045), (x2, 0.035), (x3, 0.025)])
    )
    return Scene(
        "three_boxes",
        objs,
        BasePose(0.0, 0.0, 0.085),
        "three boxes 0.045/0.035/0.025 m high, edge-to-edge gaps 0.115 and 0.105 m along x "
        "(footprints 0.075 m along x × 0.10 m chosen), for dragging at constant curvature along +x",
    )


def _valve_wheel() -> Scene:
    # a wheel lying flat: elliptic rim of 24 capsules (outer 0.208 × 0.209 m), 3 spokes, a hub
    cx, cy = 0.16, 0.0
    height = 0.019
    r_rim = height / 2
    ax, ay = 0.208 / 2 - r_rim, 0.209 / 2 - r_rim
    n = 24
    pts = [
        (cx + ax * math.cos(2 * math.pi * k / n), cy + ay * math.sin(2 * math.pi * k / n))
        for k in range(n)
    ]
    parts: list[Part] = [CapsulePart(pts[k], pts[(k + 1) % n], r_rim, r_rim) for k in range(n)]
    r_spoke, r_hub = 0.006, 0.02
    for k in range(3):
        a = math.pi / 2 + 2 * math.pi * k / 3
        parts.append(
            CapsulePart(
                (cx + r_hub * math.cos(a), cy + r_hub * math.sin(a)),
                (cx + ax * math.cos(a), cy + ay * math.sin(a)),
                r_spoke,
                r_spoke,
            )
        )
    parts.append(BoxPart((cx, cy), (2 * r_hub, 2 * r_hub, height)))
    wheel = SceneObject("valve_wheel", tuple(parts), 4.536)
    return Scene(
        "valve_wheel",
        (wheel,),
        BasePose(0.0, 0.0, 0.08),
        "a valve wheel lying flat, 0.208 × 0.209 × 0.019 m: elliptic rim (24 capsules of radius "
        "9.5 mm), three spokes (radius 6 mm) and a 40 mm square hub, centred at (0.16, 0) m",
    )


def _boxes_table() -> Scene:
    # three 0.1 (x) × 0.075 (y) boxes for the raster map; heights as the drag boxes (not given)
    dx, dy = 0.10, 0.075
    objs = (
        _box("box_a", 0.08, 0.045, dx, dy, 0.045),
        _box("box_b", 0.08, -0.045, dx, dy, 0.035),
        _box("box_c", 0.26, 0.0, dx, dy, 0.025),
    )
    return Scene(
        "boxes_table",
        objs,
        BasePose(0.0, 0.0, 0.08),
        "three boxes with 0.1 × 0.075 m footprints (x × y) and heights 0.045, 0.035, 0.025 m "
        "(heights and placement chosen), for raster maps by dragging along +x",
    )


def _firm_touch_box() -> Scene:
    # base yawed 60°, 0.05 m above the top of a 0.10 × 0.10 × 0.08 m box (0.5 kg in the text)
    box = _box("box", 0.0, 0.0, 0.10, 0.10, 0.08, 0.5)
    yaw = math.radians(60.0)
    # the base sits over the box's near half so that the curling finger meets the box top
    bx, by = 0.06 * math.cos(yaw), 0.06 * math.sin(yaw)
    return Scene(
        "firm_touch_box",
        (box,),
        BasePose(bx, by, 0.08 + 0.05, 0.0, yaw),
        "one 0.10 × 0.10 × 0.08 m box at the origin; base yawed 60° and 0.05 m above its top, "
        "the finger reaching back over the box",
    )


def _tap_box() -> Scene:
    box = _box("box", 0.0, 0.0, 0.10, 0.10, 0.03, 2.5)
    return Scene(
        "tap_box",
        (box,),
        BasePose(-0.04, 0.15, 0.085, 0.0, math.pi / 2),
        "one 0.1 × 0.1 × 0.03 m box at the origin; the base starts north of it with the finger "
        "pointing −y, approaches along −y, then moves along +x over the box",
    )


def _touch_box() -> Scene:
    # the §5.3.2 box: its far face 0.0174 m behind the resting tip (towards the base)
    x_edge = CH5_TIP_REST_X_M - paper.value("ch5.tip_to_edge_m")
    side = paper.value("ch5.box_side_m")
    box = SceneObject("box", (BoxPart((x_edge - side / 2, 0.0), (side, side, side)),))
    return Scene(
        "touch_box",
        (box,),
        BasePose(0.0, 0.0, paper.value("ch5.base_height_m")),
        "the §5.3.2 box under the finger's curling tip (Ch. 7 uses the Ch. 5 setup)",
    )


def _edge_boxes(name: str) -> Scene:
    gap, x, objs = CH7_EDGE_GAPS_M[name], CH7_BOX_X0_M, []
    for i, h in enumerate(CH7_BOX_HEIGHTS_M):
        objs.append(
            SceneObject(
                f"box{i + 1}",
                (BoxPart((x + CH7_BOX_LEN_M / 2, 0.0), (CH7_BOX_LEN_M, CH7_BOX_WIDTH_M, h)),),
            )
        )
        x += CH7_BOX_LEN_M + gap
    return Scene(
        name,
        tuple(objs),
        BasePose(0.0, 0.0, CH7_DRAG_BASE_Z_M),
        f"three boxes {', '.join(f'{1e3 * h:g}' for h in CH7_BOX_HEIGHTS_M)} mm high, {1e3 * gap:g} mm apart "
        "along the sweep",
    )


def _free() -> Scene:
    return Scene("free", (), BasePose(0.0, 0.0, 0.30), "no objects; the table far below the finger")


_BUILDERS = {
    "free": _free,
    "firm_touch_box": _firm_touch_box,
    "three_boxes": _three_boxes,
    "tap_box": _tap_box,
    "boxes_table": _boxes_table,
    "valve_wheel": _valve_wheel,
    "touch_box": _touch_box,
    **{name: (lambda name=name: _edge_boxes(name)) for name in CH7_EDGE_GAPS_M},
}

#: the scene names known to :func:`get_scene`
SCENES: tuple[str, ...] = tuple(_BUILDERS)


class UnknownSceneError(KeyError, ValueError):
    """A scene name :func:`get_scene` does not know (a KeyError and a ValueError)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def get_scene(name: str) -> Scene:
    """Return the scene called ``name`` (the Ch. 6 scenes and the Ch. 7 ``touch_box`` and
    ``boxes_gap_0mm`` / ``boxes_gap_60mm`` / ``boxes_gap_90mm``).

    Raises:
        UnknownSceneError: for an unknown name, listing the known scenes.

    Dissertation: §6.4.3, §6.5, Fig. 6.11–6.14; §7.5.3–7.6.
    """
    if name not in _BUILDERS:
        raise UnknownSceneError(
            f"scene={name!r} is not a known scene; expected one of {list(SCENES)}"
        )
    return _BUILDERS[name]()
