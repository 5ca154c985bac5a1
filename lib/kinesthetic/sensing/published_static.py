"""The dissertation's printed static relations against the numbers derived from them and the
shipped data simulated from them: notebook 01's closing-table rows and recovery table.

Two kinds of evidence. *Computed*: the slope bounds (4.8), the bound after (4.15) and (5.3)
recomputed from the printed coefficients of (4.1), (4.2) and (5.2), and the claim of §5.2.3
that every relation has a positive slope, checked on the printed (5.4). *Recovered*: the shipped
Ch. 4 / Ch. 5 characterizations were simulated from the printed relations, so fitting them must
give those relations back — the dissertation's model is the one BIC chooses, every coefficient
within 4 s.e., the printed curve inside the 99.9 % Scheffé band — and the printed slope bounds
must lie within 3 s.e. of the fitted slope where they occur (outside for a printing error). The
recovery tolerances depend on the data, so the recovery table is not part of the ledger; its
two verdicts are (one ``recovered`` row per chapter).

Dissertation: §4.3 Eq. (4.1)–(4.3), (4.8), after (4.15); §5.2.3 Eq. (5.2)–(5.4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from kinesthetic import paths
from kinesthetic.io import load_characterization
from kinesthetic.io.characterization import relations
from kinesthetic.ledger import paper, report
from kinesthetic.sensing import static

__all__ = [
    "PRINTED_BOUNDS",
    "Recovery",
    "closing",
    "ledger_entry",
    "printed_relations",
    "recover_ch4",
    "recover_ch5",
]

#: the printed slope bounds: (4.8), after (4.15), (5.3)
PRINTED_BOUNDS = (
    "ch4.curv_free_dmin",
    "ch4.curv_free_dmax",
    "ch4.force_dmin",
    "ch4.force_dmax",
    "ch5.curv_free_dmin",
    "ch5.curv_free_dmax",
)
RECOVERY_COLUMNS = ["quantity", "printed", "from_data", "tol_3se", "expected", "inside"]


def printed_relations() -> dict[str, static.Fit]:
    """Eq. (4.1), (4.2), (4.3), (5.2), (5.4) as printed, as :class:`~kinesthetic.sensing.static.Fit`."""
    return {
        "4.1": static.Fit.poly(paper.value("ch4.curv_free")),
        "4.2": static.Fit.exp(*paper.value("ch4.force_blocked")),
        "4.3": static.Fit.poly(paper.value("ch4.curv_blocked")),
        "5.2": static.Fit.poly(paper.value("ch5.curv_free")),
        "5.4": static.Fit.poly(paper.value("ch5.curv_blocked_tube")),
    }


@dataclass
class Recovery:
    """What the fits of the shipped (simulated) data say about the printed relations.

    Attributes:
        models: per relation, the printed model, BIC's choice, the largest coefficient and
            curve deviations (in s.e.) and the 99.9 % Scheffé factor;
        slopes: rows of the recovery table (a printed slope against the fitted one, 3 s.e.);
        panels: (equation, (p, ΔR), fit) for the figure of the printed relations on the data.
    """

    models: list[dict] = field(default_factory=list)
    slopes: list[dict] = field(default_factory=list)
    panels: list[tuple] = field(default_factory=list)

    def model(self, eq, key, fitted, chosen, published) -> None:
        grid = np.linspace(*fitted.p_range, 300)
        z = np.abs(np.asarray(fitted.coefficients) - np.asarray(paper.value(key))) / fitted.stderr()
        self.models.append(
            {
                "relation": f"Eq. ({eq})",
                "printed_model": f"{fitted.model} {fitted.degree or ''}".strip(),
                "bic_choice": f"{chosen.model} {chosen.degree or ''}".strip(),
                "max_coef_dev_se": float(z.max()),
                "max_curve_dev_se": float(
                    (np.abs(fitted(grid) - published(grid)) / fitted.mean_stderr(grid)).max()
                ),
                "scheffe_999": fitted.scheffe_factor(0.999),
            }
        )

    def slope(self, quantity, printed_value, fitted, p, inside=True) -> None:
        g, se = float(fitted.derivative([p])[0]), float(fitted.derivative_stderr([p])[0])
        self.row(quantity, printed_value, g, 3 * se, inside)

    def row(self, quantity, printed_value, from_data, tol, inside=True) -> None:
        self.slopes.append(
            {
                "quantity": quantity,
                "printed": printed_value,
                "from_data": from_data,
                "tol_3se": tol,
                "expected": "inside" if inside else "outside",
                "inside": bool(abs(from_data - printed_value) <= tol),
            }
        )

    def holds(self) -> bool:
        """BIC chooses the printed model, coefficients within 4 s.e., curves inside Scheffé."""
        t = pd.DataFrame(self.models)
        return bool(
            (t.bic_choice == t.printed_model).all()
            and (t.max_coef_dev_se <= 4).all()
            and (t.max_curve_dev_se <= t.scheffe_999).all()
        )

    def note(self, printed: str) -> str:
        t = pd.DataFrame(self.models)
        return (
            f"data simulated from {printed}: BIC chooses {', '.join(t.bic_choice)}; coefficients "
            f"within {t.max_coef_dev_se.max():.1f} s.e.; curves within "
            f"{t.max_curve_dev_se.max():.1f} s.e. (99.9 % Scheffé: {t.scheffe_999.min():.1f})"
        )


def _relations(raw_dir: str, parameter: str) -> dict:
    data = load_characterization(paths.input_dir(raw_dir, parameter))
    return {(f, r): pr for f, r, *pr in relations(data)}


def recover_ch4(raw_dir: str, pub: dict, criterion: str) -> Recovery | None:
    """(4.1)–(4.3) fitted to the Ch. 4 characterization ``raw_dir`` (its first finger and
    blocked object), and the slopes of (4.8) and after (4.15); None when ``raw_dir`` is ""."""
    if not raw_dir:
        return None
    d4, rec = _relations(raw_dir, "ch4_raw_dir"), Recovery()
    f4 = next(f for f, _ in d4)
    blocked = next(r.split("/")[-1] for _, r in d4 if r.startswith("curvature/blocked/"))
    fits = {
        "4.1": ("curvature/free", static.fit_poly(*d4[(f4, "curvature/free")], 2)),
        "4.2": (f"force/blocked/{blocked}", static.fit_exp(*d4[(f4, f"force/blocked/{blocked}")])),
        "4.3": (
            f"curvature/blocked/{blocked}",
            static.fit_poly(*d4[(f4, f"curvature/blocked/{blocked}")], 2),
        ),
    }
    keys = {"4.1": "ch4.curv_free", "4.2": "ch4.force_blocked", "4.3": "ch4.curv_blocked"}
    for eq, (rel, fitted) in fits.items():
        chosen = static.select_model(*d4[(f4, rel)], criterion=criterion)[0]
        rec.model(eq, keys[eq], fitted, chosen, pub[eq])
    fit41, fit42 = fits["4.1"][1], fits["4.2"][1]
    printed, p4 = {k: paper.value(k) for k in PRINTED_BOUNDS}, paper.value("ch4.p_max_kpa")
    rec.slope("min dΔRcf/dp at 0 kPa", printed["ch4.curv_free_dmin"], fit41, 0.0)
    rec.slope("max dΔRcf/dp = slope at 165 kPa", printed["ch4.curv_free_dmax"], fit41, p4)
    rec.slope(
        "max dΔRcf/dp 'on [0,160]' = slope at 160 kPa",
        printed["ch4.curv_free_dmax"],
        fit41,
        160.0,
        inside=False,
    )
    rec.slope("min dΔRto/dp at 0 kPa", printed["ch4.force_dmin"], fit42, 0.0)
    rec.slope("max dΔRto/dp at 165 kPa", printed["ch4.force_dmax"], fit42, p4)
    rec.panels = [(eq, d4[(f4, rel)], fitted) for eq, (rel, fitted) in fits.items()]
    return rec


def recover_ch5(raw_dir: str, finger: str, pub: dict, criterion: str) -> Recovery | None:
    """(5.2) and (5.4) fitted to finger ``finger`` of the Ch. 5 characterization ``raw_dir``,
    the slopes of (5.3) and the root of the slope of (5.4); None when ``raw_dir`` is "".

    Raises:
        ValueError: naming ``ch5_finger`` when the finger has no free and tube relations.
    """
    if not raw_dir:
        return None
    d5, rec = _relations(raw_dir, "ch5_raw_dir"), Recovery()
    if (finger, "curvature/blocked/tube") not in d5:
        raise ValueError(
            f"parameter ch5_finger={finger!r}: {raw_dir} has no free and tube relations for it "
            f"(fingers: {sorted({f for f, _ in d5})})"
        )
    free, tube = d5[(finger, "curvature/free")], d5[(finger, "curvature/blocked/tube")]
    fit52, fit54 = static.fit_poly(*free, 4), static.fit_poly(*tube, 4)
    for eq, key, fitted, data in [
        ("5.2", "ch5.curv_free", fit52, free),
        ("5.4", "ch5.curv_blocked_tube", fit54, tube),
    ]:
        rec.model(eq, key, fitted, static.select_model(*data, criterion=criterion)[0], pub[eq])
    c52, c54 = paper.value("ch5.curv_free"), paper.value("ch5.curv_blocked_tube")
    rec.slope(
        "min dΔRcf/dp on [0,50] as printed", paper.value("ch5.curv_free_dmin"), fit52, 0.0, False
    )
    rec.slope("min dΔRcf/dp on [0,50], the linear coefficient of (5.2)", c52[3], fit52, 0.0)
    rec.slope("max dΔRcf/dp on [0,50]", paper.value("ch5.curv_free_dmax"), fit52, 50.0)
    rec.slope("dΔRco/dp (tube) at p = 0: the linear coefficient of (5.4)", c54[3], fit54, 0.0)
    mono5 = static.monotonic_range(fit54, *fit54.p_range)
    # d²ΔR/dp² at the root, and the delta method: s.e. of the root of dΔR/dp
    d2 = np.gradient(fit54.derivative(mono5[0] + np.array([-0.01, 0, 0.01])), 0.01)[1]
    se_root = fit54.derivative_stderr([mono5[0]])[0] / abs(d2)
    rec.row(
        "start of dΔRco/dp > 0 (tube), kPa: root of the printed (5.4)'s slope",
        static.monotonic_range(pub["5.4"], 0, 50)[0],
        mono5[0],
        3 * se_root,
    )
    rec.panels = [("5.2", free, fit52), ("5.4", tube, fit54)]
    return rec


def _ch4_rows(s: dict) -> list[dict]:
    """The (4.8) and after-(4.15) bounds recomputed from (4.1) and (4.2)."""
    g41, g42, c41 = s["g41"], s["g42"], paper.value("ch4.curv_free")
    return [
        report.check(
            "min dΔRcf/dp: slope of (4.1) at p = 0",
            "ch4.curv_free_dmin",
            g41[0],
            evidence="computed",
        ),
        report.check(  # one row for 3.042: the bound as printed, 'for p ∈ [0, 160]'
            "max dΔRcf/dp 'for p ∈ [0,160]': slope of (4.1) at 160 kPa",
            "ch4.curv_free_dmax",
            g41[1],
            evidence="computed",
            printing_error=True,
            note=f"2·{c41[0]}·160 + {c41[1]} = {g41[1]:.3f}; {paper.value('ch4.curv_free_dmax')} is "
            f"the slope at 165 kPa (here {g41[2]:.3f}), the top of Fig. 4.3: the bound is right for "
            "[0, 165], the printed range is not",
        ),
        report.check(
            "min dΔRto/dp: slope of (4.2) at p = 0", "ch4.force_dmin", g42[0], evidence="computed"
        ),
        report.check(
            "max dΔRto/dp: slope of (4.2) at 165 kPa",
            "ch4.force_dmax",
            g42[2],
            evidence="computed",
            note=f"at 165 kPa (at 160 kPa: {g42[1]:.2f})",
        ),
    ]


def _ch5_rows(s: dict, pub: dict) -> list[dict]:
    """The (5.3) bounds recomputed from (5.2), and the positive-slope claim on (5.4)."""
    b52, b54, mono54, c52 = s["b52"], s["b54"], s["mono54"], paper.value("ch5.curv_free")
    return [
        report.check(
            "min dΔRcf/dp of (5.2) on [0,50]",
            "ch5.curv_free_dmin",
            b52["min"],
            evidence="computed",
            printing_error=True,
            note=f"the slope of (5.2) is smallest at p = {b52['p_at_min']:g}, where it is the linear "
            f"coefficient {c52[3]} (interior extremes "
            f"{np.round(pub['5.2'].derivative(s['crit52']), 3)}); "
            f"{paper.value('ch5.curv_free_dmin')} is the constant term",
        ),
        report.check(
            "max dΔRcf/dp of (5.2) on [0,50] (at 50 kPa)",
            "ch5.curv_free_dmax",
            b52["max"],
            evidence="computed",
        ),
        report.claim(
            "every relation has dΔR/dp > 0 (the tube relation (5.4) on [0,50])",
            "ch5.relations_positive_slope",
            bool(b54["min"] > 0),
            evidence="computed",
            note=f"the slope of the printed (5.4) is {b54['min']:.4f} at p = {b54['p_at_min']:g} and "
            f"positive only on [{mono54[0]:.2f}, {mono54[1]:g}] kPa: the tube relation dips before "
            "it rises",
        ),
    ]


def closing(
    slopes: dict, pub: dict, ch4: Recovery | None, ch5: Recovery | None, ch5_finger: str
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Notebook 01's closing table, recovery table, model-recovery table and inputs.

    Args:
        slopes: the slopes of the printed relations the notebook computed: ``g41``, ``g42``
            (slopes of (4.1), (4.2) at 0, 160, 165 kPa), ``b52``, ``b54`` (derivative bounds of
            (5.2), (5.4) on [0, 50]), ``crit52`` (interior extremes of the slope of (5.2)),
            ``mono54`` (where the slope of (5.4) is positive).
        pub: :func:`printed_relations`; ch4, ch5: the recoveries (None without the data).

    Rows, in order: the Ch. 4 bounds recomputed from the printed relations, the Ch. 4 recovery
    (with its data), the Ch. 5 bounds and claim, the Ch. 5 recovery (with its data).
    """
    rows = _ch4_rows(slopes)
    if ch4 is not None:
        rows.append(
            report.claim(
                "(4.1)–(4.3) recovered from the Ch. 4 characterization",
                "ch4.static_models_fit",
                ch4.holds(),
                evidence="recovered",
                note=ch4.note("(4.1)–(4.3)"),
            )
        )
    rows += _ch5_rows(slopes, pub)
    if ch5 is not None:
        rows.append(
            report.claim(
                f"(5.2), (5.4) recovered from the Ch. 5 characterization ({ch5_finger})",
                "ch5.static_models_fit",
                ch5.holds(),
                evidence="recovered",
                note=ch5.note("(5.2), (5.4)"),
            )
        )
    done = [r for r in (ch4, ch5) if r is not None]
    recovery = pd.DataFrame([s for r in done for s in r.slopes], columns=RECOVERY_COLUMNS)
    models = pd.DataFrame([m for r in done for m in r.models])
    inputs = report.inputs_table(
        ["ch4.curv_free", "ch4.force_blocked", "ch4.curv_blocked"]
        + (["ch4.p_max_kpa"] if ch4 is not None else [])
        + ["ch5.curv_free", "ch5.curv_blocked_tube"]
        + (["ch5.p_max_kpa", "ch5.p_step_kpa"] if ch5 is not None else [])
        + ["ch5.osc_R1_ohm", "ch5.osc_R2_ohm", "ch5.osc_C_F", "ch5.h_s"]
    )
    return report.closing_table(rows), recovery, models, inputs


def ledger_entry(table: pd.DataFrame, inputs: pd.DataFrame, ch4_raw_dir: str, ch5_raw_dir: str):
    """The ledger entry "Ch. 4–5 static relations" when a published dataset was analysed, else
    the plain closing table (a run on your finger files no ledger rows)."""
    ledger = report.show_ledger(
        "01", "Ch. 4–5 static relations", table, inputs, datasets=[ch4_raw_dir, ch5_raw_dir]
    )
    return ledger if (ch4_raw_dir or ch5_raw_dir) else table
