"""kinesthetic.control.tuning: published-design checks (SPEC §5/05 facts), the tuner re-checked
independently with python-control, infeasible specifications, bad inputs."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from kinesthetic.control import (
    design_robustness,
    design_spec,
    plant_forms,
    root_locus,
    tuning,
    zplane,
)

H6, H7 = 0.05, 0.15
# Eq. (6.13) and Eq. (7.10)-(7.11) as printed
G6 = ct.tf([1.9502, -1.9502 * 0.9937], [1.0, -1.263, 0.2632], H6)
G7 = ct.tf([26.85, -0.2633], [1.0, -0.4305, 0.04118], H7)


def independent_check(plant, gain, zeros, spec):
    """Re-check a design with python-control only (no code from kinesthetic.control.tuning)."""
    ctrl = ct.tf(gain * np.poly(zeros), [1, -2, 1], plant.dt)
    loop = ct.feedback(ctrl * plant, 1)
    p = ct.poles(loop)
    assert np.abs(p).max() < 1.0, "unstable"
    _, zeta, poles = ct.damp(loop, doprint=False)
    osc = (np.abs(poles.imag) > 1e-9) | (poles.real < 0)
    assert np.all(zeta[osc] >= spec.zeta_min - 1e-9), (zeta, poles)
    t = np.arange(0, 60.0, plant.dt)
    info = ct.step_info(loop, timepts=t)
    assert info["SettlingTime"] < spec.settling_s
    if spec.overshoot_pct is not None:
        assert info["Overshoot"] <= spec.overshoot_pct + 1e-6
    return info


# --- published designs ----------------------------------------------------------------
def test_ch6_published_unstable_as_printed_and_with_gain_times_h():
    r = design_robustness.check_published(G6, 3.8, [0.7])
    assert r["stable"] is False
    assert r["max_abs_pole"] == pytest.approx(2.80, abs=0.01)  # SPEC: ≈ 2.8
    poles = np.array([complex(*p) for p in r["poles"]])
    # the characteristic polynomial (z² − 1.263z + 0.2632)(z − 1)² + 3.8·1.9502(z − 0.9937)(z − 0.7)
    # by numpy alone
    char = np.polyadd(
        np.polymul([1.0, -1.263, 0.2632], [1.0, -2.0, 1.0]),
        3.8 * 1.9502 * np.polymul([1.0, -0.9937], [1.0, -0.7]),
    )
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.roots(char)), atol=1e-6)
    kh = r["gain_times_h"]
    assert kh["gain"] == pytest.approx(0.19)
    assert kh["stable"] is True  # 0.19 lies inside the stable range (0.00798, 0.2198)
    assert kh["zeta_min"] < 0.1  # far from 0.707


def test_ch7_published_printed_unstable_gain_times_h_matches_spec():
    r = design_robustness.check_published(G7, 0.25, [0.35, 0.85])
    assert r["stable"] is False
    assert r["max_abs_pole"] == pytest.approx(5.47, abs=0.01)  # SPEC: ≈ 5.5
    kh = r["gain_times_h"]
    assert kh["gain"] == pytest.approx(0.0375)
    assert kh["stable"] is True
    poles = np.sort_complex(np.array([complex(*p) for p in kh["poles"]]))
    expected = np.sort_complex(np.array([0.819, 0.419, 0.093 + 0.321j, 0.093 - 0.321j]))
    np.testing.assert_allclose(poles, expected, atol=2e-3)  # SPEC: ≈ 0.819, 0.419, 0.093 ± 0.321j
    assert kh["zeta_min"] == pytest.approx(0.65, abs=0.01)  # SPEC: ζ ≈ 0.65
    assert kh["settling_s"] == pytest.approx(2.0, abs=0.1)  # SPEC: ts ≈ 2 s


def test_ch6_no_gain_with_zc_07_reaches_zeta_0707():
    ((lo, hi),) = root_locus.stable_gain_intervals(G6, [0.7])
    assert lo == pytest.approx(0.00798, rel=3e-3) and hi == pytest.approx(
        0.2198, rel=1e-3
    )  # notes §0.1
    k = np.geomspace(lo * 1.0001, hi * 0.9999, 4000)
    best = root_locus.gain_scan(G6, [0.7], k)["zeta_min"].max()
    assert best == pytest.approx(0.084, abs=0.002)  # notes §0.1: best worst-pole ζ 0.084
    assert best < 0.707


def test_ch7_stable_range_with_printed_zeros():
    ivs = root_locus.stable_gain_intervals(G7, [0.35, 0.85])
    assert len(ivs) == 1 and ivs[0][1] == pytest.approx(0.0869, abs=2e-4)  # notes §0.1


# --- pole measures ----------------------------------------------------------------------
def test_pole_zetas_hand_values_and_damp():
    h = 0.1
    s = -0.5 * 3.0 + 1j * 3.0 * math.sqrt(1 - 0.25)  # ζ = 0.5, ωn = 3
    z = np.exp(s * h)
    assert design_spec.pole_zetas([z], h)[0] == pytest.approx(0.5, abs=1e-12)
    zneg = design_spec.pole_zetas([-0.5], h)[0]
    assert zneg == pytest.approx(math.log(2) / math.hypot(math.log(2), math.pi), abs=1e-12)
    assert design_spec.pole_zetas([0.0, 0.6], h).tolist() == [1.0, 1.0]
    sys = ct.tf([1], np.real(np.poly([z, np.conj(z), -0.5, 0.3])), h)
    _, zeta_ct, p_ct = ct.damp(sys, doprint=False)
    np.testing.assert_allclose(design_spec.pole_zetas(p_ct, h), zeta_ct, atol=1e-12)


def test_worst_zeta_ignores_positive_real_poles_only():
    assert design_spec.worst_zeta(np.array([0.9, 0.2]), 0.1) == 1.0
    assert design_spec.worst_zeta(np.array([0.9, -0.2]), 0.1) < 1.0


def test_settling_circle_matches_notes():
    assert design_spec.settling_circle_radius(0.05, 1.5) == pytest.approx(0.8752, abs=1e-4)
    assert design_spec.settling_circle_radius(0.15, 1.5) == pytest.approx(0.6703, abs=1e-4)


def test_arx_plant_positive_powers():
    g = plant_forms.arx_plant([1, -0.4305, 0.04118], [26.85, -0.2633], 0.15)
    np.testing.assert_allclose(g.num[0][0], [26.85, -0.2633])
    np.testing.assert_allclose(g.den[0][0], [1, -0.4305, 0.04118])
    g2 = plant_forms.arx_plant([1, -0.5], [1.0, 0.5, 0.25], 0.1)  # m > n: multiply by z^3
    np.testing.assert_allclose(g2.num[0][0], [1.0, 0.5, 0.25])
    np.testing.assert_allclose(g2.den[0][0], [1, -0.5, 0, 0])


def test_closed_loop_poles_match_feedback():
    k = [0.01, 0.0375, 0.08]
    p = root_locus.closed_loop_poles(G7, [0.35, 0.85], k)
    for ki, row in zip(k, p):
        ref = ct.poles(ct.feedback(plant_forms.controller_tf(ki, [0.35, 0.85], H7) * G7, 1))
        np.testing.assert_allclose(np.sort_complex(row), np.sort_complex(ref), atol=1e-9)


# --- the tuner --------------------------------------------------------------------------
FIRST_ORDER = ct.tf([0.4], [1, -0.8], 0.1)
SECOND_ORDER = ct.tf([10.0, 0.5], [1, -0.6, 0.08], 0.15)  # real poles 0.4, 0.2; zero −0.05


@pytest.mark.parametrize(
    "plant,structure,spec",
    [
        (FIRST_ORDER, "two_zeros", design_spec.Spec(0.707, 1.5, 25.0)),
        (SECOND_ORDER, "two_zeros", design_spec.Spec(0.707, 1.5, 25.0)),
        (G7, "two_zeros", design_spec.Spec(0.707, 1.5, 25.0)),
        (G6, "one_zero", design_spec.Spec(0.707, 1.5)),  # near pole-zero pair 0.99973 / 0.9937
        (G6, "two_zeros", design_spec.Spec(0.707, 1.5, 25.0)),
    ],
    ids=["first_order", "second_order", "ch7", "ch6_dipole_one_zero", "ch6_two_zeros"],
)
def test_tuned_design_meets_spec_independently(plant, structure, spec):
    res = tuning.tune(
        plant, structure, spec, n_zeros=60 if structure == "one_zero" else 24, n_gains=81
    )
    assert res.feasible, res.message
    d = res.best
    assert d.meets_spec and len(d.zeros) == design_spec.STRUCTURES[structure]
    info = independent_check(plant, d.gain, d.zeros, spec)
    assert info["SettlingTime"] == pytest.approx(d.settling_s, abs=plant.dt / 2)
    assert abs(d.ramp_error) < 1e-2  # type-2 loop: ramp error vanishes
    assert res.feasible_region


def test_infeasible_spec_is_reported_with_closest_design():
    # relative degree 5: y(k) = 0 for k < 5, so no controller settles within 3 samples
    delayed = ct.tf([0.5], [1, -0.5, 0, 0, 0, 0], 0.1)
    res = tuning.tune(delayed, "one_zero", design_spec.Spec(0.707, 0.3), n_zeros=30, n_gains=61)
    assert not res.feasible
    assert "no design of the structure one_zero meets the specification" in res.message
    assert res.best.meets_spec is False and res.best.violations
    assert res.best.stable  # the closest design is at least stable


def test_ch6_one_zero_cannot_meet_overshoot_bound():
    res = tuning.tune(G6, "one_zero", design_spec.Spec(0.707, 1.5, 25.0), n_zeros=60, n_gains=81)
    assert not res.feasible
    assert any("overshoot" in v for v in res.best.violations)


def test_tuner_is_deterministic():
    a = tuning.tune(FIRST_ORDER, "one_zero", design_spec.Spec(0.707, 1.5), n_zeros=30, n_gains=41)
    b = tuning.tune(FIRST_ORDER, "one_zero", design_spec.Spec(0.707, 1.5), n_zeros=30, n_gains=41)
    assert (a.best.gain, a.best.zeros) == (b.best.gain, b.best.zeros)


def test_evaluate_guards_unstable_loop():
    d = design_spec.evaluate(G6, 3.8, [0.7], design_spec.Spec())
    assert not d.stable and math.isnan(d.settling_s) and math.isnan(d.overshoot_pct)
    assert d.violations == ("unstable",)


# --- bad input --------------------------------------------------------------------------
def test_bad_inputs():
    with pytest.raises(ValueError, match="not proper"):
        plant_forms.discrete_plant([1, 0, 0], [1, 0.5], 0.1)
    with pytest.raises(ValueError, match="not proper"):
        tuning.tune(ct.tf([1, 0, 0], [1, 0.5], 0.1), "one_zero", design_spec.Spec())
    with pytest.raises(ValueError, match="discrete-time"):
        tuning.tune(ct.tf([1], [1, 1]), "one_zero", design_spec.Spec())
    with pytest.raises(ValueError, match="discrete-time"):
        plant_forms.check_plant(ct.tf([1], [1, 1], True))
    with pytest.raises(ValueError, match="sample time"):
        plant_forms.discrete_plant([1], [1, -0.5], 0.0)
    for z in (0.0, 1.0, 1.2, -0.1):
        with pytest.raises(ValueError, match="zeta_min"):
            design_spec.Spec(z, 1.5)
    with pytest.raises(ValueError, match="shorter than two samples"):
        tuning.tune(G7, "two_zeros", design_spec.Spec(0.707, 0.2))
    with pytest.raises(ValueError, match="structure"):
        tuning.tune(G7, "three_zeros", design_spec.Spec())
    with pytest.raises(ValueError, match="spec"):
        design_spec.spec_from_dict({"zeta": 0.7, "settling_s": 1.5})
    with pytest.raises(ValueError, match="SISO"):
        plant_forms.check_plant(ct.tf([[[1], [1]]], [[[1, 0.5], [1, 0.5]]], 0.1))
    with pytest.raises(ValueError, match="zeros"):
        design_spec.evaluate(G7, 0.01, [0.1, 0.2, 0.3])


def test_arx_coefficients_roundtrip_and_biproper():
    a, b = plant_forms.arx_coefficients(G6)
    np.testing.assert_allclose(a, [1.0, -1.263, 0.2632])
    np.testing.assert_allclose(b, [1.9502, -1.9502 * 0.9937])
    a2, b2 = plant_forms.arx_coefficients(
        ct.tf([2.0], [1, -0.5, 0.1], 0.1)
    )  # 2/(z² − 0.5z + 0.1): b1 = 0
    assert a2 == [1.0, -0.5, 0.1] and b2 == [0.0, 2.0]
    with pytest.raises(ValueError, match="biproper"):
        plant_forms.arx_coefficients(ct.tf([1, 0.2], [1, -0.5], 0.1))


def test_gains_at_zeta_on_the_ch7_locus():
    ks = root_locus.gains_at_zeta(G7, [0.35, 0.85], 0.707)
    assert ks == pytest.approx(
        [0.0124, 0.0330], abs=3e-4
    )  # where the locus of G7 crosses ζ = 0.707, read off ct.root_locus_map
    for k in ks:
        d = design_spec.evaluate(G7, k, [0.35, 0.85])
        assert d.zeta_min == pytest.approx(0.707, abs=1e-4)
    assert (
        root_locus.gains_at_zeta(G6, [0.7], 0.707) == []
    )  # SPEC: no gain with zc = 0.7 reaches 0.707
    with pytest.raises(ValueError, match="zeta"):
        root_locus.gains_at_zeta(G7, [0.35, 0.85], 1.5)


def test_plant_from_dict():
    g = plant_forms.plant_from_dict(
        {"num": [26.85, -0.2633], "den": [1, -0.4305, 0.04118], "h_s": 0.15}
    )
    assert g.dt == 0.15 and np.allclose(g.den[0][0], [1, -0.4305, 0.04118])
    with pytest.raises(ValueError, match="plants\\['x'\\].*num, den, h_s"):
        plant_forms.plant_from_dict({"num": [1], "den": [1, -0.5]}, name="plants['x']")
    with pytest.raises(ValueError, match="sample time"):
        plant_forms.plant_from_dict({"num": [1], "den": [1, -0.5], "h_s": -1}, name="plants['x']")


# --- tuned on a reduced model, checked on the full one ------------------------------------
def _with_pair(G, pole, zero):
    """G·(z − zero)/(z − pole), rescaled so that the DC gain is G's (the §6.3 rule backwards)."""
    k = (1.0 - pole) / (1.0 - zero)
    return ct.tf(
        k * np.polymul(G.num[0][0], [1.0, -zero]), np.polymul(G.den[0][0], [1.0, -pole]), G.dt
    )


