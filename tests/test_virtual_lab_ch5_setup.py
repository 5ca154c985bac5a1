"""data/raw/ch5_closed_loop/setup.json: regenerated identically, and it describes the logged runs."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.controllers import from_entry
from kinesthetic.io import load_runs, load_setup
from kinesthetic.paths import RAW_DIR

COMMITTED = RAW_DIR / "ch5_closed_loop"


def test_readme_describes_the_setup():
    assert "## setup.json" in (COMMITTED / "README.md").read_text()


def test_setup_declares_the_controller_and_threshold_of_every_run():
    setup, runs = load_setup(COMMITTED), load_runs(COMMITTED)
    assert setup.reproduces == "ch5" and setup.simulated and setup.h_s == 0.2
    assert setup.actuator_limits == (0.0, 50.0)
    # Kc = 0.07 PSI/kΩ = 0.07 · 6.894757 kPa/kΩ, zero at +0.955 (Eq. 5.7 with the sign corrected)
    entry = setup.controller_entry()
    assert entry["num"][0] == pytest.approx(0.07 * 6.894757, rel=1e-12)
    assert -entry["num"][1] / entry["num"][0] == pytest.approx(0.955, rel=1e-12)
    for name in runs.meta.index:
        meta = runs.meta.loc[name]
        if not np.isnan(meta["threshold"]):
            assert setup.threshold(meta["reference_kind"]) == pytest.approx(
                meta["threshold"], abs=1e-12
            )
        ctrl = from_entry(setup.controller_entry(meta["controller"]))
        run = runs.run(name)
        replay = np.array([ctrl.step(e) for e in run["error"]])
        # the log keeps 10 significant digits; the double integrator sums their rounding (1e-3 kPa in 20 s)
        assert np.max(np.abs(replay - run["p_cmd_kpa"])) < 1e-2, name
    level = float(runs.meta.loc["touch_firm", "contact_level_kohm"])
    assert setup.extra["box"]["contact_level_kohm"] == pytest.approx(level, rel=1e-9)
