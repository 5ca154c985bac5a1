"""The hand-assigned fates of the census (:mod:`kinesthetic.ledger.census_fates`), one rule per kind of number.

A census number that no paper key stands for mechanically (its quote does not cover it, or the
key's value is printed in words) gets the fate of the first rule of :data:`RULES` that fits it:
chapter, section (prefix), value, unit and a pattern of its context. A rule names the paper keys
of a ``check`` or an ``input`` (the ledger says which kind of check they are), or the reason a
number is ``not checkable``. :data:`NOT_IN_CENSUS` explains the published numbers of
:mod:`kinesthetic.ledger.paper` that the census cannot list (printed in words, or derived).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass


@dataclass(frozen=True)
class Rule:
    """A fate for the census numbers it fits (every given field must fit)."""

    name: str
    fate: str
    reason: str = ""
    keys: tuple[str, ...] = ()
    chapter: int | None = None
    section: str = ""
    value: float | None = None
    unit: str | None = None
    context: str = ""
    #: only numbers printed in words ("two controllers")
    words: bool = False

    def fits(self, n) -> bool:
        """Whether census number ``n`` (a :class:`kinesthetic.ledger.census.Number`) fits."""
        return (
            (self.chapter is None or n.chapter == self.chapter)
            and (not self.words or n.number[:1].isalpha())
            and str(n.section).startswith(self.section)
            and (self.value is None or math.isclose(abs(n.value), self.value, rel_tol=1e-9))
            and (self.unit is None or n.unit == self.unit)
            and (not self.context or re.search(self.context, n.context) is not None)
        )


_NO_DATA_FORCE = (
    "the force sensor's characterization (§5.2.4): hardware only — the repository has no "
    "force-sensor data or model"
)
_PSI = "the same pressure in PSI, a unit conversion of the kPa value printed beside it"
_LOGIC = "a logic level of the switch or edge block (0 reset, 1 set): a convention, not a result"
_DEFINITION = "a definition in a formula or condition (p = 0 deflated, θ = 0 straight), not a value"
_DESIGN = "a design choice of the controller's structure (a double integrator), not a result"
_MASS = "a mass of the V-REP scene's object: no simulated quantity here depends on it"
_PRBS_P = (
    "the PRBS switching probability π = 0.5 of §3.3: the identification datasets' generator "
    "(ident.sysid.prbs, p_flip) uses it; no paper key"
)

RULES: list[Rule] = [
    # --- Chapter 3: the method, restated per chapter ------------------------------------------
    Rule(
        "the damping criterion, restated per chapter",
        "check",
        keys=("ch6.zeta", "ch7.zeta"),
        chapter=3,
        value=0.707,
    ),
    Rule("PRBS switching probability", "input", _PRBS_P, context=r"probability"),
    Rule(
        "Ch. 3's order from the tap test is Ch. 7's",
        "check",
        keys=("ch7.arx_order",),
        chapter=3,
        value=2,
        context=r"oscillator|n = 2",
    ),
    # --- logic levels, definitions, structures (every chapter) --------------------------------
    Rule("switch logic level", "not checkable", _LOGIC, context=r"(?:reset|set) to [01]\b"),
    Rule("a definition", "not checkable", _DEFINITION, value=0, context=r"p = 0|\\theta_i|input p"),
    Rule(
        "the multi-link finger's links and joints",
        "input",
        "four rigid links joined by three compliant joints (§6.2): the simulated finger "
        "(sim.plants.mujoco_finger) has them, hard-coded; no paper key",
        chapter=6,
        context=r"rigid body links|elastic joints",
        words=True,
    ),
    Rule(
        "a definition",
        "not checkable",
        "the geometry of a link of the multi-link finger (2l, Eq. 6.1): a symbol, not a value",
        chapter=6,
        section="6.2",
    ),
    Rule(
        "controller order",
        "not checkable",
        _DESIGN,
        value=2,
        unit="order",
        context=r"order (?:linear )?controllers?|order discrete|continuous-time second",
    ),
    # --- Chapter 4 ---------------------------------------------------------------------------
    Rule(
        "deflated finger in a photograph",
        "not checkable",
        "the deflated finger of a photograph (Fig. 4.3a, c): hardware only, a condition, not a result",
        chapter=4,
        value=0,
        unit="kPa",
    ),
    Rule(
        "free contact-sensor change",
        "not checkable",
        "ΔR_tf ≈ 0 of the original data [118]: the published data are not reprinted and no ledger row "
        "uses the free contact sensor",
        chapter=4,
        value=0,
        context=r"R_\{tf\}",
    ),
    Rule(
        "the slope bounds restated",
        "check",
        keys=("ch4.curv_free_dmin",),
        chapter=4,
        section="4.4",
        value=0.93,
    ),
    Rule(
        "the slope bounds restated",
        "check",
        keys=("ch4.curv_free_dmax",),
        chapter=4,
        section="4.4",
        value=3.042,
    ),
    # --- Chapter 5 ---------------------------------------------------------------------------
    Rule("PSI conversion", "not checkable", _PSI, unit="PSI"),
    Rule(
        "characterization starts deflated",
        "input",
        "the characterization's first pressure (0 kPa, the deflated finger), where the simulated "
        "characterization (ch5_fingers) starts its steps too: a test condition, no paper key",
        chapter=5,
        value=0,
        unit="kPa",
    ),
    Rule(
        "characterization hold time",
        "not checkable",
        "each pressure held 15 s on the hardware regulator (§5.2.3): the simulated characterization "
        "(ch5_fingers) records one settled value per step, so no number here depends on the hold",
        chapter=5,
        section="5.2.3",
        value=15,
        unit="s",
    ),
    Rule(
        "4th-order static fits",
        "check",
        keys=("ch5.static_models_fit",),
        chapter=5,
        value=4,
        unit="order",
    ),
    Rule(
        "pressure limit, force test",
        "input",
        keys=("ch5.p_max_kpa",),
        chapter=5,
        section="5.2.4",
        value=50,
        unit="kPa",
    ),
    Rule("force sensor", "not checkable", _NO_DATA_FORCE, chapter=5, section="5.2.4"),
    Rule(
        "Ch. 5 design criterion",
        "not checkable",
        "Ch. 5 prints no dynamic model of its finger (a static map only): the damping of its design "
        "cannot be recomputed; notebook 03 uses Kc and zc as printed",
        chapter=5,
        value=0.707,
    ),
    Rule(
        "Ch. 5 triangle period",
        "input",
        "the triangle reference's period (≈ 5 s, Fig. 5.6): the simulated closed loop "
        "(ch5_closed_loop, TRACK_PERIOD_S) uses it, hard-coded; no paper key",
        chapter=5,
        value=5,
        unit="s",
    ),
    Rule(
        "firm touch settles (caption)",
        "check",
        keys=("ch5.firm_settle_s",),
        chapter=5,
        value=4.23,
        unit="s",
    ),
    # --- Chapter 6 ---------------------------------------------------------------------------
    Rule(
        "Ch. 6 PRBS levels",
        "input",
        keys=("ch6.prbs_amplitude",),
        chapter=6,
        section="6.3",
        value=1,
        context=r"\\\{-1, 1\\\}",
    ),
    Rule(
        "SSE stop rule",
        "input",
        "the order sweep's stop rule (< 1 % SSE improvement, ident.sysid): an input of the "
        "computation that checks ch6.arx_order; no paper key",
        chapter=6,
        value=1,
        unit="%",
    ),
    Rule(
        "six poles of (6.12)",
        "check",
        keys=("ch6.arx_order",),
        chapter=6,
        value=6,
        context=r"six poles",
    ),
    Rule(
        "one removal loses the phase",
        "check",
        keys=("ch6.one_removal_loses_phase",),
        chapter=6,
        value=1,
        context=r"one case",
    ),
    Rule(
        "firm-touch period",
        "input",
        keys=("ch6.firm_period_s",),
        chapter=6,
        section="6.4.3",
        value=2,
        unit="s",
        context=r"period of two seconds",
    ),
    Rule(
        "tap periods",
        "input",
        keys=("ch6.tap_periods_s[0]",),
        chapter=6,
        section="6.5",
        value=2,
        unit="s",
    ),
    Rule(
        "tap periods",
        "input",
        keys=("ch6.tap_periods_s[1]",),
        chapter=6,
        section="6.5",
        value=4,
        unit="s",
    ),
    Rule(
        "parts of the 20 free runs",
        "input",
        "a part of the 20 free runs (ch6.free_motion_runs, an input of ch6_multilink): 6 with the "
        "constant reference, 12 with triangles, each group counted in words",
        chapter=6,
        context=r"[Ss]ix experiments|twelve total",
    ),
    Rule(
        "the drag scene's boxes",
        "check",
        keys=("ch6.drag_boxes_found",),
        chapter=6,
        value=3,
        context=r"three boxes",
    ),
    Rule(
        "Ch. 6 ARX order, restated",
        "check",
        keys=("ch6.arx_order",),
        chapter=6,
        value=6,
        unit="order",
    ),
    Rule(
        "the pair near 1",
        "not checkable",
        "a rough location ('in the proximity of 1 + j0'); the pair itself is checked as "
        "ch6.pole_near_one and ch6.reduced_zero",
        chapter=6,
        value=1,
        context=r"j0",
    ),
    Rule(
        "Bode band",
        "not checkable",
        "not checked: the band of the Bode comparison (Fig. 6.5); notebook 04 judges the phase "
        "below a fifth of the Nyquist frequency instead",
        chapter=6,
        unit="rad/sec",
    ),
    Rule(
        "order of the reduction",
        "not checkable",
        "the order of the reduced model, a choice read off Fig. 6.5; the reduction itself is "
        "checked through (6.13)'s coefficients (ch6.reduced_gain, ch6.reduced_den)",
        chapter=6,
        value=2,
        context=r"n = 2|2(?:nd|\^\{nd\}) order|second order linear model",
    ),
    Rule(
        "zeros of (6.11)",
        "not checkable",
        "five zeros follow from the form of (6.11) (six coefficients of B from z⁻¹): a count, "
        "not a result; no ledger row",
        chapter=6,
        value=5,
        context=r"zeros",
    ),
    Rule(
        "wrist-roll range",
        "input",
        "the wrist roll 0° → 360° and back of two free runs: ch6_multilink simulates it (a roll "
        "path to 2π), hard-coded; no paper key",
        chapter=6,
        unit="°",
        context=r"wrist",
    ),
    Rule(
        "settled after 1 s",
        "not checkable",
        "a time read off Fig. 6.9a (the constant reference settles by about 1 s; the distribution "
        "is of t > 1 s): no paper key; notebook 06 watches the simulated errors after its own "
        "settled_after_s",
        chapter=6,
        value=1,
        unit="s",
    ),
    Rule(
        "free-run periods",
        "input",
        "the periods (4 s, 2 s) of the free runs' triangles (§6.4.2, Fig. 6.9–6.10): ch6_multilink "
        "and ch6_free_errors simulate them, hard-coded; no paper key",
        chapter=6,
        section="6.4",
        context=r"-second|4- and|4-and|seconds",
    ),
    Rule(
        "firm-touch threshold (caption)",
        "check",
        keys=("ch6.threshold_ramp",),
        chapter=6,
        section="6.4.3",
        value=3,
        unit="mm",
    ),
    Rule("scene mass", "not checkable", _MASS, chapter=6, unit="kg"),
    # --- Chapter 7 ---------------------------------------------------------------------------
    Rule(
        "Ch. 7 ARX order",
        "check",
        keys=("ch7.arx_order",),
        chapter=7,
        value=2,
        context=r"second order|2(?:nd|\^\{nd\}) order",
    ),
    Rule(
        "Ch. 7 PRBS levels",
        "input",
        keys=("ch7.prbs_bias_kpa", "ch7.prbs_amplitude_kpa"),
        chapter=7,
        section="7.4",
        context=r"8\.5, 46\.5",
    ),
    Rule(
        "Eq. (7.14)'s coefficient",
        "check",
        keys=("ch7.eq714_is_eq713",),
        chapter=7,
        value=2,
        context=r"2p\(k-1\)",
    ),
    Rule(
        "the Ch. 7 free runs",
        "input",
        keys=("ch7.free_motion_runs",),
        chapter=7,
        value=6,
        context=r"six experiments",
    ),
    Rule(
        "mount angle",
        "input",
        "the mount angles the finger 30° below horizontal (Fig. 7.7a): the simulated soft finger "
        "(sim.plants.soft_finger, mount_pitch_deg) uses it, hard-coded; no paper key",
        chapter=7,
        value=30,
        unit="°",
    ),
    Rule(
        "six-second period",
        "input",
        keys=("ch7.reference_period_s",),
        chapter=7,
        value=6,
        unit="s",
    ),
    Rule(
        "touch threshold",
        "input",
        keys=("ch7.threshold_periodic_kohm",),
        chapter=7,
        section="7.5.3",
        value=22,
        unit="kΩ",
    ),
    Rule(
        "Ch. 7 touch scene (Ch. 5's box)",
        "input",
        keys=("ch5.base_height_m",),
        chapter=7,
        value=0.057,
        unit="m",
    ),
    Rule(
        "Ch. 7 touch scene (Ch. 5's box)",
        "input",
        keys=("ch5.box_side_m",),
        chapter=7,
        section="7.5.3",
        value=0.03,
        unit="m",
    ),
    Rule(
        "touch detected, rounded",
        "check",
        keys=("ch7.touch_detected_s",),
        chapter=7,
        value=4.6,
        unit="s",
    ),
    Rule(
        "sweep speed",
        "input",
        keys=("ch7.arm_speed_mps",),
        chapter=7,
        section="7.6",
        value=0.01,
        unit="m/s",
    ),
    Rule(
        "edge threshold",
        "input",
        keys=("ch7.edge_threshold_kohm",),
        chapter=7,
        section="7.6",
        value=4,
        unit="kΩ",
    ),
    Rule(
        "half the finger's width",
        "not checkable",
        "a ratio in words ('half the width of the finger'): the finger's width is not printed; the "
        "step it describes is (ch6.raster_step_m, ch7.map_step_m)",
        value=0.5,
        context=r"half the width",
    ),
    Rule(
        "a literature value",
        "not checkable",
        "a literature value: the gripper of three soft fingers of [62, 82]",
        context=r"three soft fingers",
    ),
    Rule(
        "hardware layers",
        "not checkable",
        "the fabricated finger's five layers (Fig. 7.2B): hardware only",
        context=r"five layers",
    ),
    Rule(
        "a count of the text's own structure",
        "not checkable",
        "a count in words of the text's own structure (two controllers, two types of reference, "
        "three experiments, one period …): it names parts of the method, it measures nothing",
        words=True,
    ),
]

#: published numbers (key, or key with item) the census does not list, with the reason
NOT_IN_CENSUS: dict[str, str] = {
    "ch7.map_boxes_found": "not printed in §7.6: the map's three boxes are those of §7.5.4 "
    "('three rectangular boxes', in the census as ch7.edge_boxes_found)",
    "ch7.map_panels": "a count of figure panels ('Figures 7.9G-H'), which the census skips as a "
    "figure reference",
    "ch5.zero_z": "derived: the zero −zc of the printed (z + zc), Eq. (5.7); zc = 0.955 is in the census",
    "ch5.detection_delay_s": "derived: 1.72 s − 1.54 s (Fig. 5.7D/F), both in the census",
    "ch7.box_gaps_mm[0]": "the first scene's boxes are 'not separated' (Fig. 7.9A): a gap of 0 "
    "printed in words",
    "ch6.reduced_den[0]": "the leading 1 of z² − 1.263z + 0.2632 is not printed",
}


def rule_for(n, keys: list[str]) -> Rule | None:
    """The first rule of :data:`RULES` that fits census number ``n``; None when none does.

    ``keys``: the paper keys matched mechanically (neither checked nor an input of the ledger); a
    rule that names none keeps them."""
    return next((r for r in RULES if r.fits(n)), None)
