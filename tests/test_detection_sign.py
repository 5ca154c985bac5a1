"""Detection in the contact direction (issue 21): a falling finger and its rising mirror image
give the same contacts and thresholds; the release transient after a box is an opposite-sign
event with its size, never a contact. Truth from tests/generated_finger.py."""

from __future__ import annotations

import numpy as np
import pytest

from generated_finger import GeneratedFinger, drag_positions
from kinesthetic.control.controllers import DiscreteController
from kinesthetic.sim.batch_sim import simulate_arx_runs
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.touch import detection as det
from kinesthetic.touch import residual_detectors as rd


def _drag(sign: int, seed: int = 3):
    f = GeneratedFinger(sign=sign)
    log = f.closed_loop(drag_positions(h=f.h_s), 0.0, np.random.default_rng(seed))
    return f, log


def _box_samples(f: GeneratedFinger, log) -> tuple[int, int]:
    over = np.array([f.over_box(x, 0.0) for x in log.x_m])
    k = np.flatnonzero(over)
    return int(k[0]), int(k[-1])


@pytest.mark.parametrize("sign", [1, -1])
def test_one_contact_per_box_and_the_release_transient_is_its_own_event(sign):
    f, log = _drag(sign)
    e, T = log.error.to_numpy(), f.threshold
    first, last = _box_samples(f, log)
    (contact,) = det.contact_events(e, T, sign, log.t_s)
    assert first <= contact.start <= first + 2 and last - 2 <= contact.stop - 1 <= last + 2
    assert contact.size == pytest.approx(f.reference_curl - f.cap, rel=0.1)  # capped curl
    (release,) = det.opposite_events(e, T, sign, log.t_s)  # the PI unwinding after the box
    assert release.start >= contact.stop and release.start <= last + 3
    assert release.size > 2 * T and release.size == pytest.approx(
        np.abs(e[release.start : release.stop]).max()
    )
    assert sign * e[release.start] < 0  # of the opposite sign
    # the two-sided |e| block merges the transient into the contact; the signed block does not
    both = det.EdgeDetector(T)
    signed = det.EdgeDetector(T, absolute=False, sign=sign)
    for v in e:
        both.update(v)
        signed.update(v)
    assert [on for _, on in signed.events] == [True, False]
    (k_on, _), (k_off, _) = signed.events
    assert (
        k_off - det.DEBOUNCE <= contact.stop <= k_off and k_on == contact.start + det.DEBOUNCE - 1
    )
    assert both.events[1][0] > release.start  # |e| > T keeps the block through the transient


def test_a_falling_finger_and_its_rising_mirror_give_the_same_contacts():
    (f1, rise), (_, fall) = _drag(1), _drag(-1)
    T = f1.threshold
    c_r = det.contact_events(rise.error, T, 1, rise.t_s)
    c_f = det.contact_events(fall.error, T, -1, fall.t_s)
    assert len(c_r) == len(c_f) == 1
    assert abs(c_r[0].start - c_f[0].start) <= 1 and abs(c_r[0].stop - c_f[0].stop) <= 1
    assert c_r[0].size == pytest.approx(c_f[0].size, rel=0.02)
    o_r, o_f = det.opposite_events(rise.error, T, 1), det.opposite_events(fall.error, T, -1)
    assert len(o_r) == len(o_f) == 1 and o_r[0].size == pytest.approx(o_f[0].size, rel=0.02)
    # the latched one-sided block (Eq. 4.10 in the contact direction) sets on the same sample
    k = []
    for sign, log in ((1, rise), (-1, fall)):
        block = det.ThresholdDetector(T, absolute=False, sign=sign)
        for v in log.error:
            block.update(v)
        k.append(block.k_set)
    assert k[0] is not None and abs(k[0] - k[1]) <= 1


def test_thresholds_of_mirrored_free_runs_are_equal():
    free = {}
    for sign in (1, -1):
        f = GeneratedFinger(sign=sign)
        xs = drag_positions(h=f.h_s)  # a pass beside the box: free motion
        free[sign] = [
            f.closed_loop(xs, 0.2, np.random.default_rng(s)).error.to_numpy() for s in range(4)
        ]
    t = {
        s: det.threshold_table({"constant": np.concatenate(r)}, 0.1, relative=True)
        for s, r in free.items()
    }
    assert t[1]["constant"] == pytest.approx(t[-1]["constant"], rel=0.02)
    assert det.rate_threshold(free[1]) == pytest.approx(det.rate_threshold(free[-1]), rel=0.02)
    # exact mirror images: equal in both statistics, and the one-sided rate is bounded by |e|'s
    mirror = [-e for e in free[1]]
    for kw in ({}, {"absolute": False}):
        sgn = {} if not kw else {"sign": -1}
        assert det.select_threshold(np.concatenate(mirror), 0.1, **kw, **sgn) == pytest.approx(
            det.select_threshold(np.concatenate(free[1]), 0.1, **kw), rel=1e-12
        )
    T = 0.8 * det.rate_threshold(free[1])
    one = det.false_alarm_rate(mirror, T, absolute=False, sign=-1).per_sample
    assert one == det.false_alarm_rate(free[1], T, absolute=False, sign=1).per_sample
    assert one.k <= det.false_alarm_rate(free[1], T).per_sample.k


def test_statistics_and_cusum_in_the_contact_direction():
    rng = np.random.default_rng(0)
    e = rng.normal(0.0, 1.0, 300)
    e[200:] += np.linspace(0, 6, 100)  # a contact: the error grows in the + direction
    e[50:60] -= 8.0  # an opposite-sign excursion
    rise = rd.detector_statistics([e], [e], 1.0, absolute=False, sign=1)
    fall = rd.detector_statistics([-e], [-e], 1.0, absolute=False, sign=-1)
    for name in ("fixed", "model", "cusum"):
        np.testing.assert_allclose(rise[name][0], fall[name][0], rtol=0, atol=1e-12)
    both = rd.detector_statistics([e], [e], 1.0)
    h = 10.0
    assert rd.first_alarm(both["cusum"][0], h) < 60  # two-sided: the opposite excursion alarms
    assert rd.first_alarm(rise["cusum"][0], h) > 200  # one-sided: only the contact
    assert rd.first_alarm(rise["fixed"][0], 5.0) > 200


def test_batch_obstacle_follows_the_sign():
    ctrl = dict(u_min=0.0, u_max=50.0)
    quiet = dict(noise_std=0.0, ripple_inflate_kpa=0.0, ripple_deflate_kpa=0.0)
    A, B = [1.0, -0.4305, 0.04118], [26.85, -0.2633]
    ref = np.r_[np.linspace(0.0, 200.0, 40), np.full(160, 200.0)]
    out = {}
    for sign in (1, -1):
        c = DiscreteController.double_integrator(
            sign * 0.25, [0.35, 0.85], 0.15, gain_scale=0.15, **ctrl
        )
        f = ArxFinger(A, sign * np.asarray(B), **quiet)
        out[sign] = simulate_arx_runs(
            f, c, sign * ref, 2, 0, contact_onset_s=[12.0, np.inf], contact_rate=5.0, sign=sign
        )
    np.testing.assert_allclose(out[-1].error, -out[1].error, atol=1e-9)
    np.testing.assert_array_equal(out[-1].contact, out[1].contact)
    assert out[1].contact[0].any() and not out[1].contact[1].any()
