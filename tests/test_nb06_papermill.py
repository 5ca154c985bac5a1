"""Notebook 06 run by papermill: on a small copy of the shipped datasets (reproduction), and on a
finger the repository never simulated, written here by its own small generator (your-finger mode)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest
from scipy import signal, stats

from kinesthetic.ledger import collect as ledger
from kinesthetic.ledger import report
from kinesthetic.paths import RAW_DIR, ROOT
from notebook_run import execute

NB = ROOT / "notebooks" / "06_error_distributions_thresholds.ipynb"


def _copy(src, dst, names, keep):
    dst.mkdir()
    for name in names:
        df = pd.read_csv(src / name, dtype=str, keep_default_na=False)
        df[df["run"].isin(keep)].to_csv(dst / name, index=False)


def test_nb06_on_small_datasets(tmp_path):
    meta6 = pd.read_csv(RAW_DIR / "ch6_multilink" / "runs_meta.csv")
    _copy(
        RAW_DIR / "ch6_multilink",
        tmp_path / "ch6",
        ["runs.csv", "runs_meta.csv"],
        set(meta6.loc[meta6["task"] == "free_motion", "run"]),
    )
    meta7 = pd.read_csv(RAW_DIR / "ch7_free_motion" / "error_runs_meta.csv")
    keep = set()
    for (role, _kind), g in meta7.groupby(["role", "reference_kind"]):
        keep |= set(g["run"].astype(str).iloc[: 16 if role == "free" else 8])
    _copy(
        RAW_DIR / "ch7_free_motion",
        tmp_path / "ch7",
        ["error_runs.csv", "error_runs_meta.csv"],
        keep,
    )
    for name in ("runs.csv", "runs_meta.csv", "setup.json"):
        (tmp_path / "ch7" / name).write_bytes((RAW_DIR / "ch7_free_motion" / name).read_bytes())
    _copy(
        RAW_DIR / "ch6_free_errors",
        tmp_path / "ch6_errors",
        ["error_runs.csv", "error_runs_meta.csv"],
        {str(i) for i in range(20)},
    )  # one repeat of the 20 suite runs: 6 constant, 14 triangle
    res = execute(
        NB,
        tmp_path,
        **{
            "raw_dir": str(tmp_path / "ch7"),
            "raw_dir_ch6": str(tmp_path / "ch6"),
            "raw_dir_ch6_errors": str(tmp_path / "ch6_errors"),
            "raw_dir_ch7_orientations": str(RAW_DIR / "ch7_orientations"),
            "processed_dir": str(tmp_path / "processed"),
            "figures_dir": str(tmp_path / "figures"),
            "smoke": False,
        },
    )
    assert res["mode"] == "reproduction"
    assert res["max_free_error"]["ch6"]["triangle"] == pytest.approx(
        2.5, abs=0.2
    )  # §6.4.2 |e_max| = 2.5
    assert res["max_free_error"]["ch7"]["constant"] == pytest.approx(2.7, abs=0.3)  # §7.5.2
    assert res["max_free_error"]["ch7"]["triangle"] == pytest.approx(20.4, abs=0.5)
    assert res["threshold"] == {
        "ch6": {"constant": 1.0, "triangle": 3.0},
        "ch7": {"constant": 4.0, "triangle": 22.0},
    }
    fa = res["false_alarm_rate"]["ch7"]["triangle"]
    assert fa["per_run"]["n"] == 16 and fa["per_run"]["k"] == 0
    assert fa["per_run"]["high"] == pytest.approx(
        1 - 0.025 ** (1 / 16), rel=1e-6
    )  # Clopper–Pearson, 0 of 16
    assert res["false_alarm_rate"]["ch6"]["constant"]["per_run"]["n"] == 6
    assert res["false_alarm_rate"]["ch6"]["triangle"]["per_run"] == pytest.approx(
        {"k": 0, "n": 14, "rate": 0.0, "low": 0.0, "high": 1 - 0.025 ** (1 / 14)}
    )
    det = res["detectors"]["triangle"]
    assert (
        det["model"]["threshold"] < det["fixed"]["threshold"] / 4
    )  # the corner errors are predicted
    # the physics contact runs (arm axes z, y, x, z, y, x, z, y): the three frontal pushes (z) bend the
    # finger further, an opposite-sign event the one-sided detectors miss; the rest are met within a sample
    assert det["fixed"]["contacts"] == 8 and det["model"]["missed"] == det["cusum"]["missed"] == 3
    assert det["model"]["median_delay_s"] <= det["fixed"]["median_delay_s"] <= 0.3
    assert res["ch7_reference"]["error_to_span"] == pytest.approx(0.1, abs=0.01)
    assert len(list((tmp_path / "figures").glob("06_*.png"))) == 7  # with Fig. 6.9 and Fig. 7.6
    # Fig. 7.6: the type-2 loop settles between the triangle's corners (the noise band, < 4 kΩ), not the
    # sinusoid's; gravity shifts the pressure (the physics: up − down ≈ 12 kPa) inside 0–50 kPa
    runs = {(r["reference_kind"], r["orientation"]): r for r in res["ch7_orientations"]}
    assert len(runs) == 6
    before = "max |e| in the 1 s before a change (kΩ)"
    for o in ("down", "side", "up"):
        assert runs[("triangle", o)][before] < 4.0 < runs[("sinusoid", o)][before]
        assert (
            15.0 < runs[("triangle", o)]["max |e| (kΩ)"] < 25.0
        )  # ≈ 10 % of the 193 kΩ span at the corners
        assert (
            0.0 < runs[("triangle", o)]["p min (kPa)"]
            and runs[("triangle", o)]["p max (kPa)"] < 50.0
        )
    # gravity from the physics finger's mass: "up" commands ≈ 12 kPa more than "down"
    assert (
        10.0
        < runs[("triangle", "up")]["p max (kPa)"] - runs[("triangle", "down")]["p max (kPa)"]
        < 15.0
    )
    tables = {
        t["table"]: pd.DataFrame(t["checks"]) for t in ledger.tables_of(tmp_path / "out.ipynb")
    }
    assert sorted(tables) == ["Ch. 6", "Ch. 7"]
    status = {k: set(g["status"]) for k, g in pd.concat(tables.values()).groupby("key")}
    assert status["ch7.pressure_within_working_range"] == {report.STATUS_OK}
    assert status["ch7.error_settles_between_direction_changes"] == {
        report.STATUS_OK,
        report.STATUS_DIFFERS,
    }
    assert (
        status["ch6.threshold_constant"]
        == status["ch7.threshold_constant_kohm"]
        == {report.STATUS_DIFFERS}
    )
    assert (
        status["ch6.shorter_period_larger_error"]
        == status["ch6.arm_motion_little_effect"]
        == {report.STATUS_OK}
    )
    assert status["ch7.max_free_error_periodic_kohm"] == {report.STATUS_CALIBRATED}


# --- a finger the repository never simulated ----------------------------------------------------
H = 0.1  # s
SETTLE = 3.0  # s: 2 s lead-in + 1 s
MARGIN = 0.2
NUM_D, DEN_D = [0.8, -0.6], [1.0, -1.0]  # PI controller D(z)
NUM_G, DEN_G = [0.5], [1.0, -0.8]  # first-order plant G(z)
B_S = np.polymul(DEN_D, DEN_G)  # S = 1/(1 + D G) as polynomials
A_S = np.polyadd(B_S, np.polymul(NUM_D, NUM_G))
NOISE = 0.3  # mV


def _reference(kind: str, t: np.ndarray, level: float) -> np.ndarray:
    lead = np.clip(t / 2.0, 0.0, 1.0)
    if kind == "sinusoid":
        return lead * level + (t > 2.0) * 15.0 * np.sin(2 * np.pi * (t - 2.0) / 3.0)
    return lead * level + 4.0 * np.maximum(t - 2.0, 0.0)  # ramp at 4 mV/s


def _run_log(
    kind: str, seed: int, onset: float | None = None, n: int = 120, sign: int = 1
) -> pd.DataFrame:
    """One run; ``sign`` −1 is the mirror image (the reading falls as the finger curls)."""
    rng = np.random.default_rng(seed)
    t = H * np.arange(n)
    ref = _reference(kind, t, level=60.0 + 10.0 * rng.uniform())
    e = signal.lfilter(B_S, A_S, ref) + NOISE * rng.standard_normal(n)
    if onset is not None:
        e = e + np.where(t >= onset, 6.0 * (t - onset), 0.0)  # blocked: the error grows at 6 mV/s
    return pd.DataFrame({"t_s": np.round(t, 6), "ref": sign * ref, "error": sign * e})


def _write_finger(
    folder, with_runs: bool, with_error_runs: bool, with_setup: bool, sign: int = 1
) -> None:
    folder.mkdir()
    if with_runs:
        logs, meta = [], []
        for i, (kind, task) in enumerate(
            [("sinusoid", "free_motion")] * 3
            + [("ramp", "free_motion")] * 3
            + [("sinusoid", "firm_touch")]
        ):
            name = f"wave{i}_{kind}" if task == "free_motion" else "poke_test"
            log = _run_log(kind, 100 + i, onset=6.0 if task == "firm_touch" else None, sign=sign)
            log["y"] = log["ref"] - log["error"]
            log["p_cmd"] = log["p_meas"] = signal.lfilter(
                sign * np.array(NUM_D), DEN_D, log["error"]
            )
            logs.append(log.assign(run=name, mode="track", touch=0))
            meta.append({"run": name, "task": task, "reference_kind": kind, "seed": 100 + i})
        runs = pd.concat(logs, ignore_index=True)
        runs[["run", "t_s", "ref", "y", "error", "p_cmd", "p_meas", "mode", "touch"]].to_csv(
            folder / "runs.csv", index=False
        )
        pd.DataFrame(meta).to_csv(folder / "runs_meta.csv", index=False)
    if with_error_runs:
        logs, meta = [], []
        for kind in ("sinusoid", "ramp"):
            for role, count in (("free", 12), ("contact", 4)):
                for _ in range(count):
                    rid = 7 + 3 * len(meta)  # ids of its own, not 0..n−1
                    onset = 5.0 + 0.5 * (rid % 5) if role == "contact" else None
                    logs.append(_run_log(kind, rid, onset, sign=sign).assign(run=rid))
                    meta.append({"run": rid, "role": role, "reference_kind": kind, "seed": rid})
        pd.concat(logs, ignore_index=True)[["run", "t_s", "ref", "error"]].to_csv(
            folder / "error_runs.csv", index=False
        )
        pd.DataFrame(meta).to_csv(folder / "error_runs_meta.csv", index=False)
    if with_setup:
        (folder / "setup.json").write_text(
            json.dumps(
                {
                    "description": "a test finger: PI on a first-order plant, millivolt sensor",
                    "units": {"y": "mV", "p": "V"},
                    "h_s": H,
                    "thresholds": {"sinusoid": 9.0, "ramp": 2.0},
                    "controllers": {
                        "pi": {"num": [sign * c for c in NUM_D], "den": DEN_D, "h_s": H}
                    },
                    "extra": {"plant": {"num": [sign * c for c in NUM_G], "den": DEN_G, "h_s": H}},
                }
            )
        )


def _expected(folder, source: str) -> tuple[dict, dict]:
    """Independent of the notebook: per kind the watched free errors of each free run of ``source``."""
    if source == "runs.csv":
        s, m = pd.read_csv(folder / "runs.csv"), pd.read_csv(folder / "runs_meta.csv")
        free = m[m["task"] == "free_motion"]
    else:
        s, m = pd.read_csv(folder / "error_runs.csv"), pd.read_csv(folder / "error_runs_meta.csv")
        free = m[m["role"] == "free"]
    s = s[s["t_s"] > SETTLE]
    per_run = {
        kind: [s.loc[s["run"] == r, "error"].abs().max() for r in g["run"]]
        for kind, g in free.groupby("reference_kind")
    }
    return {k: max(v) for k, v in per_run.items()}, per_run


def _check_false_alarms(entry: dict, run_maxima: list, threshold: float) -> None:
    k, n = sum(m > threshold for m in run_maxima), len(run_maxima)
    assert entry["threshold"] == pytest.approx(threshold, rel=1e-12)
    assert (entry["per_run"]["k"], entry["per_run"]["n"]) == (k, n)
    high = 1.0 if k == n else stats.beta.ppf(0.975, k + 1, n - k)  # Clopper–Pearson, 95 %
    assert entry["per_run"]["high"] == pytest.approx(high, rel=1e-6)


def _run_finger(tmp_path, files: str, sign: int = 1) -> dict:
    """Notebook 06 on a finger written with ``files`` into ``tmp_path/my_finger``."""
    both, runs_only = files.startswith("runs+"), files.startswith("runs only")
    folder = tmp_path / "my_finger"
    _write_finger(
        folder,
        with_runs=both or runs_only,
        with_error_runs=not runs_only,
        with_setup=both,
        sign=sign,
    )
    return execute(
        NB,
        tmp_path,
        raw_dir=str(folder),
        processed_dir=str(tmp_path / "processed"),
        figures_dir=str(tmp_path / "figures"),
        settled_after_s=SETTLE,
        rule_margin=MARGIN,
        smoke=False,
    )


@pytest.fixture(scope="module")
def rising(tmp_path_factory):
    """The finger with every file (sign +1): one execution read by two tests."""
    tmp = tmp_path_factory.mktemp("rising")
    return tmp, _run_finger(tmp, "runs+error_runs+setup")


@pytest.mark.parametrize(
    "files", ["runs+error_runs+setup", "error_runs only, no setup.json", "runs only, no setup.json"]
)
def test_nb06_on_a_finger_it_never_simulated(tmp_path, files, rising):
    both, runs_only = files.startswith("runs+"), files.startswith("runs only")
    if both:
        tmp_path, res = rising
    else:
        res = _run_finger(tmp_path, files)
    folder = tmp_path / "my_finger"
    assert res["mode"] == "your finger" and not res["has_contact_truth"]
    assert "ch7_reference" not in res and "ch6" not in res["max_free_error"]
    top, _ = _expected(
        folder, "error_runs.csv" if files.startswith("error") else "runs.csv"
    )  # the table: the suite if any
    _, fa_runs = _expected(
        folder, "runs.csv" if runs_only else "error_runs.csv"
    )  # false alarms: the free error runs if any
    assert set(res["max_free_error"]) == {"sinusoid", "ramp"}
    for kind in ("sinusoid", "ramp"):
        assert res["max_free_error"][kind] == pytest.approx(top[kind], rel=1e-9)
        assert res["threshold"][kind] == pytest.approx(top[kind] * (1 + MARGIN), rel=1e-9)
        _check_false_alarms(
            res["false_alarm_rate"][kind]["rule"], fa_runs[kind], top[kind] * (1 + MARGIN)
        )
        _check_false_alarms(res["false_alarm_rate"][kind]["max"], fa_runs[kind], top[kind])
    figures = sorted(p.name for p in (tmp_path / "figures").glob("*.png"))
    if both:
        assert res["threshold_declared"] == {"sinusoid": 9.0, "ramp": 2.0} and res["unit_y"] == "mV"
        _check_false_alarms(res["false_alarm_rate"]["ramp"]["declared"], fa_runs["ramp"], 2.0)
        # the loop model predicts the sinusoid's error: the residual threshold is the noise's, far below |e|'s
        det = res["detectors"]["sinusoid"]
        assert det["model"]["threshold"] < det["fixed"]["threshold"] / 2
        assert det["model"]["threshold"] == pytest.approx(
            4 * NOISE, rel=0.5
        )  # ≈ 3–4 σ over 6 runs × 90 samples
        assert (
            det["model"]["contact_runs_alarmed"] == {"k": 4, "n": 4}
            and "median_delay_s" not in det["model"]
        )
        assert figures == ["06_error_histograms.png", "06_model_residual.png"]
    else:
        assert (
            res["threshold_declared"] == {} and res["detectors"] == {}
        )  # nothing declared: no model
        assert figures == ["06_error_histograms.png"]


def test_nb06_falling_finger_thresholds_equal_its_rising_mirror(tmp_path, rising):
    """Mirror images (sign −1: G and D negated, every signal negated, the same noise): the same
    look-up table, false alarms and residual-detector thresholds, to the CSV's rounding."""
    rise, fall = rising[1], _run_finger(tmp_path, "runs+error_runs+setup", sign=-1)
    assert rise["contact_sign"]["sign"] == 1 and fall["contact_sign"]["sign"] == -1
    tol = {"rel": 1e-6}  # the CSV keeps the default float_format: rounding only
    for kind in ("sinusoid", "ramp"):
        assert fall["threshold"][kind] == pytest.approx(rise["threshold"][kind], **tol)
        for which in ("rule", "max", "declared"):
            f, r = fall["false_alarm_rate"][kind][which], rise["false_alarm_rate"][kind][which]
            assert f["per_run"] == pytest.approx(r["per_run"], **tol)
        for det in ("fixed", "model", "cusum"):
            f, r = fall["detectors"][kind][det], rise["detectors"][kind][det]
            assert f["threshold"] == pytest.approx(r["threshold"], **tol)
            assert f["contact_runs_alarmed"] == r["contact_runs_alarmed"]
    assert fall["opposite_events"] == rise["opposite_events"]
    assert [s["value"] for s in fall["summary"][:-1]] == [s["value"] for s in rise["summary"][:-1]]


def test_nb06_parameter_typo_stops_naming_it(tmp_path):
    folder = tmp_path / "my_finger"
    _write_finger(folder, with_runs=False, with_error_runs=True, with_setup=False)
    with pytest.raises(
        pm.PapermillExecutionError,
        match=r"unknown parameter 'rule_margni' \(did you mean 'rule_margin'\?\)",
    ):
        pm.execute_notebook(
            str(NB),
            str(tmp_path / "out.ipynb"),
            kernel_name="python3",
            cwd=str(tmp_path),
            parameters={
                "raw_dir": str(folder),
                "processed_dir": str(tmp_path / "processed"),
                "figures_dir": str(tmp_path / "figures"),
                "rule_margni": 0.3,
            },
            progress_bar=False,
        )
    assert not (tmp_path / "processed").exists()
