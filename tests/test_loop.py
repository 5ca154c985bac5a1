"""The closed-loop runner on small hand-made plants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.control.loop import Switch, pressure_columns, run_loop
from kinesthetic.touch.detection import ThresholdDetector
from kinesthetic.touch.references import Constant, Ramp, Sinusoid, TouchSwitched


class LinearPlant:
    """y(k+1) = a·y(k) + (1 − a)·g·p(k) + noise; contact after ``contact_at`` s; optional moving base."""

    def __init__(
        self, dt=0.1, g=2.0, a=0.0, unit="kpa", noise=0.0, seed=0, contact_at=math.inf, nan_at=None
    ):
        self.dt, self.g, self.a, self.pressure_unit = dt, g, a, unit
        self.noise, self.seed, self.contact_at, self.nan_at = noise, seed, contact_at, nan_at
        self.bases = []

    def reset(self):
        self.rng = np.random.default_rng(self.seed)
        self.k, self.y = 0, 0.0
        self.truth = {"contact": False, "p_meas": 0.0, "force_sensor": 0.0}
        return self.y

    def step(self, p):
        self.k += 1
        gain = self.g * (0.25 if self.k * self.dt >= self.contact_at else 1.0)
        self.y = self.a * self.y + (1 - self.a) * gain * p + self.noise * self.rng.normal()
        self.truth = {
            "contact": self.k * self.dt >= self.contact_at,
            "p_meas": p,
            "force_sensor": 3.0 * p,
        }
        if self.nan_at is not None and self.k >= self.nan_at:
            return math.nan
        return self.y


class BasePlant(LinearPlant):
    def set_base(self, x, z):
        self.bases.append((x, z))
        self.base = (x, 0.0, z)

    def step(self, p):
        y = super().step(p)
        self.truth["base_xyz_m"] = self.base
        self.truth["base_roll_rad"] = 0.5
        self.truth["contact_force_n"] = 0.1
        return y


def ctrl(dt=0.1, **kw):
    # K g = 0.2 with g = 2, zc = 0.8: stable with the plant's sample delay (max |z| = 0.929)
    return DiscreteController.double_integrator(0.1, 0.8, dt, **kw)


def test_columns_and_ramp_tracking_with_zero_steady_state_error():
    log = run_loop(LinearPlant(), ctrl(), Ramp(slope=3.0), duration_s=40.0)
    assert list(log.columns) == [
        "t_s",
        "ref",
        "y",
        "error",
        "p_cmd_kpa",
        "p_meas_kpa",
        "mode",
        "touch",
        "contact_truth",
    ]
    assert len(log) == 401 and log.t_s.iloc[-1] == pytest.approx(40.0)
    np.testing.assert_allclose(log.error, log.ref - log.y)  # error sign: ref − y
    assert abs(log.error.iloc[-1]) < 1e-4
    # y(k+1) = g p(k): the plant's output is the previous command times g
    np.testing.assert_allclose(log.y.to_numpy()[1:], 2.0 * log.p_cmd_kpa.to_numpy()[:-1])


def test_dimensionless_pressure_columns():
    assert pressure_columns("") == ("p_cmd", "p_meas")
    log = run_loop(LinearPlant(unit=""), ctrl(), Constant(1.0), duration_s=1.0)
    assert "p_cmd" in log and "p_meas" in log


def test_same_seed_gives_identical_logs_and_other_seed_differs():
    a = run_loop(LinearPlant(noise=0.1, seed=3), ctrl(), Constant(5.0), duration_s=10.0)
    b = run_loop(LinearPlant(noise=0.1, seed=3), ctrl(), Constant(5.0), duration_s=10.0)
    c = run_loop(LinearPlant(noise=0.1, seed=4), ctrl(), Constant(5.0), duration_s=10.0)
    assert a.equals(b)
    assert not a.equals(c)


def test_sample_time_mismatch_and_nan_are_errors():
    with pytest.raises(ValueError, match="plant.dt"):
        run_loop(LinearPlant(dt=0.1), ctrl(dt=0.2), Constant(1.0), duration_s=1.0)
    with pytest.raises(FloatingPointError, match="sample 5"):
        run_loop(LinearPlant(nan_at=5), ctrl(), Constant(1.0), duration_s=2.0)
    with pytest.raises(ValueError, match="duration_s"):
        run_loop(LinearPlant(), ctrl(), Constant(1.0), duration_s=-1.0)


def test_touch_switches_reference_firm_from_next_sample():
    ref = TouchSwitched(Sinusoid(0.0, 20.0, 10.0), "firm", dt=0.1)
    plant = LinearPlant(contact_at=2.0)  # free max |e| = 1.18 for this sinusoid (no contact)
    log = run_loop(
        plant, ctrl(u_min=0.0, u_max=30.0), ref, duration_s=6.0, detector=ThresholdDetector(3.0)
    )
    k_T = int(np.flatnonzero(log.touch.to_numpy())[0])
    assert log.t_s[k_T] == pytest.approx(
        2.0
    )  # the gain drops at 2.0 s: the error jumps at that sample
    assert (log.touch[k_T:]).all()  # latched
    r_T = 10.0 * (1 - math.cos(2 * math.pi * log.t_s[k_T] / 10.0))
    assert log.ref[k_T] == pytest.approx(r_T)
    np.testing.assert_allclose(log.ref[k_T + 1 :], r_T)
    assert (log["mode"][k_T + 1 :] == "firm").all() and (log["mode"][: k_T + 1] == "track").all()
    assert log.contact_truth[log.t_s >= 2.0].all() and not log.contact_truth[log.t_s < 1.95].any()


def test_switch_changes_controller_reference_and_measured_output():
    force_ctrl = DiscreteController([0.2, -0.1], [1.0, -1.0], 0.1, u_min=0.0, u_max=30.0)
    sw = Switch(
        controller=force_ctrl, reference=Constant(30.0), output="force_sensor", mode="force"
    )
    log = run_loop(
        LinearPlant(contact_at=1.0),
        ctrl(u_min=0.0, u_max=30.0),
        Ramp(slope=10.0),
        duration_s=20.0,
        detector=ThresholdDetector(2.0),
        switcher=sw,
    )
    k_T = int(np.flatnonzero(log.touch.to_numpy())[0])
    after = log.iloc[k_T + 1 :]
    assert (after["mode"] == "force").all()
    np.testing.assert_allclose(after.ref, 30.0)
    # measured output after the switch is the force sensor = 3·p
    np.testing.assert_allclose(after.y.to_numpy(), 3.0 * after.p_meas_kpa.to_numpy())
    assert abs(log.error.iloc[-1]) < 0.05  # the PI loop holds the step reference


def test_base_path_is_applied_and_logged():
    plant = BasePlant()
    log = run_loop(
        plant, ctrl(), Constant(1.0), duration_s=1.0, base_path=lambda t: {"x": 0.01 * t, "z": 0.05}
    )
    assert len(plant.bases) == 11
    assert plant.bases[-1] == pytest.approx((0.01, 0.05))
    for c in ("x_m", "y_m", "z_m", "roll_rad", "contact_force_n"):
        assert c in log
    assert math.isnan(log.x_m[0]) and log.x_m.iloc[-1] == pytest.approx(0.01)
    with pytest.raises(ValueError, match="set_base"):
        run_loop(LinearPlant(), ctrl(), Constant(1.0), duration_s=1.0, base_path=lambda t: {})


def test_settling_time_by_hand():
    from kinesthetic.control.loop import settling_time

    t = np.arange(0, 10.01, 0.5)
    y = np.where(
        t < 3.0, 10.0, 1.0
    )  # leaves ±0.5 of its final value 1.0 for the last time at 2.5 s
    assert settling_time(t, y, 0.5) == pytest.approx(3.0)
    assert settling_time(t, y, 0.5, t_from=4.0) == pytest.approx(4.0)
    assert math.isnan(settling_time(t, np.where(t < 9.8, 10.0, 1.0), 0.5, final_s=0.1))
    with pytest.raises(ValueError, match="band"):
        settling_time(t, y, 0.0)


def test_static_pi_loop_solves_the_algebraic_loop():
    from kinesthetic.control.loop import static_pi_loop

    g, Kt, zt = (
        8.0,
        50.0,
        5.0,
    )  # linear static map y = g p: closed loop e(t) = r/(1 + Kt g)·exp(−Kt g zt t/(1 + Kt g))
    log = static_pi_loop(lambda p: g * p, Kt, zt, Constant(100.0), dt=1e-4, duration_s=1.0)
    assert log.error[0] == pytest.approx(
        100.0 / (1 + Kt * g), rel=1e-9
    )  # algebraic: P-action at t = 0
    pole = Kt * g * zt / (1 + Kt * g)
    np.testing.assert_allclose(log.error[5000], log.error[0] * math.exp(-pole * 0.5), rtol=2e-3)
    assert abs(log.error.iloc[-1]) < 0.05
    sat = static_pi_loop(
        lambda p: g * p, Kt, zt, Constant(100.0), dt=1e-3, duration_s=2.0, u_max=10.0
    )
    assert sat.p_cmd_kpa.max() <= 10.0 and sat.error.iloc[-1] == pytest.approx(
        20.0
    )  # 100 − 8·10, no wind-up