@pytest.fixture(scope="module")
def reduced_design():
    res = tuning.tune(
        SECOND_ORDER, "two_zeros", design_spec.Spec(0.707, 1.5), n_zeros=24, n_gains=81
    )
    assert res.feasible, res.message
    return res.best


def test_step_modes_rebuild_the_step_response():
    # y(k) = T(1) + sum c_i p_i^k for k >= 1 (partial fractions); T(1) = 1 for the type-2 loop
    gain, zeros = 0.0375, [0.35, 0.85]
    p, c = design_spec.step_modes(G7, gain, zeros)
    t = np.arange(60) * H7
    y = np.squeeze(
        ct.step_response(
            ct.feedback(ct.tf(gain * np.poly(zeros), [1, -2, 1], H7) * G7, 1), timepts=t
        ).outputs
    )
    k = np.arange(1, 60)
    y_modes = 1.0 + np.real((c[None, :] * p[None, :] ** k[:, None]).sum(axis=1))
    np.testing.assert_allclose(y_modes, y[1:], atol=1e-9)
    amp = design_spec.mode_amplitudes(p, c)
    cplx = np.abs(p.imag) > 1e-9
    np.testing.assert_allclose(amp[cplx], 2 * np.abs(c[cplx]))
    np.testing.assert_allclose(amp[~cplx], np.abs(c[~cplx]))


