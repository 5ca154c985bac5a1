"""The dissertation's printed controller designs against notebook 05's recomputations: the
closing-table rows of §6.4.1 (Kc = 3.8, zc = 0.7 on G'(z) of Eq. 6.13 and on the full G of
Eq. 6.11) and of §7.5.1 (Kc = 0.25, zc = 0.35, 0.85 on Eq. 7.10–7.11, and Eq. 7.14 against 7.13),
with the tuned designs as *calibrated* rows.

Dissertation: §6.4.1 Eq. (6.13)–(6.15), §7.5.1 Eq. (7.10)–(7.14).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from kinesthetic.ledger import report

__all__ = ["CH6_INPUTS", "CH7_INPUTS", "ch6_rows", "ch7_rows", "ledger_entry"]

CH6_INPUTS = (
    "ch6.Kc",
    "ch6.zc",
    "ch6.h_s",
    "ch6.reduced_gain",
    "ch6.reduced_zero",
    "ch6.reduced_den",
    "ch6.A",
    "ch6.B",
    "ch6.settling_s",
)
CH7_INPUTS = ("ch7.Kc", "ch7.zc1", "ch7.zc2", "ch7.h_s", "ch7.A", "ch7.B")


def _tuned_note(d, r) -> str:
    return (
        f"the tuner chose Kc = {d.gain:.4g}, zeros {np.round(d.zeros, 4).tolist()} for it: worst ζ "
        f"{r['zeta']:.4f}, ts {r['ts']:.3g} s, overshoot {r['overshoot']:.3g} % (recomputed)"
    )


def ch6_rows(
    *,
    pub6: Mapping,
    pub6_full: Mapping,
    poles6: np.ndarray,
    zc07: Mapping,
    tuned: Mapping,
    recomputed: Mapping,
) -> list[dict]:
    """The §6.4.1 rows: the printed design's ζ (as printed, with Kc·h, the best over every
    stable gain), its stability on G' and on the full G, and the tuned designs (calibrated)."""
    g6h = pub6["gain_times_h"]
    poles6_txt = ", ".join(f"{p:.3f}" for p in np.round(poles6[np.abs(poles6) > 1], 3))
    lo6, hi6 = zc07["stable_gain_range"]
    rows = [
        report.check(
            "Ch. 6 worst closed-loop ζ, Kc = 3.8, zc = 0.7 on G′ (6.13)",
            "ch6.zeta",
            pub6["zeta_min"],
            evidence="computed",
            note=f"unstable, poles {poles6_txt} (max |pole| {pub6['max_abs_pole']:.3f}): "
            "no settling time; no typo or rounding of Kc, zc found that explains it",
        ),
        report.check(
            "Ch. 6 worst ζ with Kc·h = 0.19 (the factor h of Eq. 7.14) on G′",
            "ch6.zeta",
            g6h["zeta_min"],
            evidence="computed",
            note=f"stable (max |pole| {g6h['max_abs_pole']:.4f}) but ts {g6h['settling_s']:.3g} s, "
            f"overshoot {g6h['overshoot_pct']:.0f} %: the h reading does not reconcile Ch. 6",
        ),
        report.check(
            "Ch. 6 best worst-pole ζ over every stable Kc, zc = 0.7, on G′",
            "ch6.zeta",
            zc07["best_zeta"],
            evidence="computed",
            note=f"stable only for {lo6:.4f} < Kc < {hi6:.4f}, best at Kc = {zc07['best_zeta_gain']:.4f}: "
            "no gain with zc = 0.7 reaches ζ = 0.707, so no misprint of Kc alone explains it",
        ),
        report.claim(
            "Ch. 6 Kc = 3.8, zc = 0.7: closed loop stable on G′ (6.13)",
            "ch6.design_stable",
            pub6["stable"],
            evidence="computed",
            note=f"max |pole| {pub6['max_abs_pole']:.3f} (roots of (z − 1)²·den + Kc (z − zc)·num); "
            f"with Kc·h: {g6h['max_abs_pole']:.4f}, stable",
        ),
    ]
    ours_on_full = "; ".join(  # this repository's designs, tuned on G′, on the full G (the note)
        f"ours ({name}, Kc = {tuned[name].best.gain:.4g}): max |pole| on G "
        f"{recomputed[name]['max_pole_full']:.4f}, "
        f"{'stable' if recomputed[name]['stable_full'] else 'unstable'}"
        for name in ("ch6", "ch6_reduction_04")
        if "stable_full" in recomputed.get(name, {})
    )
    rows.append(
        report.claim(
            "Ch. 6 the printed design Kc = 3.8, zc = 0.7 (tuned on G′) is stable on the full G (6.11)",
            "ch6.design_on_reduced_serves_full",
            pub6_full["stable"],
            evidence="computed",
            note=f"printed design: max |pole| on G {pub6_full['max_abs_pole']:.3f}; with Kc·h: "
            f"{pub6_full['gain_times_h']['max_abs_pole']:.3f}, unstable too — Kc·h is stable only on "
            f"the reduced G′. {ours_on_full or 'no design of ours tuned on G′ in this run'}",
        )
    )
    for name in [n for n in ("ch6", "ch6_reduction_04") if n in recomputed]:
        rows.append(
            report.claim(
                f"{name}: tuned Dc of form (6.15) meets ζ ≥ 0.707 and ts < 1.5 s on G′",
                "ch6.spec_met_by_form",
                recomputed[name]["meets_on_model"],
                evidence="calibrated",
                note=_tuned_note(tuned[name].best, recomputed[name]),
            )
        )
    return rows


