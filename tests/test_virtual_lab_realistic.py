"""virtual_lab realistic_finger: byte-identical regeneration and what the dataset contains."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from kinesthetic.io import DataError, load_characterization, load_identification, load_setup
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim import virtual_lab

COMMITTED = RAW_DIR / "realistic_finger"


def test_registered():
    assert virtual_lab.DATASETS["realistic_finger"] == "realistic_finger"


def test_small_simulated_and_declares_its_setup():
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 400_000
    readme = (COMMITTED / "README.md").read_text()
    assert "SIMULATED" in readme and "seed 20261217" in readme and "Bouc–Wen" in readme
    setup = load_setup(COMMITTED)
    assert (
        setup.simulated is True
        and setup.reproduces is None
        and setup.actuator_limits == (0.0, 60.0)
    )
    assert json.loads((COMMITTED / "setup.json").read_text())["h_s"] == 0.05


def test_identification_records_have_jitter_offset_and_a_delay():
    with pytest.raises(DataError, match="irregular sample time"):
        load_identification(COMMITTED)
    df = pd.read_csv(COMMITTED / "identification.csv")
    est = df[(df.experiment == "prbs") & (df.role == "estimation")]
    steps = np.diff(est.t_s.to_numpy())
    assert (
        0.0035 < np.max(np.abs(steps - 0.05)) <= 0.0041
    )  # ±2 ms on each instant, 1 ms logging resolution
    data = load_identification(COMMITTED, resample_jitter=0.1)
    rec = data["prbs"]["estimation"]
    assert set(np.unique(est.p_kpa)) == {10.0, 50.0} and rec.y[:20].mean() > 10  # the sensor offset
    # the response to the first up-step of the command starts about 1 s later
    k = int(np.flatnonzero(np.diff(rec.p) > 0)[0]) + 1
    rise = rec.y[k : k + 60] - rec.y[k]
    onset = int(np.flatnonzero(rise > 5)[0])
    assert 0.9 < onset * rec.dt_s < 1.6


def test_characterization_has_a_flat_force_sensor_and_two_branches():
    df = load_characterization(COMMITTED)
    free = df[df.condition == "free"]
    assert free.dR_force_kohm.abs().max() < 0.25  # noise only (σ = 0.05 kΩ)
    p = free.pressure_kpa.to_numpy()
    half = len(p) // 2
    assert p[:half].max() == 50 and p[half:][-1] == 0  # up, then down
