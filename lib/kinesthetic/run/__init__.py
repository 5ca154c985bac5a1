"""Running the chain: notebook parameters (:mod:`.params`), the run command and batches.

``python -m kinesthetic run DATASET_DIR [--out DIR] [-p name value ...]``: :mod:`.chain` decides
which notebooks the folder allows, :mod:`.parameters` checks every ``-p`` before anything runs,
:mod:`.execute` runs them with papermill into a partial folder renamed at the end,
:mod:`.manifest` records versions, commit, input hashes and every file the run wrote (the only
licence to replace or remove anything), :mod:`.summary` writes the one-page summary;
:mod:`.batch` maps the chain or Monte-Carlo chunks over a Dask cluster.
"""
