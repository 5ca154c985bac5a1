"""The soft finger of the Ch. 7 datasets, and its parameters the dissertation does not print.

Every Ch. 7 physics dataset (``ch7_contact``, ``ch7_maps``, ``ch7_orientations`` and the contact
runs of ``ch7_free_motion``) builds :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger`
through :func:`soft_finger`. :data:`UNPUBLISHED` lists the finger's calibrated or chosen values
that no equation prints (mass, damping, moment per kPa, regulator lag, sensor gain, friction,
noise), with their shipped values from
:class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics`. A sensitivity sample
(``python -m kinesthetic.sim.virtual_lab NAME --physics JSON``) generates a dataset inside
:func:`varied`, which makes every finger built in it take the sample's values; outside it (the
shipped datasets) the finger is the default one. A context rather than a parameter through every
helper: the finger is built in a dozen helpers of four generators, two of them cached
(:func:`cached` keys their caches on the values in force).

The segment stiffness follows the mass (:func:`varied`): the calibration pins it to the printed
rest pose (the deflated finger's tip 0.0358 m above the table, §5.3.2, which notebook 07 checks as
an input), and the sag depends on their ratio only. Not varied: the sensor offset (the zero of the
reading, which puts the deflated finger near y = 0: a relative spread of a zero is not a scale),
the geometry and mount (printed or the Ch. 5 arc), the solver settings, the base servos.

Dissertation: §7.2–7.5 (the finger's parameters are not printed).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import cache, wraps
from typing import Any

from kinesthetic.io.scenes import Scene
from kinesthetic.sim.plants.soft_finger import SoftFinger, SoftFingerPhysics

__all__ = ["UNPUBLISHED", "soft_finger", "varied", "cached"]

_SHIPPED = SoftFingerPhysics()
#: the soft finger's parameters no equation prints, with their shipped values
UNPUBLISHED: dict[str, float] = {
    k: float(getattr(_SHIPPED, k))
    for k in (
        "segment_damping_nms_rad",
        "moment_per_kpa_nm",
        "regulator_tau_s",
        "sensor_gain_kohm_m",
        "mass_kg",
        "friction",
        "noise_std_kohm",
    )
}
_values: dict[str, float] = {}  # the values in force (empty: the shipped finger)


@contextmanager
def varied(physics: dict[str, float] | None) -> Iterator[None]:
    """Within the block every :func:`soft_finger` takes ``physics`` (names of :data:`UNPUBLISHED`),
    its segment stiffness scaled with its mass (the printed rest pose kept).

    Raises:
        ValueError: a name that is not one of :data:`UNPUBLISHED`.
    """
    unknown = sorted(set(physics or {}) - set(UNPUBLISHED))
    if unknown:
        raise ValueError(
            f"physics {unknown}: not unpublished soft-finger parameters {sorted(UNPUBLISHED)}"
        )
    before = dict(_values)
    _values.clear()
    _values.update({k: float(v) for k, v in (physics or {}).items()})
    if "mass_kg" in _values:
        ratio = _values["mass_kg"] / _SHIPPED.mass_kg
        _values["segment_stiffness_nm_rad"] = _SHIPPED.segment_stiffness_nm_rad * ratio
    try:
        yield
    finally:
        _values.clear()
        _values.update(before)


def soft_finger(scene: str | Scene = "free", **kwargs: Any) -> SoftFinger:
    """``SoftFinger(scene, **kwargs)`` with the values in force; an explicit keyword wins (e.g. a
    noise-free rest reading's ``noise_std_kohm=0``)."""
    return SoftFinger(scene, **{**_values, **kwargs})


def cached(fn: Callable) -> Callable:
    """``functools.cache`` of ``fn`` keyed also on the values in force."""

    @cache
    def keyed(values: tuple, *args: Any) -> Any:
        return fn(*args)

    @wraps(fn)
    def call(*args: Any) -> Any:
        return keyed(tuple(sorted(_values.items())), *args)

    return call
