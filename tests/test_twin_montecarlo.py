"""kinesthetic.sim.twin_montecarlo, run.montecarlo's twin runs and sim.twin_scenes: the physics twin
in closed loop, batched with mujoco.rollout, against the one-run loop (§7.4–7.6).

The independent computation is :func:`kinesthetic.control.loop.run_loop` driving
:class:`~kinesthetic.sim.plants.soft_finger.SoftFinger` (``SoftFinger.step`` per sample, its own
noise generator, its own base planner): the same seed gives the same trajectory. In free space
with a base that stays put the batch holds the base rigidly where SoftFinger's servos hold it
(no constraint, the warm start the batch zeroes does not enter): y within 1e-3 kΩ on readings of
10²–10³ kΩ (a 400th of the 0.4 kΩ noise; measured ≈ 1e-4), the pressures within 1e-4 kPa. In
contact the batch zeroes MuJoCo's solver
warm start at every period where SoftFinger carries it over: the Newton solver's tolerance
(1e-8) then bounds the difference; stated bound 1e-3 kΩ on y, 1e-6 N on the touch force and the
same touch flags (measured: ≈ 1e-5 kΩ). Smoke sizes: a few runs of 6–12 s.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore, to_entry  # noqa: E402
from kinesthetic.control.loop import run_loop  # noqa: E402
from kinesthetic.io.scenes import scene_from_dict  # noqa: E402
from kinesthetic.run import montecarlo as mc  # noqa: E402
from kinesthetic.sim.twin import finger as twin_plant  # noqa: E402
from kinesthetic.sim.twin_montecarlo import Sweep, simulate_twin_runs  # noqa: E402
from kinesthetic.sim.twin_scenes import (  # noqa: E402
    predict_scene,
    raster_y,
    reference_trace,
    same_passes,
)
from kinesthetic.touch.references import Constant, LeadIn  # noqa: E402

H = 0.15
#: a generated twin: the shipped Ch. 7 finger's physics with its 0.4 kΩ measurement noise
TWIN = {"physics": {}, "h_s": H, "input_delay_samples": 0}
FREE_TOL_KOHM, FREE_TOL_KPA = 1e-3, 1e-4  # the rigid base against the servo-held one
CONTACT_TOL_KOHM, CONTACT_TOL_N = 1e-3, 1e-6


def _controller() -> DiscreteController:  # Eq. (7.13), Kc·h reading of (7.14), 0–50 kPa
    return DiscreteController.double_integrator(
        0.25, [0.35, 0.85], H, u_min=0.0, u_max=50.0, gain_scale=H
    )


def _reference(level: float = 200.0, lead_s: float = 2.0) -> LeadIn:
    return LeadIn(Constant(level), 0.0, lead_s)


def _trace(ref, n: int) -> np.ndarray:
    return np.array([ref.value(k * H) for k in range(n)])


def _stepped(seed: int, n: int, scene="free", start=None, sweep=None, twin=TWIN):
    plant = twin_plant(twin, scene, seed=seed)
    path = None
    if sweep is not None:
        x0, y0, z0 = start

        def path(t):
            return {"x": x0 + sweep.offset(t), "y": y0, "z": z0}

    return run_loop(plant, _controller(), _reference(), duration_s=(n - 1) * H, base_path=path)


def test_free_runs_equal_the_stepped_loop():
    n, seeds = 41, [11, 12, 13]
    b = simulate_twin_runs(TWIN, _controller(), _trace(_reference(), n), seeds, nthread=2)
    for j in (0, 2):
        log = _stepped(seeds[j], n)
        assert np.abs(log["y"].to_numpy() - b.y[j]).max() < FREE_TOL_KOHM
        assert np.abs(log["p_cmd_kpa"].to_numpy() - b.p_cmd[j]).max() < FREE_TOL_KPA
        assert np.abs(log["p_meas_kpa"].to_numpy() - b.p_meas[j]).max() < FREE_TOL_KPA
        assert np.abs(log["x_m"].to_numpy() - b.base_x[j]).max() < 1e-6  # the servos' µm
    # the seeds differ: the noise is each run's own (0.4 kΩ)
    assert 0.2 < np.std(b.y[0, 20:] - b.y[1, 20:]) < 1.2
    assert not b.contact.any()


def test_contact_runs_with_a_moving_base_equal_the_stepped_loop():
    """The base sweeps along +x into the first box of the 0 mm edge scene (§7.5.4), two starts."""
    n, sweep = 61, Sweep(3.0, 0.1)
    starts = np.array([[0.12, 0.0, 0.08], [0.115, 0.0, 0.08]])
    b = simulate_twin_runs(
        TWIN, _controller(), _trace(_reference(), n), [3, 4], scene="boxes_gap_0mm",
        starts=starts, sweep=sweep, nthread=2,
    )  # fmt: skip
    assert b.contact.any(axis=1).all()
    assert (
        b.contact[0].argmax() < b.contact[1].argmax()
    )  # the run that starts farther back touches later
    for j in (0, 1):
        log = _stepped([3, 4][j], n, "boxes_gap_0mm", starts[j], sweep)
        assert np.abs(log["y"].to_numpy() - b.y[j]).max() < CONTACT_TOL_KOHM
        assert np.abs(log["contact_force_n"].to_numpy() - b.force[j]).max() < CONTACT_TOL_N
        assert np.array_equal(log["contact_truth"].to_numpy(), b.contact[j])
        assert np.abs(log["x_m"].to_numpy() - b.base_x[j]).max() < 1e-9
    # a run stopped two samples after its first touch: the same samples up to there, then NaN
    first = b.touched.argmax(axis=1)
    s = simulate_twin_runs(
        TWIN, _controller(), _trace(_reference(), n), [3, 4], scene="boxes_gap_0mm",
        starts=starts, sweep=sweep, nthread=2,
        stop=lambda k, rows: (rows["touched"][:, : k + 1] > 0).sum(axis=1) >= 3,
    )  # fmt: skip
    for j in (0, 1):
        end = first[j] + 3
        assert np.array_equal(s.y[j, :end], b.y[j, :end]) and np.isnan(s.y[j, end:]).all()
        assert not s.touched[j, end:].any() and s.touched[j, :end].sum() == 3


def test_coarse_free_periods_keep_the_touches():
    """coarse_steps=20 (notebook 09: 7.5 ms while the finger is clear of the box): the same
    touches at the same samples, the reading within a tenth of the 0.4 kΩ noise of the 3 ms
    step (measured: 0.013 kΩ), and not identical to it (the coarse periods ran)."""
    n, sweep = 61, Sweep(3.0, 0.1)
    starts = np.array([[0.12, 0.0, 0.08], [0.09, 0.0, 0.08]])
    args = (TWIN, _controller(), _trace(_reference(), n), [3, 4])
    kw = dict(scene="boxes_gap_0mm", starts=starts, sweep=sweep, nthread=2)
    fine = simulate_twin_runs(*args, **kw)
    coarse = simulate_twin_runs(*args, coarse_steps=20, **kw)
    assert fine.touched.any(axis=1).all()
    assert np.array_equal(coarse.touched, fine.touched)
    assert np.array_equal(coarse.contact, fine.contact)
    assert 0 < np.abs(coarse.y - fine.y).max() < 0.04


def test_the_clearance_bounds_the_distance_mujoco_finds():
    """Clearance against MuJoCo on random poses of the finger in the 0 mm edge scene (three
    boxes and the table): its joint points are MuJoCo's capsule end points (to 1e-12 m), its
    gap never exceeds mj_geomDistance's, no pose with a positive gap has a contact, and the
    gap swept over several poses is below each pose's."""
    import mujoco

    from kinesthetic.sim.twin_clearance import Clearance

    f = twin_plant(TWIN, "boxes_gap_0mm")
    m, ph = f.model, f.physics
    c = Clearance(m, ph.n_segments, ph.length_m / ph.n_segments, ph.radius_m)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    d = mujoco.MjData(m)
    caps = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"finger_{i}") for i in range(1, 9)]
    rng = np.random.default_rng(1)
    states, gaps = [], []
    for _ in range(40):
        d.qpos[:] = rng.uniform(-0.5, 0.5, m.nq)
        d.qpos[:3] += [0.1, 0.0, 0.07]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        x = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, x, spec)
        p = c.points(x)
        axis = d.geom_xmat[caps].reshape(-1, 3, 3)[:, :, 2] * m.geom_size[caps, 1][:, None]
        ends = np.sort(np.stack([d.geom_xpos[caps] - axis, d.geom_xpos[caps] + axis]), axis=0)
        assert np.abs(ends - np.sort(np.stack([p[:-1], p[1:]]), axis=0)).max() < 1e-12
        true = min(
            mujoco.mj_geomDistance(m, d, g, o, 1.0, None)
            for g in caps
            for o in range(m.ngeom)
            if o not in caps
        )
        gap = float(c.gap(x))
        assert gap <= true + 1e-12
        assert gap <= 0 or d.ncon == 0
        states.append(x)
        gaps.append(gap)
    assert 0 < sum(g > 0 for g in gaps) < len(gaps)  # both kinds of pose were drawn
    swept = c.gap(np.array(states).reshape(8, 5, -1), over=1)
    assert (swept <= np.array(gaps).reshape(8, 5).min(axis=1) + 1e-12).all()


