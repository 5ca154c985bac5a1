"""Simulated fingers ("virtual lab"), all with the interface of :class:`kinesthetic.sim.plants.base.Plant`.

MuJoCo is imported only by ``kinesthetic.sim.plants.mujoco_finger``, so controllers, detectors and
the loop never depend on it.
"""

from kinesthetic.sim.plants.base import Plant

__all__ = ["Plant", "MujocoFinger"]


def __getattr__(name: str):
    """Lazy export: ``kinesthetic.sim.plants.MujocoFinger`` imports MuJoCo only when first used."""
    if name == "MujocoFinger":
        from kinesthetic.sim.plants.mujoco_finger import MujocoFinger

        return MujocoFinger
    raise AttributeError(f"module 'kinesthetic.sim.plants' has no attribute {name!r}")
