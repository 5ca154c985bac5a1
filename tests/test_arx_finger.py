"""kinesthetic.sim.plants.arx.ArxFinger: ARX dynamics, regulator effects, Plant protocol."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from kinesthetic.ident import sysid
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.plants.base import Plant


def run(finger, p):
    finger.reset()
    return np.array([finger.step(x) for x in p])


def test_plant_protocol():
    f = ArxFinger()
    assert isinstance(f, Plant)
    assert f.dt == 0.15 and f.pressure_unit == "kpa"
    assert f.reset() == 0.0
    f.step(20.0)
    assert f.truth["contact"] is False and "p_meas" in f.truth


def test_noise_free_finger_is_the_published_difference_equation():
    f = ArxFinger(noise_std=0, ripple_inflate_kpa=0, ripple_deflate_kpa=0)
    p = sysid.prbs(300, 27.5, 19.0, rng=np.random.default_rng(0))
    y = run(f, p)
    # y(k+1) answers p(k): lfilter of B z⁻¹/A on the command, shifted by one sample
    expected = sig.lfilter([0, 26.85, -0.2633], [1, -0.4305, 0.04118], np.r_[p, 0.0])[1:]
    np.testing.assert_allclose(y, expected, rtol=1e-12, atol=1e-9)
    # DC gain ΣB/ΣA = 26.5867/0.61068 = 43.536 per kPa
    y_step = run(f, np.full(60, 10.0))
    assert y_step[-1] == pytest.approx(10 * 26.5867 / 0.61068, rel=1e-4)
    assert f.dcgain == pytest.approx(26.5867 / 0.61068, rel=1e-4)


def test_regulator_settles_in_one_sample_and_ripple_is_larger_inflating():
    f = ArxFinger(noise_std=0, ripple_inflate_kpa=0, ripple_deflate_kpa=0)
    f.step(40.0)
    # first-order lag with 2 % settling in 0.15 s = h: e⁻⁴ = 1.8 % of the step left
    assert f.truth["p_meas"] == pytest.approx(40.0 * (1 - np.exp(-4.0)), rel=1e-9)
    for _ in range(3):
        f.step(40.0)
    assert f.truth["p_meas"] == pytest.approx(40.0, rel=1e-6)
    f = ArxFinger(noise_std=0, ripple_inflate_kpa=0.3, ripple_deflate_kpa=0.1, rng=1)
    hold = []
    for _ in range(2000):
        f.step(30.0)
        hold.append(f.truth["p_meas"] - 30.0)
    drops = []
    for k in range(2000):
        f.step(30.0 - 0.01 * (k + 1))
        drops.append(f.truth["p_meas"] - f.truth["p_cmd"])
    assert np.std(hold[5:]) == pytest.approx(0.3, rel=0.1)
    assert np.std(drops[5:]) < 0.5 * np.std(hold[5:])


def test_command_is_clipped_to_the_regulator_range():
    f = ArxFinger(noise_std=0, ripple_inflate_kpa=0, ripple_deflate_kpa=0)
    f.step(80.0)
    assert f.truth["p_cmd"] == 50.0
    f.step(-5.0)
    assert f.truth["p_cmd"] == 0.0
    with pytest.raises(ValueError, match="finite"):
        f.step(float("nan"))


def test_prbs_identification_recovers_the_published_model():
    f = ArxFinger(rng=3)
    p = sysid.prbs(2001, 27.5, 19.0, rng=np.random.default_rng(3))
    y = np.r_[f.reset(), [f.step(x) for x in p[:-1]]]  # y(k) measured after p(k−1)
    model = sysid.fit_arx(y, p, 2, dt=f.dt)
    truth = np.array([-0.4305, 0.04118, 26.85, -0.2633])
    assert np.all(np.abs(model.theta - truth) < 3 * model.param_std)


def test_same_seed_same_record():
    p = np.full(20, 25.0)
    np.testing.assert_array_equal(run(ArxFinger(rng=5), p), run(ArxFinger(rng=5), p))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"A": [0.5, 0.1]}, "A="),
        ({"B": []}, "B="),
        ({"dt": 0.0}, "dt="),
        ({"noise_std": -1.0}, "noise_std"),
        ({"p_range_kpa": (50.0, 0.0)}, "p_range_kpa"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ArxFinger(**kwargs)
