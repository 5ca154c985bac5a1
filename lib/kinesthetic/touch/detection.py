"""Touch detection from the tracking error: the threshold block with set/reset, and thresholds.

The block of Fig. 4.1 / 5.5 / 7.5B: reset to 0 before each movement; set to 1 at the first
sample with |e| > T (Eq. 5.9) — or e > T for the one-sided Eq. (4.10) — and held until the next
reset. Threshold selection follows the dissertation's rule "a value slightly higher than any
error value seen while the finger is in free displacement", with the margin a parameter.
The edge detector of §6.4.4 adds the four-sample debounce of §6.5 and also resets.

The sign of a finger (:mod:`kinesthetic.io.contact_sign`): the dissertation's sensors rise as the
finger curls, so a contact makes e = ref − y positive and |e| > T detects it. For a finger of
either sign the contact test is one-sided in the contact direction, ``sign·e > T``
(``absolute=False, sign=s``; ``sign=+1`` is Eq. 4.10); an excursion ``sign·e < −T`` — the release
transient after a block, the PI unwinding — is an event of its own (:func:`opposite_events`, with
its size), never a contact. Thresholds from free runs are taken, by default, on the dissertation's
|e| distribution: a free-motion excursion of either sign bounds the noise of the other, the
threshold of a falling finger equals that of its rising mirror, and the false-alarm rate of |e| > T
bounds that of the one-sided detector (``absolute=False`` gives the one-sided versions).

Beyond the paper: the false-alarm rate of a threshold estimated from many free runs, per run
(a run alarms if any of its samples crosses T: the latched block fires) and per sample, each
with an exact binomial (Clopper–Pearson) interval from ``scipy.stats.binomtest``; the smallest
threshold whose per-run false-alarm rate on given runs is at most α (α = 0 is the paper's rule
with zero margin; calibrated on m runs, the next run alarms with probability ≤ 1/(m + 1) at α = 0
when runs are exchangeable); and the "look-up table" of §6.4.2/§7.5.2, reference kind → T.

Dissertation: §4.4 Eq. (4.10), §5.3.2 Eq. (5.9), §6.4.2, §7.5.2.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
from scipy.stats import binomtest

from kinesthetic.touch.references import REFERENCE_CLASSES

__all__ = [
    "Excursion",
    "contact_events",
    "opposite_events",
    "EdgeDetector",
    "ThresholdDetector",
    "select_threshold",
    "Rate",
    "FalseAlarm",
    "false_alarm_rate",
    "threshold_at_rate",
    "rate_threshold",
    "threshold_table",
    "lookup_threshold",
    "statistic",
]

DEBOUNCE = 4  #: §6.5: a change is accepted after four consecutive samples


def _sign(sign: int) -> int:
    if sign not in (1, -1):
        raise ValueError(f"sign={sign!r}: expected +1 (rising sensor) or -1 (falling sensor)")
    return int(sign)


def statistic(error, *, absolute: bool = True, sign: int = 1) -> np.ndarray:
    """What a threshold is compared with: |e| (``absolute``, Eq. 5.9) or ``sign·e`` (one-sided in
    the contact direction; ``sign=+1`` is Eq. 4.10).

    Dissertation: §4.4 Eq. (4.10), §5.3.2 Eq. (5.9).
    """
    e = np.asarray(error, dtype=float)
    return np.abs(e) if absolute else _sign(sign) * e


@dataclass(frozen=True)
class Excursion:
    """Samples ``start`` … ``stop − 1`` where the error is beyond T in one direction; ``size`` is
    the largest |e| among them (error unit), ``start_s``/``end_s`` their times when known."""

    start: int
    stop: int
    size: float
    start_s: float | None = None
    end_s: float | None = None

    def to_json(self) -> dict:
        return asdict(self)


def _excursions(x: np.ndarray, threshold: float, t_s) -> list[Excursion]:
    over = np.r_[False, x > threshold, False]
    edges = np.flatnonzero(np.diff(over.astype(int)))
    t = None if t_s is None else np.asarray(t_s, dtype=float)
    return [
        Excursion(
            int(a),
            int(b),
            float(x[a:b].max()),
            None if t is None else float(t[a]),
            None if t is None else float(t[b - 1]),
        )
        for a, b in zip(edges[::2], edges[1::2])
    ]


def contact_events(error, threshold: float, sign: int = 1, t_s=None) -> list[Excursion]:
    """The contacts of a logged error: maximal runs of samples with ``sign·e > T``.

    Args:
        error: e = ref − y per sample (signal unit); threshold: T > 0 (same unit);
        sign: the finger's contact sign (±1, :mod:`kinesthetic.io.contact_sign`); t_s: sample times.

    Dissertation: §5.3.2 Eq. (5.9), §6.4.4 (the contact direction of a finger of either sign).
    """
    return _excursions(statistic(error, absolute=False, sign=sign), float(threshold), t_s)


def opposite_events(error, threshold: float, sign: int = 1, t_s=None) -> list[Excursion]:
    """Excursions of the opposite sign, ``sign·e < −T`` (a release transient, a PI unwinding after a
    block): their own events with their size, never a contact.

    Args: as :func:`contact_events`.

    Dissertation: §5.3.2, §6.4.4 (beyond the paper: the sensor's sign is not assumed).
    """
    return _excursions(statistic(error, absolute=False, sign=-_sign(sign)), float(threshold), t_s)


class ThresholdDetector:
    """Set/reset threshold block on the tracking error e = ref − y.

    Rule per sample: ``touch = latched or crossed`` where crossed is |e| > T (``absolute=True``,
    Eq. 5.9) or sign·e > T (``absolute=False``: one-sided in the contact direction; sign +1 is
    Eq. 4.10, e > T). With ``latch=True`` (the dissertation's
    touch block) the output stays 1 until :meth:`reset`; with ``latch=False`` it follows
    ``crossed`` sample by sample.

    Args:
        threshold: T > 0, in the error's unit (kΩ).
        absolute: compare |e| (True) or the contact-direction error sign·e (False).
        latch: hold the output once set.
        sign: the finger's contact sign, +1 (rising sensor) or −1 (falling), used when not absolute.
    Attributes:
        touch: the current output; ``k_set``: the sample index at which it was first set (or None).

    Dissertation: §4.4 Eq. (4.10), §5.3.2 Eq. (5.9), Fig. 4.1, 5.5, 7.5B.
    """

    def __init__(
        self, threshold: float, *, absolute: bool = True, latch: bool = True, sign: int = 1
    ) -> None:
        threshold = float(threshold)
        if not (math.isfinite(threshold) and threshold > 0):
            raise ValueError(
                f"ThresholdDetector(threshold={threshold!r}): expected a threshold T > 0"
            )
        self.threshold = threshold
        self.absolute = bool(absolute)
        self.latch = bool(latch)
        self.sign = _sign(sign)
        self.reset()

    def reset(self) -> None:
        """Reset the block to 0 (before each movement)."""
        self.touch = False
        self.k_set: int | None = None
        self._k = -1

    def update(self, error: float) -> bool:
        """Enter one sample of the error; return the block's output."""
        self._k += 1
        e = float(error)
        crossed = (abs(e) if self.absolute else self.sign * e) > self.threshold
        if crossed and self.k_set is None:
            self.k_set = self._k
        self.touch = (self.touch or crossed) if self.latch else crossed
        return self.touch


def select_threshold(
    free_errors: Iterable[float],
    margin: float,
    *,
    relative: bool = False,
    absolute: bool = True,
    sign: int = 1,
) -> float:
    """A threshold slightly above the largest free-motion error.

    Args:
        free_errors: tracking errors of free (contact-free) runs, any sign.
        margin: ≥ 0; added to max|e| (absolute, same unit) or, with ``relative``, T = max|e|·(1 + margin).
        absolute, sign: the statistic (:func:`statistic`): |e| by default (the dissertation's rule,
            the same for a finger and its mirror image), or the contact-direction error sign·e.
    Returns:
        T in the error's unit.
    Raises:
        ValueError: no errors, non-finite errors, or a negative margin.

    Dissertation: §4.4 (T = 5 kΩ), §5.3.2 (T = 33 kΩ), §6.4.2, §7.5.2 ("slightly above" the free errors).
    """
    e = statistic(list(free_errors), absolute=absolute, sign=sign)
    if e.size == 0:
        raise ValueError(
            "select_threshold: free_errors is empty; need the errors of free-motion runs"
        )
    if not np.isfinite(e).all():
        raise ValueError("select_threshold: free_errors contains NaN/inf")
    if not (math.isfinite(margin) and margin >= 0):
        raise ValueError(f"select_threshold(margin={margin!r}): expected a margin >= 0")
    top = float(e.max())
    return top * (1.0 + margin) if relative else top + margin


class EdgeDetector:
    """The §6.4.4 edge block with the §6.5 debounce: |e| > T sets it, |e| < T resets it, and a
    change is accepted only after ``debounce`` consecutive samples on the new side. With
    ``absolute=False`` the test is sign·e > T (the contact direction of a finger of sign ``sign``):
    an opposite-sign excursion (a release transient) then neither sets nor holds the block.

    Attributes:
        touch: current output; ``events``: list of (sample index, new state); ``ever_set``.

    Dissertation: §6.4.4 Eq. (6.16)–(6.17), §6.5 (debouncing).
    """

    def __init__(
        self, threshold: float, debounce: int = DEBOUNCE, *, absolute: bool = True, sign: int = 1
    ) -> None:
        if not (math.isfinite(threshold) and threshold > 0):
            raise ValueError(f"EdgeDetector(threshold={threshold!r}): expected T > 0")
        if int(debounce) != debounce or debounce < 1:
            raise ValueError(f"EdgeDetector(debounce={debounce!r}): expected an integer ≥ 1")
        self.threshold, self.debounce = float(threshold), int(debounce)
        self.absolute, self.sign = bool(absolute), _sign(sign)
        self.reset()

    def reset(self) -> None:
        """Back to 0 with no events (before each movement)."""
        self.touch, self.ever_set, self._count, self._k = False, False, 0, -1
        self.events: list[tuple[int, bool]] = []

    def update(self, error: float) -> bool:
        """Enter one sample of the error; return the debounced output."""
        self._k += 1
        e = float(error)
        crossed = (abs(e) if self.absolute else self.sign * e) > self.threshold
        self._count = self._count + 1 if crossed != self.touch else 0
        if self._count >= self.debounce:
            self.touch, self._count = crossed, 0
            self.events.append((self._k, crossed))
            self.ever_set = self.ever_set or crossed
        return self.touch


# --- false-alarm rates and the look-up table (beyond the paper) ---------------------------------
def _runs(
    free_runs: Iterable[Sequence[float]], what: str, absolute: bool = True, sign: int = 1
) -> list[np.ndarray]:
    runs = [statistic(r, absolute=absolute, sign=sign) for r in free_runs]
    if not runs or any(r.size == 0 for r in runs):
        raise ValueError(f"{what}: need at least one free run, each with at least one sample")
    if not all(np.isfinite(r).all() for r in runs):
        raise ValueError(f"{what}: a free run contains NaN/inf")
    return runs


@dataclass(frozen=True)
class Rate:
    """k events out of n trials: ``rate`` = k/n and the exact (Clopper–Pearson) interval [low, high]."""

    k: int
    n: int
    rate: float
    low: float
    high: float


@dataclass(frozen=True)
class FalseAlarm:
    """False-alarm rate of a threshold: ``per_run`` (runs with any |e| > T) and ``per_sample``."""

    threshold: float
    per_run: Rate
    per_sample: Rate


def _rate(k: int, n: int, confidence: float) -> Rate:
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
    return Rate(int(k), int(n), k / n, float(ci.low), float(ci.high))


def false_alarm_rate(
    free_runs: Iterable[Sequence[float]],
    threshold: float,
    *,
    confidence: float = 0.95,
    absolute: bool = True,
    sign: int = 1,
) -> FalseAlarm:
    """False-alarm rate of the block |e| > T (or sign·e > T, ``absolute=False``) on free runs.

    Args:
        free_runs: one error sequence per free run (the samples the block watches), any sign.
        threshold: T > 0 (error unit).
        confidence: level of the Clopper–Pearson intervals, in (0, 1).
        absolute, sign: the statistic (:func:`statistic`); |e| bounds the one-sided rate.
    Returns:
        :class:`FalseAlarm` with per-run and per-sample counts, rates and intervals.
    Raises:
        ValueError: no runs, an empty run, NaN/inf errors, T ≤ 0, or a confidence outside (0, 1).

    Dissertation: §6.4.2, §7.5.2 (the thresholds whose rates this estimates).
    """
    runs = _runs(free_runs, "false_alarm_rate", absolute, sign)
    threshold = float(threshold)
    if not (math.isfinite(threshold) and threshold > 0):
        raise ValueError(f"false_alarm_rate(threshold={threshold!r}): expected T > 0")
    if not 0 < confidence < 1:
        raise ValueError(f"false_alarm_rate(confidence={confidence!r}): expected a level in (0, 1)")
    k_run = sum(bool((r > threshold).any()) for r in runs)
    k_smp = sum(int((r > threshold).sum()) for r in runs)
    n_smp = sum(r.size for r in runs)
    return FalseAlarm(
        threshold, _rate(k_run, len(runs), confidence), _rate(k_smp, n_smp, confidence)
    )


def threshold_at_rate(run_maxima: Sequence[float], alpha: float, confidence: float = 0.95) -> dict:
    """Thresholds for a per-run false-alarm rate α from each free run's largest statistic.

    ``estimate``: the ⌊α·m⌋ + 1-th largest maximum (the rate on these runs is at most α; α = 0:
    the largest, the paper's rule without margin).
    ``bound``: the (j + 1)-th largest, j the largest count with P(Bin(m, α) ≤ j) ≤ 1 − confidence:
    with that confidence the true per-run rate at ``bound`` is at most α. None when m is too
    small for the confidence (then ``runs_needed`` says roughly how many runs would do; None
    for α = 0, which no number of runs bounds).

    Raises:
        ValueError: α outside [0, 1), confidence outside (0, 1), or no runs.

    Dissertation: §6.4.2, §7.5.2 (beyond the paper: a threshold for a chosen false-alarm rate).
    """
    top = np.sort(np.asarray(run_maxima, dtype=float))[::-1]
    m = top.size
    if m == 0 or not 0 <= alpha < 1 or not 0 < confidence < 1:
        raise ValueError(
            f"threshold_at_rate(alpha={alpha!r}, confidence={confidence!r}) on {m} runs: "
            "need runs, alpha in [0, 1) and confidence in (0, 1)"
        )
    estimate = float(top[min(int(math.floor(alpha * m)), m - 1)])
    from scipy import stats

    counts = np.arange(m + 1)
    ok = np.flatnonzero(stats.binom.cdf(counts, m, alpha) <= 1 - confidence)
    bound = float(top[ok[-1]]) if ok.size and ok[-1] < m else None
    needed = (  # zero exceedances allowed
        int(math.ceil(math.log(1 - confidence) / math.log(1 - alpha))) if alpha > 0 else None
    )
    return {
        "alpha": alpha,
        "runs": m,
        "estimate": estimate,
        "bound": bound,
        "confidence": confidence,
        "runs_needed": needed,
    }


def rate_threshold(
    free_runs: Iterable[Sequence[float]],
    alpha: float = 0.0,
    *,
    absolute: bool = True,
    sign: int = 1,
) -> float:
    """The smallest T whose per-run false-alarm rate on ``free_runs`` is at most ``alpha``.

    T is :func:`threshold_at_rate`'s estimate on the per-run maxima of |e| (or of sign·e,
    ``absolute=False``); a run alarms when some |e| > T.

    Raises:
        ValueError: bad runs (see :func:`false_alarm_rate`) or α outside [0, 1).

    Dissertation: §6.4.2, §7.5.2 (beyond the paper: a threshold for a chosen false-alarm rate).
    """
    runs = _runs(free_runs, "rate_threshold", absolute, sign)
    if not 0 <= alpha < 1:
        raise ValueError(f"rate_threshold(alpha={alpha!r}): expected a per-run rate in [0, 1)")
    return threshold_at_rate([float(r.max()) for r in runs], alpha)["estimate"]


def threshold_table(
    free_errors: Mapping[str, Iterable[float]],
    margin: float,
    *,
    relative: bool = False,
    absolute: bool = True,
    sign: int = 1,
) -> dict[str, float]:
    """The look-up table reference kind → T, each T by :func:`select_threshold` on that kind's errors.

    Args:
        free_errors: reference kind (a kind of :mod:`kinesthetic.touch.references`) → its free errors.
        margin, relative, absolute, sign: as in :func:`select_threshold`.
    Raises:
        ValueError: an unknown reference kind, or bad errors/margin.

    Dissertation: §6.4.2, §7.5.2 ("a look up table can be used to apply the threshold that
    corresponds to a desired type of the reference signal").
    """
    table = {}
    for kind, errors in free_errors.items():
        if kind not in REFERENCE_CLASSES:
            raise ValueError(
                f"threshold_table: unknown reference kind {kind!r}; "
                f"expected one of {sorted(REFERENCE_CLASSES)}"
            )
        table[kind] = select_threshold(
            errors, margin, relative=relative, absolute=absolute, sign=sign
        )
    return table


def lookup_threshold(table: Mapping[str, float], kind: str) -> float:
    """T for reference ``kind`` from a look-up table (KeyError naming the kinds it has).

    Dissertation: §6.4.2, §7.5.2 (the look-up table).
    """
    if kind not in table:
        raise KeyError(
            f"lookup_threshold: no threshold for reference kind {kind!r}; the table has {sorted(table)}"
        )
    return float(table[kind])
