"""Touch detection from the tracking error: the threshold block with set/reset, and thresholds.

The block of Fig. 4.1 / 5.5 / 7.5B: reset to 0 before each movement; set to 1 at the first
sample with |e| > T (Eq. 5.9) — or e > T for the one-sided Eq. (4.10) — and held until the next
reset. Threshold selection follows the dissertation's rule "a value slightly higher than any
error value seen while the finger is in free displacement", with the margin a parameter.
The edge detector of §6.4.4 adds the four-sample debounce of §6.5 and also resets.

Dissertation: §4.4 Eq. (4.10), §5.3.2 Eq. (5.9), §6.4.2, §7.5.2.
Used in: notebooks/02_firm_touch_force_control.ipynb, notebooks/03_touch_detection_curvature_only.ipynb,
kinesthetic.loop.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = ["EdgeDetector", "ThresholdDetector", "select_threshold"]

DEBOUNCE = 4  #: §6.5: a change is accepted after four consecutive samples


class ThresholdDetector:
    """Set/reset threshold block on the tracking error e = ref − y.

    Rule per sample: ``touch = latched or crossed`` where crossed is |e| > T (``absolute=True``,
    Eq. 5.9) or e > T (``absolute=False``, Eq. 4.10). With ``latch=True`` (the dissertation's
    touch block) the output stays 1 until :meth:`reset`; with ``latch=False`` it follows
    ``crossed`` sample by sample.

    Args:
        threshold: T > 0, in the error's unit (kΩ).
        absolute: compare |e| (True) or the signed e (False).
        latch: hold the output once set.
    Attributes:
        touch: the current output; ``k_set``: the sample index at which it was first set (or None).
    """

    def __init__(self, threshold: float, *, absolute: bool = True, latch: bool = True) -> None:
        threshold = float(threshold)
        if not (math.isfinite(threshold) and threshold > 0):
            raise ValueError(f"ThresholdDetector(threshold={threshold!r}): expected a threshold T > 0")
        self.threshold = threshold
        self.absolute = bool(absolute)
        self.latch = bool(latch)
        self.reset()

    def reset(self) -> None:
        """Reset the block to 0 (before each movement)."""
        self.touch = False
        self.k_set: int | None = None
        self._k = -1

    def update(self, error: float) -> bool:
        """Enter one sample of the error; return the block's output."""
        self._k += 1
        e = float(error)
        crossed = (abs(e) if self.absolute else e) > self.threshold
        if crossed and self.k_set is None:
            self.k_set = self._k
        self.touch = (self.touch or crossed) if self.latch else crossed
        return self.touch


def select_threshold(free_errors: Iterable[float], margin: float, *, relative: bool = False) -> float:
    """A threshold slightly above the largest free-motion error.

    Args:
        free_errors: tracking errors of free (contact-free) runs, any sign.
        margin: ≥ 0; added to max|e| (absolute, same unit) or, with ``relative``, T = max|e|·(1 + margin).
    Returns:
        T in the error's unit.
    Raises:
        ValueError: no errors, non-finite errors, or a negative margin.
    """
    e = np.abs(np.asarray(list(free_errors), dtype=float))
    if e.size == 0:
        raise ValueError("select_threshold: free_errors is empty; need the errors of free-motion runs")
    if not np.isfinite(e).all():
        raise ValueError("select_threshold: free_errors contains NaN/inf")
    if not (math.isfinite(margin) and margin >= 0):
        raise ValueError(f"select_threshold(margin={margin!r}): expected a margin >= 0")
    top = float(e.max())
    return top * (1.0 + margin) if relative else top + margin


class EdgeDetector:
    """The §6.4.4 edge block with the §6.5 debounce: |e| > T sets it, |e| < T resets it, and a
    change is accepted only after ``debounce`` consecutive samples on the new side.

    Attributes:
        touch: current output; ``events``: list of (sample index, new state); ``ever_set``.

    Dissertation: §6.4.4 Eq. (6.16)–(6.17), §6.5 (debouncing).
    Used in: kinesthetic.virtual_lab.ch6_multilink (drags, taps, raster scans).
    """

    def __init__(self, threshold: float, debounce: int = DEBOUNCE) -> None:
        if not (math.isfinite(threshold) and threshold > 0):
            raise ValueError(f"EdgeDetector(threshold={threshold!r}): expected T > 0")
        if int(debounce) != debounce or debounce < 1:
            raise ValueError(f"EdgeDetector(debounce={debounce!r}): expected an integer ≥ 1")
        self.threshold, self.debounce = float(threshold), int(debounce)
        self.reset()

    def reset(self) -> None:
        """Back to 0 with no events (before each movement)."""
        self.touch, self.ever_set, self._count, self._k = False, False, 0, -1
        self.events: list[tuple[int, bool]] = []

    def update(self, error: float) -> bool:
        """Enter one sample of the error; return the debounced output."""
        self._k += 1
        crossed = abs(float(error)) > self.threshold
        self._count = self._count + 1 if crossed != self.touch else 0
        if self._count >= self.debounce:
            self.touch, self._count = crossed, 0
            self.events.append((self._k, crossed))
            self.ever_set = self.ever_set or crossed
        return self.touch
