"""Notebook 01's plumbing around the static fits: loading the relations of a characterization,
the model choice with errors that name the relation, the tables of each step, the realistic
finger, and the results file (as :mod:`kinesthetic.ident.arx_workflow` is notebook 04's).

The computations themselves — the fits, the derivative bounds, the Lyapunov runs, the gain
bound — are :mod:`kinesthetic.sensing.static` and :mod:`kinesthetic.sensing.lyapunov`, called in
the notebook where the reader sees them; here are the steps around them.

Dissertation: §3.1, §4.3, §5.2.2–5.2.3.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from kinesthetic import paths
from kinesthetic.io import contact_sign, load_characterization
from kinesthetic.io.characterization import relations
from kinesthetic.sensing import lyapunov, static

__all__ = [
    "FIGURE_NUMBERS",
    "Realistic",
    "bounds_table",
    "choose_models",
    "decreasing",
    "demo_gain",
    "figure_numbers",
    "fit_label",
    "fit_realistic",
    "gain_table",
    "load_relations",
    "lyapunov_table",
    "model_table",
    "quality_notes",
    "resolve_contact_sign",
    "results",
    "sample_table",
    "summary",
    "unit_label",
]

#: the dissertation's figure/equation numbers in the titles of notebook 01's figures
FIGURE_NUMBERS = {
    "fits": "Fig. 5.4 / Fig. S3 — ",
    "derivatives": "Eq. (4.8), (5.3): ",
    "lyapunov": "Eq. (3.1)–(3.5): ",
}


def figure_numbers(reproduction: bool) -> dict[str, str]:
    """Title prefixes of the figures: the dissertation's numbers on a reproduction, "" else."""
    return {k: (v if reproduction else "") for k, v in FIGURE_NUMBERS.items()}


def unit_label(setup) -> str:
    """The signal unit of ``setup.json`` ``units.y`` as a label (kΩ, Ω or as written)."""
    y = setup.units.get("y", "kOhm")
    return {"kohm": "kΩ", "ohm": "Ω"}.get(y.lower(), y)


def load_relations(raw_dir: str, parameter: str = "raw_dir") -> tuple[pd.DataFrame, dict]:
    """The characterization of ``raw_dir`` (:func:`kinesthetic.io.load_characterization`) and
    every relation ΔR(p) in it: (finger, relation) → (p, ΔR).

    Raises:
        ValueError: the folder or file is bad (naming ``parameter``), or a relation has fewer
            than 3 pressure steps (naming the file, finger and relation) — before any fit.
    Dissertation: §5.2.3 (Eq. 5.4: ΔR = R − mean free R at p = 0).
    """
    data = load_characterization(paths.input_dir(raw_dir, parameter))
    rels = {(finger, name): (p, y) for finger, name, p, y in relations(data)}
    for (finger, name), (p, _) in rels.items():
        where = f"{raw_dir}/characterization.csv, finger {finger!r}, relation {name!r}"
        static.require_steps(p, where)
    return data, rels


def sample_table(data: pd.DataFrame) -> pd.DataFrame:
    """Samples, pressure steps and the largest pressure per finger, condition and object."""
    return data.groupby(["finger", "condition", "object"]).agg(
        samples=("pressure_kpa", "size"),
        steps=("pressure_kpa", "nunique"),
        p_max_kpa=("pressure_kpa", "max"),
    )


def choose_models(rels: Mapping, criterion: str, raw_dir: str) -> tuple[dict, dict]:
    """:func:`kinesthetic.sensing.static.select_model` on every relation: (choice, candidates).

    Raises:
        ValueError: naming the file, finger and relation of the fit that failed.
    """
    choice, candidates = {}, {}
    for key, (p, y) in rels.items():
        try:
            choice[key], candidates[key] = static.select_model(p, y, criterion=criterion)
        except ValueError as err:
            raise ValueError(
                f"{raw_dir}/characterization.csv, finger {key[0]!r}, relation {key[1]!r}: {err}"
            ) from None
    return choice, candidates


def fit_label(fit: static.Fit) -> str:
    """``poly 4, R² = 0.9990`` or ``exp, R² = …``: a panel title."""
    return (f"poly {fit.degree}" if fit.model == "poly" else "exp") + f", R² = {fit.r2:.4f}"


def model_table(choice: Mapping, candidates: Mapping, criterion: str) -> pd.DataFrame:
    """One row per relation: the chosen model, R², rmse and how much worse the dissertation's
    4th-order polynomial scores (``dBIC_poly4`` ≥ 0). Dissertation: Fig. S3 (4th order)."""
    rows = []
    for (f, r), fit in choice.items():
        t = candidates[(f, r)]
        poly4 = t.loc[(t.model == "poly") & (t.degree == 4), criterion].iloc[0]
        rows.append(
            dict(
                finger=f,
                relation=r,
                model=fit.model,
                degree=fit.degree,
                r2=fit.r2,
                rmse_kohm=fit.rmse,
                dBIC_poly4=float(poly4 - t[criterion].min()),
                formula=fit.label(4),
            )
        )
    return pd.DataFrame(rows)


