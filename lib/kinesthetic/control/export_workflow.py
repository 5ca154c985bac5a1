"""Notebook 05's plumbing after the tuner: which designs are exported as C (every design whose
loop is stable on the model it runs on), the results file, and the re-check of each design
from that file alone (gain and zeros read back, the closed loop rebuilt with python-control).

Dissertation: §6.4.1, §7.5.1 (the controllers), §5.2.3 (the microcontroller).
"""

from __future__ import annotations

from collections.abc import Mapping

import control as ct
import numpy as np

from kinesthetic.control import codegen, plant_forms, tuning_workflow
from kinesthetic.control.controllers import DiscreteController
from kinesthetic.io import contact_sign

__all__ = [
    "Export",
    "export_state",
    "firmware_row",
    "recheck",
    "results",
    "tuned_entries",
    "write_controllers",
]


class Export:
    """Per tuned design: stable on the finger (and on the full model), meets its spec and is
    stable, the operating-point input of a deviation model, the simulation limits in the
    model's deviation units."""

    def __init__(self, tuned: Mapping, checks: Mapping, id_info: Mapping, limits: Mapping):
        self.stable_on_finger = {
            name: bool(res.best.stable and checks.get(name, {"stable": True})["stable"])
            for name, res in tuned.items()
        }
        self.tuned_ok = {
            name: bool(res.best.meets_spec and self.stable_on_finger[name])
            for name, res in tuned.items()
        }
        self.offset_u = {name: id_info.get(name, {}).get("offset_u") or 0.0 for name in tuned}
        self.sim_limits = {
            name: (
                limits[name][0][0] - self.offset_u[name],
                limits[name][0][1] - self.offset_u[name],
            )
            for name in tuned
        }


def export_state(tuned: Mapping, checks: Mapping, id_info: Mapping, limits: Mapping) -> Export:
    """:class:`Export` of a run."""
    return Export(tuned, checks, id_info, limits)


def _spec_text(s) -> str:
    return f"zeta >= {s.zeta_min}, ts < {s.settling_s} s" + (
        f", overshoot <= {s.overshoot_pct} %" if s.overshoot_pct is not None else ""
    )


def write_controllers(
    tuned: Mapping,
    checks: Mapping,
    ex: Export,
    *,
    limits: Mapping,
    specs: Mapping,
    id_info: Mapping,
    models: Mapping,
    full_models: Mapping,
    processed_dir: str,
) -> dict:
    """Write ``dc_<plant>.c`` / ``.h`` for every design stable on the finger: plant → (source,
    header). The header states the achieved ζ, ts, overshoot, ``meets_spec``, the operating
    point and the plant's contact sign."""
    c_files = {}
    for name, res in tuned.items():
        (lo, hi), d, s = limits[name][0], res.best, specs[name]
        if not ex.stable_on_finger[name]:
            continue
        ctrl = DiscreteController.double_integrator(d.gain, d.zeros, d.dt, u_min=lo, u_max=hi)
        note = (
            "; tuned on the reduced model, on the full model: "
            f"{'meets the spec' if checks[name]['meets_spec'] else '; '.join(checks[name]['violations'])}"
            if name in checks
            else ""
        )
        achieved = {
            "zeta_min": d.zeta_min,
            "settling_s": d.settling_s,
            "overshoot_pct": d.overshoot_pct,
            "meets_spec": ex.tuned_ok[name],
            "spec": _spec_text(s),
            "verdict": tuned[name].verdict,
        }
        op = id_info.get(name, {}).get("operating_point") or {}
        rest = (
            f"; rests at p = {ex.offset_u[name]:.4g}, where the model's output is {op['rest_output']:.5g}"
            + (
                f" (notebook 04's intercept {op['value']:.4g} ± {op['std']:.2g})"
                if op.get("estimated")
                else ""
            )
            if op
            else ""
        )
        c_files[name] = codegen.write_c(
            ctrl,
            processed_dir,
            codegen.c_identifier(f"dc_{name}"),
            u0=min(max(ex.offset_u[name], lo), hi),
            description=f"plant {name}: {res.message}{note}{rest}",
            achieved=achieved,
            contact_sign=plant_forms.plant_sign(full_models.get(name, models[name])),
        )
    return c_files


def firmware_row(name: str, fw: Mapping) -> dict:
    """One row of the firmware table from :func:`kinesthetic.control.firmware.measure`."""
    return {
        "plant": name,
        "flash (B)": fw["flash_bytes"],
        "RAM (B)": fw["ram_bytes"],
        "stack (B)": fw["stack_bytes"],
        "cycles min": fw["cycles_min"],
        "cycles max": fw["cycles_max"],
        "share of h (%)": 100 * fw["period_share"],
        "max |Δu| vs Python": fw["max_abs_diff"],
        "relative to range": fw["max_rel_diff"],
        "saturated steps": fw["saturated_steps"],
    }


_REDUCED_ONLY = (
    "structure",
    "gain",
    "zeros",
    "zeta_min",
    "settling_s",
    "overshoot_pct",
    "meets_spec",
)


