"""Simulated fingers ("virtual lab"), all with the interface of :class:`kinesthetic.plants.base.Plant`.

MuJoCo is imported only by ``kinesthetic.plants.mujoco_finger``, so controllers, detectors and
the loop never depend on it.
"""

from kinesthetic.plants.base import Plant

__all__ = ["Plant", "MujocoFinger"]


def __getattr__(name: str):
    """Lazy export: ``kinesthetic.plants.MujocoFinger`` imports MuJoCo only when first used."""
    if name == "MujocoFinger":
        from kinesthetic.plants.mujoco_finger import MujocoFinger

        return MujocoFinger
    raise AttributeError(f"module 'kinesthetic.plants' has no attribute {name!r}")