def _ends(m):
    return (m or (np.nan,))[0], (m or (np.nan, np.nan))[1]


def bounds_table(signs: Mapping, flat: Mapping, bounds: Mapping, mono: Mapping) -> pd.DataFrame:
    """One row per relation: sign, flatness, the slope bounds and the monotonic interval."""
    return pd.DataFrame(
        [
            dict(
                finger=f,
                relation=r,
                sign=signs[(f, r)],
                flat=flat[(f, r)][0],
                flat_p_value=flat[(f, r)][1],
                **bounds[(f, r)],
                monotonic_lo=_ends(mono[(f, r)])[0],
                monotonic_hi=_ends(mono[(f, r)])[1],
            )
            for f, r in bounds
        ]
    )


def decreasing(run: pd.DataFrame) -> bool:
    """dV/dt ≤ 0 along the run (to 1e-9 of V(0))."""
    return bool(run.dV_dt.max() <= 1e-9 * max(run.V.iloc[0], 1e-12))


def lyapunov_table(runs: Mapping, signs: Mapping, bounds: Mapping) -> pd.DataFrame:
    """One row per I-only run: the smallest sign·dΔR/dp of its relation, V(0), max dV/dt, the
    final |e| and whether V decreased all along. Dissertation: §3.1 Eq. (3.4)."""
    rows = []
    for (f, r), run in runs.items():
        b = bounds[(f, r)]
        rows.append(
            dict(
                finger=f,
                relation=r,
                sign=signs[(f, r)],
                slope_min=b["min"] if signs[(f, r)] > 0 else -b["max"],
                V0=run.V.iloc[0],
                max_dV_dt=run.dV_dt.max(),
                final_abs_e=abs(run.e_kohm.iloc[-1]),
                decreasing=decreasing(run),
            )
        )
    return pd.DataFrame(rows)


def gain_table(kbound: Mapping, bounds: Mapping, signs: Mapping) -> pd.DataFrame:
    """One row per relation: the slope bounds, K_max = 2/(h·g_max) and K_max_lower."""
    return pd.DataFrame(
        [
            dict(
                finger=f,
                relation=r,
                sign=signs[(f, r)],
                flat=kbound[(f, r)]["flat"],
                g_min=bounds[(f, r)]["min"],
                g_max=bounds[(f, r)]["max"],
                K_max=kbound[(f, r)]["K_max"],
                K_max_lower=kbound[(f, r)]["K_max_lower"],
            )
            for f, r in bounds
        ]
    )


def demo_gain(bounds: dict, h_s: float, sign: int, what: str) -> tuple[float | None, str]:
    """K_max of one relation for the sampled-I demonstration, or (None, why there is none)."""
    try:
        return lyapunov.max_stable_i_gain(bounds, h_s, sign=sign), ""
    except ValueError as err:
        return None, f"{what}: {err}"


@dataclass
class Realistic:
    """The fits of a second dataset (the realistic finger): per relation its fit, the gain
    bound, and the largest spread between the up and the down branch of its staircase."""

    dataset: str
    rels: dict = field(default_factory=dict)
    choice: dict = field(default_factory=dict)
    gain: dict = field(default_factory=dict)
    hysteresis: dict = field(default_factory=dict)
    table: pd.DataFrame | None = None

    def to_dict(self) -> dict:
        return {
            "dataset": self.dataset,
            "fits": {r: self.choice[r].to_dict() for r in self.choice},
            "sampled_i_gain": self.gain,
            "hysteresis_kohm": self.hysteresis,
        }


def fit_realistic(
    raw_dir: str, *, criterion: str, h_s: float, band_level: float, flat_level: float
) -> Realistic:
    """The same model choice and gain bound on every relation of ``raw_dir`` (its first half
    of samples is the staircase up, the second half down: the hysteresis is max |down − up|).

    Dissertation: beyond the paper (a finger with hysteresis, drift and a flat force sensor).
    """
    data = load_characterization(paths.input_dir(raw_dir, "realistic_raw_dir"))
    out = Realistic(raw_dir, rels={name: (p, y) for _f, name, p, y in relations(data)})
    rows = []
    for name, (p, y) in out.rels.items():
        fit, _ = static.select_model(p, y, criterion=criterion)
        out.choice[name] = fit
        sign = static.sensor_sign(fit)
        g = lyapunov.i_gain_bound(fit, h_s, level=band_level, sign=sign, flat_level=flat_level)
        out.gain[name] = {k: g[k] for k in ("K_max", "K_max_lower", "flat", "flat_p_value", "sign")}
        half = len(p) // 2
        up = pd.Series(y[:half]).groupby(p[:half]).mean()
        down = pd.Series(y[half:]).groupby(p[half:]).mean()
        out.hysteresis[name] = float((down - up).abs().max())
        rows.append(
            {
                "relation": name,
                "model": fit.model,
                "degree": fit.degree,
                "R²": fit.r2,
                "rmse (kΩ)": fit.rmse,
                "sign": sign,
                "flat": g["flat"],
                "K_max": g["K_max"],
                "K_max_lower": g["K_max_lower"],
                "max |down − up| (kΩ)": out.hysteresis[name],
                "formula": fit.label(3),
            }
        )
    out.table = pd.DataFrame(rows)
    return out


