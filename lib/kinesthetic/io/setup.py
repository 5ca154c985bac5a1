"""A dataset's ``setup.json``: what a notebook must know about the experiment besides the logs.

The on-board controller (structure, gains, zeros, h, limits, anti-windup), the touch
thresholds per reference kind, the references, units and sample time, the actuator's limits,
optionally the scene's ground truth, and whether the dataset reproduces a dissertation chapter
(``reproduces``: then the notebooks compare with the published numbers; otherwise they
summarise the finger). A folder without the file is a dataset that declares nothing: every
field is empty and the notebooks skip what needs it, saying so.

File format (every key optional)::

    {"schema": 1, "description": "...", "simulated": true, "reproduces": "ch5" | null,
     "units": {"y": "kOhm", "p": "kPa"}, "h_s": 0.2,
     "contact_sign": 1 | -1 | "rising" | "falling",
     "actuator": {"p_min": 0, "p_max": 50},
     "controllers": {"<label>": {"num": [...], "den": [...], "h_s": 0.2, "limits": [0, 50],
                                 "antiwindup": "clamp" | "none" | "save_freeze_restore",
                                 "save_below": 0.25, "hold": "last" | "saved", "description": "..."}},
     "default_controller": "<label>",
     "thresholds": {"<reference kind>": 33.0},
     "references": {"<name>": {...}},
     "scenes": {"<scene>": {"frame": "base", "objects": [...]}},   # kinesthetic.io.scenes.scene_from_dict
     "kinematics": {"model": "constant_curvature", "length_m": 0.08, "y_flat": -298.7,
                    "curvature_per_unit": 0.011255, "radius_m": 0.008,
                    "mount": {"origin_m": [0, 0, 0], "pitch_deg": 30, "heading_deg": 0,
                              "curl": "down" | "side" | "up"}},
     "extra": {...}}

``kinematics`` (optional) places the finger in the world so that a map can be drawn where the
finger touched (:mod:`kinesthetic.touch.kinematics`): the curvature [1/m] is
κ = curvature_per_unit · (y − y_flat) with y the reading in ``units.y``; the finger is a
constant-curvature arc of ``length_m`` from its root = logged base position (runs.csv x_m, y_m,
z_m) + ``mount.origin_m`` (world frame); its initial tangent points along ``heading_deg``
(0 = +x, about +z), ``pitch_deg`` below the horizontal, and it curls in the plane ``curl``
(down: the vertical plane through the tangent, toward −z; side, up: turned about the tangent as
``kinesthetic.sim.plants.mujoco_finger.CURLS``). ``mount`` keys default to 0 / "down";
``radius_m`` (the finger's radius about the arc, optional, default 0) is an addition to the
schema agreed between the helpers (backward compatible).

Controllers are z-polynomials, highest power first: exactly the arguments of
:class:`kinesthetic.control.controllers.DiscreteController`; :func:`kinesthetic.control.controllers.from_entry`
builds one (the data contract imports no control code).

Dissertation: §5.3.1 (Eq. 5.7), §6.4 (Eq. 6.14), §7.5 (Eq. 7.13–7.14) — the controllers and
thresholds each chapter's experiments ran with.
"""

from __future__ import annotations

import difflib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from kinesthetic.io._validate import REFERENCE_KINDS, DataError
from kinesthetic.io.scenes import Scene, scene_from_dict
from kinesthetic.paths import input_dir

__all__ = [
    "Setup",
    "Kinematics",
    "kinematics_from_dict",
    "load_setup",
    "SETUP_FILE",
    "CHAPTERS",
    "ANTIWINDUP",
    "KINEMATIC_MODELS",
    "CURL_NAMES",
]

