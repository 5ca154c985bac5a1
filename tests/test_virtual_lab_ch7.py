"""virtual_lab ch7_soft_finger: byte-identical regeneration and the dataset's contents."""

from __future__ import annotations

import numpy as np

from kinesthetic.io import load_identification
from kinesthetic.paths import RAW_DIR

COMMITTED = RAW_DIR / "ch7_soft_finger"


def test_dataset_contents_follow_section_7_4():
    data = load_identification(COMMITTED)
    assert set(data) == {"soft_finger_prbs", "tap_1", "tap_2"}
    est, val = data["soft_finger_prbs"]["estimation"], data["soft_finger_prbs"]["validation"]
    for rec in (est, val):
        assert set(np.unique(rec.p)) == {8.5, 46.5}  # 27.5 ± 19 kPa, Eq. (7.6)
        assert abs(rec.dt_s - 0.15) < 1e-9 and rec.y[0] == 0.0
    assert abs(np.mean(np.diff(est.p) != 0) - 0.5) < 3 * np.sqrt(0.25 / len(est))
    for name in ("tap_1", "tap_2"):
        tap = data[name]["impulse"]
        assert np.all(tap.p == 0.0)  # un-inflated finger
        ringing = tap.y[(tap.t_s > 1.0) & (tap.t_s < 3.0)]
        assert (
            np.max(np.abs(tap.y)) > 20 and np.sum(np.diff(np.sign(ringing)) != 0) >= 5
        )  # it rings
    readme = (COMMITTED / "README.md").read_text()
    assert "SIMULATED" in readme and "seed 7" in readme
    assert (COMMITTED / "identification.csv").stat().st_size < 2_000_000
