"""kinesthetic.control.firmware: the generated C on an emulated ATmega328P (avr-gcc -Os + simavr).

The published designs (Ch. 5 Eq. (5.7) read as (z − 0.955) with Kc in PSI/kΩ, Ch. 7 Eq. (7.13)
with gain Kc·h, the Ch. 6 two-zero design of data/raw/ch6_multilink/controller.json), generated
by kinesthetic.control.codegen, match the Python controller over 1000 steps that saturate the command at
both limits; the processor-in-the-loop closed loop matches the Python closed loop; the Arduino
sketch compiles. Without gcc-avr / avr-libc / simavr these tests skip and name what is missing.
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from kinesthetic import paths
from kinesthetic.control import codegen, firmware
from kinesthetic.control.controllers import DiscreteController, SaveFreezeRestore
from kinesthetic.control.firmware import toolchain
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.virtual_lab import ch5_closed_loop as ch5
from kinesthetic.touch import references
from kinesthetic.touch.detection import ThresholdDetector

REASON = firmware.why_unavailable()
needs_avr = pytest.mark.skipif(
    bool(REASON), reason=f"AVR toolchain/emulator not installed: {REASON}"
)

# float32 rounding integrated twice by (z − 1)²: differences are stated relative to the command
# range u_max − u_min. Measured on 1000 steps: ≤ 5e-6 (see benchmarks/bench_firmware.py).
REL_TOL = 5e-5
BUDGET_CYCLES = (
    0.05 * 16e6
)  # the 50 ms sample of the Ch. 6 design at 16 MHz (the shortest published h)


def published(name: str, antiwindup: bool = True) -> DiscreteController:
    if name == "ch5":
        return ch5.controller(antiwindup=antiwindup)
    if name == "ch7":
        return DiscreteController.double_integrator(
            0.25, [0.35, 0.85], 0.15, u_min=0.0, u_max=50.0, gain_scale=0.15, antiwindup=antiwindup
        )
    c6 = json.loads((paths.RAW_DIR / "ch6_multilink" / "controller.json").read_text())
    lo, hi = c6["p_limits"]
    return DiscreteController.double_integrator(
        c6["gain"], c6["zeros"], c6["dt_s"], u_min=lo, u_max=hi, antiwindup=antiwindup
    )


@needs_avr
@pytest.mark.parametrize(
    "name,antiwindup", [("ch5", True), ("ch7", True), ("ch6", True), ("ch7", False)]
)
def test_published_design_on_the_mcu_matches_python(tmp_path, name, antiwindup):
    ctrl = published(name, antiwindup)
    src, _ = codegen.write_c(ctrl, tmp_path, f"dc_{name}")
    errors = firmware.excitation(ctrl, 1000)
    r = firmware.measure(src, errors=errors, controller=ctrl)
    assert r["steps"] == 1000
    assert 100 <= r["saturated_steps"] <= 990  # both regimes: at a limit and inside the range
    assert r["max_rel_diff"] <= REL_TOL
    assert r["max_abs_diff"] <= REL_TOL * (ctrl.u_max - ctrl.u_min)
    assert (
        r["identical_saturated"] >= 0.99 * r["saturated_steps"]
    )  # the clamped values are the same floats
    assert (
        r["flash_bytes"] < toolchain.FLASH_BYTES - 2048
        and r["ram_bytes"] + r["stack_bytes"] < toolchain.RAM_BYTES
    )
    assert 10 < r["stack_bytes"] < 256
    # software float: more than a few hundred cycles, far below the budget
    assert 300 < r["cycles_min"] <= r["cycles_max"] < BUDGET_CYCLES
    assert r["period_share"] == pytest.approx(r["cycles_max"] / (ctrl.dt * 16e6), rel=1e-12)


@needs_avr
def test_cycle_count_of_a_known_delay(tmp_path):
    """A stand-in 'controller' that burns exactly 5000 cycles: timer 1 sees 5000 + call/return (~12 cycles),
    plus the overflow interrupt (~40 cycles) in the steps it lands in (one per 65 536 cycles)."""
    (tmp_path / "busy.h").write_text("void busy_reset(void);\nfloat busy_step(float error);\n")
    (tmp_path / "busy.c").write_text(
        '#include "busy.h"\nvoid busy_reset(void) {}\n'
        "float busy_step(float error) { __builtin_avr_delay_cycles(5000); return error; }\n"
    )
    errors = np.linspace(-3.0, 3.0, 50)
    u, cycles, stack = firmware.harness.run_open_loop(tmp_path / "busy.c", errors)
    np.testing.assert_array_equal(
        u, errors.astype(np.float32)
    )  # the float bit patterns make the round trip
    assert (
        2 <= stack < 100
    )  # the return addresses of main's calls and the interrupt's saved registers
    assert np.all(cycles >= 5000) and np.median(cycles) <= 5000 + 20
    slow = cycles > np.median(cycles)
    assert 1 <= slow.sum() <= 5 and np.all(
        cycles[slow] <= 5000 + 20 + 60
    )  # ~50·5070/65536 ≈ 4 overflows


@needs_avr
def test_closed_loop_ch7_arx_on_the_mcu(tmp_path):
    ctrl = published("ch7")
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_ch7")
    # the top of the triangle (2600) is beyond G(1)·50 kPa ≈ 2177: the command saturates at 50 kPa
    r = firmware.closed_loop(
        src, ArxFinger(rng=3), references.Triangle(200.0, 2600.0, 6.0), ctrl, 200
    )
    assert r["steps"] == 200 and r["saturated_steps"] >= 20
    assert r["max_abs_diff_command"] <= REL_TOL * 50.0
    assert r["max_abs_diff_y"] <= REL_TOL * float(np.ptp(r["python"]["y"]))
    assert 300 < r["cycles_min"] <= r["cycles_max"] < BUDGET_CYCLES


@needs_avr
def test_closed_loop_ch5_static_map_with_touch_block(tmp_path):
    ctrl = published("ch5")
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_ch5")
    # Fig. 5.6D's triangle up to 190 kΩ > ΔR(50 kPa): saturation, and an error beyond T = 33 kΩ
    r = firmware.closed_loop(
        src,
        ch5.plant(seed=20),
        references.Triangle(*ch5.SATURATION_SPAN, 5.0),
        ctrl,
        200,
        detector=ThresholdDetector(ch5.THRESHOLD_KOHM),
    )
    assert r["saturated_steps"] >= 20 and r["python"]["touch"].any() and r["touch_same"]
    assert r["max_abs_diff_command"] <= REL_TOL * 50.0
    assert r["max_abs_diff_y"] <= REL_TOL * float(np.ptp(r["python"]["y"]))


@needs_avr
def test_save_freeze_restore_around_the_mcu(tmp_path):
    """Ch. 6's save/freeze/restore (§6.4.4) wrapped around the MCU: the restore is <prefix>_reset_to on the chip."""
    ctrl = published("ch6")
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_ch6")
    k = np.arange(240)
    errors = 3.0 * np.sin(2 * np.pi * k / 60.0) + 0.2 * np.cos(2 * np.pi * k / 7.0)
    contact = ((k >= 50) & (k < 80)) | (
        (k >= 150) & (k < 170)
    )  # two contacts: freeze, then restore
    with firmware.McuController(src, ctrl) as mcu:
        sfr_mcu, sfr_py = (
            SaveFreezeRestore(mcu, hold="saved"),
            SaveFreezeRestore(ctrl, hold="saved"),
        )
        u_mcu = np.array([sfr_mcu.step(e, contact=c) for e, c in zip(errors, contact)])
        cycles = np.asarray(mcu.cycles)
    u_py = np.array([sfr_py.step(float(np.float32(e)), contact=c) for e, c in zip(errors, contact)])
    assert cycles.size == (~contact).sum()  # frozen samples do not step the controller
    assert (
        sfr_py.saved_u > 0 and np.ptp(u_py[contact]) > 0
    )  # a command was saved, and it changed between contacts
    assert np.max(np.abs(u_mcu - u_py)) <= REL_TOL * (ctrl.u_max - ctrl.u_min)


