"""A quality verdict on an identified ARX model: ``ok`` / ``weak`` / ``unusable``, with its reasons.

The checks are those a system-identification engineer makes before handing a model to a
controller design:

=========================== ================================== ====================================
check                       unusable when                      weak when
=========================== ================================== ====================================
stability                   a pole with |z| ≥ 1                –
validation simulation fit   fit < ``fit_unusable_pct`` (0 %)   fit < ``fit_ok_pct`` (70 %), or no
                                                               validation record
excitation of the input     < 2 levels or < ``min_switches``   < ``good_switches`` switches (20)
                            switches (3)
residual whiteness          –                                  Ljung–Box test fails
residual–input independence –                                  cross-correlation test fails
parameter precision         –                                  a parameter with s.e. > |value|
=========================== ================================== ====================================

The verdict is the worst of the checks. Thresholds are arguments; the defaults are this
module's choice (MATLAB has no such verdict).

Dissertation: beyond the paper (§3.3 assumes white residuals; §6.3, §7.4 show one-step fits only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from kinesthetic.ident.residuals import CorrelationTest
from kinesthetic.ident.sysid import ArxModel

__all__ = ["VERDICTS", "Verdict", "assess", "excitation"]

VERDICTS = ("ok", "weak", "unusable")


def excitation(u: ArrayLike, rtol: float = 1e-3) -> dict:
    """Levels and switches of an input record.

    Levels are distinct values after rounding to ``rtol`` × the input's range; a switch is a
    change between consecutive samples larger than that resolution.
    Returns:
        dict levels, switches, range [min, max].
    """
    u = np.asarray(u, dtype=float)
    span = float(np.ptp(u))
    if span == 0:
        return {"levels": 1, "switches": 0, "range": [float(u.min()), float(u.max())]}
    q = np.round((u - u.min()) / (rtol * span))
    return {
        "levels": int(np.unique(q).size),
        "switches": int(np.count_nonzero(np.diff(q))),
        "range": [float(u.min()), float(u.max())],
    }


@dataclass(frozen=True)
class Verdict:
    """The verdict on a model.

    Attributes:
        verdict: ``ok``, ``weak`` or ``unusable``.
        reasons: one sentence per check that lowered the verdict (or, for ``ok``, the passed checks).
        checks: check name → {"value": …, "level": ok|weak|unusable}.
    """

    verdict: str
    reasons: list[str]
    checks: dict[str, dict]

    def to_dict(self) -> dict:
        """JSON form: verdict, verdict_reasons, verdict_checks."""
        return {
            "verdict": self.verdict,
            "verdict_reasons": list(self.reasons),
            "verdict_checks": self.checks,
        }


def assess(
    model: ArxModel,
    u_est: ArrayLike,
    fit_validation_pct: float | None,
    whiteness: CorrelationTest | None,
    cross: CorrelationTest | None,
    *,
    fit_ok_pct: float = 70.0,
    fit_unusable_pct: float = 0.0,
    min_switches: int = 3,
    good_switches: int = 20,
) -> Verdict:
    """Judge an identified model (see the module table).

    Args:
        model: the identified ARX model (m ≥ 1).
        u_est: the estimation record's input.
        fit_validation_pct: free-run fit % on the validation record, None without one.
        whiteness, cross: the residual tests on the estimation record (None: not run).
        fit_ok_pct, fit_unusable_pct, min_switches, good_switches: thresholds.
    Returns:
        :class:`Verdict`.
    """
    checks: dict[str, dict] = {}
    bad: list[tuple[str, str]] = []  # (level, reason)
    good: list[str] = []

    def note(name: str, value, level: str, text: str) -> None:
        checks[name] = {"value": value, "level": level}
        (good.append(text) if level == "ok" else bad.append((level, text)))

    radius = float(np.max(np.abs(np.roots(model.A)))) if model.n else 0.0
    note(
        "stability",
        radius,
        "ok" if radius < 1 else "unusable",
        f"stable: largest pole modulus {radius:.4f}"
        if radius < 1
        else f"unstable model: a pole with |z| = {radius:.4f} ≥ 1",
    )
    if fit_validation_pct is None:
        note(
            "validation_fit",
            None,
            "weak",
            "no validation record: the free-run fit on new data is not checked",
        )
    else:
        f = float(fit_validation_pct)
        level = "unusable" if not f >= fit_unusable_pct else "weak" if f < fit_ok_pct else "ok"
        note(
            "validation_fit",
            f,
            level,
            f"validation simulation fit {f:.1f} % (ok ≥ {fit_ok_pct:g} %, unusable < {fit_unusable_pct:g} %)",
        )
    ex = excitation(u_est)
    if ex["levels"] < 2 or ex["switches"] < min_switches:
        level = "unusable"
    elif ex["switches"] < good_switches:
        level = "weak"
    else:
        level = "ok"
    note(
        "excitation",
        ex,
        level,
        f"input with {ex['levels']} levels and {ex['switches']} switches "
        f"(unusable < {min_switches} switches, weak < {good_switches})",
    )
    if whiteness is not None:
        note(
            "whiteness",
            whiteness.statistic,
            "ok" if whiteness.passed else "weak",
            f"residuals {'white' if whiteness.passed else 'not white'}: Ljung–Box Q = {whiteness.statistic:.1f} "
            f"({'≤' if whiteness.passed else '>'} {whiteness.threshold:.1f})",
        )
    if cross is not None:
        note(
            "independence",
            cross.statistic,
            "ok" if cross.passed else "weak",
            f"residuals {'independent of' if cross.passed else 'correlated with'} the input: S = "
            f"{cross.statistic:.1f} ({'≤' if cross.passed else '>'} {cross.threshold:.1f})",
        )
    names = [f"a{i}" for i in range(1, model.n + 1)] + [
        f"b{j}" for j in range(model.delay, model.delay + model.m)
    ]
    loose = [nm for nm, v, s in zip(names, model.theta, model.param_std) if not s <= abs(v)]
    note(
        "parameters",
        loose,
        "weak" if loose else "ok",
        f"parameters with standard error > |value|: {', '.join(loose)}"
        if loose
        else "every parameter's standard error is below its value",
    )
    levels = [lv for lv, _ in bad]
    verdict = "unusable" if "unusable" in levels else "weak" if levels else "ok"
    reasons = (
        ([t for lv, t in bad if lv == "unusable"] + [t for lv, t in bad if lv == "weak"])
        if bad
        else good
    )
    return Verdict(verdict, reasons, checks)
