"""kinesthetic.sim.twin_rollout: the free finger's records for the twin's calibration, batched
with mujoco.rollout on a rigid base, against SoftFinger stepped one sample at a time (§7.4).

The independent computation is :func:`kinesthetic.sim.plants.soft_finger_calibration._record`
(``SoftFinger.reset`` and ``step``, the servo-held base, collision detection on). The rigid base
drops the servos' compliance (the finger's weight sags the held base by ≈ 4 µm, and its swings
shake it), so κ differs by at most 1e-3 1/m on a PRBS of Eq. (7.6) — 0.09 kΩ at the shipped
89 kΩ·m gain, under a quarter of the 0.4 kΩ noise (measured: 1.5e-4 on the shipped finger,
6.4e-4 on a faster one) — at the twin's 3 ms step and its calibration's 10 ms one.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from kinesthetic.ident.sysid import prbs  # noqa: E402
from kinesthetic.sim.plants import soft_finger as sf  # noqa: E402
from kinesthetic.sim.plants.soft_finger_calibration import _record  # noqa: E402
from kinesthetic.sim.twin_rollout import free_records, rigid_base  # noqa: E402

KAPPA_TOL = 1e-3  # 1/m


@pytest.mark.parametrize("timestep_s", [0.003, 0.01])
def test_batched_records_equal_the_stepped_finger(timestep_s):
    p = prbs(120, 27.5, 19.0, 0.5, np.random.default_rng(4))
    physics = [
        {"timestep_s": timestep_s},
        {
            "timestep_s": timestep_s,
            "segment_stiffness_nm_rad": 1.3 * sf.SEGMENT_STIFFNESS_NM_RAD,
            "segment_damping_nms_rad": 0.6 * sf.SEGMENT_DAMPING_NMS_RAD,
            "regulator_tau_s": 0.08,
        },
    ]
    got = free_records(p, physics, nthread=2)
    assert got.shape == (2, p.size + 1)
    for row, ph in zip(got, physics):
        want = _record(p, **ph)
        assert np.abs(row - want).max() < KAPPA_TOL
    # the stiffer, faster finger curls less: the batch keeps each run's own parameters
    assert got[1, 40:].mean() < got[0, 40:].mean() - 1.0


def test_a_scene_with_objects_has_no_rigid_base():
    with pytest.raises(ValueError, match="'boxes_gap_0mm' has objects"):
        rigid_base(sf.SoftFinger("boxes_gap_0mm"))
