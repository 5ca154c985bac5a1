"""The run command never deletes what it did not write (issue 22, items 1–2).

Every case builds its dataset and output folders in ``tmp_path`` and goes through
``kinesthetic.__main__.main`` in this process; no notebook executes here (a refused run stops
before the first one, which the absence of ``<out>.partial`` and of any executed notebook shows).
"""

from __future__ import annotations

import hashlib
import importlib
import json
from pathlib import Path

import nbformat
import pytest

from kinesthetic.__main__ import main
from kinesthetic.run import chain, manifest
from kinesthetic.run.execute import Prepared

execute = importlib.import_module("kinesthetic.run.execute")  # the module, not the function

CHAR = (
    "finger,condition,object,pressure_kpa,R_curv_kohm\n"
    "f1,free,,0,40.0\nf1,free,,10,45.0\nf1,free,,20,51.0\nf1,blocked,flat,20,47.0\n"
)


def _dataset(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "characterization.csv").write_text(CHAR, encoding="utf-8")
    return folder


def _earlier_output(folder: Path) -> Path:
    """A folder as the run command leaves it: files and a manifest listing each with its sha256."""
    (folder / "processed").mkdir(parents=True)
    (folder / "figures").mkdir()
    (folder / "processed" / "01_static_fits_lyapunov.json").write_text('{"a": 1}\n')
    (folder / "summary.md").write_text("# kinesthetic run — earlier\n")
    data = {
        "written_by": manifest.WRITER,
        "status": "complete",
        "outputs": manifest.output_files(folder),
        "folders": manifest.output_folders(folder),
    }
    (folder / manifest.MANIFEST).write_text(json.dumps(data))
    return folder


