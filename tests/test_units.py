"""kinesthetic.io.units: the unit of the signal and the pressure from setup.json or a column."""

from kinesthetic.io import units
from kinesthetic.io.setup import Setup


def test_units_from_setup_then_column_then_default():
    s = Setup(units={"y": "kOhm", "p": "kPa"})
    assert units.signal_unit(s) == "kΩ"
    assert units.pressure_unit(s) == "kPa"
    assert units.signal_unit({"units": {"y": "v"}}) == "V"
    assert units.signal_unit(Setup(), column="R_curv_kohm") == "kΩ"
    assert units.pressure_unit(None, column="p_meas_kpa") == "kPa"
    assert units.signal_unit(Setup(), default="mm") == "mm"
    assert units.signal_unit(Setup()) == ""
    assert units.pretty("dimensionless command") == "dimensionless command"


def test_label():
    assert units.label("error e", "kΩ") == "error e (kΩ)"
    assert units.label("error e", "") == "error e"
