"""The dissertation's published numbers, each with the equation or figure it comes from.

Source: M. Boivin, "Study of Kinesthetic Feedback Control for Compliant Proprioceptive Touch
for Soft Robotic Finger-like Actuators", UC Santa Cruz, 2021. Values are as printed (printing
errors included — the notebooks show them); ``note`` says what is known to be wrong.
Polynomial coefficients are highest power first; pressures in kPa, resistances in kΩ.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any


@dataclass(frozen=True)
class Published:
    """A number (or list of numbers, or a statement) as printed in the dissertation.

    ``source`` names where it stands (equation, table, section or a figure's printed annotation);
    ``quote`` is the text there, as printed (LaTeX included, whitespace aside), filled from
    :data:`QUOTES`; tests/test_paper_citations.py checks that it occurs in the dissertation's text.
    A value the text does not print (a root of (6.11) read off a plot, a DC gain) is no entry here:
    the notebooks compute it as an input."""

    value: Any
    source: str
    note: str = ""
    quote: str = ""


@dataclass(frozen=True)
class Tolerance:
    """How far a check may land from a printed value, and why — decided before comparing.

    ``why`` names the justification: the printed precision, a measurement resolution (one
    sample period), or a stated sampling effect. ``rel`` makes ``tol`` relative to |printed|.
    ``wide``: a tolerance wider than half the printed value (it could hardly fail) must say here
    why it cannot be tighter; :func:`kinesthetic.ledger.report.check` refuses it otherwise and
    LEDGER.md lists it.
    """

    tol: float
    why: str
    rel: bool = False
    wide: str = ""


PAPER: dict[str, Published] = {
    # --- Ch. 4: Harvard SSA (p in kPa, ΔR in kΩ) -------------------------------------------
    "ch4.curv_free": Published([0.0064, 0.93, 1.1], "Eq. (4.1)", "ΔRcf(p), quadratic"),
    "ch4.force_blocked": Published([0.4619, 0.03763], "Eq. (4.2)", "ΔRto(p) = a·e^(b·p), [a, b]"),
    "ch4.curv_blocked": Published([0.0055, 0.019, 5.5], "Eq. (4.3)", "ΔRco(p), quadratic"),
    "ch4.p_max_kpa": Published(165.0, "Fig. 4.3", "largest characterization pressure"),
    "ch4.curv_free_dmin": Published(0.93, "Eq. (4.8)", "min dΔRcf/dp"),
    "ch4.curv_free_dmax": Published(
        3.042, "Eq. (4.8)", "stated 'for p ∈ [0,160]' but it is the value at p = 165 (2.978 at 160)"
    ),
    "ch4.force_dmin": Published(0.01738, "Eq. (4.8)", "min dΔRto/dp (value at p = 0)"),
    "ch4.force_dmax": Published(8.6410, "Eq. (4.8)", "max dΔRto/dp, again the value at p = 165"),
    "ch4.Kc": Published(50.0, "Eq. (4.11)", "Dc(s) = Kc (s + zc)/s²"),
    "ch4.zc": Published(2.0, "Eq. (4.11)"),
    "ch4.Kt": Published(50.0, "Eq. (4.14)", "Dt(s) = Kt (s + zt)/s"),
    "ch4.zt": Published(5.0, "Eq. (4.14)"),
    "ch4.triangle_period_s": Published(5.0, "Fig. 4.8"),
    "ch4.threshold_kohm": Published(5.0, "Fig. 4.8", "above every free-motion error"),
    "ch4.contact_start_s": Published(2.0, "Fig. 4.10"),
    "ch4.switch_time_s": Published(3.95, "Fig. 4.10–4.12"),
    # --- Ch. 5: new finger, curvature sensor only ------------------------------------------
    "ch5.curv_free": Published([4.964e-5, -0.002687, 0.05297, 0.7648, 0.1988], "Eq. (5.2)"),
    "ch5.curv_blocked_tube": Published(
        [2.27e-5, -0.001145, 0.02184, -0.4481, 0.2213], "Eq. (5.4)", "derivative negative at low p"
    ),
    "ch5.curv_free_dmin": Published(
        0.1988, "Eq. (5.3)", "printing error: 0.1988 is the constant term; true min 0.7648 at p = 0"
    ),
    "ch5.curv_free_dmax": Published(10.7293, "Eq. (5.3)", "value at p = 50"),
    "ch5.p_max_kpa": Published(50.0, "§5.2.3", "pressure limit"),
    "ch5.p_step_kpa": Published(0.7, "§5.2.3", "characterization step, each held 15 s"),
    "ch5.osc_R1_ohm": Published(680.0, "Eq. (5.1)"),
    "ch5.osc_R2_ohm": Published(9900.0, "Eq. (5.1)"),
    "ch5.osc_C_F": Published(10e-9, "Eq. (5.1)"),
    "ch5.h_s": Published(0.2, "Eq. (5.7)"),
    "ch5.Kc": Published(0.07, "Eq. (5.7)", "printed with (z + zc); stable only as (z − zc)"),
    "ch5.zc": Published(0.955, "Eq. (5.7)"),
    "ch5.threshold_kohm": Published(33.0, "§5.3"),
    "ch5.sine_period_s": Published(4.0, "Fig. 5.6"),
    "ch5.box_side_m": Published(0.03, "§5.3.2"),
    "ch5.base_height_m": Published(0.057, "§5.3.2"),
    "ch5.tip_height_m": Published(0.0358, "§5.3.2"),
    "ch5.tip_to_edge_m": Published(0.0174, "§5.3.2"),
    "ch5.impeded_s": Published(1.54, "Fig. 5.7"),
    "ch5.detected_s": Published(1.72, "Fig. 5.7"),
    "ch5.light_settle_s": Published(4.65, "Fig. 5.7", "settles for t > 4.65 s"),
    "ch5.firm_settle_s": Published(4.23, "Fig. 5.7", "settles for t > 4.23 s"),
    # --- Ch. 6: multi-link finger in V-REP ------------------------------------------------
    "ch6.h_s": Published(0.05, "§6.3"),
    "ch6.prbs_bias": Published(1.0, "§6.3"),
    "ch6.prbs_amplitude": Published(1.0, "§6.3"),
    "ch6.arx_order": Published(6, "§6.3", "first n with < 1 % SSE improvement"),
    "ch6.B": Published(
        [1.419, 0.3242, -0.1622, -0.5952, -0.443, -0.5036], "Eq. (6.11)", "z⁻¹ … z⁻⁶"
    ),
    "ch6.A": Published([1, -0.2956, -0.2534, -0.2808, -0.1212, -0.0847, 0.0371], "Eq. (6.11)"),
    "ch6.pole_near_one": Published(
        0.9994, "§6.3 (Fig. 6.4)", "the one pole of (6.11)–(6.12) the text prints"
    ),
    "ch6.reduced_gain": Published(
        1.9502, "Eq. (6.13)", "G'(z) = 1.9502 (z − 0.9937)/(z² − 1.263z + 0.2632)"
    ),
    "ch6.reduced_zero": Published(
        0.9937, "§6.3 (Fig. 6.4), Eq. (6.13)", "the zero of G near 1, kept by the reduction G'(z)"
    ),
    "ch6.reduced_den": Published(
        [1, -1.263, 0.2632],
        "Eq. (6.13)",
        "rounded: 1 − 1.263 + 0.2632 = 0.0002, so its DC gain ≈ 61, not 28",
    ),
    "ch6.Kc": Published(3.8, "§6.4.1", "Dc(z) = Kc (z − zc)/(z − 1)²"),
    "ch6.zc": Published(0.7, "§6.4.1"),
    "ch6.zeta": Published(0.707, "§6.4.1"),
    "ch6.settling_s": Published(1.5, "§6.4.1"),
    "ch6.free_motion_runs": Published(
        20, "§6.4.2", "6 constant + 12 triangle (arm up) + 2 wrist roll"
    ),
    "ch6.threshold_constant": Published(1.0, "§6.4.2"),
    "ch6.threshold_ramp": Published(3.0, "§6.4.2"),
    "ch6.max_free_error_ramp": Published(2.5, "§6.4.2"),
    "ch6.firm_impeded_s": Published(0.7, "§6.4.3"),
    "ch6.firm_hold_s": Published(1.8, "§6.4.3"),
    "ch6.box_heights_m": Published([0.045, 0.035, 0.025], "§6.4.4"),
    "ch6.box_gaps_m": Published([0.115, 0.105], "§6.4.4"),
    "ch6.drag_speed_mps": Published(0.02, "§6.4.4"),
    "ch6.drag_refs_mm": Published([23.0, 24.0, 25.0], "§6.4.4"),
    "ch6.drag_threshold_mm": Published(1.0, "§6.4.4"),
    "ch6.antiwindup_save_below": Published(0.25, "§6.4.4"),
    "ch6.debounce_samples": Published(4, "§6.4.4"),
    "ch6.raster_step_m": Published(0.005, "§6.5"),
    "ch6.map_box_footprint_m": Published([0.1, 0.075], "§6.5"),
    "ch6.valve_wheel_m": Published([0.208, 0.209, 0.019], "§6.5"),
    "ch6.firm_yaw_deg": Published(60.0, "§6.4.3", "finger base rotated 60° from the world x-axis"),
    "ch6.firm_height_above_box_m": Published(0.05, "§6.4.3"),
    "ch6.firm_box_m": Published([0.10, 0.10, 0.08], "§6.4.3"),
    "ch6.firm_period_s": Published(2.0, "§6.4.3", "ramp (triangle) period"),
    "ch6.tap_box_m": Published([0.1, 0.1, 0.03], "§6.5"),
    "ch6.tap_approach_mps": Published(0.002, "§6.5"),
    "ch6.tap_lateral_mps": Published(0.003, "§6.5", "roughly"),
    "ch6.tap_periods_s": Published([2.0, 4.0], "§6.5"),
    "ch6.tap_thresholds_mm": Published([3.0, 2.0], "§6.5", "T for the 2 s and the 4 s period"),
    "ch6.tap_detection_ratio": Published(
        0.5, "§6.5", "the 4 s period has half the detections of the 2 s"
    ),
    # --- Ch. 7: soft finger on a mobile manipulator ---------------------------------------
    "ch7.h_s": Published(0.15, "§7.4"),
    "ch7.prbs_bias_kpa": Published(27.5, "§7.4"),
    "ch7.prbs_amplitude_kpa": Published(19.0, "§7.4", "p ∈ {8.5, 46.5} kPa"),
    "ch7.arx_order": Published(2, "§7.4", "from the tap (impulse) test"),
    "ch7.A": Published([1, -0.4305, 0.04118], "Eq. (7.10)"),
    "ch7.B": Published([26.85, -0.2633], "Eq. (7.11)", "z⁻¹, z⁻²"),
    "ch7.Kc": Published(0.25, "Eq. (7.13)", "Dc(z) = Kc (z − zc1)(z − zc2)/(z − 1)²"),
    "ch7.zc1": Published(0.35, "Eq. (7.13)"),
    "ch7.zc2": Published(0.85, "Eq. (7.13)"),
    "ch7.zeta": Published(0.707, "§7.5.1", "design criterion read off the root locus"),
    "ch7.free_motion_runs": Published(
        6, "§7.5.2", "constant and 6 s periodic × arm z, lift y, base x"
    ),
    "ch7.threshold_constant_kohm": Published(4.0, "§7.5.2"),
    "ch7.max_free_error_constant_kohm": Published(2.7, "§7.5.2"),
    "ch7.threshold_periodic_kohm": Published(22.0, "§7.5.2"),
    "ch7.max_free_error_periodic_kohm": Published(20.4, "§7.5.2"),
    "ch7.reference_period_s": Published(6.0, "§7.5.2"),
    "ch7.arm_speed_mps": Published(0.01, "§7.5.2"),
    "ch7.touch_impeded_s": Published(3.5, "§7.5.3"),
    "ch7.touch_detected_s": Published(4.65, "§7.5.3"),
    "ch7.box_heights_mm": Published([40.9, 49.3, 55.4], "§7.5.4"),
    "ch7.box_gaps_mm": Published([0.0, 60.0, 90.0], "§7.5.4"),
    "ch7.edge_threshold_kohm": Published(4.0, "§7.5.4"),
    "ch7.map_step_m": Published(0.008, "§7.6"),
    "ch7.map_box_footprint_m": Published([0.095, 0.03], "§7.6"),
    "ch7.touch_detected_firm_s": Published(
        4.66, "Fig. 7.8D", "the light touch: 4.65 s (Fig. 7.8C)"
    ),
    "ch7.edge_pressure_kpa": Published(
        38.0, "§7.6", "constant curvature reference at roughly 38 kPa (5.5 PSI)"
    ),
    "ch7.debounce_samples": Published(4, "§7.6"),
}


TOLERANCES: dict[str, Tolerance] = {}


def _add(
    published: dict[str, Published] | None = None, tolerances: dict[str, Tolerance] | None = None
) -> None:
    """Register printed results and tolerances; a key given twice, or a tolerance for an
    unknown key, is an error (each notebook's checks own one block below)."""
    for key, entry in (published or {}).items():
        if key in PAPER:
            raise ValueError(f"kinesthetic.ledger.paper: {key!r} is published twice")
        PAPER[key] = entry
    for key, tol in (tolerances or {}).items():
        if key not in PAPER:
            raise ValueError(f"kinesthetic.ledger.paper: tolerance for unknown key {key!r}")
        if key in TOLERANCES:
            raise ValueError(f"kinesthetic.ledger.paper: tolerance for {key!r} is given twice")
        if not tol.tol >= 0 or not tol.why:
            raise ValueError(
                f"kinesthetic.ledger.paper: tolerance for {key!r} needs tol >= 0 and a why"
            )
        printed = PAPER[key].value
        if isinstance(printed, (int, float)) and not isinstance(printed, bool) and not tol.wide:
            limit = tol.tol * abs(printed) if tol.rel else tol.tol
            if limit > 0.5 * abs(printed):
                raise ValueError(
                    f"kinesthetic.ledger.paper: the tolerance ±{limit:g} for {key!r} is wider than "
                    f"half the printed {printed!r}: tighten it or give wide= its reason"
                )
        TOLERANCES[key] = tol


# --- notebook 01: tolerances and further printed results it checks -------------------------
# A slope bound recomputed from printed coefficients may land within half a unit of its own last
# printed digit plus the rounding (half a unit of the last digit) of the coefficients it comes from.
# Notebook 02 checks the four Ch. 4 bounds too, with these tolerances.
_add(
    published={
        "ch4.static_models_fit": Published(
            "ΔRcf and ΔRco quadratic in p (4.1), (4.3), ΔRto exponential (4.2): "
            "the relations describe the characterization",
            "Fig. 4.4–4.6",
        ),
        "ch5.static_models_fit": Published(
            "4th-order polynomials (5.2), (5.4) describe the characterization", "Fig. 5.4, Fig. S3"
        ),
        "ch5.relations_positive_slope": Published(
            "all of the relations were fitted with 4th order polynomials with "
            "a positive derivative of ΔR with respect to p",
            "§5.2.3",
        ),
    },
    tolerances={
        "ch4.curv_free_dmin": Tolerance(
            0.005, "0.93 printed to 2 decimals; it is the printed coefficient itself"
        ),
        "ch4.curv_free_dmax": Tolerance(
            0.017,
            "3.042 printed to 3 decimals (±0.0005) plus 0.0064 of (4.1) rounded "
            "to ±5e-5, times 2·165 kPa (±0.0165)",
        ),
        "ch4.force_dmin": Tolerance(
            1e-5,
            "0.01738 printed to 5 decimals (±5e-6) plus a = 0.4619 and b = 0.03763 "
            "rounded to 1.1e-4 and 1.3e-4 relative (±4e-6)",
        ),
        "ch4.force_dmax": Tolerance(
            0.0093,
            "8.6410 printed to 4 decimals (±5e-5) plus b = 0.03763 rounded to "
            "±5e-6, times a·e^(165b)(1 + 165b) (±0.0083), and a to ±5e-5 (±0.0009)",
        ),
        "ch5.curv_free_dmin": Tolerance(
            1e-4,
            "printed to 4 decimals (±5e-5) plus the linear coefficient 0.7648 of "
            "(5.2), where the minimum lies, rounded to ±5e-5",
        ),
        "ch5.curv_free_dmax": Tolerance(
            0.007,
            "10.7293 printed to 4 decimals (±5e-5) plus the coefficients of (5.2) "
            "rounded to half their last digit, propagated to p = 50 kPa (±0.0068)",
        ),
    },
)

# --- notebook 02 ------------------------------------------------------------------------------
# (the Ch. 4 slope bounds it checks have their tolerances in the notebook 01 block)
_add(
    published={
        "ch4.threshold_above_free_errors": Published(
            "T = 5 kΩ is higher than any curvature tracking error of the "
            "free SSA on the triangular reference",
            "§4.5, Fig. 4.8",
        ),
    },
    tolerances={
        "ch4.switch_time_s": Tolerance(
            0.1,
            "calibrated on a 5 s grid of the blend time τ; one 5 s step of τ moves "
            "the switch by (t_sw − t_c)·5/τ ≈ 0.18 s, so the best grid value lands "
            "within ±0.09 s; 'around t = 3.95 seconds'",
        ),
    },
)

# --- notebook 03 ------------------------------------------------------------------------------
_H5 = "an event time: one sample period h = 0.2 s of Eq. (5.7)"
_add(
    published={
        "ch5.zero_z": Published(
            -0.955, "Eq. (5.7)", "(z + zc) as printed puts the zero at z = −zc"
        ),
        "ch5.detection_delay_s": Published(
            0.18, "Fig. 5.7D/F", "detected 1.72 s − impeded ≈ 1.54 s"
        ),
        "ch5.threshold_slightly_above_free": Published(
            "T = 33 kΩ is slightly higher than any error value seen while the finger is in free "
            "displacement",
            "§5.3.2",
        ),
        "ch5.error_settles_between_corners": Published(
            "the tracking error settled around zero between direction changes",
            "§5.3.1, Fig. 5.6A–C",
        ),
        "ch5.sinusoid_error_evenly_spread": Published(
            "with the sinusoidal reference the tracking error is not necessarily smaller, but more "
            "evenly distributed in time",
            "§5.3.2, Fig. 5.6A vs 5.7B",
        ),
        "ch5.curling_up_falls_short": Published(
            "curling up, against gravity, the finger struggles to reach the top of the reference "
            "(curling down it reaches it)",
            "§5.3.1, Fig. 5.6C",
        ),
        "ch5.antiwindup_keeps_stable": Published(
            "with the pressure saturated, the anti-windup keeps the finger from becoming unstable",
            "§5.3.1, Fig. 5.6D",
        ),
        "ch5.touch_maintains_contact": Published(
            "after the switch of the reference the finger maintains its contact (light and firm)",
            "§5.3.2, Eq. (5.9)–(5.11)",
        ),
        "ch5.firm_touch_firmer": Published(
            "the firm rule holds a higher reference than the light one, at a higher pressure",
            "§5.3.2, Fig. 5.7C/E",
        ),
        "ch5.firm_settles_before_light": Published(
            "the firm touch settles before the light one (t > 4.23 s against t > 4.65 s)",
            "Fig. 5.7D/F",
        ),
    },
    tolerances={
        "ch5.Kc": Tolerance(0.005, "printed to 2 decimals (0.07)"),
        "ch5.zc": Tolerance(0.0005, "printed to 3 decimals (0.955)"),
        "ch5.zero_z": Tolerance(0.0005, "printed to 3 decimals (0.955)"),
        "ch5.threshold_kohm": Tolerance(
            0.1,
            "'slightly higher' is not quantified: margins of 0–20 % "
            "around the rule's 10 % move T by ±10 %",
            rel=True,
        ),
        "ch5.impeded_s": Tolerance(0.2, _H5),
        "ch5.detected_s": Tolerance(0.2, _H5),
        "ch5.detection_delay_s": Tolerance(
            0.2,
            "a difference of two sampled event times: one sample period h = 0.2 s",
            wide="the printed delay (0.18 s) is shorter than one sample period h = 0.2 s: a sampled "
            "delay is a whole number of samples, so one sample is the finest resolution there is",
        ),
        "ch5.light_settle_s": Tolerance(0.2, _H5),
        "ch5.firm_settle_s": Tolerance(0.2, _H5),
    },
)

# --- notebook 04 ------------------------------------------------------------------------------
_SE_3 = "3 standard errors ({}) of the LS estimate on the 2000-sample PRBS record"
_ROOT = "printed to 4 decimals; a root of (6.11)–(6.12) recomputed"
_add(
    published={
        "ch6.reduced_den_z0": Published(
            PAPER["ch6.reduced_den"].value[2],
            "Eq. (6.13)",
            "z⁰ coefficient of the denominator of G'(z), printed to 4 decimals",
        ),
        "ch6.reduced_keeps_dcgain": Published(
            "G'(z) is obtained from G(z) by removing one or more pole-zero pairs, while keeping the "
            "DC gain unchanged, i.e., G'(1) = G(1)",
            "§6.3, Eq. (6.13)",
            "G(1) of (6.11)–(6.12) is not printed (≈ 28, computed); checked on (6.13) as printed",
        ),
        "ch6.one_removal_loses_phase": Published(
            "when pole–zero pairs are removed sequentially, only in one case G'(z) does not follow "
            "the phase of G(z)",
            "§6.3, Fig. 6.5",
            "checked with the 20° phase criterion below a fifth of Nyquist",
        ),
        "ch6.reduced_follows_data": Published(
            "for the same input sequence the 2nd-order model's one-step prediction closely follows "
            "the data",
            "§6.3, Fig. 6.6",
            "checked as a one-step fit (NRMSE) of at least 90 % on the estimation record",
        ),
        **{
            f"ch7.{c}": Published(v, "Eq. (7.10)–(7.11)", f"coefficient {c} of the Ch. 7 ARX(2, 2)")
            for c, v in zip(
                ("a1", "a2", "b1", "b2"), PAPER["ch7.A"].value[1:] + PAPER["ch7.B"].value
            )
        },
        "ch7.same_sensor_as_ch5": Published(
            "the Ch. 7 finger carries ionic-fluid sensors of the Ch. 5 kind, with the electrical "
            "subsystem of Ch. 5",
            "§7.3",
            "checked as: the (7.10)–(7.11) signal at 46.5 kPa within a factor 2 of Eq. (5.2)"
            " at 50 kPa",
        ),
        "ch7.tap_damped_oscillator": Published(
            "the tapped deflated finger's ΔR_c mimics the response of a damped harmonic oscillator",
            "§7.4, Fig. 7.3",
            "checked as: the AR order of every tap's free decay is 2 with complex poles of damping "
            "ratio below 0.5 (it rings)",
        ),
        "ch7.arx_errors_white": Published(
            "the model errors e(t_k) are a zero-mean white noise (the assumption of the estimate)",
            "§7.4, Eq. (7.1)",
            "checked as: the ARX(2, 2) residuals pass the whiteness and the input cross-correlation "
            "tests",
        ),
        "ch7.model_follows_new_data": Published(
            "on new data the second-order model's one-step prediction closely follows the output",
            "§7.4, Fig. 7.4",
            "checked as: one-step and simulated fits (NRMSE) of at least 90 % on the validation record",
        ),
    },
    tolerances={
        "ch6.pole_near_one": Tolerance(5e-5, _ROOT),
        "ch6.reduced_gain": Tolerance(5e-5, "printed to 4 decimals (1.9502)"),
        "ch6.reduced_zero": Tolerance(5e-5, "printed to 4 decimals (0.9937): " + _ROOT),
        "ch6.reduced_den": Tolerance(5e-4, "the z¹ coefficient is printed to 3 decimals (−1.263)"),
        "ch6.reduced_den_z0": Tolerance(5e-5, "printed to 4 decimals (0.2632)"),
        "ch6.arx_order": Tolerance(0, "an order is an integer"),
        "ch7.arx_order": Tolerance(0, "an order is an integer"),
        "ch7.a1": Tolerance(0.01, _SE_3.format(0.0033)),
        "ch7.a2": Tolerance(0.004, _SE_3.format(0.0013)),
        "ch7.b1": Tolerance(0.01, _SE_3.format(0.0033)),
        "ch7.b2": Tolerance(
            0.27,
            _SE_3.format(0.088),
            wide="b2 = −0.2633 is 1 % of b1 = 26.85: the PRBS record excites it little, one standard "
            "error (0.088) is a third of its value, so 3 s.e. span zero — a recovery that tells its "
            "order of magnitude, not its value; a tighter bound would fail on the record's noise",
        ),
    },
)

# --- notebook 05 ------------------------------------------------------------------------------
_add(
    published={
        "ch6.design_stable": Published(
            "Dc(z) = 3.8 (z − 0.7)/(z − 1)² closes a stable loop: Fig. 6.7 simulates it tracking the "
            "reference",
            "§6.4.1, Fig. 6.7",
        ),
        "ch6.spec_met_by_form": Published(
            "a controller of the form (6.15) meets ζ = 0.707 and ts < 1.5 s on G'(z)", "§6.4.1"
        ),
        "ch6.design_on_reduced_serves_full": Published(
            "a controller tuned on the reduced G'(z) (6.13) runs on the finger modelled by G(z) (6.11): "
            "the loop on G is stable",
            "§6.3–6.4.1",
        ),
        "ch7.eq714_is_eq713": Published(
            "in the time domain the controller Dc(z) of (7.13) is the difference equation (7.14)",
            "Eq. (7.13)–(7.14)",
        ),
        "ch7.spec_met_by_form": Published(
            "a controller of the form (7.13) meets ζ = 0.707 on G(z) (7.10–7.11)", "§7.5.1"
        ),
    },
    tolerances={
        "ch6.zeta": Tolerance(0.0005, "printed to 3 decimals; the worst ζ is recomputed exactly"),
        "ch7.zeta": Tolerance(0.0005, "printed to 3 decimals; the worst ζ is recomputed exactly"),
        "ch7.Kc": Tolerance(0.005, "printed to 2 decimals (0.25)"),
    },
)

# --- notebook 06 ------------------------------------------------------------------------------
_add(
    published={
        "ch6.constant_error_near_zero": Published(
            "once the finger reaches the steady state of the constant curvature reference, the error is "
            "very close to zero",
            "§6.4.2, Fig. 6.9a",
        ),
        "ch6.ramp_error_order_larger": Published(
            "for a reference composed of ramps the error is an order of magnitude larger than for a "
            "constant curvature",
            "§6.4.2, Fig. 6.9b–d",
        ),
        "ch6.shorter_period_larger_error": Published(
            "decreasing the period (faster flexion and extension) increases the error even more",
            "§6.4.2, Fig. 6.9b–d",
        ),
        "ch6.arm_motion_little_effect": Published(
            "the error is largely due to the type of reference signal used, and the motion of the arm "
            "has little effect on the error",
            "§6.4.2, Fig. 6.9",
        ),
        "ch6.thresholds_above_free_errors": Published(
            "below the threshold the finger is in free displacement: no free-motion error reaches T",
            "§6.4.2, Fig. 6.10",
        ),
        "ch7.constant_error_order_smaller": Published(
            "the error for a constant curvature is an order of magnitude smaller than for the periodic "
            "reference",
            "§7.5.2, Fig. 7.7b–c",
        ),
        "ch7.thresholds_above_free_errors": Published(
            "T = 4 and T = 22 are slightly larger than the max free errors: no free-motion error reaches T",
            "§7.5.2, Fig. 7.7",
        ),
        "ch7.error_settles_between_direction_changes": Published(
            "the measurement tracks the reference, the error settling to zero before changing "
            "directions, for the finger curling down, to the side and up",
            "Fig. 7.6B–D, F–H",
        ),
        "ch7.pressure_within_working_range": Published(
            "the pressure used to compose the reference signal is within the working range of the "
            "actuator, in every orientation",
            "Fig. 7.6",
        ),
    },
    tolerances={
        "ch6.max_free_error_ramp": Tolerance(0.05, "printed to one decimal: 2.5"),
        "ch6.threshold_ramp": Tolerance(0.5, "printed as an integer: T = 3"),
        "ch6.threshold_constant": Tolerance(0.5, "printed as an integer: T = 1"),
        "ch7.max_free_error_constant_kohm": Tolerance(0.05, "printed to one decimal: 2.7"),
        "ch7.max_free_error_periodic_kohm": Tolerance(0.05, "printed to one decimal: 20.4"),
        "ch7.threshold_constant_kohm": Tolerance(0.5, "printed as an integer: T = 4"),
        "ch7.threshold_periodic_kohm": Tolerance(0.5, "printed as an integer: T = 22"),
    },
)

# --- notebook 06, beyond the paper: predictions of the simulated fingers the text does not make --
# No printed statement: filed under "other" (LEDGER.md's Other section, not counted as printed);
# each is a row that holds or not, so a finger where one fails does not stop the notebook.
_NB06_BEYOND = "beyond the paper (§7.5.2 detects with the two-sided |e| block, Eq. 7.15)"
_add(
    published={
        "other.ch7_one_sided_detectors_miss_frontal_pushes": Published(
            "the one-sided detectors (sign·e, sign·(e − ê) and its CUSUM) miss exactly the contacts "
            "that bend the finger further: the frontal pushes (arm motion z)",
            _NB06_BEYOND,
        ),
        "other.ch7_fixed_threshold_misses_frontal_pushes": Published(
            "the fixed one-sided threshold misses at least the frontal pushes", _NB06_BEYOND
        ),
        "other.ch7_residual_detectors_no_later": Published(
            "at equal (zero) false-alarm rate on the calibration runs, a residual detector "
            "(e − ê or its CUSUM) detects no later than the fixed threshold (median delay)",
            _NB06_BEYOND,
        ),
        "other.ch7_zero_margin_fires": Published(
            "a threshold at the suite's maximum (m = 3 runs per kind) is exceeded by more than 5 % "
            "of new free runs (about 1/(m + 1))",
            "beyond the paper (§7.5.2 rests each T on three runs per kind)",
        ),
    },
)

# --- notebook 07 ------------------------------------------------------------------------------
_NB07_H6 = "one sample period h = 0.05 s (§6.3): an event time read off sampled data"
_NB07_H7 = "one sample period h = 0.15 s (§7.4): an event time read off sampled data"
_add(
    published={
        "ch6.firm_contact_held": Published(
            "the firm touch keeps the contact at every sample after the hold starts (t > 1.8 s)",
            "Fig. 6.11b",
        ),
        "ch6.drag_boxes_found": Published(
            3, "Fig. 6.12b", "each box found by a front and a back edge"
        ),
        "ch6.drag_error_by_height": Published(
            "the error level while dragging gives some insight into the height difference", "§6.5"
        ),
        "ch6.antiwindup_holds_saved": Published(
            "while the edge block is set the controller holds the command saved the last time "
            "|e| < 0.25 mm and restarts from it on release",
            "§6.5",
        ),
        "ch6.tap_slow_detects_quicker": Published(
            "the 4 s period with its lower T detected the box quicker on the approach", "§6.5"
        ),
        "ch6.tap_slow_shorter_distance": Published(
            "the 4 s period detected the box for a shorter distance (the finger was extended at the "
            "end of the box's surface)",
            "§6.5",
        ),
        "ch7.firm_needs_higher_pressure": Published(
            "the firm touch's higher reference needs a higher pressure to hold than the light touch",
            "§7.5.3",
        ),
        "ch7.edge_boxes_found": Published(3, "Fig. 7.9E–F", "three boxes found 60 and 90 mm apart"),
    },
    tolerances={
        "ch6.firm_impeded_s": Tolerance(0.05, _NB07_H6),
        "ch6.drag_boxes_found": Tolerance(0, "a count of boxes: exact"),
        "ch6.debounce_samples": Tolerance(0, "a count of samples: exact"),
        "ch6.antiwindup_save_below": Tolerance(0.005, "printed to two decimals (0.25 mm)"),
        "ch6.tap_detection_ratio": Tolerance(
            0.0625,
            "one detection of the 4 s run: the 0.1 m box at 0.003 m/s takes ≈ 33 s, 16 "
            "periods of 2 s, so one detection moves the ratio by 1/16",
        ),
        "ch7.touch_impeded_s": Tolerance(0.15, _NB07_H7),
        "ch7.touch_detected_s": Tolerance(0.15, _NB07_H7),
        "ch7.touch_detected_firm_s": Tolerance(0.15, _NB07_H7),
        "ch7.edge_boxes_found": Tolerance(0, "a count of boxes: exact"),
    },
)

# --- notebook 08 ------------------------------------------------------------------------------
_add(
    published={
        "ch6.map_height_by_error": Published(
            "taller boxes give a larger error on the map: the heights are told apart",
            "§6.5, Fig. 6.13b",
        ),
        "ch6.map_detects_objects": Published(
            "the search pattern maps the workspace from the tracking error to detect multiple "
            "objects",
            "§6.5, Fig. 6.13b",
        ),
        "ch6.map_reconstruction_accurate": Published(
            "the map is a fairly accurate reconstruction of the workspace plane", "§6.5, Fig. 6.13b"
        ),
        "ch6.wheel_circle_reconstructed": Published(
            "the circular shape of the valve wheel is easily reconstructed", "§6.5, Fig. 6.13d"
        ),
        "ch6.wheel_inner_detail_reconstructed": Published(
            "the inner detail of the valve wheel (hub and spokes) is easily reconstructed",
            "§6.5, Fig. 6.13d",
        ),
        "ch7.map_height_by_color": Published(
            "the varying heights are indicated by the change in color (the amount of error)",
            "§7.6, Fig. 7.9G–I",
        ),
        "ch7.map_boxes_found": Published(
            3, "§7.6, Fig. 7.9H–I", "three boxes told apart 60 and 90 mm apart"
        ),
        "ch7.map_shows_where_objects_are": Published(
            "the map shows roughly where in the scene the objects are", "§7.6, Fig. 7.9G–I"
        ),
        "ch7.map_panels": Published(
            2, "§7.6", "'Figures 7.9G-H'; 'Figures 7.9G-I' two sentences later and in the caption"
        ),
    },
    tolerances={
        "ch6.map_box_footprint_m": Tolerance(
            0.005,
            "one pass step (ch6.raster_step_m = 0.005 m): the map's resolution across the "
            "passes, the coarser of its two (cells along the passes are 4 mm)",
        ),
        "ch6.valve_wheel_m": Tolerance(
            0.005,
            "one pass step (ch6.raster_step_m = 0.005 m): the map's resolution across the passes",
        ),
        "ch7.map_box_footprint_m": Tolerance(
            0.008,
            "one pass step (ch7.map_step_m = 0.008 m): the map's resolution across the passes",
        ),
        "ch7.box_gaps_mm": Tolerance(
            1.5, "one sample of base travel along the passes: 0.01 m/s × h 0.15 s = 1.5 mm"
        ),
        "ch7.map_boxes_found": Tolerance(0, "a count of boxes: exact"),
        "ch7.map_panels": Tolerance(0, "a count of figure panels: exact"),
    },
)

# --- notebook 09 ------------------------------------------------------------------------------
# Textbook values its CUSUM is checked against, not the dissertation's (the prefix "other" files them
# under Other in the ledger).
_add(
    published={
        "other.cusum_arl0_two_sided_h4": Published(
            168.0,
            "Montgomery, Table 9.3 (Page 1954)",
            "two-sided tabular CUSUM, k = 0.5, h = 4, no shift",
        ),
        "other.cusum_arl0_two_sided_h5": Published(
            465.0,
            "Montgomery, Table 9.3 (Page 1954)",
            "two-sided tabular CUSUM, k = 0.5, h = 5, no shift",
        ),
        "other.cusum_arl1_h4_shift1": Published(
            8.38, "Montgomery, Table 9.3 (Page 1954)", "k = 0.5, h = 4, a 1σ shift"
        ),
    },
    tolerances={
        "other.cusum_arl0_two_sided_h4": Tolerance(0.5, "printed to integers"),
        "other.cusum_arl0_two_sided_h5": Tolerance(0.5, "printed to integers"),
        "other.cusum_arl1_h4_shift1": Tolerance(0.005, "printed to 2 decimals"),
    },
)


# --- where each number stands: the text as printed -----------------------------------------------
#: key → the dissertation's text that prints the value (a statement's key: the sentence it paraphrases).
#: Derived entries quote what they are derived from: ch5.detection_delay_s (1.72 − 1.54 s);
#: ch6.prbs_amplitude quotes §3.3's example ±1, which §6.3 uses with p_bias = 1. Keys "other.…" cite
#: their textbook.
QUOTES: dict[str, str] = {
    "ch4.curv_free": r"\Delta R_{\rm cf}(p) = 0.0064p^2 + 0.93p + 1.1 \tag{4.1}",
    "ch4.force_blocked": r"\Delta R_{\rm to}(p) = 0.4619 e^{0.03763p} \tag{4.2}",
    "ch4.curv_blocked": r"\Delta R_{\rm co}(p) = 0.0055 p^2 + 0.019 p + 5.5 \tag{4.3}",
    "ch4.p_max_kpa": "b) Free SSA at 165 kPa",
    "ch4.curv_free_dmin": (
        r"0.93 \le \frac{\partial (\Delta R_{\rm cf}(p))}{\partial p} \le 3.042 \tag{4.8}"
    ),
    "ch4.curv_free_dmax": (
        r"since for $p \in [0, 160]$ (kPa), expression (4.1) results in $$0.93 \le \frac{\partial "
        r"(\Delta R_{\rm cf}(p))}{\partial p} \le 3.042 \tag{4.8}"
    ),
    "ch4.force_dmin": (
        r"in which based on (4.2), we have $0.01738 \le \frac{\partial (\Delta R_{\rm "
        r"to}(p))}{\partial p} \le 8.6410.$"
    ),
    "ch4.force_dmax": (
        r"we have $0.01738 \le \frac{\partial (\Delta R_{\rm to}(p))}{\partial p} \le 8.6410.$"
    ),
    "ch4.Kc": "We ultimately decided to use $z_c = 2$, $K_c = 50$",
    "ch4.zc": "We ultimately decided to use $z_c = 2$",
    "ch4.Kt": "we played with K_t and z_t to obtain $K_t = 50$ and $z_t = 5$",
    "ch4.zt": "to obtain $K_t = 50$ and $z_t = 5$",
    "ch4.triangle_period_s": "The period of the reference is 5 seconds",
    "ch4.threshold_kohm": (
        r"The threshold $T = 5k\Omega$ (see expression (4.10)) is determined as a value that is "
        r"higher than"
    ),
    "ch4.contact_start_s": (
        "At the time t = 2 seconds, the disturbance begins to be introduced, simulating contact "
        "with the object"
    ),
    "ch4.switch_time_s": "the error passes the threshold around the time t = 3.95seconds",
    "ch5.curv_free": (
        r"\Delta R_{\rm cf}(p) = 4.964 \cdot 10^{-5} p^4 - 0.002687 p^3$$ "
        r"$$+0.05297p^2+0.7648p+0.1988$$ , (5.2)"
    ),
    "ch5.curv_blocked_tube": (
        r"\Delta R_{\rm co}(p) = 2.27 \cdot 10^{-5} p^4 - 0.001145 p^3 + 0.02184 p^2 - 0.4481 p + "
        r"0.2213, \quad (5.4)"
    ),
    "ch5.curv_free_dmin": (
        r"\frac{\partial(\Delta R_{\rm cf}(p))}{\partial p} \in [0.1988, 10.7293]. \tag{5.3}"
    ),
    "ch5.curv_free_dmax": r"\in [0.1988, 10.7293]. \tag{5.3}",
    "ch5.p_max_kpa": "was increased in increments of 0.7 kPa (0.1 PSI) to 50 kPa (7.25 PSI)",
    "ch5.p_step_kpa": "was increased in increments of 0.7 kPa (0.1 PSI)",
    "ch5.osc_R1_ohm": r"$R_1 = 680 \ \Omega$",
    "ch5.osc_R2_ohm": r"$R_2 = 9.9 \ k\Omega$",
    "ch5.osc_C_F": r"$C = 10 \ nF$",
    "ch5.h_s": "where h = 0.2s is the sample time",
    "ch5.Kc": "we selected $K_c = 0.07$ and $z_c = 0.955$",
    "ch5.zc": "$z_c = 0.955$",
    "ch5.threshold_kohm": r"the threshold (pink) at $T = 33k\Omega$",
    "ch5.sine_period_s": "the sinusoidal reference signal with a period of 4*s*",
    "ch5.box_side_m": r"The box had the dimensions of $0.03m \times 0.03m \times 0.03m$",
    "ch5.base_height_m": "mounted 0.057m above the top of the surface",
    "ch5.tip_height_m": "The height between the tip of the finger and the surface was 0.0358m",
    "ch5.tip_to_edge_m": (
        "the horizontal distance between the tip of the finger and the front edge of the box was "
        "0.0174m"
    ),
    "ch5.impeded_s": r"The motion is impeded at $t \approx 1.54s$",
    "ch5.detected_s": "the touch is detected at t = 1.72s",
    "ch5.light_settle_s": "the finger maintains the light touch on the object (t > 4.65s)",
    "ch5.firm_settle_s": "the finger maintains the firmer touch on the object (t > 4.23s)",
    "ch6.h_s": "The model sample time is $t_{k+1} - t_k = 0.05$ seconds",
    "ch6.prbs_bias": r"p(t_k) = p_{bias} + u_b(t_k), \ p_{bias} = 1",
    "ch6.prbs_amplitude": r"p_b(0) = \{-1, 1\}",
    "ch6.arx_order": "From this, we obtain the 6th order model with parameters resulting in",
    "ch6.B": (
        "B(z) = 1.419z^{-1} + 0.3242z^{-2} - 0.1622z^{-3} - 0.5952z^{-4}$$ $$-0.443z^{-5} - "
        "0.5036z^{-6} \\quad (6.11)"
    ),
    "ch6.A": (
        "A(z) = 1 - 0.2956z^{-1} - 0.2534z^{-2} - 0.2808z^{-3}$$ $$- 0.1212z^{-4} - 0.0847z^{-5} "
        "+ 0.0371z^{-6}, \\quad (6.12)"
    ),
    "ch6.pole_near_one": (
        "the pole at 0.9994+j0 and the zero at 0.9937+j0 are almost on the top of each other"
    ),
    "ch6.reduced_gain": r"G'(z) = 1.9502 \frac{z - 0.9937}{z^2 - 1.263z + 0.2632}.$$ (6.13)",
    "ch6.reduced_zero": "the zero at 0.9937+j0",
    "ch6.reduced_den": r"\frac{z - 0.9937}{z^2 - 1.263z + 0.2632}",
    "ch6.Kc": "From these, we tune $K_c = 3.8$ and $z_c = 0.7$",
    "ch6.zc": "we tune $K_c = 3.8$ and $z_c = 0.7$",
    "ch6.zeta": (
        r"we use criteria of the damping ratio of $\zeta = 0.707$ and the settling time $t_s < "
        r"1.5sec$"
    ),
    "ch6.settling_s": "the settling time $t_s < 1.5sec$ on the root locus diagram",
    "ch6.free_motion_runs": "we performed a total of 20 experiments",
    "ch6.threshold_constant": "For a constant curvature reference, we chose a threshold T = 1.",
    "ch6.threshold_ramp": (
        "For a ramp reference, we chose a threshold of T = 3 to be slightly larger than the max "
        "error seen at $|e_{max}| = 2.5$"
    ),
    "ch6.max_free_error_ramp": "slightly larger than the max error seen at $|e_{max}| = 2.5$",
    "ch6.firm_impeded_s": r"(b) The motion is impeded at $t \approx 0.7s$",
    "ch6.firm_hold_s": "the finger maintains a firm touch on the object (t > 1.8s)",
    "ch6.box_heights_m": "three boxes of varying heights of 0.045m, 0.035m, and 0.025m",
    "ch6.box_gaps_m": (
        "The largest and middle boxes were separated by 0.115m and the middle and smallest boxes "
        "were separated by 0.105m"
    ),
    "ch6.drag_speed_mps": (
        "the finger sweeps the y-direction of the workspace at a speed of roughly 0.02m/s"
    ),
    "ch6.drag_refs_mm": "three different curvature reference values, 23mm, 24mm, and 25mm",
    "ch6.drag_threshold_mm": "In these experiments, we use the threshold, T = 1mm",
    "ch6.antiwindup_save_below": "when the error was small, e(k) < 0.25",
    "ch6.debounce_samples": "we checked for four consecutive samples of the edge signal",
    "ch6.raster_step_m": (
        "the finger moved across the x-direction in increments of 0.005m, which is half the width "
        "of the finger"
    ),
    "ch6.map_box_footprint_m": "where all the boxes have a width of 0.1m and length of 0.075m",
    "ch6.valve_wheel_m": "The wheel in the scene is 0.208mx 0.209m x 0.019m",
    "ch6.firm_yaw_deg": "the finger base is rotated 60° from the x-axis of the world frame",
    "ch6.firm_height_above_box_m": "held 0.05m above the top of the box",
    "ch6.firm_box_m": r"The box has the dimensions of $0.10m \times 0.10m \times 0.080m$",
    "ch6.firm_period_s": (
        "a reference that causes the finger to do a full flexion and extension in roughly 2 "
        "seconds is sufficient"
    ),
    "ch6.tap_box_m": "a scene with one box that was 0.1mx0.1mx0.03mand weighed 2.5kg",
    "ch6.tap_approach_mps": "moved in the -y-direction toward the object at a speed of 0.002m/s",
    "ch6.tap_lateral_mps": (
        "moved in the x-direction laterally along its surface at a speed of roughly 0.003m/s"
    ),
    "ch6.tap_periods_s": (
        "The first used a periodic signal of two seconds with a threshold of T = 3mm. The second "
        "one used a slower periodic signal of four seconds"
    ),
    "ch6.tap_thresholds_mm": (
        "a periodic signal of two seconds with a threshold of T = 3mm. The second one used a "
        "slower periodic signal of four seconds and a threshold of T = 2mm"
    ),
    "ch6.tap_detection_ratio": (
        "the four-second period has half of the detections of the two-second signal"
    ),
    "ch7.h_s": "The model sample time is $t_{k+1} - t_k = 0.15$ seconds",
    "ch7.prbs_bias_kpa": r"The bias $p_{bias} = 27.5 \ (kPa)$",
    "ch7.prbs_amplitude_kpa": r"p(t_k) = p_{bias} + p_b(t_k), \ p_b(t_k) = 19 \ (kPa)$$ (7.6)",
    "ch7.arx_order": "we chose to identify a second order model using the linear",
    "ch7.A": "A(z) = 1 - 0.4305z^{-1} + 0.04118z^{-2}, (7.10)",
    "ch7.B": "B(z) = 26.85z^{-1} - 0.2633z^{-2}, (7.11)",
    "ch7.Kc": "From these, we tune $K_c = 0.25$, $z_{c1} = 0.35$ and $z_{c2} = 0.85$",
    "ch7.zc1": "$z_{c1} = 0.35$",
    "ch7.zc2": "$z_{c2} = 0.85$",
    "ch7.zeta": (
        r"we utilized the root locus diagram in Matlab and designed for criteria of the damping "
        r"ratio of $\zeta = 0.707$"
    ),
    "ch7.free_motion_runs": (
        "experiments were performed using both a constant curvature as well as a six second "
        "periodic signal while the arm was in motion for a 3D workspace"
    ),
    "ch7.threshold_constant_kohm": "For a constant curvature reference, we chose a threshold T = 4",
    "ch7.max_free_error_constant_kohm": "slightly larger than the max errors of 2.7 and 20.4",
    "ch7.threshold_periodic_kohm": "for a ramp reference, we chose a threshold of T = 22",
    "ch7.max_free_error_periodic_kohm": (
        "the max errors of 2.7 and 20.4 seen in the error distributions"
    ),
    "ch7.reference_period_s": "a six second periodic signal while the arm was in motion",
    "ch7.arm_speed_mps": (
        "All motion with respect to the Stretch RE1 robot was executed at a speed of 0.01m/s"
    ),
    "ch7.touch_impeded_s": r"begins to become impeded by the block at roughly $t \approx 3.5s$",
    "ch7.touch_detected_s": "(C) The touch shown in (A) is detected at t = 4.65s",
    "ch7.box_heights_mm": (
        "three rectangular boxes are used of varying heights of 40.9*mm*, 49.3*mm* and 55.4*mm*"
    ),
    "ch7.box_gaps_mm": (
        "the same boxes are used, and separated 60*mm* apart. In the third experiment (see "
        "Figures 7.9C,F,I), the same boxes are separated by 90*mm*"
    ),
    "ch7.edge_threshold_kohm": "For a constant curvature reference, we chose a threshold T = 4",
    "ch7.map_step_m": "drives forward in the x-direction by half the width of the finger, 0.008m",
    "ch7.map_box_footprint_m": "where all the boxes have a width of 0.095m and length of 0.03m",
    "ch7.touch_detected_firm_s": "(D) The touch shown in (B) is detected at t = 4.66s",
    "ch7.edge_pressure_kpa": "based on an inflation value of roughly 38 kPa (5.5 PSI)",
    "ch7.debounce_samples": "we checked for four consecutive samples of the edge signal",
    "ch4.static_models_fit": "and fit the data to obtain an approximate analytical relation as",
    "ch5.static_models_fit": "Each sensor data was fit using a 4th order polynomial.",
    "ch5.relations_positive_slope": (
        "All of the relations were fitted with the 4th order polynomials and the positive "
        "derivative of ΔR with respect to p"
    ),
    "ch4.threshold_above_free_errors": (
        "is determined as a value that is higher than any value of the curvature reference "
        "tracking error plotted in Fig. 4.8"
    ),
    "ch5.zero_z": r"D_c(z) = K_c \frac{z + z_c}{(z - 1)^2}$$ (5.7)",
    "ch5.detection_delay_s": (
        r"The motion is impeded at $t \approx 1.54s$, the touch is detected at t = 1.72s"
    ),
    "ch5.threshold_slightly_above_free": (
        "The threshold is chosen to be a value slightly higher than any error value seen while "
        "the finger is in free displacement (shown in Fig. 7B)"
    ),
    "ch5.error_settles_between_corners": (
        "The tracking error settled around zero between direction changes"
    ),
    "ch5.sinusoid_error_evenly_spread": (
        "the magnitude of the reference tracking error is not necessarily smaller, but more "
        "evenly distributed in time"
    ),
    "ch7.tap_damped_oscillator": (
        "We can see from the data that ΔR_c mimics the response of a damped harmonic oscillator."
    ),
    "ch7.arx_errors_white": (
        "We estimate them based on the assumption that the sequence of model errors $e(t_k)$ is a "
        "zero-mean white noise."
    ),
    "ch7.model_follows_new_data": (
        "we compute the one step prediction for the second order model on new data to show that "
        "for the same input sequence, the model output closely follows the data from our "
        "experiments as shown in Fig. 7.4."
    ),
    "ch5.curling_up_falls_short": (
        "For the case of the finger curling up, the resulting control data showed that the finger "
        "struggled to curl to the maximum reference."
    ),
    "ch5.antiwindup_keeps_stable": (
        "showed that the anti-windup designed to stop integration worked to keep the finger from "
        "becoming unstable"
    ),
    "ch5.touch_maintains_contact": (
        "contact with the object is maintained by switching the reference to a constant "
        "curvature, which allows the finger to maintain its contact. The threshold is chosen to be "
        "a value slightly higher"
    ),
    "ch5.firm_touch_firmer": (
        "the reference signal ΔR_c^{ref} is held at a value to maintain a firmer touch"
    ),
    "ch5.firm_settles_before_light": (
        "the finger maintains the light touch on the object (t > 4.65s). (E) The finger after the "
        "contact is detected and the reference signal ΔR_c^{ref} is held at a value to maintain a "
        "firmer touch. (F) The motion is impeded at $t \\approx 1.54s$, the touch is detected at "
        "t = 1.72s and the finger maintains the firmer touch on the object (t > 4.23s)"
    ),
    "ch6.reduced_den_z0": "z^2 - 1.263z + 0.2632",
    "ch6.reduced_keeps_dcgain": (
        "by removing one or more pole-zero pairs, while keeping the DC gain unchanged, i.e., "
        "G'(1) = G(1)"
    ),
    "ch6.one_removal_loses_phase": (
        "When we sequentially remove pole-zero pairs, we obtain that only in one case G'(z) does "
        "not follow the phase of G(z)"
    ),
    "ch6.reduced_follows_data": (
        "the one step prediction for the 2nd order model to show that for the same input "
        "sequence, the model output closely follows the data from our experiments"
    ),
    "ch7.a1": "A(z) = 1 - 0.4305z^{-1}",
    "ch7.a2": "+ 0.04118z^{-2}, (7.10)",
    "ch7.b1": "B(z) = 26.85z^{-1}",
    "ch7.b2": "- 0.2633z^{-2}, (7.11)",
    "ch7.same_sensor_as_ch5": (
        "is a pneumatic-based actuator containing embedded ionically conductive fluidic sensors"
    ),
    "ch6.design_stable": (
        "Figure 6.7 shows a numerical simulation in MATLAB of the curvature controller with the "
        "determined parameters in free displacement"
    ),
    "ch6.spec_met_by_form": r"D_c(z) = K_c \frac{z - z_c}{(z - 1)^2},$$ (6.15)",
    "ch6.design_on_reduced_serves_full": r"we need $\lim_{z\to 1}(z-1)D_c(z)G'(z) = \infty$",
    "ch7.eq714_is_eq713": (
        "(7.14) which describes the relationship between the residual error $e(t_k)$ and the "
        "pressure $p(t_k)$"
    ),
    "ch7.spec_met_by_form": r"D_c(z) = K_c \frac{(z - z_{c1})(z - z_{c2})}{(z - 1)^2},$$ (7.13)",
    "ch6.constant_error_near_zero": (
        "once the finger reaches the steady state of the constant curvature reference"
    ),
    "ch6.ramp_error_order_larger": "the error is an order of magnitude larger",
    "ch6.shorter_period_larger_error": (
        "decreasing the period (i.e., increasing the speed of the flexion and extension of the "
        "finger) increases the error even more"
    ),
    "ch6.arm_motion_little_effect": (
        "the error is largely due to the type of reference signal used, and the motion of the arm "
        "has little effect on the error"
    ),
    "ch6.thresholds_above_free_errors": (
        "If the error of the system is below the threshold, then it is an indication that the "
        "finger is in free displacement"
    ),
    "ch7.constant_error_order_smaller": (
        "Since the error for a constant curvature reference compared to a ramp reference varies "
        "by an order of magnitude, we chose to use two thresholds"
    ),
    "ch7.thresholds_above_free_errors": (
        "Each of these values are chosen to be slightly larger than the max errors of 2.7 and 20.4"
    ),
    "ch7.error_settles_between_direction_changes": "before changing directions",
    "ch7.pressure_within_working_range": (
        "the pressure used to compose the reference signal is within the working range of the "
        "finger"
    ),
    "ch6.firm_contact_held": "the finger maintains a firm touch on the object (t > 1.8s)",
    "ch6.drag_boxes_found": (
        "its curvature naturally decreases while being dragged across the three boxes"
    ),
    "ch6.drag_error_by_height": (
        "the error signal in Fig. 6.12b also gives some insight into the height difference of the "
        "objects"
    ),
    "ch6.antiwindup_holds_saved": (
        "we first saved the control input required for the curvature seen when the error was very "
        "small"
    ),
    "ch6.tap_slow_detects_quicker": (
        "Since the error threshold for the slower signal was lower, it detected the box quicker"
    ),
    "ch6.tap_slow_shorter_distance": (
        "it also detected the box for a shorter distance since the finger was in an extension at "
        "the end of the box's surface"
    ),
    "ch7.firm_needs_higher_pressure": (
        "This creates a firmer touch since the higher reference value requires a higher pressure"
    ),
    "ch7.edge_boxes_found": "three rectangular boxes are used of varying heights",
    "ch6.map_height_by_error": (
        "The result of that mapping can be seen in Fig. 6.13b. The varying heights are indicated "
        "by the change in color which represents the amount of error"
    ),
    "ch6.map_detects_objects": (
        "This broader search pattern was used to create a mapping of the workspace utilizing the "
        "tracking error signal to detect multiple objects"
    ),
    "ch6.map_reconstruction_accurate": (
        "The data also show a fairly accurate reconstruction of the workspace plane"
    ),
    "ch6.wheel_circle_reconstructed": (
        "allowed for the circular shape of the wheel and the inner detail to be easily "
        "reconstructed"
    ),
    "ch6.wheel_inner_detail_reconstructed": (
        "the circular shape of the wheel and the inner detail to be easily reconstructed"
    ),
    "ch7.map_height_by_color": (
        "The result of that mapping can be seen in Figures 7.9G-I. The varying heights are "
        "indicated by the change in color which represents the amount of error"
    ),
    "ch7.map_boxes_found": (
        "is used to create a mapping of the workspace from the tracking error signal to detect "
        "multiple objects"
    ),
    "ch7.map_shows_where_objects_are": (
        "It not only shows roughly where in the scene the objects are"
    ),
    "ch7.map_panels": (
        "The reconstruction of the scene in Figures 7.9G-H is composed only of the end-effector "
        "position and curvature error"
    ),
    # notebook 06, beyond the paper: the text each prediction departs from
    "other.ch7_one_sided_detectors_miss_frontal_pushes": r"\left| R_c^{ref} - R_c \right| > T, \tag{7.15}",
    "other.ch7_fixed_threshold_misses_frontal_pushes": r"\left| R_c^{ref} - R_c \right| > T, \tag{7.15}",
    "other.ch7_residual_detectors_no_later": r"\left| R_c^{ref} - R_c \right| > T, \tag{7.15}",
    "other.ch7_zero_margin_fires": (
        "Each of these values are chosen to be slightly larger than the max errors of 2.7 and 20.4"
    ),
    "other.cusum_arl0_two_sided_h4": (
        "Montgomery, Introduction to Statistical Quality Control, Table 9.3: h = 4, shift 0, ARL "
        "168"
    ),
    "other.cusum_arl0_two_sided_h5": (
        "Montgomery, Introduction to Statistical Quality Control, Table 9.3: h = 5, shift 0, ARL "
        "465"
    ),
    "other.cusum_arl1_h4_shift1": (
        "Montgomery, Introduction to Statistical Quality Control, Table 9.3: h = 4, shift 1σ, ARL "
        "8.38"
    ),
}
for _key, _quote in QUOTES.items():
    PAPER[_key] = replace(PAPER[_key], quote=_quote)


def _missing(key: str) -> KeyError:
    import difflib

    near = difflib.get_close_matches(key, list(PAPER), n=3)
    return KeyError(f"no published number {key!r} in kinesthetic.ledger.paper; close: {near}")


def tolerance(key: str) -> Tolerance:
    """The tolerance decided for checks of ``key`` (KeyError naming the key when none is)."""
    if key not in PAPER:
        raise _missing(key)
    if key not in TOLERANCES:
        raise KeyError(
            f"kinesthetic.ledger.paper gives no tolerance for {key!r}: add one, with its "
            "justification, to the block of the notebook that checks it"
        )
    return TOLERANCES[key]


def value(key: str) -> Any:
    """The printed value for ``key`` (raises KeyError naming the key and listing close ones)."""
    try:
        return PAPER[key].value
    except KeyError:
        raise _missing(key) from None
