"""Simulated characterization datasets: byte-identical regeneration and the promised contents."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import load_characterization
from kinesthetic.ledger import paper
from kinesthetic.paths import RAW_DIR
from kinesthetic.sensing.static import Fit, fit_poly
from kinesthetic.sim.virtual_lab import DATASETS
from kinesthetic.sim.virtual_lab.characterization import CH4, CH5, free_correction

NAMES = ["ch4_harvard_ssa", "ch5_fingers"]


@pytest.mark.parametrize("name", NAMES)
def test_registered_small_and_simulated(name):
    assert name in DATASETS
    assert all(p.stat().st_size < 2_000_000 for p in (RAW_DIR / name).iterdir())
    assert "SIMULATED" in (RAW_DIR / name / "README.md").read_text()


def test_ch5_contents():
    df = load_characterization(RAW_DIR / "ch5_fingers")
    assert sorted(df["finger"].unique()) == ["finger1", "finger2"]
    assert set(zip(df["condition"], df["object"])) == {
        ("free", ""),
        ("blocked", "flat"),
        ("blocked", "post"),
        ("blocked", "tube"),
    }
    steps = np.unique(df["pressure_kpa"])
    # 0, 0.7, …, 49.7 (72 steps) and the 50 kPa limit
    assert steps.size == 73 and steps[-1] == 50 and np.allclose(np.diff(steps[:-1]), 0.7)
    assert (df.groupby(["finger", "condition", "object", "pressure_kpa"]).size() == 5).all()
    assert "f_curv_hz" in df and "f_force_hz" in df and "dR_force_kohm" in df
    # ΔR(0) of the free data is 0 by definition; ΔR(50) of finger1 near (5.2) at 50 kPa = 145.24 kΩ (by hand)
    f1 = df[(df["finger"] == "finger1") & (df["condition"] == "free")]
    assert f1.loc[f1["pressure_kpa"] == 0, "dR_curv_kohm"].mean() == pytest.approx(0, abs=1e-9)
    assert f1.loc[f1["pressure_kpa"] == 50, "dR_curv_kohm"].mean() == pytest.approx(145.24, abs=3)


def test_ch4_contents():
    df = load_characterization(RAW_DIR / "ch4_harvard_ssa")
    steps = np.unique(df["pressure_kpa"])
    assert steps[0] == 0 and steps[-1] == 165
    free_force = df.loc[df["condition"] == "free", "dR_force_kohm"]
    assert abs(free_force.mean()) < 0.1 and free_force.std() < 0.5  # ΔRtf ≈ 0 (§4.3)
    blocked = df[(df["condition"] == "blocked") & (df["pressure_kpa"] == 165)]
    # (4.2) at 165: 0.4619·e^(6.20895) = 0.4619·497.17 = 229.6 kΩ; (4.3): 0.0055·27225 + 0.019·165 + 5.5 = 158.4 kΩ
    assert blocked["dR_force_kohm"].mean() == pytest.approx(229.6, rel=0.02)
    assert blocked["dR_curv_kohm"].mean() == pytest.approx(158.4, rel=0.02)


@pytest.mark.parametrize(
    "key, steps", [("ch4.curv_free", CH4["steps_kpa"]), ("ch5.curv_free", CH5["steps_kpa"])]
)
def test_free_correction_keeps_the_published_fit(key, steps):
    coeffs = paper.value(key)
    rel = Fit.poly(coeffs, source=key)
    delta = free_correction(rel, steps)
    truth = rel(steps) + delta
    assert truth[steps == 0][0] == pytest.approx(0, abs=1e-12)  # ΔR(0) = 0
    np.testing.assert_allclose(
        fit_poly(steps, truth, len(coeffs) - 1).coefficients, coeffs, rtol=1e-8, atol=1e-10
    )