def _digests(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _run(capsys, *args) -> tuple[int, str]:
    code = main(["run", *map(str, args), "--no-progress"])
    return code, capsys.readouterr().err


def _nothing_ran(out: Path) -> None:
    assert not out.with_name(out.name + ".partial").exists()
    assert not out.with_name(out.name + ".failed").exists()
    assert not list(out.parent.glob(f"{out.name}.previous-*"))


@pytest.mark.parametrize("dry", [True, False])
def test_a_dataset_inside_an_earlier_output_is_refused_and_kept(tmp_path, capsys, dry):
    out = _earlier_output(tmp_path / "X" / "results")
    raw = _dataset(out / "finger2")
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", out, *(["--dry-run"] if dry else []))
    assert code == 2
    assert str(raw) in err and "holds the dataset folder" in err
    assert _digests(tmp_path) == before  # the dataset and the earlier output, byte-identical
    _nothing_ran(out)


@pytest.mark.parametrize("where", ["inside", "same"])
def test_an_output_inside_the_dataset_or_the_dataset_itself_is_refused_by_dry_run(
    tmp_path, capsys, where
):
    raw = _dataset(tmp_path / "finger")
    out = raw / "results" if where == "inside" else raw
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", out, "--dry-run")
    assert code == 2 and str(raw) in err
    assert ("lies inside the dataset" if where == "inside" else "is the dataset folder") in err
    assert _digests(tmp_path) == before and not (raw / "results").exists()


def test_links_and_dotdot_do_not_hide_an_overlap(tmp_path, capsys):
    out = _earlier_output(tmp_path / "X" / "results")
    raw = _dataset(out / "finger2")
    (tmp_path / "link").symlink_to(out)
    before = _digests(tmp_path / "X")
    for given in (tmp_path / "link", tmp_path / "X" / "other" / ".." / "results"):
        code, err = _run(capsys, raw, "--out", given)
        assert code == 2 and "holds the dataset folder" in err, err
    code, err = _run(capsys, tmp_path / "link" / "finger2", "--out", out, "--dry-run")
    assert code == 2 and "holds the dataset folder" in err
    assert _digests(tmp_path / "X") == before


def test_an_output_inside_the_shipped_datasets_folder_is_refused(tmp_path, capsys):
    from kinesthetic.paths import RAW_DIR

    raw = _dataset(tmp_path / "finger")
    code, err = _run(capsys, raw, "--out", RAW_DIR / "my_run", "--dry-run")
    assert code == 2 and "shipped datasets' folder" in err and not (RAW_DIR / "my_run").exists()


def test_a_sibling_partial_folder_inside_the_dataset_is_refused(tmp_path, capsys):
    raw = _dataset(tmp_path / "out.partial" / "finger")
    code, err = _run(capsys, raw, "--out", tmp_path / "out", "--dry-run")
    assert code == 2 and "holds the dataset folder" in err and "out.partial" in err


@pytest.mark.parametrize("dry", [True, False])
def test_a_file_the_user_added_to_an_earlier_output_stops_the_run(tmp_path, capsys, dry):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    (out / "notes.txt").write_text("my notes on the earlier run")
    (out / "figures" / "mine").mkdir()
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", out, *(["--dry-run"] if dry else []))
    assert code == 2
    assert "notes.txt (not written by the run)" in err
    assert "figures/mine/ (a folder the run did not make)" in err
    assert _digests(tmp_path) == before and (out / "figures" / "mine").is_dir()
    _nothing_ran(out)


def test_a_file_changed_since_the_run_wrote_it_stops_the_run(tmp_path, capsys):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    (out / "summary.md").write_text("# my edited summary\n")
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", out)
    assert code == 2 and "summary.md (changed since the run wrote it)" in err
    assert _digests(tmp_path) == before


@pytest.mark.parametrize("content", ["{}", '{"written_by": "someone"}', "not json"])
def test_a_folder_without_the_commands_list_of_files_is_never_replaced(tmp_path, capsys, content):
    raw = _dataset(tmp_path / "finger")
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text(content)
    (out / "results.csv").write_text("1,2\n")
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", out)
    assert code == 2 and "its manifest.json is not one the run command wrote" in err
    assert _digests(tmp_path) == before


def test_an_unwritable_parent_is_named_by_dry_run(tmp_path, capsys, monkeypatch):
    raw = _dataset(tmp_path / "finger")
    ro = tmp_path / "readonly"
    ro.mkdir()
    real = execute.os.access
    monkeypatch.setattr(execute.os, "access", lambda p, m: Path(p) != ro and real(p, m))
    code, err = _run(capsys, raw, "--out", ro / "a" / "out", "--dry-run")
    assert code == 2 and f"cannot write into {ro}" in err
    assert not (ro / "a").exists()


def test_a_mount_point_as_output_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    raw = _dataset(tmp_path / "finger")
    out = tmp_path / "mnt"
    out.mkdir()
    monkeypatch.setattr(execute.os.path, "ismount", lambda p: Path(p) == out)
    code, err = _run(capsys, raw, "--out", out, "--dry-run")
    assert code == 2 and "is a mount point" in err and str(out) in err


def test_a_partial_folder_of_an_interrupted_run_is_named_not_removed(tmp_path, capsys):
    raw = _dataset(tmp_path / "finger")
    partial = tmp_path / "out.partial"
    (partial / "processed").mkdir(parents=True)
    (partial / "processed" / "half.json").write_text("{")
    before = _digests(tmp_path)
    code, err = _run(capsys, raw, "--out", tmp_path / "out", "--dry-run")
    assert code == 2 and str(partial) in err and "interrupted run" in err
    assert _digests(tmp_path) == before


def _no_notebook_run(raw: Path, out: Path) -> Prepared:
    """A prepared run whose steps are all left out: execute writes only the summary and manifest."""
    steps = [chain.Step(name, False, "not selected (--only)") for name in chain.NOTEBOOKS]
    return Prepared(raw, out, steps, {}, "no setup.json", False)


def test_replacing_an_earlier_output_removes_only_its_listed_files(tmp_path):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    dataset_before = _digests(raw)
    assert execute.execute(_no_notebook_run(raw, out), progress=False) == out
    assert _digests(raw) == dataset_before
    sealed = json.loads((out / "manifest.json").read_text())
    assert sealed["written_by"] == manifest.WRITER and sealed["status"] == "complete"
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert set(sealed["outputs"]) == on_disk - {"manifest.json"}  # every file it wrote, listed
    assert "processed/01_static_fits_lyapunov.json" not in on_disk  # the earlier run's file
    assert manifest.foreign(out) == []  # so the next run may replace it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["finger", "out"]


def test_a_file_added_during_the_run_survives_the_replacement(tmp_path, monkeypatch):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    real = execute.write_summary

    def summary_then_user_writes(*args, **kwargs):  # the user adds a file while the run works
        (out / "notes.txt").write_text("written mid-run")
        return real(*args, **kwargs)

    monkeypatch.setattr(execute, "write_summary", summary_then_user_writes)
    with pytest.warns(UserWarning, match="notes.txt"):
        execute.execute(_no_notebook_run(raw, out), progress=False)
    (aside,) = tmp_path.glob("out.previous-*")
    assert (aside / "notes.txt").read_text() == "written mid-run"
    assert sorted(p.name for p in aside.iterdir()) == ["manifest.json", "notes.txt"]  # no others


def test_remove_written_keeps_unlisted_changed_and_linked_entries(tmp_path):
    out = _earlier_output(tmp_path / "out")
    (out / "summary.md").write_text("changed")
    (out / "user.txt").write_text("mine")
    (out / "link").symlink_to(tmp_path)
    left = manifest.remove_written(out)
    assert sorted(left) == ["link", "summary.md", "user.txt"]
    assert (out / "summary.md").read_text() == "changed" and (out / "user.txt").is_file()
    assert not (out / "processed").exists() and (out / "manifest.json").is_file()
    assert tmp_path.is_dir()  # the link was not followed


@pytest.mark.parametrize("error", [RuntimeError("kernel died"), KeyboardInterrupt("signal 15")])
def test_a_failed_or_interrupted_run_seals_its_partial_into_failed(tmp_path, monkeypatch, error):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    old_failed = tmp_path / "out.failed"
    old_failed.mkdir()
    (old_failed / "my_copy.ipynb").write_text("the user's")  # in an earlier .failed: kept
    before = _digests(out)

    def fails(source, executed, **kwargs):
        Path(executed).write_text("{}")  # the executed notebook, as papermill leaves it
        raise error

    monkeypatch.setattr(execute.pm, "execute_notebook", fails)
    steps = [chain.Step("01_static_fits_lyapunov", True, "characterization.csv")]
    run = Prepared(raw, out, steps, {"01_static_fits_lyapunov": {}}, "no setup.json", False)
    with pytest.raises(execute.RunError, match="01_static_fits_lyapunov (failed|interrupted)"):
        execute.execute(run, progress=False)
    assert _digests(out) == before and not (tmp_path / "out.partial").exists()
    sealed = json.loads((old_failed / "manifest.json").read_text())
    assert sealed["status"] == ("interrupted" if isinstance(error, KeyboardInterrupt) else "failed")
    assert set(sealed["outputs"]) == {"notebooks/01_static_fits_lyapunov.ipynb"}
    (aside,) = tmp_path.glob("out.failed.previous-*")
    assert (aside / "my_copy.ipynb").read_text() == "the user's"


def test_a_results_file_the_summary_cannot_read_ends_in_failed_not_a_partial(tmp_path, monkeypatch):
    raw = _dataset(tmp_path / "finger")
    out = _earlier_output(tmp_path / "out")
    before = _digests(out)

    def writes_bad_results(source, executed, parameters, **kwargs):
        nbformat.write(nbformat.v4.new_notebook(), executed)
        Path(parameters["processed_dir"], f"{Path(source).stem}.json").write_text("{not json")

    monkeypatch.setattr(execute.pm, "execute_notebook", writes_bad_results)
    steps = [chain.Step("01_static_fits_lyapunov", True, "characterization.csv")]
    run = Prepared(raw, out, steps, {"01_static_fits_lyapunov": {}}, "no setup.json", False)
    with pytest.raises(execute.RunError, match="summary of the run failed.*JSONDecodeError"):
        execute.execute(run, progress=False)
    assert _digests(out) == before and not (tmp_path / "out.partial").exists()
    sealed = json.loads((tmp_path / "out.failed" / "manifest.json").read_text())
    assert sealed["status"].startswith("failed: JSONDecodeError")
    assert not (tmp_path / "out.failed" / "summary.md").exists()