def test_exactly_cancelled_pair_has_no_mode(reduced_design):
    d = reduced_design
    G = ct.tf(
        np.polymul(SECOND_ORDER.num[0][0], [1, -0.5]),
        np.polymul(SECOND_ORDER.den[0][0], [1, -0.5]),
        0.15,
    )
    p, c = design_spec.step_modes(G, d.gain, d.zeros)
    i = np.argmin(np.abs(p - 0.5))
    assert abs(p[i] - 0.5) < 1e-9 and abs(c[i]) < 1e-9


def test_check_on_full_model_close_pair_changes_nothing(reduced_design):
    d, spec = reduced_design, design_spec.Spec(0.707, 1.5)
    full = _with_pair(SECOND_ORDER, 0.6, 0.6002)
    c = design_robustness.check_on_full_model(full, d.gain, d.zeros, spec, tuned_on=SECOND_ORDER)
    assert c["stable"] and c["meets_spec"] and c["violations"] == []
    poles = np.array([complex(*q) for q in c["poles"]])
    i = int(np.argmin(np.abs(poles - 0.6)))
    assert abs(poles[i] - 0.6) < 1e-3 and c["mode_amplitude"][i] < 1e-3 and not c["dominant"][i]
    assert c["zeta_dominant"] == pytest.approx(d.zeta_min, abs=2e-3)
    assert c["step_max_difference"] < 1e-3 and c["pole_shift_max"] < 1e-3
    assert c["gain_ratio_at_crossover"] == pytest.approx(1.0, abs=2e-3)
    assert c["ramp_error"] == pytest.approx(0.0, abs=1e-3)


