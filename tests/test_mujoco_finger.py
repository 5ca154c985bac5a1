"""kinesthetic.sim.plants.mujoco_finger: gravity, static map, contact, footprints, bad input (§6.2, Eq. 6.1).

Expected values are hand computations: the gravity sag of a straight 4-link chain, the torque
balance k·θ = τ·p of a side-curling finger (gravity has no moment about a vertical hinge), and
Eq. (6.1) evaluated by hand. Traces are compared by statistics, never sample by sample.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from kinesthetic.sim.plants.base import Plant  # noqa: E402
from kinesthetic.sim.plants.mujoco_finger import MujocoFinger, SimulationError, curvature_eq61  # noqa: E402
from kinesthetic.sim.scenes import get_scene  # noqa: E402

L, R, RHO, K_J, TAU_P = 0.025, 0.006, 1100.0, 0.023, 0.01


def _settle(f: MujocoFinger, p: float, seconds: float = 3.0) -> float:
    for _ in range(round(seconds / f.dt)):
        y = f.step(p)
    return y


def test_is_a_plant_with_truth_keys():
    f = MujocoFinger()
    assert isinstance(f, Plant) and f.pressure_unit == "" and f.dt == 0.05
    f.reset()
    f.step(0.5)
    for key in (
        "contact",
        "contact_force_n",
        "tip_xyz_m",
        "base_xyz_m",
        "joint_angles_rad",
        "p_meas",
        "base_roll_rad",
    ):
        assert key in f.truth
    # first-order lag tau = 0.05 s over one 0.05 s sample: p_meas = 0.5 (1 - e^-1)
    assert f.truth["p_meas"] == pytest.approx(0.5 * (1 - math.exp(-1)), rel=1e-3)


def test_eq61_by_hand():
    l, d = 0.003, 0.008  # noqa: E741 (l of Eq. 6.1)
    assert curvature_eq61([0.0, 0.0, 0.0], l, d, 2.0) == pytest.approx(2.0 * 6 * l)
    # θ = π/2: r = l / tan(π/4) = l, s = π/2 (l + d)
    assert curvature_eq61([math.pi / 2, 0, 0], l, d, 1.0) == pytest.approx(
        math.pi / 2 * (l + d) + 4 * l
    )
    # continuity at 0 (the "else 2l" branch is the limit)
    assert curvature_eq61([1e-6, 0, 0], l, d, 1.0) == pytest.approx(6 * l, abs=1e-8)


def test_signal_is_eq61_change_from_straight():
    f = MujocoFinger("free", noise_std_mm=0.0)
    f.reset()
    y = _settle(f, 1.2, 1.0)
    K, l, d = f.physics.sensor_gain, f.physics.sensor_half_gap_m, f.physics.sensor_offset_m  # noqa: E741
    printed = curvature_eq61(f.truth["joint_angles_rad"], l, d, K)
    assert y == pytest.approx(1000.0 * (printed - 6 * K * l), rel=1e-9)  # K Σ s_i − 6Kl, in mm


def test_gravity_bends_differently_per_mount():
    m_link = RHO * (math.pi * R**2 * L + 4 / 3 * math.pi * R**3)
    g = 9.81
    # straight-chain moments about j1, j2, j3 of the links beyond: (0.5+1.5+2.5) L, (0.5+1.5) L, 0.5 L
    sag = m_link * g * L * (4.5 + 2.0 + 0.5) / K_J
    res = {}
    for mount, curl in [("horizontal", "down"), ("horizontal", "up"), ("vertical", "down")]:
        f = MujocoFinger("free", mount, curl, noise_std_mm=0.0)
        f.reset()
        res[(mount, curl)] = sum(f.truth["joint_angles_rad"])
    assert res[("horizontal", "down")] == pytest.approx(sag, rel=0.1)  # ≈ 0.31 rad
    assert res[("horizontal", "up")] == pytest.approx(-sag, rel=0.1)
    assert abs(res[("vertical", "down")]) < 1e-3  # hanging: no moment at p = 0


def test_side_curl_obeys_torque_balance_and_signal_is_monotonic():
    f = MujocoFinger("free", "horizontal", "side", noise_std_mm=0.0, settle_s=0.0)
    f.reset()
    ys = []
    for p in [0.0, 0.25, 0.5, 1.0, 1.5, 2.0]:
        ys.append(_settle(f, p, 2.0))
        assert np.array(f.truth["joint_angles_rad"]) == pytest.approx(TAU_P * p / K_J, abs=2e-3)
    assert np.all(np.diff(ys) > 1.0)
    f2 = MujocoFinger("free", "horizontal", "down", noise_std_mm=0.0)
    f2.reset()
    down = [_settle(f2, p, 1.5) for p in np.linspace(0, 2, 6)]
    assert (
        np.all(np.diff(down) > 1.0) and 45.0 < down[-1] < 75.0
    )  # p ∈ [0, 2] spans the working range


def test_deterministic_per_seed_and_noise_level():
    a, b, c = (MujocoFinger("free", seed=s) for s in (3, 3, 4))
    ya = [a.reset()] + [a.step(1.0) for _ in range(40)]
    yb = [b.reset()] + [b.step(1.0) for _ in range(40)]
    yc = [c.reset()] + [c.step(1.0) for _ in range(40)]
    assert ya == yb and ya != yc
    dev = np.array(ya) - np.array(yc)
    assert 0.01 < np.std(dev) < 0.05  # two σ = 0.02 mm noise draws differ by ≈ 0.028 mm


def _drag(f: MujocoFinger, z: float, p: float, x_end: float, speed: float = 0.02):
    f.set_base(0.0, 0.0, z)
    f.reset()
    pen = 0.0
    touched = set()
    for k in range(round(x_end / speed / f.dt)):
        f.set_base(min(speed * k * f.dt, x_end), 0.0, z)
        f.step(p)
        pen = max(pen, f.truth["penetration_m"])
        touched.update(f.truth["contact_objects"])
    return pen, touched


def test_drag_touches_all_boxes_without_penetration():
    pen, touched = _drag(MujocoFinger("three_boxes"), 0.075, 0.65, 0.72)
    assert touched == {"box1", "box2", "box3"}
    assert pen < 1e-3


def test_tap_scene_no_penetration():
    f = MujocoFinger("tap_box")
    f.reset()
    s = get_scene("tap_box").start
    pen, hits = 0.0, 0
    was = False
    for k in range(round(8.0 / f.dt)):  # 2 s triangle 0 → 2 → 0 while crossing the box
        t = k * f.dt
        p = 2.0 * (1 - abs((t % 2.0) - 1.0))
        f.set_base(s.x + 0.01 * t, s.y - 0.01 * min(t, 4.0), s.z, yaw=s.yaw)
        f.step(p)
        pen = max(pen, f.truth["penetration_m"])
        hits += f.truth["contact"] and not was
        was = f.truth["contact"]
    assert hits >= 2 and pen < 1e-3


def test_model_footprints_match_scene():
    import mujoco

    for name in ("three_boxes", "boxes_table", "valve_wheel", "firm_touch_box"):
        f = MujocoFinger(name)
        mujoco.mj_forward(f.model, f.data)
        for obj in f.scene.objects:
            lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
            for g in range(f.model.ngeom):
                if (mujoco.mj_id2name(f.model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith(
                    obj.name + "__"
                ):
                    pos, size = f.data.geom_xpos[g], f.model.geom_size[g]
                    if f.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
                        ext = np.abs(f.data.geom_xmat[g].reshape(3, 3)) @ size
                        lo, hi = np.minimum(lo, pos - ext), np.maximum(hi, pos + ext)
                    else:  # capsule: axis = local z, half length size[1], radius size[0]
                        ax = f.data.geom_xmat[g].reshape(3, 3)[:, 2] * size[1]
                        for e in (pos - ax, pos + ax):
                            lo, hi = np.minimum(lo, e - size[0]), np.maximum(hi, e + size[0])
            x0, x1, y0, y1 = obj.footprint
            assert (lo[0], hi[0], lo[1], hi[1], hi[2]) == pytest.approx(
                (x0, x1, y0, y1, obj.height), abs=1e-6
            )


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"scene": "moon"}, "scene='moon'"),
        ({"mount": "diagonal"}, "mount='diagonal'"),
        ({"curl": "left"}, "curl='left'"),
        ({"dt": 0.0}, "dt=0.0"),
        ({"dt": -0.05}, "dt=-0.05"),
        ({"dt": 0.0505}, "integer multiple"),
        ({"joint_stiffness_nm_rad": -1.0}, "joint_stiffness_nm_rad"),
    ],
)
def test_bad_constructor_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MujocoFinger(**kwargs)


def test_unknown_physics_parameter():
    with pytest.raises(TypeError, match="stiffnes"):
        MujocoFinger(stiffnes=0.1)


def test_bad_base_target_and_input():
    f = MujocoFinger()
    with pytest.raises(ValueError, match="z=-0.1 .*workspace"):
        f.set_base(0.0, 0.0, -0.1)
    with pytest.raises(ValueError, match="x=5.0 .*workspace"):
        f.set_base(5.0, 0.0, 0.3)
    with pytest.raises(ValueError, match="roll"):
        f.set_base(0.0, 0.0, 0.3, roll=float("nan"))
    f.reset()
    with pytest.raises(ValueError, match="p=nan"):
        f.step(float("nan"))


def test_unstable_physics_is_caught(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to MUJOCO_LOG.TXT in the working folder
    f = MujocoFinger(
        joint_stiffness_nm_rad=1e4, joint_damping_nms_rad=0.0, armature_kgm2=0.0, settle_s=0.0
    )
    f.reset()
    with pytest.raises(SimulationError, match="joint_stiffness_nm_rad=10000"):
        for _ in range(20):
            f.step(2.0)


def test_lazy_export_does_not_import_mujoco_for_plants():
    import subprocess
    import sys

    code = (
        "import sys, kinesthetic.sim.plants as p; assert 'mujoco' not in sys.modules; "
        "F = p.MujocoFinger; assert 'mujoco' in sys.modules and F.__name__ == 'MujocoFinger'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_meta_lists_version_and_physics():
    import mujoco

    from kinesthetic.sim.plants.mujoco_finger import PHYSICS_NAMES

    m = MujocoFinger("tap_box", "vertical", "side", seed=5, friction=0.5).meta()
    assert (m["scene"], m["mount"], m["curl"], m["seed"], m["friction"]) == (
        "tap_box",
        "vertical",
        "side",
        5,
        0.5,
    )
    assert m["mujoco_version"] == mujoco.__version__ and set(PHYSICS_NAMES) <= set(m)
