"""The plants notebook 05 tunes, each with its specification, command limits and where they come
from: the published models the run asks for, the further plants of the parameter ``plants``,
every model notebook 04 identified (its reduction G' to tune on and its full G to check on,
refused when notebook 04 judged it unusable, with plants drawn from its covariance), notebook
04's unrounded reduction of the Ch. 6 model, and the finger's contact sign.

Dissertation: §6.3–6.4.1 (identify, reduce, tune on G', run on G), §7.5.1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from kinesthetic import paths
from kinesthetic.control import design_robustness, design_spec, plant_forms
from kinesthetic.io import contact_sign
from kinesthetic.io.results import read_results
from kinesthetic.ledger import paper

__all__ = ["PlantSet", "published_models", "gather", "read_identification"]


def published_models() -> dict:
    """G'(z) of Eq. (6.13) and G(z) of Eq. (7.10)–(7.11), as printed."""
    gain = paper.value("ch6.reduced_gain")
    return {
        "ch6": plant_forms.discrete_plant(
            [gain, -gain * paper.value("ch6.reduced_zero")],
            paper.value("ch6.reduced_den"),
            paper.value("ch6.h_s"),
            name="Eq. (6.13)",
        ),
        "ch7": plant_forms.arx_plant(
            paper.value("ch7.A"),
            paper.value("ch7.B"),
            paper.value("ch7.h_s"),
            name="Eq. (7.10)-(7.11)",
        ),
    }


def read_identification(processed_dir: str, stem: str, raw_dir: str) -> dict | None:
    """Notebook 04's results ``stem`` in ``processed_dir`` (None when ``stem`` is "").

    Raises:
        FileNotFoundError: naming ``identification_stem`` when the file does not exist (no
            quiet fallback to the published plants).
    """
    if not stem:
        return None
    path = paths.resolve(processed_dir) / f"{stem}.json"
    if not path.is_file():
        raise FileNotFoundError(
            f"parameter identification_stem={stem!r}: "
            f"notebook 04's results file {path} does not exist; "
            f"run notebooks/04_arx_identification.ipynb on {raw_dir} with this processed_dir first, "
            f"or pass identification_stem '' to tune only the published plants"
        )
    return read_results(processed_dir, stem)


@dataclass
class PlantSet:
    """name → plant to tune (``models``), its spec, (limits, their source); the full models
    of reduced plants and the pairs removed; the parameter draws; the refused models with the
    reasons; what notebook 04 says of each identified model (``id_info``); notebook 04's
    results (``ident``) and the contact sign."""

    models: dict = field(default_factory=dict)
    specs: dict = field(default_factory=dict)
    limits: dict = field(default_factory=dict)
    full_models: dict = field(default_factory=dict)
    removed_pairs: dict = field(default_factory=dict)
    draws: dict = field(default_factory=dict)
    refused: dict = field(default_factory=dict)
    id_info: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    ident: dict | None = None
    sign: contact_sign.ContactSign | None = None

    def lines(self) -> list[str]:
        """One line per plant: h, poles, zeros, G(1), spec, limits, robustness, reduction."""
        out = []
        for name, G in self.models.items():
            s = self.specs[name]
            line = (
                f"{name:>12}: h = {G.dt:.4g} s, poles {np.round(ct.poles(G), 4)}, "
                f"zeros {np.round(ct.zeros(G), 4)}, G(1) = {ct.dcgain(G):.4g}; "
                f"spec zeta >= {s.zeta_min}, ts < {s.settling_s} s"
            )
            if s.overshoot_pct is not None:
                line += f", overshoot <= {s.overshoot_pct} %"
            line += f"; limits {self.limits[name][0]} ({self.limits[name][1]})"
            if name in self.draws:
                line += f"; robustness from {self.draws[name][2]}"
            if name in self.full_models:
                order = len(ct.poles(self.full_models[name]))
                line += f"  [reduced from order {order}: tuned on G', checked on G]"
            out.append(line)
        return out