def _job(duration_s: float = 9.0, settled: float = 3.0) -> dict:
    """A montecarlo job of the Ch. 7 loop (its ARX plant only sets ê and h)."""
    j = mc.job(
        {"num": [26.85, -0.2633], "den": [1.0, -0.4305, 0.04118], "h_s": H},
        {"noise_std": 2.0, "ripple_inflate_kpa": 0.0, "ripple_deflate_kpa": 0.0},
        to_entry(_controller()),
        {"level": 200.0, "lead_in_s": 2.0},
        kind="constant",
        duration_s=duration_s,
        settled_after_s=settled,
        seed=5,
        runs_per_chunk=10,
        contact_window_s=(5.0, 7.0),
    )
    j["predicted_error"] = [0.0] * (int(round(duration_s / H)) + 1)
    return j


def test_a_generated_twins_false_alarm_rate_matches_an_independent_count():
    """Noisy free runs of the generated twin: the per-run maxima, the false alarms at a
    threshold between them and the CUSUM's σ, against the stepped loop with the same seeds."""
    job, runs = _job(), 8
    free = mc.twin_free_runs(job, TWIN, runs, nthread=2)
    n = int(round(job["duration_s"] / H)) + 1
    maxima = []
    for i in range(runs):
        log = _stepped(job["seed"] * 10**6 + i, n)
        e = log["error"].to_numpy()[log["t_s"].to_numpy() > job["settled_after_s"]]
        maxima.append(np.abs(e).max())
    maxima = np.array(maxima)
    assert np.abs(free["fixed"] - maxima).max() < FREE_TOL_KOHM
    T = float(np.median(maxima))
    assert int((free["fixed"] > T).sum()) == int((maxima > T).sum()) == runs // 2
    # 0.4 kΩ measurement noise through the loop: the residual's spread is of that order
    assert 0.2 < free["residual_std"] < 2.0
    assert free["cusum"].shape == (runs,) and (free["cusum"] >= 0).all()
    # notebook 09's coarser free-run step (7.5 ms, 20 per sample): the maxima move, by less
    # than a tenth of the 0.4 kΩ noise (measured: 0.003 kΩ)
    coarse = mc.twin_free_runs(job, TWIN, runs, steps_per_sample=20, nthread=2)
    assert 0 < np.abs(coarse["fixed"] - maxima).max() < 0.04


