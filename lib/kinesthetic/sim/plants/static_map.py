"""A finger whose curvature signal follows a static map ΔR(p), with regulator, lag, gravity and contact.

Model (one sample = ``substeps`` sub-steps of dt/substeps; all lags exact first-order updates):
    1. regulator: the command is clipped to [0, p_max]; the applied pressure p_a follows it as a
       first-order lag that settles (2 %) in ``regulator_settle_s`` (τ = settle/4; 0.15 s,
       Fig. S2A), plus valve ripple: zero-mean Gaussian noise, std ``ripple_inflate_kpa`` while
       the command rises or holds and ``ripple_deflate_kpa`` after it drops (Fig. S2B);
       truth["p_meas"] = p_a + ripple;
    2. gravity / orientation: the static target is s = ΔR_free(max(p − p_g, 0)) with p_g the
       pressure the finger spends against gravity: 0 kPa curling down (the characterisation
       pose, §5.2.3), ``ORIENTATION_SHIFT_KPA`` for side and up — so "up" needs more pressure
       for the same signal and cannot reach the top of the range under the 50 kPa limit;
    3. bending: the finger's free-equivalent bending b (in kΩ of the free relation) follows s
       as a first-order lag that settles in ``sensor_rise_settle_s`` (1.5 s, Fig. S2A) while
       rising and ``sensor_fall_settle_s`` while falling (faster, Fig. S2B);
    4. contact, one of
       - ``contact_level_kohm`` = L_c (Ch. 5, the object's position sets the bending level at
         which contact starts, see :func:`contact_level_for_box`): free while b ≤ L_c; once b > L_c
         the finger is impeded (the box stops the tip) and the sensor reads L_c + κ·(b − L_c):
         the bending goes on only at the rate the blocked relation allows, κ = ΔR_blocked'(p_c)
         / ΔR_free'(p_c), the ratio of the slopes of the blocked (Eq. 5.4) and free (Eq. 5.2)
         relations at the contact pressure p_c = ΔR_free⁻¹(L_c), clipped to [0, 1]
         (or ``blocked_gain`` if given);
       - ``contact_schedule`` = (t_c, blend_s) (Ch. 4's disturbance): from t_c on the sensor
         moves from the free to the blocked relation, y = (1 − w)·ΔR_free(p) + w·ΔR_blocked(p)
         with w = min((t − t_c)/blend_s, 1) (blend_s = 0: a jump);
       - neither: always free;
    5. sensor noise: Gaussian, std ``sensor_noise_kohm``.
truth: contact (bool), p_meas, p_cmd, bending_kohm (b), curvature_kohm (the curvature signal,
noise included), and ``contact_sensor_kohm`` when a
``contact_sensor`` relation is given (ΔR_to(p) while in contact, 0 when free — ΔR_tf ≈ 0, §4.3).

Relations are :class:`kinesthetic.sensing.static.Fit` objects, or their short form
(:func:`kinesthetic.sensing.static.relation`: polynomial coefficients, highest power first, or
("exp", a, b) for a·e^(b·p)), from :mod:`kinesthetic.ledger.paper` by default
(Eq. 5.2 and 5.4; Ch. 4 uses Eq. 4.1, 4.3, 4.2).

Dissertation: §4.3, §4.5, §5.2.3, §5.3.2, Supplementary Fig. S1–S2.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from kinesthetic.ledger import paper
from kinesthetic.sensing.static import relation

__all__ = [
    "StaticMapFinger",
    "contact_level_for_box",
    "ORIENTATION_SHIFT_KPA",
    "FingerGeometry",
]

#: pressure spent against gravity per orientation (kPa); assumption, see module docstring
ORIENTATION_SHIFT_KPA = {"down": 0.0, "side": 2.5, "up": 6.0}


class StaticMapFinger:
    """The static-map finger of Ch. 4–5 (see the module docstring for the model).

    Args:
        free, blocked: ΔR relations (default Eq. 5.2 and Eq. 5.4).
        dt: sample time in s (0.2 s in Ch. 5; a fine step such as 1 ms for Ch. 4's continuous loop).
        p_max_kpa: pressure limit (50 kPa in Ch. 5, 165 kPa in Ch. 4).
        orientation: "down", "side" or "up".
        regulator_settle_s, ripple_inflate_kpa, ripple_deflate_kpa: regulator (0 = ideal).
        sensor_rise_settle_s, sensor_fall_settle_s: 2 % settling of the bending lag (0 = static).
        sensor_noise_kohm: measurement noise std.
        contact_level_kohm / contact_schedule: the contact model (mutually exclusive).
        blocked_gain: κ in [0, 1] for the level contact model (default: from the relations).
        output: what ``step`` returns: "curvature" (ΔR_c) or "contact_sensor" (needs
            ``contact_sensor``; Fig. 4.9's force loop).
        contact_sensor: the contact (force) sensor relation, e.g. ("exp", 0.4619, 0.03763) (Eq. 4.2).
        substeps: sub-steps per sample (default: dt/0.01 s, at least 1).
        seed: seed of the numpy Generator (re-seeded by every ``reset``: same seed, same run).

    Dissertation: §4.3, §4.5, §5.2.3, §5.3.2, Supplementary Fig. S1–S2.
    """

    pressure_unit = "kpa"

    def __init__(
        self,
        free=None,
        blocked=None,
        *,
        dt: float = 0.2,
        p_max_kpa: float = 50.0,
        orientation: str = "down",
        regulator_settle_s: float = 0.15,
        ripple_inflate_kpa: float = 0.3,
        ripple_deflate_kpa: float = 0.1,
        sensor_rise_settle_s: float = 1.5,
        sensor_fall_settle_s: float = 0.6,
        sensor_noise_kohm: float = 0.3,
        contact_level_kohm: float | None = None,
        contact_schedule: tuple[float, float] | None = None,
        contact_sensor=None,
        blocked_gain: float | None = None,
        output: str = "curvature",
        substeps: int | None = None,
        seed: int = 0,
    ) -> None:
        self.free = relation(free if free is not None else paper.value("ch5.curv_free"))
        self.blocked = relation(
            blocked if blocked is not None else paper.value("ch5.curv_blocked_tube")
        )
        self.contact_sensor = relation(contact_sensor) if contact_sensor is not None else None
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"StaticMapFinger(dt={dt!r}): expected a positive sample time in s")
        if not p_max_kpa > 0:
            raise ValueError(
                f"StaticMapFinger(p_max_kpa={p_max_kpa!r}): expected a positive pressure limit"
            )
        if orientation not in ORIENTATION_SHIFT_KPA:
            raise ValueError(
                f"StaticMapFinger(orientation={orientation!r}): expected one of {sorted(ORIENTATION_SHIFT_KPA)}"
            )
        for name, v in (
            ("regulator_settle_s", regulator_settle_s),
            ("ripple_inflate_kpa", ripple_inflate_kpa),
            ("ripple_deflate_kpa", ripple_deflate_kpa),
            ("sensor_rise_settle_s", sensor_rise_settle_s),
            ("sensor_fall_settle_s", sensor_fall_settle_s),
            ("sensor_noise_kohm", sensor_noise_kohm),
        ):
            if not (v >= 0 and math.isfinite(v)):
                raise ValueError(f"StaticMapFinger({name}={v!r}): expected a finite value >= 0")
        if contact_level_kohm is not None and contact_schedule is not None:
            raise ValueError(
                "StaticMapFinger: give contact_level_kohm or contact_schedule, not both"
            )
        if output not in ("curvature", "contact_sensor"):
            raise ValueError(
                f"StaticMapFinger(output={output!r}): expected 'curvature' or 'contact_sensor'"
            )
        if output == "contact_sensor" and self.contact_sensor is None:
            raise ValueError(
                "StaticMapFinger(output='contact_sensor') needs a contact_sensor relation"
            )
        self.output = output
        self.dt = float(dt)
        self.p_max_kpa = float(p_max_kpa)
        self.orientation = orientation
        self.p_gravity_kpa = ORIENTATION_SHIFT_KPA[orientation]
        self.regulator_settle_s = float(regulator_settle_s)
        self.ripple_inflate_kpa = float(ripple_inflate_kpa)
        self.ripple_deflate_kpa = float(ripple_deflate_kpa)
        self.sensor_rise_settle_s = float(sensor_rise_settle_s)
        self.sensor_fall_settle_s = float(sensor_fall_settle_s)
        self.sensor_noise_kohm = float(sensor_noise_kohm)
        self.substeps = (
            int(substeps) if substeps is not None else max(1, int(round(self.dt / 0.01)))
        )
        if self.substeps < 1:
            raise ValueError(f"StaticMapFinger(substeps={substeps!r}): expected >= 1")
        self.contact_level_kohm = None if contact_level_kohm is None else float(contact_level_kohm)
        self.kappa = math.nan
        if self.contact_level_kohm is not None:
            p_c = self.free.inverse(self.contact_level_kohm, 0.0, self.p_max_kpa)
            self.contact_pressure_kpa = p_c
            if blocked_gain is None:
                ratio = self.blocked.derivative(p_c) / self.free.derivative(p_c)
                self.kappa = min(max(ratio, 0.0), 1.0)
            elif 0.0 <= blocked_gain <= 1.0:
                self.kappa = float(blocked_gain)
            else:
                raise ValueError(
                    f"StaticMapFinger(blocked_gain={blocked_gain!r}): expected a value in [0, 1]"
                )
        if contact_schedule is not None:
            t_c, blend = (float(v) for v in contact_schedule)
            if not (t_c >= 0 and blend >= 0):
                raise ValueError(
                    f"StaticMapFinger(contact_schedule={contact_schedule!r}): expected (t_c >= 0, blend_s >= 0)"
                )
            contact_schedule = (t_c, blend)
        self.contact_schedule = contact_schedule
        self.seed = int(seed)
        self.truth: dict[str, Any] = {}
        self.reset()

    @classmethod
    def harvard_ssa(
        cls,
        dt: float,
        contact_schedule: tuple[float, float] | None = None,
        output: str = "curvature",
    ) -> StaticMapFinger:
        """Ch. 4's deterministic SSA: Eqs. (4.1)/(4.3) curvature, (4.2) contact sensor, 0–165 kPa,
        ideal regulator, no lag, no noise (the dissertation's simulation is a pure static map).
        """
        return cls(
            paper.value("ch4.curv_free"),
            paper.value("ch4.curv_blocked"),
            dt=dt,
            p_max_kpa=paper.value("ch4.p_max_kpa"),
            regulator_settle_s=0,
            ripple_inflate_kpa=0,
            ripple_deflate_kpa=0,
            sensor_rise_settle_s=0,
            sensor_fall_settle_s=0,
            sensor_noise_kohm=0,
            substeps=1,
            contact_schedule=contact_schedule,
            contact_sensor=("exp", *paper.value("ch4.force_blocked")),
            output=output,
        )

    # --- helpers -----------------------------------------------------------------------
    @staticmethod
    def _alpha(settle_s: float, h: float) -> float:
        """Fraction of the gap closed in h by a first-order lag with 2 % settling ``settle_s``."""
        return 1.0 if settle_s <= 0 else 1.0 - math.exp(-4.0 * h / settle_s)

    def target(self, p: float) -> float:
        """Static free-motion signal at applied pressure p in this orientation (kΩ)."""
        return self.free(max(p - self.p_gravity_kpa, 0.0))

    def _weight(self, t: float) -> float:
        t_c, blend = self.contact_schedule
        if t < t_c - 1e-12:
            return 0.0
        return 1.0 if blend == 0 else min((t - t_c) / blend, 1.0)

    def _sense(self, b: float, p: float, t: float) -> tuple[float, bool]:
        if self.contact_level_kohm is not None:
            L = self.contact_level_kohm
            return (b, False) if b <= L else (L + self.kappa * (b - L), True)
        if self.contact_schedule is not None:
            w = self._weight(t)
            return (1 - w) * b + w * self.blocked(p), t >= self.contact_schedule[0] - 1e-12
        return b, False

    # --- Plant protocol ----------------------------------------------------------------
    def reset(self) -> float:
        """Deflated finger at rest (p = 0), generator re-seeded; returns the rest signal."""
        self.rng = np.random.default_rng(self.seed)
        self._t = 0.0
        self._p_a = 0.0
        self._p_cmd_prev = 0.0
        self._b = self.target(0.0)
        y, contact = self._sense(self._b, 0.0, 0.0)
        self._set_truth(contact, 0.0, 0.0, y)
        return self.truth["contact_sensor_kohm"] if self.output == "contact_sensor" else y

    def _set_truth(self, contact: bool, p_meas: float, p_cmd: float, y: float) -> None:
        self.truth = {
            "contact": bool(contact),
            "p_meas": float(p_meas),
            "p_cmd": float(p_cmd),
            "bending_kohm": float(self._b),
            "curvature_kohm": float(y),
        }
        if self.contact_sensor is not None:
            self.truth["contact_sensor_kohm"] = self.contact_sensor(self._p_a) if contact else 0.0

    def step(self, p: float) -> float:
        """Command ``p`` kPa for one sample; return the curvature signal ΔR (kΩ) at its end."""
        p = float(p)
        if not math.isfinite(p):
            raise ValueError(f"StaticMapFinger.step(p={p!r}): the pressure command must be finite")
        p_cmd = min(max(p, 0.0), self.p_max_kpa)
        sd = self.ripple_inflate_kpa if p_cmd >= self._p_cmd_prev else self.ripple_deflate_kpa
        h = self.dt / self.substeps
        a_reg = self._alpha(self.regulator_settle_s, h)
        a_up = self._alpha(self.sensor_rise_settle_s, h)
        a_dn = self._alpha(self.sensor_fall_settle_s, h)
        ripple = 0.0
        for _ in range(self.substeps):
            self._p_a += (p_cmd - self._p_a) * a_reg
            ripple = float(self.rng.normal(0.0, sd)) if sd > 0 else 0.0
            p_now = min(max(self._p_a + ripple, 0.0), self.p_max_kpa)
            s = self.target(p_now)
            self._b += (s - self._b) * (a_up if s > self._b else a_dn)
        self._t += self.dt
        self._p_cmd_prev = p_cmd
        y, contact = self._sense(self._b, p_now, self._t)
        if self.sensor_noise_kohm > 0:
            y += float(self.rng.normal(0.0, self.sensor_noise_kohm))
        self._set_truth(contact, p_now, p_cmd, y)
        return self.truth["contact_sensor_kohm"] if self.output == "contact_sensor" else y


# --- contact geometry (§5.3.2) -------------------------------------------------------------
class FingerGeometry:
    """A planar constant-curvature finger for the contact geometry of §5.3.2.

    The finger leaves its base horizontally and bends downward along a circular arc of length
    ``length_m``; its total bend angle θ grows linearly with the free curvature signal,
    θ = θ_rest + (θ_full − θ_rest)·ΔR/ΔR_free(p_max). θ_rest is set by the rest pose (tip
    ``tip_height_m`` above the surface with the base ``base_height_m`` above it, Fig. 5.7A).
    The length and θ_full are not given in the dissertation; they are parameters (assumptions;
    defaults 0.08 m and 135° at 50 kPa).
    Dissertation: §5.3.2, Fig. 5.7A.
    """

    def __init__(
        self,
        length_m: float = 0.08,
        theta_full_rad: float = 0.75 * math.pi,
        base_height_m: float = 0.057,
        tip_height_m: float = 0.0358,
    ) -> None:
        if not (length_m > 0 and theta_full_rad > 0 and base_height_m > tip_height_m >= 0):
            raise ValueError(
                f"FingerGeometry(length_m={length_m!r}, theta_full_rad={theta_full_rad!r}, "
                f"base_height_m={base_height_m!r}, tip_height_m={tip_height_m!r}): expected "
                "length_m > 0, theta_full_rad > 0 and base_height_m > tip_height_m >= 0"
            )
        self.length_m, self.theta_full = float(length_m), float(theta_full_rad)
        self.base_height_m, self.tip_height_m = float(base_height_m), float(tip_height_m)
        drop = self.base_height_m - self.tip_height_m
        if drop >= self.length_m:
            raise ValueError(
                f"FingerGeometry: the tip drop base_height_m − tip_height_m = {drop:g} m must be "
                f"shorter than length_m = {self.length_m:g} m"
            )
        self.theta_rest = float(brentq(lambda th: self.arc(th)[-1][1] + drop, 1e-9, math.pi))

    def arc(self, theta: float, n: int = 200) -> np.ndarray:
        """(x, z) of n points along the finger, base at (0, 0), for total bend angle θ (rad)."""
        s = np.linspace(0.0, self.length_m, n)
        if abs(theta) < 1e-9:
            return np.column_stack([s, np.zeros_like(s)])
        r = self.length_m / theta
        phi = s / r
        return np.column_stack([r * np.sin(phi), -r * (1.0 - np.cos(phi))])


def contact_level_for_box(
    geometry: FingerGeometry,
    free_max_kohm: float,
    box_side_m: float = 0.03,
    tip_to_edge_m: float = 0.0174,
) -> dict:
    """The bending level at which the finger first touches the box of §5.3.2.

    The box (side ``box_side_m``) stands on the surface; its front edge is ``tip_to_edge_m``
    horizontally behind the rest position of the tip (towards the base), i.e. under the finger,
    where the curling tip sweeps down and back. The finger bends until any point of the arc
    enters the box.

    Returns:
        dict with theta_rest_rad, theta_contact_rad, level_kohm (free signal at first contact),
        level_fraction (of free_max_kohm), tip_rest_xz_m.

    Dissertation: §5.3.2 (0.03 m cube, tip 0.0174 m from its front edge).
    """
    g = geometry
    tip0 = g.arc(g.theta_rest)[-1]
    x_edge = tip0[0] - tip_to_edge_m
    top = box_side_m - g.base_height_m  # box top in base-frame z (negative: below the base)

    def inside(theta: float) -> bool:
        pts = g.arc(theta, 400)
        return bool(
            np.any(
                (pts[:, 0] <= x_edge)
                & (pts[:, 0] >= x_edge - box_side_m)
                & (pts[:, 1] <= top)
                & (pts[:, 1] >= -g.base_height_m)
            )
        )

    thetas = np.linspace(g.theta_rest, g.theta_full, 2001)
    hit = next((th for th in thetas if inside(th)), None)
    if hit is None:
        raise ValueError(
            "contact_level_for_box: the finger never reaches the box over its bending range"
        )
    lo = thetas[max(int(np.searchsorted(thetas, hit)) - 1, 0)]
    theta_c = (
        float(brentq(lambda th: 1.0 if inside(th) else -1.0, lo, hit, xtol=1e-7))
        if lo < hit
        else hit
    )
    frac = (theta_c - g.theta_rest) / (g.theta_full - g.theta_rest)
    return {
        "theta_rest_rad": g.theta_rest,
        "theta_contact_rad": theta_c,
        "level_kohm": frac * free_max_kohm,
        "level_fraction": frac,
        "tip_rest_xz_m": (float(tip0[0]), float(tip0[1] + g.base_height_m)),
    }
