"""Nothing silent: every bad input of issue 22 (items 3 and 5) ends in an error naming it.

Each case writes its dataset in ``tmp_path`` and calls a loader or the run command's checks in
this process (``--dry-run``: no notebook executes).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from kinesthetic.__main__ import main
from kinesthetic.io import (
    DataError,
    load_characterization,
    load_error_runs,
    load_identification,
    load_runs,
    load_setup,
)
from kinesthetic.run import chain

H = 0.15  # s


def _runs(folder, n=40, h=H, runs=("r1", "r2"), tasks=("free_motion", "firm_touch")):
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for run in runs:
        t = h * np.arange(n)
        ref = 5.0 + np.sin(t)
        y = ref - 0.1 * np.cos(3 * t)
        rows.append(
            pd.DataFrame(
                {
                    "run": run,
                    "t_s": t,
                    "ref": ref,
                    "y": y,
                    "error": ref - y,
                    "p_cmd_kpa": 10 + t,
                    "p_meas_kpa": 10 + t,
                    "mode": "track",
                    "touch": 0,
                }
            )
        )
    pd.concat(rows).to_csv(folder / "runs.csv", index=False)
    meta = pd.DataFrame(
        {"run": list(runs), "task": list(tasks), "reference_kind": "sinusoid", "seed": 1}
    )
    meta.to_csv(folder / "runs_meta.csv", index=False)
    return folder


def _setup(folder, **data):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "setup.json").write_text(json.dumps(data), encoding="utf-8")
    return folder


def _identification(folder, n=60, h=0.05, seed=0):
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    p = np.where(rng.random(n) > 0.5, 20.0, 10.0)
    y = 40 + np.convolve(p, [0.0, 0.5, 0.3])[:n] + rng.normal(0, 0.1, n)
    df = pd.DataFrame({"experiment": "prbs", "t_s": h * np.arange(n), "p_kpa": p, "y": y})
    df.to_csv(folder / "identification.csv", index=False)
    return folder


def _characterization(folder):
    folder.mkdir(parents=True, exist_ok=True)
    rows = [
        {"finger": "f1", "condition": "free", "object": "", "pressure_kpa": p, "R_curv_kohm": r}
        for p, r in zip(
            [0, 0, 10, 10, 20, 20, 30, 30], [40, 40.2, 45, 45.1, 51, 50.8, 58, 58.3], strict=True
        )
    ]
    pd.DataFrame(rows).to_csv(folder / "characterization.csv", index=False)
    return folder


def _dry_run(capsys, raw, tmp_path) -> tuple[int, str]:
    code = main(["run", str(raw), "--out", str(tmp_path / "out"), "--dry-run"])
    return code, capsys.readouterr().err


# item 3: time and units cross-checked


def test_runs_in_milliseconds_against_the_declared_h_s_are_named(tmp_path):
    raw = _runs(tmp_path / "ms", h=150.0)
    _setup(raw, h_s=H)
    with pytest.raises(DataError, match=r"runs\.csv \(run 'r1'\).*milliseconds"):
        load_runs(raw)


def test_a_step_other_than_setup_h_s_names_the_file_the_run_and_both_values(tmp_path):
    raw = _setup(_runs(tmp_path / "f", h=0.1), h_s=H)
    with pytest.raises(DataError) as err:
        load_runs(raw)
    msg = str(err.value)
    assert "runs.csv (run 'r1')" in msg and "0.1 s" in msg and "h_s = 0.15 s" in msg


def test_a_log_that_keeps_every_fourth_sample_is_accepted(tmp_path):
    raw = _setup(_runs(tmp_path / "f", h=4 * H), h_s=H)
    assert len(load_runs(raw).meta) == 2


def test_error_runs_in_milliseconds_are_named(tmp_path):
    raw = tmp_path / "e"
    raw.mkdir()
    t = 150.0 * np.arange(30)
    pd.DataFrame({"run": 1, "t_s": t, "ref": 1.0, "error": np.sin(t)}).to_csv(
        raw / "error_runs.csv", index=False
    )
    pd.DataFrame(
        {"run": [1], "role": ["free"], "reference_kind": ["constant"], "seed": [0]}
    ).to_csv(raw / "error_runs_meta.csv", index=False)
    with pytest.raises(DataError, match=r"error_runs\.csv \(run 1\).*look like milliseconds"):
        load_error_runs(raw)


def test_an_identification_step_other_than_h_s_is_named(tmp_path):
    raw = _setup(_identification(tmp_path / "i", h=0.05), h_s=0.2)
    with pytest.raises(DataError, match=r"experiment 'prbs'.*0\.05 s.*h_s = 0\.2 s"):
        load_identification(raw)


@pytest.mark.parametrize(
    "data, names",
    [
        ({"thresholds": {"triangel": 3.0}}, ["thresholds", "'triangel'", "'triangle'", "ramp"]),
        (
            {"controllers": {"pi": {"num": [1], "den": [1, -1], "h_s": 0.1, "limts": [0, 1]}}},
            ["controllers.pi", "'limts'", "did you mean 'limits'"],
        ),
        (
            {"scenes": {"s1": {"objects": [], "strat": {}}}},
            ["scenes.s1", "'strat'", "did you mean 'start'"],
        ),
        (
            {"scenes": {"s1": {"objects": [{"name": "box", "hieght_m": 0.1}]}}},
            ["scenes.s1.objects[0]", "'hieght_m'", "did you mean 'height_m'"],
        ),
        ({"units": {"yy": "mV"}}, ["units", "'yy'", "did you mean 'y'", "accepted: y, p, t"]),
        ({"units": {"t": "ms"}}, ["units.t", "'ms'", "seconds"]),
        ({"reproduce": "ch5"}, ["'reproduce'", "did you mean 'reproduces'"]),
    ],
)
def test_unknown_keys_inside_setup_json_are_errors_with_the_accepted_names(tmp_path, data, names):
    raw = _setup(tmp_path / "s", **data)
    with pytest.raises(DataError) as err:
        load_setup(raw)
    assert all(n in str(err.value) for n in names), str(err.value)


def test_the_run_command_stops_on_a_misspelled_threshold_kind(tmp_path, capsys):
    raw = _setup(_characterization(tmp_path / "f"), thresholds={"triangel": 3.0})
    code, err = _dry_run(capsys, raw, tmp_path)
    assert code == 2 and "setup.json" in err and "'triangel'" in err and "'triangle'" in err


# item 5: outliers, encodings, empty files, rows


def test_a_characterization_value_times_1e12_is_named_with_its_row(tmp_path):
    raw = _characterization(tmp_path / "c")
    df = pd.read_csv(raw / "characterization.csv", keep_default_na=False)
    df.loc[4, "R_curv_kohm"] *= 1e12
    df.to_csv(raw / "characterization.csv", index=False)
    with pytest.raises(DataError, match=r"characterization\.csv: column 'R_curv_kohm'.*data row 5"):
        load_characterization(raw)


def test_an_identification_value_of_1e12_is_named_with_its_row(tmp_path):
    raw = _identification(tmp_path / "i")
    df = pd.read_csv(raw / "identification.csv")
    df.loc[17, "y"] = 1e12
    df.to_csv(raw / "identification.csv", index=False)
    with pytest.raises(
        DataError, match=r"identification\.csv: column 'y' has the value 1e\+12 at data row 18"
    ):
        load_identification(raw)


def test_a_record_too_short_for_identification_names_the_file_and_experiment(tmp_path):
    raw = _identification(tmp_path / "i", n=5)
    with pytest.raises(DataError, match=r"identification\.csv \(experiment 'prbs'.*5 samples"):
        load_identification(raw)


def test_a_cp1252_csv_names_the_file_and_suggests_utf8(tmp_path, capsys):
    raw = _runs(tmp_path / "enc")
    meta = (raw / "runs_meta.csv").read_text(encoding="utf-8").replace("seed", "seed,note")
    meta = meta.replace(",1\n", ",1,Müller°\n")
    (raw / "runs_meta.csv").write_bytes(meta.encode("cp1252"))
    with pytest.raises(DataError, match=r"runs_meta\.csv: not UTF-8 text.*save the file as UTF-8"):
        load_runs(raw)
    code, err = _dry_run(capsys, raw, tmp_path)
    assert code == 2 and "runs_meta.csv: not UTF-8" in err


def test_an_empty_meta_file_says_which_file_is_empty(tmp_path, capsys):
    raw = _runs(tmp_path / "empty")
    (raw / "runs_meta.csv").write_text("")
    with pytest.raises(DataError, match=r"runs_meta\.csv: file is empty"):
        load_runs(raw)
    code, err = _dry_run(capsys, raw, tmp_path)
    assert code == 2 and "runs_meta.csv: file is empty" in err


def test_a_duplicate_time_in_the_last_run_is_reported_at_its_row_in_the_file(tmp_path):
    raw = _runs(tmp_path / "dup", n=40)
    df = pd.read_csv(raw / "runs.csv")
    df.loc[65, "t_s"] = df.loc[64, "t_s"]  # run r2, its 26th sample: data row 66 of the file
    df.to_csv(raw / "runs.csv", index=False)
    with pytest.raises(DataError, match=r"run 'r2'.*not increasing at data row 66 \(repeats"):
        load_runs(raw)


def test_inf_is_reported_with_its_row(tmp_path):
    raw = _runs(tmp_path / "inf")
    df = pd.read_csv(raw / "runs.csv")
    df["y"] = df["y"].astype(object)
    df.loc[7, "y"] = "inf"
    df.to_csv(raw / "runs.csv", index=False)
    with pytest.raises(DataError, match=r"column 'y' has an infinite value 'inf' at data row 8"):
        load_runs(raw)


# issue 21 item 3 (runner part): the one task vocabulary


def test_aliases_count_as_their_task_in_the_plan(tmp_path):
    raw = _runs(tmp_path / "alias", tasks=("free", "touch_firm"))
    keys = [s.key for s in chain.plan(raw, load_setup(raw)) if s.applies]
    assert keys == ["03", "06", "07"]


def test_a_task_no_notebook_knows_stops_the_plan_naming_the_run_and_the_accepted_names(
    tmp_path, capsys
):
    raw = _runs(tmp_path / "grasp", tasks=("free_motion", "grasp"))
    code, err = _dry_run(capsys, raw, tmp_path)
    assert code == 2 and "run 'r2' (data row 2): 'grasp'" in err
    assert "accepted: free_motion, tracking" in err and "touch_firm" in err


# item 5: bounded numerical loops


def _steep_fit(scale: float):
    from kinesthetic.sensing import static

    p = np.repeat([0.0, 10.0, 20.0, 30.0, 40.0], 3)
    y = scale * (0.8 * p + 0.01 * p**2) + np.tile([0.0, 0.1, -0.1], 5)
    return static.fit_poly(p, y, 2)


def test_a_lyapunov_run_on_a_slope_far_beyond_a_sensors_ends_in_a_clear_error():
    from kinesthetic.sensing import lyapunov

    fit = _steep_fit(1e12)  # what one characterization value ×1e12 made of notebook 01's fit
    with pytest.raises(ValueError, match=r"lyapunov_i_control: the loop rate .* exceeds 1e\+06"):
        lyapunov.lyapunov_i_control(fit, float(fit(30.0)), 0.5, 0.0, 20.0, p_bounds=(0.0, 40.0))


def test_a_lyapunov_run_stops_after_its_evaluation_budget(monkeypatch):
    from kinesthetic.sensing import lyapunov

    fit = _steep_fit(1.0)
    run = lyapunov.lyapunov_i_control(fit, float(fit(30.0)), 0.5, 0.0, 20.0, (0.0, 40.0))
    assert abs(run["e_kohm"].iloc[-1]) < 0.05 * abs(run["e_kohm"].iloc[0])  # converges normally
    monkeypatch.setattr(lyapunov, "MAX_EVALUATIONS", 50)
    with pytest.raises(ValueError, match=r"no solution after 50 evaluations \(reached t ="):
        lyapunov.lyapunov_i_control(fit, float(fit(30.0)), 0.5, 0.0, 20.0, (0.0, 40.0))


def test_a_repeated_time_in_the_second_identification_record_is_named_at_its_file_row(tmp_path):
    raw = _identification(tmp_path / "i", n=60)
    df = pd.read_csv(raw / "identification.csv")
    second = df.assign(experiment="prbs2")
    second.loc[40, "t_s"] = second.loc[39, "t_s"]  # the 41st sample of the second record
    pd.concat([df, second]).to_csv(raw / "identification.csv", index=False)
    with pytest.raises(DataError, match=r"experiment 'prbs2'.*not increasing at data row 101 "):
        load_identification(raw)


def test_a_settled_column_is_not_taken_for_an_outlier(tmp_path):
    from kinesthetic.io._validate import require_no_outliers

    y = np.r_[np.full(20, 40.0), 70.0 + 1e-12 * np.arange(580)]  # a noiseless step, settled
    zeros = np.r_[np.zeros(560), np.linspace(0.0, 3.0, 40)]  # mostly exactly 0: left alone
    require_no_outliers(pd.DataFrame({"y": y, "f": zeros}), ["y", "f"], "d.csv")
    with pytest.raises(DataError, match=r"d\.csv: column 'y' has the value 7e\+13 at data row 600"):
        require_no_outliers(pd.DataFrame({"y": np.r_[y[:-1], 7e13]}), ["y"], "d.csv")


def test_an_input_that_dwells_on_one_level_is_not_taken_for_an_outlier():
    from kinesthetic.io._validate import require_no_outliers

    p = np.r_[np.full(90, 8.5), np.full(10, 46.5)]  # MAD 0: the other level is not an outlier
    require_no_outliers(pd.DataFrame({"p_kpa": p}), ["p_kpa"], "d.csv")
    with pytest.raises(DataError, match=r"column 'p_kpa' has the value 8\.5e\+12 at data row 3"):
        require_no_outliers(
            pd.DataFrame({"p_kpa": np.r_[p[:2], 8.5e12, p[3:]]}), ["p_kpa"], "d.csv"
        )


# item 4: a parameter outside the range a committed notebook declares, through the command


def test_the_command_stops_on_a_value_outside_a_declared_range(tmp_path, capsys):
    from kinesthetic.paths import ROOT
    from kinesthetic.run import overrides

    nb03 = ROOT / "notebooks" / "03_touch_detection_curvature_only.ipynb"
    if "settle_band" not in overrides.ranges(nb03):
        pytest.skip("notebook 03 declares no range for settle_band")
    raw = _runs(tmp_path / "f", tasks=("tracking", "firm_touch"))
    code = main(
        ["run", str(raw), "--out", str(tmp_path / "o"), "-p", "settle_band", "-2", "--dry-run"]
    )
    err = capsys.readouterr().err
    assert code == 2 and "'settle_band' must be in (0, inf), got -2.0" in err and "03_touch" in err


def test_a_run_is_compared_with_the_h_s_of_the_controller_it_names(tmp_path):
    raw = _runs(tmp_path / "f", h=0.2)
    meta = pd.read_csv(raw / "runs_meta.csv").assign(controller=["slow", "fast"])
    meta.to_csv(raw / "runs_meta.csv", index=False)
    pi = {"num": [0.3, -0.2], "den": [1.0, -1.0]}
    _setup(raw, h_s=0.2, controllers={"slow": {**pi, "h_s": 0.2}, "fast": {**pi, "h_s": 0.15}})
    with pytest.raises(
        DataError,
        match=r"run 'r2'.*0\.2 s but setup\.json declares controller 'fast' h_s = 0\.15 s",
    ):
        load_runs(raw)


def test_confidence_1_5_is_refused_before_any_notebook_runs(tmp_path, capsys):
    from kinesthetic.paths import ROOT
    from kinesthetic.run import overrides

    nb04 = ROOT / "notebooks" / "04_arx_identification.ipynb"
    if "confidence" not in overrides.ranges(nb04):
        pytest.skip("notebook 04 declares no range for confidence")
    raw = _identification(tmp_path / "f")
    code = main(["run", str(raw), "--out", str(tmp_path / "o"), "-p", "confidence", "1.5"])
    err = capsys.readouterr().err
    assert code == 2 and "'confidence' must be in (0, 1), got 1.5" in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "o.partial").exists()
