"""One command over a dataset folder: the applicable notebooks in chain order, atomically.

``python -m kinesthetic run DATASET_DIR [--out DIR] [-p name value ...]``: :mod:`.chain` decides
which notebooks the folder allows, :mod:`.parameters` checks every ``-p`` before anything runs,
:mod:`.execute` runs them with papermill into a partial folder renamed at the end,
:mod:`.manifest` records versions, commit, input hashes and every file the run wrote (the only
licence to replace or remove anything), :mod:`.summary` writes the one-page summary.

Used in: kinesthetic.__main__, Makefile (``make reproduce``), README ("Run the notebooks on your own finger").
"""

from kinesthetic.runner.execute import Prepared, RunError, default_out, execute, prepare

__all__ = ["Prepared", "RunError", "default_out", "execute", "prepare"]
