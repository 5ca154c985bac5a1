"""virtual_lab ch7_orientations: a small, labelled dataset, gravity as a pressure offset, and a
secondary dataset that the run command does not run notebooks on by itself (its byte-identical
regeneration is tests/test_regeneration.py)."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.loop import run_loop
from kinesthetic.io import load_runs, load_setup
from kinesthetic.paths import RAW_DIR
from kinesthetic.run import chain
from kinesthetic.sim.plants.arx import ArxFinger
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


def test_gravity_costs_the_pressure_offset():
    # noise-free: after the lead-in the loop (type 2) tracks with the same error in every
    # orientation, and "up" needs 6 kPa more than "down" (the Ch. 5 offsets 0 / 2.5 / 6 kPa)
    def run(orientation):
        finger = ArxFinger(noise_std=0.0, ripple_inflate_kpa=0.0, ripple_deflate_kpa=0.0, rng=0)
        return run_loop(
            lab.OrientedFinger(finger, orientation),
            lab.controller(),
            lab.reference("triangle"),
            duration_s=lab.DURATION_S,
        )

    logs = {o: run(o) for o in ("down", "side", "up")}
    late = logs["down"]["t_s"] > 10.0  # two corners after the lead-in transient
    for o, shift in (("side", 2.5), ("up", 6.0)):
        gap = logs[o]["p_cmd_kpa"][late] - logs["down"]["p_cmd_kpa"][late]
        assert np.allclose(gap, shift, atol=0.05), o
        assert np.allclose(logs[o]["error"][late], logs["down"]["error"][late], atol=0.5), o
    with pytest.raises(ValueError, match="orientation"):
        lab.OrientedFinger(ArxFinger(rng=0), "sideways")


def test_the_run_command_runs_no_notebook_on_it_alone():
    steps = chain.plan(COMMITTED, load_setup(COMMITTED))
    assert [s.key for s in steps if s.applies] == []
