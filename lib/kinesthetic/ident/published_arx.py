"""The dissertation's printed ARX models against notebook 04's computations: the Ch. 6
sixth-order model (6.11)–(6.12), its reductions and the printed G'(z) (6.13); the Ch. 7 model
(7.10)–(7.11) recovered from the shipped data and the scale of its signal; the closing-table
rows of both chapters and the reduction's entry of the results file.

Dissertation: §6.3 Eq. (6.11)–(6.13), Fig. 6.4–6.6; §7.4 Eq. (7.10)–(7.11).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import control as ct
import numpy as np
import pandas as pd

from kinesthetic.ident import reduction
from kinesthetic.ledger import paper, report

__all__ = [
    "Ch6Model",
    "ch6_model",
    "ledger_entry",
    "ch6_rows",
    "ch7_comparison",
    "ch7_rows",
    "ch7_signal_scale",
    "pairs_json",
]


def pairs_json(pairs) -> list[dict]:
    """Pole–zero pairs as JSON: their poles and zeros."""
    return [{"poles": list(q.poles), "zeros": list(q.zeros)} for q in pairs]


@dataclass(frozen=True)
class Ch6Model:
    """The printed (6.11)–(6.12) and what notebook 04 computes from it.

    Attributes: G6 (h6), its poles6, zeros6; pole_1, zero_1: the printed dipole near 1 found
    among them; pairs6, removals: :func:`kinesthetic.ident.reduction.sequential_removals`;
    best6: the lowest-order good reduction; num_r, den_r, k_r, zero_r, poles_r: its
    coefficients, gain, zero and poles; G_printed: (6.13) as printed; near_one, only_near_one:
    the removals of the pair near 1 (and of it alone); phase_fails, single_fails: removals
    losing more than 20° of phase (and those of one pair).
    """

    G6: ct.TransferFunction
    h6: float
    poles6: np.ndarray
    zeros6: np.ndarray
    pole_1: complex
    zero_1: complex
    pairs6: list
    removals: list
    best6: reduction.Reduction
    num_r: np.ndarray
    den_r: np.ndarray
    k_r: float
    zero_r: float
    poles_r: np.ndarray
    G_printed: ct.TransferFunction
    near_one: list
    only_near_one: reduction.Reduction
    phase_fails: list
    single_fails: list

    def pair_names(self) -> dict:
        """pair → "pair i", and removal (by id) → the pairs it removes."""
        name = {q: f"pair {i}" for i, q in enumerate(self.pairs6, start=1)}
        return name, {id(r): ", ".join(name[q] for q in r.removed) for r in self.removals}

    def to_dict(self) -> dict:
        """``paper_reduction`` of ``04_arx_identification.json``."""
        best = self.best6
        return {
            "num": self.num_r,
            "den": self.den_r,
            "dcgain": ct.dcgain(best.tf),
            "poles": ct.poles(best.tf),
            "zeros": ct.zeros(best.tf),
            "removed": pairs_json(best.removed),
            "dt_s": self.h6,
            "full_dcgain": ct.dcgain(self.G6),
            "printed_dcgain": ct.dcgain(self.G_printed),
            "removals": [
                {
                    "removed": pairs_json(r.removed),
                    "order": r.order,
                    "max_mag_err_db": r.max_mag_err_db,
                    "max_phase_err_deg": r.max_phase_err_deg,
                    "good": r.good,
                }
                for r in self.removals
            ],
        }


def ch6_model() -> Ch6Model:
    """:class:`Ch6Model` of the printed coefficients (h = 0.05 s)."""
    A6, B6, h6 = paper.value("ch6.A"), paper.value("ch6.B"), paper.value("ch6.h_s")
    G6 = ct.tf(B6, A6, h6)
    poles6, zeros6 = ct.poles(G6), ct.zeros(G6)
    removals = reduction.sequential_removals(G6)
    best6 = reduction.reduce_model(G6)
    num_r, den_r = np.ravel(best6.tf.num[0][0]), np.ravel(best6.tf.den[0][0])
    near_one = [r for r in removals if any(abs(q.poles[0] - 1) < 0.01 for q in r.removed)]
    phase_fails = [r for r in removals if r.max_phase_err_deg > 20.0]
    gain = paper.value("ch6.reduced_gain")
    return Ch6Model(
        G6=G6,
        h6=h6,
        poles6=poles6,
        zeros6=zeros6,
        pole_1=poles6[np.argmin(np.abs(poles6 - paper.value("ch6.pole_near_one")))],
        zero_1=zeros6[np.argmin(np.abs(zeros6 - paper.value("ch6.reduced_zero")))],
        pairs6=reduction.pair_poles_zeros(G6),
        removals=removals,
        best6=best6,
        num_r=num_r,
        den_r=den_r,
        k_r=num_r[0] / den_r[0],
        zero_r=np.real(ct.zeros(best6.tf))[0],
        poles_r=np.sort(np.real(ct.poles(best6.tf)))[::-1],
        G_printed=ct.tf(
            [gain, -gain * paper.value("ch6.reduced_zero")],
            np.asarray(paper.value("ch6.reduced_den")),
            h6,
        ),
        near_one=near_one,
        only_near_one=next(r for r in near_one if len(r.removed) == 1),
        phase_fails=phase_fails,
        single_fails=[r for r in phase_fails if len(r.removed) == 1],
    )


def ch6_rows(m: Ch6Model, ch6: Mapping) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The Ch. 6 closing table (the printed model's dipole, the reduction (6.13), the claim
    on the removals; per Ch. 6 record the 1 % rule's order and Fig. 6.6) and its inputs."""
    rows = [
        report.check(
            "Ch. 6 pole of G near 1",
            "ch6.pole_near_one",
            m.pole_1.real,
            evidence="computed",
            note="root of A(z) (6.12); the other five poles and four zeros are not printed (Fig. 6.4 only "
            "plots them): computed inputs of the reduction, not checks",
        ),
        report.check(
            "Ch. 6 zero of G near 1, kept by G'(z) (6.13)",
            "ch6.reduced_zero",
            m.zero_1.real,
            evidence="computed",
            note=f"root of B(z) (6.11); the reduction keeps it: the zero of G' is {m.zero_r:.4f} "
            "(one printed number, one row)",
        ),
        report.check(
            "G'(z) gain",
            "ch6.reduced_gain",
            m.k_r,
            evidence="computed",
            note="lowest-order good reduction of G",
        ),
        report.check(
            "G'(z) denominator z¹ coefficient",
            "ch6.reduced_den",
            m.den_r[1],
            item=1,
            evidence="computed",
        ),
        report.check(
            "G'(z) denominator z⁰ coefficient",
            "ch6.reduced_den_z0",
            m.den_r[2],
            evidence="computed",
        ),
        report.claim(
            "G'(1) = G(1) for (6.13) as printed (within 5 %)",
            "ch6.reduced_keeps_dcgain",
            abs(ct.dcgain(m.G_printed) / ct.dcgain(m.G6) - 1) <= 0.05,
            evidence="computed",
            printing_error=True,
            note=f"G'(1) of (6.13) as printed {ct.dcgain(m.G_printed):.1f}, G(1) of (6.11)–(6.12) "
            f"{ct.dcgain(m.G6):.1f}: 1 − 1.263 + 0.2632 = 0.0002 (exact 0.00044), the rounded "
            "denominator doubles G'(1). The reduction computed here has G'(1) = G(1) by "
            "construction (rescaled, §3.3.1): not a check",
        ),
        report.claim(
            "only one pole–zero removal loses the phase of G",
            "ch6.one_removal_loses_phase",
            len(m.phase_fails) == 1,
            evidence="computed",
            note=f"{len(m.phase_fails)} of {len(m.removals)} removals exceed 20° below 0.2π/h "
            f"(every one removing the pair near 1); of the {len(m.pairs6)} single-pair removals "
            f"{len(m.single_fails)} does",
        ),
    ]
    for name, c in ch6.items():
        imp, n = c["sweep"].table["improvement"], c["sweep"].selected_order
        rows.append(
            report.check(
                f"Ch. 6 order n by the 1 % rule — {name}",
                "ch6.arx_order",
                c["rule_order"],
                evidence="physics",
                note=f"MuJoCo finger (not V-REP): the SSE improves by {100 * imp[n]:.2f} % "
                f"from n = {n} to {n + 1}"
                if c["rule_order"]
                else "MuJoCo finger (not V-REP): the rule never fired up to n = 6",
            )
        )
        fit2 = c["fits"][f"reduced, order {c['reduction'].order}"]
        rows.append(
            report.claim(
                f"Fig. 6.6: reduced model's one-step prediction follows the data — {name}",
                "ch6.reduced_follows_data",
                c["reduction"].order == 2 and fit2 >= 90.0,
                evidence="physics",
                note=f"ARX(6,6) reduced to order {c['reduction'].order}: one-step fit {fit2:.1f} % "
                f"(6th order {c['fits']['6th order']:.1f} %) on the estimation record",
            )
        )
    inputs = report.inputs_table(
        ["ch6.A", "ch6.B", "ch6.h_s"] + (["ch6.prbs_bias", "ch6.prbs_amplitude"] if ch6 else [])
    )
    return report.closing_table(rows), inputs


