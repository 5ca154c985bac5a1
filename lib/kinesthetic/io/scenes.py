"""Scenes as data: objects on a table, their true footprints and heights (pure geometry).

Every object is a set of primitive parts (boxes and capsules lying flat) with an object name;
a dataset declares its scenes in setup.json (``scenes``, :func:`scene_from_dict`), and the
shipped scenes of the dissertation are built in :mod:`kinesthetic.sim.scenes`.
:class:`kinesthetic.sim.plants.mujoco_finger.MujocoFinger` turns the parts into MJCF geoms; the
notebooks use the same definitions as ground truth (footprint rectangles, heights, a height map
on a grid) without importing MuJoCo. The table is the plane z = 0; x, y, z in m, world frame.

Dissertation: §6.4.3, §6.5, §7.5.3–7.6 (the scenes of the contact tasks and maps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
