"""A physics twin of your finger: the Ch. 7 MuJoCo soft finger calibrated to your identification records.

:func:`calibrate` fits :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger` to one
experiment of a dataset's ``identification.csv`` with the shipped calibration's fitter
(:func:`kinesthetic.sim.plants.soft_finger_calibration.fit_dynamics`): the segment stiffness,
the finger lag (damping / stiffness) and the regulator lag by bounded least squares, the sensor
gain, offset and sign linearly inside the residual. Two stages: a 10 ms physics step on the
first :data:`COARSE_SAMPLES` samples from the shipped calibration's two starts, then the
finger's own step (≤ 3 ms, dividing the sample time) on the whole estimation record from the
better of them (the coarse step alone is ≈ 10 % off in stiffness and gain). The finger's
records run batched on a rigid base (:func:`kinesthetic.sim.twin_rollout.free_records`: each
residual one rollout, the finite-difference Jacobian's columns one batch on rollout threads).
Fixed, and stated in the file:
the geometry, the mass and the moment per kPa (from a p → y record only the sensor gain × moment
/ stiffness product enters beside the gravity sag, which the mass and stiffness set), the
30° mount curling down. The input delay is the ARX model's (nk − 1 samples: the twin's own
sample of delay is nk = 1). The twin starts settled at p = 0; the first ``skip_s`` seconds of
each record are left out of the residual and of both fits, so a record that starts from rest and
one that starts at its first pressure are treated alike.

Validation: the validation record of the experiment, or else the last ``holdout`` fraction of
its estimation record (the twin then simulates the whole record, fitted on the first part
only). The twin's simulation fit % is set beside the ARX model's on the same samples: the model
:func:`kinesthetic.ident.arx_workflow.identify` chooses on the same split (structure scored on
validation, operating point as an intercept), free-run from the measured outputs.

:func:`write_twin` writes ``twin.json`` whole or not at all; :func:`read_twin` reads it back and
:func:`finger` builds the twin as a plant.

Dissertation: §7.4 (PRBS identification, Eq. 7.10–7.11), §7.5 (the finger the designs use).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from kinesthetic.ident import arx_workflow, structure
from kinesthetic.ident.sysid import fit_percent
from kinesthetic.io import DataError, load_identification, load_setup
from kinesthetic.io.identification import FILENAME, Record
from kinesthetic.io.results import write_json
from kinesthetic.io.scenes import Scene
from kinesthetic.paths import input_dir, resolve
from kinesthetic.sim.plants import soft_finger as sf
from kinesthetic.sim.plants.soft_finger_calibration import fit_dynamics
from kinesthetic.sim.twin_rollout import free_records

__all__ = [
    "TWIN_FILE",
    "WRITER",
    "calibrate",
    "calibrate_dataset",
    "finger",
    "read_twin",
    "write_twin",
    "written_by_twin",
]

TWIN_FILE = "twin.json"
WRITER = "python -m kinesthetic twin"  #: ``written_by`` of twin.json
COARSE_TIMESTEP_S = 0.01  # physics step of the first stage (free space: stable, ≈ 10 % off in k)
COARSE_SAMPLES = 400  # samples of the first stage (both starts)
TOL = 1e-4  # least-squares tolerance (ftol, xtol, gtol) of both stages
COARSE_NFEV, NFEV = 15, 10  # most residual evaluations per start of the two stages
#: (lower, upper) of (finger lag [s], regulator lag [s], segment stiffness [N·m/rad]): the
#: stiffness within ×4 of the shipped value, the finger lag ≥ 0.01 s (¼ of the shipped
#: 0.037 s; below it the soft, fast corner diverges at the first stage's 10 ms step)
BOUNDS = (
    (0.01, 0.005, sf.SEGMENT_STIFFNESS_NM_RAD / 4),
    (2.0, 2.0, sf.SEGMENT_STIFFNESS_NM_RAD * 4),
)
RESAMPLE_JITTER = 0.1  # logger jitter up to 10 % of the step: resampled onto the grid (io loader)
FIXED = ("n_segments", "length_m", "radius_m", "mass_kg", "mount_pitch_deg", "moment_per_kpa_nm")


def _split(rec: Record, validation: Record | None, holdout: float) -> tuple[Record, Record, bool]:
    """(estimation, validation, continuous): continuous when validation is the record's tail."""
    if validation is not None:
        return rec, validation, False
    if not 0 < holdout < 1:
        raise ValueError(f"parameter holdout={holdout!r}: expected a fraction in (0, 1)")
    n = round(len(rec) * (1 - holdout))

    def part(s: slice, role: str) -> Record:
        return replace(rec, role=role, t_s=rec.t_s[s], p=rec.p[s], y=rec.y[s])

    return part(slice(0, n), "estimation"), part(slice(n, None), "validation"), True


def _step(h: float, most: float) -> float:
    """The largest physics step ≤ ``most`` that divides the sample time ``h``."""
    return h / math.ceil(h / most - 1e-9)


