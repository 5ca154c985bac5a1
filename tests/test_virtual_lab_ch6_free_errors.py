"""virtual_lab ch6_free_errors: regeneration (statistics; exact bytes on one machine) and contents."""

from __future__ import annotations

import numpy as np

from kinesthetic.io import load_error_runs, load_runs
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import ch6_free_errors as lab

COMMITTED = RAW_DIR / "ch6_free_errors"


def test_repeats_the_twenty_suite_runs_with_new_seeds():
    data = load_error_runs(COMMITTED)
    meta = data.meta
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 2_000_000
    assert len(meta) == 20 * lab.REPEATS and set(meta["role"]) == {"free"}
    assert meta["seed"].nunique() == len(meta)
    assert (meta["suite_run"].value_counts() == lab.REPEATS).all()
    assert not data.samples["contact_truth"].any()
    # same runs as the suite: per-kind maxima within 10 % of the suite's (the seed only moves the sensor noise)
    suite = load_runs(RAW_DIR / "ch6_multilink")
    s = suite.samples[
        suite.samples["run"].isin(suite.select(task="free_motion")) & (suite.samples["t_s"] > 6.0)
    ]
    s = s.merge(suite.meta[["reference_kind"]], left_on="run", right_index=True)
    for kind in ("constant", "triangle"):
        extra = max(
            np.abs(e).max() for e in data.arrays(data.select(reference_kind=kind), t_min=6.0)
        )
        top = s.loc[s["reference_kind"] == kind, "error"].abs().max()
        assert abs(extra - top) < 0.1 * top + 0.02, kind
