"""Notebook 04's plumbing over a whole identification dataset: the records and their checks,
:func:`kinesthetic.ident.arx_workflow.identify` on every experiment, the Ch. 6 records (the
1 % rule to order 6 and Fig. 6.6), a second dataset through the same chain (the realistic
finger), the tables of each step and the results file.

Dissertation: §3.3, §6.3, §7.4.
"""

from __future__ import annotations

from collections.abc import Mapping

import control as ct
import numpy as np
import pandas as pd
import scipy.signal as sig

from kinesthetic import paths
from kinesthetic.ident import arx_workflow, conditioning, reduction, sysid
from kinesthetic.ident.published_arx import pairs_json
from kinesthetic.io import contact_sign, load_identification

__all__ = [
    "FIGURE_NUMBERS",
    "PAPER_MODELS",
    "ch6_line",
    "figure_numbers",
    "operating_point_line",
    "ch6_records",
    "check_experiment",
    "contact_sign_of",
    "identify_all",
    "load",
    "one_step",
    "paper_model_of",
    "parameter_table",
    "realistic_chain",
    "realistic_table",
    "record_table",
    "results",
    "verdict_table",
]

PAPER_MODELS = ("ch7", "none")  #: published models notebook 04 compares with
#: the dissertation's figure numbers in the titles of notebook 04's figures
FIGURE_NUMBERS = {"tap": "Fig. 7.3: ", "validation": "Fig. 7.4: "}


def figure_numbers(reproduction: bool) -> dict[str, str]:
    """Title prefixes of the figures: the dissertation's numbers on a reproduction, "" else."""
    return {k: (v if reproduction else "") for k, v in FIGURE_NUMBERS.items()}


def paper_model_of(value: str) -> str:
    """``paper_model`` resolved ("" → "none"); raises naming the parameter when unknown."""
    value = value or "none"
    if value not in PAPER_MODELS:
        raise ValueError(f"parameter paper_model={value!r}: expected 'ch7', 'none' or 'auto'")
    return value


def load(raw_dir: str, *, resample_jitter: float, max_step_s: float, parameter="raw_dir"):
    """:func:`kinesthetic.io.load_identification` of ``raw_dir`` (named ``parameter`` in errors)."""
    return load_identification(
        paths.input_dir(raw_dir, parameter), resample_jitter=resample_jitter, max_step_s=max_step_s
    )


def record_table(data: Mapping) -> pd.DataFrame:
    """One row per record: role, samples, step, duration, input levels, output range, jitter."""
    return pd.DataFrame(
        [
            {
                "experiment": r.experiment,
                "role": r.role,
                "samples": len(r),
                "dt_s": r.dt_s,
                "duration_s": len(r) * r.dt_s,
                "p_levels": ", ".join(f"{v:g}" for v in np.unique(r.p)[:4]),
                "y_min": r.y.min(),
                "y_max": r.y.max(),
                "max step deviation %": 100 * r.resampling.max_deviation,
                "resampled": r.resampling.resampled,
            }
            for recs in data.values()
            for r in recs.values()
        ]
    )


def check_experiment(raw_dir: str, estimation: Mapping, paper_experiment: str) -> None:
    """Raise naming the parameter: no estimation record, or an unknown ``paper_experiment``."""
    if not estimation:
        raise ValueError(
            f"parameter raw_dir={raw_dir!r}: identification.csv has no estimation record"
        )
    if paper_experiment and paper_experiment not in estimation:
        raise ValueError(
            f"parameter paper_experiment={paper_experiment!r}: no estimation record of that name; "
            f"have {list(estimation)}"
        )


def identify_all(data: Mapping, estimation: Mapping, *, max_delay_s: float, **options) -> dict:
    """:func:`~kinesthetic.ident.arx_workflow.identify` on every estimation record (with its
    validation record), the largest delay ``max_delay_s`` in samples of the first record."""
    h_first = next(iter(estimation.values())).dt_s
    max_delay = max(1, int(round(max_delay_s / h_first)))
    return {
        name: arx_workflow.identify(
            name, r, data[name].get("validation"), max_delay=max_delay, **options
        )
        for name, r in estimation.items()
    }


def operating_point_line(name: str, ide, offsets: str) -> str:
    """How the operating point of one experiment was handled (estimated, or removed)."""
    m = ide.model
    if "intercept" in m.offset_terms:
        return (
            f"{name}: operating point estimated with θ, intercept c = {m.intercept:.5g} ± "
            f"{m.intercept_std:.2g}, output at rest c/A(1) = {m.rest_output:.5g}"
        )
    return (
        f"{name}: offsets removed ({offsets}): u {ide.offsets.u:.4g}, y {ide.offsets.y:.4g}, "
        f"y trend {ide.offsets.y_trend_per_s:.3g} per s"
    )


