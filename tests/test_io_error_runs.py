"""io.error_runs: the compact error records load, and each contract violation gives one clear error."""

from __future__ import annotations

import pandas as pd
import pytest

from kinesthetic.io import DataError, load_error_runs


def _write(folder, samples=None, meta=None):
    s = (
        samples
        if samples is not None
        else pd.DataFrame(
            {
                "run": [0, 0, 0, 1, 1, 1],
                "t_s": [0, 0.15, 0.3] * 2,
                "ref": [1.0] * 6,
                "error": [0.1, -0.2, 0.3, 0.0, 2.0, 5.0],
                "contact_truth": [0, 0, 0, 0, 1, 1],
            }
        )
    )
    m = (
        meta
        if meta is not None
        else pd.DataFrame(
            {
                "run": [0, 1],
                "role": ["free", "contact"],
                "reference_kind": ["constant", "triangle"],
                "seed": [1, 2],
                "contact_onset_s": ["", "0.15"],
            }
        )
    )
    s.to_csv(folder / "error_runs.csv", index=False)
    m.to_csv(folder / "error_runs_meta.csv", index=False)
    return folder


def test_loads_and_selects(tmp_path):
    data = load_error_runs(_write(tmp_path))
    assert data.select(role="free") == [0] and data.select(reference_kind="triangle") == [1]
    assert data.samples["contact_truth"].tolist() == [False] * 4 + [True] * 2
    assert (
        pd.isna(data.meta.loc[0, "contact_onset_s"]) and data.meta.loc[1, "contact_onset_s"] == 0.15
    )
    assert [a.tolist() for a in data.arrays([1, 0], t_min=0.1)] == [[2.0, 5.0], [-0.2, 0.3]]
    with pytest.raises(KeyError, match="error_runs_meta has no column 'task'"):
        data.select(task="free")
    assert all(type(r) is int for r in data.select(role="free"))  # plain ints, not numpy ints


def test_missing_folder_names_the_parameter(tmp_path):
    with pytest.raises(FileNotFoundError, match="raw_dir"):
        load_error_runs(tmp_path / "nope")


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s, m: (s.rename(columns={"error": "eror"}), m), "missing column 'error'"),
        (lambda s, m: (s.assign(run=[0.5] * 3 + [1] * 3), m), "integer ids"),
        (lambda s, m: (s, m.assign(role=["free", "touch"])), "'role' has unknown value 'touch'"),
        (
            lambda s, m: (s, m.assign(reference_kind=["constant", "square"])),
            "unknown value 'square'",
        ),
        (
            lambda s, m: (s, m.assign(contact_onset_s=["", "soon"])),
            r"'contact_onset_s' has a non-numeric value 'soon' at data row 2",
        ),
        (lambda s, m: (s.assign(contact_truth=[0, 0, 0, 0, 1, 2]), m), "contact_truth"),
        (lambda s, m: (s.assign(t_s=[0, 0.3, 0.15, 0, 0.15, 0.3]), m), "t_s"),
        (lambda s, m: (s, m.iloc[:1]), "run 1 has no row"),
        (lambda s, m: (s.iloc[:3], m), "run 1 has no samples"),
        (
            lambda s, m: (s, pd.concat([m, m.iloc[1:]])),
            r"error_runs_meta\.csv: run 1 appears twice",
        ),
        (
            lambda s, m: (s.assign(t_s=[0, 0.15, 0.45] + [0, 0.15, 0.3]), m),
            r"error_runs\.csv \(run 0\)",
        ),
    ],
)
def test_bad_input(tmp_path, change, message):
    s = pd.DataFrame(
        {
            "run": [0, 0, 0, 1, 1, 1],
            "t_s": [0, 0.15, 0.3] * 2,
            "ref": [1.0] * 6,
            "error": [0.1, -0.2, 0.3, 0.0, 2.0, 5.0],
            "contact_truth": [0, 0, 0, 0, 1, 1],
        }
    )
    m = pd.DataFrame(
        {
            "run": [0, 1],
            "role": ["free", "contact"],
            "reference_kind": ["constant", "triangle"],
            "seed": [1, 2],
            "contact_onset_s": ["", "0.15"],
        }
    )
    s, m = change(s, m)
    with pytest.raises(DataError, match=message):
        load_error_runs(_write(tmp_path, s, m))