def test_check_on_full_model_slow_dipole_reduces_crossover_gain(reduced_design):
    # pole 0.994, zero 0.992, DC gain kept: at the crossover (ωh >> 0.008) |G/G'| = (1 - 0.994)/(1 - 0.992) = 0.75
    d, spec = reduced_design, design_spec.Spec(0.707, 1.5)
    c = design_robustness.check_on_full_model(
        _with_pair(SECOND_ORDER, 0.994, 0.992), d.gain, d.zeros, spec, tuned_on=SECOND_ORDER
    )
    assert c["gain_ratio_at_crossover"] == pytest.approx(0.75, rel=0.01)
    assert c["stable"]
    poles = np.array([complex(*q) for q in c["poles"]])
    i = int(np.argmin(np.abs(poles - 0.993)))
    assert (
        abs(poles[i] - 0.992) < 1e-3 and c["mode_amplitude"][i] < 1e-2
    )  # the loop cancels the dipole


def test_check_on_full_model_flags_unstable_loop(reduced_design):
    d, spec = reduced_design, design_spec.Spec(0.707, 1.5)
    delayed = ct.tf(
        SECOND_ORDER.num[0][0], np.polymul(SECOND_ORDER.den[0][0], [1, 0, 0, 0, 0, 0]), 0.15
    )  # + 5 samples
    c = design_robustness.check_on_full_model(delayed, d.gain, d.zeros, spec, tuned_on=SECOND_ORDER)
    assert not c["stable"] and c["max_abs_pole"] > 1 and not c["meets_spec"]
    assert (
        c["violations"] == ["unstable"]
        and math.isnan(c["settling_s"])
        and math.isnan(c["step_max_difference"])
    )


