"""Monte-Carlo studies of the detectors on a cluster: JSON jobs and the chunks of runs they make.

- :func:`job`, :func:`jobs_from_setup`: the experiment a dataset's setup.json declares, as JSON.
- :func:`free_maxima_chunk`, :func:`contact_delays_chunk`: one chunk of simulated runs of the
  ARX finger (:func:`kinesthetic.sim.batch_sim.simulate_arx_runs`), a work item of
  :mod:`kinesthetic.run.batch`; pure functions of a JSON job and a chunk index.
- :func:`free_run_study`: the free runs of every reference kind on the cluster, summarised.

The statistics they use live with the detectors: the CUSUM and its run length
(:mod:`kinesthetic.touch.residual_detectors`), thresholds at a rate
(:func:`kinesthetic.touch.detection.threshold_at_rate`).

The sign (:mod:`kinesthetic.io.contact_sign`): a job may carry the finger's contact sign s. Free-run
maxima are two-sided (|e|, |e − ê|, max(g⁺, g⁻): the thresholds, the same for a finger and its
mirror image); a job with ``"sign"`` simulates its obstacles in the contact direction and alarms
on the one-sided statistics s·e, s·(e − ê), g⁺ of s·r (an opposite-sign excursion never counts as
a detection); a job without it keeps the two-sided alarms.

Dissertation: §6.4.2, §7.5.2 (false-alarm rates of the threshold; beyond the paper).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from kinesthetic.control.controllers import DiscreteController, from_entry
from kinesthetic.run import batch
from kinesthetic.sim.batch_sim import simulate_arx_runs
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.twin import finger as twin_finger
from kinesthetic.sim.twin_montecarlo import Sweep, simulate_twin_runs
from kinesthetic.touch.detection import threshold_at_rate
from kinesthetic.touch.references import LeadIn, make_reference
from kinesthetic.touch.residual_detectors import cusum

__all__ = [
    "job",
    "jobs_from_setup",
    "free_run_study",
    "job_reference",
    "free_maxima_chunk",
    "contact_delays_chunk",
    "DETECTORS",
    "run_chunks",
    "twin_free_runs",
    "twin_contact_runs",
]

DETECTORS = ("fixed", "model", "cusum")
PILOT_CHUNK = 10**6  #: the chunk index of the pilot runs that set the CUSUM's σ


def job(
    plant: Mapping,
    noise: Mapping,
    controller: Mapping,
    reference: Mapping,
    *,
    kind: str,
    duration_s: float,
    settled_after_s: float,
    seed: int,
    runs_per_chunk: int,
    contact_rate: float = 0.0,
    contact_window_s: Sequence[float] = (8.0, 26.0),
    drift: float = 0.5,
    p_range: Sequence[float] | None = None,
    sign: int | None = None,
) -> dict:
    """A JSON job of :func:`free_maxima_chunk` / :func:`contact_delays_chunk` from a dataset's
    setup.json entries: ``plant`` G(z) {num, den, h_s} (``extra.plant``), ``noise``
    {noise_std, ripple_inflate_kpa, ripple_deflate_kpa} (``extra.noise``), a ``controllers``
    entry and a ``references`` entry of kind ``kind``. The ARX finger is y(k) = −Σaᵢy(k−i) +
    Σbⱼu(k−j): A = den/den[0], B = num/den[0] right-aligned to the z⁻¹ … z⁻ⁿ terms (G strictly
    proper). Commands are limited to ``p_range`` (default: the controller's limits). ``sign``: the
    contact sign (±1) the contact runs follow (module docstring); None leaves it out.

    Raises:
        ValueError: a G(z) that is not strictly proper, or a missing noise key.
    """
    num, den = np.trim_zeros(np.asarray(plant["num"], float), "f"), np.asarray(plant["den"], float)
    if num.size >= den.size:
        raise ValueError(
            f"montecarlo.job: G(z) must be strictly proper (num {plant['num']}, den {plant['den']})"
        )
    missing = {"noise_std", "ripple_inflate_kpa", "ripple_deflate_kpa"} - set(noise)
    if missing:
        raise ValueError(f"montecarlo.job: the noise entry lacks {sorted(missing)}")
    B = np.concatenate([np.zeros(den.size - 1 - num.size), num]) / den[0]
    limits = list(p_range) if p_range is not None else list(controller.get("limits", (0.0, np.inf)))
    out = {
        "plant": {
            "A": (den / den[0]).tolist(),
            "B": B.tolist(),
            "h_s": float(plant["h_s"]),
            "noise_std": float(noise["noise_std"]),
            "ripple_inflate_kpa": float(noise["ripple_inflate_kpa"]),
            "ripple_deflate_kpa": float(noise["ripple_deflate_kpa"]),
            "p_range_kpa": limits,
        },
        "controller": dict(controller),
        "reference": {"kind": kind, **reference},
        "duration_s": float(duration_s),
        "settled_after_s": float(settled_after_s),
        "seed": int(seed),
        "runs_per_chunk": int(runs_per_chunk),
        "contact_rate": float(contact_rate),
        "contact_window_s": list(contact_window_s),
        "drift": float(drift),
        "sigma": 1.0,
    }
    if sign is not None:
        if sign not in (1, -1):
            raise ValueError(f"montecarlo.job: sign = {sign!r}; expected +1 or -1")
        out["sign"] = int(sign)
    return out


def jobs_from_setup(
    setup,
    *,
    duration_s: float,
    settled_after_s: float,
    seed: int,
    runs_per_chunk: int,
    drift: float = 0.5,
    contact_window_s: Sequence[float] = (8.0, 26.0),
    sign: int | None = None,
) -> dict[str, dict]:
    """One :func:`job` per reference kind that ``setup`` (a :class:`kinesthetic.io.Setup`) gives
    both a threshold and a reference, with ê = S(z)·r of the declared loop and the CUSUM's σ from a
    pilot chunk of free runs (chunk index 10⁶, which no work item uses); ``sign`` as in :func:`job`.

    Raises:
        KeyError: naming setup.json and what it lacks (``extra.plant``, ``extra.noise``, a
            controller, a kind with threshold and reference).
    """
    import control as ct

    from kinesthetic.control.controllers import from_entry as build
    from kinesthetic.touch.residual_detectors import error_transfer_function, predicted_error

    where = setup.path or "setup.json"
    missing = [k for k in ("plant", "noise") if k not in setup.extra] + (
        [] if setup.controllers else ["controllers"]
    )
    if missing:
        raise KeyError(f"{where}: simulating the declared finger needs {missing}")
    kinds = [k for k in setup.thresholds if k in setup.references]
    if not kinds:
        raise KeyError(f"{where}: no reference kind has both a threshold and a reference entry")
    plant = setup.extra["plant"]
    G = ct.tf(plant["num"], plant["den"], plant["h_s"])
    S = error_transfer_function(build(setup.controller_entry()).transfer_function(), G)
    n = int(round(duration_s / plant["h_s"])) + 1
    jobs = {}
    for i, k in enumerate(kinds):
        j = job(
            plant,
            setup.extra["noise"],
            setup.controller_entry(),
            setup.references[k],
            kind=k,
            duration_s=duration_s,
            settled_after_s=settled_after_s,
            seed=seed + i,
            runs_per_chunk=runs_per_chunk,
            contact_rate=setup.extra.get("contact_rate_kohm_s", {}).get(k, 0.0),
            contact_window_s=contact_window_s,
            drift=drift,
            p_range=setup.actuator_limits,
            sign=sign,
        )
        j["predicted_error"] = predicted_error(S, job_reference(j, n)).tolist()
        j["sigma"] = free_maxima_chunk(j, PILOT_CHUNK)["residual_std"]
        jobs[k] = j
    return jobs


def job_reference(job: Mapping, n: int) -> np.ndarray:
    """r(k), k < n, of a job's ``reference``: ``{"kind": ..., "lead_in_s": ..., <parameters of
    the kind>}`` (a ``references`` entry of setup.json plus its kind; :func:`make_reference`)."""
    spec = dict(job["reference"])
    kind, lead = spec.pop("kind"), spec.pop("lead_in_s", 0.0)
    ref = make_reference(kind, **spec)
    if lead:
        ref = LeadIn(ref, 0.0, float(lead))
    return np.array([ref.value(k * job["plant"]["h_s"]) for k in range(n)])


def _finger(job: Mapping, gain: float = 1.0) -> ArxFinger:
    p = job["plant"]
    return ArxFinger(
        p["A"],
        np.asarray(p["B"], dtype=float) * gain,
        p["h_s"],
        noise_std=p["noise_std"],
        ripple_inflate_kpa=p["ripple_inflate_kpa"],
        ripple_deflate_kpa=p["ripple_deflate_kpa"],
        p_range_kpa=tuple(p["p_range_kpa"]),
    )


def _simulate(job: Mapping, chunk: int, runs: int, gain: float = 1.0, onsets=None):
    n = int(round(job["duration_s"] / job["plant"]["h_s"])) + 1
    rng = np.random.default_rng([int(job["seed"]), int(chunk)])
    return simulate_arx_runs(
        _finger(job, gain),
        from_entry(job["controller"]),
        job_reference(job, n),
        runs,
        rng,
        contact_onset_s=onsets,
        contact_rate=job.get("contact_rate", 0.0),
        sign=int(job.get("sign", 1)),
    )


def free_maxima_chunk(job: Mapping, chunk: int) -> dict:
    """One chunk of free runs: per run the largest |e| (``fixed``), |e − ê| (``model``, ê from
    ``job["predicted_error"]``) and CUSUM statistic (``cusum``, σ and drift from the job) after
    ``settled_after_s``. The chunk's runs are seeded by (job seed, chunk)."""
    b = _simulate(job, chunk, int(job["runs_per_chunk"]), float(job.get("gain", 1.0)))
    keep = b.t_s > job["settled_after_s"]
    resid = b.error - np.asarray(job["predicted_error"])[None, : b.error.shape[1]]
    cus = cusum(resid, job["sigma"], job["drift"])
    return {
        "chunk": chunk,
        "fixed": np.abs(b.error[:, keep]).max(axis=1).tolist(),
        "model": np.abs(resid[:, keep]).max(axis=1).tolist(),
        "cusum": cus[:, keep].max(axis=1).tolist(),
        "residual_std": float(resid[:, keep].std()),
    }


