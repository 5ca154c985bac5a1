"""The virtual lab's command (``python -m kinesthetic.sim.virtual_lab ARGS``) run in this process.

``kinesthetic.run.sensitivity`` asks the lab through its command (``_lab``), one interpreter per
question, each importing the generator afresh. Tests that check what the study reads replace
``_lab`` by :func:`in_process`: the same ``main`` (argument parsing, the printed JSON), without
the new interpreter. tests/test_sensitivity.py still asks the real command once.
"""

from __future__ import annotations

import contextlib
import io
import sys
from unittest import mock


def in_process(*args: str) -> str:
    """The standard output of the lab's ``main`` given ``args``."""
    from kinesthetic.sim.virtual_lab.__main__ import main

    with (
        mock.patch.object(sys, "argv", ["kinesthetic.sim.virtual_lab", *map(str, args)]),
        contextlib.redirect_stdout(io.StringIO()) as out,
    ):
        main()
    return out.getvalue()
