"""The identification chain of one experiment: offsets → 1 % rule → delay → structure on validation → verdict.

One function, :func:`identify`, so that notebook 04 runs exactly the same computation on its
dataset and on a second one (the realistic finger), and :meth:`Identified.to_dict` writes the
model entry notebook 05 reads. Every step is a library call (:mod:`kinesthetic.ident.conditioning`,
:mod:`kinesthetic.ident.sysid`, :mod:`kinesthetic.ident.structure`, :mod:`kinesthetic.ident.model_quality`).

Which model is used (``selection_used``): the structure chosen on the validation record when
there is one and ``selection="validation"``; otherwise the dissertation's 1 % rule (m = n) with
the input delay ``delay``.

Dissertation: §3.3, §6.3, §7.4 (the 1 % rule), beyond the paper for the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinesthetic.ident import model_quality, structure, sysid
from kinesthetic.ident.conditioning import OFFSET_METHODS, Offsets, remove_offsets
from kinesthetic.ident.residuals import CorrelationTest
from kinesthetic.io.contact_sign import ContactSign

__all__ = ["OFFSETS", "SELECTIONS", "Identified", "identify", "summary"]

SELECTIONS = ("validation", "rule")
#: ``"intercept"``: the operating point estimated with θ (a constant regressor, nothing removed);
#: the others remove it first (:func:`kinesthetic.ident.conditioning.remove_offsets`).
OFFSETS = ("intercept", *OFFSET_METHODS)


@dataclass(frozen=True)
class Identified:
    """Everything :func:`identify` computed for one experiment.

    Attributes:
        name: experiment; offsets, offsets_validation: what was removed from each record;
        u, y, u_val, y_val: the conditioned signals (validation None without a record);
        sweep: the 1 % rule (:class:`kinesthetic.ident.sysid.OrderSweep`); delay_estimate: (nk, table)
        of :func:`kinesthetic.ident.structure.estimate_delay`; selection: the grid search (None without
        validation); selection_used: ``"validation"`` or ``"rule"``; model: the model used;
        fit_simulated, fit_one_step: its validation fits (None without validation); whiteness,
        cross: residual tests on the estimation record; verdict: :class:`kinesthetic.ident.model_quality.Verdict`.
    """

    name: str
    offsets: Offsets
    offsets_validation: Offsets | None
    u: np.ndarray
    y: np.ndarray
    u_val: np.ndarray | None
    y_val: np.ndarray | None
    input_range: tuple[float, float]
    sweep: sysid.OrderSweep
    delay_estimate: tuple[int, object]
    selection: structure.StructureSelection | None
    selection_used: str
    model: sysid.ArxModel
    fit_simulated: float | None
    fit_one_step: float | None
    whiteness: CorrelationTest
    cross: CorrelationTest
    verdict: model_quality.Verdict

    def to_dict(self) -> dict:
        """The model entry of ``04_arx_identification.json`` (keys read by notebook 05)."""
        mdl = self.model
        entry = {
            "order_sweep": self.sweep.table[
                ["n", "sse", "improvement", "aic", "fpe", "mdl"]
            ].to_dict("records"),
            "selected_order": mdl.n,
            "m": mdl.m,
            "nk": mdl.delay,
            "delay": mdl.delay,
            "selection_used": self.selection_used,
            "rule_choice": {
                "n": self.sweep.selected_order,
                "m": self.sweep.selected_order,
                "nk": self.sweep.selected.delay,
                "stop_rule_fired": self.sweep.stopped,
            },
            "stop_rule_fired": self.sweep.stopped,
            "criteria_orders": self.sweep.by_criterion,
            "delay_estimate": self.delay_estimate[0],
            "A": mdl.A,
            "B": mdl.B,
            "dt_s": mdl.dt,
            "param_std": mdl.param_std,
            "param_cov": mdl.cov.tolist(),
            "param_names": [f"a{i}" for i in range(1, mdl.n + 1)]
            + [f"b{j}" for j in range(mdl.delay, mdl.delay + mdl.m)],
            "noise_std": float(np.sqrt(mdl.noise_variance)),
            "dcgain": mdl.dcgain(),
            "offsets": self.offsets.to_dict(),
            "intercept": {
                "value": mdl.intercept,
                "std": None if "intercept" not in mdl.offset_terms else mdl.intercept_std,
                "estimated": "intercept" in mdl.offset_terms,
                "rest_output": mdl.rest_output + self.offsets.y,
                "rest_input": self.offsets.u,
                "rule": "A(z) y = B(z) p + intercept + e; at rest (p = rest_input) the output is "
                "rest_output = intercept / A(1) (+ the removed y offset)",
            },
            "residual_whiteness_pass": self.whiteness.passed,
            "cross_correlation_pass": self.cross.passed,
            "input_range": list(self.input_range),
            **self.verdict.to_dict(),
        }
        if self.selection is not None:
            n, m, nk = self.selection.chosen
            bn, bm, bnk = self.selection.best
            entry["validation_choice"] = {
                "n": n,
                "m": m,
                "nk": nk,
                "fit_percent": self.selection.fit(self.selection.chosen),
                "best": {
                    "n": bn,
                    "m": bm,
                    "nk": bnk,
                    "fit_percent": self.selection.fit(self.selection.best),
                },
                "parsimony_pct": self.selection.parsimony_pct,
                "grid": {
                    "n": sorted(set(self.selection.table.n)),
                    "m": sorted(set(self.selection.table.m)),
                    "nk": sorted(set(self.selection.table.nk)),
                },
            }
        if self.fit_simulated is not None:
            entry["fit_percent_validation"] = self.fit_simulated
            entry["fit_percent_validation_one_step"] = self.fit_one_step
        return entry


def identify(
    name: str,
    estimation,
    validation=None,
    *,
    offsets: str = "intercept",
    max_order: int = 6,
    stop_improvement: float = 0.01,
    delay: int = 1,
    max_delay: int = 10,
    selection: str = "validation",
    parsimony_pct: float = 0.5,
    resid_lags: int = 25,
    confidence: float = 0.99,
    fit_ok_pct: float = 70.0,
) -> Identified:
    """Identify one experiment (records of :func:`kinesthetic.io.load_identification`).

    Args:
        name: experiment name (for messages).
        estimation, validation: the records (validation may be None).
        offsets: ``"intercept"`` (the operating point estimated with θ as a constant regressor,
            its standard error beside θ's; a record from rest keeps its true structure), or
            ``"none"``, ``"mean"``, ``"linear"`` (:func:`kinesthetic.ident.conditioning.remove_offsets`,
            applied to each record with its own offsets; the estimation offsets go with the model).
        max_order, stop_improvement: the 1 % rule's sweep (m = n, nk = ``delay``).
        delay: input delay of the rule's models (0: the delay estimate).
        max_delay: largest nk of the delay estimate and the structure grid (samples).
        selection: ``"validation"`` (grid n, m = 1…max_order, nk = 1…max_delay scored by the
            validation simulation) or ``"rule"``.
        parsimony_pct, resid_lags, confidence, fit_ok_pct: see :func:`kinesthetic.ident.structure.select_structure`,
            :func:`kinesthetic.ident.sysid.whiteness_test`, :func:`kinesthetic.ident.model_quality.assess`.
    Returns:
        :class:`Identified`.
    """
    if selection not in SELECTIONS:
        raise ValueError(f"selection={selection!r}: expected one of {SELECTIONS}")
    if int(delay) != delay or delay < 0:
        raise ValueError(
            f"delay={delay!r}: expected an integer number of samples >= 1, or 0 for the estimate"
        )
    if int(max_delay) != max_delay or max_delay < 1:
        raise ValueError(f"max_delay={max_delay!r}: expected an integer number of samples >= 1")
    if offsets not in OFFSETS:
        raise ValueError(f"offsets={offsets!r}: expected one of {OFFSETS}")
    icpt = offsets == "intercept"

    def conditioned(rec):
        off = remove_offsets(rec.t_s, rec.p, rec.y, "none" if icpt else offsets)
        if icpt:
            off = Offsets("intercept", 0.0, 0.0, 0.0, 0.0, off.t_mid)
        return (off, *off.apply(rec.t_s, rec.p, rec.y))

    off, u, y = conditioned(estimation)
    off_v, u_v, y_v = conditioned(validation) if validation is not None else (None, None, None)
    nk_est = structure.estimate_delay(
        y, u, int(max_delay), n=min(2, max_order), m=min(2, max_order), intercept=icpt
    )
    delay = nk_est[0] if delay == 0 else delay
    sweep = sysid.order_sweep(
        y, u, max_order, stop_improvement, delay=delay, dt=estimation.dt_s, intercept=icpt
    )
    sel = None
    if validation is not None and selection == "validation":
        sel = structure.select_structure(
            y,
            u,
            y_v,
            u_v,
            range(1, max_order + 1),
            range(1, max_order + 1),
            range(1, int(max_delay) + 1),
            dt=estimation.dt_s,
            parsimony_pct=parsimony_pct,
            intercept=icpt,
        )
        model, used = sel.model, "validation"
    else:
        model, used = (
            sysid.fit_arx(
                y, u, sweep.selected_order, delay=delay, dt=estimation.dt_s, intercept=icpt
            ),
            "rule",
        )
    fit_sim = fit_one = None
    if validation is not None:
        fit_sim, fit_one = structure.simulation_fit(model, y_v, u_v, model.max_lag)
    e = model.residuals(y, u)
    white = sysid.whiteness_test(e, resid_lags, confidence)
    cross = sysid.cross_correlation_test(e, u[model.max_lag :], resid_lags, confidence)
    verdict = model_quality.assess(
        model, estimation.p, fit_sim, white, cross, fit_ok_pct=fit_ok_pct
    )
    return Identified(
        name=name,
        offsets=off,
        offsets_validation=off_v,
        u=u,
        y=y,
        u_val=u_v,
        y_val=y_v,
        input_range=(float(estimation.p.min()), float(estimation.p.max())),
        sweep=sweep,
        delay_estimate=nk_est,
        selection=sel,
        selection_used=used,
        model=model,
        fit_simulated=fit_sim,
        fit_one_step=fit_one,
        whiteness=white,
        cross=cross,
        verdict=verdict,
    )


def summary(ident: dict[str, Identified], sign: ContactSign, figures: dict[str, str]) -> list[dict]:
    """The answers of notebook 04 for ``summary.md``: per model its structure, delay, validation
    fit, verdict and the contact sign, each ``{"label", "value", "figure"}``.

    Args:
        ident: experiment → :class:`Identified`.
        sign: the resolved contact sign (:func:`kinesthetic.io.contact_sign.resolve`).
        figures: ``"structure"``, ``"validation"``, ``"residuals"`` → PNG file name.
    """
    rows = []
    for name, ide in ident.items():
        m = ide.model
        fit = "no validation record" if ide.fit_simulated is None else f"{ide.fit_simulated:.1f} %"
        icpt = (
            f"; operating point estimated: y at rest {m.rest_output:.4g} (intercept "
            f"{m.intercept:.4g} ± {m.intercept_std:.2g})"
            if "intercept" in m.offset_terms
            else f"; offsets removed ({ide.offsets.method})"
        )
        rows += [
            {
                "label": f"model ({name})",
                "value": f"ARX({m.n},{m.m},{m.delay}), chosen by {ide.selection_used}{icpt}",
                "figure": figures["structure"],
            },
            {
                "label": f"input delay ({name})",
                "value": f"{m.delay} samples = {m.delay * m.dt:.3g} s",
                "figure": figures["structure"],
            },
            {
                "label": f"validation fit ({name})",
                "value": f"{fit} (free-run simulation)",
                "figure": figures["validation"],
            },
            {
                "label": f"verdict ({name})",
                "value": f"{ide.verdict.verdict}: {'; '.join(ide.verdict.reasons)}",
                "figure": figures["residuals"],
            },
        ]
    rows.append(
        {
            "label": "contact sign",
            "value": f"{sign.sign:+d} ({sign.word} sensor; from {sign.source})",
            "figure": figures["validation"],
        }
    )
    return rows