def contact_delays_chunk(job: Mapping, chunk: int) -> dict:
    """One chunk of contact runs: per detector and threshold of ``job["thresholds"][detector]``,
    the delay (samples) from the first blocked sample to the first alarm after
    ``settled_after_s``; −1 = missed, −2 = an alarm before contact (a false alarm). With a
    ``"sign"`` the statistics are one-sided in the contact direction (module docstring)."""
    runs = int(job["runs_per_chunk"])
    rng = np.random.default_rng([int(job["seed"]), int(chunk), 1])
    lo, hi = job["contact_window_s"]
    h_s = job["plant"]["h_s"]
    onsets = h_s * np.round(rng.uniform(lo, hi, runs) / h_s)
    b = _simulate(job, chunk, runs, onsets=onsets)
    watch = b.t_s > job["settled_after_s"]
    resid = b.error - np.asarray(job["predicted_error"])[None, : b.error.shape[1]]
    if "sign" in job:  # one-sided, in the contact direction
        s = int(job["sign"])
        statistic = {
            "fixed": s * b.error,
            "model": s * resid,
            "cusum": cusum(resid, job["sigma"], job["drift"], absolute=False, sign=s),
        }
    else:
        statistic = {
            "fixed": np.abs(b.error),
            "model": np.abs(resid),
            "cusum": cusum(resid, job["sigma"], job["drift"]),
        }
    k_contact = np.argmax(b.contact, axis=1)
    has_contact = b.contact.any(axis=1)
    out = {"chunk": chunk}
    for det in DETECTORS:
        rows = []
        for T in job["thresholds"][det]:
            over = (statistic[det] > T) & watch[None, :]
            k_alarm = np.where(over.any(axis=1), np.argmax(over, axis=1), -1)
            delay = np.where(
                k_alarm < 0,
                -1,
                np.where(~has_contact | (k_alarm < k_contact), -2, k_alarm - k_contact),
            )
            rows.append(delay.tolist())
        out[det] = rows
    return out


