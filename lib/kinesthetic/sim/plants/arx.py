"""A soft finger whose curvature signal follows an ARX model (default: the published Ch. 7 model).

y(k) + a1 y(k−1) + … + an y(k−n) = b1 u(k−1) + … + bm u(k−m) + e(k), with e white equation
noise (the "1/A(z) e" of Eq. (7.1)) and u the pressure the regulator applies.

Pressure regulator (Fig. S1–S2). The published model was identified on the real finger from the
*commanded* pressure, so the regulator's average lag is already inside A and B; the simulator
therefore drives the model with the commanded pressure and adds the regulator's effects that
the model cannot contain:
- the measured pressure ``truth["p_meas"]`` approaches the command as a first-order lag that
  settles (2 %) in ``regulator_settle_s`` = 0.15 s (Fig. S2A);
- valve ripple: zero-mean noise on the applied pressure, larger while the regulator inflates or
  holds (``ripple_inflate_kpa``) than after a pressure drop (``ripple_deflate_kpa``; Fig. S2B
  "the falling edge … less noisy"). The ripple passes through B(z)/A(z) into the curvature,
  which is why the curvature signal of Fig. S1 carries the regulator's noise;
- the regulator's range clips the command to ``p_range_kpa``.
There is no contact model here (``truth["contact"]`` is always False).

Dissertation: §7.4, Eq. (7.1), (7.10)–(7.11); Supplementary Fig. S1–S2.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from kinesthetic.ident.sysid import arx_dcgain

CH7_A: tuple[float, ...] = (1.0, -0.4305, 0.04118)  # Eq. (7.10)
CH7_B: tuple[float, ...] = (26.85, -0.2633)  # Eq. (7.11), z⁻¹ and z⁻²
CH7_DT_S = 0.15  # §7.4


class ArxFinger:
    """Simulated finger: ARX curvature dynamics, equation noise and a pressure regulator.

    Args:
        A: [1, a1, …, an] (default Eq. (7.10)).
        B: [b1, …, bm] for z⁻¹ … z⁻ᵐ (default Eq. (7.11)).
        dt: sample period in s (default 0.15 s, §7.4).
        noise_std: standard deviation of the equation noise e (output units).
        regulator_settle_s: 2 % settling time of the measured pressure (s); 0 = ideal.
        ripple_inflate_kpa, ripple_deflate_kpa: std of the valve ripple (kPa) while the command
            rises or holds / after it drops.
        p_range_kpa: (min, max) pressure the regulator can deliver (kPa).
        rng: a numpy Generator or an integer seed.
    """

    pressure_unit = "kpa"

    def __init__(
        self,
        A: Sequence[float] = CH7_A,
        B: Sequence[float] = CH7_B,
        dt: float = CH7_DT_S,
        noise_std: float = 2.0,
        regulator_settle_s: float = 0.15,
        ripple_inflate_kpa: float = 0.1,
        ripple_deflate_kpa: float = 0.03,
        p_range_kpa: tuple[float, float] = (0.0, 50.0),
        rng: np.random.Generator | int = 0,
    ) -> None:
        self.A = np.asarray(A, dtype=float)
        self.B = np.asarray(B, dtype=float)
        if self.A.ndim != 1 or len(self.A) < 2 or self.A[0] != 1.0:
            raise ValueError(f"ArxFinger(A={list(A)!r}): expected [1, a1, …, an] with n >= 1")
        if self.B.ndim != 1 or len(self.B) < 1:
            raise ValueError(f"ArxFinger(B={list(B)!r}): expected at least one coefficient b1")
        if not dt > 0:
            raise ValueError(f"ArxFinger(dt={dt!r}): expected a positive sample period in s")
        for name, v in (
            ("noise_std", noise_std),
            ("regulator_settle_s", regulator_settle_s),
            ("ripple_inflate_kpa", ripple_inflate_kpa),
            ("ripple_deflate_kpa", ripple_deflate_kpa),
        ):
            if not v >= 0:
                raise ValueError(f"ArxFinger({name}={v!r}): expected a value >= 0")
        lo, hi = p_range_kpa
        if not lo < hi:
            raise ValueError(
                f"ArxFinger(p_range_kpa={p_range_kpa!r}): expected (min, max) with min < max"
            )
        self.dt = float(dt)
        self.noise_std = float(noise_std)
        self.regulator_settle_s = float(regulator_settle_s)
        self.ripple_inflate_kpa = float(ripple_inflate_kpa)
        self.ripple_deflate_kpa = float(ripple_deflate_kpa)
        self.p_range_kpa = (float(lo), float(hi))
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        # fraction of a step left after one sample of the first-order lag (τ = settle/4)
        self._lag = (
            float(np.exp(-4.0 * self.dt / self.regulator_settle_s))
            if self.regulator_settle_s > 0
            else 0.0
        )
        self.truth: dict[str, Any] = {}
        self.reset()

    @property
    def dcgain(self) -> float:
        """Static gain ΣB/ΣA (output units per kPa; :func:`kinesthetic.ident.sysid.arx_dcgain`)."""
        return arx_dcgain(self.A, self.B)

    def reset(self) -> float:
        """Deflate the finger (all past inputs and outputs 0) and return the signal at rest, 0."""
        self._y = np.zeros(len(self.A) - 1)  # y(k), y(k−1), …
        self._u = np.zeros(len(self.B))  # applied u(k−1), u(k−2), … (shifted in by step)
        self._p_cmd_prev = self.p_range_kpa[0]
        self._p_lag = self.p_range_kpa[0]
        self.truth = {"contact": False, "p_meas": self._p_lag, "p_cmd": self._p_cmd_prev, "e": 0.0}
        return 0.0

    def step(self, p: float) -> float:
        """Command pressure ``p`` (kPa) for one sample; return the curvature signal at its end."""
        p = float(p)
        if not np.isfinite(p):
            raise ValueError(f"ArxFinger.step(p={p!r}): the pressure command must be finite")
        p_cmd = min(max(p, self.p_range_kpa[0]), self.p_range_kpa[1])
        sd = self.ripple_inflate_kpa if p_cmd >= self._p_cmd_prev else self.ripple_deflate_kpa
        ripple = float(self.rng.normal(0.0, sd)) if sd > 0 else 0.0
        e = float(self.rng.normal(0.0, self.noise_std)) if self.noise_std > 0 else 0.0
        self._u[1:] = self._u[:-1]  # histories shifted by one sample in place
        self._u[0] = p_cmd + ripple
        y_new = float(-self.A[1:] @ self._y + self.B @ self._u + e)
        self._y[1:] = self._y[:-1]
        self._y[0] = y_new
        self._p_lag = p_cmd + (self._p_lag - p_cmd) * self._lag
        self._p_cmd_prev = p_cmd
        self.truth = {"contact": False, "p_meas": self._p_lag + ripple, "p_cmd": p_cmd, "e": e}
        return y_new
