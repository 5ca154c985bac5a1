"""virtual_lab ch7_free_motion: byte-identical regeneration, the suite's design, the arm and contact models."""

from __future__ import annotations

import control as ct
import numpy as np
import pandas as pd
import pytest

from kinesthetic.io import load_error_runs, load_runs
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.virtual_lab import ch7_free_motion as lab

COMMITTED = RAW_DIR / "ch7_free_motion"


def test_dataset_is_small():
    assert sum(p.stat().st_size for p in COMMITTED.iterdir()) < 2_000_000


def test_suite_is_the_six_runs_of_section_7_5_2():
    runs = load_runs(COMMITTED)
    meta = runs.meta
    assert len(meta) == 6 and set(meta["task"]) == {"free_motion"}
    assert sorted(zip(meta["reference_kind"], meta["arm_motion"])) == sorted(
        (k, a) for k in ("constant", "triangle") for a in "xyz"
    )
    assert set(meta.loc[meta["reference_kind"] == "triangle", "period_s"]) == {6.0}
    assert (
        runs.pressure_unit == "kpa"
        and abs(np.diff(runs.run("free_constant_z")["t_s"])[0] - 0.15) < 1e-12
    )


def test_triangle_error_is_ten_percent_of_span_as_the_linear_loop_predicts():
    # SPEC quick check, from python-control: S(z) = 1/(1 + D G) on a unit-span 6 s triangle
    h = 0.15
    G = ct.tf([26.85, -0.2633], [1, -0.4305, 0.04118], h)
    D = ct.tf(0.25 * h * np.poly([0.35, 0.85]), [1, -2, 1], h)
    t = h * np.arange(400)
    phase = (t / 6.0) % 1.0
    r = np.where(phase < 0.5, 2 * phase, 2 * (1 - phase))
    e = ct.forced_response(ct.feedback(1, D * G), t, r).outputs
    ratio = np.max(np.abs(e[t > 6.0]))
    assert 0.095 < ratio < 0.115
    runs = load_runs(COMMITTED)
    s = runs.samples[
        (runs.samples["t_s"] > lab.LEAD_S + lab.SETTLE_S)
        & runs.samples["run"].str.contains("triangle")
    ]
    top = float(s["error"].abs().max())
    assert abs(top - ratio * lab.TRI_SPAN) < 2.0  # deterministic corner error + noise
    assert abs(top - 20.4) < 0.5  # calibrated to the published max


def test_constant_errors_are_small_and_arm_disturbance_is_bounded():
    runs = load_runs(COMMITTED)
    s = runs.samples[(runs.samples["t_s"] > 6.0) & runs.samples["run"].str.contains("constant")]
    assert abs(float(s["error"].abs().max()) - 2.7) < 0.3
    # arm: |Δp| ≤ 3 kPa/g · a_max / g, the trapezoid reaches the distance at 0.01 m/s
    bound = lab.GRAVITY_KPA_PER_G * lab.ARM_ACCEL / lab.G
    t = np.arange(0, 30, 0.01)
    for axis, (dist, back) in lab.ARM_MOVES.items():
        pos = np.array([lab.arm_motion(axis, x)[0]["xyz".index(axis)] for x in t])
        acc = np.array([lab.arm_motion(axis, x)[1] for x in t])
        assert np.max(np.abs(np.diff(pos) / 0.01)) == pytest.approx(0.01, abs=1e-4)
        assert pos.max() == pytest.approx(dist, abs=1e-6) and (
            pos[-1] == pytest.approx(0, abs=1e-6) if back else True
        )
        n = np.array([0, np.cos(np.pi / 6), np.sin(np.pi / 6)])
        assert np.max(np.abs(acc @ n)) * lab.GRAVITY_KPA_PER_G / lab.G <= bound + 1e-12
    assert bound * 43.5 < 0.3  # < 0.3 kΩ at the DC gain: "little effect"
    with pytest.raises(ValueError, match="axis"):
        lab.arm_motion("w", 1.0)


def test_obstacle_blocks_the_signal_and_sets_contact_truth():
    finger = ArxFinger(noise_std=0.0, ripple_inflate_kpa=0.0, ripple_deflate_kpa=0.0, rng=0)
    plant = lab.StretchFinger(finger, "x", contact_onset_s=0.45, contact_rate=10.0)
    plant.reset()
    ys = [plant.step(2.0) for _ in range(10)]
    free = ArxFinger(noise_std=0.0, ripple_inflate_kpa=0.0, ripple_deflate_kpa=0.0, rng=0)
    free.reset()
    yf = [free.step(2.0) for _ in range(10)]
    assert ys[:3] == pytest.approx(
        yf[:3]
    )  # before onset (t = 0.15, 0.30 and the onset sample 0.45)
    level = yf[2] - 10.0 * (0.15 * np.arange(3, 10) + 0.15 - 0.45)
    assert ys[3:] == pytest.approx(np.minimum(yf[3:], level))
    assert plant.truth["contact"]


def test_error_runs_roles_and_contacts():
    data = load_error_runs(COMMITTED)
    m = data.meta
    for kind in ("constant", "triangle"):
        assert len(data.select(role="free", reference_kind=kind)) == lab.N_FREE
        assert len(data.select(role="contact", reference_kind=kind)) == lab.N_CONTACT
    free = data.samples[data.samples["run"].isin(data.select(role="free"))]
    assert not free["contact_truth"].any()
    contact = m[m["role"] == "contact"]
    onsets = contact["contact_onset_s"]
    # the drawn onset (the object's face at the finger's reach then): the true onset is at or after it
    drawn = np.array(
        [
            0.15 * round(lab.contact_onset(k, np.random.default_rng(int(sd))) / 0.15)
            for k, sd in zip(contact["reference_kind"], contact["seed"])
        ]
    )
    assert (onsets.to_numpy() >= drawn - 1e-9).all()
    assert np.median(onsets.to_numpy() - drawn) < 0.5  # most meet the object at once
    c = data.samples[data.samples["run"].isin(data.select(role="contact"))]
    first = c[c["contact_truth"].astype(bool)].groupby("run")["t_s"].min()
    assert len(first) == 2 * lab.N_CONTACT
    assert np.allclose(first.to_numpy(), onsets.loc[first.index].to_numpy())
    rate = pd.to_numeric(contact["contact_rate_kohm_s"].replace("", None), errors="coerce")
    assert rate.isna().all()  # physics: no obstacle rate


def test_a_pressing_run_is_felt_as_a_blocked_finger():
    # constant reference, the lift lowering the finger onto a box top (§7.5.2 setting, physics)
    log, onset = lab.contact_run("constant", "y", 123)
    before, after = log[(log.t_s > 6.0) & (log.t_s < onset)], log[log.t_s >= onset]
    assert before["error"].abs().max() < lab.T_CONSTANT  # free until the object
    assert after["contact_truth"].mean() > 0.9  # pressed, and kept pressed
    # the box pushes the curl open: the reading falls, the error rises past T within a second
    assert (after[after.t_s < onset + 1.0]["error"] > lab.T_CONSTANT).any()