def test_contact_runs_touch_in_the_window_and_are_detected():
    """The first edge box of §7.5.4 (40.9 mm), declared near the base's start."""
    job = _job(duration_s=12.0)
    job["thresholds"] = {d: [50.0, 1e6] for d in mc.DETECTORS}  # 1e6: never fires
    box = {"name": "box1", "x_m": [0.10, 0.13], "y_m": [-0.0475, 0.0475], "height_m": 0.0409}
    near = scene_from_dict(
        "near_box", {"start": {"x": 0.08, "y": 0.0, "z": 0.08}, "objects": [box]}
    )
    out = mc.twin_contact_runs(job, TWIN, 4, sigma=1.0, scene=near, nthread=2)
    onset = out["onset_s"]
    assert np.isfinite(onset).all() and (np.abs(onset - 6.0) <= 1.0 + 2 * H).all()
    assert (out["fixed"][0] >= 0).all()  # every touch detected at 50 kΩ, after it
    assert (out["fixed"][1] == -1).all()  # missed at a threshold that cannot fire


def test_prediction_over_a_declared_scene():
    """One 40 mm box declared as in setup.json: the centre pass touches it and fires T after
    the touch, a pass beside it (a raster step away from its side) neither touches nor fires."""
    scene = scene_from_dict(
        "one_box",
        {
            "start": {"x": 0.03, "y": 0.0, "z": 0.08},
            "objects": [
                {"name": "box", "x_m": [0.10, 0.13], "y_m": [-0.02, 0.02], "height_m": 0.04}
            ],
        },
    )
    p = predict_scene(
        TWIN, to_entry(_controller()), {"kind": "constant", "level": 200.0, "lead_in_s": 2.0},
        20.0, scene, sweep_start_s=3.0, length_m=0.12, raster_step_m=0.04, nthread=2,
    )  # fmt: skip
    passes = p["passes"]
    assert list(passes.y_m) == pytest.approx([-0.06, -0.02, 0.02, 0.06])
    for i in (1, 2):
        row = passes.iloc[i]
        assert row.touch_samples > 0 and row.first_alarm_s >= row.first_touch_s
        # the finger trails the base: it meets the box's front (x = 0.10) with the base beyond it
        assert 0.10 < row.first_touch_base_x_m < 0.10 + 0.08
    for i in (0, 3):
        assert passes.iloc[i].touch_samples == 0 and np.isnan(passes.iloc[i].first_alarm_s)
    assert p["runs"].error.shape[0] == 4


