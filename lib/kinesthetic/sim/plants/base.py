"""The interface shared by every simulated (or real) finger driven by ``kinesthetic.control.loop``."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class Plant(Protocol):
    """A finger sampled at ``dt``: the loop calls ``reset`` once, then ``step`` every sample.

    Attributes:
        dt: sample period in s (the controller's sample time).
        pressure_unit: ``"kpa"`` for pneumatic fingers, ``""`` for a dimensionless input
            (the MuJoCo finger's p ∈ [0, 2]); the loop names its log columns after it.
        truth: ground truth after the last step — at least ``contact`` (bool) and ``p_meas``
            (the pressure actually applied); plants with a moving base add ``base_xyz_m``.
    """

    dt: float
    pressure_unit: str
    truth: dict[str, Any]

    def reset(self) -> float:
        """Return the plant to rest and return the sensor signal there."""

    def step(self, p: float) -> float:
        """Apply command ``p`` for one sample period and return the sensor signal at its end."""
