"""Contact-task analysis: detections and edges read off a closed-loop log, against a scene's truth.

One idea: turn the detector output of a run (the ``touch`` column) into events — detection
times, edge positions of the end effector — and compare them with the true geometry.

- :func:`transitions` / :func:`detection_times`: rising (contact) and falling (release) samples
  of a boolean signal (firm touch §6.4.3 and §7.5.3; tap counting §6.5).
- :func:`replay_edges`: the §6.4.4 edge block with the §6.5 four-sample debounce run offline on
  a logged error (:class:`kinesthetic.touch.detection.EdgeDetector`), to check a log or try another T.
- :func:`edge_events`: the debounced edges of a drag as end-effector positions
  ("front" = Eq. (6.16) holds from here on, "back" = Eq. (6.17) holds from here on).
- :func:`true_edges`: the objects' front/back edges along the drag direction from a scene.
- :func:`edge_event_errors`: pair the i-th front/back event with the i-th object and give the
  error in mm, after removing the base-to-contact reach (the finger trails the base, §6.5).
- :func:`reach_from`: that reach, read from one reference object (a calibration: the log holds
  the base position, not the contact point).
- :func:`detected_blocks`: the front/back events of a run paired into the objects the finger
  found (positions, times, mean error while set) — what a drag tells without any truth.
- :func:`run_threshold` / :func:`run_scene`: a run's on-board threshold and its scene's truth,
  from runs_meta and the dataset's setup.json (None when the setup holds no truth).

Either sign (any finger): the offline detection works on the *contact-direction error*
``sign · e`` (:mod:`kinesthetic.io.contact_sign`), positive in contact for a rising or a falling sensor.

- :func:`controller_samples`: what gives the sign from closed-loop logs alone (Δp on e while tracking).
- :func:`detection_threshold`: the offline threshold of a run's reference kind and its source.
- :func:`contact_block` / :func:`with_detection`: the §6.5 debounced block on ``sign · e > T``
  (and on ``−sign · e > T``: the opposite-sign excursions, release transients and windup).
- :func:`opposite_events`: those excursions as events with their size, never contacts.
- :func:`flag_agreement`: the offline block against a log's on-board ``touch`` flag.

Written by hand: no library pairs detector events with object edges.

Dissertation: §6.4.3–6.5 (Eq. 6.16–6.17, Fig. 6.11, 6.12, 6.14), §7.5.3–7.5.4 (Eq. 7.15, 7.18).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from kinesthetic.io.scenes import Scene
from kinesthetic.touch.detection import DEBOUNCE, EdgeDetector

__all__ = [
    "transitions",
    "detection_times",
    "replay_edges",
    "edge_events",
    "true_edges",
    "reach_from",
    "edge_event_errors",
    "pairs_with",
    "detected_blocks",
    "run_threshold",
    "run_scene",
    "controller_samples",
    "detection_threshold",
    "contact_block",
    "log_debounce",
    "with_detection",
    "opposite_events",
    "flag_agreement",
    "summary_lines",
]

SIGN_SOURCE = (
    "closed-loop logs: slope of Δp on e while tracking (|e| < T), the on-board controller's "
    "sign, which a stable loop shares with the plant"
)


def _bool_array(flag: Sequence[bool], name: str) -> np.ndarray:
    a = np.asarray(flag)
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D boolean sequence, got shape {a.shape}")
    if a.dtype != bool:
        if not np.isin(a, [0, 1]).all():
            raise ValueError(
                f"{name}: expected booleans (or 0/1), got values {np.unique(a)[:5].tolist()}"
            )
        a = a.astype(bool)
    return a


def transitions(flag: Sequence[bool]) -> tuple[np.ndarray, np.ndarray]:
    """Sample indices where a boolean signal rises (False → True) and falls (True → False).

    A signal that is True at sample 0 counts as rising at 0.

    Args:
        flag: the per-sample signal (e.g. a log's ``touch``).
    Returns:
        (rises, falls): integer index arrays, increasing.
    Raises:
        ValueError: not a 1-D boolean (or 0/1) sequence.

    Dissertation: §6.4.3, §7.5.3 (touch detection), §6.5 (tap counting).
    """
    a = _bool_array(flag, "transitions(flag)").astype(np.int8)
    d = np.diff(np.concatenate([[0], a]))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def detection_times(log: pd.DataFrame, column: str = "touch") -> np.ndarray:
    """Times [s] at which ``log[column]`` rises: the detections of a run (taps, edges, touch).

    Raises:
        KeyError: ``t_s`` or ``column`` missing (names the column).

    Dissertation: §6.4.3 Fig. 6.11, §7.5.3, §6.5 (taps).
    """
    for c in ("t_s", column):
        if c not in log.columns:
            raise KeyError(
                f"detection_times: the log has no column {c!r}; columns: {list(log.columns)}"
            )
    rises, _ = transitions(log[column].to_numpy())
    return log["t_s"].to_numpy(dtype=float)[rises]


def replay_edges(error: Sequence[float], threshold: float, debounce: int = DEBOUNCE) -> np.ndarray:
    """The edge block output for a logged error: |e| vs T with the ``debounce``-sample rule.

    Args:
        error: tracking error per sample (ref − y).
        threshold: T > 0 (same unit as the error).
        debounce: consecutive samples needed to accept a change (4 in §6.5; 1 = no debounce).
    Returns:
        boolean array, one per sample (what ``EdgeDetector.update`` returns).

    Dissertation: §6.4.4 Eq. (6.16)–(6.17), §6.5 (four-sample debounce).
    """
    det = EdgeDetector(threshold, debounce)
    return np.array([det.update(e) for e in np.asarray(error, dtype=float)], dtype=bool)


def edge_events(log: pd.DataFrame, position: str = "x_m", column: str = "touch") -> pd.DataFrame:
    """The edges of one run: each rise of ``column`` is a "front", each fall a "back" edge.

    Args:
        log: one run's samples (``t_s``, ``column``, ``position``).
        position: the end-effector (base) coordinate along the drag [m].
        column: the debounced detector output.
    Returns:
        DataFrame with columns edge ("front"/"back"), k (sample), t_s, position_m; time order.
    Raises:
        KeyError: a column is missing.

    Dissertation: §6.4.4 Eq. (6.16)–(6.17), §6.5 Fig. 6.12, §7.5.4.
    """
    for c in ("t_s", position, column):
        if c not in log.columns:
            raise KeyError(
                f"edge_events: the log has no column {c!r}; columns: {list(log.columns)}"
            )
    rises, falls = transitions(log[column].to_numpy())
    k = np.concatenate([rises, falls])
    kind = np.array(["front"] * rises.size + ["back"] * falls.size)
    order = np.argsort(k, kind="stable")
    k, kind = k[order], kind[order]
    return pd.DataFrame(
        {
            "edge": kind,
            "k": k,
            "t_s": log["t_s"].to_numpy(float)[k],
            "position_m": log[position].to_numpy(float)[k],
        }
    )


def true_edges(scene, axis: str = "x", merge_touching: bool = False) -> pd.DataFrame:
    """Front (first met) and back edges of a scene's objects along a +``axis`` drag.

    Args:
        scene: a :class:`kinesthetic.io.scenes.Scene` (or anything with ``objects`` whose
            items have ``name``, ``height``, ``footprint`` = (x0, x1, y0, y1)).
        axis: "x" or "y", the drag direction (positive).
        merge_touching: objects with no gap between them (§7.6's first scene) are one block for a
            dragged finger, with one front and one back edge: merge them (names joined by "+",
            height the tallest).
    Returns:
        DataFrame, one row per object (or block) in the order met: object, height_m, front_m, back_m.

    Dissertation: §6.5, Fig. 6.12; §7.5.4.
    """
    if axis not in ("x", "y"):
        raise ValueError(f"true_edges(axis={axis!r}): expected 'x' or 'y'")
    i = 0 if axis == "x" else 2
    rows = sorted(
        (
            {
                "object": o.name,
                "height_m": float(o.height),
                "front_m": float(o.footprint[i]),
                "back_m": float(o.footprint[i + 1]),
            }
            for o in scene.objects
        ),
        key=lambda r: r["front_m"],
    )
    if merge_touching:
        merged: list[dict] = []
        for r in rows:
            if merged and r["front_m"] <= merged[-1]["back_m"] + 1e-9:
                m = merged[-1]
                m.update(
                    object=f"{m['object']}+{r['object']}",
                    height_m=max(m["height_m"], r["height_m"]),
                    back_m=max(m["back_m"], r["back_m"]),
                )
            else:
                merged.append(dict(r))
        rows = merged
    return pd.DataFrame(rows, columns=["object", "height_m", "front_m", "back_m"])


def _paired(events: pd.DataFrame, edges: pd.DataFrame) -> pd.DataFrame:
    n_front = int((events["edge"] == "front").sum())
    n_back = int((events["edge"] == "back").sum())
    if n_front != len(edges) or n_back != len(edges):
        raise ValueError(
            f"edge_event_errors: {n_front} front and {n_back} back events for "
            f"{len(edges)} objects ({list(edges['object'])}); expected one front and "
            f"one back edge per object"
        )
    rows = []
    for kind, col in (("front", "front_m"), ("back", "back_m")):
        ev = events[events["edge"] == kind].reset_index(drop=True)
        for j in range(len(edges)):
            rows.append(
                {
                    "object": edges["object"][j],
                    "height_m": edges["height_m"][j],
                    "edge": kind,
                    "t_s": float(ev["t_s"][j]),
                    "base_m": float(ev["position_m"][j]),
                    "true_m": float(edges[col][j]),
                }
            )
    return pd.DataFrame(rows)


def pairs_with(events: pd.DataFrame, edges: pd.DataFrame) -> bool:
    """Whether a run's :func:`edge_events` give one front and one back edge per object of
    ``edges`` (:func:`true_edges`), so that :func:`reach_from` and :func:`edge_event_errors` apply;
    a missed or an extra block is reported by position, not scored.
    """
    kinds = events["edge"].to_numpy()
    return int((kinds == "front").sum()) == int((kinds == "back").sum()) == len(edges)


def reach_from(events: pd.DataFrame, edges: pd.DataFrame, reference: str) -> dict[str, float]:
    """Base-to-contact reach [m] for front and back edges, read off one reference object.

    reach = base position at the event − true edge position, for that object's front and back.

    Args:
        events: :func:`edge_events` of the run.
        edges: :func:`true_edges` of its scene.
        reference: the calibration object's name.
    Returns:
        {"front": reach_m, "back": reach_m}.
    Raises:
        ValueError: events and objects do not pair up, or ``reference`` is not an object.

    Dissertation: §6.5 (the finger trails the base).
    """
    p = _paired(events, edges)
    if reference not in set(p["object"]):
        raise ValueError(
            f"reach_from(reference={reference!r}): not an object of the scene; "
            f"objects: {list(edges['object'])}"
        )
    r = p[p["object"] == reference].set_index("edge")
    return {
        kind: float(r.loc[kind, "base_m"] - r.loc[kind, "true_m"]) for kind in ("front", "back")
    }


def edge_event_errors(
    events: pd.DataFrame, edges: pd.DataFrame, reach: dict[str, float]
) -> pd.DataFrame:
    """Detected edge positions against the true edges.

    The i-th front (back) event is paired with the i-th object's front (back) edge; the detected
    edge is the base position at the event minus the reach of that edge kind.

    Args:
        events: :func:`edge_events` of one run.
        edges: :func:`true_edges` of its scene.
        reach: {"front": m, "back": m} from :func:`reach_from` (or 0 for a finger under the base).
    Returns:
        DataFrame: object, height_m, edge, t_s, base_m, detected_m, true_m, error_mm
        (detected − true, mm), fronts first.
    Raises:
        ValueError: not one front and one back event per object; reach lacks a kind.

    Dissertation: §6.5, Fig. 6.14; §7.5.4.
    """
    missing = {"front", "back"} - set(reach)
    if missing:
        raise ValueError(
            f"edge_event_errors: reach has no {sorted(missing)} entry; "
            f"expected keys 'front' and 'back'"
        )
    p = _paired(events, edges)
    p["detected_m"] = p["base_m"] - p["edge"].map(reach)
    p["error_mm"] = 1e3 * (p["detected_m"] - p["true_m"])
    return p[["object", "height_m", "edge", "t_s", "base_m", "detected_m", "true_m", "error_mm"]]


def detected_blocks(
    log: pd.DataFrame, position: str = "x_m", column: str = "touch"
) -> pd.DataFrame:
    """The objects a drag found: each rise of ``column`` paired with the next fall.

    Args:
        log: one run's samples (``t_s``, ``error``, ``column``, ``position``).
        position: the end-effector (base) coordinate along the drag [m].
        column: the debounced detector output.
    Returns:
        DataFrame, one row per block in time order: front_m, back_m (NaN when the block is still
        set at the end of the log), t_front_s, t_back_s, length_m, mean_error (while set).

    Dissertation: §6.4.4–6.5 Eq. (6.16)–(6.17), §7.5.4.
    """
    if "error" not in log.columns:
        raise KeyError(
            f"detected_blocks: the log has no column 'error'; columns: {list(log.columns)}"
        )
    for c in ("t_s", position, column):
        if c not in log.columns:
            raise KeyError(
                f"detected_blocks: the log has no column {c!r}; columns: {list(log.columns)}"
            )
    t, pos, err = (
        log["t_s"].to_numpy(float),
        log[position].to_numpy(float),
        log["error"].to_numpy(float),
    )
    rises, falls = transitions(log[column].to_numpy())
    rows = []
    for a in rises:
        later = falls[falls > a]
        b = int(later[0]) if later.size else None
        rows.append(
            {
                "front_m": pos[a],
                "back_m": pos[b] if b is not None else np.nan,
                "t_front_s": t[a],
                "t_back_s": t[b] if b is not None else np.nan,
                "length_m": abs(pos[b] - pos[a]) if b is not None else np.nan,
                "mean_error": float(np.mean(err[a:b])),
            }
        )
    return pd.DataFrame(
        rows, columns=["front_m", "back_m", "t_front_s", "t_back_s", "length_m", "mean_error"]
    )


def run_threshold(meta: pd.DataFrame, run: str, thresholds: Mapping[str, float]) -> float:
    """The on-board threshold of ``run``: its runs_meta ``threshold``, else the setup's threshold for
    its ``reference_kind`` (``Setup.thresholds``).

    Raises:
        KeyError: neither is given (names the run, its reference kind and the declared kinds).

    Dissertation: §6.4.2, §7.5.2 (a threshold per reference kind).
    """
    row = meta.loc[run]
    value = row.get("threshold", np.nan)
    if value is not None and str(value).strip() != "" and not pd.isna(value):
        return float(value)
    kind = row.get("reference_kind", "")
    if kind in thresholds:
        return float(thresholds[kind])
    raise KeyError(
        f"run {run!r}: no threshold in runs_meta.csv and none in setup.json for reference kind "
        f"{kind!r} (declared: {list(thresholds)})"
    )


def run_scene(meta: pd.DataFrame, run: str, setup) -> Scene | None:
    """The ground truth of ``run``'s scene (runs_meta ``scene``) from the dataset's setup
    (:class:`kinesthetic.io.Setup`), or None when the run names no scene the setup describes.
    """
    scene = meta.loc[run].get("scene") if "scene" in meta.columns else None
    return setup.scene(scene) if isinstance(scene, str) and scene in setup.scenes else None


def controller_samples(
    runs, names: Sequence[str], thresholds: Mapping[str, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The error e(k) and command step Δp(k) over the tracking samples of ``names``, whose slope
    (:func:`kinesthetic.io.contact_sign.slope_of`, source :data:`SIGN_SOURCE`) has the contact sign.

    An integrating controller that keeps a finger on its reference moves the command with the
    error times the plant's sign, so this slope has the contact sign. Only samples with
    |e| < T (free tracking: no block, no release transient) and Δp ≠ 0 (no frozen or clamped
    integrator) are used; the open-loop slope of y on p is no use in a closed loop (the
    controller's reaction to sensor noise dominates it, and a blocked finger reverses it).

    Args:
        runs: a :class:`kinesthetic.io.RunSet`.
        names: the runs to pool.
        thresholds: run name → T (the error's unit).
    Returns:
        (e, Δp) pooled over the runs (for ``contact_sign.for_dataset(..., slopes=...)``).

    Dissertation: §6.4, §7.5 (PI/lead-lag on e = r − y).
    """
    e_all, dp_all = [], []
    for n in names:
        log = runs.run(n)
        e = log["error"].to_numpy(float)
        dp = np.diff(log[runs.p_cmd].to_numpy(float), prepend=np.nan)
        ok = (np.abs(e) < thresholds[n]) & np.isfinite(dp) & (dp != 0)
        e_all.append(e[ok])
        dp_all.append(dp[ok])
    e_all = np.concatenate(e_all) if e_all else np.array([])
    dp_all = np.concatenate(dp_all) if dp_all else np.array([])
    return e_all, dp_all


def detection_threshold(
    meta: pd.DataFrame,
    run: str,
    thresholds: Mapping[str, float],
    table: Mapping[str, float] | None = None,
    override: float = 0.0,
) -> tuple[float, str]:
    """The offline detection threshold of ``run`` and where it came from.

    In this order: ``override`` when > 0 (a notebook parameter); the run's own runs_meta
    ``threshold``; setup.json ``thresholds`` for the run's reference kind; notebook 06's selected
    table (``table``, reference kind → T) when it ran.

    Returns:
        (T, source), source one of "parameter", "runs_meta threshold", "setup.json thresholds",
        "notebook 06 table".
    Raises:
        KeyError: none of them gives a threshold (names the run and its reference kind).

    Dissertation: §6.4.2, §7.5.2 (a threshold per reference kind).
    """
    if override and override > 0:
        return float(override), "parameter"
    row = meta.loc[run]
    value = row.get("threshold", np.nan)
    if value is not None and str(value).strip() != "" and not pd.isna(value):
        return float(value), "runs_meta threshold"
    kind = row.get("reference_kind", "")
    if kind in thresholds:
        return float(thresholds[kind]), "setup.json thresholds"
    if table and isinstance(table.get(kind), (int, float)):
        return float(table[kind]), "notebook 06 table"
    raise KeyError(
        f"run {run!r}: no detection threshold: none in runs_meta.csv, none in setup.json "
        f"thresholds for reference kind {kind!r} (declared: {list(thresholds)}), and notebook 06 "
        "has no table for it; give the parameter"
    )


def contact_block(
    error: Sequence[float], threshold: float, sign: int = 1, debounce: int = DEBOUNCE
) -> np.ndarray:
    """The §6.5 block on the contact-direction error: ``sign · e > T`` sets it, ``sign · e < T``
    resets it, each change accepted after ``debounce`` samples (:class:`EdgeDetector` on
    ``max(sign · e, 0)``). ``sign = -contact sign`` gives the opposite-sign excursions.

    Dissertation: §6.4.4 Eq. (6.16)–(6.17), §6.5 (debounce), one-sided in the contact direction.
    """
    if sign not in (1, -1):
        raise ValueError(f"contact_block(sign={sign!r}): expected +1 or -1")
    return replay_edges(np.maximum(sign * np.asarray(error, dtype=float), 0.0), threshold, debounce)


def log_debounce(t_s: Sequence[float], h_s: float | None) -> int:
    """The §6.5 debounce, ``DEBOUNCE`` samples of the on-board period ``h_s``, in samples of a log
    whose step is the median of ``diff(t_s)`` (a log kept every fourth control sample needs 1);
    ``DEBOUNCE`` when ``h_s`` is None or the log runs at ``h_s``. At least 1.
    """
    t = np.asarray(t_s, float)
    if not h_s or t.size < 2:
        return DEBOUNCE
    return max(1, int(round(DEBOUNCE * float(h_s) / float(np.median(np.diff(t))))))


def with_detection(
    log: pd.DataFrame,
    threshold: float,
    sign: int,
    debounce: int = DEBOUNCE,
    armed_s: float = 0.0,
) -> pd.DataFrame:
    """``log`` with ``contact_error`` (sign · e), ``contact`` (:func:`contact_block`) and
    ``opposite`` (the same block on −sign · e) columns, for :func:`edge_events`,
    :func:`detected_blocks` and :func:`opposite_events` (``column="contact"``).

    Samples before ``armed_s`` (a reference lead-in, the block not yet armed on board) set
    neither block.
    """
    e = np.where(log["t_s"].to_numpy(float) >= armed_s, log["error"].to_numpy(float), 0.0)
    return log.assign(
        contact_error=sign * log["error"].to_numpy(float),
        contact=contact_block(e, threshold, sign, debounce),
        opposite=contact_block(e, threshold, -sign, debounce),
    )


def opposite_events(log: pd.DataFrame, position: str = "x_m") -> pd.DataFrame:
    """The opposite-sign excursions of a :func:`with_detection` log, each with its size.

    Each rise of ``opposite`` paired with the next fall is one event. It is a "release transient"
    when it starts at most ``DEBOUNCE`` samples after a release of the contact block (the
    controller, wound up against the object, overshoots), else an "opposite-sign excursion".
    Never a contact, a block, an edge or a footprint.

    Returns:
        DataFrame: kind, t_start_s, t_end_s (NaN if still set at the end), start_m, end_m,
        samples, peak (largest −sign · e, error unit, > 0).

    Dissertation: §6.5 (anti-windup: the release after a box), §7.5.4.
    """
    t, pos = log["t_s"].to_numpy(float), log[position].to_numpy(float)
    ce = log["contact_error"].to_numpy(float)
    rises, falls = transitions(log["opposite"].to_numpy())
    releases = transitions(log["contact"].to_numpy())[1]
    rows = []
    for a in rises:
        later = falls[falls > a]
        b = int(later[0]) if later.size else None
        # the excursion began DEBOUNCE - 1 samples before the block accepted it
        start = max(int(a) - DEBOUNCE + 1, 0)
        after = releases[(releases <= start + DEBOUNCE) & (releases >= start - DEBOUNCE)]
        rows.append(
            {
                "kind": "release transient" if after.size else "opposite-sign excursion",
                "t_start_s": t[a],
                "t_end_s": t[b] if b is not None else np.nan,
                "start_m": pos[a],
                "end_m": pos[b] if b is not None else np.nan,
                "samples": (b if b is not None else len(t)) - int(a),
                "peak": float(-ce[start : b if b is not None else None].min()),
            }
        )
    cols = ["kind", "t_start_s", "t_end_s", "start_m", "end_m", "samples", "peak"]
    return pd.DataFrame(rows, columns=cols)


def flag_agreement(
    offline: Sequence[bool], flag: Sequence[bool], t_s: Sequence[float], h_s: float | None = None
) -> dict:
    """The offline block against a log's on-board flag.

    Returns:
        {"sample_fraction": share of samples where they agree, "onboard_events": number of
        on-board rises + falls, "offline_events": same offline, "events_matched": on-board events
        with an offline event of the same kind within one sample period ``h_s``, "agree": every
        event of each has a counterpart of the same kind within ``h_s`` (and their counts are
        equal)}. ``h_s`` None: the median step of ``t_s``.

    Dissertation: §6.5 (the on-board block), beyond the paper (the offline check).
    """
    a, b = _bool_array(offline, "offline"), _bool_array(flag, "flag")
    t = np.asarray(t_s, float)
    tol = float(h_s if h_s else np.median(np.diff(t))) * (1 + 1e-6)

    def matched(x: np.ndarray, y: np.ndarray) -> int:
        return int(sum(np.any(np.abs(t[y] - t[k]) <= tol) for k in x)) if y.size else 0

    (ra, fa), (rb, fb) = transitions(a), transitions(b)
    on_matched = matched(rb, ra) + matched(fb, fa)
    n_on, n_off = rb.size + fb.size, ra.size + fa.size
    return {
        "sample_fraction": float(np.mean(a == b)),
        "onboard_events": int(n_on),
        "offline_events": int(n_off),
        "events_matched": on_matched,
        "agree": bool(n_on == n_off == on_matched),
    }


def summary_lines(results: Mapping, unit: str) -> list[dict]:
    """The answers of notebook 07's results for the run summary: one line per drag run (the edges
    found, base positions; the opposite-sign events beside them), the firm touch and the taps.

    Returns:
        ``[{"label": str, "value": str, "figure": "<png file name>"}, …]``.
    """
    out = []
    ft = results.get("firm_touch")
    if ft:
        t = ft["detection_times_s"]
        out.append(
            {
                "label": f"firm touch {ft['run']}: detected at",
                "value": f"{t[0]:.2f} s" if t else "never",
                "figure": "07_fig6_11_firm_touch.png",
            }
        )
    for run, d in (results.get("drag") or {}).items():
        blocks = d["blocks"]
        value = (
            "; ".join(
                f"front {b['front_m']:.3f} m, back "
                + ("open" if pd.isna(b["back_m"]) else f"{b['back_m']:.3f} m")
                for b in blocks
            )
            or "none"
        )
        value = f"{len(blocks)} object(s): {value} (base position)"
        if d.get("edges"):
            ref = d["reach_object"]
            predicted = [abs(e["error_mm"]) for e in d["edges"] if e["object"] != ref]
            value += (
                f"; |edge error| ≤ {max(predicted):.1f} mm against the scene truth (reach "
                f"calibrated on {ref})"
                if predicted
                else f"; base-to-contact reach front {1e3 * d['reach_m']['front']:.1f} mm, back "
                f"{1e3 * d['reach_m']['back']:.1f} mm (calibrated on {ref}, the only object)"
            )
        opp = d.get("opposite_events") or []
        if opp:
            value += (
                f"; {len(opp)} opposite-sign event(s) (not contacts), peak "
                f"{max(o['peak'] for o in opp):.3g} {unit}"
            )
        out.append(
            {
                "label": f"drag {run}: edges found",
                "value": value,
                "figure": "07_fig6_12_drag_edges.png",
            }
        )
    for run, d in (results.get("tap") or {}).items():
        out.append(
            {
                "label": f"tap {run}: detections",
                "value": f"{len(d['detection_times_s'])} ({d['detected_from']})",
                "figure": "07_fig6_14_tapping.png",
            }
        )
    return out
