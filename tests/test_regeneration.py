"""Every dataset of the virtual lab's registry regenerates as committed under data/raw/.

One test per registered dataset, each regenerated once: byte for byte into ``tmp_path``, except
the MuJoCo datasets, whose contact-rich traces are compared statistically (release snaps make
them sensitive to floating-point details; on the machine that wrote them they are identical) and
whose long suites (Ch. 6, the Ch. 7 maps) are checked on a few runs only (``make data``
regenerates them all).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kinesthetic.io import load_runs, results
from kinesthetic.paths import RAW_DIR
from kinesthetic.sim.virtual_lab import DATASETS, generate, write_setup


def _committed_files(name: str) -> list[str]:
    return sorted(p.name for p in (RAW_DIR / name).iterdir())


def byte_identical(name: str, tmp_path: Path) -> None:
    """Regenerate the whole dataset; every file it writes equals the committed one."""
    written = generate(name, tmp_path)
    assert sorted(p.name for p in written) == _committed_files(name)
    for path in written:
        assert path.read_bytes() == (RAW_DIR / name / path.name).read_bytes(), f"{name}/{path.name}"


def ch6_multilink(name: str, tmp_path: Path) -> None:
    """Identification bytes, the design to 1e-9, meta/README/setup bytes, 3 runs statistically."""
    pytest.importorskip("mujoco")
    from kinesthetic.sim.virtual_lab import ch6_multilink as lab

    committed = RAW_DIR / name

    def csv(df: pd.DataFrame) -> str:
        return df.to_csv(index=False, **lab.CSV_OPTS)

    ident = lab.identification_records()
    assert csv(ident) == (committed / "identification.csv").read_text()
    design = lab.design_controller(ident)
    # the design goes through least squares (BLAS kernels differ across CPUs): equal to 1e-9
    old = json.loads((committed / "controller.json").read_text())
    new = json.loads(results.write_json(tmp_path / "controller.json", design).read_text())
    assert new.keys() == old.keys()
    for key, value in old.items():
        if isinstance(value, (int, float, list)) and not isinstance(value, bool):
            assert np.allclose(new[key], value, rtol=1e-9, atol=1e-12), key
        else:
            assert new[key] == value, key
    # setup.json from the committed design, so that least-squares rounding cannot enter the bytes
    assert (
        write_setup(tmp_path, lab.setup_data(old)).read_text()
        == (committed / "setup.json").read_text()
    )
    meta = pd.DataFrame(
        [lab.meta_row(s, design) for s in lab.run_specs()], columns=lab.META_COLUMNS
    )
    assert csv(meta) == (committed / "runs_meta.csv").read_text()
    assert lab.readme_text(design, meta) == (committed / "README.md").read_text()
    names = ["free_tri2_horizontal_up", "drag_24mm", "raster_boxes_table_20"]
    regenerated, _ = lab.simulate_runs([s for s in lab.run_specs() if s.run in names], design)
    runs = load_runs(committed)
    for run in names:
        a, b = runs.run(run), regenerated[regenerated["run"] == run]
        assert len(a) == len(b), run
        assert np.max(np.abs(a["y"].to_numpy() - b["y"].to_numpy())) < 0.05, run  # mm
        assert (a["touch"].to_numpy() == b["touch"].astype(bool).to_numpy()).mean() > 0.99, run


def ch6_free_errors(name: str, tmp_path: Path) -> None:
    """Meta, setup and README bytes without simulating; each of the 20 suite runs regenerated once
    (run j of repeat j mod 5: 20 of the 100 runs, every repeat seen), its errors to 1e-3 mm; every
    run's length against its suite run's."""
    pytest.importorskip("mujoco")
    from kinesthetic.sim.virtual_lab import ch6_free_errors as lab

    committed = RAW_DIR / name
    assert _committed_files(name) == [
        "README.md",
        "error_runs.csv",
        "error_runs_meta.csv",
        "setup.json",
    ]
    design, runs = lab.controller(), lab.run_specs()
    fmt = {"float_format": "%.6g", "lineterminator": "\n"}
    meta = results.write_csv(lab.meta_table(runs), tmp_path / "error_runs_meta.csv", **fmt)
    assert meta.read_bytes() == (committed / "error_runs_meta.csv").read_bytes()
    assert (
        write_setup(tmp_path, lab.setup_data(design)).read_bytes()
        == (committed / "setup.json").read_bytes()
    )
    assert lab.readme_text() == (committed / "README.md").read_text(encoding="utf-8")
    old = pd.read_csv(committed / "error_runs.csv")
    assert list(old.columns) == ["run", "t_s", "ref", "error", "contact_truth"]
    assert list(old["run"].unique()) == [rid for rid, _ in runs]
    sizes = old.groupby("run").size()
    n_suite = len(runs) // lab.REPEATS
    for j in range(n_suite):
        rid, spec = runs[n_suite * (j % lab.REPEATS) + j]
        new, was = lab.error_run(rid, spec, design), old[old["run"] == rid]
        assert len(new) == len(was), rid
        assert np.allclose(was["t_s"], new["t_s"]) and np.allclose(was["ref"], new["ref"]), rid
        assert np.abs(was["error"].to_numpy() - new["error"].to_numpy()).max() < 1e-3, rid  # mm
        assert (was["contact_truth"].to_numpy() == new["contact_truth"].to_numpy()).all(), rid
        assert (sizes.iloc[j::n_suite] == len(new)).all(), spec.run  # its repeats: same length


def _close_runs(old: pd.DataFrame, new: pd.DataFrame, what: str) -> None:
    """Two closed-loop logs of the soft finger: same samples, touch flags agreeing on ≥ 98 % of
    them, readings within 1 kΩ on the median sample (a release snap moved by a sample is allowed)."""
    assert len(old) == len(new), what
    assert np.allclose(old["t_s"], new["t_s"]) and np.allclose(old["x_m"], new["x_m"], atol=1e-4)
    assert (
        old["touch"].astype(bool).to_numpy() == new["touch"].astype(bool).to_numpy()
    ).mean() > 0.98
    assert np.median(np.abs(old["y"].to_numpy() - new["y"].to_numpy())) < 1.0, what  # kΩ


def ch7_contact(name: str, tmp_path: Path) -> None:
    """The whole dataset regenerated: meta, setup and README bytes; the runs statistically."""
    pytest.importorskip("mujoco")
    written = generate(name, tmp_path)
    assert sorted(p.name for p in written) == _committed_files(name)
    for file in ("README.md", "runs_meta.csv", "setup.json"):
        assert (tmp_path / file).read_bytes() == (RAW_DIR / name / file).read_bytes(), file
    old, new = load_runs(RAW_DIR / name), load_runs(tmp_path)
    assert list(old.meta.index) == list(new.meta.index)
    for run in old.meta.index:
        _close_runs(old.run(run), new.run(run), run)


def ch7_maps(name: str, tmp_path: Path) -> None:
    """Meta, setup and README bytes without simulating; three passes regenerated statistically."""
    pytest.importorskip("mujoco")
    from kinesthetic.sim.virtual_lab import ch7_maps as lab

    committed = RAW_DIR / name
    assert (
        write_setup(tmp_path, lab.setup_data()).read_bytes()
        == (committed / "setup.json").read_bytes()
    )
    assert lab.readme_text() == (committed / "README.md").read_text()
    assert (
        lab.meta_table().to_csv(index=False, lineterminator="\n", float_format="%.10g")
        == (committed / "runs_meta.csv").read_text()
    )
    specs = {m["run"]: (m, scene, y) for m, scene, y in lab.run_specs()}
    old = load_runs(committed)
    for run in ("map_gap_60mm_p08", "map_gap_90mm_p03", "map_gap_0mm_p00"):
        _close_runs(old.run(run), lab.pass_log(*specs[run]), run)


def ch7_free_motion(name: str, tmp_path: Path) -> None:
    """The ARX suite byte for byte (setup, README too), every fifth ARX free error run to the
    written precision; three of the MuJoCo contact runs (one per arm axis) statistically."""
    pytest.importorskip("mujoco")
    from kinesthetic.io import load_error_runs
    from kinesthetic.sim.virtual_lab import ch7_free_motion as lab

    committed = RAW_DIR / name
    fmt = {"float_format": "%.6g", "lineterminator": "\n"}
    runs, meta = lab._suite()
    for df, file in ((runs, "runs.csv"), (meta, "runs_meta.csv")):
        assert results.write_csv(df, tmp_path / file, **fmt).read_bytes() == (
            (committed / file).read_bytes()
        ), file
    assert (
        write_setup(tmp_path, lab.setup_data()).read_bytes()
        == (committed / "setup.json").read_bytes()
    )
    assert lab._readme() == (committed / "README.md").read_text()
    old = load_error_runs(committed)
    specs = lab.error_run_specs()
    assert list(old.meta.index) == [s["run"] for s in specs]
    contact = [s for s in specs if s["role"] == "contact"]
    for spec in [s for s in specs if s["role"] == "free"][::5] + contact[:3]:
        frame, row = lab.error_run(spec)
        was = old.samples[old.samples["run"] == spec["run"]]
        assert len(was) == len(frame), spec["run"]
        agree = was["contact_truth"].astype(bool).to_numpy() == frame["contact_truth"].astype(bool)
        if spec["role"] == "free":
            assert np.allclose(was["error"], frame["error"], rtol=1e-5, atol=1e-3), spec["run"]
            assert agree.all(), spec["run"]
        else:
            assert np.median(np.abs(was["error"].to_numpy() - frame["error"].to_numpy())) < 1.0
            assert (
                agree.mean() > 0.98
                and abs(row["contact_onset_s"] - old.meta.loc[spec["run"], "contact_onset_s"])
                <= 0.15 + 1e-9
            ), spec["run"]


#: datasets checked otherwise than byte for byte (MuJoCo: contact-rich, slow)
CHECKS: dict[str, Callable[[str, Path], None]] = {
    "ch6_multilink": ch6_multilink,
    "ch6_free_errors": ch6_free_errors,
    "ch7_contact": ch7_contact,
    "ch7_free_motion": ch7_free_motion,
    "ch7_maps": ch7_maps,
}


@pytest.mark.parametrize("name", sorted(DATASETS))
def test_dataset_regenerates_as_committed(name, tmp_path):
    CHECKS.get(name, byte_identical)(name, tmp_path)


def test_every_committed_dataset_folder_is_registered():
    folders = {p.name for p in RAW_DIR.iterdir() if p.is_dir()}
    assert folders == set(DATASETS)