SETUP_FILE = "setup.json"
CHAPTERS = ("ch4", "ch5", "ch6", "ch7")  #: values of ``reproduces``
ANTIWINDUP = ("clamp", "none", "save_freeze_restore")
_KEYS = {
    "schema",
    "description",
    "simulated",
    "reproduces",
    "contact_sign",
    "units",
    "h_s",
    "actuator",
    "controllers",
    "default_controller",
    "thresholds",
    "references",
    "scenes",
    "kinematics",
    "extra",
}
KINEMATIC_MODELS = ("constant_curvature",)  #: values of ``kinematics.model``
CURL_NAMES = ("down", "side", "up")  #: values of ``kinematics.mount.curl``
_KINEMATICS_KEYS = ("model", "length_m", "y_flat", "curvature_per_unit", "radius_m", "mount")
_MOUNT_KEYS = ("origin_m", "pitch_deg", "heading_deg", "curl")
UNIT_KEYS = ("y", "p", "t")  #: keys of ``units``: output, input, time (time only "s")
_SCENE_KEYS = ("frame", "description", "start", "objects")
_START_KEYS = ("x", "y", "z", "roll", "yaw")
_OBJECT_KEYS = ("name", "parts", "x_m", "y_m", "height_m")
_CONTROLLER_KEYS = {
    "num",
    "den",
    "h_s",
    "limits",
    "antiwindup",
    "save_below",
    "hold",
    "description",
}


@dataclass(frozen=True)
class Kinematics:
    """The finger's geometry from setup.json ``kinematics`` (module docstring; §5.2, §7.5.2).

    Attributes:
        length_m: arc length of the finger [m], > 0.
        y_flat: the reading of the straight finger (κ = 0) [units.y].
        curvature_per_unit: dκ/dy [1/m per units.y], non-zero (negative for a falling sensor).
        origin_m: finger root relative to the logged base position, world frame [m].
        pitch_deg: initial tangent below the horizontal [deg].
        heading_deg: initial tangent's direction about +z, 0 = +x [deg].
        curl: bending plane, one of :data:`CURL_NAMES`.
        model: "constant_curvature".
        radius_m: the finger's radius about its centre line [m], ≥ 0 (optional, default 0: the
            arc is the centre line; used where a surface meets an object first).
    """

    length_m: float
    y_flat: float
    curvature_per_unit: float
    origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pitch_deg: float = 0.0
    heading_deg: float = 0.0
    curl: str = "down"
    model: str = "constant_curvature"
    radius_m: float = 0.0

    def curvature(self, y):
        """κ [1/m] of reading(s) ``y`` (the block's linear relation; arrays broadcast)."""
        return self.curvature_per_unit * (y - self.y_flat)

    def to_dict(self) -> dict:
        """The JSON block this was read from (canonical key order; ``radius_m`` only when > 0)."""
        return {
            "model": self.model,
            "length_m": self.length_m,
            "y_flat": self.y_flat,
            "curvature_per_unit": self.curvature_per_unit,
            **({"radius_m": self.radius_m} if self.radius_m > 0 else {}),
            "mount": {
                "origin_m": list(self.origin_m),
                "pitch_deg": self.pitch_deg,
                "heading_deg": self.heading_deg,
                "curl": self.curl,
            },
        }


