"""Ch. 5 as printed against notebook 03's computations: the stability of the printed
controller Eq. (5.7) over the slope range (5.3) for both signs of its zero and both readings
of the unit of Kc, and the closing-table rows of §5.3.

Dissertation: §5.2.5 Eq. (5.6)–(5.8), §5.3 (Fig. 5.6, 5.7, Eq. 5.9–5.11).
"""

from __future__ import annotations

from collections.abc import Mapping

import control as ct
import numpy as np
import pandas as pd

from kinesthetic.ledger import paper, report

__all__ = ["PRINTED", "INPUTS", "DIFFERS_EXPECTED", "printed", "stability_table", "closing"]

#: the printed Ch. 5 values notebook 03 reads (``ch5.<name>``)
PRINTED = (
    "h_s",
    "Kc",
    "zc",
    "threshold_kohm",
    "p_max_kpa",
    "sine_period_s",
    "impeded_s",
    "detected_s",
    "light_settle_s",
    "firm_settle_s",
)
#: the printed values the simulated data were built from (inputs, not checks)
INPUTS = (
    "ch5.h_s",
    "ch5.curv_free",
    "ch5.curv_blocked_tube",
    "ch5.p_max_kpa",
    "ch5.sine_period_s",
    "ch5.threshold_kohm",
    "ch5.box_side_m",
    "ch5.base_height_m",
    "ch5.tip_height_m",
    "ch5.tip_to_edge_m",
)
#: the claims of §5.3 the simulated finger does not reproduce (each with its reason)
DIFFERS_EXPECTED = {
    "ch5.error_settles_between_corners",
    "ch5.sinusoid_error_evenly_spread",
    "ch5.detection_delay_s",
    "ch5.light_settle_s",
    "ch5.firm_settle_s",
}


def printed() -> dict:
    """name → the printed Ch. 5 value, for :data:`PRINTED`."""
    return {k: paper.value(f"ch5.{k}") for k in PRINTED}


def _max_pole(loop) -> float:
    return float(np.abs(ct.poles(ct.feedback(loop, 1))).max())


def stability_table(P: Mapping, g_grid: np.ndarray, a_lag: float, psi_kpa: float) -> pd.DataFrame:
    """The largest closed-loop pole modulus over the slopes ``g_grid`` for both signs of the
    zero of Eq. (5.7) and both readings of the unit of Kc (kPa/kΩ, PSI/kΩ = ``psi_kpa``):
    with a static plant g (Eq. 5.8), and with the bending lag g(1 − a)/(z − a) behind the
    controller in its z⁻¹ form zDc(z); and the first slope at which the static loop is unstable.
    """
    rows = []
    for unit, scale in (("kPa/kΩ", 1.0), ("PSI/kΩ", psi_kpa)):
        for sign in (+1, -1):
            K = P["Kc"] * scale
            D = ct.tf([K, sign * K * P["zc"]], [1, -2, 1], P["h_s"])
            zD = ct.tf([K, sign * K * P["zc"], 0], [1, -2, 1], P["h_s"])
            lag = [ct.tf([g * (1 - a_lag)], [1, -a_lag], P["h_s"]) for g in g_grid]
            static = max(_max_pole(D * g) for g in g_grid)
            unstable = next((g for g in g_grid if _max_pole(D * g) >= 1), np.nan)
            rows.append(
                {
                    "Kc unit": unit,
                    "zero": "(z + zc)" if sign > 0 else "(z − zc)",
                    "zero at z": -sign * P["zc"],
                    "max|pole| static": static,
                    "first unstable g (static)": unstable,
                    "max|pole| with bending lag": max(_max_pole(zD * G) for G in lag),
                }
            )
    return pd.DataFrame(rows)


