"""Loader of characterization.csv: ΔR relative to the mean free R at p = 0, and every bad input."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import DataError, load_characterization
from kinesthetic.io.characterization import relations

GOOD = """finger,condition,object,pressure_kpa,R_curv_kohm,R_force_kohm
f1,free,,0,100,50
f1,free,,0,102,52
f1,free,,10,120,51
f1,blocked,tube,0,105,60
f1,blocked,tube,10,110,70
f2,free,,0,200,80
f2,free,,5,210,80
"""


def _write(tmp_path, text):
    (tmp_path / "characterization.csv").write_text(text)
    return tmp_path


def test_delta_r_from_mean_free_r0(tmp_path):
    df = load_characterization(_write(tmp_path, GOOD))
    # f1: R0_curv = (100+102)/2 = 101, R0_force = 51; f2: R0_curv = 200, R0_force = 80
    assert df["dR_curv_kohm"].tolist() == [-1, 1, 19, 4, 9, 0, 10]
    assert df["dR_force_kohm"].tolist() == [-1, 1, 0, 9, 19, 0, 0]


def test_relations_split(tmp_path):
    rel = list(relations(load_characterization(_write(tmp_path, GOOD))))
    names = [(f, r) for f, r, _, _ in rel]
    assert names == [
        ("f1", "curvature/free"),
        ("f1", "curvature/blocked/tube"),
        ("f1", "force/free"),
        ("f1", "force/blocked/tube"),
        ("f2", "curvature/free"),
        ("f2", "force/free"),
    ]
    _, _, p, d = rel[1]
    assert p.tolist() == [0, 10] and d.tolist() == [4, 9]


def test_frequency_columns_and_no_force_no_object(tmp_path):
    # f = 388434.395 kΩ·Hz / R (Eq. 5.1): 3884.343952 Hz ↔ 100 kΩ, 1942.171976 Hz ↔ 200 kΩ
    text = "finger,condition,pressure_kpa,f_curv_hz\na,free,0,3884.343952\na,free,1,1942.171976\n"
    df = load_characterization(_write(tmp_path, text))
    np.testing.assert_allclose(df["R_curv_kohm"], [100.0, 200.0], rtol=1e-9)
    np.testing.assert_allclose(df["dR_curv_kohm"], [0.0, 100.0], atol=1e-6)
    assert "dR_force_kohm" not in df and df["object"].tolist() == ["", ""]


BAD = [
    (
        "finger,condition,object,pressure_kpa\nf,free,,0\n",
        r"characterization\.csv.*one of.*R_curv_kohm",
    ),
    (
        "finger,condition,object,presure_kpa,R_curv_kohm\nf,free,,0,1\n",
        r"'pressure_kpa'.*'presure_kpa'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_khom\nf,free,,0,1\n",
        r"needs one of the columns \['R_curv_kohm'.*found.*'R_curv_khom'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm,R_forse_kohm\nf,free,,0,1,2\n",
        r"'R_forse_kohm'.*did you mean 'R_force_kohm'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,\n",
        r"'R_curv_kohm'.*NaN.*row 1",
    ),
    ("finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,NaN,1\n", r"'pressure_kpa'.*NaN"),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,abc,1\n",
        r"'pressure_kpa'.*non-numeric value 'abc'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,1\nf,free,,-0.7,2\n",
        r"'pressure_kpa'.*negative.*-0\.7.*row 2",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,1\nf,touch,x,1,2\n",
        r"'condition'.*'touch'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,1\nf,free,tube,1,2\n",
        r"'object'.*'tube'.*free",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,1\nf,blocked,,1,2\n",
        r"'object'.*empty.*blocked",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0.7,1\nf,blocked,tube,0,2\n",
        r"finger 'f'.*no free samples at pressure_kpa = 0.*'R_curv_kohm'",
    ),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm\nf,free,,0,1\ng,free,,1,2\n",
        r"finger 'g'.*no free samples",
    ),
    ("finger,condition,object,pressure_kpa,R_curv_kohm\n,free,,0,1\n", r"'finger'.*empty.*row 1"),
    ("finger,condition,object,pressure_kpa,f_curv_hz\nf,free,,0,0\n", r"'f_curv_hz'.*non-positive"),
    (
        "finger,condition,object,pressure_kpa,R_curv_kohm,f_curv_hz\nf,free,,0,1,2\n",
        r"either column 'R_curv_kohm' or 'f_curv_hz'",
    ),
]


@pytest.mark.parametrize("text, match", BAD, ids=[m[:30] for _, m in BAD])
def test_bad_input(tmp_path, text, match):
    with pytest.raises(DataError, match=match):
        load_characterization(_write(tmp_path, text))


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match=r"characterization\.csv: file not found"):
        load_characterization(tmp_path)