def run_chunks(
    jobs: Mapping[str, Mapping],
    function: str,
    prefix: str,
    runs: int,
    chunk: int,
    work_dir,
    client=None,
) -> tuple[dict[str, list[dict]], list[dict]]:
    """``runs`` runs per job of ``function`` (``"free_maxima_chunk"`` or
    ``"contact_delays_chunk"``) in chunks of ≤ ``chunk`` on the cluster
    (:func:`kinesthetic.run.batch.run_items` into ``work_dir``; items ``<prefix>_<job>_<chunk>``).
    Returns the chunks' results per job (in chunk order) and the manifests.

    Raises:
        RuntimeError: a work item failed (naming the first and its error).
    """
    per = min(int(chunk), int(runs))
    items = [
        batch.Item(
            f"{prefix}_{k}_{c:04d}",
            f"kinesthetic.run.montecarlo:{function}",
            {"job": {**j, "runs_per_chunk": per}, "chunk": c},
        )
        for k, j in jobs.items()
        for c in range(int(math.ceil(runs / per)))
    ]
    manifests = batch.run_items(items, work_dir, client=client, progress=False)
    failed = [m for m in manifests if m["status"] != "ok"]
    if failed:
        raise RuntimeError(
            f"{len(failed)} work items failed, first: {failed[0]['name']}: {failed[0]['error']}"
        )
    names = {k: [it.name for it in items if it.name.startswith(f"{prefix}_{k}_")] for k in jobs}
    return {k: batch.read_results(work_dir, n) for k, n in names.items()}, manifests