def _by_finger(fingers, d: Mapping) -> dict:
    return {f: {r: v for (ff, r), v in d.items() if ff == f} for f in fingers}


def results(
    *,
    raw_dir: str,
    criterion: str,
    choice: Mapping,
    bounds: Mapping,
    mono: Mapping,
    runs: Mapping,
    refs: Mapping,
    K: float,
    kbound: Mapping,
    h_s: float,
    signs: Mapping,
    table: pd.DataFrame,
    recovery: pd.DataFrame,
    realistic: Realistic | None,
    contact: contact_sign.ContactSign,
) -> dict:
    """The contents of ``01_static_fits_lyapunov.json`` (the papermill contract): per finger
    and relation the fits, derivative bounds, monotonic range (``[null, null]`` without one),
    the Lyapunov runs, the sampled-I gain bounds and the sensor sign; the closing and recovery
    tables; the realistic finger when given; the finger's contact sign and the summary."""
    fingers = list(dict.fromkeys(f for f, _ in choice))
    by = lambda d: _by_finger(fingers, d)  # noqa: E731
    out = dict(
        dataset=raw_dir,
        criterion=criterion,
        fits=by({k: fit.to_dict() for k, fit in choice.items()}),
        derivative_bounds=by(bounds),
        monotonic_range_kpa=by({k: list(m) if m else [None, None] for k, m in mono.items()}),
        lyapunov=by(
            {
                k: dict(
                    K=K,
                    dR_ref_kohm=refs[k],
                    max_dV_dt=run.dV_dt.max(),
                    final_abs_e_kohm=abs(run.e_kohm.iloc[-1]),
                    decreasing=decreasing(run),
                )
                for k, run in runs.items()
            }
        ),
        sampled_i_gain=by(
            {
                k: dict(
                    h_s=h_s,
                    **{n: v[n] for n in ("K_max", "K_max_lower", "level", "sign", "flat")},
                    flat_p_value=v["flat_p_value"],
                    K_max_lower_is="2/(h·(upper one-sided confidence bound of the steepest slope))",
                )
                for k, v in kbound.items()
            }
        ),
        sensor_sign=by(signs),
        closing_table=table.to_dict("records"),
        recovery=recovery.to_dict("records"),
    )
    if realistic is not None:
        out["realistic_finger"] = realistic.to_dict()
    out[contact_sign.RESULTS_KEY] = contact.to_json()
    out["summary"] = summary(choice, signs, mono, contact)
    return out


def resolve_contact_sign(setup, rels: Mapping, raw_dir: str) -> contact_sign.ContactSign:
    """The finger's contact sign from the slope of each free curvature relation, against a
    declared ``setup.json`` ``contact_sign`` (a disagreement raises, naming both)."""
    fingers = list(dict.fromkeys(f for f, _ in rels))
    return contact_sign.resolve(
        setup.contact_sign,
        {
            f"01 free-relation slope of {f}": contact_sign.slope_of(
                *rels[(f, "curvature/free")], f"{raw_dir}, finger {f!r}, curvature/free"
            )
            for f in fingers
        },
    )


def summary(choice: Mapping, signs: Mapping, mono: Mapping, sign) -> list[dict]:
    """The answers of notebook 01 for ``summary.md``: the free curvature relation of each
    finger, and the contact sign; each ``{"label", "value", "figure"}``."""
    fingers = list(dict.fromkeys(f for f, _ in choice))
    key = "curvature/free"
    return [
        {
            "label": f"free curvature relation ({f})",
            "value": f"{choice[(f, key)].label(3)}, sign {signs[(f, key)]:+d}, "
            f"monotonic on {mono[(f, key)]} kPa",
            "figure": f"01_fig5_4_fits_{f}.png",
        }
        for f in fingers
    ] + [
        {
            "label": "contact sign",
            "value": f"{sign.sign:+d} ({sign.word} sensor; from {sign.source})",
            "figure": "01_eq5_3_derivatives.png",
        }
    ]


def quality_notes(results: Mapping) -> list[str]:
    """A note per finger whose free curvature relation is poor (R² < 0.95) or nowhere monotonic."""
    notes = []
    for finger, fits in results["fits"].items():
        fr, mono = fits["curvature/free"], results["monotonic_range_kpa"][finger]["curvature/free"]
        if fr["r2"] < 0.95 or mono[0] is None:
            notes.append(
                f"NOTE {finger}: free curvature relation R² = {fr['r2']:.3f}, monotonic range {mono}"
            )
    return notes
