"""Which sections of a notebook run on this dataset: the one switch of the two modes (SPEC §8).

A notebook reproduces a chapter on the shipped data, or runs the same computations on your
finger's records. The mode, and any other condition a section needs (a loop model, contact
truth, …), is decided once, by :class:`Sections`, from the dataset; no cell branches on it.
A cell that belongs to a section says so in its first line, a plain comment::

    # section: reproduction — Fig. 6.9, the Ch. 6 free-run traces

When the section is not selected, the cell's code is not run: the cell prints one line,
``skipped (reproduction): <why>``. The cell stays plain Python (ruff lints it, JupyterLab
highlights it); the selection is an IPython input transformer, installed by
:meth:`Sections.install` (``input_transformers_cleanup``: it sees the cell's source before
IPython parses it). Written by hand: IPython has cell magics, but linters skip their cells.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Sections", "SectionError", "MARKER"]

#: the first line of a cell that belongs to a section: ``# section: NAME`` (an identifier),
#: optionally followed by `` — what the section shows``
MARKER = re.compile(r"#\s*section:\s*(?P<name>[A-Za-z_]\w*)\s*(?:—.*)?$")


class SectionError(NameError):
    """A cell names a section its notebook never declared."""


@dataclass(frozen=True)
class _Condition:
    selected: bool
    why_not: str


class Sections:
    """The sections a notebook runs, each with the reason it is skipped when it is not.

    ``Sections(reproduction=(is_reproduction, "the dataset reproduces no chapter"),
    loop_model=(S is not None, "setup.json has no controllers or extra.plant"))``; then
    :meth:`install` in the notebook's set-up cell. Installing again (a re-run cell) replaces the
    previous notebook's switch.
    """

    def __init__(self, **conditions: tuple[bool, str]) -> None:
        for name, value in conditions.items():
            if not (isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str)):
                raise TypeError(
                    f"section {name!r}: give (selected, why it is skipped), not {value!r}"
                )
        self._conditions = {name: _Condition(bool(s), why) for name, (s, why) in conditions.items()}

    def add(self, **conditions: tuple[bool, str]) -> Sections:
        """Declare further sections, whose condition is known only part-way through the
        notebook (a computed result: a gain exists, a model was identified); returns self.

        Raises:
            ValueError: a section declared twice.
        """
        again = sorted(set(conditions) & set(self._conditions))
        if again:
            raise ValueError(f"section(s) {again} are already declared")
        self._conditions.update(Sections(**conditions)._conditions)
        return self

    def __getitem__(self, name: str) -> bool:
        """Whether section ``name`` runs (for library calls that take the mode as an argument)."""
        return self._condition(name).selected

    def _condition(self, name: str) -> _Condition:
        if name not in self._conditions:
            raise SectionError(
                f"section {name!r} is not declared; this notebook's sections: {sorted(self._conditions)}"
            )
        return self._conditions[name]

    def skip_line(self, name: str) -> str | None:
        """The one line a skipped cell of section ``name`` prints, or None when it runs."""
        c = self._condition(name)
        return None if c.selected else f"skipped ({name}): {c.why_not}"

    def transform(self, lines: list[str]) -> list[str]:
        """IPython cleanup transformer: a cell of an unselected section becomes its skip line."""
        first = next((ln.strip() for ln in lines if ln.strip()), "")
        match = MARKER.match(first)
        if match is None:
            return lines
        name = match["name"]
        line = self.skip_line(name)  # an undeclared name raises SectionError: the cell fails
        return lines if line is None else [f"print({line!r})\n"]

    def summary(self) -> dict[str, str]:
        """Section → "runs" or the reason it is skipped (for the results JSON and the summary)."""
        return {
            n: "runs" if c.selected else f"skipped: {c.why_not}"
            for n, c in self._conditions.items()
        }

    def install(self) -> Sections:
        """Make this the running IPython's section switch (no-op outside IPython); returns self."""
        try:
            from IPython import get_ipython
        except ImportError:  # pragma: no cover - IPython is in environment.txt
            return self
        shell = get_ipython()
        if shell is None:
            return self
        cleanup = shell.input_transformers_cleanup
        cleanup[:] = [t for t in cleanup if not isinstance(getattr(t, "__self__", None), Sections)]
        cleanup.append(self.transform)
        return self
