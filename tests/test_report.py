"""kinesthetic.io.results, kinesthetic.ledger.report and kinesthetic.paths: atomic writes, the
closing table, path resolution."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinesthetic import paths
from kinesthetic.io import results
from kinesthetic.ledger import report


def test_write_results_converts_numpy_and_is_whole(tmp_path):
    path = report.write_results(
        tmp_path / "p",
        "nb",
        {
            "a": np.float64(1.5),
            "b": np.arange(3),
            "c": np.nan,
            "z": complex(1, -2),
            "ok": np.bool_(True),
        },
    )
    data = json.loads(path.read_text())
    assert data == {"a": 1.5, "b": [0, 1, 2], "c": None, "z": [1.0, -2.0], "ok": True}
    assert [p.name for p in (tmp_path / "p").iterdir()] == ["nb.json"]
    assert path.stat().st_mode & 0o777 == 0o644


def test_failed_write_leaves_no_file(tmp_path):
    with pytest.raises(TypeError):
        results.write_json(tmp_path / "x.json", {"bad": object()})
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_previous_file(tmp_path):
    results.write_json(tmp_path / "x.json", {"v": 1})
    with pytest.raises(TypeError):
        results.write_json(tmp_path / "x.json", {"v": object()})
    assert json.loads((tmp_path / "x.json").read_text()) == {"v": 1}
    assert len(list(tmp_path.iterdir())) == 1


def test_compare_statuses():
    ok = report.compare("gain", 28.0, 28.5, 1.0)
    off = report.compare("gain", 28.0, 30.0, 1.0)
    rel = report.compare("gain", 100.0, 104.0, 0.05, rel=True)
    typo = report.compare(
        "dmin", 0.1988, 0.7648, 1e-3, kind="printing_error", note="min of the slope at p = 0"
    )
    no_typo = report.compare(
        "dmin", 0.7648, 0.7648, 1e-3, kind="printing_error", note="min of the slope at p = 0"
    )
    assert ok["status"] == report.STATUS_OK
    assert off["status"] == report.STATUS_DIFFERS
    assert rel["status"] == report.STATUS_OK
    assert typo["status"] == report.STATUS_PRINTING_ERROR
    assert no_typo["status"] == report.STATUS_NO_ERROR
    assert report.compare("Kc", 0.07, 0.07, 0, kind="input")["status"] == report.STATUS_INPUT
    assert report.compare("Kc", 0.07, 0.08, 0, kind="input")["status"] == report.STATUS_DIFFERS
    assert (
        report.compare("t", 3.95, 3.93, 0.3, kind="calibrated")["status"]
        == report.STATUS_CALIBRATED
    )
    assert report.compare("t", 3.95, 4.5, 0.3, kind="calibrated")["status"] == report.STATUS_DIFFERS
    table = report.closing_table([ok, rel, typo])
    assert list(table.columns)[:4] == ["quantity", "source", "dissertation", "reproduced"]
    assert report.all_reproduced(table)
    assert not report.all_reproduced(report.closing_table([ok, off]))


def test_a_printing_error_needs_a_computed_value_and_its_computation():
    # no value (a settling time of a diverging loop, NaN) is no evidence that the print is wrong
    for missing in (None, float("nan"), float("inf")):
        assert (
            report.compare("ts", 1.5, missing, 0.1, kind="printing_error", note="diverges")[
                "status"
            ]
            == report.STATUS_DIFFERS
        )
    with pytest.raises(ValueError, match="note must give the computation"):
        report.compare("dmin", 0.1988, 0.7648, 1e-3, kind="printing_error")


def test_compare_rejects_bad_arguments():
    with pytest.raises(ValueError, match="kind"):
        report.compare("x", 1, 1, 0.1, kind="maybe")
    with pytest.raises(ValueError, match="tol"):
        report.compare("x", 1, 1, -0.1)


def test_paths_resolve_from_root(tmp_path):
    assert paths.resolve("data/raw") == paths.ROOT / "data" / "raw"
    assert paths.resolve(tmp_path) == tmp_path
    assert (paths.ROOT / "pyproject.toml").is_file()
    with pytest.raises(FileNotFoundError, match="raw_dir"):
        paths.input_dir(tmp_path / "missing")
    assert paths.output_dir(tmp_path / "a" / "b").is_dir()


def test_read_results_round_trip(tmp_path):
    assert results.read_results(tmp_path, "nope") is None
    report.write_results(tmp_path, "nb", {"k": [1, 2]})
    assert results.read_results(tmp_path, "nb") == {"k": [1, 2]}
