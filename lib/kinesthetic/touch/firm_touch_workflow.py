"""Notebook 02's plumbing around the firm touch of Ch. 4: the dataset it can run on, the
printed values it simulates, and its closing-table rows (as
:mod:`kinesthetic.touch.detection_workflow` is notebook 03's).

The loops themselves — the root loci, the triangle tracking, the force step, the switch — stay
in the notebook.

Dissertation: §4.4–4.5 (Eq. 4.10–4.15, Fig. 4.8–4.12).
"""

from __future__ import annotations

import pandas as pd

from kinesthetic.ledger import paper, report

__all__ = ["INPUTS", "PRINTED", "closing", "printed", "require_ch4"]

#: the printed Ch. 4 values notebook 02 simulates with (``ch4.<name>``)
PRINTED = (
    "Kc",
    "zc",
    "Kt",
    "zt",
    "p_max_kpa",
    "threshold_kohm",
    "triangle_period_s",
    "contact_start_s",
    "switch_time_s",
)
#: the printed values the simulation was built from (inputs, not checks)
INPUTS = (
    "ch4.curv_free",
    "ch4.force_blocked",
    "ch4.curv_blocked",
    "ch4.p_max_kpa",
    "ch4.Kc",
    "ch4.zc",
    "ch4.Kt",
    "ch4.zt",
    "ch4.triangle_period_s",
    "ch4.threshold_kohm",
    "ch4.contact_start_s",
)


def require_ch4(setup, raw_dir: str) -> None:
    """The notebook simulates the published Ch. 4 SSA (Eq. 4.1–4.3) and reads only the
    curvature peak from the data: raise, naming ``raw_dir``, unless setup.json reproduces ch4."""
    if setup.reproduces != "ch4":
        raise ValueError(
            f"raw_dir={raw_dir!r}: this notebook simulates the published Ch. 4 SSA (Eq. 4.1-4.3) and reads only "
            f"the curvature peak from the data; it runs on a dataset whose setup.json says reproduces 'ch4' "
            f"({setup.path or 'no setup.json'} says {setup.reproduces!r}). Your finger's static map: notebook 01."
        )


def printed() -> dict:
    """name → the printed Ch. 4 value, for :data:`PRINTED`."""
    return {k: paper.value(f"ch4.{k}") for k in PRINTED}


def closing(
    *,
    max_free_error: float,
    t_max_free_error: float,
    threshold_kohm: float,
    switch_time: float,
    blend_s: float,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Notebook 02's closing table — T above every free-motion error (§4.5), the switch time
    (calibrated: the blend time τ is chosen so that it comes out) — and its inputs."""
    rows = [
        report.claim(
            "T above every free-motion tracking error (Fig. 4.8)",
            "ch4.threshold_above_free_errors",
            max_free_error < threshold_kohm,
            evidence="computed",
            note=f"largest |error| of the simulated free triangle tracking (Eqs. 4.1, 4.11): {max_free_error:.2f} kΩ "
            f"at t = {t_max_free_error:.3f} s, against T = {threshold_kohm:g} kΩ",
        ),
        report.check(
            "switch time (s)",
            "ch4.switch_time_s",
            switch_time,
            evidence="calibrated",
            note=f"disturbance blended over τ = {blend_s:g} s (not given; fixed by this number, see the formula)",
        ),
    ]
    return report.closing_table(rows), report.inputs_table(list(INPUTS))
