"""Notebook 08's scans: what a dataset of raster scans holds (Ch. 6, or a finger of your own, and
the §7.6 scans), the passes and their pattern, the gridding check, why a map stays in the base frame,
and the small helpers of its figures (as :mod:`kinesthetic.touch.detection_workflow` is notebook
03's). The scoring is :mod:`kinesthetic.touch.map_scoring`, the results file and the your-finger
summary :mod:`kinesthetic.touch.map_results`.

The computations the notebook shows — the gridding by hand, the threshold and connected
components, IoU and edge errors against the scene truth, the contact point from the kinematics —
stay in the notebook, on the functions of :mod:`kinesthetic.touch.mapping` and
:mod:`kinesthetic.touch.kinematics`.

Dissertation: §6.5 (Fig. 6.13), §7.6 (Fig. 7.9G–I).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from kinesthetic import paths
from kinesthetic.io import DataError, contact_sign, load_runs, load_setup, units
from kinesthetic.io.results import read_results
from kinesthetic.touch import contact_tasks as ctk
from kinesthetic.touch import mapping

__all__ = [
    "Scans",
    "load",
    "ch7_selection",
    "load_ch7",
    "scene_passes",
    "flag_agreement",
    "pattern_row",
    "pattern_table",
    "gridding_line",
    "world_reason",
    "outline",
    "figure_prefix",
]

#: the Fig. 6.13 panel of each shipped scene (titles of a reproduction)
FIG_6_13 = {"boxes_table": "b", "valve_wheel": "d"}


@dataclass(frozen=True)
class Scans:
    """A dataset of raster scans as notebook 08 reads it.

    Attributes:
        raw_dir: the folder; runs, setup: :func:`kinesthetic.io.load_runs`, :func:`load_setup`;
        raster: the runs_meta rows with ``task == raster``; scenes: their scenes, in file order;
        truth: scene → its setup.json truth (the scenes that can be scored); scored: those scenes;
        unit: the signal unit; threshold, threshold_source: the map threshold and where it came
        from; sign: the contact sign; reproduction: setup.json reproduces ``chapter``.
    """

    raw_dir: str
    runs: object
    setup: object
    raster: pd.DataFrame
    scenes: list
    truth: dict
    scored: list
    unit: str
    threshold: float
    threshold_source: str
    sign: contact_sign.ContactSign
    reproduction: bool

    def mode(self) -> str:
        """The line that says the mode, the sign, the threshold and the scored scenes."""
        s, unscored = self.setup, [sc for sc in self.scenes if sc not in self.truth]
        return (
            f"mode: {'reproduction of ' + s.reproduces if s.reproduces else 'your finger'}; "
            f"contact sign {self.sign.sign:+d} (a {self.sign.word} sensor, from {self.sign.source}); "
            f"map threshold {self.threshold:g} {self.unit} ({self.threshold_source}); "
            f"scenes scored against setup.json truth: {self.scored or 'none'}"
            + (f"; not scored (no truth): {unscored}" if unscored else "")
        )

    def table(self) -> pd.DataFrame:
        """Per scene: the number of passes and the first reference kind and threshold."""
        cols = [c for c in ("reference_kind", "threshold") if c in self.raster]
        return self.raster.groupby("scene")[cols].agg(["count", "first"])


def _raster(runs, parameter: str, raw_dir: str) -> pd.DataFrame:
    """The raster runs of a dataset (DataError naming the parameter when it has none)."""
    if "scene" not in runs.meta.columns or not {"x_m", "y_m"} <= set(runs.samples.columns):
        raise DataError(
            f"{parameter}={raw_dir!r}: mapping needs a 'scene' column in runs_meta.csv and base "
            "positions x_m, y_m in runs.csv"
        )
    raster = runs.meta[runs.meta["task"] == "raster"]
    if raster.empty:
        raise DataError(f"{parameter}={raw_dir!r}: runs_meta.csv has no run with task == 'raster'")
    return raster


def load(raw_dir: str, processed_dir: str, map_threshold: float) -> Scans:
    """The Ch. 6 (or your finger's) scans of ``raw_dir``: the map threshold is the parameter
    when > 0, else the first pass's runs_meta threshold, setup.json ``thresholds`` for its
    reference kind, or notebook 06's table; the contact sign from setup.json, 04/01 or the
    on-board controller's sign read off the logs.

    Raises:
        DataError: no scene column, no base positions, or no raster run (naming ``raw_dir``).
    """
    runs, setup = load_runs(paths.input_dir(raw_dir)), load_setup(raw_dir)
    unit = units.signal_unit(setup, "signal unit")
    raster = _raster(runs, "raw_dir", raw_dir)
    scenes = list(dict.fromkeys(raster["scene"]))
    truth = {sc: setup.scene(sc) for sc in scenes if sc in setup.scenes}
    table06 = (read_results(processed_dir, "06_error_distributions_thresholds") or {}).get(
        "threshold"
    )
    T, source = ctk.detection_threshold(
        runs.meta, raster.index[0], setup.thresholds, table06, map_threshold
    )
    slopes = ctk.controller_samples(runs, list(raster.index), dict.fromkeys(raster.index, T))
    sign = contact_sign.for_dataset(setup, processed_dir, {ctk.SIGN_SOURCE: slopes})
    return Scans(
        raw_dir=raw_dir,
        runs=runs,
        setup=setup,
        raster=raster,
        scenes=scenes,
        truth=truth,
        scored=[sc for sc in scenes if sc in truth],
        unit=unit,
        threshold=T,
        threshold_source=source,
        sign=sign,
        reproduction=setup.reproduces == "ch6",
    )


def ch7_selection(ch7_raw_dir: str) -> tuple[bool, str, object]:
    """Whether the §7.6 section runs on ``ch7_raw_dir``, why not, and its setup (None without a
    folder): it reproduces §7.6 on the shipped scans (setup.json ``reproduces: ch7``); a finger's
    own scans go to ``raw_dir``."""
    if not ch7_raw_dir:
        return (
            False,
            "no ch7_raw_dir (auto follows a shipped raw_dir only): §7.6 not reproduced",
            None,
        )
    setup = load_setup(ch7_raw_dir)
    if setup.reproduces == "ch7":
        return True, "", setup
    return (
        False,
        f"ch7_raw_dir={ch7_raw_dir!r} does not declare reproduces 'ch7' in its setup.json: this "
        "section reproduces §7.6 on the shipped scans; a finger's own scans go to raw_dir (any "
        "unit, truth optional)",
        setup,
    )


def load_ch7(ch7_raw_dir: str, processed_dir: str, ch7_map_threshold: float) -> Scans:
    """The §7.6 scans: every scene must have its truth in setup.json (the section scores them);
    the map threshold is the parameter when > 0, else the first pass's on-board T.

    Raises:
        DataError: no scene column, base positions or raster run, or a scene without truth.
    """
    runs, setup = (
        load_runs(paths.input_dir(ch7_raw_dir, parameter="ch7_raw_dir")),
        load_setup(ch7_raw_dir),
    )
    raster = _raster(runs, "ch7_raw_dir", ch7_raw_dir)
    scenes = list(dict.fromkeys(raster["scene"]))
    missing = [sc for sc in scenes if sc not in setup.scenes]
    if missing:
        raise DataError(
            f"ch7_raw_dir={ch7_raw_dir!r}: the Ch. 7 section scores the scans; setup.json has no "
            f"truth for {missing}"
        )
    T_run = {n: ctk.detection_threshold(runs.meta, n, setup.thresholds)[0] for n in raster.index}
    sign = contact_sign.for_dataset(
        setup, processed_dir, {ctk.SIGN_SOURCE: ctk.controller_samples(runs, list(T_run), T_run)}
    )
    T, source = (
        (ch7_map_threshold, "parameter")
        if ch7_map_threshold
        else (ctk.run_threshold(runs.meta, raster.index[0], setup.thresholds), "on-board T")
    )
    return Scans(
        raw_dir=ch7_raw_dir,
        runs=runs,
        setup=setup,
        raster=raster,
        scenes=scenes,
        truth={sc: setup.scene(sc) for sc in scenes},
        scored=scenes,
        unit="kΩ",
        threshold=T,
        threshold_source=source,
        sign=sign,
        reproduction=True,
    )


def scene_passes(scans: Scans, settle_s: float) -> dict[str, pd.DataFrame]:
    """Scene → its raster samples from ``settle_s`` on, with ``contact_error`` = sign · e."""
    s = scans.runs.samples
    return {
        sc: s[
            s["run"].isin(scans.runs.select(task="raster", scene=sc)) & (s["t_s"] >= settle_s)
        ].assign(contact_error=lambda d: scans.sign.sign * d["error"])
        for sc in scans.scenes
    }


def flag_agreement(scans: Scans, threshold: float) -> tuple[dict, list, str]:
    """The §6.5 block replayed offline on every pass (sign · e > T, the debounce in logged
    samples) against the on-board flag: (pass → agreement, the passes that disagree, the line
    that says so); ({}, [], why) when no flag is logged."""
    runs, setup = scans.runs, scans.setup
    samples = runs.samples[runs.samples["run"].isin(scans.raster.index)]
    agreement = {
        n: ctk.flag_agreement(
            ctk.contact_block(
                g["error"], threshold, scans.sign.sign, ctk.log_debounce(g["t_s"], setup.h_s)
            ),
            g["touch"],
            g["t_s"],
        )
        for n, g in samples.groupby("run")
        if runs.has_touch_flag
    }
    bad = [n for n, a in agreement.items() if not a["agree"]]
    if not agreement:
        return (
            agreement,
            bad,
            "no on-board touch flag in the log: the map stands on the offline detection alone",
        )
    named = f" ({', '.join(bad[:8])}{' …' if len(bad) > 8 else ''})" if bad else ""
    share = np.mean([a["sample_fraction"] for a in agreement.values()])
    return (
        agreement,
        bad,
        f"offline block = on-board touch on {share:.1%} of the samples; passes whose events "
        f"differ by more than one sample period: {len(bad)} of {len(agreement)}{named}",
    )


def pattern_row(d: pd.DataFrame, moving: bool = False) -> dict:
    """What the logs say about a scene's passes: their number and step (from the logged base
    positions), extent, base height and speed — Ch. 6: the 90th percentile of the speed along
    a pass (its cruise); ``moving`` (Ch. 7): the median while the base moves forward."""
    ys, step = mapping.pass_positions(d["y_m"])
    same = d["run"] == d["run"].shift()
    v = (d["x_m"].diff() / d["t_s"].diff())[same & (d["x_m"].diff() > 0) if moving else same]
    return {
        "passes": len(ys),
        "step_m": step,
        "y_first_m": ys[0],
        "y_last_m": ys[-1],
        "x_start_m": d["x_m"].min(),
        "x_end_m": d["x_m"].max(),
        "base_z_m": d["z_m"].median() if "z_m" in d else np.nan,
        "cruise_speed_m_s": v.median() if moving else v.quantile(0.9),
    }


def pattern_table(passes: Mapping, scans7: Scans | None = None) -> pd.DataFrame:
    """:func:`pattern_row` per scene; for the §7.6 scans (``scans7``) the speed while moving and
    each scene's on-board threshold (``threshold_kohm``)."""
    rows = {}
    for sc, d in passes.items():
        rows[sc] = pattern_row(d, moving=scans7 is not None)
        if scans7 is not None:
            first = scans7.raster[scans7.raster["scene"] == sc].index[0]
            rows[sc]["threshold_kohm"] = ctk.run_threshold(
                scans7.runs.meta, first, scans7.setup.thresholds
            )
    return pd.DataFrame(rows).T


