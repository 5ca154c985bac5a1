"""kinesthetic.io validation primitives: each bad input gives one error naming file and column."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.io import DataError, read_table, require_choice, require_uniform_time

REQ = {"t_s": "number", "name": "text"}


def _csv(tmp_path, text):
    path = tmp_path / "d.csv"
    path.write_text(text)
    return path


def test_reads_good_file(tmp_path):
    df = read_table(_csv(tmp_path, "t_s,name\n0,a\n0.5,b\n"), REQ)
    assert df["t_s"].tolist() == [0.0, 0.5]
    assert df["name"].tolist() == ["a", "b"]


@pytest.mark.parametrize(
    "text, match",
    [
        ("t_s,nmae\n0,a\n", r"d\.csv.*'name'.*'nmae'"),
        ("t_s,name\n,a\n", r"d\.csv.*'t_s'.*missing/NaN.*row 1"),
        ("t_s,name\nNaN,a\n", r"'t_s'.*NaN"),
        ("t_s,name\nabc,a\n", r"'t_s'.*non-numeric value 'abc'"),
        ("t_s,name\n", r"no data rows"),
        ("t_s,name,tt_s\n0,a,1\n", r"'tt_s'.*did you mean 't_s'"),
    ],
)
def test_bad_tables(tmp_path, text, match):
    with pytest.raises(DataError, match=match):
        read_table(_csv(tmp_path, text), REQ)


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match="not found"):
        read_table(tmp_path / "none.csv", REQ)


def test_choice_and_time(tmp_path):
    df = read_table(_csv(tmp_path, "t_s,name\n0,a\n1,c\n"), REQ)
    with pytest.raises(DataError, match=r"'name'.*'c'"):
        require_choice(df, "name", ["a", "b"], "d.csv")
    assert require_uniform_time(np.arange(5) * 0.15, "d.csv") == pytest.approx(0.15)
    with pytest.raises(DataError, match="not increasing"):
        require_uniform_time(np.array([0, 1, 1, 2.0]), "d.csv")
    with pytest.raises(DataError, match="irregular"):
        require_uniform_time(np.array([0, 1, 2, 3.5]), "d.csv")


def test_one_of_group_suggests_misspelling(tmp_path):
    path = _csv(tmp_path, "t_s,name,R_curv_khom\n0,a,1\n")
    with pytest.raises(DataError, match=r"R_curv_kohm.*'R_curv_khom' — misspelled"):
        read_table(
            path,
            REQ,
            {"R_curv_kohm": "number", "f_curv_hz": "number"},
            one_of=[("R_curv_kohm", "f_curv_hz")],
        )
