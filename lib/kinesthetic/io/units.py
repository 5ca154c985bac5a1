"""Units of a dataset's signal and pressure, for labels, axis names and results.

A unit comes from ``setup.json`` ``units`` ({"y": "kOhm", "p": "kPa"}) or, failing that, from a
column's suffix (``R_curv_kohm``, ``p_meas_kpa``, ``y_v``); it is printed in its usual symbol
("kΩ", "V", "mV", "deg", …). An unknown spelling is kept as written.

Dissertation: §5.2 (ΔR in kΩ, p in kPa), §6.3 (curvature in mm), §7.4 (kΩ).
"""

from __future__ import annotations

__all__ = ["pretty", "from_column", "signal_unit", "pressure_unit", "label"]

_SYMBOLS = {
    "kohm": "kΩ",
    "kω": "kΩ",
    "ohm": "Ω",
    "ω": "Ω",
    "mohm": "MΩ",
    "v": "V",
    "mv": "mV",
    "mm": "mm",
    "m": "m",
    "deg": "deg",
    "rad": "rad",
    "hz": "Hz",
    "khz": "kHz",
    "kpa": "kPa",
    "pa": "Pa",
    "psi": "PSI",
    "bar": "bar",
    "n": "N",
    "s": "s",
}


def pretty(unit: str | None) -> str:
    """The usual symbol of ``unit`` ("kOhm" → "kΩ", "v" → "V"); "" for None or empty."""
    if not unit:
        return ""
    return _SYMBOLS.get(str(unit).strip().lower(), str(unit).strip())


def from_column(name: str) -> str:
    """The unit a column name's suffix names (``R_curv_kohm`` → "kΩ"), "" when none is known."""
    if "_" not in name:
        return ""
    suffix = name.rsplit("_", 1)[1].lower()
    return _SYMBOLS.get(suffix, "")


def _declared(setup, key: str) -> str:
    units = setup.get("units", {}) if isinstance(setup, dict) else getattr(setup, "units", {})
    return pretty((units or {}).get(key))


def signal_unit(setup, default: str = "", column: str | None = None) -> str:
    """The curvature signal's unit: setup.json ``units["y"]``, else ``column``'s suffix, else
    ``default`` (prettified). ``setup`` is a :class:`kinesthetic.io.Setup`, a dict or None."""
    return _declared(setup, "y") or (from_column(column) if column else "") or pretty(default)


def pressure_unit(setup, default: str = "", column: str | None = None) -> str:
    """The input's unit: setup.json ``units["p"]``, else ``column``'s suffix (``p_meas_kpa``),
    else ``default`` (prettified)."""
    return _declared(setup, "p") or (from_column(column) if column else "") or pretty(default)


def label(name: str, unit: str) -> str:
    """An axis label, ``"name (unit)"``, or ``name`` alone for a unitless quantity."""
    return f"{name} ({unit})" if unit else name