def free_run_study(
    setup,
    *,
    runs: int,
    chunk: int,
    out_dir,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    duration_s: float = 30.0,
    settled_after_s: float = 6.0,
    seed: int = 9,
    rates: Sequence[float] = (0.01, 0.001),
    confidence: float = 0.95,
) -> dict:
    """``runs`` free runs per reference kind of the experiment ``setup`` declares, in chunks on a
    Dask cluster (:func:`kinesthetic.run.batch.run_items` into ``out_dir``): per kind the per-run
    false-alarm rate of the declared threshold with its Clopper–Pearson interval, and the fixed
    detector's thresholds at ``rates`` (:func:`threshold_at_rate`)."""
    from scipy import stats

    jobs = jobs_from_setup(
        setup,
        duration_s=duration_s,
        settled_after_s=settled_after_s,
        seed=seed,
        runs_per_chunk=min(chunk, runs),
    )
    items = [
        batch.Item(
            f"free_{k}_{c:04d}",
            "kinesthetic.run.montecarlo:free_maxima_chunk",
            {"job": j, "chunk": c},
        )
        for k, j in jobs.items()
        for c in range(int(math.ceil(runs / min(chunk, runs))))
    ]
    manifests = batch.run_items(
        items, out_dir, client=client, scheduler=scheduler, workers=workers, progress=True
    )
    failed = [m for m in manifests if m["status"] != "ok"]
    if failed:
        raise RuntimeError(
            f"{len(failed)} work items failed, first: {failed[0]['name']}: {failed[0]['error']}"
        )
    study = {}
    for k in jobs:
        names = [it.name for it in items if it.name.startswith(f"free_{k}_")]
        maxima = np.concatenate([r["fixed"] for r in batch.read_results(out_dir, names)])[:runs]
        T = setup.thresholds[k]
        alarms = int((maxima > T).sum())
        lo, hi = stats.binomtest(alarms, maxima.size).proportion_ci(confidence, method="exact")
        study[k] = {
            "threshold": T,
            "runs": int(maxima.size),
            "alarms": alarms,
            "rate": alarms / maxima.size,
            "ci_low": lo,
            "ci_high": hi,
            "largest_free_error": float(maxima.max()),
            "thresholds_at_rate": [threshold_at_rate(maxima, a, confidence) for a in rates],
        }
    return study


