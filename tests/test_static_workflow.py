"""Notebook 01's plumbing (kinesthetic.sensing.static_workflow, published_static) on numbers
computed here independently."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from kinesthetic.ledger import report
from kinesthetic.sensing import published_static, static, static_workflow


def _slopes(pub):
    return dict(
        g41=pub["4.1"].derivative([0.0, 160.0, 165.0]),
        g42=pub["4.2"].derivative([0.0, 160.0, 165.0]),
        b52=static.derivative_bounds(pub["5.2"], 0, 50),
        crit52=pub["5.2"].critical_points(),
        b54=static.derivative_bounds(pub["5.4"], 0, 50),
        mono54=static.monotonic_range(pub["5.4"], 0, 50),
    )


def test_closing_without_data_has_the_two_printing_errors_and_the_tube_claim():
    pub = published_static.printed_relations()
    table, recovery, models, inputs = published_static.closing(_slopes(pub), pub, None, None, "x")
    assert len(table) == 7 and recovery.empty and models.empty
    assert sorted(table.loc[table.status == report.STATUS_PRINTING_ERROR, "key"]) == [
        "ch4.curv_free_dmax",
        "ch5.curv_free_dmin",
    ]
    assert table.loc[table.status == report.STATUS_DIFFERS, "key"].tolist() == [
        "ch5.relations_positive_slope"
    ]
    # (4.1) ΔR = 0.0064 p² + 0.93 p + c: the slope at 160 kPa is 2·0.0064·160 + 0.93 by hand
    row = table.set_index("key").loc["ch4.curv_free_dmax"]
    assert float(row.reproduced) == pytest.approx(2 * 0.0064 * 160 + 0.93, abs=5e-4)
    assert "ch4.p_max_kpa" not in set(inputs.key) and "ch5.h_s" in set(inputs.key)


def test_recover_ch5_names_the_finger_parameter_when_it_has_no_tube_relation():
    pub = published_static.printed_relations()
    with pytest.raises(ValueError, match=r"parameter ch5_finger='nobody'.*finger1"):
        published_static.recover_ch5("data/raw/ch5_fingers", "nobody", pub, "bic")
    assert published_static.recover_ch5("", "finger1", pub, "bic") is None


def test_recovery_of_the_shipped_ch4_data_holds_and_finds_the_printing_error():
    pub = published_static.printed_relations()
    rec = published_static.recover_ch4("data/raw/ch4_harvard_ssa", pub, "bic")
    assert rec.holds() and [m["bic_choice"] for m in rec.models] == ["poly 2", "exp", "poly 2"]
    rows = pd.DataFrame(rec.slopes)
    # the printed 3.042 is the slope at 165 kPa: inside 3 s.e. there, outside at 160 kPa
    assert (rows.inside == (rows.expected == "inside")).all(), rows
    assert rows.expected.tolist().count("outside") == 1


def test_realistic_fit_measures_the_gap_between_the_up_and_the_down_branch(tmp_path):
    rng = np.random.default_rng(5)
    up = np.arange(0, 51, 5.0)
    p = np.concatenate([up, up[::-1]])
    gap = np.where(np.arange(p.size) >= up.size, 0.3, 0.0)  # the down branch 0.3 kΩ higher
    r = 40 + 0.5 * p + 0.004 * p**2 + gap + rng.normal(0, 0.002, p.size)
    df = pd.DataFrame(
        {"finger": "h", "condition": "free", "object": "", "pressure_kpa": p, "R_curv_kohm": r}
    )
    df.to_csv(tmp_path / "characterization.csv", index=False)
    out = static_workflow.fit_realistic(
        str(tmp_path), criterion="bic", h_s=0.2, band_level=0.95, flat_level=0.99
    )
    assert out.hysteresis["curvature/free"] == pytest.approx(0.3, abs=0.01)
    # slope 0.5 + 0.008 p ≤ 0.9 on [0, 50]: K_max = 2/(0.2·0.9)
    assert out.gain["curvature/free"]["K_max"] == pytest.approx(2 / (0.2 * 0.9), rel=0.03)
    assert out.to_dict()["fits"]["curvature/free"]["model"] == "poly"


def test_model_table_scores_the_fourth_order_polynomial_against_the_choice():
    rng = np.random.default_rng(6)
    p = np.repeat(np.arange(0, 51, 2.5), 4)
    quartic = 1e-5 * p**4 - 1e-3 * p**3 + 0.03 * p**2 + 0.8 * p
    rels = {("f", "curvature/free"): (p, quartic + rng.normal(0, 0.05, p.size))}
    choice, candidates = static_workflow.choose_models(rels, "bic", "here")
    t = static_workflow.model_table(choice, candidates, "bic")
    cand = candidates[("f", "curvature/free")]
    expected = float(cand.loc[(cand.model == "poly") & (cand.degree == 4), "bic"].iloc[0])
    assert t.dBIC_poly4.iloc[0] == pytest.approx(expected - cand.bic.min(), abs=1e-9)
    assert t.dBIC_poly4.iloc[0] >= 0