def ch7_comparison(m7) -> tuple[np.ndarray, np.ndarray, pd.DataFrame]:
    """An ARX(2,2) estimate against (7.10)–(7.11): (published θ, z-scores, the table)."""
    A7, B7 = np.asarray(paper.value("ch7.A")), np.asarray(paper.value("ch7.B"))
    published = np.concatenate([A7[1:], B7])
    z_scores = (m7.theta - published) / m7.param_std
    table = pd.DataFrame(
        {
            "parameter": ["a1", "a2", "b1", "b2"],
            "published (7.10)–(7.11)": published,
            "estimate": m7.theta,
            "std error": m7.param_std,
            "z = Δ/σ": z_scores,
        }
    )
    return published, z_scores, table


def ch7_signal_scale() -> dict:
    """The Ch. 7 signal from printed inputs only: the DC gain of (7.10)–(7.11) times the PRBS
    pressures, against Eq. (5.2) at the Ch. 5 top pressure."""
    g7 = np.sum(paper.value("ch7.B")) / np.sum(paper.value("ch7.A"))
    p7 = paper.value("ch7.prbs_bias_kpa") + np.array([-1.0, 1.0]) * paper.value(
        "ch7.prbs_amplitude_kpa"
    )
    ch5_top = np.polyval(paper.value("ch5.curv_free"), paper.value("ch5.p_max_kpa"))
    return {"g7": g7, "p7": p7, "signal7": g7 * p7, "ch5_top": ch5_top}


