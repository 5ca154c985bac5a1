"""kinesthetic.sim.batch_sim: M free runs at once equal M one-run loops, run for run."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.control.loop import run_loop
from kinesthetic.sim.batch_sim import simulate_arx_runs
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.touch.references import LeadIn, Triangle


class Replay:
    """A generator stand-in that hands ArxFinger.step one run's normals of the batch, in order."""

    def __init__(self, normals: np.ndarray) -> None:
        self._it = iter(normals.ravel())

    def normal(self, loc: float, scale: float) -> float:
        return loc + scale * next(self._it)


def ch7_controller() -> DiscreteController:
    # Eq. (7.13) with the Kc·h reading of (7.14), 0–50 kPa
    return DiscreteController.double_integrator(
        0.25, [0.35, 0.85], 0.15, gain_scale=0.15, u_min=0.0, u_max=50.0
    )


@pytest.mark.parametrize("antiwindup", [True, False])
def test_every_batch_run_equals_its_one_run_loop(antiwindup):
    ref = LeadIn(
        Triangle(200.0, 2600.0, 6.0), 0.0, 4.0
    )  # 2600 kΩ ≈ 60 kPa at DC: peaks beyond the 50 kPa range: saturation
    n, runs = 161, 3
    ctrl = ch7_controller()
    ctrl.antiwindup = antiwindup
    batch = simulate_arx_runs(
        ArxFinger(), ctrl, [ref.value(k * 0.15) for k in range(n)], runs, rng=7
    )
    normals = np.random.default_rng(7).standard_normal(
        (n - 1, 2, runs)
    )  # the batch's documented draw
    for m in range(runs):
        c = ch7_controller()
        c.antiwindup = antiwindup
        finger = ArxFinger()
        finger.rng = Replay(normals[:, :, m])
        log = run_loop(finger, c, ref, duration_s=(n - 1) * 0.15)
        assert len(log) == n
        for col, arr in (
            ("y", batch.y),
            ("error", batch.error),
            ("p_cmd_kpa", batch.p_cmd),
            ("p_meas_kpa", batch.p_meas),
        ):
            np.testing.assert_allclose(
                arr[m], log[col].to_numpy(), rtol=1e-12, atol=1e-9, err_msg=f"{col}, run {m}"
            )
    assert (batch.p_cmd >= 0).all() and (batch.p_cmd <= 50).all() and (batch.p_cmd == 50).any()


def test_runs_differ_by_seed_and_the_error_statistic_has_its_shape():
    n = 101
    batch = simulate_arx_runs(ArxFinger(), ch7_controller(), np.full(n, 400.0), 4, rng=1)
    assert batch.y.shape == (4, n) and batch.t_s[-1] == pytest.approx(15.0)
    assert not np.allclose(batch.y[0], batch.y[1])
    assert batch.max_abs_error(t_min=10.0).shape == (4,)


def test_mismatched_sample_time_and_reference_shape_are_refused():
    with pytest.raises(ValueError, match="controller.dt = 0.2 s differs from finger.dt = 0.15 s"):
        simulate_arx_runs(ArxFinger(), DiscreteController([0.1], [1, -1], 0.2), np.zeros(10), 1)
    with pytest.raises(ValueError, match=r"reference has shape \(3, 10\); expected"):
        simulate_arx_runs(ArxFinger(), ch7_controller(), np.zeros((3, 10)), 2)
    with pytest.raises(ValueError, match="both > 0 or both 0"):
        simulate_arx_runs(ArxFinger(ripple_deflate_kpa=0.0), ch7_controller(), np.zeros(10), 1)


def test_contact_runs_equal_the_one_run_obstacle_model():
    # the obstacle of the shipped ch7_free_motion contact runs; axis x leaves the curvature undisturbed
    from kinesthetic.sim.virtual_lab.ch7_free_motion import StretchFinger

    ref = LeadIn(Triangle(200.0, 1200.0, 6.0), 0.0, 4.0)
    n, onsets, rate = 201, np.array([9.0, np.nan, 14.1]), -30.0
    batch = simulate_arx_runs(
        ArxFinger(),
        ch7_controller(),
        [ref.value(k * 0.15) for k in range(n)],
        3,
        rng=11,
        contact_onset_s=onsets,
        contact_rate=rate,
    )
    normals = np.random.default_rng(11).standard_normal((n - 1, 2, 3))
    for m, onset in enumerate(onsets):
        finger = ArxFinger()
        finger.rng = Replay(normals[:, :, m])
        plant = StretchFinger(finger, "x", None if np.isnan(onset) else float(onset), rate)
        log = run_loop(plant, ch7_controller(), ref, duration_s=(n - 1) * 0.15)
        np.testing.assert_allclose(batch.y[m], log["y"].to_numpy(), rtol=1e-12, atol=1e-9)
        assert (batch.contact[m] == log["contact_truth"].to_numpy()).all()
    assert batch.contact[0].any() and not batch.contact[1].any()