# ------------------------------------------------------------------ the physics twin
TWIN_CONTACT_SCENE = "boxes_gap_0mm"  #: the contact runs' obstacle when none is declared (§7.5.4)


def _twin_setup(job: Mapping, twin: Mapping) -> tuple[DiscreteController, np.ndarray, int]:
    h = float(twin["h_s"])
    if not math.isclose(h, float(job["plant"]["h_s"]), rel_tol=1e-9):
        raise ValueError(
            f"twin.json h_s = {h} s differs from the job's sample time {job['plant']['h_s']} s "
            "(the controller runs at the twin's sample time)"
        )
    n = int(round(job["duration_s"] / h)) + 1
    return from_entry(job["controller"]), job_reference(job, n), n


def twin_free_runs(
    job: Mapping,
    twin: Mapping,
    runs: int,
    *,
    steps_per_sample: int | None = None,
    nthread: int | None = None,
) -> dict:
    """``runs`` free runs of the twin under the job's controller and reference
    (:func:`kinesthetic.sim.twin_montecarlo.simulate_twin_runs`, seeds ``seed·10⁶ + i``):
    per run the largest |e|, |e − ê| and CUSUM statistic after ``settled_after_s`` (as
    :func:`free_maxima_chunk`), the CUSUM's σ being the spread of the twin's own residual.
    ``steps_per_sample``: physics steps per sample (None: the twin's own ``timestep_s``; free
    motion has no contact whose stiffness ties the step to the twin's).
    Returns the maxima per detector, ``residual_std`` and the runs (``"runs"``).

    Raises:
        ValueError: ``steps_per_sample`` not a positive integer.
    """
    ctrl, ref, n = _twin_setup(job, twin)
    if steps_per_sample is not None:
        if not (isinstance(steps_per_sample, (int, np.integer)) and steps_per_sample >= 1):
            raise ValueError(f"steps_per_sample={steps_per_sample!r}: expected an integer ≥ 1")
        step = float(twin["h_s"]) / int(steps_per_sample)
        twin = {**twin, "physics": {**twin["physics"], "timestep_s": step}}
    seeds = int(job["seed"]) * 10**6 + np.arange(int(runs))
    b = simulate_twin_runs(twin, ctrl, ref, seeds, nthread=nthread)
    keep = b.t_s > job["settled_after_s"]
    resid = b.error - np.asarray(job["predicted_error"])[None, :n]
    sigma = float(resid[:, keep].std())
    cus = cusum(resid, sigma, job["drift"])
    return {
        "fixed": np.abs(b.error[:, keep]).max(axis=1),
        "model": np.abs(resid[:, keep]).max(axis=1),
        "cusum": cus[:, keep].max(axis=1),
        "residual_std": sigma,
        "runs": b,
    }


