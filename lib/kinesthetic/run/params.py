"""Notebook parameters: unknown names, wrong types and derived output folders, checked once.

papermill injects ``-p name value`` as a cell of plain assignments after the cell tagged
``parameters``, whether or not the notebook declares ``name``; a typo would then run the
notebook on its defaults. :func:`check` reads that injected cell back from IPython's input
history (its source starts with ``# Parameters``), compares it with the names the parameters
cell declares with a type annotation (``raw_dir: str = ...``), and stops on the first mistake.

A parameter with a range or a set of choices declares it at the start of its comment, before
a colon: ``confidence: float = 0.95  # in (0, 1): confidence level`` (an interval, brackets
``( ) [ ]`` mixed, bounds numbers or ``inf`` / ``-inf``) or
``offsets: str = "mean"  # one of {none, mean, linear}: operating point removed``.
:func:`check` enforces it on the value (on every element of a list), :func:`declared_ranges`
reads it from the parameters cell's source (the run command's pre-flight uses the same parser).

``smoke`` (re-exported from :mod:`kinesthetic.paths`) gives a parameters cell its smoke default in
one assignment, ``smoke: bool = params.smoke()``: papermill's ``--help-notebook`` skips any
parameter line with more than one ``=`` (``== "1"`` counts).
"""

from __future__ import annotations

import ast
import difflib
import io
import math
import re
import tokenize
from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass
from pathlib import Path

from kinesthetic.paths import resolve, smoke

__all__ = [
    "ParameterError",
    "Range",
    "check",
    "declared_ranges",
    "injected_names",
    "parse_range",
    "smoke",
]

INJECTED_HEADER = "# Parameters"  #: first line of the cell papermill injects
AUTO = "auto"  #: value of a secondary dataset parameter that follows raw_dir
_DERIVED = {"processed_dir": Path("data/processed"), "figures_dir": Path("figures")}
_TYPES = {str, int, float, bool, list, dict}


class ParameterError(ValueError):
    """A notebook parameter that is unknown or of the wrong type."""


_INTERVAL = re.compile(r"in\s*([\[(])\s*([^,\[\]()]+?)\s*,\s*([^,\[\]()]+?)\s*([\])])\s*(?::|$)")
_CHOICES = re.compile(r"one of\s*\{([^}]*)\}\s*(?::|$)")


@dataclass(frozen=True)
class Range:
    """The range a parameter's comment declares: an interval, or a set of choices."""

    text: str  #: as declared, e.g. ``in (0, 1)`` or ``one of {mean, linear}``
    low: float = -math.inf
    high: float = math.inf
    low_closed: bool = False
    high_closed: bool = False
    choices: tuple[str, ...] | None = None

    def _inside(self, x: float) -> bool:
        above = x >= self.low if self.low_closed else x > self.low
        below = x <= self.high if self.high_closed else x < self.high
        return above and below

    def _choice(self, value: object) -> bool:
        if isinstance(value, str):
            return value in self.choices
        for c in self.choices:
            try:
                if float(c) == value:
                    return True
            except ValueError:
                pass
        return False

    def check(self, name: str, value: object) -> None:
        """Raise ParameterError when ``value`` (or an element of a list value) is outside the range."""
        for v in value if isinstance(value, list) else [value]:
            if self.choices is not None:
                if isinstance(v, bool) or not self._choice(v):
                    close = difflib.get_close_matches(str(v), self.choices, n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise ParameterError(f"parameter {name!r} must be {self.text}, got {v!r}{hint}")
            elif (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or math.isnan(v)
                or not self._inside(v)
            ):
                raise ParameterError(f"parameter {name!r} must be {self.text}, got {v!r}")


def parse_range(comment: str) -> Range | None:
    """The :class:`Range` declared at the start of a parameter's comment, or None.

    Raises:
        ValueError: an interval whose bounds are not numbers, or whose low bound exceeds the high one.
    """
    text = comment.strip().lstrip("#").strip()
    m = _CHOICES.match(text)
    if m:
        choices = tuple(c.strip().strip("'\"") for c in m.group(1).split(",") if c.strip())
        return Range(f"one of {{{', '.join(choices)}}}", choices=choices)
    m = _INTERVAL.match(text)
    if not m:
        return None
    try:
        low, high = float(m.group(2)), float(m.group(3))
    except ValueError:
        raise ValueError(f"range {m.group(0)!r}: the bounds must be numbers, inf or -inf") from None
    if not low <= high:
        raise ValueError(f"range {m.group(0)!r}: the low bound exceeds the high one")
    return Range(
        f"in {m.group(1)}{m.group(2)}, {m.group(3)}{m.group(4)}",
        low,
        high,
        m.group(1) == "[",
        m.group(4) == "]",
    )


def declared_ranges(source: str) -> dict[str, Range]:
    """``{name: Range}`` of the annotated assignments in ``source`` whose comment declares one.

    A comment on any line of a multi-line assignment counts (ruff may wrap a long line).
    """
    try:
        tree = ast.parse(source)
        tokens = list(tokenize.generate_tokens(io.StringIO(source).readline))
    except (SyntaxError, tokenize.TokenError):
        return {}
    comments = {t.start[0]: t.string for t in tokens if t.type == tokenize.COMMENT}
    found = {}
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            for line in range(node.lineno, (node.end_lineno or node.lineno) + 1):
                declared = parse_range(comments[line]) if line in comments else None
                if declared is not None:
                    found[node.target.id] = declared
                    break
    return found


def _cell_ranges(history: list[str], declared: Mapping[str, type]) -> dict[str, Range]:
    """The ranges of the parameters cell: the first cell in ``history`` that annotates a parameter."""
    for source in history:
        if source.lstrip().startswith(INJECTED_HEADER):
            continue
        try:
            tree = ast.parse(source)
        except SyntaxError:
            continue
        if any(
            isinstance(n, ast.AnnAssign)
            and isinstance(n.target, ast.Name)
            and n.target.id in declared
            for n in tree.body
        ):
            return declared_ranges(source)
    return {}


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
            declared name), a value whose type differs from its annotation, or a value outside
            the range or choices its comment declares (``# in (0, 1): ...``).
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
    for name, declared_range in _cell_ranges(list(namespace.get("In", [])), declared).items():
        if name in declared:
            declared_range.check(name, namespace[name])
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