@dataclass(frozen=True)
class Setup:
    """The validated content of a dataset's setup.json (empty fields when not declared).

    Attributes:
        path: the file read (None when the folder has none).
        reproduces: the dissertation chapter the dataset reproduces, or None ("your finger").
        contact_sign: +1 when the reading rises as the finger curls (more pressure), -1 when it
            falls; None when not declared (the chain derives it, ``kinesthetic.io.contact_sign``).
        controllers: label → controller entry (validated dict, see the module docstring).
        thresholds: reference kind → touch threshold (signal unit).
        scenes: scene name → ground-truth entry.
        kinematics: the finger's geometry (:class:`Kinematics`), or None when not declared.
    """

    path: Path | None = None
    schema: int = 1
    description: str = ""
    simulated: bool | None = None
    reproduces: str | None = None
    contact_sign: int | None = None
    units: dict = field(default_factory=dict)
    h_s: float | None = None
    actuator: dict | None = None
    controllers: dict = field(default_factory=dict)
    default_controller: str | None = None
    thresholds: dict = field(default_factory=dict)
    references: dict = field(default_factory=dict)
    scenes: dict = field(default_factory=dict)
    kinematics: Kinematics | None = None
    extra: dict = field(default_factory=dict)

    @property
    def is_reproduction(self) -> bool:
        """True when the dataset declares the dissertation chapter it reproduces."""
        return self.reproduces is not None

    @property
    def actuator_limits(self) -> tuple[float, float] | None:
        """(p_min, p_max) of the actuator, or None when not declared."""
        return None if self.actuator is None else (self.actuator["p_min"], self.actuator["p_max"])

    @property
    def has_truth(self) -> bool:
        """True when the setup holds the ground truth of at least one scene."""
        return bool(self.scenes)

    def _where(self, key: str) -> str:
        return f"{self.path or SETUP_FILE}: {key}"

    def controller_entry(self, label: str | None = None) -> dict:
        """The controller entry ``label`` (default: the declared default, or the only one);
        :func:`kinesthetic.control.controllers.from_entry` builds the controller from it.

        Raises:
            KeyError: no such controller, listing the declared ones.
        """
        if label is None:
            label = self.default_controller or (
                next(iter(self.controllers)) if len(self.controllers) == 1 else None
            )
        if label not in self.controllers:
            raise KeyError(
                f"{self._where('controllers')}: no controller {label!r}; declared: {list(self.controllers)}"
            )
        return self.controllers[label]

    def threshold(self, reference_kind: str) -> float:
        """The touch threshold declared for ``reference_kind``.

        Raises:
            KeyError: naming the file, the kind and the declared kinds.
        """
        if reference_kind not in self.thresholds:
            raise KeyError(
                f"{self._where('thresholds')}: no threshold for reference kind {reference_kind!r}; "
                f"declared: {list(self.thresholds)}"
            )
        return self.thresholds[reference_kind]

    def scene(self, name: str) -> Scene:
        """The ground-truth scene ``name`` (KeyError listing the declared scenes)."""
        if name not in self.scenes:
            raise KeyError(
                f"{self._where('scenes')}: no scene {name!r}; declared: {list(self.scenes)}"
            )
        return scene_from_dict(name, self.scenes[name], self._where(f"scenes.{name}"))


def _number(v, where: str, positive: bool = False) -> float:
    if (
        isinstance(v, bool)
        or not isinstance(v, (int, float))
        or not math.isfinite(v)
        or (positive and v <= 0)
    ):
        raise DataError(
            f"{where}: expected a {'positive ' if positive else ''}finite number, got {v!r}"
        )
    return float(v)


SIGN_NAMES = {"rising": 1, "falling": -1}  #: accepted words for ``contact_sign``


def _sign(v, where: str) -> int:
    if isinstance(v, str) and v in SIGN_NAMES:
        return SIGN_NAMES[v]
    if not isinstance(v, bool) and isinstance(v, (int, float)) and v in (1, -1):
        return int(v)
    raise DataError(f"{where}: expected 1, -1, 'rising' or 'falling', got {v!r}")


