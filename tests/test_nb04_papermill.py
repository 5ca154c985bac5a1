"""notebooks/04_arx_identification.ipynb run by papermill on a system it has never seen."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import papermill as pm
import pytest
import scipy.signal as sig

from kinesthetic.paths import ROOT

NOTEBOOK = ROOT / "notebooks" / "04_arx_identification.ipynb"
A_TRUE = np.real(np.poly([0.8, 0.5 + 0.4j, 0.5 - 0.4j]))  # third order, h = 0.05 s
B_TRUE = np.array([1.0, 0.5, 0.25])


def record(name, role, n, rng):
    """PRBS p ∈ {0, 2} (the Ch. 6 finger's dimensionless input) through A y = B p + e."""
    flips = rng.random(n) < 0.5
    p = 1.0 + np.where(np.cumsum(flips) % 2 == 0, 1.0, -1.0)
    y = sig.lfilter(np.r_[0.0, B_TRUE], A_TRUE, p) + sig.lfilter([1.0], A_TRUE, rng.normal(0, 0.05, n))
    return pd.DataFrame({"experiment": name, "role": role, "t_s": 0.05 * np.arange(n), "p_kpa": p, "y": y})


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nb04")
    rng = np.random.default_rng(2024)
    raw = tmp / "raw"
    raw.mkdir()
    pd.concat([record("third_order", "estimation", 1500, rng), record("third_order", "validation", 600, rng)]
              ).to_csv(raw / "identification.csv", index=False)
    pm.execute_notebook(NOTEBOOK, tmp / "out.ipynb", kernel_name="python3", cwd=str(tmp), progress_bar=False,
                        parameters={"raw_dir": str(raw), "processed_dir": str(tmp / "processed"),
                                    "figures_dir": str(tmp / "figures"), "paper_model": "none"})
    return tmp, json.loads((tmp / "processed" / "04_arx_identification.json").read_text())


def test_sweep_selects_the_true_order_and_coefficients_within_noise(run):
    _, res = run
    m = res["models"]["third_order"]
    assert m["selected_order"] == 3 and m["dt_s"] == pytest.approx(0.05)
    assert [s["n"] for s in m["order_sweep"]] == [1, 2, 3, 4, 5, 6]
    assert m["order_sweep"][0]["improvement"] is None and m["order_sweep"][3]["improvement"] < 0.01
    theta = np.r_[m["A"][1:], m["B"]]
    truth = np.r_[A_TRUE[1:], B_TRUE]
    assert m["A"][0] == 1.0 and len(m["B"]) == 3
    assert np.all(np.abs(theta - truth) < 4 * np.asarray(m["param_std"]))
    assert m["fit_percent_validation"] > 95
    assert m["residual_whiteness_pass"] and m["cross_correlation_pass"]
    assert "paper_comparison" not in res


def test_paper_reduction_and_figures(run):
    tmp, res = run
    red = res["paper_reduction"]
    num, den = np.asarray(red["num"]), np.asarray(red["den"])
    assert num[0] / den[0] == pytest.approx(1.9502, rel=0.03)  # Eq. (6.13)
    np.testing.assert_allclose(den / den[0], [1, -1.263, 0.2632], atol=5e-4)
    assert red["dcgain"] == pytest.approx(28.0, abs=0.05) and len(red["removed"]) == 2
    assert red["printed_dcgain"] == pytest.approx(61.43, abs=0.05)
    names = {p.name for p in (tmp / "figures").glob("*.png")}
    assert {"04_order_sweep.png", "04_fig7_4_validation.png", "04_fig6_5_bode.png"} <= names
    assert "04_fig7_3_tap.png" not in names  # no impulse records in this dataset


def test_unknown_paper_model_is_rejected(tmp_path):
    with pytest.raises(pm.PapermillExecutionError, match="paper_model"):
        pm.execute_notebook(NOTEBOOK, tmp_path / "out.ipynb", kernel_name="python3", cwd=str(tmp_path),
                            progress_bar=False, parameters={"paper_model": "ch9", "processed_dir": str(tmp_path),
                                                            "figures_dir": str(tmp_path)})
