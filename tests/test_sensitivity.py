"""The sensitivity study of the physics rows (issue 25 item 5): sampling, verdicts, the ledger's view."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from kinesthetic.ledger.sensitivity import COLUMNS, markdown, read_verdicts, verdicts
from kinesthetic.run.sensitivity import _physics_statuses, factors, unpublished


def test_factors_cover_the_range_once_per_stratum():
    names = ["a", "b", "c"]
    f = factors(names, 8, seed=3, spread=0.2)
    x = np.array([[s[n] for n in names] for s in f])
    assert x.min() >= 0.8 and x.max() <= 1.2
    # Latin hypercube: per parameter, one sample in each of the 8 equal strata of [0.8, 1.2]
    strata = np.floor((x - 0.8) / 0.05).astype(int)
    for j in range(3):
        assert sorted(strata[:, j]) == list(range(8))
    assert factors(names, 8, seed=3, spread=0.2) == f  # seeded


@pytest.mark.parametrize("bad", [{"spread": 0.0}, {"spread": 1.5}, {"n": 0}])
def test_factors_refuse_a_bad_spread_or_count(bad):
    kw = {"n": 4, "seed": 1, "spread": 0.2} | bad
    with pytest.raises(ValueError, match="spread|samples"):
        factors(["a"], **kw)


def _table(statuses, nominal="reproduced", key="ch6.x"):
    return pd.DataFrame(
        [
            {
                "dataset": "d",
                "sample": i,
                "parameters": "",
                "key": key,
                "notebook": "07",
                "status": s,
                "nominal_status": nominal,
            }
            for i, s in enumerate(statuses)
        ],
        columns=COLUMNS,
    )


def test_a_key_that_flips_on_one_sample_is_fragile_and_one_that_never_does_holds():
    t = pd.concat(
        [
            _table(["reproduced", "DIFFERS", "reproduced"]),
            _table(["DIFFERS"] * 3, "DIFFERS", "ch6.y"),
        ]
    )
    v = verdicts(t).set_index("key")
    assert (v.loc["ch6.x", "holds"], v.loc["ch6.x", "samples"], v.loc["ch6.x", "fragile"]) == (
        2,
        3,
        True,
    )
    assert (v.loc["ch6.y", "holds"], v.loc["ch6.y", "fragile"]) == (3, False)
    physics = pd.DataFrame({"notebook": ["07", "07", "08"], "key": ["ch6.x", "ch6.y", "ch6.z"]})
    md = markdown(physics, verdicts(t))
    assert "| 07 | `ch6.x` | 2/3 (d) | **fragile** |" in md
    assert "| 07 | `ch6.y` | 3/3 (d) | holds |" in md
    assert (
        "| 08 | `ch6.z` | — | not studied |" in md and "3 physics keys: 2 studied, 1 fragile" in md
    )


def test_verdicts_name_a_missing_column_and_read_an_empty_folder(tmp_path):
    with pytest.raises(ValueError, match="nominal_status"):
        verdicts(_table(["reproduced"]).drop(columns="nominal_status"))
    assert read_verdicts(tmp_path).empty
    assert markdown(pd.DataFrame(columns=["notebook", "key"]), read_verdicts(tmp_path)) == ""
    _table(["reproduced", "DIFFERS"]).to_csv(tmp_path / "d.csv", index=False)
    assert bool(read_verdicts(tmp_path).fragile.iloc[0])


def test_physics_statuses_read_only_physics_rows_and_join_a_keys_experiments(tmp_path):
    pd.DataFrame(
        {
            "notebook": ["07", "07", "07", "04"],
            "key": ["ch6.a", "ch6.a", "ch6.b", "ch6.c"],
            "status": ["reproduced", "DIFFERS", "reproduced", "reproduced"],
            "evidence": ["physics", "physics", "computed", "physics"],
        }
    ).to_csv(tmp_path / "ledger.csv", index=False)
    assert _physics_statuses(tmp_path / "ledger.csv") == {
        ("07", "ch6.a"): "DIFFERS,reproduced",
        ("04", "ch6.c"): "reproduced",
    }


def test_the_lab_declares_what_it_varies_and_refuses_the_rest(tmp_path, monkeypatch):
    from kinesthetic.paths import RAW_DIR
    from kinesthetic.run import sensitivity
    from kinesthetic.sim import virtual_lab
    from lab_command import in_process

    six = unpublished(
        "ch6_multilink"
    )  # through the lab's command (its own process), as the study asks
    assert six["joint_stiffness_nm_rad"] == pytest.approx(0.023) and len(six) == 7
    monkeypatch.setattr(sensitivity, "_lab", in_process)  # the same command, in this process
    assert set(unpublished("ch5_closed_loop")) >= {"regulator_settle_s", "sensor_noise_kohm"}
    assert virtual_lab.unpublished("realistic_finger") == {}
    with pytest.raises(ValueError, match="link_length_m"):
        virtual_lab.generate("ch6_multilink", tmp_path, physics={"link_length_m": 0.03})
    with pytest.raises(ValueError, match="never written over the shipped dataset"):
        virtual_lab.generate(
            "ch5_closed_loop", RAW_DIR / "ch5_closed_loop", physics={"sensor_noise_kohm": 0.2}
        )


def test_a_sample_differs_from_the_shipped_data_and_says_so(tmp_path):
    from kinesthetic.sim import virtual_lab

    virtual_lab.generate("ch5_closed_loop", tmp_path, physics={"sensor_noise_kohm": 0.36})
    shipped = pd.read_csv(virtual_lab.RAW_DIR / "ch5_closed_loop" / "runs.csv")
    sample = pd.read_csv(tmp_path / "runs.csv")
    assert list(sample.columns) == list(shipped.columns) and len(sample) == len(shipped)
    assert not np.allclose(sample.y, shipped.y)
    assert "Sensitivity sample" in (tmp_path / "README.md").read_text()


def test_a_failed_notebook_is_reported_with_the_line_that_raised(tmp_path):
    import nbformat

    from kinesthetic.run.sensitivity import _failure

    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("assert x > 1")
    cell.outputs = [
        nbformat.v4.new_output(
            "error",
            ename="AssertionError",
            evalue="",
            traceback=[
                "\x1b[31mAssertionError\x1b[39m",
                "Cell In[3], line 2\n\x1b[32m---> 2\x1b[39m assert x > 1",
            ],
        )
    ]
    nb.cells = [cell]
    nbformat.write(nb, tmp_path / "f.ipynb")
    assert _failure("notebook 07 failed: AssertionError: \nkept", tmp_path / "f.ipynb") == (
        "notebook 07 failed: AssertionError:  at `assert x > 1`"
    )
    assert _failure("notebook 07 failed: X\nkept", None) == "notebook 07 failed: X"
