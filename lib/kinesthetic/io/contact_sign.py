"""The contact direction of a finger: the sign of its p → y gain, carried through the chain.

A finger whose curvature reading rises as it curls (the dissertation's resistive sensors) has
sign +1; one whose reading falls has sign -1. An object in the way keeps the finger from curling,
so the tracking error e = ref − y moves in the direction of the sign: ``sign * e`` is the
*contact-direction error*, positive in contact for either sensor. An excursion of the opposite
sign (a release transient, the PI unwinding after a block) is never a contact.

The sign comes from, in this order of authority: ``setup.json`` ``contact_sign`` (declared), then
what the chain derived — notebook 04's identified DC gain and notebook 01's free-relation slope,
each written in its results JSON as ``contact_sign`` — and, for closed-loop logs alone, the slope
of y on the measured pressure. A derived sign that disagrees with the declared one, or two
derived signs that disagree, is an error naming both.

Dissertation: §5.2 (ΔR rises with p for the resistive sensors), §6.4, §7.5 (e = r − y, |e| > T).
Hand-written: a sign and its provenance; no library carries this convention.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from kinesthetic.io.results import read_results

__all__ = [
    "ContactSign",
    "SignError",
    "of_value",
    "resolve",
    "slope_of",
    "plant_gain",
    "from_chain",
    "for_dataset",
    "RESULTS_KEY",
]

RESULTS_KEY = "contact_sign"  #: the key every results JSON carries: {"sign": ±1, "source": ...}
DERIVING_NOTEBOOKS = ("04_arx_identification", "01_static_fits_lyapunov")


class SignError(ValueError):
    """Declared and derived contact signs disagree, or the data give none."""


@dataclass(frozen=True)
class ContactSign:
    """The contact direction and where it came from."""

    sign: int
    source: str

    def __post_init__(self) -> None:
        if self.sign not in (1, -1):
            raise ValueError(f"contact sign must be +1 or -1, got {self.sign!r}")

    @property
    def word(self) -> str:
        """'rising' (+1) or 'falling' (-1): how the reading moves as the finger curls."""
        return "rising" if self.sign > 0 else "falling"

    def to_json(self) -> dict:
        return {"sign": self.sign, "source": self.source}

    def contact_error(self, error):
        """The tracking error in the contact direction, ``sign * error`` (positive in contact)."""
        return self.sign * np.asarray(error, dtype=float)


def of_value(value: float, what: str) -> int:
    """The sign (+1/-1) of a gain or slope ``value``; ``what`` names it in the error.

    Raises:
        SignError: the value is zero or not finite (no direction).
    """
    v = float(value)
    if not math.isfinite(v) or v == 0.0:
        raise SignError(f"{what} is {v!r}: it gives no contact direction")
    return 1 if v > 0 else -1


def slope_of(p, y, what: str, min_abs_corr: float = 0.3) -> float:
    """Least-squares slope of ``y`` on ``p`` (a static gain estimate from logs).

    Raises:
        SignError: p does not vary, or |corr(p, y)| < ``min_abs_corr`` (no clear direction).
    """
    p, y = np.asarray(p, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(p) & np.isfinite(y)
    p, y = p[ok], y[ok]
    if p.size < 3 or np.ptp(p) == 0.0 or np.ptp(y) == 0.0:
        raise SignError(f"{what}: the pressure or the signal does not vary; no contact direction")
    corr = float(np.corrcoef(p, y)[0, 1])
    if abs(corr) < min_abs_corr:
        raise SignError(
            f"{what}: corr(p, y) = {corr:.2f} is too weak to give a contact direction; "
            "declare setup.json contact_sign"
        )
    return float(np.polyfit(p, y, 1)[0])


def plant_gain(plant: Mapping) -> float:
    """DC gain G(1) = Σnum / Σden of a setup.json ``extra.plant`` entry (``num``, ``den`` in z)."""
    return float(np.sum(plant["num"]) / np.sum(plant["den"]))


def resolve(declared: int | None, derived: Mapping[str, float]) -> ContactSign:
    """One sign from the declared one (or None) and derived gains ``{source: value}``.

    Raises:
        SignError: a derived sign disagrees with the declared one or with another derived one
            (naming both), or nothing declares or derives a sign.
    """
    signs = {src: of_value(v, src) for src, v in derived.items()}
    if declared is not None:
        for src, s in signs.items():
            if s != declared:
                raise SignError(
                    f"setup.json contact_sign {declared:+d} disagrees with {src} "
                    f"(sign {s:+d}, value {derived[src]:.4g})"
                )
        return ContactSign(int(declared), "setup.json contact_sign")
    if not signs:
        raise SignError("no contact direction: declare setup.json contact_sign (1 or -1)")
    (first, s0), *rest = signs.items()
    for src, s in rest:
        if s != s0:
            raise SignError(
                f"{first} (sign {s0:+d}, value {derived[first]:.4g}) disagrees with "
                f"{src} (sign {s:+d}, value {derived[src]:.4g})"
            )
    return ContactSign(s0, first)


def from_chain(
    declared: int | None,
    results: Mapping[str, Mapping | None],
    fallback: Mapping[str, float] | None = None,
) -> ContactSign:
    """The sign for a notebook downstream of 01/04.

    Args:
        declared: ``Setup.contact_sign`` (None when not declared).
        results: notebook stem → its results dict (``report.read_results``) or None; the
            ``contact_sign`` entries of 04 and 01 are used when present.
        fallback: ``{source: value}`` derived from this notebook's own data (e.g.
            :func:`slope_of` over free-motion logs); checked against the chain's signs too.

    Returns:
        The resolved :class:`ContactSign`; the dissertation's +1 only when declared or derived.
    """
    derived: dict[str, float] = {}
    for stem in DERIVING_NOTEBOOKS:
        entry = (results.get(stem) or {}).get(RESULTS_KEY)
        if entry:
            derived[f"{stem} ({entry.get('source', 'derived')})"] = float(entry["sign"])
    derived.update(fallback or {})
    return resolve(declared, derived)


def for_dataset(
    setup,
    processed_dir: str | os.PathLike,
    slopes: Mapping[str, tuple] | None = None,
    required: bool = True,
) -> ContactSign | None:
    """The contact sign of a dataset, from every source it has; all that give one must agree.

    Sources: setup.json ``contact_sign`` (declared); notebooks 04/01's ``contact_sign`` in
    ``processed_dir``; the DC gain of setup.json ``extra.plant``; and ``slopes``: named ``(x, y)``
    samples of the calling notebook's own logs whose :func:`slope_of` has the contact sign (y on
    the measured pressure over free runs; the controller's command step on the error while
    tracking). Logs that give no clear direction are left out (their reason is named if nothing
    else gives a sign).

    Returns:
        The sign, or None when nothing gives one and not ``required``.
    Raises:
        SignError: two sources disagree (naming both), or none gives a sign and ``required``.

    Dissertation: §5.2, §6.4, §7.5 (the p → y gain whose sign is the contact direction).
    """
    results = {stem: read_results(processed_dir, stem) for stem in DERIVING_NOTEBOOKS}
    estimates: dict[str, float] = {}
    plant = setup.extra.get("plant")
    if plant:
        estimates["DC gain of setup.json extra.plant"] = plant_gain(plant)
    why_not = []
    for source, (x, y) in (slopes or {}).items():
        try:
            estimates[source] = slope_of(x, y, source)
        except SignError as exc:
            why_not.append(str(exc))
    chain = any((r or {}).get(RESULTS_KEY) for r in results.values())
    if setup.contact_sign is None and not (estimates or chain):
        if not required:
            return None
        raise SignError(
            "no contact direction: declare setup.json contact_sign (1 or -1)"
            + "".join(f"; {w}" for w in why_not)
        )
    return from_chain(setup.contact_sign, results, estimates)