def test_check_on_full_model_bad_input(reduced_design):
    d = reduced_design
    with pytest.raises(ValueError, match="negligible"):
        design_robustness.check_on_full_model(
            SECOND_ORDER, d.gain, d.zeros, design_spec.Spec(), negligible=0.0
        )
    with pytest.raises(ValueError, match="full model: expected a discrete-time"):
        design_robustness.check_on_full_model(
            ct.tf([1], [1, 1]), d.gain, d.zeros, design_spec.Spec()
        )


def test_tune_also_on_full_model_meets_spec_on_both():
    """A slow dipole (pole 0.994, zero 0.993, DC gain kept) spoils the design tuned on G' alone;
    the search with also_on=G finds one meeting the spec on both, re-checked here independently
    (scipy residues for the dominant poles, python-control damp/step_info)."""
    import scipy.signal as sig

    spec = design_spec.Spec(0.707, 1.5)
    full = _with_pair(SECOND_ORDER, 0.994, 0.993)
    alone = tuning.tune(SECOND_ORDER, "two_zeros", spec)
    assert (
        alone.feasible
        and not design_robustness.check_on_full_model(
            full, alone.best.gain, alone.best.zeros, spec
        )["meets_spec"]
    )
    res = tuning.tune(SECOND_ORDER, "two_zeros", spec, also_on=full)
    assert res.feasible and res.full_check["meets_spec"], res.message
    d = res.best
    independent_check(SECOND_ORDER, d.gain, d.zeros, spec)  # on G'
    loop = ct.feedback(ct.tf(d.gain * np.poly(d.zeros), [1, -2, 1], 0.15) * full, 1)
    num, den = np.ravel(loop.num[0][0]), np.ravel(loop.den[0][0])
    r, p, _ = sig.residuez(np.r_[np.zeros(len(den) - len(num)), num], den)  # T = sum r/(1 - p z^-1)
    amp = np.abs(r * p / (1 - p)) * np.where(
        np.abs(p.imag) > 1e-9, 2, 1
    )  # step transient r p^(k+1)/(p - 1)
    assert np.abs(p).max() < 1
    osc = ((np.abs(p.imag) > 1e-9) | (p.real < 0)) & (amp >= 0.01)
    zeta = -np.log(np.abs(p[osc])) / np.sqrt(np.log(np.abs(p[osc])) ** 2 + np.angle(p[osc]) ** 2)
    assert zeta.min() >= 0.707 - 1e-9
    assert ct.step_info(loop, timepts=np.arange(0, 60, 0.15))["SettlingTime"] < 1.5