def tuned_entries(
    tuned: Mapping,
    *,
    models: Mapping,
    specs: Mapping,
    limits: Mapping,
    c_files: Mapping,
    tuned_on: Mapping,
    tune_messages: Mapping,
    margins: Mapping,
    robust: Mapping,
    robust_min: float,
    id_info: Mapping,
    checks: Mapping,
    dissertation: Mapping,
    ex: Export,
) -> dict:
    """``tuned`` of ``05_root_locus_tuning.json``: per plant the design, its spec and what it
    achieves, the C files, limits, margins, robustness, the model and, for a reduced plant, the
    check on the full model and the design tuned on G' alone."""
    out = {}
    for name, res in tuned.items():
        src = c_files.get(name, (None, None))
        G, s, d = models[name], specs[name], res.best
        out[name] = {
            **d.to_dict(),
            "message": res.message,
            "verdict": res.verdict,
            "c_source": src[0].name if src[0] else None,
            "c_header": src[1].name if src[1] else None,
            "pressure_limits": limits[name][0],
            "limits_source": limits[name][1],
            "spec": {
                "zeta_min": s.zeta_min,
                "settling_s": s.settling_s,
                "overshoot_pct": s.overshoot_pct,
            },
            "achieved": {
                "zeta_min": d.zeta_min,
                "settling_s": d.settling_s,
                "overshoot_pct": d.overshoot_pct,
            },
            "tuned_on": tuned_on[name],
            "tuner_messages": tune_messages[name],
            "margins": margins[name],
            "robustness": robust[name].to_dict() if name in robust else None,
            "robust_min": robust_min if name in robust else None,
            "model": id_info.get(name),
            "plant": {"num": np.ravel(G.num[0][0]), "den": np.ravel(G.den[0][0]), "h_s": G.dt},
        }
        out[name]["meets_spec"] = ex.tuned_ok[name]
        if name in checks:  # meets_spec: on the model tuned on AND stable on the full model
            out[name]["violations"] += (
                [] if checks[name]["stable"] else ["unstable on the full model"]
            )
            out[name]["check_full_model"] = checks[name]
            out[name]["full_model_spec_required"] = tuned[name] is not dissertation[name][0]
            r0, c0 = dissertation[name]
            out[name]["design_on_reduced_only"] = {
                **{k: r0.best.to_dict()[k] for k in _REDUCED_ONLY},
                "message": r0.message,
                "check_full_model": c0,
            }
    return out


def results(
    *,
    spec_paper,
    spec: Mapping,
    published_checks: Mapping,
    ch6_zc07: Mapping,
    ch7_stable_gain_ranges,
    tuned_json: Mapping,
    refused: Mapping,
    sim_table,
    aw_table,
    fw_rows: list,
    sign,
    published: list,
    tracked: list,
) -> dict:
    """The contents of ``05_root_locus_tuning.json`` (``tracked``: the plants simulated, whose
    tracking figures the summary names)."""
    out = {
        "spec_published": {"zeta_min": spec_paper.zeta_min, "settling_s": spec_paper.settling_s},
        "spec": spec,
        "published": dict(published_checks),
        "ch6_zc07": dict(ch6_zc07),
        "ch7_stable_gain_ranges": ch7_stable_gain_ranges,
        "tuned": dict(tuned_json),
        "refused": {n: {"verdict": "unusable", "verdict_reasons": r} for n, r in refused.items()},
        "simulation": sim_table.to_dict(orient="records"),
        "antiwindup_comparison": aw_table.to_dict(orient="records"),
        "firmware": fw_rows,
        contact_sign.RESULTS_KEY: sign.to_json(),
        "published_tuned": published,
    }
    figures = {"": "05_root_locus_tuned.png", **{n: f"05_fig6_7_tracking_{n}.png" for n in tracked}}
    out["summary"] = tuning_workflow.summary(tuned_json, figures)
    return out


def recheck(t: Mapping, G, s, G_full=None) -> dict:
    """A design of the results file re-checked from its gain and zeros alone: worst ζ of the
    oscillatory poles, settling time, overshoot and whether it meets ``s`` on the model it was
    tuned on (``meets_on_model``), whether its loop is stable, and — with the full model — its
    largest pole there and whether it is stable there too."""
    D = ct.tf(t["gain"] * np.poly(t["zeros"]), [1, -2, 1], G.dt)
    cl = ct.feedback(D * G, 1)
    p = ct.poles(cl)
    _, zeta, pz = ct.damp(cl, doprint=False)
    osc = (np.abs(pz.imag) > 1e-9) | (pz.real < 0)
    stable = bool(np.abs(p).max() < 1)
    info = (
        ct.step_info(cl, timepts=np.arange(0, 60, G.dt))
        if stable
        else {"SettlingTime": np.nan, "Overshoot": np.nan}
    )
    ok = bool(
        stable
        and np.all(zeta[osc] >= s.zeta_min - 1e-9)
        and info["SettlingTime"] < s.settling_s
        and (s.overshoot_pct is None or info["Overshoot"] <= s.overshoot_pct + 1e-6)
    )
    out = {
        "zeta": float(zeta[osc].min()) if osc.any() else 1.0,
        "ts": float(info["SettlingTime"]),
        "overshoot": float(info["Overshoot"]),
        "meets_on_model": ok,
        "max_pole": float(np.abs(p).max()),
        "stable": stable,
        "ok": ok,
    }
    if G_full is not None:
        p_full = ct.poles(ct.feedback(D * G_full, 1))
        out["stable_full"] = bool(np.abs(p_full).max() < 1)
        out["max_pole_full"] = float(np.abs(p_full).max())
        out["stable"] = stable and out["stable_full"]
        out["ok"] = ok and out["stable"]
    return out
