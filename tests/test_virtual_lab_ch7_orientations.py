"""virtual_lab ch7_orientations: a small, labelled dataset, gravity from the soft finger's physics, and a
secondary dataset that the run command does not run notebooks on by itself (its byte-identical
regeneration is tests/test_regeneration.py)."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.loop import run_loop
from kinesthetic.io import load_runs, load_setup
from kinesthetic.paths import RAW_DIR
from kinesthetic.run import chain
from kinesthetic.sim.virtual_lab import ch7_orientations as lab

COMMITTED = RAW_DIR / "ch7_orientations"


def test_the_dataset_is_small_and_says_it_is_simulated():
    names = sorted(p.name for p in COMMITTED.iterdir())
    assert names == ["README.md", "runs.csv", "runs_meta.csv", "setup.json"]
    assert sum((COMMITTED / n).stat().st_size for n in names) < 300_000
    assert "SIMULATED" in (COMMITTED / "README.md").read_text()


def test_six_runs_three_orientations_two_references():
    runs = load_runs(COMMITTED)
    meta = runs.meta
    assert sorted(zip(meta["reference_kind"], meta["orientation"])) == sorted(
        (k, o) for k in ("triangle", "sinusoid") for o in ("down", "side", "up")
    )
    assert set(meta["task"]) == {"tracking"} and runs.pressure_unit == "kpa"
    t = runs.run("triangle_up")["t_s"].to_numpy()
    assert abs(np.diff(t)[0] - 0.15) < 1e-12 and t[-1] == pytest.approx(16.0, abs=0.15)


def test_gravity_comes_from_the_physics():
    # the rest reading: curled by its weight down (the calibration's zero), straight across the
    # side (gravity out of the curl plane), curled the other way up — symmetric about the side
    rest = {o: lab.rest_reading(o) for o in lab.ORIENTATIONS}
    assert abs(rest["down"]) < 20.0 and rest["side"] == pytest.approx(-298.666, abs=0.5)
    assert rest["down"] - rest["side"] == pytest.approx(rest["side"] - rest["up"], rel=0.02)
    # noise-free, after the lead-in: same tracking in every orientation, "up" needs more pressure
    logs = {
        o: run_loop(
            lab.finger(o, 0, noise=False),
            lab.controller(),
            lab.reference("triangle", o),
            duration_s=lab.DURATION_S,
        )
        for o in lab.ORIENTATIONS
    }
    late = logs["down"]["t_s"] > 10.0  # two corners after the lead-in transient
    gap = {o: float((logs[o]["p_cmd_kpa"] - logs["down"]["p_cmd_kpa"])[late].mean()) for o in logs}
    assert 0 < gap["side"] < gap["up"] < 50.0
    assert gap["up"] == pytest.approx(2 * gap["side"], rel=0.05)  # weight ∝ the cosine of the turn
    for o in ("side", "up"):
        assert np.abs(logs[o]["error"][late] - logs["down"]["error"][late]).max() < 3.0, o
    meta = load_runs(COMMITTED).meta
    measured = meta.set_index(["reference_kind", "orientation"])["gravity_kpa"].astype(float)
    assert measured[("triangle", "up")] == pytest.approx(gap["up"], abs=0.3)
    with pytest.raises(ValueError, match="orientation"):
        lab.finger("sideways", 0)


def test_the_run_command_runs_no_notebook_on_it_alone():
    steps = chain.plan(COMMITTED, load_setup(COMMITTED))
    assert [s.key for s in steps if s.applies] == []