def ch7_rows(
    *,
    pub7: Mapping,
    k_zeta7,
    h7: float,
    eq714: Mapping,
    tuned: Mapping,
    recomputed: Mapping,
) -> list[dict]:
    """The §7.5.1 rows: the printed design's ζ (as printed, with Kc·h), the gain where ζ
    crosses 0.707 on the printed zeros, Eq. (7.14) against (7.13), and the tuned design."""
    g7h = pub7["gain_times_h"]
    pole7 = min(p[0] for p in pub7["poles"])
    rows = [
        report.check(
            "Ch. 7 worst closed-loop ζ, Kc = 0.25, zc = 0.35, 0.85 on G (7.10–7.11)",
            "ch7.zeta",
            pub7["zeta_min"],
            evidence="computed",
            note=f"unstable, real pole at {pole7:.2f}: no settling time",
        ),
        report.check(
            "Ch. 7 worst ζ with Kc·h = 0.0375 (the factor h of Eq. 7.14, N = 1)",
            "ch7.zeta",
            g7h["zeta_min"],
            evidence="computed",
            note=f"stable (max |pole| {g7h['max_abs_pole']:.3f}, ts {g7h['settling_s']:.3g} s, overshoot "
            f"{g7h['overshoot_pct']:.0f} %) but ζ misses 0.707: the h reading stabilises Ch. 7, not to its criterion",
        ),
        report.check(
            "Ch. 7 Kc where the worst ζ crosses 0.707 on the printed zeros, as Kc·h of Eq. (7.14)",
            "ch7.Kc",
            max(k_zeta7) / h7,
            evidence="computed",
            note=f"the locus crosses ζ = 0.707 at gains {np.round(k_zeta7, 4).tolist()}; the larger / h is "
            f"{max(k_zeta7) / h7:.3f}: why the printed gain misses it is not shown",
        ),
        report.claim(
            "Eq. (7.14) stepped literally (N = 1) gives the commands of Dc(z), Eq. (7.13)",
            "ch7.eq714_is_eq713",
            eq714["same"],
            evidence="computed",
            note=f"on the same {eq714['n']} errors (7.14) = {eq714['scale']:.4f} × (7.13) (residual "
            f"{eq714['residual']:.0e}): the factor h·N; N is not defined in the text, so which "
            "equation is misprinted is not shown",
        ),
    ]
    if "ch7" in recomputed:
        rows.append(
            report.claim(
                "ch7: tuned Dc of form (7.13) meets ζ ≥ 0.707 (and ts < 1.5 s) on G",
                "ch7.spec_met_by_form",
                recomputed["ch7"]["meets_on_model"],
                evidence="calibrated",
                note=_tuned_note(tuned["ch7"].best, recomputed["ch7"]),
            )
        )
    return rows


def ledger_entry(title: str, rows: list[dict], inputs: tuple, raw_dir: str, filed: bool):
    """Notebook 05's ledger entry ``title`` when the published plants were tuned (``filed``),
    else the plain closing table (your finger files no ledger rows)."""
    table = report.closing_table(rows)
    if not filed:
        return table
    return report.show_ledger(
        "05", title, table, report.inputs_table(list(inputs)), datasets=[raw_dir]
    )
