"""The task vocabulary of closed-loop logs: the ``task`` column of ``runs_meta.csv``.

One set of names for notebooks 03, 06, 07, 08, 09 and the run command's plan. The Ch. 5 datasets'
names are kept as aliases: a log may say ``touch_firm`` or ``firm_touch``; :func:`canonical` gives
the name every notebook selects on. A task no notebook knows is an error listing the accepted names.

Dissertation: §5.3 (tracking, saturation, light/firm touch), §6.4–6.5 and §7.5–7.6 (free motion,
firm touch, drag, tap, raster).
"""

from __future__ import annotations

__all__ = ["TASKS", "ALIASES", "FREE_TASKS", "CONTACT_TASKS", "canonical", "accepted"]

TASKS = {
    "free_motion": "free-space runs: the reference tracked with nothing in the way",
    "tracking": "free-space tracking in a declared orientation (Fig. 5.6, 7.6)",
    "saturation": "free-space tracking into the command limit (anti-windup, §5.3.2)",
    "light_touch": "the finger curls onto an object and rests on it lightly",
    "firm_touch": "the finger is blocked by an object while the reference keeps rising",
    "drag": "the base moves the curled finger across objects (edges)",
    "tap": "repeated touches of one object",
    "raster": "passes over a table scene (workspace maps)",
}  #: canonical task → meaning
ALIASES = {"free": "free_motion", "touch_light": "light_touch", "touch_firm": "firm_touch"}
FREE_TASKS = ("free_motion", "tracking", "saturation")  #: runs with nothing in the way
CONTACT_TASKS = ("light_touch", "firm_touch", "drag", "tap")


def accepted() -> list[str]:
    """Every name a log may use: the canonical tasks, then the aliases."""
    return [*TASKS, *ALIASES]


def canonical(task: str, where: str = "runs_meta.csv: task") -> str:
    """The canonical name of ``task`` (an alias maps to its task).

    Raises:
        ValueError: naming ``where``, the task and the accepted names.
    """
    name = str(task).strip()
    if name in TASKS:
        return name
    if name in ALIASES:
        return ALIASES[name]
    raise ValueError(f"{where}: unknown task {name!r}; accepted: {accepted()}")
