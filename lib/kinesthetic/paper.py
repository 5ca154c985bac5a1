"""The dissertation's published numbers, each with the equation or figure it comes from.

Source: M. Boivin, "Study of Kinesthetic Feedback Control for Compliant Proprioceptive Touch
for Soft Robotic Finger-like Actuators", UC Santa Cruz, 2021. Values are as printed (printing
errors included — the notebooks show them); ``note`` says what is known to be wrong.
Polynomial coefficients are highest power first; pressures in kPa, resistances in kΩ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Published:
    """A number (or list of numbers, or a statement) as printed in the dissertation."""

    value: Any
    source: str
    note: str = ""


@dataclass(frozen=True)
class Tolerance:
    """How far a check may land from a printed value, and why — decided before comparing.

    ``why`` names the justification: the printed precision, a measurement resolution (one
    sample period), or a stated sampling effect. ``rel`` makes ``tol`` relative to |printed|.
    """

    tol: float
    why: str
    rel: bool = False


PAPER: dict[str, Published] = {
    # --- Ch. 4: Harvard SSA (p in kPa, ΔR in kΩ) -------------------------------------------
    "ch4.curv_free": Published([0.0064, 0.93, 1.1], "Eq. (4.1)", "ΔRcf(p), quadratic"),
    "ch4.force_blocked": Published([0.4619, 0.03763], "Eq. (4.2)", "ΔRto(p) = a·e^(b·p), [a, b]"),
    "ch4.curv_blocked": Published([0.0055, 0.019, 5.5], "Eq. (4.3)", "ΔRco(p), quadratic"),
    "ch4.p_max_kpa": Published(165.0, "Fig. 4.3", "largest characterization pressure"),
    "ch4.curv_free_dmin": Published(0.93, "Eq. (4.8)", "min dΔRcf/dp"),
    "ch4.curv_free_dmax": Published(3.042, "Eq. (4.8)",
                                    "stated 'for p ∈ [0,160]' but it is the value at p = 165 (2.978 at 160)"),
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
    "ch5.curv_blocked_tube": Published([2.27e-5, -0.001145, 0.02184, -0.4481, 0.2213], "Eq. (5.4)",
                                       "derivative negative at low p"),
    "ch5.curv_free_dmin": Published(0.1988, "Eq. (5.3)",
                                    "printing error: 0.1988 is the constant term; true min 0.7648 at p = 0"),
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
    "ch6.B": Published([1.419, 0.3242, -0.1622, -0.5952, -0.443, -0.5036], "Eq. (6.11)", "z⁻¹ … z⁻⁶"),
    "ch6.A": Published([1, -0.2956, -0.2534, -0.2808, -0.1212, -0.0847, 0.0371], "Eq. (6.11)"),
    "ch6.poles": Published([0.9994, 0.2634, complex(0.0229, 0.6056), complex(0.0229, -0.6056),
                            complex(-0.5065, 0.3567), complex(-0.5065, -0.3567)], "Fig. 6.4"),
    "ch6.zeros": Published([0.9937, complex(0.0378, 0.745), complex(0.0378, -0.745),
                            complex(-0.6489, 0.4698), complex(-0.6489, -0.4698)], "Fig. 6.4"),
    "ch6.dcgain": Published(28.0, "Fig. 6.5"),
    "ch6.reduced_gain": Published(1.9502, "Eq. (6.13)", "G'(z) = 1.9502 (z − 0.9937)/(z² − 1.263z + 0.2632)"),
    "ch6.reduced_zero": Published(0.9937, "Eq. (6.13)"),
    "ch6.reduced_den": Published([1, -1.263, 0.2632], "Eq. (6.13)",
                                 "rounded: 1 − 1.263 + 0.2632 = 0.0002, so its DC gain ≈ 61, not 28"),
    "ch6.Kc": Published(3.8, "§6.4.1", "Dc(z) = Kc (z − zc)/(z − 1)²"),
    "ch6.zc": Published(0.7, "§6.4.1"),
    "ch6.zeta": Published(0.707, "§6.4.1"),
    "ch6.settling_s": Published(1.5, "§6.4.1"),
    "ch6.free_motion_runs": Published(20, "§6.4.2", "6 constant + 12 triangle (arm up) + 2 wrist roll"),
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
    "ch6.tap_detection_ratio": Published(0.5, "§6.5", "the 4 s period has half the detections of the 2 s"),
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
    "ch7.free_motion_runs": Published(6, "§7.5.2", "constant and 6 s periodic × arm z, lift y, base x"),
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
    "ch7.touch_detected_firm_s": Published(4.66, "Fig. 7.8D", "the light touch: 4.65 s (Fig. 7.8C)"),
    "ch7.edge_pressure_kpa": Published(38.0, "§7.6", "constant curvature reference at roughly 38 kPa (5.5 PSI)"),
    "ch7.debounce_samples": Published(4, "§7.6"),
}


TOLERANCES: dict[str, Tolerance] = {}


def _add(published: dict[str, Published] | None = None,
         tolerances: dict[str, Tolerance] | None = None) -> None:
    """Register printed results and tolerances; a key given twice, or a tolerance for an
    unknown key, is an error (each notebook's checks own one block below)."""
    for key, entry in (published or {}).items():
        if key in PAPER:
            raise ValueError(f"kinesthetic.paper: {key!r} is published twice")
        PAPER[key] = entry
    for key, tol in (tolerances or {}).items():
        if key not in PAPER:
            raise ValueError(f"kinesthetic.paper: tolerance for unknown key {key!r}")
        if key in TOLERANCES:
            raise ValueError(f"kinesthetic.paper: tolerance for {key!r} is given twice")
        if not tol.tol >= 0 or not tol.why:
            raise ValueError(f"kinesthetic.paper: tolerance for {key!r} needs tol >= 0 and a why")
        TOLERANCES[key] = tol


# --- notebook 01: tolerances and further printed results it checks -------------------------
# A slope bound recomputed from printed coefficients may land within half a unit of its own last
# printed digit plus the rounding (half a unit of the last digit) of the coefficients it comes from.
# Notebook 02 checks the four Ch. 4 bounds too, with these tolerances.
_add(published={
    "ch4.static_models_fit": Published("ΔRcf and ΔRco quadratic in p (4.1), (4.3), ΔRto exponential (4.2): "
                                       "the relations describe the characterization", "Fig. 4.4–4.6"),
    "ch5.static_models_fit": Published("4th-order polynomials (5.2), (5.4) describe the characterization",
                                       "Fig. 5.4, Fig. S3"),
    "ch5.relations_positive_slope": Published("all of the relations were fitted with 4th order polynomials with "
                                              "a positive derivative of ΔR with respect to p", "§5.2.3"),
}, tolerances={
    "ch4.curv_free_dmin": Tolerance(0.005, "0.93 printed to 2 decimals; it is the printed coefficient itself"),
    "ch4.curv_free_dmax": Tolerance(0.017, "3.042 printed to 3 decimals (±0.0005) plus 0.0064 of (4.1) rounded "
                                           "to ±5e-5, times 2·165 kPa (±0.0165)"),
    "ch4.force_dmin": Tolerance(1e-5, "0.01738 printed to 5 decimals (±5e-6) plus a = 0.4619 and b = 0.03763 "
                                      "rounded to 1.1e-4 and 1.3e-4 relative (±4e-6)"),
    "ch4.force_dmax": Tolerance(0.0093, "8.6410 printed to 4 decimals (±5e-5) plus b = 0.03763 rounded to "
                                        "±5e-6, times a·e^(165b)(1 + 165b) (±0.0083), and a to ±5e-5 (±0.0009)"),
    "ch5.curv_free_dmin": Tolerance(1e-4, "printed to 4 decimals (±5e-5) plus the linear coefficient 0.7648 of "
                                          "(5.2), where the minimum lies, rounded to ±5e-5"),
    "ch5.curv_free_dmax": Tolerance(0.007, "10.7293 printed to 4 decimals (±5e-5) plus the coefficients of (5.2) "
                                           "rounded to half their last digit, propagated to p = 50 kPa (±0.0068)"),
})

# --- notebook 02 ------------------------------------------------------------------------------
# (the Ch. 4 slope bounds it checks have their tolerances in the notebook 01 block)
_add(published={
    "ch4.threshold_above_free_errors": Published("T = 5 kΩ is higher than any curvature tracking error of the "
                                                 "free SSA on the triangular reference", "§4.5, Fig. 4.8"),
}, tolerances={
    "ch4.switch_time_s": Tolerance(0.1, "calibrated on a 5 s grid of the blend time τ; one 5 s step of τ moves "
                                        "the switch by (t_sw − t_c)·5/τ ≈ 0.18 s, so the best grid value lands "
                                        "within ±0.09 s; 'around t = 3.95 seconds'"),
})

# --- notebook 03 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 04 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 05 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 06 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 07 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 08 ------------------------------------------------------------------------------
_add(tolerances={
})

# --- notebook 09 ------------------------------------------------------------------------------
# Textbook values its CUSUM is checked against, not the dissertation's (the prefix "other" files them
# under Other in the ledger).
_add(published={
    "other.cusum_arl0_two_sided_h4": Published(168.0, "Montgomery, Table 9.3 (Page 1954)",
                                         "two-sided tabular CUSUM, k = 0.5, h = 4, no shift"),
    "other.cusum_arl0_two_sided_h5": Published(465.0, "Montgomery, Table 9.3 (Page 1954)",
                                         "two-sided tabular CUSUM, k = 0.5, h = 5, no shift"),
    "other.cusum_arl1_h4_shift1": Published(8.38, "Montgomery, Table 9.3 (Page 1954)",
                                      "k = 0.5, h = 4, a 1σ shift"),
}, tolerances={
    "other.cusum_arl0_two_sided_h4": Tolerance(0.5, "printed to integers"),
    "other.cusum_arl0_two_sided_h5": Tolerance(0.5, "printed to integers"),
    "other.cusum_arl1_h4_shift1": Tolerance(0.005, "printed to 2 decimals"),
})


def _missing(key: str) -> KeyError:
    import difflib

    near = difflib.get_close_matches(key, list(PAPER), n=3)
    return KeyError(f"no published number {key!r} in kinesthetic.paper; close: {near}")


def tolerance(key: str) -> Tolerance:
    """The tolerance decided for checks of ``key`` (KeyError naming the key when none is)."""
    if key not in PAPER:
        raise _missing(key)
    if key not in TOLERANCES:
        raise KeyError(f"kinesthetic.paper gives no tolerance for {key!r}: add one, with its "
                       "justification, to the block of the notebook that checks it")
    return TOLERANCES[key]


def value(key: str) -> Any:
    """The printed value for ``key`` (raises KeyError naming the key and listing close ones)."""
    try:
        return PAPER[key].value
    except KeyError:
        raise _missing(key) from None