def parameter_table(mdl) -> pd.DataFrame:
    """θ of an identified model with its standard errors (and the offset terms estimated)."""
    names = [f"a{i}" for i in range(1, mdl.n + 1)] + [
        f"b{j}" for j in range(mdl.delay, len(mdl.B) + 1)
    ]
    k = len(names) + len(mdl.offset_terms)
    return pd.DataFrame(
        {
            "parameter": names + list(mdl.offset_terms),
            "estimate": [*mdl.theta, mdl.intercept, mdl.drift_per_s][:k],
            "std error": [*mdl.param_std, mdl.intercept_std, mdl.drift_std][:k],
        }
    )


def verdict_table(ident: Mapping) -> pd.DataFrame:
    """One row per experiment: its model, how it was chosen, the verdict and its reasons."""
    return pd.DataFrame(
        [
            {
                "experiment": name,
                "model": f"ARX({ide.model.n},{ide.model.m},{ide.model.delay})",
                "selection": ide.selection_used,
                "verdict": ide.verdict.verdict,
                "reasons": "; ".join(ide.verdict.reasons),
            }
            for name, ide in ident.items()
        ]
    )


def one_step(num, den, y, u):
    """ŷ(k) of A(z⁻¹) y = B(z⁻¹) u for G(z) = num/den (positive powers), from measured y and u;
    the first deg(den) samples have no prediction and are copied from y (as ArxModel.predict)."""
    a, b = np.asarray(den) / den[0], np.asarray(num) / den[0]
    b = np.r_[np.zeros(len(a) - len(b)), b]
    yhat = sig.lfilter(np.r_[0.0, -a[1:]], [1.0], y) + sig.lfilter(b, [1.0], u)
    yhat[: len(a) - 1] = y[: len(a) - 1]
    return yhat


def ch6_records(
    raw_dir: str, *, offsets: str, max_order: int, stop_improvement: float, delay: int, max_step_s
) -> dict:
    """The Ch. 6 records: per experiment the 1 % rule swept to order ≥ 6, the ARX(6,6) and its
    lowest-order good reduction, and their one-step predictions and fits on the same record.

    Dissertation: §6.3, Fig. 6.6.
    """
    out = {}
    data = load_identification(paths.input_dir(raw_dir, "ch6_raw_dir"), max_step_s=max_step_s)
    icpt = offsets == "intercept"  # estimated with θ, or removed first
    for name, recs in data.items():
        r = recs["estimation"]
        u6, y6 = conditioning.remove_offsets(r.t_s, r.p, r.y, "none" if icpt else offsets).apply(
            r.t_s, r.p, r.y
        )
        sw6 = sysid.order_sweep(
            y6, u6, max(max_order, 6), stop_improvement, delay=delay, dt=r.dt_s, intercept=icpt
        )
        full6 = sw6.models[6]
        red6 = reduction.reduce_model(full6.to_tf())
        num6, den6 = np.ravel(red6.tf.num[0][0]), np.ravel(red6.tf.den[0][0])
        pred = {
            "6th order": full6.predict(y6, u6),
            f"reduced, order {red6.order}": one_step(num6, den6, y6, u6),
        }
        out[name] = {
            "record": r,
            "y": y6,
            "sweep": sw6,
            "reduction": red6,
            "pred": pred,
            "fits": {k: sysid.fit_percent(y6, v, skip=full6.max_lag) for k, v in pred.items()},
            "rule_order": sw6.selected_order if sw6.stopped else None,
        }
    return out


def ch6_line(name: str, c: Mapping, printed_order: int) -> str:
    """One Ch. 6 record's sweep, rule order, reduction and fits on one line."""
    imp = ", ".join(
        f"{n}: {100 * v:.2f} %"
        for n, v in zip(c["sweep"].table["n"][1:], c["sweep"].table["improvement"][1:])
    )
    return (
        f"{name}: SSE improvement over n − 1 ({imp}); 1 % rule → n = {c['rule_order']} (printed: "
        f"{printed_order}); ARX(6,6) reduced to order {c['reduction'].order} removing "
        f"[{c['reduction'].label()}]; one-step fit % "
        + ", ".join(f"{k}: {v:.2f}" for k, v in c["fits"].items())
    )


def realistic_chain(rdata: Mapping, *, max_delay_s: float, **options) -> tuple[dict, list[str]]:
    """:func:`~kinesthetic.ident.arx_workflow.identify` on a second dataset's experiments
    (each with its own largest delay in samples); and one line per record on its loading."""
    lines, out = [], {}
    for name, recs in rdata.items():
        for role, r in recs.items():
            lines.append(
                f"{name}/{role}: {len(r)} samples, h = {r.dt_s:g} s, largest step deviation "
                f"{100 * r.resampling.max_deviation:.1f} %, resampled: {r.resampling.resampled}"
            )
        if "estimation" in recs:
            h_r = recs["estimation"].dt_s
            out[name] = arx_workflow.identify(
                name,
                recs["estimation"],
                recs.get("validation"),
                max_delay=max(1, int(round(max_delay_s / h_r))),
                **options,
            )
    return out, lines