def _known(keys, accepted, where: str, what: str = "key") -> None:
    """DataError on the first key outside ``accepted``, with the closest accepted one."""
    for key in keys:
        if key not in accepted:
            close = difflib.get_close_matches(str(key), [str(a) for a in accepted], n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise DataError(
                f"{where}: unknown {what} {key!r}{hint}; accepted: {', '.join(map(str, accepted))}"
            )


def _units(v, where: str) -> dict:
    units = _mapping(v, where)
    _known(units, UNIT_KEYS, where)
    for key, text in units.items():
        if not isinstance(text, str) or not text.strip():
            raise DataError(f"{where}.{key}: expected a unit name (text), got {text!r}")
    if units.get("t", "s") != "s":
        raise DataError(
            f"{where}.t: {units['t']!r}; the logs' time column t_s is in seconds (convert a "
            "millisecond column by dividing it by 1000, and declare 's' or leave 't' out)"
        )
    return units


def _scene_keys(name: str, entry, where: str) -> None:
    if not isinstance(entry, dict):
        return  # scene_from_dict names the malformed entry
    _known(entry, _SCENE_KEYS, where)
    if isinstance(entry.get("start"), dict):
        _known(entry["start"], _START_KEYS, f"{where}.start")
    for i, obj in enumerate(entry.get("objects") or []):
        if isinstance(obj, dict):
            _known(obj, _OBJECT_KEYS, f"{where}.objects[{i}]")


def _mapping(v, where: str) -> dict:
    if not isinstance(v, dict):
        raise DataError(f"{where}: expected a JSON object, got {type(v).__name__}")
    return v


def _controller(entry, where: str) -> dict:
    entry = _mapping(entry, where)
    _known(entry, sorted(_CONTROLLER_KEYS), where)
    for key in ("num", "den", "h_s"):
        if key not in entry:
            raise DataError(f"{where}: missing {key!r}")
    out = dict(entry)
    for key in ("num", "den"):
        if not isinstance(entry[key], list) or not entry[key]:
            raise DataError(f"{where}.{key}: expected a non-empty list of numbers")
        out[key] = [_number(x, f"{where}.{key}") for x in entry[key]]
    out["h_s"] = _number(entry["h_s"], f"{where}.h_s", positive=True)
    if "limits" in entry:
        lim = entry["limits"]
        if not (isinstance(lim, list) and len(lim) == 2):
            raise DataError(f"{where}.limits: expected [low, high]")
        out["limits"] = [_number(x, f"{where}.limits") for x in lim]
        if not out["limits"][0] < out["limits"][1]:
            raise DataError(f"{where}.limits: low {lim[0]} must be < high {lim[1]}")
    aw = entry.get("antiwindup", "clamp")
    if aw not in ANTIWINDUP:
        raise DataError(f"{where}.antiwindup: {aw!r} is not one of {list(ANTIWINDUP)}")
    out["antiwindup"] = aw
    if entry.get("hold", "last") not in ("last", "saved"):
        raise DataError(f"{where}.hold: {entry['hold']!r} is not 'last' or 'saved'")
    if "save_below" in entry:
        out["save_below"] = _number(entry["save_below"], f"{where}.save_below", positive=True)
    num, den = [x for x in out["num"]], [x for x in out["den"]]
    while len(den) > 1 and den[0] == 0:
        den.pop(0)
    while len(num) > 1 and num[0] == 0:
        num.pop(0)
    if den[0] == 0 or len(num) > len(den):
        raise DataError(
            f"{where}: D(z) = num/den must be proper with a non-zero den (num {out['num']}, den {out['den']})"
        )
    return out


def kinematics_from_dict(v, where: str) -> Kinematics:
    """Validate a ``kinematics`` block (module docstring); DataError naming ``where`` and the key."""
    block = _mapping(v, where)
    _known(block, _KINEMATICS_KEYS, where)
    model = block.get("model", "constant_curvature")
    if model not in KINEMATIC_MODELS:
        raise DataError(f"{where}.model: {model!r} is not one of {list(KINEMATIC_MODELS)}")
    for key in ("length_m", "y_flat", "curvature_per_unit"):
        if key not in block:
            raise DataError(f"{where}: missing {key!r}")
    kw: dict = {
        "model": model,
        "length_m": _number(block["length_m"], f"{where}.length_m", positive=True),
        "y_flat": _number(block["y_flat"], f"{where}.y_flat"),
        "curvature_per_unit": _number(block["curvature_per_unit"], f"{where}.curvature_per_unit"),
    }
    if "radius_m" in block:
        kw["radius_m"] = _number(block["radius_m"], f"{where}.radius_m")
        if kw["radius_m"] < 0:
            raise DataError(
                f"{where}.radius_m: expected a finite number ≥ 0, got {block['radius_m']!r}"
            )
    if kw["curvature_per_unit"] == 0:
        raise DataError(f"{where}.curvature_per_unit: must be non-zero (the reading gives κ)")
    mount = _mapping(block.get("mount", {}), f"{where}.mount")
    _known(mount, _MOUNT_KEYS, f"{where}.mount")
    if "origin_m" in mount:
        o = mount["origin_m"]
        if not (isinstance(o, list) and len(o) == 3):
            raise DataError(f"{where}.mount.origin_m: expected [x, y, z] in m, got {o!r}")
        kw["origin_m"] = tuple(_number(c, f"{where}.mount.origin_m") for c in o)
    for key in ("pitch_deg", "heading_deg"):
        if key in mount:
            kw[key] = _number(mount[key], f"{where}.mount.{key}")
    if "curl" in mount:
        if mount["curl"] not in CURL_NAMES:
            raise DataError(
                f"{where}.mount.curl: {mount['curl']!r} is not one of {list(CURL_NAMES)}"
            )
        kw["curl"] = mount["curl"]
    return Kinematics(**kw)


def load_setup(raw_dir: str | os.PathLike) -> Setup:
    """Read and validate ``<raw_dir>/setup.json`` (an empty :class:`Setup` when there is none).

    Raises:
        FileNotFoundError: raw_dir does not exist (names the parameter).
        DataError: invalid JSON, an unknown key — at the top level or inside ``controllers``,
            ``thresholds`` (keys are reference kinds), ``scenes`` or ``units`` (``y``, ``p``, ``t``),
            named with the closest accepted one and the accepted names —, a value of the wrong
            type, a controller that is not a proper D(z), an unknown anti-windup variant or
            chapter, a malformed scene, a malformed ``kinematics`` block.
    """
    path = input_dir(raw_dir) / SETUP_FILE
    if not path.is_file():
        return Setup()
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise DataError(
            f"{path}: not UTF-8 text ({exc.reason} at position {exc.start}); save it as UTF-8"
        ) from None
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: not valid JSON ({exc})") from None
    data = _mapping(data, str(path))
    _known(data, sorted(_KEYS), str(path))
    at = f"{path}:"
    kw: dict = {"path": path}
    if data.get("schema", 1) != 1:
        raise DataError(f"{at} schema {data['schema']!r} is not supported (expected 1)")
    for key, kind in (("description", str), ("simulated", bool)):
        if key in data and not isinstance(data[key], kind):
            raise DataError(f"{at} {key}: expected {kind.__name__}, got {data[key]!r}")
        if key in data:
            kw[key] = data[key]
    if data.get("reproduces") is not None:
        if data["reproduces"] not in CHAPTERS:
            raise DataError(
                f"{at} reproduces: {data['reproduces']!r} is not one of {list(CHAPTERS)} (or null)"
            )
        kw["reproduces"] = data["reproduces"]
    if data.get("contact_sign") is not None:
        kw["contact_sign"] = _sign(data["contact_sign"], f"{at} contact_sign")
    for key in ("references", "extra"):
        if key in data:
            kw[key] = _mapping(data[key], f"{at} {key}")
    if "units" in data:
        kw["units"] = _units(data["units"], f"{at} units")
    if data.get("h_s") is not None:
        kw["h_s"] = _number(data["h_s"], f"{at} h_s", positive=True)
    if data.get("actuator") is not None:
        act = _mapping(data["actuator"], f"{at} actuator")
        if set(act) != {"p_min", "p_max"}:
            raise DataError(
                f"{at} actuator: expected exactly the keys 'p_min' and 'p_max', got {sorted(act)}"
            )
        lo, hi = (
            _number(act["p_min"], f"{at} actuator.p_min"),
            _number(act["p_max"], f"{at} actuator.p_max"),
        )
        if not lo < hi:
            raise DataError(f"{at} actuator: p_min {lo} must be < p_max {hi}")
        kw["actuator"] = {"p_min": lo, "p_max": hi}
    ctrls = _mapping(data.get("controllers", {}), f"{at} controllers")
    kw["controllers"] = {str(k): _controller(v, f"{at} controllers.{k}") for k, v in ctrls.items()}
    if data.get("default_controller") is not None:
        if data["default_controller"] not in kw["controllers"]:
            raise DataError(
                f"{at} default_controller: {data['default_controller']!r} is not among the "
                f"controllers {list(kw['controllers'])}"
            )
        kw["default_controller"] = data["default_controller"]
    th = _mapping(data.get("thresholds", {}), f"{at} thresholds")
    _known(th, REFERENCE_KINDS, f"{at} thresholds", "reference kind")
    kw["thresholds"] = {
        str(k): _number(v, f"{at} thresholds.{k}", positive=True) for k, v in th.items()
    }
    scenes = _mapping(data.get("scenes", {}), f"{at} scenes")
    for name, entry in scenes.items():
        _scene_keys(name, entry, f"{at} scenes.{name}")
        try:
            scene_from_dict(name, entry, f"{at} scenes.{name}")
        except ValueError as exc:
            raise DataError(str(exc)) from None
    kw["scenes"] = scenes
    if data.get("kinematics") is not None:
        kw["kinematics"] = kinematics_from_dict(data["kinematics"], f"{at} kinematics")
    return Setup(**kw)
