"""kinesthetic.run.params: papermill's injected names checked against the declared parameters."""

from __future__ import annotations

import re

import nbformat
import papermill as pm
import pytest

from kinesthetic.run import params
from kinesthetic.run.params import ParameterError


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
        "from kinesthetic.run import params  # checks\n"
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


@pytest.mark.parametrize(
    "comment, text, inside, outside",
    [
        ("# in (0, 1): confidence level", "in (0, 1)", [0.5, 1e-9], [0, 1, 1.5, float("nan")]),
        ("in [1, inf): largest order", "in [1, inf)", [1, 7], [0, -1]),
        ("in (-inf, 0]: a bound", "in (-inf, 0]", [0, -3.5], [0.1]),
        ("in [0,2]", "in [0, 2]", [0, 2], [2.5]),
        ("one of {intercept, mean, linear, none}: how", None, ["mean"], ["meen", 1]),
        ("one of {1, 2, 3}: order", None, [2, 2.0], [4]),
    ],
)
def test_a_declared_range_accepts_its_values_and_names_the_others(comment, text, inside, outside):
    declared = params.parse_range(comment)
    assert text is None or declared.text == text
    for v in inside:
        declared.check("x", v)
    for v in outside:
        with pytest.raises(ParameterError, match=r"parameter 'x' must be (in|one of)"):
            declared.check("x", v)


def test_comments_without_a_range_declare_none_and_malformed_bounds_are_named():
    assert params.parse_range("dataset folder (in kPa)") is None
    assert params.parse_range("in [0, 2] kPa range") is None  # no colon after the interval
    with pytest.raises(ValueError, match="must be numbers"):
        params.parse_range("in [zero, 1]: x")
    with pytest.raises(ValueError, match="low bound exceeds"):
        params.parse_range("in [2, 1]: x")


CELL = (
    "from kinesthetic.run import params  # checks\n"
    'raw_dir: str = "data/raw/ch5_fingers"  # dataset folder\n'
    "confidence: float = 0.95  # in (0, 1): confidence level\n"
    "orders: list = [1, 2]  # in [1, inf): ARX orders tried\n"
    "margin: float = (\n    0.1  # in [0, inf): wrapped by the formatter\n)\n"
    'offsets: str = "mean"  # one of {none, mean, linear}: operating point removed\n'
)


def test_check_enforces_the_ranges_of_the_parameters_cell():
    def ns(**values):
        base = {
            "__annotations__": {
                "raw_dir": str,
                "confidence": float,
                "orders": list,
                "margin": float,
                "offsets": str,
            },
            "raw_dir": "data/raw/ch5_fingers",
            "confidence": 0.95,
            "orders": [1, 2],
            "margin": 0.1,
            "offsets": "mean",
            "In": ["", CELL, "# Parameters\nconfidence = 0.9\n"],
        }
        return {**base, **values}

    assert params.check(ns())["confidence"] == pytest.approx(0.95)
    for name, value, text in (
        ("confidence", 1.5, "in (0, 1)"),
        ("orders", [1, 0], "in [1, inf)"),
        ("margin", -0.5, "in [0, inf)"),
        ("offsets", "linaer", "one of {none, mean, linear}"),
    ):
        with pytest.raises(ParameterError, match=rf"parameter '{name}' must be {re.escape(text)}"):
            params.check(ns(**{name: value}))


def _notebook(folder):
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell(CELL.strip())
    cell.metadata["tags"] = ["parameters"]
    nb.cells = [cell, nbformat.v4.new_code_cell("resolved = params.check(globals())")]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    path = folder / "nb.ipynb"
    nbformat.write(nb, path)
    return path


def test_the_run_commands_preflight_enforces_the_same_ranges(tmp_path):
    from kinesthetic.run import overrides

    nb = _notebook(tmp_path)
    assert set(overrides.ranges(nb)) == {"confidence", "orders", "margin", "offsets"}
    assert overrides.declared(nb)["confidence"] == "float"  # papermill still reads the cell
    assert pm.inspect_notebook(str(nb))["confidence"]["help"].startswith("in (0, 1)")
    with pytest.raises(ParameterError, match=r"'confidence' must be in \(0, 1\), got 1.5.*nb"):
        overrides.resolve([("confidence", "1.5")], [nb])
    with pytest.raises(ParameterError, match=r"'orders' must be in \[1, inf\), got 0"):
        overrides.resolve([("orders", "[0, 2]")], [nb])
    assert overrides.resolve([("confidence", "0.9")], [nb])["nb"] == {"confidence": 0.9}


def test_the_committed_annotations_are_enforced_by_the_preflight():
    from kinesthetic.paths import ROOT
    from kinesthetic.run import overrides

    nb03 = ROOT / "notebooks" / "03_touch_detection_curvature_only.ipynb"
    declared = overrides.ranges(nb03)
    if "settle_band" not in declared:
        pytest.skip("notebook 03 no longer declares a range for settle_band")
    with pytest.raises(ParameterError, match=r"'settle_band' must be in \(0, inf\), got 0.0"):
        overrides.resolve([("settle_band", "0")], [nb03])


def test_under_papermill_a_value_outside_its_range_stops_the_notebook(tmp_path):
    nb = _notebook(tmp_path)
    with pytest.raises(pm.PapermillExecutionError, match=r"'confidence' must be in \(0, 1\)"):
        pm.execute_notebook(
            nb,
            tmp_path / "out.ipynb",
            kernel_name="python3",
            parameters={"confidence": 1.5},
            progress_bar=False,
            cwd=str(tmp_path),
        )