def realistic_table(realistic: Mapping) -> pd.DataFrame:
    """Per experiment: the 1 % rule's model and its validation fit beside the model chosen on
    validation (its delay and fits) and the verdict."""
    rows = []
    for name, ide in realistic.items():
        rule = sysid.fit_arx(
            ide.y, ide.u, ide.sweep.selected_order, delay=ide.sweep.selected.delay, dt=ide.model.dt
        )
        rule_fit = (
            sysid.fit_percent(
                ide.y_val, rule.simulate(ide.u_val, ide.y_val[: rule.max_lag]), skip=rule.max_lag
            )
            if ide.y_val is not None
            else None
        )
        rows.append(
            {
                "experiment": name,
                "1 % rule": f"ARX({rule.n},{rule.m},{rule.delay})"
                + ("" if ide.sweep.stopped else " (never fired)"),
                "rule: validation sim fit %": rule_fit,
                "delay estimate (s)": ide.delay_estimate[0] * ide.model.dt,
                "chosen on validation": f"ARX({ide.model.n},{ide.model.m},{ide.model.delay})",
                "delay (s)": ide.model.delay * ide.model.dt,
                "validation sim fit %": ide.fit_simulated,
                "one-step fit %": ide.fit_one_step,
                "verdict": ide.verdict.verdict,
                "reasons": "; ".join(ide.verdict.reasons),
            }
        )
    return pd.DataFrame(rows)


def contact_sign_of(setup, models: Mapping) -> contact_sign.ContactSign:
    """The finger's contact sign from the identified G(1) of every model (setup.json's
    ``contact_sign`` must agree)."""
    return contact_sign.resolve(
        setup.contact_sign,
        {
            f"04 identified G(1) of {name}, ARX({m.n},{m.m},{m.delay})": m.dcgain()
            for name, m in models.items()
        },
    )


def results(
    *,
    raw_dir: str,
    ident: Mapping,
    reduced_models: Mapping,
    tap_results: Mapping,
    paper_reduction: dict,
    paper_comparison: dict | None,
    ch6: Mapping,
    ch6_raw_dir: str,
    ch6_offsets: str,
    realistic: Mapping,
    realistic_raw_dir: str,
    realistic_resample_jitter: float,
    realistic_taps: Mapping,
    data: Mapping,
    offsets: str,
    resample_jitter: float,
    max_step_s: float,
    sign: contact_sign.ContactSign,
    figures: Mapping,
) -> dict:
    """The contents of ``04_arx_identification.json`` (models read by notebook 05)."""
    out = {"dataset": raw_dir, "models": {}, "impulse": tap_results}
    out["paper_reduction"] = paper_reduction
    for name, ide in ident.items():
        entry = ide.to_dict()
        if name in reduced_models:
            red = reduced_models[name]
            entry["reduced"] = {
                "num": np.ravel(red.tf.num[0][0]),
                "den": np.ravel(red.tf.den[0][0]),
                "dcgain": ct.dcgain(red.tf),
                "removed": pairs_json(red.removed),
            }
        out["models"][name] = entry
    if paper_comparison is not None:
        out["paper_comparison"] = paper_comparison
    if ch6:
        out["ch6_identification"] = {
            "dataset": ch6_raw_dir,
            "offsets": ch6_offsets,
            "experiments": {
                name: {
                    "rule_order": c["rule_order"],
                    "stop_rule_fired": c["sweep"].stopped,
                    "improvement": c["sweep"].table["improvement"].tolist(),
                    "reduced_order": c["reduction"].order,
                    "one_step_fit_pct": c["fits"],
                }
                for name, c in ch6.items()
            },
        }
    if realistic:
        out["realistic_finger"] = {
            "dataset": realistic_raw_dir,
            "resample_jitter": realistic_resample_jitter,
            "models": {name: ide.to_dict() for name, ide in realistic.items()},
            "impulse": realistic_taps,
        }
    out["conditioning"] = {
        "offsets": offsets,
        "resample_jitter": resample_jitter,
        "max_step_s": max_step_s,
        "resampling": {
            f"{name}/{role}": r.resampling.to_dict()
            for name, recs in data.items()
            for role, r in recs.items()
        },
    }
    out[contact_sign.RESULTS_KEY] = sign.to_json()
    out["summary"] = arx_workflow.summary(dict(ident), sign, dict(figures))
    return out
