"""Monte-Carlo statistics (kinesthetic.touch: CUSUM run lengths against the textbook, thresholds at a
rate) and the job chunks of kinesthetic.run.montecarlo."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.control.controllers import DiscreteController, to_entry
from kinesthetic.run import montecarlo as mc
from kinesthetic.touch.detection import threshold_at_rate
from kinesthetic.touch.residual_detectors import cusum, cusum_arl

PLANT = {"num": [26.85, -0.2633], "den": [1.0, -0.4305, 0.04118], "h_s": 0.15}  # Eq. (7.10)-(7.11)
NOISE = {"noise_std": 0.4, "ripple_inflate_kpa": 0.02, "ripple_deflate_kpa": 0.006}
CTRL = to_entry(
    DiscreteController.double_integrator(
        0.25, [0.35, 0.85], 0.15, gain_scale=0.15, u_min=0, u_max=50
    )
)


@pytest.mark.parametrize(
    "h, shift, two_sided, textbook",
    [
        (
            4.0,
            0.0,
            True,
            168.0,
        ),  # Montgomery, Introduction to SQC, Table 9.3 (k = 0.5): one-sided 336, two-sided half
        (5.0, 0.0, True, 465.0),  # one-sided 930
        (4.0, 1.0, False, 8.38),  # one-sided ARL1 for a 1 sigma shift
    ],
)
def test_markov_chain_arl_matches_the_textbook_within_one_percent(h, shift, two_sided, textbook):
    assert cusum_arl(h, 0.5, shift, two_sided=two_sided) == pytest.approx(textbook, rel=0.01)


def test_simulated_run_lengths_of_the_batch_cusum_agree_with_the_markov_chain():
    rng = np.random.default_rng(4)
    x = rng.standard_normal((3000, 3000))
    crossed = cusum(x, 1.0, 0.5) > 4.0
    assert crossed.any(axis=1).all()
    rl = crossed.argmax(axis=1) + 1
    se = rl.std(ddof=1) / np.sqrt(rl.size)
    assert abs(rl.mean() - cusum_arl(4.0, 0.5)) < 4 * se


def _page_recursion(r, sigma, drift, two_sided=True):
    """Page's CUSUM written out sample by sample (the textbook form), one run."""
    gp = gm = 0.0
    out = []
    for v in np.asarray(r) / sigma:
        gp = max(0.0, gp + v - drift)
        gm = max(0.0, gm - v - drift) if two_sided else 0.0
        out.append(max(gp, gm))
    return np.array(out)


@pytest.mark.parametrize("absolute", [True, False])
def test_cusum_over_many_runs_equals_the_textbook_recursion_per_run(absolute):
    r = np.random.default_rng(1).normal(0, 2.0, (3, 300))
    batched = cusum(r, 2.0, 0.5, absolute=absolute, sign=-1)
    for m in range(3):
        want = _page_recursion(r[m] * (1 if absolute else -1), 2.0, 0.5, two_sided=absolute)
        np.testing.assert_allclose(batched[m], want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            cusum(r[m], 2.0, 0.5, absolute=absolute, sign=-1), want, atol=1e-12
        )


def test_threshold_at_rate_orders_and_bounds():
    maxima = np.arange(1, 10001, dtype=float)  # the k-th largest is 10001 - k
    t = threshold_at_rate(maxima, 1e-3, 0.95)
    assert t["estimate"] == 10000 - 10  # the 11th largest: 10 runs above it, rate 1e-3
    # exceedances ~ Bin(10^4, 1e-3): P(X <= 4) = 0.029 <= 0.05 < P(X <= 5) = 0.067 -> the 5th largest
    assert t["bound"] == 10001 - 5 and t["bound"] > t["estimate"]
    assert t["runs_needed"] == 2995  # ln(0.05)/ln(0.999)
    assert threshold_at_rate(maxima[:100], 1e-3, 0.95)["bound"] is None
    zero = threshold_at_rate(maxima, 0.0)  # α = 0: the largest maximum, which no run count bounds
    assert zero["estimate"] == 10000 and zero["bound"] is None and zero["runs_needed"] is None
    with pytest.raises(ValueError, match="alpha"):
        threshold_at_rate(maxima, 1.0)