def _delayed(p: np.ndarray, d: int) -> np.ndarray:
    """The command as the twin receives it, d samples late (the first command held before)."""
    return np.concatenate([np.full(d, p[0]), p])[: len(p)]


def calibrate(
    estimation: Record,
    validation: Record | None = None,
    *,
    holdout: float = 1 / 3,
    skip_s: float = 3.0,
    max_delay_s: float = 1.5,
    p_max_kpa: float | None = None,
) -> dict[str, Any]:
    """Calibrate the twin to one experiment and score it beside the ARX model on held-out data.

    Args:
        estimation, validation: records of :func:`kinesthetic.io.load_identification`
            (validation None: the last ``holdout`` of the estimation record is held out).
        holdout: fraction of the estimation record held out when there is no validation record.
        skip_s: leading seconds of each record left out of the residual and the fits [s].
        max_delay_s: largest input delay the ARX structure search tries [s].
        p_max_kpa: the regulator's upper limit (default: the largest commanded pressure).
    Returns:
        The content of ``twin.json`` without the dataset fields: ``physics`` (the
        :class:`~kinesthetic.sim.plants.soft_finger.SoftFingerPhysics` fields of the twin),
        ``fitted``, ``fixed``, ``bounds``, ``finger_lag_s``, ``input_delay_samples``, ``sign``,
        ``h_s``, ``fit`` (twin and ARX validation fit %, the twin's estimation fit %, the ARX
        structure, the samples scored), ``local_optima`` and ``simulations`` per stage,
        ``mujoco_version``. ``physics["noise_std_kohm"]`` is the spread of the validation
        residual (measurement noise and what the twin misses).
    Raises:
        DataError: the input has negative pressures (the twin's regulator range starts at 0).
    Dissertation: §7.4, Eq. (7.10)–(7.11).
    """
    where = f"{FILENAME} (experiment {estimation.experiment!r})"
    if min(estimation.p.min(), validation.p.min() if validation is not None else 0) < 0:
        raise DataError(f"{where}: column 'p_kpa' has negative values; the twin expects p ≥ 0")
    est, val, continuous = _split(estimation, validation, holdout)
    h = est.dt_s
    skip = math.ceil(skip_s / h)
    if len(est) <= skip + 10 or len(val) <= skip + 10:
        raise DataError(
            f"{where}: {len(est)} estimation and {len(val)} validation samples; the twin needs "
            f"more than skip_s = {skip_s:g} s ({skip} samples) + 10 in each"
        )
    ide = arx_workflow.identify(est.experiment, est, val, max_delay=max(1, round(max_delay_s / h)))
    arx = ide.model
    start = max(skip, arx.max_lag)
    fit_arx, _ = structure.simulation_fit(arx, ide.y_val, ide.u_val, start)
    d = arx.delay - 1
    p_top = max(estimation.p.max(), val.p.max())
    fixed = {
        "p_max_kpa": float(p_max_kpa if p_max_kpa is not None else p_top),
        "moment_per_kpa_nm": sf.MOMENT_PER_KPA_NM,
    }
    u = _delayed(est.p, d)[:-1]
    n = min(len(est), max(COARSE_SAMPLES, 2 * skip))
    coarse = fit_dynamics(
        u[: n - 1],
        est.y[:n],
        fit_stiffness=True,
        bounds=BOUNDS,
        skip=skip,
        tol=TOL,
        max_nfev=COARSE_NFEV,
        timestep_s=_step(h, COARSE_TIMESTEP_S),
        records=free_records,
        **fixed,
    )
    best = min(coarse["local_optima"], key=lambda o: o[-1])[:-1]
    fixed["timestep_s"] = _step(h, sf.SoftFingerPhysics().timestep_s)
    fit = fit_dynamics(
        u,
        est.y,
        fit_stiffness=True,
        starts=(best,),
        bounds=BOUNDS,
        skip=skip,
        tol=TOL,
        max_nfev=NFEV,
        records=free_records,
        **fixed,
    )
    gain = fit["sensor_gain_kohm_m"]
    sign = 1 if gain >= 0 else -1
    physics = {
        **fixed,
        "segment_stiffness_nm_rad": fit["segment_stiffness_nm_rad"],
        "segment_damping_nms_rad": fit["segment_damping_nms_rad"],
        "regulator_tau_s": fit["regulator_tau_s"],
        "sensor_gain_kohm_m": abs(gain),
        "sensor_offset_kohm": sign * fit["sensor_offset_kohm"],
        "sign": sign,
    }
    dyn = {
        k: physics[k]
        for k in physics
        if k not in ("sensor_gain_kohm_m", "sensor_offset_kohm", "sign")
    }
    if continuous:
        p_all = _delayed(np.concatenate([est.p, val.p]), d)[:-1]
        y_twin = free_records(p_all, [dyn])[0, len(est) :]
    else:
        y_twin = free_records(_delayed(val.p, d)[:-1], [dyn])[0]
    y_twin = fit["sensor_offset_kohm"] + gain * y_twin
    resid = val.y[start:] - y_twin[start:]
    physics["noise_std_kohm"] = float(np.std(resid))
    k = physics["segment_stiffness_nm_rad"]
    return {
        "physics": physics,
        "fitted": [
            "segment_stiffness_nm_rad",
            "segment_damping_nms_rad",
            "regulator_tau_s",
            "sensor_gain_kohm_m",
            "sensor_offset_kohm",
            "sign",
        ],
        "fixed": {name: getattr(sf.SoftFingerPhysics(), name) for name in FIXED},
        "bounds": {
            "finger_lag_s": [BOUNDS[0][0], BOUNDS[1][0]],
            "regulator_tau_s": [BOUNDS[0][1], BOUNDS[1][1]],
            "segment_stiffness_nm_rad": [BOUNDS[0][2], BOUNDS[1][2]],
        },
        "finger_lag_s": physics["segment_damping_nms_rad"] / k,
        "input_delay_samples": d,
        "sign": sign,
        "h_s": h,
        "fit": {
            "twin_validation_percent": fit_percent(val.y[start:], y_twin[start:]),
            "arx_validation_percent": fit_arx,
            "twin_estimation_percent": fit["fit_percent"],
            "arx_structure": f"ARX({arx.n},{arx.m},{arx.delay}) with intercept",
            "validation": "the validation record"
            if not continuous
            else f"the last {holdout:.3g} of the estimation record",
            "estimation_samples": len(est),
            "validation_samples": len(val),
            "scored_from_sample": start,
        },
        "local_optima": {"coarse": coarse["local_optima"], "fine": fit["local_optima"]},
        "simulations": {"coarse": coarse["simulations"], "fine": fit["simulations"]},
        "mujoco_version": sf.MUJOCO_VERSION,
    }


