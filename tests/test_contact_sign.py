"""kinesthetic.io.contact_sign: one contact direction per dataset, from every source it has."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinesthetic.io.contact_sign import ContactSign, SignError, for_dataset, of_value, plant_gain
from kinesthetic.io.setup import Setup

P = np.linspace(0.0, 40.0, 50)
Y_FALLING = 100.0 - 2.0 * P  # a falling sensor's free runs: slope −2
FREE = "slope of y on p over the free runs"
PLANT = {"plant": {"num": [-0.5], "den": [1.0, -0.8], "h_s": 0.1}}  # G(1) = −2.5


def test_contact_error_is_positive_in_contact_for_either_sign():
    e = np.array([1.0, -2.0])
    assert ContactSign(-1, "x").contact_error(e).tolist() == [-1.0, 2.0]
    assert ContactSign(1, "x").word == "rising" and ContactSign(-1, "x").word == "falling"
    with pytest.raises(ValueError):
        ContactSign(0, "x")
    with pytest.raises(SignError, match="gain.*no contact direction"):
        of_value(0.0, "gain")
    assert plant_gain(PLANT["plant"]) == pytest.approx(-2.5)


def test_setup_then_the_plant_then_the_data(tmp_path):
    assert for_dataset(Setup(), tmp_path, {FREE: (P, Y_FALLING)}).sign == -1
    both = for_dataset(Setup(extra=PLANT), tmp_path, {FREE: (P, Y_FALLING)})
    assert both.sign == -1 and "extra.plant" in both.source
    declared = for_dataset(Setup(contact_sign=-1), tmp_path, {FREE: (P, Y_FALLING)})
    assert declared.source == "setup.json contact_sign"
    with pytest.raises(SignError, match=r"contact_sign \+1 disagrees with slope of y on p"):
        for_dataset(Setup(contact_sign=1), tmp_path, {FREE: (P, Y_FALLING)})
    up = {"plant": {**PLANT["plant"], "num": [0.5]}}
    with pytest.raises(SignError, match="extra.plant.*disagrees.*slope of y on p"):
        for_dataset(Setup(extra=up), tmp_path, {FREE: (P, Y_FALLING)})
    assert for_dataset(Setup(), tmp_path, required=False) is None
    with pytest.raises(SignError, match="declare setup.json contact_sign.*does not vary"):
        for_dataset(Setup(), tmp_path, {FREE: (P, np.full(50, 3.0))})


def test_the_chain_is_checked_against_the_data(tmp_path):
    (tmp_path / "04_arx_identification.json").write_text(
        json.dumps({"contact_sign": {"sign": -1, "source": "identified DC gain"}})
    )
    chain = for_dataset(Setup(), tmp_path)
    assert chain.sign == -1 and chain.source.startswith("04_arx_identification")
    assert for_dataset(Setup(), tmp_path, {FREE: (P, Y_FALLING)}).sign == -1
    with pytest.raises(SignError, match="04_arx_identification.*disagrees.*slope of y on p"):
        for_dataset(Setup(), tmp_path, {FREE: (P, -Y_FALLING)})