def twin_contact_runs(
    job: Mapping,
    twin: Mapping,
    runs: int,
    *,
    sigma: float,
    scene=TWIN_CONTACT_SCENE,
    steps_per_sample: int | None = None,
    nthread: int | None = None,
) -> dict:
    """``runs`` contact runs of the twin: the base sweeps along +x at 0.01 m/s from
    ``settled_after_s`` toward the obstacle (``scene``: a catalogue name or a declared
    :class:`~kinesthetic.io.scenes.Scene`; base height and across position: the scene's start),
    each run shifted along x from where a noise-free pilot run from the scene's start first
    touches it, so that its touch falls at an onset uniform in
    ``contact_window_s``. Per detector and threshold of ``job["thresholds"]``, the delay
    (samples) from the first touch (the twin's touch sensors, at any physics step) to the first alarm after
    ``settled_after_s``: −1 missed, −2 an alarm before contact (as :func:`contact_delays_chunk`;
    two-sided statistics, the direction of a physical contact is the physics' to decide). A run
    ends once it has touched and every threshold has fired (its later samples decide nothing;
    the returned ``"runs"`` hold NaN after them). ``steps_per_sample``: the physics steps per
    sample of the periods in free motion, clear of the scene (the pilot's and the runs'
    ``coarse_steps`` of :func:`~kinesthetic.sim.twin_montecarlo.simulate_twin_runs`; None:
    the twin's own step throughout).

    Raises:
        ValueError: the pilot finger never touches the scene during the sweep, or touches it
            before the sweep starts (naming the scene).
    """
    ctrl, ref, n = _twin_setup(job, twin)
    t0 = float(job["settled_after_s"])
    sweep = Sweep(t0, 0.01 * (job["duration_s"] - t0))
    st = twin_finger(twin, scene).scene.start
    lo, hi = job["contact_window_s"]
    pilot_x = st.x  # the pilot sweeps from the scene's start
    pilot = simulate_twin_runs(
        twin,
        ctrl,
        ref,
        [0],
        scene=scene,
        starts=[[pilot_x, st.y, st.z]],
        sweep=sweep,
        noise=False,
        nthread=nthread,
        stop=lambda k, rows: rows["touched"][:, k] > 0,  # its first touch is all it gives
        coarse_steps=steps_per_sample,
    )
    touched = np.flatnonzero(pilot.touched[0])
    name = getattr(scene, "name", scene)
    if touched.size == 0 or pilot.t_s[touched[0]] <= t0:
        raise ValueError(
            f"scene {name!r}: the twin's finger "
            + (
                "never touches it during the sweep"
                if touched.size == 0
                else "touches it before the sweep"
            )
            + f" (base start {st.x:g}, {st.y:g}, {st.z:g} m); choose a scene the sweep meets"
        )
    x_touch = pilot.base_x[0, touched[0]]
    rng = np.random.default_rng([int(job["seed"]), 2])
    onsets = rng.uniform(lo, hi, int(runs))
    starts = np.column_stack(
        [
            x_touch - np.array([sweep.offset(t) for t in onsets]),
            np.full(runs, st.y),
            np.full(runs, st.z),
        ]
    )
    seeds = int(job["seed"]) * 10**6 + 500_000 + np.arange(int(runs))
    predicted = np.asarray(job["predicted_error"])[None, :n]
    watch = np.arange(n) * float(twin["h_s"]) > t0

    def statistics(error: np.ndarray) -> dict:
        resid = error - predicted[:, : error.shape[1]]
        return {
            "fixed": np.abs(error),
            "model": np.abs(resid),
            "cusum": cusum(resid, sigma, job["drift"]),
        }

    def decided(k: int, rows: dict) -> np.ndarray:
        """Runs that have touched and whose every threshold has fired by sample k (the
        statistics only of the live runs that have touched: the others are not decided)."""
        done = (rows["touched"][:, : k + 1] > 0).any(axis=1) & np.isfinite(rows["error"][:, k])
        which = np.flatnonzero(done)
        stat = statistics(rows["error"][which, : k + 1])
        for det in DETECTORS:
            for T in job["thresholds"][det]:
                done[which] &= ((stat[det] > T) & watch[None, : k + 1]).any(axis=1)
        return done

    b = simulate_twin_runs(
        twin, ctrl, ref, seeds, scene=scene, starts=starts, sweep=sweep, nthread=nthread,
        stop=decided, coarse_steps=steps_per_sample,
    )  # fmt: skip
    statistic = statistics(b.error)
    k_contact = np.argmax(b.touched, axis=1)
    has_contact = b.touched.any(axis=1)
    out: dict = {"onset_s": np.where(has_contact, b.t_s[k_contact], np.nan), "runs": b}
    for det in DETECTORS:
        rows = []
        for T in job["thresholds"][det]:
            over = (statistic[det] > T) & watch[None, :]
            k_alarm = np.where(over.any(axis=1), np.argmax(over, axis=1), -1)
            rows.append(
                np.where(
                    k_alarm < 0,
                    -1,
                    np.where(~has_contact | (k_alarm < k_contact), -2, k_alarm - k_contact),
                )
            )
        out[det] = np.array(rows)
    return out