def written_by_twin(path: Path) -> bool:
    """True when ``path`` is a twin.json :func:`write_twin` wrote (its ``written_by``)."""
    try:
        return json.loads(path.read_text(encoding="utf-8")).get("written_by") == WRITER
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, AttributeError):
        return False


def write_twin(path: str | os.PathLike, twin: dict[str, Any]) -> Path:
    """Write ``twin`` to ``path`` (twin.json) whole or not at all (temporary file, then rename)."""
    return write_json(path, {**twin, "written_by": WRITER})


def read_twin(path: str | os.PathLike) -> dict[str, Any]:
    """Read a twin.json; ValueError naming the file when it is not one :func:`write_twin` wrote."""
    path = resolve(path)
    if not written_by_twin(path):
        raise ValueError(f"{path}: not a twin.json written by {WRITER}")
    return json.loads(path.read_text(encoding="utf-8"))


def finger(
    twin: dict[str, Any], scene: str | Scene = "free", curl: str = "down", **kw: Any
) -> sf.SoftFinger:
    """The twin as a plant: :class:`~kinesthetic.sim.plants.soft_finger.SoftFinger` at the
    record's sample time with the twin's physics, in a catalogue scene or a declared one (a
    :class:`~kinesthetic.io.scenes.Scene`; ``kw``: other SoftFinger arguments)."""
    return sf.SoftFinger(scene, curl, dt=twin["h_s"], **{**twin["physics"], **kw})


def calibrate_dataset(
    dataset_dir: str | os.PathLike, experiment: str | None = None, holdout: float = 1 / 3
) -> dict[str, Any]:
    """Read a dataset folder and :func:`calibrate` the twin to one of its experiments.

    Args:
        dataset_dir: folder holding identification.csv (and optionally setup.json, whose
            ``h_s`` the records' step must match and whose actuator limit sets ``p_max_kpa``).
        experiment: the experiment (default: the first with an estimation record).
        holdout: see :func:`calibrate`.
    Returns:
        The content of twin.json: :func:`calibrate`'s, with the dataset's name and path, the
        experiment, the units, the declared contact sign and sample time, whether the records
        were resampled.
    Raises:
        FileNotFoundError: no such folder. DataError: a bad identification.csv or setup.json
        (naming the file and the column or key). ValueError: an unknown experiment.
    """
    dataset = input_dir(dataset_dir, parameter="DATASET_DIR")
    setup = load_setup(dataset)
    data = load_identification(dataset, resample_jitter=RESAMPLE_JITTER)
    names = [n for n, recs in data.items() if "estimation" in recs]
    name = experiment if experiment is not None else (names[0] if names else None)
    if name not in names:
        raise ValueError(
            f"experiment={experiment!r}: {dataset / FILENAME} has estimation records of {names}"
        )
    limits = setup.actuator_limits
    recs = data[name]
    top = max(r.p.max() for r in recs.values())
    twin = calibrate(
        recs["estimation"],
        recs.get("validation"),
        holdout=holdout,
        p_max_kpa=max(limits[1], top) if limits else None,
    )
    return {
        "dataset": dataset.name,
        "dataset_path": str(dataset),
        "experiment": name,
        "units": setup.units,
        "contact_sign_declared": setup.contact_sign,
        "h_s_declared": setup.h_s,
        "resampled": any(r.resampling.resampled for r in recs.values()),
        **twin,
    }
