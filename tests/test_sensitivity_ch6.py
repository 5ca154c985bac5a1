"""The Ch. 6 sensitivity study (issue 25 item 5): the multi-link finger's unpublished parameters
reach ``ch6_free_errors`` (notebook 06's extra free runs) as they reach ``ch6_multilink``, and the
``ch6`` study runs 06 beside the sample's datasets."""

from __future__ import annotations

import pandas as pd
import pytest

from kinesthetic.run import sensitivity
from kinesthetic.run.sensitivity import STUDIES, _unpublished
from kinesthetic.sim import virtual_lab
from kinesthetic.sim.virtual_lab import ch6_free_errors, ch6_multilink
from lab_command import in_process


def test_the_free_error_runs_vary_the_same_finger_as_the_suite(monkeypatch):
    monkeypatch.setattr(sensitivity, "_lab", in_process)  # the lab's command, in this process
    s = STUDIES["ch6"]
    assert _unpublished(s, "ch6") == virtual_lab.unpublished("ch6_free_errors")
    assert virtual_lab.unpublished("ch6_free_errors") == virtual_lab.unpublished("ch6_multilink")
    # 04 reads the sample's records, 06 both generated datasets; the chain runs on the first
    read = {v for p in s.passes for v in p.params.values()}
    assert read == set(s.generates) == {"ch6_multilink", "ch6_free_errors"}
    assert [p.dataset for p in s.passes] == ["ch6_multilink", "ch7_soft_finger", "ch7_free_motion"]
    assert [p.only for p in s.passes[1:]] == [("04",), ("06",)] and s.chapter == "ch6"


def test_a_sample_of_the_free_errors_carries_its_noise_into_the_data(tmp_path, monkeypatch):
    """One constant-reference free run (the first of the suite), shipped and with the sensor noise
    ×4: the settled error's spread grows with the noise (σ = 0.02 mm → 0.08 mm; the loop's own
    residual error is below the shipped noise), under the controller tuned on the sample."""
    first = ch6_multilink.run_specs()[0]
    assert first.task == "free_motion" and first.reference_kind == "constant"
    monkeypatch.setattr(ch6_free_errors, "REPEATS", 1)
    monkeypatch.setattr(ch6_multilink, "run_specs", lambda: [first])
    noise = ch6_multilink.UNPUBLISHED["noise_std_mm"]
    spread = {}
    for name, physics in (("shipped", None), ("noisy", {"noise_std_mm": 4 * noise})):
        out = tmp_path / name
        out.mkdir()
        ch6_free_errors.generate(out, physics=physics)
        runs = pd.read_csv(out / "error_runs.csv")
        spread[name] = runs.loc[runs.t_s > 6.0, "error"].std()
        readme = (out / "README.md").read_text()
        assert ("Sensitivity sample" in readme) == (physics is not None)
    assert noise < spread["shipped"] < 2 * noise
    assert spread["noisy"] == pytest.approx(4 * spread["shipped"], rel=0.35)
