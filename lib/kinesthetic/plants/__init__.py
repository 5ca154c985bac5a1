"""Simulated fingers ("virtual lab"), all with the interface of :class:`kinesthetic.plants.base.Plant`.

MuJoCo is imported only by ``kinesthetic.plants.mujoco_finger``, so controllers, detectors and
the loop never depend on it.
"""

from kinesthetic.plants.base import Plant

__all__ = ["Plant"]