def closing(
    *,
    P: Mapping,
    stab: pd.DataFrame,
    units_free: Mapping,
    Kc_log: float,
    zc_log: float,
    T_sel: Mapping,
    max_free: Mapping,
    dist: pd.DataFrame,
    ramps: pd.DataFrame,
    settled: pd.Series,
    touch: Mapping,
    e_imp: pd.Series,
    detection_delay_s: float,
    threshold_margin: float,
    settle_band: float,
    false_detections_free: int,
    reach: pd.DataFrame,
    sat_stats: Mapping,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 03's closing table (Ch. 5) and its inputs.

    The predictions of the simulated finger are rows (a perturbed finger changes their status,
    never stops the notebook): the free errors below T, the reach curling up and down, the
    anti-windup, the contact kept after the switch, the firm hold above the light one and settling
    first, the touch times.

    Args:
        P: :func:`printed`; stab: :func:`stability_table`; units_free: the largest free error
        re-simulated under each reading of Kc; Kc_log, zc_log: from the logs; T_sel, max_free:
        the threshold rule per reference kind; dist: the free-error distribution measures;
        ramps, settled: the ramp medians and which settled; touch: the light and firm rows;
        e_imp: the firm run's error from the impedance sample to the detection;
        false_detections_free: on-board touch flags in the free runs; reach: per orientation the
        largest y and the reference top (``detection_workflow.reach_table``); sat_stats: the
        largest |e| back in range with and without anti-windup (``saturation_stats``).
    """
    stable = stab.loc[stab["max|pole| with bending lag"] < 1, "zero at z"].unique()
    if len(stable) != 1:  # one sign of the zero is stable with the bending lag in both readings
        raise ValueError(f"stability table: expected one stable sign of the zero, got {stable}")
    cols = ["max|pole| static", "max|pole| with bending lag"]
    plus = stab.loc[stab.zero == "(z + zc)", cols].min().min()
    spread, crest = dist["time with |e| > max/2 (%)"], dist["crest factor max/rms"]
    light, firm = touch["light"], touch["firm"]
    rows = [
        report.check(
            "Kc (PSI/kΩ), recovered from the logged commands",
            "ch5.Kc",
            Kc_log,
            evidence="recovered",
            note="least squares of p(k) − 2p(k−1) + p(k−2) on e(k), e(k−1), unclamped samples",
        ),
        report.check(
            "zc, recovered from the logged commands",
            "ch5.zc",
            zc_log,
            evidence="recovered",
            note="the same least squares: zc = −b1/b0",
        ),
        report.check(
            "zero of Dc(z) (printed z + zc)",
            "ch5.zero_z",
            float(stable[0]),
            evidence="computed",
            printing_error=True,
            note=f"(z + zc) is unstable for every slope and unit (max|pole| ≥ {plus:.2f}); "
            "only (z − zc), which the forward approximation gives, is stable",
        ),
        report.claim(
            "Kc unit: T slightly above the largest free error, Kc read in PSI/kΩ",
            "ch5.threshold_slightly_above_free",
            units_free["psi"]
            < P["threshold_kohm"]
            <= (1 + 2 * threshold_margin) * units_free["psi"]
            and units_free["kpa"] > P["threshold_kohm"]
            and max_free["sinusoid"] < P["threshold_kohm"]
            and false_detections_free == 0,
            evidence="physics",
            note=f"4 s sinusoid re-simulated with the published controller: largest free error "
            f"{units_free['psi']:.1f} kΩ read in PSI/kΩ "
            f"(T at most {200 * threshold_margin:.0f} % above it); "
            f"read in kPa/kΩ {units_free['kpa']:.1f} kΩ > T, so the unit is PSI/kΩ; in the logged "
            f"free runs the largest error {max_free['sinusoid']:.1f} kΩ and "
            f"{false_detections_free} touch flags (both required: below T, none)",
        ),
        report.check(
            "threshold T (kΩ)",
            "ch5.threshold_kohm",
            T_sel["sinusoid"],
            evidence="physics",
            note=f"(1 + {threshold_margin:g}) × largest free error {max_free['sinusoid']:.1f} kΩ; "
            "depends on the assumed reference span and the Fig. S1–S2 lags",
            not_read_back="the simulation uses T = 33 kΩ only for its on-board detection flag; "
            "the free runs' errors the rule reads do not depend on it (no contact, no switch in "
            "free motion)",
        ),
        report.claim(
            "sinusoid's free error more evenly spread in time than the triangle's",
            "ch5.sinusoid_error_evenly_spread",
            spread["sinusoid"] > spread["triangle"] and crest["sinusoid"] < crest["triangle"],
            evidence="physics",
            note=f"free runs pooled: time with |e| above half its max "
            f"{spread['sinusoid']:.0f} % (sinusoid) vs {spread['triangle']:.0f} % (triangle), "
            f"crest factor max/rms {crest['sinusoid']:.2f} vs "
            f"{crest['triangle']:.2f}; both must favour the sinusoid",
        ),
        report.claim(
            "tracking error settles around zero between corners",
            "ch5.error_settles_between_corners",
            len(ramps) > 0 and bool(settled.all()),
            evidence="physics",
            note=f"median |e| over the last third of each ramp, {len(ramps)} ramps of the three "
            f"orientations: {int(settled.sum())} within ±{settle_band:g} kΩ, medians "
            f"{ramps['median |e|'].min():.1f}–{ramps['median |e|'].max():.1f} kΩ",
        ),
        report.check(
            "motion impeded (s)",
            "ch5.impeded_s",
            firm["impeded_s"],
            evidence="physics",
            note="first impeded sample; depends on the assumed finger length 0.08 m "
            "and 135° bending",
        ),
        report.check(
            "touch detected (s)",
            "ch5.detected_s",
            firm["detected_s"],
            evidence="physics",
            note="first sample with |e| > T",
        ),
        report.check(
            "detection delay (s)",
            "ch5.detection_delay_s",
            detection_delay_s,
            evidence="physics",
            note=f"{firm['delay_samples']} samples here: |e| from the impedance sample on "
            f"{', '.join(f'{v:.1f}' for v in e_imp)} kΩ, T = {P['threshold_kohm']:g} kΩ crossed "
            f"on sample {firm['delay_samples']}; the printed ≈ 1.54 s is read off a plot",
        ),
        report.check(
            "light touch settled (s)",
            "ch5.light_settle_s",
            light["settle_s"],
            evidence="physics",
            note=f"y within ±{settle_band:g} kΩ of its final value; the simulated finger "
            "(one first-order bending lag, no creep) settles sooner",
        ),
        report.check(
            "firm touch settled (s)",
            "ch5.firm_settle_s",
            firm["settle_s"],
            evidence="physics",
            note=f"y within ±{settle_band:g} kΩ of its final value; sooner here too (no creep), "
            "but firm before light as printed",
        ),
        *_predictions(P, touch, reach, sat_stats),
    ]
    return report.closing_table(rows), report.inputs_table(list(INPUTS))


def _predictions(P: Mapping, touch: Mapping, reach: pd.DataFrame, sat_stats: Mapping) -> list:
    """The §5.3 statements on the reach, the anti-windup and the two holds, as the finger gives them."""
    light, firm = touch["light"], touch["firm"]
    up, down = reach.loc["up"], reach.loc["down"]
    aw, no_aw = (sat_stats.get(f"max |e| falling, {v}") for v in ("anti-windup", "no anti-windup"))
    return [
        report.claim(
            "curling up the finger falls short of the reference top, curling down it reaches it",
            "ch5.curling_up_falls_short",
            up["max y"] < up["reference top"] and down["max y"] >= down["reference top"],
            evidence="physics",
            note=f"largest y curling up {up['max y']:.1f} kΩ, down {down['max y']:.1f} kΩ, "
            f"reference top {up['reference top']:.1f} kΩ (gravity against, with the curl)",
        ),
        report.claim(
            "anti-windup at the pressure limit: smaller error once the reference is back in range",
            "ch5.antiwindup_keeps_stable",
            aw is not None and no_aw is not None and aw < no_aw,
            evidence="physics",
            note="saturation runs, falling part of the triangle: largest |e| "
            + (
                f"{aw:.1f} kΩ with anti-windup, {no_aw:.1f} kΩ without"
                if aw is not None and no_aw is not None
                else "not measured (the runs of one variant are missing)"
            ),
        ),
        report.claim(
            "contact kept after the switch, light and firm",
            "ch5.touch_maintains_contact",
            bool(light["keeps_contact"] and firm["keeps_contact"]),
            evidence="physics",
            note="contact truth at every sample from the detection on: "
            f"light {light['keeps_contact']}, firm {firm['keeps_contact']}",
        ),
        report.claim(
            "firm touch: a higher held reference and pressure than the light one",
            "ch5.firm_touch_firmer",
            firm["held_ref"] > light["held_ref"] and firm["held_p"] > light["held_p"],
            evidence="physics",
            note=f"over the last 2 s: reference {firm['held_ref']:.1f} vs {light['held_ref']:.1f} "
            f"kΩ (the firm rule holds the reference, the light one the reading that trails it by "
            f"more than T = {P['threshold_kohm']:g} kΩ), pressure {firm['held_p']:.1f} vs "
            f"{light['held_p']:.1f} kPa",
        ),
        report.claim(
            "the firm touch settles before the light one",
            "ch5.firm_settles_before_light",
            firm["settle_s"] < light["settle_s"],
            evidence="physics",
            note=f"settled at {firm['settle_s']:.2f} s (firm) and {light['settle_s']:.2f} s "
            "(light); both sooner than printed (rows above), the order as printed",
        ),
    ]
