"""Notebook 05's workflow around the tuner: which published plants a run tunes, and its answers
for the run summary (as :mod:`kinesthetic.ident.arx_workflow` is notebook 04's).

Dissertation: §6.4.1, §7.5.1.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import control as ct
import numpy as np
import pandas as pd

PUBLISHED_PLANTS = ("ch6", "ch7")  #: the dissertation's plants notebook 05 can tune


def published_plants(requested: Sequence[str], reproduction: bool) -> list[str]:
    """The published plants to tune: ``["auto"]`` is both on a reproduction and none on your
    finger (your output folder holds your finger's controllers only); else ``requested``.

    Raises:
        ValueError: an unknown name, or "auto" mixed with names.
    Dissertation: §6.4.1, §7.5.1 (the published plants).
    """
    req = list(requested)
    if "auto" in req:
        if len(req) > 1:
            raise ValueError(f"parameter published={req!r}: 'auto' stands alone")
        return list(PUBLISHED_PLANTS) if reproduction else []
    unknown = sorted(set(req) - set(PUBLISHED_PLANTS))
    if unknown:
        raise ValueError(
            f"parameter published: unknown plant(s) {unknown}; expected a subset of "
            f"{list(PUBLISHED_PLANTS)} or ['auto']"
        )
    return req


def summary(tuned: Mapping[str, Mapping], figures: Mapping[str, str]) -> list[dict]:
    """The answers of notebook 05 for ``summary.md``: per tuned plant its controller (gain with
    its sign, zeros), whether it meets its specification, and the C file, each
    ``{"label", "value", "figure"}``.

    Args:
        tuned: plant → its entry of ``05_root_locus_tuning.json`` ``tuned``.
        figures: plant → the PNG of its tracking simulation (default: the root loci figure).
    """
    rows = []
    for name, t in tuned.items():
        zeros = ", ".join(f"{z:.4g}" for z in t["zeros"])
        fig = figures.get(name, figures.get("", ""))
        s = t["spec"]
        spec = f"ζ ≥ {s['zeta_min']:g}, ts < {s['settling_s']:g} s" + (
            f", overshoot ≤ {s['overshoot_pct']:g} %" if s.get("overshoot_pct") is not None else ""
        )
        met = (
            "met"
            if t["meets_spec"]
            else "not met: " + "; ".join(t.get("violations") or ["see the tuner's message"])
        )
        rows += [
            {
                "label": f"controller ({name})",
                "value": f"Dc(z) = Kc·∏(z − zc)/(z − 1)², Kc = {t['gain']:.5g}, zeros {zeros}",
                "figure": fig,
            },
            {"label": f"specification ({name})", "value": f"{spec}: {met}", "figure": fig},
            {
                "label": f"C controller ({name})",
                "value": t["c_source"] or "none exported (the loop is not stable)",
                "figure": fig,
            },
        ]
    return rows


def signal_units(name: str, published: Sequence[str], setup) -> tuple[str, str]:
    """(output unit, command unit) of a tuned plant's tracking figure: the Ch. 6 finger's mm
    and dimensionless command, the soft finger's kΩ and kPa, else setup.json's units."""
    if name.startswith("ch6"):
        return "mm", "dimensionless"
    if name in published or not setup.units:
        return "kΩ", "kPa"
    return setup.units.get("y", ""), setup.units.get("p", "kPa")


def tracking_title(name: str, published: Sequence[str], full_models: Mapping, best) -> str:
    """The title of a plant's tracking figure (the dissertation's figure for a published one)."""
    fig = "Fig. 6.7 / §7.5.1 — " if name in published else ""
    full = " (on the full model)" if name in full_models else ""
    return f"{fig}{name}{full}: tuned Kc = {best.gain:.4g}, zeros {np.round(best.zeros, 3)}"


def identified_table(
    tuned: Mapping[str, Mapping], plants: Mapping, processed_dir: str
) -> list[dict]:
    """One row per identified or further plant of ``05_root_locus_tuning.json`` ``tuned``: the
    model's verdict, the design, what it achieves, its robustness and margins, the limits and
    where they come from, the C file."""
    return [
        {
            "plant": n,
            "model verdict": t["model"]["verdict"] if t["model"] else None,
            "structure": t["structure"],
            "Kc": t["gain"],
            "zeros": np.round(t["zeros"], 4),
            "meets_spec": t["meets_spec"],
            "ζ": t["zeta_min"],
            "ts (s)": t["settling_s"],
            "overshoot (%)": t["overshoot_pct"],
            "meets spec on draws": t["robustness"]["fraction_meets_spec"]
            if t["robustness"]
            else None,
            "GM up": t["margins"]["gain_margin_up"],
            "PM (deg)": t["margins"]["phase_margin_deg"],
            "limits": t["pressure_limits"],
            "limits from": t["limits_source"],
            "C file": f"{processed_dir}/{t['c_source']}" if t["c_source"] else None,
        }
        for n, t in tuned.items()
        if n.startswith("id_") or n in plants
    ]


def mode_line(published: Sequence[str], reproduction: bool, sign) -> str:
    """Which published plants a run tunes, in which mode, and the contact sign."""
    mode = "reproduction" if reproduction else "your finger"
    return (
        f"published plants tuned: {list(published) or 'none'} ({mode}); contact sign "
        f"{sign.sign:+d} ({sign.word} sensor, from {sign.source}): a plant of negative gain is "
        "tuned on -G and its controller negated"
    )


def tuned_table(tuned: Mapping) -> pd.DataFrame:
    """One row per tuned plant: structure, gain, zeros, ζ, ts, overshoot, ramp error, largest
    pole, whether it meets its spec, and on which fraction of the draws it does."""
    rows = []
    for n, r in tuned.items():
        b = r.best
        rows.append(
            {
                "plant": n,
                "structure": b.structure,
                "Kc": b.gain,
                "zeros": np.round(b.zeros, 4),
                "worst ζ": b.zeta_min,
                "ts (s)": b.settling_s,
                "overshoot (%)": b.overshoot_pct,
                "ramp error": b.ramp_error,
                "max |pole|": b.max_abs_pole,
                "meets spec": b.meets_spec,
                "on draws meeting spec": r.robustness.fraction_meets_spec
                if r.robustness
                else np.nan,
            }
        )
    return pd.DataFrame(rows)


def full_model_table(checks: Mapping, tuned: Mapping, models: Mapping, full_models: Mapping):
    """Per plant tuned on a reduced G': the design on G' against the same design on the full G
    (:func:`kinesthetic.control.design_robustness.check_on_full_model`)."""
    rows = []
    for n, c in checks.items():
        rows.append(
            {
                "plant": n,
                "order G → G'": f"{len(ct.poles(full_models[n]))} → {len(ct.poles(models[n]))}",
                "ζ on G'": tuned[n].best.zeta_min,
                "ts on G' (s)": tuned[n].best.settling_s,
                "stable on G": c["stable"],
                "max |pole| on G": c["max_abs_pole"],
                "ζ dominant on G": c["zeta_dominant"],
                "ζ all poles on G": c["zeta_min_all"],
                "ts on G (s)": c["settling_s"],
                "overshoot on G (%)": c["overshoot_pct"],
                "max |Δ step|": c["step_max_difference"],
                "|G/G'| at ω_c": c["gain_ratio_at_crossover"],
                "spec met on G": c["meets_spec"],
            }
        )
    return pd.DataFrame(rows)


def full_model_verdict(c: Mapping) -> str:
    """What the full-model check says of a design tuned on G'."""
    if c["meets_spec"]:
        return "meets the spec on the full model too"
    if not c["stable"]:
        return "UNSTABLE on the full model"
    return "stable on the full model, but misses: " + "; ".join(c["violations"])


def margins_table(margins: Mapping, robust: Mapping) -> pd.DataFrame:
    """Per design: the fractions of the drawn plants on which it is stable and meets its spec,
    and its gain and phase margins on the full model."""
    rows = []
    for n, m in margins.items():
        r = robust.get(n)
        rows.append(
            {
                "plant": n,
                "stable on draws": r.fraction_stable if r else np.nan,
                "meets spec on draws": r.fraction_meets_spec if r else np.nan,
                "draws from": r.source if r else "",
                "GM up": m["gain_margin_up"],
                "GM down": m["gain_margin_down"],
                "PM (deg)": m["phase_margin_deg"],
            }
        )
    return pd.DataFrame(rows)
