"""The operating point estimated with θ (issue 21, item 2) on generated fingers that start from rest."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from generated_finger import GeneratedFinger, write_dataset
from kinesthetic.ident import arx_workflow, sysid
from kinesthetic.io import load_identification


def records(tmp_path, finger: GeneratedFinger, seed: int = 0):
    """The generator's estimation and validation records as one experiment (load_identification)."""
    write_dataset(tmp_path, finger, seed=seed, drag=False)
    path = tmp_path / "identification.csv"
    df = pd.read_csv(path)
    df["experiment"] = "prbs"  # the generator names the two roles differently
    df.to_csv(path, index=False)
    recs = load_identification(tmp_path)["prbs"]
    return recs["estimation"], recs["validation"]


def true_theta(finger: GeneratedFinger) -> np.ndarray:
    """[a1, a2, a3, b1, b2, b3] in the A(z) = 1 + a1 z⁻¹ + … convention of sysid."""
    return np.r_[-np.asarray(finger.theta[:3]), finger.theta[3:]]


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    """(sign, nk) → the finger, its records and their identification with the default offsets:
    each finger identified once, read by every test of it."""
    done = {}

    def get(sign: int, nk: int):
        if (sign, nk) not in done:
            finger = GeneratedFinger(sign=sign, nk=nk)
            est, val = records(tmp_path_factory.mktemp("records"), finger)
            ide = arx_workflow.identify("prbs", est, val, max_delay=10)  # the default: intercept
            done[sign, nk] = finger, est, val, ide
        return done[sign, nk]

    return get


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("nk", [1, 3])
def test_intercept_default_recovers_the_true_structure_from_rest(identified, sign, nk):
    finger, _, _, ide = identified(sign, nk)
    mdl = ide.model
    assert ide.offsets.method == "intercept"
    assert (mdl.n, mdl.m, mdl.delay) == (3, 3, nk)
    assert np.all(np.abs(mdl.theta - true_theta(finger)) < 3 * mdl.param_std)
    assert abs(mdl.intercept - finger.intercept) < 3 * mdl.intercept_std
    assert mdl.rest_output == pytest.approx(finger.rest, abs=0.05)
    assert np.sign(mdl.dcgain()) == sign and mdl.dcgain() == pytest.approx(finger.dcgain, rel=0.01)
    assert ide.verdict.verdict == "ok" and ide.fit_simulated > 99
    entry = ide.to_dict()["intercept"]
    assert entry["estimated"] and entry["std"] == pytest.approx(mdl.intercept_std)


def test_mean_removal_biases_a_record_from_rest(identified):
    """The issue's case: the old default (means subtracted) loses the structure on the same record."""
    _, est, val, new = identified(-1, 3)  # offsets="intercept", the default
    assert new.offsets.method == "intercept"
    old = arx_workflow.identify("prbs", est, val, offsets="mean", max_delay=10)
    assert (new.model.n, new.model.m, new.model.delay) == (3, 3, 3) and new.sweep.stopped
    assert (old.model.n, old.model.m) != (3, 3) and not old.sweep.stopped  # 1 % rule runs to 6
    assert old.verdict.verdict == "weak" and new.verdict.verdict == "ok"
    assert old.fit_simulated < new.fit_simulated - 0.5


def test_intercept_model_predicts_and_simulates_around_its_operating_point():
    rng = np.random.default_rng(4)
    finger = GeneratedFinger(sign=-1, nk=2, noise=0.0)
    u = np.repeat(rng.choice([10.0, 40.0], 400), 3)
    y = finger.respond(u, rng)
    mdl = sysid.fit_arx(y, u, 3, 3, 2, 0.1, intercept=True)
    assert mdl.n_params == 7 and mdl.intercept == pytest.approx(finger.intercept, rel=1e-6)
    assert np.allclose(mdl.simulate(u, y[:4])[4:], y[4:], atol=1e-6)
    assert np.allclose(mdl.predict(y, u), y, atol=1e-6)
    assert mdl.operating_input(finger.rest - 5.0) == pytest.approx(5.0 / abs(finger.dcgain))
    drifted = y + 0.02 * np.arange(y.size) * 0.1
    md = sysid.fit_arx(drifted, u, 3, 3, 2, 0.1, intercept=True, drift=True)
    assert md.offset_terms == ("intercept", "drift") and np.isfinite(md.drift_std)
    assert np.allclose(md.simulate(u, drifted[:4])[4:], drifted[4:], atol=1e-5)
