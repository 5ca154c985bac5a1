"""kinesthetic.sim.twin and ``python -m kinesthetic twin``: the Ch. 7 MuJoCo soft finger calibrated
to a user's identification records (§7.4–7.5, Eq. 7.10–7.11).

Generated fingers with known physics (SoftFinger itself, other parameters than the shipped
calibration, measurement noise) are recovered within stated bounds; the shipped realistic finger
(a model the twin does not contain) is scored against the ARX model on the same samples; bad
input ends in exit status 2 naming the file, column or folder. Smoke sizes: short records.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("mujoco")

from kinesthetic.__main__ import main  # noqa: E402
from kinesthetic.ident.sysid import prbs  # noqa: E402
from kinesthetic.io import load_identification  # noqa: E402
from kinesthetic.paths import RAW_DIR  # noqa: E402
from kinesthetic.sim import twin  # noqa: E402
from kinesthetic.sim.plants import soft_finger as sf  # noqa: E402

H_S = 0.15  # §7.4
N = 160  # samples (24 s): 2/3 estimation, the last third held out
K0, LAG0 = sf.SEGMENT_STIFFNESS_NM_RAD, sf.SEGMENT_DAMPING_NMS_RAD / sf.SEGMENT_STIFFNESS_NM_RAD
#: recovery bound (relative) on the stiffness, both lags and the sensor gain. With the
#: generator's own physics step the noise-free fit recovers them to 1e-9, so what is left is the
#: 0.4 kΩ noise on a 160-sample record (≈ 0.1–0.5 % here); the first stage alone (10 ms step) is
#: ≈ 10 % off in stiffness and gain, so a twin left at that stage fails the bound
REL = 0.05
OFFSET_ABS_KOHM = 3.0  # the offset, absolute: ±1 % of its 240–300 kΩ
FIT_MIN_PCT = 99.0  # the twin's validation fit on its own kind of finger (the noise floor ≈ 99.9)


def _truth(stiffness: float, lag: float, regulator: float, **sensor) -> dict:
    k = stiffness * K0
    return {
        "segment_stiffness_nm_rad": k,
        "segment_damping_nms_rad": k * lag * LAG0,
        "regulator_tau_s": regulator * sf.REGULATOR_TAU_S,
        **sensor,
    }


def _dataset(folder, truth: dict, seed: int, setup: dict | None = None):
    """A SPEC §8 dataset folder: a PRBS of Eq. (7.6) from rest, the finger's noisy reading."""
    folder.mkdir()
    p = prbs(N, 27.5, 19.0, 0.5, np.random.default_rng(seed))
    f = sf.SoftFinger(seed=seed, **truth)
    y = [f.reset()] + [f.step(float(x)) for x in p[:-1]]  # row k: y read before p[k] acts
    pd.DataFrame(
        {"experiment": "prbs", "role": "estimation", "t_s": H_S * np.arange(N), "p_kpa": p, "y": y}
    ).to_csv(folder / "identification.csv", index=False)
    setup = {"schema": 1, "h_s": H_S, "units": {"y": "kOhm", "p": "kPa"}, **(setup or {})}
    (folder / "setup.json").write_text(json.dumps(setup), encoding="utf-8")
    return folder


def _assert_recovered(tw: dict, truth: dict) -> None:
    ph = tw["physics"]
    lag = truth["segment_damping_nms_rad"] / truth["segment_stiffness_nm_rad"]
    assert tw["finger_lag_s"] == pytest.approx(lag, rel=REL)
    for key in ("segment_stiffness_nm_rad", "regulator_tau_s", "sensor_gain_kohm_m"):
        assert ph[key] == pytest.approx(truth[key], rel=REL), key
    assert ph["sensor_offset_kohm"] == pytest.approx(
        truth["sensor_offset_kohm"], abs=OFFSET_ABS_KOHM
    )
    assert ph["sign"] == tw["sign"] == truth.get("sign", 1)
    assert tw["input_delay_samples"] == 0
    assert tw["fit"]["twin_validation_percent"] >= FIT_MIN_PCT
    # on its own kind of finger the twin is at least as good as the ARX model (0.5 points slack)
    assert tw["fit"]["twin_validation_percent"] >= tw["fit"]["arx_validation_percent"] - 0.5


def test_a_stiffer_faster_finger_is_recovered(tmp_path):
    truth = _truth(1.3, 0.7, 0.7, sensor_gain_kohm_m=70.0, sensor_offset_kohm=-240.0)
    tw = twin.calibrate_dataset(_dataset(tmp_path / "stiff", truth, seed=5))
    _assert_recovered(tw, truth)
    assert tw["h_s"] == pytest.approx(H_S) and tw["physics"]["timestep_s"] == pytest.approx(0.003)
    assert tw["fit"]["validation"].startswith("the last")