@needs_avr
@pytest.mark.parametrize("sensor", ["oscillator", "adc"])
def test_sketch_compiles_for_the_atmega328p(tmp_path, sensor):
    ctrl = published("ch5")
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_ch5")
    ino = firmware.sketch(
        src,
        controller=ctrl,
        threshold=ch5.THRESHOLD_KOHM,
        ref_low=ch5.TOUCH_SPAN[0],
        ref_high=ch5.TOUCH_SPAN[1],
        ref_period_s=4.0,
        sensor=sensor,
    )
    assert ino == tmp_path / "dc_ch5.ino"
    text = ino.read_text()
    assert "void setup(void)" in text and "void loop(void)" in text and "dc_ch5_step(e)" in text
    assert "#define SAMPLE_TICKS 50000u" in text  # 0.2 s at 16 MHz / 64
    size = firmware.build_sketch(ino)
    assert (
        1000 < size["flash_bytes"] < toolchain.FLASH_BYTES - 2048
    )  # room for the Nano's bootloader
    assert size["ram_bytes"] < toolchain.RAM_BYTES


def test_bad_inputs(tmp_path):
    ctrl = published("ch7")
    with pytest.raises(ValueError, match="missing.c: file not found"):
        firmware.measure(tmp_path / "missing.c", errors=[0.0], controller=ctrl)
    with pytest.raises(ValueError, match="n_steps"):
        firmware.excitation(ctrl, 0)
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_x")
    with pytest.raises(ValueError, match="errors"):
        firmware.measure(src, errors=[0.0, float("nan")], controller=ctrl)
    with pytest.raises(ValueError, match="h_s"):
        firmware.measure(src, errors=[0.0], controller=ctrl, h_s=0.0)
    with pytest.raises(ValueError, match="sensor"):
        firmware.sketch(
            src,
            controller=ctrl,
            threshold=1.0,
            ref_low=0.0,
            ref_high=1.0,
            ref_period_s=1.0,
            sensor="x",
        )
    with pytest.raises(ValueError, match="ref_low"):
        firmware.sketch(
            src, controller=ctrl, threshold=1.0, ref_low=2.0, ref_high=1.0, ref_period_s=1.0
        )
    with pytest.raises(ValueError, match="n_steps"):
        firmware.closed_loop(src, ArxFinger(), references.Triangle(0.0, 1.0, 1.0), ctrl, 1)


def test_excitation_saturates_both_limits_in_python():
    ctrl = published("ch6")
    e = firmware.excitation(ctrl, 1000)
    u = firmware.harness.python_commands(ctrl, e)
    assert np.array_equal(e, e.astype(np.float32))  # float32 values
    assert (u == ctrl.u_max).sum() > 100 and (u == ctrl.u_min).sum() > 100
    assert ((u > ctrl.u_min) & (u < ctrl.u_max)).sum() > 100


def test_missing_tools_are_named(monkeypatch):
    monkeypatch.setattr(
        shutil, "which", lambda tool: None if tool == "simavr" else "/usr/bin/" + tool
    )
    assert "simavr" in firmware.why_unavailable() and not firmware.available()
    with pytest.raises(RuntimeError, match="simavr"):
        toolchain.require()
