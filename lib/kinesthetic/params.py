"""Notebook parameters: unknown names, wrong types and derived output folders, checked once.

papermill injects ``-p name value`` as a cell of plain assignments after the cell tagged
``parameters``, whether or not the notebook declares ``name``; a typo would then run the
notebook on its defaults. :func:`check` reads that injected cell back from IPython's input
history (its source starts with ``# Parameters``), compares it with the names the parameters
cell declares with a type annotation (``raw_dir: str = ...``), and stops on the first mistake.

``smoke`` (re-exported from :mod:`kinesthetic.paths`) gives a parameters cell its smoke default in
one assignment, ``smoke: bool = params.smoke()``: papermill's ``--help-notebook`` skips any
parameter line with more than one ``=`` (``== "1"`` counts).

Used in: every notebook's first cell after the parameters cell.
"""

from __future__ import annotations

import ast
import difflib
from collections.abc import Mapping, MutableMapping
from pathlib import Path

from kinesthetic.paths import resolve, smoke

__all__ = ["ParameterError", "check", "injected_names", "smoke"]

INJECTED_HEADER = "# Parameters"  #: first line of the cell papermill injects
AUTO = "auto"  #: value of a secondary dataset parameter that follows raw_dir
_DERIVED = {"processed_dir": Path("data/processed"), "figures_dir": Path("figures")}
_TYPES = {str, int, float, bool, list, dict}


class ParameterError(ValueError):
    """A notebook parameter that is unknown or of the wrong type."""


def injected_names(history: list[str]) -> list[str]:
    """Names assigned by the most recent papermill-injected cell in ``history`` (IPython's ``In``)."""
    for source in reversed(history):
        if source.lstrip().startswith(INJECTED_HEADER):
            tree = ast.parse(source)
            return [
                t.id
                for node in tree.body
                if isinstance(node, ast.Assign)
                for t in node.targets
                if isinstance(t, ast.Name)
            ]
    return []


def _type_ok(value: object, annotation: type) -> bool:
    if annotation is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if annotation is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, annotation)


def check(namespace: MutableMapping, shipped: Mapping[str, str] | None = None) -> dict:
    """Validate a notebook's parameters in place and return them.

    Args:
        namespace: the notebook's ``globals()`` (read: ``__annotations__``, ``In``, the values;
            written: the derived folders and the resolved secondary datasets).
        shipped: the shipped defaults, ``{"raw_dir": "data/raw/ch5_fingers", "ch4_raw_dir": ...}``.
            A ``str`` parameter set to ``"auto"`` becomes its shipped folder when ``raw_dir`` is
            the shipped one, and ``""`` (skipped) for any other dataset.

    ``processed_dir`` / ``figures_dir`` left ``""`` become ``data/processed/<dataset>`` and
    ``figures/<dataset>``, the dataset being the folder name of ``raw_dir``.

    Returns:
        ``{name: value}`` of every declared parameter after resolution.

    Raises:
        ParameterError: an injected name the parameters cell does not declare (with the closest
            declared name), or a value whose type differs from its annotation.
    """
    declared = {k: v for k, v in namespace.get("__annotations__", {}).items() if v in _TYPES}
    for name in injected_names(list(namespace.get("In", []))):
        if name not in declared:
            close = difflib.get_close_matches(name, declared, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterError(
                f"unknown parameter {name!r}{hint}; this notebook accepts: {', '.join(declared)}"
            )
    for name, annotation in declared.items():
        if name not in namespace:
            raise ParameterError(f"parameter {name!r} is declared but has no value")
        if not _type_ok(namespace[name], annotation):
            raise ParameterError(
                f"parameter {name!r} must be {annotation.__name__}, "
                f"got {type(namespace[name]).__name__} {namespace[name]!r}"
            )
    shipped = dict(shipped or {})
    raw = namespace.get("raw_dir")
    is_shipped = (
        isinstance(raw, str)
        and "raw_dir" in shipped
        and resolve(raw) == resolve(shipped["raw_dir"])
    )
    resolved = []
    for name, value in list(namespace.items()):
        if name in declared and name in shipped and name != "raw_dir" and value == AUTO:
            namespace[name] = shipped[name] if is_shipped else ""
            resolved.append(f"{name} = {namespace[name] or 'none'!r}")
    for name, base in _DERIVED.items():
        if name in declared and namespace[name] == "" and isinstance(raw, str):
            namespace[name] = str(base / resolve(raw).name)
            resolved.append(f"{name} = {namespace[name]!r}")
    if resolved:
        print("parameters resolved: " + ", ".join(resolved))
    return {name: namespace[name] for name in declared}