def ch7_rows(
    m7, taps: Mapping, rule_order: int, scale: dict, resid: Mapping, validation: Mapping
) -> list[dict]:
    """The Ch. 7 rows: a1 … b2 recovered, the order from the tap, the signal-scale claim, and the
    checks of the model class on the records simulated with (7.10)–(7.11) — the tap rings as a
    damped oscillator, the residuals are white, the model follows the validation record.

    Args:
        taps: per tap ``order`` and ``zeta`` (``tap_workflow.analyse``); resid: per model its
        ``white`` and ``cross`` residual tests; validation: per model with a validation record its
        ``fit_one_step`` and ``fit_simulated`` [%].
    """
    tap_orders = [t["order"] for t in taps.values()]
    rows = [
        report.check(
            f"Ch. 7 {par}",
            f"ch7.{par}",
            est,
            evidence="recovered",
            note=f"ARX(2, 2) on the PRBS of the finger simulated with (7.10)–(7.11); "
            f"standard error {sd:.3g}",
        )
        for par, est, sd in zip(["a1", "a2", "b1", "b2"], m7.theta, m7.param_std)
    ]
    rows.append(  # one row for the printed order: the text takes it from the tap test
        report.check(
            "Ch. 7 order n from the tap test",
            "ch7.arx_order",
            max(tap_orders),
            evidence="recovered",
            note="AR sweep of the free decay; the simulated tap is a damped sinusoid. The §6.3 1 % rule "
            f"on the PRBS of the same simulated ARX(2, 2) finger gives n = {rule_order}"
            " (not a second row: the same printed number)",
        )
    )
    s = scale
    ratio = s["signal7"][1] / s["ch5_top"]
    rows.append(
        report.claim(
            "Ch. 7 signal on the scale of the Ch. 5 sensor",
            "ch7.same_sensor_as_ch5",
            0.5 <= ratio <= 2.0,
            evidence="computed",
            note=f"(7.10)–(7.11): ΣB/ΣA = {s['g7']:.1f} kΩ/kPa × p = {s['p7'][0]:g}, {s['p7'][1]:g} "
            f"kPa → {s['signal7'][0]:.0f}–{s['signal7'][1]:.0f} kΩ; Eq. (5.2) at "
            f"{paper.value('ch5.p_max_kpa'):g} kPa → {s['ch5_top']:.0f} kΩ: {ratio:.1f}× apart, "
            "no demonstrated cause",
        )
    )
    return rows + _model_class_rows(taps, resid, validation)