def test_tune_also_on_reports_infeasible_on_both():
    full = _with_pair(SECOND_ORDER, 0.994, 0.992)
    res = tuning.tune(
        SECOND_ORDER,
        "two_zeros",
        design_spec.Spec(0.707, 1.5),
        n_zeros=24,
        n_gains=81,
        also_on=full,
    )
    assert not res.feasible and "on both the model and the full model" in res.message
    assert (
        "full model:" in res.message
        and res.full_check is not None
        and not res.full_check["meets_spec"]
    )
    with pytest.raises(ValueError, match="sample time"):
        tuning.tune(
            SECOND_ORDER, "two_zeros", design_spec.Spec(), also_on=ct.tf([1.0], [1.0, -0.5], 0.05)
        )


# --------------------------------------------------------------------------------------
# the batched search returns the designs of the implementation before it (commit 0c6045b)
# --------------------------------------------------------------------------------------
# recorded by running tuning.tune of commit 0c6045b (per-zero-set eigenvalues, re-check of up to 25
# candidates) before the search was rewritten; the new search must return the same gain and zeros
SOFT_A, SOFT_B = (
    [1.0, -0.43173428420638593, 0.04176213886680545],
    [26.854166358790742, -0.29591502866604147],
)
ML_A = [
    1.0,
    -1.589243828129818,
    0.7620192286900285,
    -0.2648509223375242,
    -0.011907635763157072,
    0.15656986451720406,
    -0.04999891347248737,
]  # notebook 04 on data/raw/ch6_multilink, horizontal_down
ML_B = [
    2.5404865254081437,
    1.3162390765948218,
    -1.5425405881802259,
    -0.6893004046843234,
    -1.0045014180963117,
    -0.5334629967255172,
]
ML_RED = ([3.4335463292059547, 3.5295366513636317], [1.0, -1.0481616560538747, 0.2554670014723706])
# notebook 04 (validation-selected ARX(5,5), nk = 22) on the realistic simulated finger (1 s delay at h = 0.05 s)
REAL_A = [
    1.0,
    -0.634641670113147,
    -0.37931056473351316,
    -0.2121448752633812,
    0.05306844430481207,
    0.2545104489936922,
]
REAL_B = [0.0] * 21 + [
    0.009857022415628943,
    0.013900860401128024,
    0.015788152946188357,
    0.014894827509863838,
    0.014459600433351271,
]
OLD_DESIGNS = [  # (case, structure, spec (zeta, ts, overshoot), feasible, gain, zeros)
    ("ch6", "one_zero", (0.707, 1.5, None), True, 0.11369835497829857, [0.8975000000000002]),
    (
        "ch7",
        "two_zeros",
        (0.707, 1.5, None),
        True,
        0.040022637926306046,
        [0.3620714285714286, 0.6281428571428571],
    ),
    (
        "ch7",
        "two_zeros",
        (0.707, 1.5, 25.0),
        True,
        0.029583919356584065,
        [0.34078571428571425, 0.9846785714285714],
    ),
    (
        "soft",
        "two_zeros",
        (0.707, 1.5, None),
        True,
        0.04069396354257415,
        [0.3673928571428572, 0.6068571428571428],
    ),
    (
        "soft_delay7",
        "two_zeros",
        (0.707, 1.5, None),
        False,
        0.00015703205893432602,
        [-0.21796428571428572, 0.99],
    ),
    (
        "multilink_reduced_also_on",
        "two_zeros",
        (0.707, 1.5, None),
        True,
        0.03190365362643682,
        [0.692, 0.888892857142857],
    ),
    ("realistic_nk22", "two_zeros", (0.707, 1.5, 25.0), False, 0.0028730129870187427, [-0.5, 0.99]),
]


def _old_case(case):
    if case == "ch6":
        return G6, {}
    if case == "ch7":
        return G7, {}
    if case == "soft":
        return plant_forms.arx_plant(SOFT_A, SOFT_B, 0.15), {}
    if case == "soft_delay7":
        return plant_forms.arx_plant(SOFT_A, [0.0] * 6 + SOFT_B, 0.15), {}
    if case == "realistic_nk22":
        return plant_forms.arx_plant(REAL_A, REAL_B, 0.05), {}
    return plant_forms.discrete_plant(*ML_RED, 0.05), {
        "also_on": plant_forms.arx_plant(ML_A, ML_B, 0.05)
    }


@pytest.mark.parametrize("case, structure, spec, feasible, gain, zeros", OLD_DESIGNS)
def test_search_returns_the_designs_of_the_previous_implementation(
    case, structure, spec, feasible, gain, zeros
):
    """Same gain (relative 1e-9) and zeros (1e-9): the batching changed the arithmetic's grouping only."""
    plant, kw = _old_case(case)
    r = tuning.tune(plant, structure, design_spec.Spec(*spec), **kw)
    assert r.feasible == feasible
    assert r.best.gain == pytest.approx(gain, rel=1e-9)
    np.testing.assert_allclose(r.best.zeros, zeros, rtol=0, atol=1e-9)