def test_job_and_chunks_give_reproducible_free_maxima_and_contact_delays():
    job = mc.job(
        PLANT,
        NOISE,
        CTRL,
        {"level": 200.0, "lead_in_s": 4.0},
        kind="constant",
        duration_s=20.0,
        settled_after_s=6.0,
        seed=3,
        runs_per_chunk=50,
        contact_rate=2.0,
        contact_window_s=(8.0, 16.0),
    )
    assert job["plant"]["B"] == [26.85, -0.2633] and job["plant"]["p_range_kpa"] == [0.0, 50.0]
    job["predicted_error"] = [0.0] * 134
    a, b = mc.free_maxima_chunk(job, 0), mc.free_maxima_chunk(job, 0)
    assert a == b and len(a["fixed"]) == 50 and a != mc.free_maxima_chunk(job, 1)
    assert (
        0.2 < a["residual_std"] < 2.0 and max(a["fixed"]) < 4.0
    )  # T = 4 of §7.5.2 holds on these runs
    job["thresholds"] = {d: [4.0] for d in mc.DETECTORS}
    job["thresholds"]["cusum"] = [8.0]
    job["sigma"] = a["residual_std"]
    delays = np.asarray(mc.contact_delays_chunk(job, 0)["fixed"][0])
    assert delays.shape == (50,) and (delays >= 0).mean() > 0.9  # a 2 kOhm/s obstacle is found
    assert np.median(delays[delays >= 0]) * 0.15 < 3.0


def test_a_job_needs_a_strictly_proper_plant_and_the_noise():
    with pytest.raises(ValueError, match="strictly proper"):
        mc.job(
            {"num": [1, 0, 0], "den": [1, -0.5, 0], "h_s": 0.1},
            NOISE,
            CTRL,
            {"level": 1.0},
            kind="constant",
            duration_s=1,
            settled_after_s=0,
            seed=0,
            runs_per_chunk=1,
        )
    with pytest.raises(ValueError, match="noise_std"):
        mc.job(
            PLANT,
            {"ripple_inflate_kpa": 0, "ripple_deflate_kpa": 0},
            CTRL,
            {"level": 1.0},
            kind="constant",
            duration_s=1,
            settled_after_s=0,
            seed=0,
            runs_per_chunk=1,
        )


def _mirror_setup(sign: int):
    from kinesthetic.io.setup import Setup

    pi = DiscreteController([sign * 0.15, -sign * 0.12], [1.0, -1.0], 0.1, u_min=0.0, u_max=3.0)
    return Setup(
        controllers={"pi": to_entry(pi)},
        thresholds={"sinusoid": 9.0},
        references={
            "sinusoid": {"low": sign * 5.0, "high": sign * 20.0, "period_s": 3.0, "lead_in_s": 1.0}
        },
        actuator={"p_min": 0.0, "p_max": 3.0},
        extra={
            "plant": {"num": [sign * 0.8], "den": [1.0, -0.9], "h_s": 0.1},
            "noise": {"noise_std": 0.6, "ripple_inflate_kpa": 0.0, "ripple_deflate_kpa": 0.0},
            "contact_rate_kohm_s": {"sinusoid": 0.0},
        },
    )


def test_a_falling_finger_and_its_rising_mirror_give_the_same_monte_carlo_statistics():
    out = {}
    for sign in (1, -1):
        (job,) = mc.jobs_from_setup(
            _mirror_setup(sign),
            duration_s=12.0,
            settled_after_s=3.0,
            seed=5,
            runs_per_chunk=200,
            contact_window_s=(5.0, 10.0),
            sign=sign,
        ).values()
        free = mc.free_maxima_chunk(job, 0)
        job["thresholds"] = {d: [float(np.quantile(free[d], 0.95))] for d in mc.DETECTORS}
        out[sign] = free, mc.contact_delays_chunk(job, 0), job
    (f_r, c_r, j_r), (f_f, c_f, j_f) = out[1], out[-1]
    assert j_r["sign"] == 1 and j_f["sign"] == -1
    assert j_f["sigma"] == pytest.approx(j_r["sigma"], rel=0.05)  # the noise is not mirrored
    for d in mc.DETECTORS:
        rel = 0.15 if d == "cusum" else 0.05  # the CUSUM's unit σ comes from its own pilot runs
        assert np.median(f_f[d]) == pytest.approx(np.median(f_r[d]), rel=rel), d
        rise, fall = np.asarray(c_r[d][0]), np.asarray(c_f[d][0])
        assert (fall == -1).mean() == pytest.approx((rise == -1).mean(), abs=0.05)  # missed
        assert np.median(fall[fall >= 0]) == pytest.approx(np.median(rise[rise >= 0]), abs=1)
        assert (fall >= 0).mean() == pytest.approx((rise >= 0).mean(), abs=0.05) and (
            fall >= 0
        ).any()
    held = {
        s: mc._simulate(out[s][2], 0, 50, onsets=np.full(50, 6.0)).contact.mean() for s in (1, -1)
    }
    assert (
        held[-1] == pytest.approx(held[1], abs=0.03) and min(held.values()) > 0.02
    )  # the obstacle follows the sign