def test_passes_that_meet_the_same_scene_are_simulated_once():
    """A box wider than three passes' bands: the passes across it, and those beside it, share
    one simulation each (the finger curls in its vertical plane); every pass equals its own
    run of the batch, the ones cutting the box's sides included."""
    scene = scene_from_dict(
        "wide_box",
        {
            "start": {"x": 0.09, "y": 0.0, "z": 0.08},
            "objects": [
                {"name": "box", "x_m": [0.10, 0.13], "y_m": [-0.03, 0.03], "height_m": 0.04}
            ],
        },
    )
    ys = raster_y(scene, 0.02)
    first = same_passes(scene, ys, 0.01)
    inside, beside = np.abs(ys) < 0.02, np.abs(ys) > 0.04
    assert inside.sum() >= 2 and beside.sum() >= 2
    assert len(set(first[inside])) == 1 and len(set(first[beside])) == 1
    assert len(set(first)) == len(ys) - inside.sum() - beside.sum() + 2
    ref = {"kind": "constant", "level": 200.0, "lead_in_s": 0.5}
    p = predict_scene(
        TWIN, to_entry(_controller()), ref, 20.0, scene, sweep_start_s=1.0, length_m=0.06,
        raster_step_m=0.02, nthread=2,
    )  # fmt: skip
    r = p["runs"]
    starts = np.column_stack([np.full(ys.size, 0.09), ys, np.full(ys.size, 0.08)])
    each = simulate_twin_runs(
        TWIN, _controller(), reference_trace(ref, "scan", H, r.t_s.size), np.zeros(ys.size, int),
        scene=scene, starts=starts, sweep=p["sweep"], noise=False, nthread=2,
    )  # fmt: skip
    assert r.touched[inside].any() and not r.touched[beside].any()
    assert np.abs(each.y - r.y).max() < CONTACT_TOL_KOHM
    assert np.array_equal(each.touched, r.touched)
    assert np.abs(each.force - r.force).max() < CONTACT_TOL_N


