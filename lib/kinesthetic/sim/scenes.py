"""Scenes: objects on a table, their true footprints and heights (pure geometry, no simulator).

Every object is a set of primitive parts (boxes and capsules lying flat) with an object name.
:class:`kinesthetic.sim.plants.mujoco_finger.MujocoFinger` turns the parts into MJCF geoms; the
notebooks use the same definitions as ground truth (footprint rectangles, heights, a height map
on a grid) without importing MuJoCo. The table is the plane z = 0; x, y, z in m, world frame.

Sizes from the dissertation, §6.4.3 and §6.5: the firm-touch box 0.10 × 0.10 × 0.08 m; the
three drag boxes 0.045, 0.035 and 0.025 m high with gaps of 0.115 and 0.105 m; the tapping box
0.1 × 0.1 × 0.03 m; raster-map boxes with 0.1 × 0.075 m footprints; the valve wheel
0.208 × 0.209 × 0.019 m. Chapter 7 (§7.5.3–7.6): the §5.3.2 touch box (a 0.03 m cube 0.0174 m
from the resting tip, base 0.057 m above the table) and the three edge boxes 40.9, 49.3, 55.4 mm
high, 0.095 × 0.03 m, touching, 60 mm or 90 mm apart. Placements, the drag boxes' footprints, the
map boxes' heights and the wheel's inner detail are not given in the text and are chosen here
(documented per scene).

Dissertation: §6.4.3, §6.5, Fig. 6.11–6.14; §7.5.3–7.6, Fig. 7.8–7.9.
Used in: notebooks/07_contact_tasks.ipynb, notebooks/08_workspace_mapping.ipynb.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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


@dataclass(frozen=True)
class BoxPart:
    """An axis-aligned box resting on the table.

    Attributes:
        center_xy: (x, y) of the footprint centre [m].
        size: full dimensions (dx, dy, dz) [m]; the box spans z ∈ [z0, z0 + dz].
        z0: height of its bottom face [m] (0 = on the table).
    """

    center_xy: tuple[float, float]
    size: tuple[float, float, float]
    z0: float = 0.0

    @property
    def top(self) -> float:
        return self.z0 + self.size[2]

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the footprint [m]."""
        (cx, cy), (dx, dy, _) = self.center_xy, self.size
        return (cx - dx / 2, cx + dx / 2, cy - dy / 2, cy + dy / 2)

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x0, x1, y0, y1 = self.bounds()
        inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        return np.where(inside, self.top, 0.0)


@dataclass(frozen=True)
class CapsulePart:
    """A horizontal capsule (a rod with round ends) lying at height ``z`` (axis height) [m].

    Attributes:
        start, end: (x, y) of the axis end points [m].
        radius: capsule radius [m]; the top of the rod is at ``z + radius``.
        z: height of the axis [m].
    """

    start: tuple[float, float]
    end: tuple[float, float]
    radius: float
    z: float

    @property
    def top(self) -> float:
        return self.z + self.radius

    def bounds(self) -> tuple[float, float, float, float]:
        (x0, y0), (x1, y1), r = self.start, self.end, self.radius
        return (min(x0, x1) - r, max(x0, x1) + r, min(y0, y1) - r, max(y0, y1) + r)

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Height of the rod's surface above (x, y) (0 where the rod is not)."""
        (x0, y0), (x1, y1) = self.start, self.end
        vx, vy = x1 - x0, y1 - y0
        length2 = vx * vx + vy * vy
        u = np.clip(((x - x0) * vx + (y - y0) * vy) / length2, 0.0, 1.0) if length2 > 0 else 0.0
        dist2 = (x - (x0 + u * vx)) ** 2 + (y - (y0 + u * vy)) ** 2
        over = dist2 <= self.radius**2
        return np.where(over, self.z + np.sqrt(np.maximum(self.radius**2 - dist2, 0.0)), 0.0)


Part = BoxPart | CapsulePart


@dataclass(frozen=True)
class SceneObject:
    """A named object made of parts; ``footprint`` is its bounding rectangle on the table.

    Attributes:
        name: object name (also the prefix of its MuJoCo geoms).
        parts: the primitives it is made of.
        mass_kg: the dissertation's mass where stated (objects are fixed to the table here).
    """

    name: str
    parts: tuple[Part, ...]
    mass_kg: float | None = None

    @property
    def height(self) -> float:
        """Highest point of the object [m]."""
        return max(p.top for p in self.parts)

    @property
    def footprint(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) bounding rectangle of all parts [m]."""
        b = np.array([p.bounds() for p in self.parts])
        return (
            float(b[:, 0].min()),
            float(b[:, 1].max()),
            float(b[:, 2].min()),
            float(b[:, 3].max()),
        )

    @property
    def center_xy(self) -> tuple[float, float]:
        x0, x1, y0, y1 = self.footprint
        return ((x0 + x1) / 2, (y0 + y1) / 2)

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Top height of the object above each (x, y) [m], 0 off the object."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        return np.max([p.height_at(x, y) for p in self.parts], axis=0)


@dataclass(frozen=True)
class BasePose:
    """A base (flange) pose: position [m], wrist roll and yaw [rad]."""

    x: float
    y: float
    z: float
    roll: float = 0.0
    yaw: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "z": self.z, "roll": self.roll, "yaw": self.yaw}


@dataclass(frozen=True)
class Scene:
    """A named table scene.

    Attributes:
        name: scene name (``MujocoFinger(scene=name)``).
        objects: the objects on the table.
        start: the default base pose (``reset`` uses it when no target has been set).
        description: what the scene is for and what was chosen where the text is silent.
    """

    name: str
    objects: tuple[SceneObject, ...]
    start: BasePose = BasePose(0.0, 0.0, 0.0)
    description: str = ""

    def object(self, name: str) -> SceneObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(
            f"scene {self.name!r} has no object {name!r}; objects: {[o.name for o in self.objects]}"
        )

    def footprints(self) -> dict[str, tuple[float, float, float, float]]:
        """Object name → (x_min, x_max, y_min, y_max) [m]."""
        return {o.name: o.footprint for o in self.objects}

    def heights(self) -> dict[str, float]:
        """Object name → height of its top [m]."""
        return {o.name: o.height for o in self.objects}

    def height_map(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """True height of the scene on the grid ``ys`` (rows) × ``xs`` (columns) [m]."""
        gx, gy = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float))
        if not self.objects:
            return np.zeros_like(gx)
        return np.max([o.height_at(gx, gy) for o in self.objects], axis=0)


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
    Used in: kinesthetic.sim.plants.mujoco_finger, kinesthetic.sim.virtual_lab (the scenes' truth goes to
    each dataset's setup.json, which notebooks 07 and 08 read).
    """
    if name not in _BUILDERS:
        raise UnknownSceneError(
            f"scene={name!r} is not a known scene; expected one of {list(SCENES)}"
        )
    return _BUILDERS[name]()


