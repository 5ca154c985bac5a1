"""setup.json of ch7_free_motion and ch6_free_errors: regenerates byte-identically and says what the logs ran with."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest

from kinesthetic.control.controllers import from_entry
from kinesthetic.io import load_runs, load_setup
from kinesthetic.paths import RAW_DIR


def test_ch7_free_motion_setup_holds_the_published_loop():
    committed = RAW_DIR / "ch7_free_motion"
    setup = load_setup(committed)
    assert (
        setup.reproduces == "ch7" and setup.simulated is True and setup.h_s == pytest.approx(0.15)
    )
    assert setup.thresholds == {"constant": 4.0, "triangle": 22.0}  # §7.5.2
    # the controller entry is the one the runs name, and is Kc·h (z − 0.35)(z − 0.85)/(z − 1)², Kc = 0.25, h = 0.15
    assert set(load_runs(committed).meta["controller"]) == set(setup.controllers)
    D = from_entry(setup.controller_entry())
    assert np.allclose(D.num, 0.25 * 0.15 * np.poly([0.35, 0.85]), rtol=1e-12, atol=0)
    assert np.allclose(D.den, [1, -2, 1]) and (D.u_min, D.u_max) == (0.0, 50.0)
    # the plant of extra.plant: Eq. (7.10)–(7.11), DC gain ≈ 43.5 kΩ/kPa
    plant = setup.extra["plant"]
    G = ct.tf(plant["num"], plant["den"], plant["h_s"])
    assert float(ct.dcgain(G)) == pytest.approx((26.85 - 0.2633) / (1 - 0.4305 + 0.04118), rel=1e-9)
    assert float(ct.dcgain(G)) == pytest.approx(43.5, abs=0.1)
    tri = setup.references["triangle"]
    assert tri["high"] - tri["low"] == pytest.approx(193.0) and tri["period_s"] == 6.0


def test_ch6_free_errors_setup_holds_the_suite_controller():
    design = json.loads((RAW_DIR / "ch6_multilink" / "controller.json").read_text())
    committed = RAW_DIR / "ch6_free_errors"
    setup = load_setup(committed)
    assert setup.reproduces == "ch6" and setup.thresholds == {
        "constant": 1.0,
        "triangle": 3.0,
    }  # §6.4.2
    # the same controller (label and polynomials) as the suite it repeats
    suite = load_setup(RAW_DIR / "ch6_multilink")
    assert (
        setup.controller_entry() == suite.controller_entry()
        and setup.default_controller == suite.default_controller
    )
    plant = setup.extra["plant"]
    assert float(ct.dcgain(ct.tf(plant["num"], plant["den"], plant["h_s"]))) == pytest.approx(
        design["dcgain_mm_per_p"], rel=1e-9
    )