def _model_class_rows(taps: Mapping, resid: Mapping, validation: Mapping) -> list[dict]:
    """§7.4's statements on the model class, checked on the records simulated with (7.10)–(7.11)
    (``recovered``: the simulation is that ARX with white equation noise, the tap a damped sinusoid)."""
    white = {n: bool(t["white"].passed and t["cross"].passed) for n, t in resid.items()}
    fits = {n: (v["fit_one_step"], v["fit_simulated"]) for n, v in validation.items()}
    return [
        report.claim(
            "Ch. 7 tap: the deflated finger rings as a damped harmonic oscillator",
            "ch7.tap_damped_oscillator",
            bool(taps) and all(t["order"] == 2 and t["zeta"] < 0.5 for t in taps.values()),
            evidence="recovered",
            note="AR order and damping of each tap's free decay: "
            + (
                ", ".join(f"{n} AR({t['order']}) ζ = {t['zeta']:.3f}" for n, t in taps.items())
                or "no tap"
            )
            + "; the simulated tap is a damped sinusoid",
        ),
        report.claim(
            "Ch. 7 ARX(2, 2): the residuals are white and uncorrelated with the input",
            "ch7.arx_errors_white",
            bool(white) and all(white.values()),
            evidence="recovered",
            note="whiteness and cross-correlation tests of each model's residuals: "
            + (
                ", ".join(f"{n} {'pass' if ok else 'FAIL'}" for n, ok in white.items())
                or "no model"
            ),
        ),
        report.claim(
            "Ch. 7 ARX(2, 2) follows the validation record (Fig. 7.4)",
            "ch7.model_follows_new_data",
            bool(fits) and all(min(f) >= 90.0 for f in fits.values()),
            evidence="recovered",
            note="fits (NRMSE) on the validation record, one-step / simulated: "
            + (", ".join(f"{n} {a:.1f} / {b:.1f} %" for n, (a, b) in fits.items()) or "none"),
        ),
    ]


CH7_INPUTS = (
    "ch7.A",
    "ch7.B",
    "ch7.h_s",
    "ch7.prbs_bias_kpa",
    "ch7.prbs_amplitude_kpa",
    "ch5.curv_free",
    "ch5.p_max_kpa",
)


def ledger_entry(table: pd.DataFrame, inputs: pd.DataFrame, title: str, dataset: str, filed: bool):
    """The ledger entry ``title`` of notebook 04 when ``filed`` (the shipped dataset compared
    with the dissertation), else the plain closing table (your finger files no ledger rows)."""
    if not filed:
        return table
    return report.show_ledger("04", title, table, inputs, datasets=[dataset])