def _identified(out: PlantSet, ident, stem, setup, raw_dir, spec_user, robust_draws, rng) -> None:
    for exp, m in (ident or {}).get("models", {}).items():
        name, where = f"id_{exp}", f"{stem}.json models[{exp!r}]"
        if m.get("verdict") == "unusable":
            out.refused[name] = list(m.get("verdict_reasons", []))
            out.notes.append(
                f"{name}: REFUSED, notebook 04's verdict on this model is 'unusable' "
                f"({'; '.join(out.refused[name]) or 'no reason given'}); no controller is designed for it"
            )
            continue
        G_id = plant_forms.arx_plant(m["A"], m["B"], m["dt_s"], name=where)
        if m.get("reduced"):
            out.models[name] = plant_forms.discrete_plant(
                m["reduced"]["num"], m["reduced"]["den"], m["dt_s"], name=f"{where}.reduced"
            )
            out.full_models[name], out.removed_pairs[name] = G_id, m["reduced"]["removed"]
        else:
            out.models[name] = G_id
        out.specs[name] = spec_user
        if setup.actuator_limits is not None:
            out.limits[name] = (
                list(setup.actuator_limits),
                f"{raw_dir}/setup.json actuator limits",
            )
        elif "input_range" in m:
            out.limits[name] = (
                [min(0.0, m["input_range"][0]), m["input_range"][1]],
                "fallback: notebook 04's identification input range (setup.json declares no actuator)",
            )
        else:
            out.limits[name] = (
                [0.0, 50.0],
                "fallback: 0-50 (neither setup.json nor notebook 04 gives a range)",
            )
        if robust_draws > 0 and ("param_cov" in m or "param_std" in m):
            out.draws[name] = design_robustness.arx_draws(
                m["A"],
                m["B"],
                cov=m.get("param_cov"),
                std=None if "param_cov" in m else m["param_std"],
                nk=m.get("nk"),
                n_draws=robust_draws,
                rng=rng,
                name=where,
            )
        out.id_info[name] = {
            "verdict": m.get("verdict"),
            "verdict_reasons": m.get("verdict_reasons", []),
            "nk": m.get("nk"),
            "offset_u": (m.get("offsets") or {}).get("u", 0.0),
            "operating_point": m.get("intercept"),
            "uncertainty": out.draws[name][2] if name in out.draws else None,
        }


def gather(
    *,
    published: list,
    plants: dict,
    spec_paper: design_spec.Spec,
    spec_user: design_spec.Spec,
    pressure_limits: dict,
    setup,
    raw_dir: str,
    processed_dir: str,
    identification_stem: str,
    robust_draws: int,
    seed: int,
) -> PlantSet:
    """The :class:`PlantSet` of a run (the draws use ``numpy.random.default_rng(seed)``)."""
    pub = published_models()
    out = PlantSet()
    for name in published:
        out.models[name], out.specs[name] = pub[name], spec_paper
        out.limits[name] = (pressure_limits.get(name, [0.0, 50.0]), "parameter pressure_limits")
    for name, p in plants.items():
        out.models[name] = plant_forms.plant_from_dict(p, name=f"parameter plants[{name!r}]")
        out.specs[name], out.limits[name] = (
            spec_user,
            (pressure_limits.get(name, [0.0, 50.0]), "parameter pressure_limits (default 0-50)"),
        )
    ident = read_identification(processed_dir, identification_stem, raw_dir)
    rng = np.random.default_rng(seed)
    _identified(out, ident, identification_stem, setup, raw_dir, spec_user, robust_draws, rng)
    if (ident or {}).get("paper_reduction") and published:  # a published plant: only when asked
        red = ident["paper_reduction"]
        out.models["ch6_reduction_04"] = plant_forms.discrete_plant(
            red["num"], red["den"], red["dt_s"], name=f"{identification_stem}.json paper_reduction"
        )
        out.full_models["ch6_reduction_04"] = plant_forms.arx_plant(
            paper.value("ch6.A"), paper.value("ch6.B"), red["dt_s"], name="Eq. (6.11)"
        )
        out.removed_pairs["ch6_reduction_04"] = red["removed"]
        out.specs["ch6_reduction_04"], out.limits["ch6_reduction_04"] = (
            spec_paper,
            (pressure_limits.get("ch6_reduction_04", [0.0, 2.0]), "parameter pressure_limits"),
        )
    results01 = paths.resolve(processed_dir) / "01_static_fits_lyapunov.json"
    out.ident = ident
    out.sign = contact_sign.from_chain(
        setup.contact_sign,
        {
            "04_arx_identification": ident,
            "01_static_fits_lyapunov": read_results(processed_dir, "01_static_fits_lyapunov")
            if results01.is_file()
            else None,
        },
        # the finger's identified models; the published plants only when there is none
        fallback={
            f"G(1) of {name}": plant_forms.plant_sign(G)
            for name, G in out.models.items()
            if name in out.id_info or not out.id_info
        },
    )
    return out