def test_rank_is_named_and_orders_stable_first():
    spec = design_spec.Spec(0.707, 1.5, 25.0)
    unstable = design_spec.rank_point(False, 0.9, 1.0, 0.0, 1.0, 1.2, spec)
    short = design_spec.rank_point(True, 0.5, 1.0, 10.0, 1.0, 0.9, spec)
    met = design_spec.rank_point(True, 0.8, 1.0, 10.0, 2.0, 0.9, spec)
    met_better = design_spec.rank_point(True, 0.8, 1.2, 20.0, 1.0, 0.9, spec)
    assert unstable.unstable == 1 and unstable.max_abs_pole_unstable == 1.2 and not unstable.meets
    assert short.zeta_shortfall == pytest.approx(0.207) and not short.meets
    assert met.meets and met.meets_both and met.settling_excess == 0.0
    assert sorted([unstable, short, met, met_better]) == [met_better, met, short, unstable]
    assert not design_spec.rank_point(
        True, 0.8, 1.5, 10.0, 1.0, 0.9, spec
    ).meets  # ts == bound misses (strict <)
    assert not design_spec.rank_point(True, 0.8, 1.0, 25.1, 1.0, 0.9, spec).meets


def test_surely_unstable_never_flags_a_stable_polynomial():
    """Against numpy roots on 4000 random characteristic polynomials of degree 2-10 (stable and not)."""
    rng = np.random.default_rng(3)
    for deg in (2, 4, 10):
        roots = rng.uniform(0.2, 1.3, (4000, deg)) * np.exp(1j * rng.uniform(0, np.pi, (4000, deg)))
        char = np.array(
            [
                np.real(
                    np.poly(np.r_[r[: deg // 2], np.conj(r[: deg // 2]), r[deg // 2 * 2 :].real])
                )
                for r in roots
            ]
        )
        pmax = np.array([np.abs(np.roots(c)).max() for c in char])
        sure = root_locus.surely_unstable(char)
        assert not np.any(sure & (pmax < 1.0))
        assert sure[pmax > 1.01].mean() > 0.9  # and it does catch the clearly unstable ones


def test_infeasible_result_is_the_closest_stable_design_with_a_verdict():
    plant = plant_forms.arx_plant(SOFT_A, [0.0] * 6 + SOFT_B, 0.15)
    r, msgs = tuning.tune_structures(plant, ["one_zero", "two_zeros"], design_spec.Spec(0.707, 1.5))
    assert not r.feasible and r.best.stable and len(msgs) == 2
    assert r.verdict.startswith("specification not met") and any(
        "settling" in v for v in r.violations
    )
    # closest over both structures: the two-zero design settles sooner than the one-zero one (122 s vs 211 s)
    assert r.best.structure == "two_zeros" and r.best.settling_s < 150.0
    independent = ct.feedback(
        ct.tf(r.best.gain * np.poly(r.best.zeros), [1, -2, 1], 0.15) * plant, 1
    )
    assert np.abs(ct.poles(independent)).max() < 1.0


# --------------------------------------------------------------------------------------
# margins and robustness
# --------------------------------------------------------------------------------------
def test_margins_against_the_root_locus_and_a_frequency_sweep():
    """GM up = Kc_max / Kc from the stable gain interval; PM from |L(e^{jωh})| = 1 on a dense grid."""
    k, zs = 0.11369835497829857, [0.8975]
    m = design_robustness.margins(G6, k, zs)
    ((_, k_max),) = root_locus.stable_gain_intervals(G6, zs)
    assert m["gain_margin_up"] == pytest.approx(k_max / k, rel=1e-3)
    w = np.linspace(0.05, np.pi / H6 * 0.999, 200001)
    z = np.exp(1j * w * H6)
    L = k * (z - zs[0]) / (z - 1) ** 2 * 1.9502 * (z - 0.9937) / (z**2 - 1.263 * z + 0.2632)
    i = np.flatnonzero(np.diff(np.sign(np.abs(L) - 1.0)))[0]
    pm = 180.0 + np.degrees(np.angle(L[i]))
    assert m["phase_margin_deg"] == pytest.approx(pm, abs=0.1)
    assert (
        m["gain_margin_down"] is not None and m["gain_margin_down"] < 1
    )  # conditionally stable (notes §0.1)


def test_arx_draws_shapes_delay_and_errors():
    rng = np.random.default_rng(0)
    cov = np.diag([1e-4, 1e-4, 1e-2, 1e-2])
    A, B, src = design_robustness.arx_draws(
        [1, -0.6, 0.08], [0, 0, 10.0, 0.5], cov=cov, nk=3, n_draws=5000, rng=rng
    )
    assert src == "param_cov" and A.shape == (5000, 3) and B.shape == (5000, 4)
    assert np.all(A[:, 0] == 1.0) and np.all(B[:, :2] == 0.0)
    assert B[:, 2].std() == pytest.approx(0.1, rel=0.05) and A[:, 1].mean() == pytest.approx(
        -0.6, abs=1e-3
    )
    _, _, src = design_robustness.arx_draws(
        [1, -0.6, 0.08], [10.0, 0.5], std=[0.01] * 4, n_draws=3, rng=rng
    )
    assert src == "param_std"
    with pytest.raises(ValueError, match="shape"):
        design_robustness.arx_draws(
            [1, -0.6, 0.08], [10.0, 0.5], cov=np.eye(3), rng=rng, name="models['x']"
        )
    with pytest.raises(ValueError, match="positive semi-definite"):
        design_robustness.arx_draws([1, -0.6, 0.08], [10.0, 0.5], cov=-np.eye(4), rng=rng)
    with pytest.raises(ValueError, match="neither param_cov nor param_std"):
        design_robustness.arx_draws([1, -0.6, 0.08], [10.0, 0.5], rng=rng)


def test_robustness_fraction_falls_with_uncertainty():
    """Zero covariance: every draw is the nominal plant, so the fraction is the full-model check's
    verdict (1). Wider covariances: the fraction falls, and stays in [0, 1]."""
    A, B, h = [1.0, -0.6, 0.08], [10.0, 0.5], 0.15
    plant = plant_forms.arx_plant(A, B, h)
    spec = design_spec.Spec(0.707, 1.5, 25.0)
    r = tuning.tune(plant, "two_zeros", spec)
    assert (
        r.feasible
        and design_robustness.check_on_full_model(plant, r.best.gain, r.best.zeros, spec)[
            "meets_spec"
        ]
    )
    fractions = []
    for scale in (0.0, 1e-3, 1e-1):
        draws = design_robustness.arx_draws(
            A,
            B,
            cov=scale * np.diag([1e-2, 1e-2, 1.0, 1.0]),
            n_draws=300,
            rng=np.random.default_rng(1),
        )
        rob = design_robustness.robustness(*draws[:2], h, r.best.gain, r.best.zeros, spec)
        assert 0.0 <= rob.fraction_meets_spec <= rob.fraction_stable <= 1.0
        fractions.append(rob.fraction_meets_spec)
    assert fractions[0] == 1.0 and fractions[2] < fractions[1] <= 1.0 and fractions[2] < 0.8


def test_tune_with_draws_applies_the_95_percent_rule():
    A, B, h = [1.0, -0.6, 0.08], [10.0, 0.5], 0.15
    plant, spec = plant_forms.arx_plant(A, B, h), design_spec.Spec(0.707, 1.5, 25.0)
    draws = design_robustness.arx_draws(
        A, B, cov=1e-4 * np.diag([1e-2, 1e-2, 1.0, 1.0]), n_draws=200, rng=np.random.default_rng(2)
    )
    r = tuning.tune(plant, "two_zeros", spec, draws=draws, robust_min=0.95)
    assert r.feasible and r.robustness is not None and r.robustness.fraction_meets_spec >= 0.95
    assert "95%" in r.message and r.robustness.source == "param_cov"
    with pytest.raises(ValueError, match="robust_min"):
        tuning.tune(plant, "two_zeros", spec, robust_min=1.5)


@pytest.mark.parametrize(
    "plant, zeros",
    [(G6, [0.7]), (G7, [0.35, 0.85]), (plant_forms.arx_plant(REAL_A, REAL_B, 0.05), [-0.5, 0.99])],
    ids=["ch6", "ch7", "realistic_nk22"],
)
def test_locus_map_is_python_controls_root_locus_map(plant, zeros):
    """The batched locus of the z-plane figures equals control.root_locus_map's loci exactly (same
    roots, same branch order), on loops of degree 4 and 28."""
    loop = plant_forms.controller_tf(1.0, zeros, plant.dt) * plant
    k = root_locus.default_gains(plant, 300, (-6.0, 3.0))
    np.testing.assert_array_equal(zplane.locus_map(loop, k), ct.root_locus_map(loop, gains=k).loci)
