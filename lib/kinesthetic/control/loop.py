"""The closed-loop runner: plant + controller + reference (+ detector, switch, base path) → log.

One loop for every chapter. The loop runs at the plant's sample time (the controller's ``dt``
must equal ``plant.dt``); the plant simulates its own dynamics between samples. For the
continuous-time loops of Ch. 4 the same runner is used with a fine fixed step (e.g. 1 ms) and a
controller discretised at that step — notebook 02 shows the result does not depend on it.

Per sample k (t_k = k·dt), in this order:
    1. y(k): the measurement (``plant.reset()`` at k = 0, else the last ``plant.step``), or,
       after a :class:`Switch` with ``output`` set, ``plant.truth[output]``;
    2. r(k) = reference.value(t_k); error e(k) = r(k) − y(k)   (sign: reference minus measurement);
    3. touch(k) = detector.update(e(k)) (False without a detector);
    4. u(k) = controller.step(e(k)) (``controller.step(e, contact=touch)`` if the controller has
       ``uses_contact``, e.g. :class:`kinesthetic.control.controllers.SaveFreezeRestore`);
    5. the row for k is logged; on the first sample with touch(k) true the loop calls
       ``reference.on_touch(t_k, y(k))`` if the reference has it, and activates the ``switcher``
       (new controller reset bumplessly to u(k), new reference, new output) — both take effect
       from sample k + 1;
    6. if ``base_path``: ``plant.set_base(**base_path(t_{k+1}))``; then y(k+1) = plant.step(u(k)).

Log columns (one row per sample):
    t_s (s), ref, y, error (= ref − y, the sensor's unit), p_cmd_<unit>, p_meas_<unit>
    (unit = plant.pressure_unit; plain ``p_cmd``/``p_meas`` when it is ""; p_meas is the applied
    pressure at t_k), mode ("track" or the switched reference's/switch's mode), touch (bool),
    contact_truth (bool, plant.truth["contact"]), plus contact_force_n, x_m, y_m, z_m, roll_rad
    when plant.truth provides contact_force_n / base_xyz_m / base_roll_rad, plus any
    ``extra_truth`` keys.

Dissertation: Fig. 4.1, Fig. 5.5, Fig. 6.3, Fig. 7.5.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import brentq

__all__ = [
    "Switch",
    "run_loop",
    "static_pi_loop",
    "pressure_columns",
    "settling_time",
    "LOG_COLUMNS",
]

#: the columns every log has (pressure columns named by :func:`pressure_columns`)
LOG_COLUMNS = ["t_s", "ref", "y", "error", "p_cmd", "p_meas", "mode", "touch", "contact_truth"]


@dataclass
class Switch:
    """What the loop switches to at the touch sample (Ch. 4: curvature → force control).

    Attributes:
        controller: the controller active after the touch (reset to rest at the last command).
        reference: the reference tracked after the touch.
        output: the ``plant.truth`` key measured after the touch (Ch. 4: the contact sensor),
            or None to keep the plant's output.
        mode: the log's ``mode`` after the switch.
    """

    controller: Any
    reference: Any
    output: str | None = None
    mode: str = "switched"


def pressure_columns(unit: str) -> tuple[str, str]:
    """(p_cmd_<unit>, p_meas_<unit>), or ("p_cmd", "p_meas") for a dimensionless input."""
    return ("p_cmd", "p_meas") if not unit else (f"p_cmd_{unit}", f"p_meas_{unit}")


def _check_finite(value: float, what: str, k: int, t: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise FloatingPointError(
            f"run_loop: the plant returned {what}={value!r} at sample {k} (t = {t:.6g} s)"
        )
    return value


def run_loop(
    plant,
    controller,
    reference,
    *,
    duration_s: float,
    detector=None,
    switcher: Switch | None = None,
    base_path: Callable[[float], dict] | None = None,
    extra_truth: Sequence[str] = (),
    u0: float = 0.0,
    stop_on_touch: bool = False,
) -> pd.DataFrame:
    """Run the closed loop for ``duration_s`` seconds and return the log (see module docstring).

    Args:
        plant: follows :class:`kinesthetic.sim.plants.base.Plant`.
        controller: has ``dt``, ``reset(u0)``, ``step(error) -> command``.
        reference: has ``value(t)`` (and optionally ``on_touch(t, y)``, ``mode``, ``reset()``).
        duration_s: length of the run; samples t = 0, dt, …, round(duration_s/dt)·dt.
        detector: e.g. :class:`kinesthetic.touch.detection.ThresholdDetector` (reset at the start).
        switcher: a :class:`Switch` activated at the first touch sample.
        base_path: t → dict of base targets passed to ``plant.set_base(**target)`` each sample.
        extra_truth: further ``plant.truth`` keys to log as columns.
        u0: the controller's initial command (it rests there with zero error).
        stop_on_touch: end the log at the first touch sample (when only the touch time is
            wanted: the samples before it are those of the full run).
    Returns:
        pandas DataFrame, one row per sample.
    Raises:
        ValueError: controller.dt ≠ plant.dt, or duration_s ≤ 0.
        FloatingPointError: the plant returned NaN/inf (names the sample).

    Dissertation: Fig. 4.1, Fig. 5.5, Fig. 6.3, Fig. 7.5.
    """
    if not (duration_s > 0 and math.isfinite(duration_s)):
        raise ValueError(f"run_loop(duration_s={duration_s!r}): expected a positive duration in s")
    dt = float(plant.dt)
    for name, ctrl in (
        ("controller", controller),
        ("switcher.controller", getattr(switcher, "controller", None)),
    ):
        if ctrl is not None and not math.isclose(float(ctrl.dt), dt, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(
                f"run_loop: {name}.dt = {ctrl.dt} s does not match the plant's sample time plant.dt = {dt} s"
            )
    if base_path is not None and not hasattr(plant, "set_base"):
        raise ValueError("run_loop: base_path given but the plant has no set_base(**target) method")

    n = int(round(duration_s / dt)) + 1
    if hasattr(reference, "reset"):
        reference.reset()
    if detector is not None:
        detector.reset()
    controller.reset(u0)
    if base_path is not None:
        plant.set_base(**base_path(0.0))
    y_plant = _check_finite(plant.reset(), "y", 0, 0.0)

    active_ctrl, active_ref, output_key, switched = controller, reference, None, False
    touched = False
    cols: dict[str, list] = {c: [] for c in LOG_COLUMNS}
    optional: dict[str, list] = {}
    for k in range(n):
        t = k * dt
        truth = plant.truth
        y = y_plant if output_key is None else _check_finite(truth[output_key], output_key, k, t)
        r = float(active_ref.value(t))
        e = r - y
        touch = bool(detector.update(e)) if detector is not None else False
        if getattr(active_ctrl, "uses_contact", False):
            u = active_ctrl.step(e, contact=touch)
        else:
            u = active_ctrl.step(e)
        mode = switcher.mode if switched else getattr(active_ref, "mode", "track")
        for c, v in zip(
            LOG_COLUMNS,
            (t, r, y, e, u, float(truth["p_meas"]), mode, touch, bool(truth["contact"])),
        ):
            cols[c].append(v)
        _log_optional(optional, truth, extra_truth, k)

        if touch and not touched:
            touched = True
            if stop_on_touch:
                break
            if hasattr(active_ref, "on_touch"):
                active_ref.on_touch(t, y)
            if switcher is not None:
                switcher.controller.reset(u)
                active_ctrl, active_ref, output_key, switched = (
                    switcher.controller,
                    switcher.reference,
                    switcher.output,
                    True,
                )
        if k == n - 1:
            break
        if base_path is not None:
            plant.set_base(**base_path(t + dt))
        y_plant = _check_finite(plant.step(u), "y", k + 1, t + dt)

    p_cmd, p_meas = pressure_columns(getattr(plant, "pressure_unit", ""))
    df = pd.DataFrame(cols).rename(columns={"p_cmd": p_cmd, "p_meas": p_meas})
    for c, v in optional.items():
        df[c] = v + [math.nan] * (len(df) - len(v))
    df["touch"] = df["touch"].astype(bool)
    df["contact_truth"] = df["contact_truth"].astype(bool)
    return df


def _log_optional(optional: dict[str, list], truth: dict, extra: Sequence[str], k: int) -> None:
    values: dict[str, float] = {}
    if "contact_force_n" in truth:
        values["contact_force_n"] = float(truth["contact_force_n"])
    if "base_xyz_m" in truth:
        x, y, z = np.asarray(truth["base_xyz_m"], dtype=float)
        values.update(x_m=float(x), y_m=float(y), z_m=float(z))
    if "base_roll_rad" in truth:
        values["roll_rad"] = float(truth["base_roll_rad"])
    for key in extra:
        if key not in truth:
            raise KeyError(
                f"run_loop(extra_truth): plant.truth has no key {key!r}; has {sorted(truth)}"
            )
        values[key] = float(truth[key])
    for c, v in values.items():
        column = optional.get(c)
        if column is None:  # first value of this column: NaN for the k samples before it
            column = optional[c] = [math.nan] * k
        column.append(v)


def settling_time(
    t: Sequence[float],
    y: Sequence[float],
    band: float,
    *,
    t_from: float = 0.0,
    final_s: float = 1.0,
) -> float:
    """First time after which ``y`` stays within ±band of its final value (the mean over the last
    ``final_s`` seconds), searched from ``t_from`` on; NaN if it never settles before the end.

    Args:
        t: times in s; y: the signal; band: half-width of the settling band (y's unit, > 0).

    Dissertation: Fig. 4.9 (force step), §5.3.2 Fig. 5.7 (light/firm holds).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.size < 2:
        raise ValueError(
            "settling_time: t and y must be equal-length arrays with at least two samples"
        )
    if not band > 0:
        raise ValueError(f"settling_time(band={band!r}): expected a band > 0")
    final = float(np.mean(y[t >= t[-1] - final_s]))
    outside = np.flatnonzero((np.abs(y - final) > band) & (t >= t_from))
    if outside.size == 0:
        return float(t[np.searchsorted(t, t_from)])
    k = int(outside[-1]) + 1
    return float(t[k]) if k < t.size and t[-1] - t[k] >= final_s else math.nan


def static_pi_loop(
    relation: Callable[[float], float],
    Kt: float,
    zt: float,
    reference,
    *,
    dt: float,
    duration_s: float,
    u0: float = 0.0,
    u_min: float = 0.0,
    u_max: float = math.inf,
    t0: float = 0.0,
    mode: str = "force",
) -> pd.DataFrame:
    """The continuous PI loop Kt(s + zt)/s around a STATIC map y = relation(p), stepped at ``dt``.

    With a static plant the proportional path makes the loop algebraic (y depends on p at the
    same instant), so no explicit sampled loop reproduces it: with Kt·dΔR/dp ≈ 430 (Ch. 4) any
    one-sample delay is unstable. Each step therefore solves the algebraic loop exactly,
        p = clip(I + Kt·(r − relation(p)), u_min, u_max)   (brentq; relation increasing),
    logs e = r − relation(p), then integrates I ← I + dt·Kt·zt·e (forward Euler) only while the
    unclamped p is inside the limits (conditional-integration anti-windup). Written by hand: no
    library solves this algebraic loop.

    Args:
        relation: the increasing static map (e.g. Eq. 4.2's contact sensor).
        Kt, zt: PI gain and zero.
        reference: has value(t).
        dt, duration_s: step and length (s); t0: time of the first sample (to continue a log).
        u0: initial integrator state I (bumpless start from the current pressure).
        u_min, u_max: pressure limits.
    Returns:
        A log with the columns of :func:`run_loop` (pressure unit kPa; touch True, contact_truth True).

    Dissertation: §4.4.2, Eq. (4.13)–(4.15), Fig. 4.9, Fig. 4.12.
    """
    if not (dt > 0 and duration_s > 0):
        raise ValueError(
            f"static_pi_loop(dt={dt!r}, duration_s={duration_s!r}): expected positive values in s"
        )
    n = int(round(duration_s / dt)) + 1
    hi = u_max if math.isfinite(u_max) else 1e6
    integ = float(u0)
    rows = []
    for k in range(n):
        t = t0 + k * dt
        r = float(reference.value(t))

        def gap(p, integ=integ, r=r):
            return p - min(max(integ + Kt * (r - relation(p)), u_min), hi)

        p = (
            u_min
            if gap(u_min) >= 0
            else (hi if gap(hi) <= 0 else brentq(gap, u_min, hi, xtol=1e-10))
        )
        y = float(relation(p))
        e = r - y
        if u_min < integ + Kt * e < u_max:
            integ += dt * Kt * zt * e
        rows.append((t, r, y, e, p, p, mode, True, True))
    cols = ["t_s", "ref", "y", "error", "p_cmd_kpa", "p_meas_kpa", "mode", "touch", "contact_truth"]
    return pd.DataFrame(rows, columns=cols)
