"""kinesthetic.params: papermill's injected names checked against the declared parameters."""

from __future__ import annotations

import nbformat
import papermill as pm
import pytest

from kinesthetic import params
from kinesthetic.params import ParameterError


def namespace(injected: str = "", **values) -> dict:
    ns = {
        "__annotations__": {
            "raw_dir": str,
            "processed_dir": str,
            "figures_dir": str,
            "max_order": int,
            "alpha": float,
            "smoke": bool,
            "ch4_raw_dir": str,
        },
        "raw_dir": "data/raw/ch5_fingers",
        "processed_dir": "",
        "figures_dir": "",
        "max_order": 6,
        "alpha": 0.5,
        "smoke": False,
        "ch4_raw_dir": "auto",
    }
    ns.update(values)
    ns["In"] = (
        ["", "raw_dir: str = 'data/raw/ch5_fingers'  # folder", injected] if injected else [""]
    )
    return ns


SHIPPED = {"raw_dir": "data/raw/ch5_fingers", "ch4_raw_dir": "data/raw/ch4_harvard_ssa"}


def test_a_typo_names_the_parameter_and_the_closest_declared_one():
    ns = namespace("# Parameters\nraw_dri = '/home/me/finger'\n", raw_dri="/home/me/finger")
    with pytest.raises(
        ParameterError, match=r"unknown parameter 'raw_dri' \(did you mean 'raw_dir'\?\).*max_order"
    ):
        params.check(ns, SHIPPED)


def test_wrong_types_are_refused_and_int_is_accepted_for_float():
    with pytest.raises(ParameterError, match="'max_order' must be int, got str"):
        params.check(namespace(max_order="4"), SHIPPED)
    with pytest.raises(ParameterError, match="'alpha' must be float, got bool"):
        params.check(namespace(alpha=True), SHIPPED)
    assert params.check(namespace(alpha=2), SHIPPED)["alpha"] == 2


def test_outputs_follow_the_dataset_and_secondary_datasets_only_for_the_shipped_one():
    ns = namespace("# Parameters\nraw_dir = '/data/my_finger'\n", raw_dir="/data/my_finger")
    out = params.check(ns, SHIPPED)
    assert (
        out["processed_dir"] == "data/processed/my_finger"
        and out["figures_dir"] == "figures/my_finger"
    )
    assert ns["ch4_raw_dir"] == "" and out["ch4_raw_dir"] == ""
    shipped = params.check(namespace(), SHIPPED)
    assert shipped["ch4_raw_dir"] == "data/raw/ch4_harvard_ssa"
    assert shipped["processed_dir"] == "data/processed/ch5_fingers"


def test_an_explicit_secondary_dataset_is_kept():
    ns = namespace(raw_dir="/data/my_finger", ch4_raw_dir="/data/other")
    assert params.check(ns, SHIPPED)["ch4_raw_dir"] == "/data/other"


def test_only_the_last_injected_cell_counts():
    history = [
        "# Parameters\nold_name = 1\n",
        "x = 1",
        "# Parameters\nraw_dir = 'a'\nmax_order = 3\n",
    ]
    assert params.injected_names(history) == ["raw_dir", "max_order"]
    assert params.injected_names(["x = 1"]) == []


def test_under_papermill_a_typo_stops_the_notebook(tmp_path):
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell(
        "from kinesthetic import params  # checks\n"
        'raw_dir: str = "data/raw/ch5_fingers"  # dataset folder\n'
        "max_order: int = 6  # largest order"
    )
    cell.metadata["tags"] = ["parameters"]
    nb.cells = [
        cell,
        nbformat.v4.new_code_cell("resolved = params.check(globals())\nprint(resolved)"),
    ]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, tmp_path / "nb.ipynb")
    with pytest.raises(pm.PapermillExecutionError, match="unknown parameter 'max_ordr'"):
        pm.execute_notebook(
            tmp_path / "nb.ipynb",
            tmp_path / "out.ipynb",
            kernel_name="python3",
            parameters={"max_ordr": 4},
            progress_bar=False,
            cwd=str(tmp_path),
        )
    pm.execute_notebook(
        tmp_path / "nb.ipynb",
        tmp_path / "ok.ipynb",
        kernel_name="python3",
        parameters={"max_order": 4},
        progress_bar=False,
        cwd=str(tmp_path),
    )
    out = nbformat.read(tmp_path / "ok.ipynb", as_version=4).cells[-1].outputs
    assert "'max_order': 4" in "".join(o.get("text", "") for o in out)
