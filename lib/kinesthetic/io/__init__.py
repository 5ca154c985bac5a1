"""Reading and validating raw datasets (one loader module per data contract).

Each loader raises :class:`DataError` naming the file and the column; raw data are never
modified.
"""

from kinesthetic.io._validate import (
    REFERENCE_KINDS,
    DataError,
    read_table,
    require_choice,
    require_uniform_time,
)
from kinesthetic.io.characterization import load_characterization  # noqa: F401
from kinesthetic.io.error_runs import ErrorRuns, load_error_runs  # noqa: F401
from kinesthetic.io.identification import load_identification  # noqa: F401
from kinesthetic.io.runs import RunSet, load_runs  # noqa: F401
from kinesthetic.io.setup import Setup, load_setup  # noqa: F401

__all__ = ["REFERENCE_KINDS", "DataError", "read_table", "require_choice", "require_uniform_time"]