def test_bad_input_is_named():
    ref = _trace(_reference(), 10)
    slow = DiscreteController([0.1], [1.0, -1.0], 0.3)
    with pytest.raises(ValueError, match=r"controller.dt = 0.3 s differs .* h_s = 0.15"):
        simulate_twin_runs(TWIN, slow, ref, [1])
    with pytest.raises(ValueError, match="expected a DiscreteController"):
        simulate_twin_runs(TWIN, SaveFreezeRestore(_controller()), ref, [1])
    with pytest.raises(ValueError, match=r"reference has shape \(2, 10\)"):
        simulate_twin_runs(TWIN, _controller(), np.tile(ref, (2, 1)), [1, 2, 3])
    with pytest.raises(ValueError, match="base x leaves the workspace"):
        simulate_twin_runs(
            TWIN, _controller(), ref, [1], starts=[[0.7, 0.0, 0.3]], sweep=Sweep(0.0, 0.2)
        )
    with pytest.raises(ValueError, match="seeds: expected at least one run"):
        simulate_twin_runs(TWIN, _controller(), ref, [])
    with pytest.raises(ValueError, match=r"twin.json h_s = 0.3 s differs"):
        mc.twin_free_runs(_job(), {**TWIN, "h_s": 0.3}, 2)
    with pytest.raises(ValueError, match="steps_per_sample=0: expected an integer"):
        mc.twin_free_runs(_job(), TWIN, 2, steps_per_sample=0)
    job = _job(duration_s=6.0)
    job["thresholds"] = {d: [1.0] for d in mc.DETECTORS}
    with pytest.raises(ValueError, match="scene 'free': the twin's finger never touches it"):
        mc.twin_contact_runs(job, TWIN, 2, sigma=1.0, scene="free")
    with pytest.raises(ValueError, match=r"references.scan: unknown kind 'staircase'"):
        reference_trace({"kind": "staircase"}, "scan", H, 5)
    with pytest.raises(ValueError, match="threshold=0"):
        predict_scene(
            TWIN, to_entry(_controller()), {"level": 1.0}, 0, scene_from_dict("s", {"objects": []})
        )


def test_the_shipped_twin_runs_the_ch7_loop():
    """data/twins/ch7_soft_finger/twin.json (notebook 09's ``auto``) is a twin.json of the
    command, at the sample time of the Ch. 7 loop it is run under, and a noise-free run of it
    tracks the constant reference of ch7_free_motion to within its noise-free error (< 1 kΩ
    after the lead-in and settling)."""
    from kinesthetic.paths import ROOT
    from kinesthetic.sim import twin as tw

    shipped = tw.read_twin(ROOT / "data" / "twins" / "ch7_soft_finger" / "twin.json")
    assert (
        shipped["dataset"] == "ch7_soft_finger"
        and shipped["dataset_path"] == "data/raw/ch7_soft_finger"
    )
    assert shipped["h_s"] == pytest.approx(H, rel=1e-9)
    b = simulate_twin_runs(shipped, _controller(), _trace(_reference(), 61), [0], noise=False)
    assert np.abs(b.error[0, 40:]).max() < 1.0
