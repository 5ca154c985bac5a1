"""Notebook 05's workflow around the tuner: which published plants a run tunes, and its answers
for the run summary (as :mod:`kinesthetic.ident.arx_workflow` is notebook 04's).

Dissertation: §6.4.1, §7.5.1.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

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