def gridding_line(by_hand: np.ndarray, emap: mapping.ErrorMap, strict: bool) -> str:
    """Whether the gridding by hand equals :func:`mapping.grid_map`, in one line.

    Raises:
        ValueError: ``strict`` (a reproduction: no sample lies on a cell edge) and they differ.
    """
    agree = by_hand.shape == emap.values.shape and np.allclose(
        by_hand, emap.values, rtol=1e-12, atol=1e-12, equal_nan=True
    )
    if strict and not agree:
        raise ValueError("the gridding by hand differs from mapping.grid_map on the shipped scans")
    why = " (samples that lie exactly on cell edges are binned differently; the library's map is used)"
    return f"gridding by hand = mapping.grid_map: {agree}" + ("" if agree else why)


def world_reason(scans: Scans) -> str | None:
    """Why the maps stay in the base frame (None: setup.json declares the kinematics and the
    logs the base height)."""
    if scans.setup.kinematics is None:
        return (
            f"raw_dir={scans.raw_dir!r}: setup.json declares no 'kinematics' (finger length, "
            "curvature per unit of the reading, mount), so where the finger touched is unknown: "
            "the maps stay in the base frame"
            + (", registered by the searched shift" if scans.scored else "")
        )
    if "z_m" not in scans.runs.samples.columns:
        return (
            f"raw_dir={scans.raw_dir!r}: setup.json declares 'kinematics' but runs.csv has no base "
            "height z_m: the maps stay in the base frame"
        )
    return None


def outline(ax, components: pd.DataFrame, style: str, lw: float) -> None:
    """Draw each component's bounding box."""
    for _, c in components.iterrows():
        ax.plot(
            [c.x0_m, c.x1_m, c.x1_m, c.x0_m, c.x0_m],
            [c.y0_m, c.y0_m, c.y1_m, c.y1_m, c.y0_m],
            style,
            lw=lw,
        )


def figure_prefix(scene: str, reproduction: bool) -> str:
    """The dissertation's figure number before a map's title, on a reproduction."""
    return f"Fig. 6.13{FIG_6_13.get(scene, '')} — " if reproduction else ""
