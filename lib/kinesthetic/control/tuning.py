"""Root-locus tuning of double-integrator controllers: the search for Kc and the zeros.

The controllers are the dissertation's type-2 structures, Dc(z) = Kc ∏(z − zc)/(z − 1)² with one
zero (Eq. 6.15) or two (Eq. 7.13), in unity feedback with a discrete plant G(z). The dissertation
reads Kc and the zeros off MATLAB's interactive root-locus designer; python-control (like MATLAB)
has no function that returns "the gain and zeros meeting ζ and ts", so the search in
:func:`tune` is written here by hand: batched closed-loop poles over a zero grid × gain grid,
step screens of the candidates by ``scipy.signal.lfilter``, a ranking (:class:`Rank`), a local
refinement, and the re-check of the winners with python-control by
:func:`kinesthetic.control.design_spec.evaluate`. The plant forms are
:mod:`kinesthetic.control.plant_forms`, the specification and a design's measures
:mod:`kinesthetic.control.design_spec`, the root locus as arrays :mod:`kinesthetic.control.root_locus`,
the checks beyond the spec :mod:`kinesthetic.control.design_robustness`.

Dissertation: §6.4.1 (Eq. 6.14–6.15), §7.5.1 (Eq. 7.12–7.14).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np

from kinesthetic.control.design_robustness import Robustness, check_on_full_model, robustness
from kinesthetic.control.design_spec import (
    STRUCTURES,
    Design,
    Rank,
    Spec,
    char_roots,
    evaluate,
    mode_amplitudes,
    oscillatory,
    pole_zetas,
    rank_point,
    record_samples,
    step_screen,
    worst_zeta,
)
from kinesthetic.control.plant_forms import check_plant, loop_polys, plant_polys, plant_sign
from kinesthetic.control.root_locus import default_gains, surely_unstable


# --------------------------------------------------------------------------------------
# the search
# --------------------------------------------------------------------------------------
@dataclass
class TuningResult:
    """Outcome of :func:`tune`.

    ``best`` is the design meeting the spec with the smallest integral of |ramp error| (the
    loop's purpose is ramp tracking; this also penalises slow pole–zero dipoles) — with draws,
    the first such design that holds on ``robust_min`` of them — or, when ``feasible`` is
    False, the closest design: stable whenever any screened point is, and violating the spec
    least in the order of :class:`Rank`. ``verdict`` is "meets the specification" or
    "specification not met" with ``violations``. ``feasible_region`` lists (zeros, Kc_min,
    Kc_max, ts_best) for each screened zero set with at least one screened gain meeting the spec.
    ``full_check`` is :func:`check_on_full_model` of ``best`` when :func:`tune` was given
    ``also_on``; ``robustness`` the :class:`~kinesthetic.control.design_robustness.Robustness` of ``best``
    when it was given draws.
    """

    best: Design
    feasible: bool
    message: str
    spec: Spec
    n_screened: int
    feasible_region: list = field(default_factory=list)
    full_check: dict | None = None
    robustness: Robustness | None = None
    violations: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        """One line: whether the spec is met, and what is missed if not."""
        return (
            "meets the specification"
            if self.feasible
            else "specification not met: " + "; ".join(self.violations)
        )


def _full_shortfall(
    full: ct.TransferFunction, zeros: Sequence[float], gain: float, spec: Spec, negligible: float
) -> float:
    """How far Kc·∏(z − zc)/(z − 1)² misses ``spec`` on ``full`` as :func:`check_on_full_model` judges
    it (ζ of the dominant poles, 2 % settling, overshoot), by numpy/lfilter: 0 when met, inf when
    unstable, else ζ shortfall + relative settling excess + overshoot excess (%/100)."""
    n, d = loop_polys(full, np.asarray(zeros, dtype=float))
    num, den = gain * n, d + gain * n
    p = np.roots(den)
    pmax = float(np.abs(p).max())
    if not pmax < 1.0:
        return math.inf
    dt = float(full.dt)
    amp = mode_amplitudes(p, np.polyval(num, p) / (np.polyval(np.polyder(den), p) * (p - 1.0)))
    sel = oscillatory(p) & (amp >= negligible)
    zdom = float(pole_zetas(p[sel], dt).min()) if sel.any() else 1.0
    ts, os_pct, _ = step_screen(n, d, gain, record_samples(pmax, dt, spec.settling_s), dt)
    if not math.isfinite(ts):
        return math.inf
    short = max(0.0, spec.zeta_min - zdom) + max(0.0, ts - spec.settling_s) / spec.settling_s
    short += 1e-9 if ts >= spec.settling_s else 0.0
    if spec.overshoot_pct is not None:
        short += max(0.0, os_pct - spec.overshoot_pct) / 100.0
    return short


_PENDING = Rank(
    1, math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
)  # clearly unstable, pole modulus not yet computed


class _Screen:
    """The screened points of one search, in insertion order: (zeros, Kc) → :class:`Rank`.

    Points the Schur–Cohn test finds clearly unstable skip the eigenvalues; their pole modulus
    (only needed to rank unstable points against each other) is computed when fewer than
    ``need_stable`` stable points exist."""

    def __init__(
        self,
        plant: ct.TransferFunction,
        spec: Spec,
        also_on: ct.TransferFunction | None,
        negligible: float,
    ) -> None:
        self.plant, self.spec, self.also_on, self.negligible = plant, spec, also_on, negligible
        self.dt = float(plant.dt)
        self.num, self.den = plant_polys(plant)
        self.d = np.convolve(self.den, [1.0, -2.0, 1.0])
        self.samples = record_samples(0.0, self.dt, spec.settling_s)
        self.points: dict[tuple, Rank] = {}
        self.pending: list[tuple[list, np.ndarray]] = []  # (keys, char rows): clearly unstable
        self.n_stable = 0
        self.best_key: tuple | None = None  # best point ranked so far (pending ones excluded)
        self.zero_sets: set[tuple] = set()  # zero sets screened at some gain
        self.meeting: list[tuple] = []  # the points meeting the spec (on both models), in order

    def _n(self, zs: tuple[float, ...]) -> np.ndarray:
        n = np.convolve(self.num, np.poly(np.asarray(zs, dtype=float)))
        return np.concatenate([np.zeros(len(self.d) - len(n)), n])

    def add(self, zsets: Sequence[tuple[float, ...]], ks: np.ndarray) -> None:
        """Screen every zero set of ``zsets`` at every gain of ``ks`` (points already screened are kept)."""
        keys, chars, ns = [], [], []
        kf = [float(k) for k in ks]
        for zs in zsets:
            zt = tuple(float(z) for z in zs)
            if zt in self.zero_sets:
                new = [j for j, k in enumerate(kf) if (zt, k) not in self.points]
                if not new:
                    continue
            else:  # a zero set never screened: every gain is new
                self.zero_sets.add(zt)
                new = list(range(len(kf)))
            n = self._n(zs)
            for j in new:
                keys.append((zt, kf[j]))
                self.points[keys[-1]] = _PENDING  # reserves the insertion position
            k_new = ks if len(new) == len(kf) else ks[new]
            chars.append(self.d[None, :] + k_new[:, None] * n[None, :])
            ns.extend([n] * len(new))
        if not keys:
            return
        char = np.concatenate(chars)
        sure = surely_unstable(char)
        idx = np.flatnonzero(~sure)
        pmax = np.full(len(keys), math.nan)
        zmin = np.full(len(keys), math.nan)
        for lo in range(0, idx.size, 20000):  # bounded memory for the stacked companion matrices
            part = idx[lo : lo + 20000]
            p = char_roots(char[part])
            pmax[part] = np.abs(p).max(axis=1)
            zmin[part] = worst_zeta(p, self.dt)
        spec = self.spec
        pm, zm = pmax[idx], zmin[idx]
        stable = pm < 1.0
        self.n_stable += int(stable.sum())
        # the rank_point of every point without a step screen: unstable, or stable with ζ short
        # (no settling time, overshoot or ramp error: all inf)
        short = spec.zeta_min - zm
        short = np.where(short > 0.0, short, 0.0)  # max(0.0, ·), NaN → 0.0
        os_ex = 0.0 if spec.overshoot_pct is None else math.inf
        inf = math.inf
        ranks = [
            Rank(0, 0.0, z_sh, inf, os_ex, 0.0, inf, inf)
            if st
            else Rank(1, p, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for st, p, z_sh in zip(stable.tolist(), pm.tolist(), short.tolist())
        ]
        for j in np.flatnonzero(stable & (zm >= spec.zeta_min)):  # ζ met: the step screen
            i = idx[j]
            key = keys[i]
            n_s = record_samples(pmax[i], self.dt, spec.settling_s)
            ts, os_, iae = step_screen(ns[i], self.d, key[1], max(n_s, self.samples), self.dt)
            rank = rank_point(True, zmin[i], ts, os_, iae, pmax[i], spec)
            if self.also_on is not None and rank.meets:
                full = _full_shortfall(self.also_on, key[0], key[1], spec, self.negligible)
                rank = rank_point(True, zmin[i], ts, os_, iae, pmax[i], spec, full)
            if rank.meets_both:
                self.meeting.append(key)
            ranks[j] = rank
        for i, rank in zip(idx.tolist(), ranks):
            self.points[keys[i]] = rank
        if ranks:  # the first screened among equal ranks stays the best
            j = min(range(len(ranks)), key=ranks.__getitem__)
            if self.best_key is None or ranks[j] < self.points[self.best_key]:
                self.best_key = keys[idx[j]]
        if sure.any():  # their pole modulus is computed only if resolve needs it
            self.pending.append(([keys[i] for i in np.flatnonzero(sure).tolist()], char[sure]))

    def resolve(self, need_stable: int) -> None:
        """Pole moduli of the clearly unstable points, when fewer than ``need_stable`` points are stable."""
        if self.n_stable >= need_stable or not self.pending:
            return
        keys = [key for block, _ in self.pending for key in block]
        pmax = np.abs(char_roots(np.concatenate([c for _, c in self.pending]))).max(axis=1)
        for key, pm in zip(keys, pmax):
            self.points[key] = Rank(1, float(pm), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.pending.clear()

    def best(self) -> tuple:
        """The best point so far (the first screened among equal ranks)."""
        if self.n_stable == 0:
            self.resolve(1)
            return min(self.points, key=self.points.get)
        return self.best_key

    def ranked(self, n: int) -> list[tuple]:
        """The ``n`` best points, in rank order (ties in screening order, as ``sorted``)."""
        self.resolve(n)
        return heapq.nsmallest(n, self.points, key=self.points.get)


def tune(
    plant: ct.TransferFunction,
    structure: str,
    spec: Spec,
    *,
    zero_range: tuple[float, float] = (-0.5, 0.99),
    n_zeros: int | None = None,
    n_gains: int = 121,
    refine_rounds: int = 3,
    also_on: ct.TransferFunction | None = None,
    negligible: float = 0.01,
    draws: tuple | None = None,
    robust_min: float = 0.95,
) -> TuningResult:
    """Search Kc and the controller zero(s) for a design meeting ``spec``; always answers.

    Method (deterministic, no random numbers):
      1. grid of real zeros: ``n_zeros`` points evenly over ``zero_range`` (for two zeros all
         pairs zc1 ≤ zc2 of the grid);
      2. for every zero set, a log-spaced scan of ``n_gains`` gains over seven decades scaled by
         the plant's high-frequency gain, with the sign of the plant's G(1)
         (:func:`plant_sign`): a negative plant (a falling sensor) is designed on −G with the
         controller negated, Kc·(−G) = (−Kc)·G, so every pole, measure and check below is
         computed on the full G and the returned gain has the plant's sign; closed-loop poles
         of all (zeros, Kc) points at once by batched companion-matrix eigenvalues (points
         that a Schur–Cohn recursion finds clearly unstable skip them), ζ of every oscillatory
         pole from s = ln(z)/h; for the stable points with ζ ≥ ζ_min, step and ramp responses
         by ``scipy.signal.lfilter`` give the 2 % settling time, overshoot and ∫|ramp error| dt;
      3. every screened point gets a :class:`Rank` (stable; ζ shortfall; settling-time excess;
         overshoot excess; with ``also_on``, the shortfall on that full model of the points that
         meet the spec on ``plant``, as :func:`check_on_full_model` counts it; then the smallest
         ∫|ramp error| dt, then settling time): among the designs that meet the spec the best
         tracks a ramp best, otherwise the closest one violates the spec least in that order;
      4. local refinement around the best point: a 5-point grid per zero (± one grid step)
         and per gain (± one gain step, log), halving the steps, ``refine_rounds`` times;
      5. the 25 best points are re-checked with python-control (:func:`evaluate`, and
         :func:`check_on_full_model` with ``also_on``) in rank order, those the screen found
         meeting the spec only (the best point is always re-checked: it is the answer when none
         meets). The first that meets the spec (on both models with ``also_on``) is returned —
         with ``draws``, the first that also meets it on at least ``robust_min`` of the drawn
         plants (:func:`kinesthetic.control.design_robustness.robustness`), else the one meeting it on the
         most draws. If none meets the spec, the best-ranked point is returned with
         ``feasible=False``, its violations and a message saying so: never an exception for an
         unattainable specification.

    Args:
        plant: discrete G(z).
        structure: "one_zero" or "two_zeros".
        spec: the specification; ``spec.settling_s`` must span at least two samples.
        zero_range: interval searched for each controller zero.
        n_zeros: zero grid size (default 150 for one zero, 36 for two).
        n_gains: gains per zero set.
        refine_rounds: refinement rounds (0 for none).
        also_on: optional full model G(z) of which ``plant`` is a reduction (§6.3); the design
            must then meet the spec on it too (tuned on G', checked on G inside the search).
        negligible: mode amplitude below which a full-model pole is not dominant (see
            :func:`check_on_full_model`).
        draws: optional (A draws, B draws[, source]) of the full ARX model, as
            :func:`~kinesthetic.control.design_robustness.arx_draws` returns them.
        robust_min: fraction of the draws on which the chosen design should meet the spec.
    Returns:
        :class:`TuningResult`.
    Raises:
        ValueError: unknown structure, spec not a :class:`Spec`, settling time < 2 samples,
        bad plant (see :func:`check_plant`), ``robust_min`` outside [0, 1].

    Dissertation: §6.4.1, §7.5.1.
    """
    check_plant(plant)
    if structure not in STRUCTURES:
        raise ValueError(f"structure={structure!r}: expected one of {sorted(STRUCTURES)}")
    if not isinstance(spec, Spec):
        raise ValueError(f"spec={spec!r}: expected a kinesthetic.control.design_spec.Spec")
    dt = float(plant.dt)
    if spec.settling_s < 2 * dt:
        raise ValueError(
            f"spec settling_s={spec.settling_s} s is shorter than two samples "
            f"(2·dt = {2 * dt:g} s) of the plant"
        )
    lo_z, hi_z = zero_range
    if not (-1.0 <= lo_z < hi_z <= 1.0):
        raise ValueError(f"zero_range={zero_range!r}: expected lo < hi within [-1, 1]")
    if also_on is not None:
        check_plant(also_on, "also_on (full model)")
        if abs(float(also_on.dt) - dt) > 1e-9 * dt:
            raise ValueError(f"also_on: sample time {also_on.dt} s differs from the plant's {dt} s")
    if not 0.0 <= robust_min <= 1.0:
        raise ValueError(f"robust_min={robust_min!r}: expected a fraction of the draws in [0, 1]")
    source = draws[2] if draws is not None and len(draws) > 2 else ""
    nz = STRUCTURES[structure]
    n_zeros = n_zeros or (150 if nz == 1 else 36)
    grid = np.linspace(lo_z, hi_z, n_zeros)
    zsets = (
        [(z,) for z in grid]
        if nz == 1
        else [(grid[i], grid[j]) for i in range(n_zeros) for j in range(i, n_zeros)]
    )
    gains = plant_sign(plant) * default_gains(plant, n_gains)
    scr = _Screen(plant, spec, also_on, negligible)
    scr.add(zsets, gains)
    n_grid = len(scr.points)

    best_key = scr.best()
    zstep = grid[1] - grid[0]
    kstep = math.log(gains[1] / gains[0])
    for _ in range(refine_rounds):
        zs0, k0 = best_key
        offs = np.linspace(-1.0, 1.0, 5)
        zcands = [np.clip(z + offs * zstep, lo_z, hi_z) for z in zs0]
        ks = k0 * np.exp(offs * kstep)
        if nz == 1:
            scr.add([(z,) for z in zcands[0]], ks)
        else:
            scr.add([(min(z1, z2), max(z1, z2)) for z1 in zcands[0] for z2 in zcands[1]], ks)
        best_key = scr.best()
        zstep, kstep = zstep / 2.0, kstep / 2.0

    region = _region({key: scr.points[key] for key in scr.meeting})
    ranked = scr.ranked(25)
    first = first_chk = None
    robust_pick = (
        None  # (fraction, design, check, robustness) of the most robust design meeting the spec
    )
    for i, (zs, k) in enumerate(ranked):
        if i > 0 and not scr.points[(zs, k)].meets_both:
            continue
        rob = None
        if draws is not None and scr.points[(zs, k)].meets_both:
            rob = robustness(draws[0], draws[1], dt, k, zs, spec, source=source)
            if robust_pick is not None and rob.fraction_meets_spec <= robust_pick[0]:
                continue  # less robust than a design already re-checked
        d = evaluate(plant, k, zs, spec)
        chk = (
            None
            if also_on is None
            else check_on_full_model(also_on, k, zs, spec, tuned_on=plant, negligible=negligible)
        )
        if first is None:
            first, first_chk = d, chk
        if not (d.meets_spec and (chk is None or chk["meets_spec"])):
            continue
        if rob is not None and rob.fraction_meets_spec < robust_min:
            robust_pick = (rob.fraction_meets_spec, d, chk, rob)
            continue
        return TuningResult(
            d,
            True,
            _met_message(structure, d, spec, chk, rob, robust_min),
            spec,
            len(scr.points),
            region,
            chk,
            rob,
        )
    if robust_pick is not None:
        _, d, chk, rob = robust_pick
        msg = _met_message(structure, d, spec, chk, rob, robust_min)
        msg += f"; no design among the {len(ranked)} best holds on {robust_min:.0%} of the draws: kept the most robust"
        return TuningResult(d, True, msg, spec, len(scr.points), region, chk, rob)
    where = "" if also_on is None else " on both the model and the full model"
    viol = list(first.violations) + (
        []
        if first_chk is None or first_chk["meets_spec"]
        else [f"full model: {v}" for v in first_chk["violations"]]
    )
    msg = (
        f"no design of the structure {structure} meets the specification{where} (zeta >= {spec.zeta_min}, "
        f"ts < {spec.settling_s} s"
        + (f", overshoot <= {spec.overshoot_pct} %" if spec.overshoot_pct is not None else "")
        + f") on the {n_grid} grid points searched; closest: Kc = {first.gain:.5g}, zeros = "
        f"{np.round(first.zeros, 4).tolist()}, violating: {'; '.join(viol)}"
    )
    rob = (
        None
        if draws is None
        else robustness(draws[0], draws[1], dt, first.gain, first.zeros, spec, source=source)
    )
    return TuningResult(
        first, False, msg, spec, len(scr.points), region, first_chk, rob, tuple(viol)
    )


def _met_message(
    structure: str,
    d: Design,
    spec: Spec,
    chk: dict | None,
    rob: Robustness | None,
    robust_min: float,
) -> str:
    msg = (
        f"{structure}: Kc = {d.gain:.5g}, zeros = {np.round(d.zeros, 4).tolist()} meets "
        f"zeta >= {spec.zeta_min} (worst {d.zeta_min:.3f}), ts = {d.settling_s:.3g} s "
        f"< {spec.settling_s} s, overshoot {d.overshoot_pct:.3g} %"
    )
    if chk is not None:
        msg += (
            f"; on the full model too (dominant zeta {chk['zeta_dominant']:.3f}, "
            f"ts = {chk['settling_s']:.3g} s)"
        )
    if rob is not None:
        msg += (
            f"; on {rob.fraction_meets_spec:.0%} of {rob.n_draws} drawn plants (rule: the first of the best-ranked "
            f"designs meeting the spec on >= {robust_min:.0%})"
        )
    return msg


def _region(points: Mapping[tuple, Rank]) -> list:
    """Per zero set: (zeros, smallest and largest screened Kc meeting the spec — on both models with
    ``also_on`` — and the shortest ts)."""
    acc: dict[tuple, list] = {}
    for (zs, k), r in points.items():
        if r.unstable == 0 and r.meets_both and math.isfinite(r.settling_s):
            a = acc.setdefault(zs, [k, k, r.settling_s])
            a[0], a[1], a[2] = min(a[0], k), max(a[1], k), min(a[2], r.settling_s)
    return [(list(zs), v[0], v[1], v[2]) for zs, v in sorted(acc.items())]


def tune_structures(
    plant: ct.TransferFunction, structures: Sequence[str], spec: Spec, **kwargs
) -> tuple[TuningResult, list[str]]:
    """:func:`tune` with each structure in turn: the first result that meets ``spec``, else the
    closest of all (smallest :class:`Rank` of its re-checked design). Returns it with the
    messages of every structure tried. ``kwargs`` go to :func:`tune`.
    """
    if not structures:
        raise ValueError("structures: expected at least one of " + ", ".join(sorted(STRUCTURES)))
    results, messages = [], []
    for structure in structures:
        res = tune(plant, structure, spec, **kwargs)
        messages.append(res.message)
        if res.feasible:
            return res, messages
        results.append(res)

    def rank(r: TuningResult) -> Rank:
        d = r.best
        return rank_point(
            d.stable, d.zeta_min, d.settling_s, d.overshoot_pct, d.ramp_iae, d.max_abs_pole, spec
        )

    return min(results, key=rank), messages