def test_the_command_recovers_a_falling_reading_from_rest(tmp_path, capsys):
    """Sign −1: the reading falls as the finger curls, from a rest level far from 0."""
    truth = _truth(
        0.8, 1.4, 1.2, sensor_gain_kohm_m=90.0, sensor_offset_kohm=-300.0, sign=-1
    )  # at rest it reads ≈ +290 kΩ
    data = _dataset(tmp_path / "falling", truth, seed=8, setup={"contact_sign": -1})
    out = tmp_path / "out"
    assert main(["twin", str(data), "--out", str(out)]) == 0
    assert "twin validation fit" in capsys.readouterr().out
    tw = twin.read_twin(out / "twin.json")
    _assert_recovered(tw, truth)
    assert tw["dataset"] == "falling" and tw["contact_sign_declared"] == -1
    assert tw["mujoco_version"] == sf.MUJOCO_VERSION and tw["written_by"] == twin.WRITER
    lo, hi = tw["bounds"]["segment_stiffness_nm_rad"]
    assert lo < tw["physics"]["segment_stiffness_nm_rad"] < hi
    assert sorted(p.name for p in out.iterdir()) == ["twin.json"]
    assert sorted(p.name for p in data.iterdir()) == ["identification.csv", "setup.json"]
    f = twin.finger(tw, noise_std_kohm=0.0)  # the twin as a plant reads what the finger read
    assert f.reset() == pytest.approx(pd.read_csv(data / "identification.csv")["y"][0], abs=2.0)


def test_the_realistic_finger_against_its_arx_model():
    """The shipped realistic finger (1 s delay, hysteresis, a gain that doubles over the range,
    drift): a model the twin does not contain. Shortened to smoke size: the first 12 s of its
    estimation record, the first 8 s of its validation record (the full records: see the README
    figures). The twin takes over the ARX model's delay and stays within 10 fit points of the ARX
    model, whose free structure (ARX(5, 5, 23) here) absorbs part of what the physics lacks."""
    recs = load_identification(RAW_DIR / "realistic_finger", resample_jitter=0.1)["prbs"]

    def head(r, seconds):
        k = round(seconds / r.dt_s)
        return replace(r, t_s=r.t_s[:k], p=r.p[:k], y=r.y[:k])

    tw = twin.calibrate(head(recs["estimation"], 12.0), head(recs["validation"], 8.0))
    fit = tw["fit"]
    assert fit["validation"] == "the validation record"
    assert tw["h_s"] == pytest.approx(0.05)
    assert 0.8 <= tw["input_delay_samples"] * tw["h_s"] <= 1.2  # the generator's 1 s delay
    assert fit["twin_validation_percent"] >= fit["arx_validation_percent"] - 10.0
    assert fit["twin_validation_percent"] >= 80.0
    assert tw["sign"] == 1  # its reading rises with pressure


@pytest.fixture
def dataset(tmp_path):
    truth = _truth(1.0, 1.0, 1.0, sensor_gain_kohm_m=88.0, sensor_offset_kohm=-298.0)
    return _dataset(tmp_path / "finger", truth, seed=2)


def test_a_missing_column_names_the_file_and_column(dataset, tmp_path, capsys):
    csv = dataset / "identification.csv"
    csv.write_text(csv.read_text().replace(",y\n", ",y_kohm\n", 1))
    assert main(["twin", str(dataset), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "identification.csv" in err and "missing column 'y'" in err
    assert not (tmp_path / "out").exists()


def test_a_sample_time_setup_json_does_not_declare_is_refused(dataset, tmp_path, capsys):
    (dataset / "setup.json").write_text(json.dumps({"schema": 1, "h_s": 0.1}))
    assert main(["twin", str(dataset), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "identification.csv" in err and "'t_s'" in err and "h_s = 0.1" in err


def test_an_out_holding_a_foreign_file_is_refused_untouched(dataset, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "twin.json").write_text('{"written_by": "someone else"}')
    assert main(["twin", str(dataset), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "notes.txt" in err and "twin.json" in err
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "twin.json").read_text() == '{"written_by": "someone else"}'
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "twin.json"]


def test_an_out_holding_only_its_own_twin_json_passes_the_folder_check(dataset, tmp_path, capsys):
    out = tmp_path / "out"
    twin.write_twin(out / "twin.json", {"fit": {}})
    csv = dataset / "identification.csv"
    csv.write_text(csv.read_text().replace(",y\n", ",y_kohm\n", 1))  # stops at the data instead
    assert main(["twin", str(dataset), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "missing column 'y'" in err and "did not write" not in err
    assert twin.read_twin(out / "twin.json")["fit"] == {}  # the earlier file, untouched


def test_an_out_inside_the_dataset_is_refused(dataset, capsys):
    before = sorted(p.name for p in dataset.iterdir())
    assert main(["twin", str(dataset), "--out", str(dataset / "twin")]) == 2
    assert "inside the dataset" in capsys.readouterr().err
    assert sorted(p.name for p in dataset.iterdir()) == before


def test_twin_json_is_written_whole_or_not_at_all(tmp_path):
    path = tmp_path / "twin.json"
    twin.write_twin(path, {"fit": {"twin_validation_percent": 99.0}})
    assert (
        twin.written_by_twin(path) and twin.read_twin(path)["fit"]["twin_validation_percent"] == 99
    )
    before = path.read_text()
    with pytest.raises(TypeError):  # not JSON: nothing replaces the earlier file
        twin.write_twin(path, {"fit": {"twin_validation_percent": object()}})
    assert path.read_text() == before and sorted(p.name for p in tmp_path.iterdir()) == [
        "twin.json"
    ]
    (tmp_path / "other.json").write_text("{}")
    with pytest.raises(ValueError, match="other.json"):
        twin.read_twin(tmp_path / "other.json")
