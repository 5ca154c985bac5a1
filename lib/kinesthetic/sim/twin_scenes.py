"""Predicted drag and raster errors of the physics twin over a declared scene, before the robot moves.

The twin (:mod:`kinesthetic.sim.twin`) is dragged over a scene of the dataset's setup.json
(``scenes``, :mod:`kinesthetic.io.scenes`) as the robot would drag the finger: the base at the
scene's start pose, the reference tracked from rest, then the base swept along +x at
``speed_m_s`` (0.01 m/s, §7.5.2) from ``sweep_start_s`` over ``length_m``; a raster repeats the
pass at several across positions y (§7.6: half the finger's width apart). All passes are one
batch of :func:`kinesthetic.sim.twin_montecarlo.simulate_twin_runs`, noise-free: the predicted
error trace e(t) = r − y of each pass, the twin's touch truth, and where the threshold T would
fire (|e| > T after the sweep starts). The finger curls in its vertical plane, so a pass sees
only the band of the scene within its radius of its y: passes whose bands every part either
spans (a box across the whole band) or misses meet the same scene and are simulated once
(:func:`same_passes`).

The controller is the dataset's on-board controller as a plain :class:`DiscreteController`:
for a ``save_freeze_restore`` entry its inner controller, which is what acts until the first
alarm; after it the robot's controller freezes, so samples over T past a pass's first alarm
are what the unfrozen loop would show (the first alarm is the prediction to compare with).

Dissertation: §7.5.2–7.5.4 (the drag and its threshold), §7.6 (raster scans, Fig. 7.9).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import fields, replace
from typing import Any

import numpy as np
import pandas as pd

from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore, from_entry
from kinesthetic.io.scenes import BoxPart, Scene
from kinesthetic.sim.plants.soft_finger import SoftFingerPhysics
from kinesthetic.sim.twin_montecarlo import Sweep, TwinRuns, simulate_twin_runs
from kinesthetic.touch.mapping import raster_passes
from kinesthetic.touch.references import REFERENCE_CLASSES, LeadIn, make_reference

__all__ = ["reference_trace", "raster_y", "same_passes", "predict_scene", "predict_declared"]

#: sideways play of the finger [m] beside its radius (the wrist's roll servo holds it upright)
BAND_MARGIN_M = 0.002


def reference_trace(entry: Mapping, name: str, h_s: float, n: int) -> np.ndarray:
    """r(k), k < n, of a setup.json ``references`` entry (``kind``, default its name;
    ``lead_in_s``; the kind's parameters; other keys, e.g. ``pressure_kpa``, are notes)."""
    kind = entry.get("kind", name)
    if kind not in REFERENCE_CLASSES:
        raise ValueError(
            f"setup.json references.{name}: unknown kind {kind!r}; "
            f"expected one of {sorted(REFERENCE_CLASSES)}"
        )
    accepted = inspect.signature(REFERENCE_CLASSES[kind]).parameters
    ref = make_reference(kind, **{k: v for k, v in entry.items() if k in accepted})
    lead = float(entry.get("lead_in_s", 0.0))
    ref = LeadIn(ref, 0.0, lead) if lead else ref
    return np.array([ref.value(k * h_s) for k in range(n)])


def raster_y(scene: Scene, step_m: float | None) -> np.ndarray:
    """The passes' across positions: the scene's start y (a drag, ``step_m`` None) or a raster
    over the objects' y extent and one step beyond each side, ``step_m`` apart
    (:func:`kinesthetic.touch.mapping.raster_passes`)."""
    if step_m is None or not scene.objects:
        return np.array([scene.start.y])
    ys = np.array([o.footprint[2:] for o in scene.objects])
    p = raster_passes(0.0, 1.0, (float(ys.min()) - step_m, float(ys.max()) + step_m), step_m)
    return p["y0_m"].to_numpy(dtype=float)


def same_passes(scene: Scene, ys: Sequence[float], half_width_m: float) -> np.ndarray:
    """For each pass at across position y (the finger's band y ± ``half_width_m``), the first
    pass that meets the same scene: one whose band every part spans as well (a box whose y
    extent holds both bands) or misses as well; a pass whose band a part cuts is its own."""
    keys: list = []
    for y in ys:
        lo, hi = y - half_width_m, y + half_width_m
        key = []
        for obj in scene.objects:
            for part in obj.parts:
                y0, y1 = part.bounds()[2:]
                spans = isinstance(part, BoxPart) and y0 < lo and hi < y1
                misses = hi < y0 or y1 < lo
                key.append("spans" if spans else "misses" if misses else None)
        keys.append(tuple(key) if None not in key else ("own", len(keys)))
    return np.array([keys.index(k) for k in keys])


def _plain(controller: DiscreteController | SaveFreezeRestore) -> DiscreteController:
    return controller.inner if isinstance(controller, SaveFreezeRestore) else controller


def predict_scene(
    twin: dict[str, Any],
    controller_entry: Mapping,
    reference: Mapping,
    threshold: float,
    scene: Scene,
    *,
    reference_name: str = "reference",
    sweep_start_s: float = 12.0,
    length_m: float | None = None,
    speed_m_s: float = 0.01,
    raster_step_m: float | None = None,
    nthread: int | None = None,
) -> dict[str, Any]:
    """Drag (or raster) the noise-free twin over ``scene``; predict its errors and alarms.

    Args:
        twin: a twin.json's content (:func:`kinesthetic.sim.twin.read_twin`).
        controller_entry: a setup.json ``controllers`` entry (h_s = the twin's).
        reference: a setup.json ``references`` entry (see :func:`reference_trace`).
        threshold: T, in the reading's unit (|e| > T fires).
        scene: the declared scene (:meth:`kinesthetic.io.Setup.scene`).
        reference_name: the entry's name (its kind when it has no ``kind``).
        sweep_start_s: when the base starts moving [s] (after the lead-in and settling).
        length_m: sweep length (default: from the start past the farthest object by the
            finger's length plus 0.03 m: the finger trails behind the base).
        speed_m_s: sweep speed [m/s].
        raster_step_m: None: one pass at the start's y; else passes this far apart.
        nthread: rollout threads.
    Returns:
        ``runs`` (:class:`~kinesthetic.sim.twin_montecarlo.TwinRuns`, one row per pass),
        ``y_m`` (the passes' across positions), ``passes`` (a DataFrame per pass: y, the first
        touch and the first alarm after the sweep starts — time, base x —, samples touching,
        samples over T, largest |e|), ``threshold``, ``sweep``.
    Raises:
        ValueError: a bad reference or controller entry, a non-positive threshold or speed, a
            sweep that leaves the workspace.
    """
    if not (threshold > 0 and math.isfinite(threshold)):
        raise ValueError(f"threshold={threshold!r}: expected a positive threshold")
    if not speed_m_s > 0:
        raise ValueError(f"speed_m_s={speed_m_s!r}: expected a positive speed in m/s")
    h = float(twin["h_s"])
    ctrl = _plain(from_entry(dict(controller_entry)))
    if length_m is None:
        far = max((o.footprint[1] for o in scene.objects), default=scene.start.x)
        length_m = far - scene.start.x + twin["physics"].get("length_m", 0.08) + 0.03
    sweep = Sweep(sweep_start_s, float(length_m), speed_m_s)
    duration = sweep_start_s + length_m / speed_m_s + speed_m_s / sweep.accel_m_s2 + 1.0
    n = int(round(duration / h)) + 1
    ref = reference_trace(reference, reference_name, h, n)
    ys = raster_y(scene, raster_step_m)
    st = scene.start
    starts = np.column_stack([np.full(ys.size, st.x), ys, np.full(ys.size, st.z)])
    radius = float(twin["physics"].get("radius_m", SoftFingerPhysics.radius_m))
    first = same_passes(scene, ys, radius + BAND_MARGIN_M)
    own = np.unique(first)
    once = simulate_twin_runs(
        twin,
        ctrl,
        ref,
        np.zeros(own.size, int),
        scene=scene,
        starts=starts[own],
        sweep=sweep,
        noise=False,
        nthread=nthread,
    )
    rows = np.searchsorted(own, first)  # each pass's simulated run
    runs = replace(
        once,
        **{f.name: getattr(once, f.name)[rows] for f in fields(once) if f.name != "t_s"},
    )
    return {
        "runs": runs,
        "y_m": ys,
        "passes": _passes(runs, ys, threshold, sweep_start_s),
        "threshold": float(threshold),
        "sweep": sweep,
    }


def _first(mask: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.where(mask.any(axis=1), values[np.arange(mask.shape[0]), mask.argmax(axis=1)], np.nan)


def _passes(runs: TwinRuns, ys: Sequence[float], T: float, t0: float) -> pd.DataFrame:
    watch = runs.t_s[None, :] > t0
    over = (np.abs(runs.error) > T) & watch
    touch = runs.touched & watch
    t = np.broadcast_to(runs.t_s, runs.error.shape)
    return pd.DataFrame(
        {
            "y_m": ys,
            "first_touch_s": _first(touch, t),
            "first_touch_base_x_m": _first(touch, runs.base_x),
            "first_alarm_s": _first(over, t),
            "first_alarm_base_x_m": _first(over, runs.base_x),
            "touch_samples": touch.sum(axis=1),
            "samples_over_T": over.sum(axis=1),
            "largest_abs_error": np.abs(np.where(watch, runs.error, 0.0)).max(axis=1),
        }
    )


def predict_declared(
    twin: dict[str, Any],
    setup,
    names: Sequence[str] | None = None,
    *,
    raster_step_m: float | None = None,
    settle_s: float = 4.0,
    nthread: int | None = None,
) -> dict[str, dict[str, Any]]:
    """:func:`predict_scene` over the scenes a :class:`kinesthetic.io.Setup` declares, with its
    default controller and its first reference whose kind has a threshold; the sweep starts
    ``settle_s`` after the reference's lead-in.

    Raises:
        KeyError: naming setup.json and what it lacks (scenes, controllers, a reference kind
            with a threshold) or an undeclared scene name.
    """
    where = setup.path or "setup.json"
    pairs = [
        (name, e, setup.thresholds[e.get("kind", name)])
        for name, e in setup.references.items()
        if e.get("kind", name) in setup.thresholds
    ]
    missing = [
        k for k, ok in (("scenes", setup.scenes), ("controllers", setup.controllers)) if not ok
    ]
    if missing or not pairs:
        raise KeyError(
            f"{where}: predicting drags needs {missing or ['a reference kind with a threshold']}"
        )
    ref_name, entry, T = pairs[0]
    start = float(entry.get("lead_in_s", 0.0)) + settle_s
    return {
        name: predict_scene(
            twin,
            setup.controller_entry(),
            entry,
            T,
            setup.scene(name),
            reference_name=ref_name,
            sweep_start_s=start,
            raster_step_m=raster_step_m,
            nthread=nthread,
        )  # fmt: skip
        for name in (names if names is not None else list(setup.scenes))
    }
