"""The plumbing of notebook 07 (issue 23 item 2) on small logs written here:
touch.contact_workflow, touch.soft_contact_workflow, touch.published_contact."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from kinesthetic.ledger import report
from kinesthetic.touch import contact_workflow as cw
from kinesthetic.touch import published_contact
from kinesthetic.touch import soft_contact_workflow as sw


def test_antiwindup_table_brackets_the_save_level_between_two_samples():
    # |e| < 0.25 last at sample 2 (command 1.2): saved; the command keeps integrating on samples
    # 3–4 (|e| 0.3, 0.5), then the block (samples 5–7) restores and holds 1.2
    e = [0.1, 0.1, 0.2, 0.3, 0.5, 2.0, 2.0, 2.0, 0.1, 0.1]
    p = [1.0, 1.1, 1.2, 1.3, 1.4, 1.2, 1.2, 1.2, 1.5, 1.6]
    log = pd.DataFrame(
        {"t_s": np.arange(10.0), "error": e, "p_cmd_kpa": p, "contact": [0] * 5 + [1] * 3 + [0] * 2}
    )
    drag = SimpleNamespace(names=["d"], logs={"d": log.assign(contact=log.contact.astype(bool))})
    row = cw.antiwindup_table(drag, "p_cmd_kpa", save_below=0.25).iloc[0]
    assert row.saved_p == row.held_p_min == row.held_p_max == 1.2
    assert (row.abs_error_at_save, row.min_abs_error_unsaved) == (0.2, 0.3)
    assert row.max_abs_error_after_release == 0.1
    assert list(cw.antiwindup_table(SimpleNamespace(names=[], logs={}), "p", 0.25).columns) == (
        cw.ANTIWINDUP_COLUMNS
    )


def _firm(t_detect: float, errors: list[float]) -> SimpleNamespace:
    log = pd.DataFrame({"t_s": 0.1 * np.arange(len(errors)), "error": errors})
    return SimpleNamespace(run="press", log=log, threshold=3.0, t_detect=t_detect)


def test_check_data_refuses_a_latched_block_that_is_not_the_first_abs_e_over_T():
    errors = [0.0, -3.5, 1.0, 4.0, 5.0]  # |e| > 3 first at 0.1 s (a negative excursion)
    cw.check_data(_firm(0.1, errors), None, reproduction=True)  # the on-board rule is |e| > T
    with pytest.raises(
        ValueError, match=r"run press: .*\(0\.3 s\).*first \|e\| > T = 3 \(0\.1 s\)"
    ):
        cw.check_data(_firm(0.3, errors), None, reproduction=True)
    cw.check_data(_firm(0.3, errors), None, reproduction=False)  # your finger: its own block


def test_soft_lag_is_nan_for_an_edge_before_any_true_change():
    truth = pd.DataFrame({"edge": ["front", "back"], "t_s": [2.0, 5.0], "position_m": [0.10, 0.16]})
    early = SimpleNamespace(edge="front", t_s=1.0, position_m=0.09)
    late = SimpleNamespace(edge="back", t_s=5.5, position_m=0.1645)
    assert np.isnan(sw._lag(early, truth))
    assert sw._lag(late, truth) == pytest.approx(4.5)
    assert sw.light_detected(None) is False


def test_closing_ch6_on_a_finger_that_never_touches_nor_taps_gives_differs_rows():
    blocks = pd.DataFrame({"front_m": [0.2, 0.4]})  # two of the three printed boxes
    drag = SimpleNamespace(names=["d1", "d2"], blocks={"d1": blocks, "d2": blocks.iloc[:1]})
    c = SimpleNamespace(drag_controller={"save_below": 0.25}, setup=SimpleNamespace(h_s=0.05))
    ft = SimpleNamespace(t_impeded=None, t_detect=None, t_firm_mode=None, held_fraction=0.0)
    ft.hold_after_s = 1.8
    aw = pd.DataFrame(columns=cw.ANTIWINDUP_COLUMNS)
    tap = {"t2": {"period_s": 2.0, "lateral_detections": 0}, "t4": {"period_s": 4.0}}
    table, _ = published_contact.closing_ch6(
        c,
        ft=ft,
        drag=drag,
        height_corr={},
        debounce_fits=[],
        antiwindup=aw,
        save_lo=np.nan,
        save_hi=np.nan,
        holds_saved=True,
        tap=tap,
        ratio=None,
    )
    rows = table.set_index("key")
    assert rows.loc["ch6.drag_boxes_found", "reproduced"] == 1  # the fewest blocks over the drags
    for key in (
        "ch6.firm_impeded_s",
        "ch6.firm_contact_held",
        "ch6.drag_boxes_found",
        "ch6.drag_error_by_height",
        "ch6.tap_detection_ratio",
        "ch6.tap_slow_detects_quicker",
    ):
        assert rows.loc[key, "status"] == report.STATUS_DIFFERS, key
    assert "never touches the box" in rows.loc["ch6.firm_impeded_s", "note"]
