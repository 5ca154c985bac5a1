"""kinesthetic.sim.plants.soft_finger (+ its calibration): the Ch. 7 soft finger in MuJoCo (§7.2–7.5).

Statics by settling at constant pressure; contact through the touch sensors; the calibrated
constants against the printed ARX (7.10)–(7.11). Numbers with tolerances, traces by statistics.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from kinesthetic.control.controllers import DiscreteController  # noqa: E402
from kinesthetic.control.loop import run_loop  # noqa: E402
from kinesthetic.ident.sysid import prbs  # noqa: E402
from kinesthetic.sim.plants.base import Plant  # noqa: E402
from kinesthetic.sim.plants.soft_finger import SoftFinger  # noqa: E402
from kinesthetic.sim.plants.soft_finger_calibration import (  # noqa: E402
    FULL_BEND_RAD,
    REST_DROP_M,
    compare_to_printed,
    fit_dynamics,
)
from kinesthetic.touch.references import RampHold  # noqa: E402

QUIET = {"noise_std_kohm": 0.0}
FLAT = {"mount_pitch_deg": 0.0, **QUIET}  # the §7.5.3 bench setup: finger leaving horizontally


def _settle(f: SoftFinger, p: float, samples: int = 15) -> float:
    for _ in range(samples):
        y = f.step(p)
    return y


def test_is_a_plant_with_truth_keys():
    f = SoftFinger()
    assert isinstance(f, Plant) and f.pressure_unit == "kpa"
    assert f.dt == pytest.approx(0.15) and f.physics.n_segments >= 8
    f.reset()
    f.step(20.0)
    for key in ("contact", "contact_force_n", "p_meas", "base_xyz_m", "tip_xyz_m", "y_clean"):
        assert key in f.truth
    assert len(f.truth["joint_angles_rad"]) == f.physics.n_segments
    assert 0.0 < f.truth["p_meas"] < 20.0  # the regulator's lag: not there after one sample


def test_calibrated_statics_reproduce_the_rest_pose_and_the_full_bend():
    f = SoftFinger(**FLAT)
    f.reset()
    drop = f.truth["base_xyz_m"][2] - f.truth["tip_xyz_m"][2]
    assert drop == pytest.approx(REST_DROP_M, abs=5e-4)  # §7.5.3: 0.057 − 0.0358 m
    _settle(f, 50.0, 25)
    assert sum(f.truth["joint_angles_rad"]) == pytest.approx(FULL_BEND_RAD, abs=0.03)


def test_curls_more_with_more_pressure_and_the_sign_mirrors_the_reading():
    up, down = SoftFinger(**QUIET), SoftFinger(sign=-1, **QUIET)
    y_up, y_down, kappa = [up.reset()], [down.reset()], [up.truth["curvature_per_m"]]
    for p in (10.0, 20.0, 30.0, 40.0, 50.0):
        y_up.append(_settle(up, p, 12))
        y_down.append(_settle(down, p, 12))
        kappa.append(up.truth["curvature_per_m"])
    assert np.all(np.diff(kappa) > 1.0)  # 1/m per 10 kPa
    assert np.all(np.diff(y_up) > 50.0)  # kΩ per 10 kPa: the static relation is monotonic
    np.testing.assert_allclose(y_down, -np.asarray(y_up), atol=1e-6)


def _curl(curl: str, p: float, **physics) -> float:
    f = SoftFinger(curl=curl, **QUIET, **physics)
    f.reset()
    _settle(f, p)
    return f.truth["curvature_per_m"]


def test_gravity_is_a_force_on_the_mass_in_every_orientation():
    rest = {c: _curl(c, 0.0) for c in ("down", "side", "up")}
    assert rest["down"] > 2.0 and abs(rest["side"]) < 0.05
    assert rest["up"] == pytest.approx(-rest["down"], abs=0.05)
    mid = {c: _curl(c, 20.0) for c in ("down", "side", "up")}
    assert mid["down"] - mid["side"] > 1.0 and mid["side"] - mid["up"] > 1.0
    # a force, not a pressure offset: its effect changes with the shape …
    assert mid["down"] - mid["side"] < 0.9 * (rest["down"] - rest["side"])
    # … and scales with the mass; without mass the orientations agree
    assert _curl("down", 0.0, mass_kg=2 * 0.0172) / rest["down"] == pytest.approx(1.7, abs=0.2)
    massless = [_curl(c, 20.0, mass_kg=1e-5) for c in ("down", "up")]
    assert massless[0] == pytest.approx(massless[1], rel=1e-3)


def _touch_run(scene: str, z: float):
    f = SoftFinger(scene, direction=1, **FLAT)
    f.set_base(0.0, 0.0, z)
    rest = f.reset()
    ctrl = DiscreteController.double_integrator(
        0.25, [0.35, 0.85], f.dt, gain_scale=f.dt, u_min=0.0, u_max=50.0
    )
    log = run_loop(f, ctrl, RampHold(rest + 1100.0, 6.0, start=rest), duration_s=9.0)
    return log, f


def test_touch_sensor_reports_the_box_in_the_path_and_the_curl_is_capped():
    free, _ = _touch_run("free", 0.30)
    box, f = _touch_run("touch_box", 0.062)  # the §5.3.2 box under the curling tip
    assert not free.contact_truth.any() and free.contact_force_n.max() == 0.0
    assert free.error.abs().max() < 40.0 and abs(free.error.iloc[-1]) < 2.0  # tracks when free
    assert not box.contact_truth.iloc[:3].any()  # free at rest, 5 mm above the box
    onset = int(np.argmax(box.contact_truth.to_numpy()))
    assert 0 < onset < len(box) - 10 and box.contact_truth.iloc[onset:].mean() > 0.9
    assert box.contact_force_n.iloc[-1] > 0.05 and f.truth["contact_objects"] == ("box",)
    assert box.error.iloc[-1] > 200.0  # the reading's curl is capped: the tracking error grows
    assert box.y.iloc[-1] < free.y.iloc[-1] - 200.0
    assert f.truth["penetration_m"] < 1e-3
    x0, x1, _, _ = f.scene.object("box").footprint
    x, _, z = f.truth["contact_xyz_m"]  # where the finger touches: on the box's top
    assert x0 - 1e-3 < x < x1 + 1e-3 and z == pytest.approx(f.scene.object("box").height, abs=2e-3)


def test_wrist_roll_turns_the_curl_plane_and_capsule_scenes_are_touched():
    rest = _curl("down", 0.0)
    rolled = []
    for roll in (np.pi / 2, np.pi):
        f = SoftFinger(**QUIET)
        f.set_base(0.0, 0.0, 0.30, roll=roll)
        f.reset()
        rolled.append(f.truth["curvature_per_m"])
    assert abs(rolled[0]) < 0.05 and rolled[1] == pytest.approx(-rest, abs=0.05)
    w = SoftFinger("valve_wheel", **QUIET)  # the wheel's rim and spokes are capsules
    w.set_base(0.25, 0.0, 0.06)
    w.reset()
    _settle(w, 38.0, 10)
    assert w.truth["contact"] and w.truth["contact_objects"] == ("valve_wheel",)


def test_calibrated_constants_reproduce_the_printed_dc_gain():
    c = compare_to_printed(n=150)
    assert c["dcgain"] == pytest.approx(c["dcgain_printed"], rel=0.03)  # 43.5 kΩ/kPa
    assert c["fit_printed_percent"] > 90.0
    assert c["step"][1] == pytest.approx(c["step_printed"][1], rel=0.05)


def test_fit_dynamics_recovers_a_finger_with_known_lags_gain_and_offset():
    k = SoftFinger().physics.segment_stiffness_nm_rad
    known = {
        "segment_damping_nms_rad": 0.06 * k,  # finger lag 0.06 s
        "regulator_tau_s": 0.09,
        "sensor_gain_kohm_m": 80.0,
        "sensor_offset_kohm": -250.0,
    }
    p = prbs(40, 27.5, 19.0, 0.5, np.random.default_rng(11))  # Eq. (7.6), 6 s
    f = SoftFinger(**QUIET, **known)
    y = np.asarray([f.reset()] + [f.step(float(x)) for x in p])
    fit = fit_dynamics(p, y)
    for key, value in known.items():
        assert fit[key] == pytest.approx(value, rel=0.02), key


def test_deterministic_for_a_seed():
    def run(seed: int) -> np.ndarray:
        f = SoftFinger(seed=seed)
        return np.asarray([f.reset()] + [f.step(20.0) for _ in range(5)])

    np.testing.assert_allclose(run(3), run(3), rtol=0, atol=1e-9)
    assert np.max(np.abs(run(3) - run(4))) > 0.05


def test_base_moves_on_a_trapezoid_at_one_centimetre_per_second():
    f = SoftFinger(**QUIET)
    start = np.asarray(f.scene.start.as_dict()["x"])
    f.reset()
    f.set_base(float(start) + 0.03, 0.0, f.scene.start.z)
    x = [f.truth["base_xyz_m"][0]]
    for _ in range(30):
        f.step(10.0)
        x.append(f.truth["base_xyz_m"][0])
    v = np.diff(x) / f.dt
    assert v.max() == pytest.approx(0.01, rel=0.05) and v.max() < 0.0105
    assert abs(v[0]) < 0.004  # it accelerates (0.02 m/s²), no velocity step
    assert x[-1] == pytest.approx(float(start) + 0.03, abs=5e-4)
    # a path within the limits (the lab's sweeps) is followed, not lagged behind
    f.set_base(float(start), 0.0, f.scene.start.z)
    f.reset()
    speed = np.minimum(0.01, 0.02 * f.dt * np.arange(40))  # 0.02 m/s² up to 0.01 m/s
    path = float(start) + np.concatenate([[0.0], np.cumsum(speed[:-1] * f.dt)])
    err = []
    for k in range(1, 40):
        f.set_base(float(path[k]), 0.0, f.scene.start.z)
        f.step(10.0)
        err.append(f.truth["base_xyz_m"][0] - path[k])
    assert np.max(np.abs(err)) < 3e-4  # the servo's lag kv·v/kp


def test_bad_parameters_and_inputs_are_named():
    with pytest.raises(ValueError, match="n_segments"):
        SoftFinger(n_segments=4)
    with pytest.raises(TypeError, match="stiffness"):
        SoftFinger(stiffness=1.0)
    f = SoftFinger()
    with pytest.raises(ValueError, match="pressure"):
        f.step(float("nan"))
    with pytest.raises(ValueError, match="workspace"):
        f.set_base(0.0, 0.0, 5.0)
