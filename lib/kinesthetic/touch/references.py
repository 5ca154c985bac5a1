"""Reference signals for the curvature loop, and the touch switching rules of Ch. 5.

Every reference has ``kind`` (str), ``mode`` (str, ``"track"`` unless switched) and
``value(t) -> float`` (t in s from the start of the run; the unit is the sensor's, kΩ for the
fingers of Ch. 4–5). The periodic references start at their low value at t = 0 and rise first.
A :class:`TouchSwitched` reference wraps one of them and, once :meth:`TouchSwitched.on_touch`
is called by the loop at the detection sample k_T, returns the firm (Eq. 5.11) or light
(Eq. 5.10) hold for every later sample.

Dissertation: §4.4.1 (ramp/triangle), §5.3.1–5.3.2 (triangle, sinusoid, Eq. (5.10)–(5.11)),
§6.4 (ramp-then-hold), §7.5.4 (ramp up to a constant curvature).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "LeadIn",
    "Constant",
    "Ramp",
    "RampHold",
    "Triangle",
    "Sinusoid",
    "TouchSwitched",
    "make_reference",
    "REFERENCE_CLASSES",
]


def _finite(name: str, x: float) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"reference parameter {name}={x!r} must be finite")
    return x


def _period(period_s: float) -> float:
    p = _finite("period_s", period_s)
    if not p > 0:
        raise ValueError(f"reference parameter period_s={period_s!r} must be > 0 (a period in s)")
    return p


class Constant:
    """r(t) = level.

    Dissertation: Fig. 4.9 (force step), §6.4.2, §7.5.2 (constant curvature).
    """

    kind = "constant"
    mode = "track"

    def __init__(self, level: float) -> None:
        self.level = _finite("level", level)

    def value(self, t: float) -> float:
        return self.level


class Ramp:
    """r(t) = start + slope·t (unbounded ramp).

    Dissertation: §7.5.1 Eq. (7.12) (zero steady-state ramp error).
    """

    kind = "ramp"
    mode = "track"

    def __init__(self, slope: float, start: float = 0.0) -> None:
        self.slope = _finite("slope", slope)
        self.start = _finite("start", start)

    def value(self, t: float) -> float:
        return self.start + self.slope * t


class RampHold:
    """Ramp from ``start`` to ``target`` in ``rise_s`` seconds, then hold ``target``.

    Dissertation: Fig. 4.10–4.12 (ramp then hold before the switch), §6.4.
    """

    kind = "ramp_hold"
    mode = "track"

    def __init__(self, target: float, rise_s: float, start: float = 0.0) -> None:
        self.target = _finite("target", target)
        self.start = _finite("start", start)
        self.rise_s = _finite("rise_s", rise_s)
        if not self.rise_s > 0:
            raise ValueError(f"reference parameter rise_s={rise_s!r} must be > 0 s")

    def value(self, t: float) -> float:
        frac = min(max(t / self.rise_s, 0.0), 1.0)
        return self.start + (self.target - self.start) * frac


class _Periodic:
    """A periodic reference between ``low`` and ``high`` with period ``period_s`` > 0."""

    mode = "track"

    def __init__(self, low: float, high: float, period_s: float) -> None:
        self.low = _finite("low", low)
        self.high = _finite("high", high)
        self.period_s = _period(period_s)


class Triangle(_Periodic):
    """Periodic triangle between ``low`` (t = 0, k·period) and ``high`` (half periods).

    Dissertation: §4.4.1 Fig. 4.8, §5.3.1 Fig. 5.6, §6.4.2, §7.5.2.
    """

    kind = "triangle"

    def value(self, t: float) -> float:
        phase = (t / self.period_s) % 1.0
        frac = 2.0 * phase if phase < 0.5 else 2.0 * (1.0 - phase)
        return self.low + (self.high - self.low) * frac


class Sinusoid(_Periodic):
    """r(t) = low + (high − low)·(1 − cos(2πt/period))/2: starts at ``low``, peaks at half period.

    Dissertation: §5.3.1 (4 s sinusoid), §5.3.2 Fig. 5.7.
    """

    kind = "sinusoid"

    def value(self, t: float) -> float:
        return self.low + (self.high - self.low) * 0.5 * (
            1.0 - math.cos(2.0 * math.pi * t / self.period_s)
        )


#: reference kind → class; the kinds are the data contract's vocabulary
#: (:data:`kinesthetic.io.REFERENCE_KINDS`, tested)
REFERENCE_CLASSES = {c.kind: c for c in (Constant, Ramp, RampHold, Triangle, Sinusoid)}


def make_reference(kind: str, **params: float):
    """Build a reference by ``kind`` (one of :data:`REFERENCE_CLASSES`) with its parameters.

    Raises:
        ValueError: unknown kind (listing the known ones), or a bad parameter (e.g. period ≤ 0).

    Dissertation: §4.4.1, §5.3.1, §6.4.2, §7.5.2 (the reference kinds).
    """
    if kind not in REFERENCE_CLASSES:
        raise ValueError(
            f"unknown reference kind {kind!r}; expected one of {sorted(REFERENCE_CLASSES)}"
        )
    try:
        return REFERENCE_CLASSES[kind](**params)
    except TypeError as exc:
        raise ValueError(
            f"reference kind {kind!r}: bad parameters {sorted(params)} ({exc})"
        ) from None


class TouchSwitched:
    """A reference that switches to a touch hold at the detection sample k_T.

    Before :meth:`on_touch`: r(k) = base.value(t_k) and ``mode == "track"``. After it, for every
    sample k > k_T (t > t_T):
        ``rule="firm"`` (Eq. 5.11):  r(k) = r(k_T)                 (hold the reference value)
        ``rule="light"`` (Eq. 5.10): r(k) = a·r(k−1) + (1 − a)·ΔR_T, a = e^(−λh), r(k_T) as above,
            ΔR_T the measured signal at k_T; evaluated in closed form
            r(k) = ΔR_T + (r(k_T) − ΔR_T)·a^(k − k_T), which is the same recursion.
    Eq. (5.10) is written for R = ΔR + R_cf(0); in ΔR units the offset cancels.

    Args:
        base: the reference tracked before the touch.
        rule: ``"firm"`` or ``"light"``.
        dt: the controller's sample time h in s (k = round(t/h)).
        lam: λ in 1/s for the light rule.

    Dissertation: §5.3.2 Eq. (5.10)–(5.11).
    """

    def __init__(self, base, rule: str, dt: float, lam: float = 1.0) -> None:
        if rule not in ("firm", "light"):
            raise ValueError(f"TouchSwitched(rule={rule!r}): expected 'firm' or 'light'")
        if not dt > 0:
            raise ValueError(f"TouchSwitched(dt={dt!r}): expected a positive sample time in s")
        if not lam > 0:
            raise ValueError(f"TouchSwitched(lam={lam!r}): expected λ > 0 in 1/s")
        self.base = base
        self.kind = base.kind
        self.rule = rule
        self.dt = float(dt)
        self.lam = float(lam)
        self.a = math.exp(-self.lam * self.dt)
        self.reset()

    def reset(self) -> None:
        """Back to tracking the base reference (before each movement)."""
        self.k_T: int | None = None
        self.r_T = math.nan
        self.y_T = math.nan

    @property
    def mode(self) -> str:
        return "track" if self.k_T is None else self.rule

    def on_touch(self, t: float, y: float) -> None:
        """Called once by the loop at the detection sample (t = t_T, measured signal y = ΔR_T)."""
        if self.k_T is not None:
            return
        self.k_T = int(round(t / self.dt))
        self.r_T = self.base.value(self.k_T * self.dt)
        self.y_T = float(y)

    def value(self, t: float) -> float:
        k = int(round(t / self.dt))
        if self.k_T is None or k <= self.k_T:
            return self.base.value(t)
        if self.rule == "firm":
            return self.r_T
        return self.y_T + (self.r_T - self.y_T) * self.a ** (k - self.k_T)


class LeadIn:
    """A smooth lead-in: r(t) = start + (base(0) − start)·(1 − cos(πt/lead_s))/2 for t < lead_s,
    then ``base`` delayed by ``lead_s``. It takes the finger from its rest signal to the
    reference without the corner error a ramp start gives a type-2 loop (§6.4.2 tracks "a
    ramp … to maintain a smooth motion" and collects errors after it).

    Dissertation: §6.4.2.
    """

    mode = "track"

    def __init__(self, base: Any, start: float, lead_s: float) -> None:
        if not lead_s > 0:
            raise ValueError(f"LeadIn(lead_s={lead_s!r}): expected a positive lead-in time in s")
        self.base, self.start, self.lead_s, self.kind = base, float(start), float(lead_s), base.kind

    def value(self, t: float) -> float:
        if t < self.lead_s:
            w = 0.5 * (1.0 - math.cos(math.pi * t / self.lead_s))
            return self.start + (self.base.value(0.0) - self.start) * w
        return self.base.value(t - self.lead_s)
