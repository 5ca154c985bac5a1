"""kinesthetic.io.identification: the identification.csv contract and its errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from kinesthetic.io import DataError, load_identification


def frame(n=40, h=0.15, experiment="a", role="estimation", seed=0):
    rng = np.random.default_rng(seed)
    return pd.DataFrame(
        {
            "experiment": experiment,
            "role": role,
            "t_s": h * np.arange(n),
            "p_kpa": rng.choice([8.5, 46.5], n),
            "y": rng.normal(size=n),
        }
    )


def write(tmp_path, df):
    df.to_csv(tmp_path / "identification.csv", index=False)
    return tmp_path


def test_reads_records_by_experiment_and_role(tmp_path):
    df = pd.concat(
        [
            frame(),
            frame(30, role="validation", seed=1),
            frame(30, h=0.05, experiment="tap", role="impulse").assign(p_kpa=0.0),
        ]
    )
    data = load_identification(write(tmp_path, df))
    assert list(data) == ["a", "tap"]
    assert set(data["a"]) == {"estimation", "validation"}
    rec = data["a"]["estimation"]
    assert len(rec) == 40 and rec.dt_s == pytest.approx(0.15)
    np.testing.assert_array_equal(rec.p, df["p_kpa"].to_numpy()[:40])
    assert data["tap"]["impulse"].dt_s == pytest.approx(0.05)


def test_role_defaults_to_estimation_and_dimensionless_inputs_are_accepted(tmp_path):
    df = frame().drop(columns="role")
    df["p_kpa"] = np.where(df["p_kpa"] > 20, 2.0, 0.0)  # Ch. 6: p ∈ [0, 2], no unit
    data = load_identification(write(tmp_path, df))
    assert list(data["a"]) == ["estimation"]
    assert set(np.unique(data["a"]["estimation"].p)) <= {0.0, 2.0}


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d.rename(columns={"p_kpa": "p_kPa"}), "misspelled"),
        (lambda d: d.drop(columns="y"), "missing column 'y'"),
        (lambda d: d.assign(y=d["y"].where(d.index != 4)), "NaN value at data row 5"),
        (lambda d: d.assign(role="estimate"), "unknown value 'estimate'"),
        (lambda d: d.assign(experiment=""), "'experiment' is empty"),
        (lambda d: d.assign(t_s=d["t_s"].where(d.index != 7, 1.1)), "irregular sample time"),
        (lambda d: d.assign(t_s=d["t_s"][::-1].to_numpy()), "not increasing"),
        (lambda d: d.assign(p_kpa=27.5), "'p_kpa' is constant"),
    ],
)
def test_bad_files(tmp_path, edit, match):
    with pytest.raises(DataError, match=match):
        load_identification(write(tmp_path, edit(frame())))


def test_errors_name_the_file_and_experiment(tmp_path):
    df = frame().assign(t_s=lambda d: d["t_s"].where(d.index != 7, 1.1))
    with pytest.raises(
        DataError, match=r"identification\.csv \(experiment 'a', role 'estimation'\)"
    ):
        load_identification(write(tmp_path, df))


def test_validation_needs_estimation_and_equal_sample_time(tmp_path):
    with pytest.raises(DataError, match="no estimation record"):
        load_identification(write(tmp_path, frame(role="validation")))
    df = pd.concat([frame(), frame(40, h=0.1, role="validation")])
    with pytest.raises(DataError, match="must be equal"):
        load_identification(write(tmp_path, df))
    df = pd.concat(
        [frame(5), frame(5, experiment="b"), frame(5, seed=3).assign(t_s=lambda d: d.t_s + 5)]
    )
    with pytest.raises(DataError, match="not contiguous"):
        load_identification(write(tmp_path, df))


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match="file not found"):
        load_identification(tmp_path)


def test_logger_jitter_is_refused_by_default_and_resampled_on_request(tmp_path):
    rng = np.random.default_rng(4)
    df = frame(200, h=0.05)
    df["t_s"] = df["t_s"] + np.r_[0.0, rng.uniform(-0.002, 0.002, 199)]  # ±2 ms on 50 ms
    raw = write(tmp_path, df)
    with pytest.raises(
        DataError,
        match=r"experiment 'a', role 'estimation'\): column 't_s': irregular sample time, "
        r"largest deviation [5-8]\.?\d* % of the median step",
    ):
        load_identification(raw)
    rec = load_identification(raw, resample_jitter=0.1)["a"]["estimation"]
    assert rec.resampling.resampled and rec.resampling.max_deviation <= 0.08 + 1e-9
    np.testing.assert_allclose(np.diff(rec.t_s), rec.dt_s, rtol=1e-9)
    assert rec.dt_s == pytest.approx(0.05, rel=0.01) and len(rec) in (199, 200)
    assert (
        load_identification(write(tmp_path, frame(200, h=0.05)))["a"][
            "estimation"
        ].resampling.resampled
        is False
    )


def test_time_logged_in_milliseconds_is_named(tmp_path):
    df = frame(100, h=50.0)  # t_s = 0, 50, 100, … : a 50 ms logger writing ms
    with pytest.raises(
        DataError,
        match=r"column 't_s': median sample step 50 s is above 1 s; the values \(0 … 4950\) "
        r"look like milliseconds",
    ):
        load_identification(write(tmp_path, df))
