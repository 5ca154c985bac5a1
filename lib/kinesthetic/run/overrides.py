"""``-p name value`` of the command (the overrides): checked against every applicable notebook before any runs.

Each notebook's parameters are read with :func:`papermill.inspect_notebook` (the list that
``papermill --help-notebook`` prints). A value is cast as papermill's CLI casts ``-p``
(``True``/``False``/``None``, int, float, else text), except that a parameter declared ``str``
keeps the text as given (papermill's ``-r``) and one declared ``list`` or ``dict`` is read as YAML
(papermill's ``-y``). The cast value must then match the declared type (an int is accepted for a
float and converted; a bool is never a number) in every applicable notebook that declares it,
and lie in the range or among the choices its comment declares (``# in (0, 1): ...``,
``# one of {a, b}: ...``; :func:`kinesthetic.run.params.parse_range`, the parser ``params.check``
applies inside the notebook).
"""

from __future__ import annotations

import difflib
import logging
from collections.abc import Iterable, Sequence
from pathlib import Path

import nbformat
import papermill as pm
import yaml

from kinesthetic.run.params import ParameterError, Range, declared_ranges

__all__ = ["RUNNER_SET", "declared", "ranges", "cast", "resolve"]

RUNNER_SET = {
    "raw_dir": "DATASET_DIR",
    "processed_dir": "--out",
    "figures_dir": "--out",
}  #: set by the command
_TYPES = {"str": str, "int": int, "float": float, "bool": bool, "list": list, "dict": dict}


def declared(notebook: Path) -> dict[str, str]:
    """``{name: type name}`` of the parameters papermill lists for ``notebook`` (``"None"``: untyped).

    A line papermill cannot parse (e.g. ``=`` in its comment) is not listed, exactly as in
    ``papermill --help-notebook``; papermill's warning about it is silenced here
    (tests/test_notebook_parameters.py reports such lines).
    """
    log = logging.getLogger("papermill.translators")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        found = pm.inspect_notebook(str(notebook))
    finally:
        log.setLevel(level)
    return {name: p["inferred_type_name"] for name, p in found.items()}


def ranges(notebook: Path) -> dict[str, Range]:
    """``{name: Range}`` the comments of ``notebook``'s parameters cell declare."""
    nb = nbformat.read(notebook, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code" and "parameters" in cell.metadata.get("tags", []):
            return declared_ranges(cell.source)
    return {}


def _papermill_cast(text: str) -> object:
    """The cast of papermill's CLI ``-p`` (papermill.cli._resolve_type)."""
    if text in ("True", "False"):
        return text == "True"
    if text == "None":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def cast(name: str, text: str, type_name: str, where: str) -> object:
    """Cast the text of ``-p name text`` for a parameter declared ``type_name`` in notebook ``where``.

    Raises:
        ParameterError: the value does not have the declared type (names the parameter).
    """
    if type_name == "str":
        return text
    if type_name in ("list", "dict"):
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ParameterError(
                f"parameter {name!r} of {where}: {text!r} is not a YAML {type_name} ({exc})"
            ) from None
    else:
        value = _papermill_cast(text)
    expected = _TYPES.get(type_name)
    if expected is None:
        return value
    ok = isinstance(value, expected) and not (expected in (int, float) and isinstance(value, bool))
    if expected is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if not ok:
        raise ParameterError(f"parameter {name!r} of {where} must be {type_name}, got {text!r}")
    return value


def resolve(overrides: Iterable[Sequence[str]], notebooks: Sequence[Path]) -> dict[str, dict]:
    """Check every ``(name, text)`` against the notebooks that will run; return their parameters.

    Returns:
        ``{notebook stem: {name: value}}`` for every notebook in ``notebooks`` (the given
        parameters each notebook declares).

    Raises:
        ParameterError: a name the command sets itself, a name no notebook in ``notebooks``
            declares (with the closest one and the accepted names), a value of the wrong type, or
            one outside the range or choices a notebook declares for it.
    """
    decl = {nb.stem: declared(nb) for nb in notebooks}
    bounds = {nb.stem: ranges(nb) for nb in notebooks}
    accepted = sorted({n for d in decl.values() for n in d} - set(RUNNER_SET))
    out: dict[str, dict] = {nb.stem: {} for nb in notebooks}
    for name, text in overrides:
        if name in RUNNER_SET:
            raise ParameterError(
                f"parameter {name!r} is set by the command (give it as {RUNNER_SET[name]})"
            )
        takers = [stem for stem, d in decl.items() if name in d]
        if not takers:
            close = difflib.get_close_matches(name, accepted, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterError(
                f"unknown parameter {name!r}{hint}: no notebook that runs on this dataset "
                f"({', '.join(s[:2] for s in decl)}) declares it; accepted: {', '.join(accepted)}"
            )
        for stem in takers:
            out[stem][name] = cast(name, text, decl[stem][name], f"notebook {stem}")
            if name in bounds[stem]:
                try:
                    bounds[stem][name].check(name, out[stem][name])
                except ParameterError as exc:
                    raise ParameterError(f"{exc} (declared by notebook {stem})") from None
    return out