def scene_to_dict(scene: Scene) -> dict:
    """The scene's objects as plain JSON data (the ``scenes`` entry of a dataset's setup.json)."""

    def part(p: Part) -> dict:
        if isinstance(p, BoxPart):
            return {"box": {"center_xy": list(p.center_xy), "size": list(p.size), "z0": p.z0}}
        return {
            "capsule": {"start": list(p.start), "end": list(p.end), "radius": p.radius, "z": p.z}
        }

    return {
        "description": scene.description,
        "start": scene.start.as_dict(),
        "objects": [{"name": o.name, "parts": [part(p) for p in o.parts]} for o in scene.objects],
    }


def scene_from_dict(name: str, data: dict, where: str = "scene") -> Scene:
    """Build a :class:`Scene` from :func:`scene_to_dict` data.

    An object is either ``{"name", "parts": [{"box": {...}} | {"capsule": {...}}]}`` or the
    shorthand of one box on the table ``{"name", "x_m": [x0, x1], "y_m": [y0, y1], "height_m": h}``.
    An optional ``"start": {"x", "y", "z", "roll", "yaw"}`` is the base pose of the experiment
    (m, rad; roll and yaw default 0).

    Raises:
        ValueError: naming ``where`` (the file and key) and the malformed entry.
    """

    def floats(obj: dict, key: str, n: int, at: str) -> tuple[float, ...]:
        v = obj.get(key)
        if not (
            isinstance(v, list) and len(v) == n and all(isinstance(x, (int, float)) for x in v)
        ):
            raise ValueError(f"{at}: {key!r} must be a list of {n} numbers, got {v!r}")
        return tuple(float(x) for x in v)

    def number(obj: dict, key: str, at: str, default: float | None = None) -> float:
        v = obj.get(key, default)
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise ValueError(f"{at}: {key!r} must be a number, got {v!r}")
        return float(v)

    if not isinstance(data, dict) or not isinstance(data.get("objects"), list):
        raise ValueError(f"{where}: a scene needs a list 'objects'")
    objects = []
    for i, o in enumerate(data["objects"]):
        at = f"{where}.objects[{i}]"
        if not isinstance(o, dict) or not isinstance(o.get("name"), str):
            raise ValueError(f"{at}: an object needs a text 'name'")
        if "parts" in o:
            parts: list[Part] = []
            for j, p in enumerate(o["parts"]):
                pat = f"{at}.parts[{j}]"
                if isinstance(p, dict) and set(p) == {"box"}:
                    b = p["box"]
                    parts.append(
                        BoxPart(
                            floats(b, "center_xy", 2, pat),
                            floats(b, "size", 3, pat),
                            number(b, "z0", pat, 0.0),
                        )
                    )
                elif isinstance(p, dict) and set(p) == {"capsule"}:
                    c = p["capsule"]
                    parts.append(
                        CapsulePart(
                            floats(c, "start", 2, pat),
                            floats(c, "end", 2, pat),
                            number(c, "radius", pat),
                            number(c, "z", pat),
                        )
                    )
                else:
                    raise ValueError(
                        f"{pat}: expected {{'box': ...}} or {{'capsule': ...}}, got {p!r}"
                    )
        else:
            (x0, x1), (y0, y1) = floats(o, "x_m", 2, at), floats(o, "y_m", 2, at)
            h = number(o, "height_m", at)
            if not (x0 < x1 and y0 < y1 and h > 0):
                raise ValueError(f"{at}: need x0 < x1, y0 < y1 and height_m > 0, got {o!r}")
            parts = [BoxPart(((x0 + x1) / 2, (y0 + y1) / 2), (x1 - x0, y1 - y0, h))]
        objects.append(SceneObject(o["name"], tuple(parts)))
    start = BasePose(0.0, 0.0, 0.0)
    if "start" in data:
        pose, at = data["start"], f"{where}.start"
        if not isinstance(pose, dict) or not {"x", "y", "z"} <= set(pose) <= {
            "x",
            "y",
            "z",
            "roll",
            "yaw",
        }:
            raise ValueError(f"{at}: expected {{'x', 'y', 'z'[, 'roll', 'yaw']}}, got {pose!r}")
        start = BasePose(*(number(pose, k, at, 0.0) for k in ("x", "y", "z", "roll", "yaw")))
    return Scene(name, tuple(objects), start, description=str(data.get("description", "")))
