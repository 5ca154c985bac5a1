"""runs.csv + runs_meta.csv loader, and the committed ch5_closed_loop dataset."""

from __future__ import annotations

import pandas as pd
import pytest

from kinesthetic.io import DataError, load_runs
from kinesthetic.io.runs import log_columns
from kinesthetic.paths import RAW_DIR

DATASET = RAW_DIR / "ch5_closed_loop"


def _write(tmp_path, samples: pd.DataFrame, meta: pd.DataFrame):
    samples.to_csv(tmp_path / "runs.csv", index=False)
    meta.to_csv(tmp_path / "runs_meta.csv", index=False)
    return tmp_path


def _tiny(unit="kpa"):
    pc, pm = ("p_cmd_kpa", "p_meas_kpa") if unit else ("p_cmd", "p_meas")
    s = pd.DataFrame(
        {
            "run": ["a"] * 3 + ["b"] * 3,
            "t_s": [0, 0.2, 0.4] * 2,
            "ref": [1.0, 2, 3, 1, 2, 3],
            "y": [0.5, 1.5, 2.5, 1, 1, 1],
            "error": [0.5, 0.5, 0.5, 0, 1, 2],
            pc: 1.0,
            pm: 1.0,
            "mode": "track",
            "touch": [0, 0, 0, 0, 1, 1],
            "contact_truth": ["False"] * 4 + ["True"] * 2,
        }
    )
    m = pd.DataFrame(
        {
            "run": ["a", "b"],
            "task": ["free", "touch_firm"],
            "reference_kind": ["sinusoid", "sinusoid"],
            "seed": [0, 1],
            "period_s": [4, 4],
            "orientation": ["down", "down"],
        }
    )
    return s, m


def test_loads_both_pressure_namings_and_optional_columns(tmp_path):
    s, m = _tiny()
    rs = load_runs(_write(tmp_path, s, m))
    assert rs.pressure_unit == "kpa" and rs.p_cmd == "p_cmd_kpa"
    assert rs.run("b")["touch"].tolist() == [False, True, True]
    assert rs.samples["contact_truth"].dtype == bool
    assert rs.select(task="free") == ["a"]
    with pytest.raises(KeyError, match="runs_meta has no column 'role'"):
        rs.select(role="free")
    s2, m2 = _tiny(unit="")
    for c in ("contact_force_n", "x_m", "y_m", "z_m", "roll_rad"):
        s2[c] = 0.0
    d2 = tmp_path / "mj"
    d2.mkdir()
    rs2 = load_runs(_write(d2, s2, m2))
    assert rs2.pressure_unit == "" and rs2.p_meas == "p_meas" and "roll_rad" in rs2.samples


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda s, m: (s.rename(columns={"error": "eror"}), m), "misspelled"),
        (lambda s, m: (s.assign(touch=["0", "0", "yes", "0", "1", "1"]), m), "touch"),
        (lambda s, m: (s, m.assign(reference_kind=["sawtooth", "sinusoid"])), "reference_kind"),
        (lambda s, m: (s, m.iloc[:1]), "has no row"),
        (lambda s, m: (s.assign(t_s=[0, 0.2, 0.1, 0, 0.2, 0.4]), m), "not increasing"),
        (lambda s, m: (s.assign(error=[0.5, 0.5, 0.9, 0, 1, 2]), m), "ref − y"),
        (lambda s, m: (s.assign(p_cmd=1.0, p_meas=1.0), m), "exactly one naming"),
        (lambda s, m: (s.assign(y=[0.5, None, 2.5, 1, 1, 1]), m), "NaN"),
        (lambda s, m: (s, pd.concat([m, m.iloc[:1]])), "twice"),
        (
            lambda s, m: (s[s["run"] == "a"], m),
            r"runs_meta\.csv: run 'b' has no samples in runs\.csv",
        ),
        (
            lambda s, m: (s, m.assign(threshold=["", "high"])),
            r"'threshold' has a non-numeric value 'high' at data row 2",
        ),
        (lambda s, m: (s.assign(t_s=[0, 0.1, 0.3, 0, 0.1, 0.2]), m), r"runs\.csv \(run 'a'\)"),
    ],
)
def test_bad_input(tmp_path, edit, match):
    s, m = edit(*_tiny())
    with pytest.raises(DataError, match=match):
        load_runs(_write(tmp_path, s, m))


def test_missing_folder_names_the_parameter(tmp_path):
    with pytest.raises(FileNotFoundError, match="raw_dir"):
        load_runs(tmp_path / "nope")
    with pytest.raises(DataError, match="file not found"):
        load_runs(tmp_path)


def test_committed_dataset_loads_and_covers_the_tasks():
    rs = load_runs(DATASET)
    assert set(rs.meta["task_logged"]) == {
        "tracking",
        "saturation",
        "free",
        "touch_light",
        "touch_firm",
    }
    # the Ch. 5 names are aliases of the one vocabulary (kinesthetic.io.tasks)
    assert set(rs.meta["task"]) == {
        "tracking",
        "saturation",
        "free_motion",
        "light_touch",
        "firm_touch",
    }
    assert set(rs.meta.loc[rs.select(task="tracking"), "orientation"]) == {"down", "side", "up"}
    assert sum((DATASET / f).stat().st_size for f in ("runs.csv", "runs_meta.csv")) < 2_000_000
    assert "SIMULATED" in (DATASET / "README.md").read_text()


def test_threshold_may_be_empty_but_not_text(tmp_path):
    s, m = _tiny()
    m["threshold"] = ["", "33"]
    rs = load_runs(_write(tmp_path, s, m))
    assert pd.isna(rs.meta.loc["a", "threshold"]) and rs.meta.loc["b", "threshold"] == 33.0
    m["threshold"] = ["high", "33"]
    with pytest.raises(DataError, match="threshold"):
        load_runs(_write(tmp_path, s, m))


def test_an_unknown_task_is_named_with_the_accepted_ones(tmp_path):
    samples, meta = _tiny()
    meta.loc[0, "task"] = "draging"
    _write(tmp_path, samples, meta)
    with pytest.raises(
        DataError, match=r"data row 1, column 'task'.*'draging'.*'drag'.*'touch_firm'"
    ):
        load_runs(tmp_path)


def test_a_log_without_an_onboard_flag_loads_as_no_detections(tmp_path):
    samples, meta = _tiny()
    _write(tmp_path, samples.drop(columns="touch"), meta)
    rs = load_runs(tmp_path)
    assert not rs.has_touch_flag
    assert not rs.samples["touch"].any()
    _write(tmp_path, samples, meta)
    assert load_runs(tmp_path).has_touch_flag


def test_log_columns_follow_the_documented_order_and_load_back(tmp_path):
    # SPEC §8 / the module docstring: run, t_s, ref, y, error, the pressures, mode, then optional
    cols = log_columns("", "x_m", "touch")  # asked out of order: written in the format's order
    assert cols == ["run", "t_s", "ref", "y", "error", "p_cmd", "p_meas", "mode", "touch", "x_m"]
    assert log_columns()[5:7] == ["p_cmd_kpa", "p_meas_kpa"]
    samples, meta = _tiny()
    _write(tmp_path, samples[log_columns("kpa", "touch")], meta)
    assert list(load_runs(tmp_path).samples.columns[:9]) == log_columns("kpa", "touch")
    with pytest.raises(ValueError, match=r"\['roll'\] are not optional"):
        log_columns("kpa", "roll")
    with pytest.raises(ValueError, match="pressure='psi'"):
        log_columns("psi")
