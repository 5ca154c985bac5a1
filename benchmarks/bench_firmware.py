"""Benchmark (not a test): the published controllers on an emulated ATmega328P (Arduino Nano, 16 MHz).

Run: ``.venv/bin/python benchmarks/bench_firmware.py`` (needs ``apt-get install gcc-avr avr-libc simavr``).
For the Ch. 5 design (Eq. (5.7) read as (z − 0.955), Kc in PSI/kΩ, h = 0.2 s), the Ch. 7 design
(Eq. (7.13), gain Kc·h, h = 0.15 s) and the Ch. 6 two-zero design of
data/raw/ch6_multilink/controller.json (h = 0.05 s), each with and without anti-windup, prints:
flash and static RAM (avr-size), peak stack, cycles per step min/max, the share of the sample period at 16 MHz and
the largest difference from the Python controller over 2000 saturating steps; then the
processor-in-the-loop closed loop (1000 samples) on the library's plants with the wall time of
both loops (MCU and Python), and the size of the generated Arduino sketch.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

from kinesthetic import paths
from kinesthetic.control import codegen, firmware
from kinesthetic.control.controllers import DiscreteController
from kinesthetic.sim.plants.arx import ArxFinger
from kinesthetic.sim.virtual_lab import ch5_closed_loop as ch5
from kinesthetic.touch import references

STEPS, LOOP_STEPS = 2000, 1000


def designs(antiwindup: bool) -> dict[str, DiscreteController]:
    c6 = json.loads((paths.RAW_DIR / "ch6_multilink" / "controller.json").read_text())
    return {
        "ch5": ch5.controller(antiwindup=antiwindup),
        "ch6": DiscreteController.double_integrator(
            c6["gain"],
            c6["zeros"],
            c6["dt_s"],
            u_min=c6["p_limits"][0],
            u_max=c6["p_limits"][1],
            antiwindup=antiwindup,
        ),
        "ch7": DiscreteController.double_integrator(
            0.25, [0.35, 0.85], 0.15, u_min=0.0, u_max=50.0, gain_scale=0.15, antiwindup=antiwindup
        ),
    }


def main() -> None:
    reason = firmware.why_unavailable()
    if reason:
        print(f"skipped: {reason}")
        sys.exit(0)
    tmp = Path(tempfile.mkdtemp(prefix="bench_firmware_"))
    print(f"open loop, {STEPS} steps of firmware.excitation (both limits), ATmega328P at 16 MHz")
    print(
        f"{'design':6} {'anti-windup':11} {'flash B':>8} {'RAM B':>6} {'stack B':>7} {'cycles min':>10} {'max':>6} "
        f"{'period %':>9} {'max |Δu|':>10} {'rel.':>8} {'sat.':>5} {'wall s':>7}"
    )
    for aw in (True, False):
        for name, ctrl in designs(aw).items():
            src, _ = codegen.write_c(ctrl, tmp, f"dc_{name}_{'aw' if aw else 'naw'}")
            t0 = time.perf_counter()
            r = firmware.measure(src, errors=firmware.excitation(ctrl, STEPS), controller=ctrl)
            wall = time.perf_counter() - t0
            print(
                f"{name:6} {str(aw):11} {r['flash_bytes']:8d} {r['ram_bytes']:6d} "
                f"{r['stack_bytes']:7d} {r['cycles_min']:10d} "
                f"{r['cycles_max']:6d} {100 * r['period_share']:9.4f} {r['max_abs_diff']:10.3e} "
                f"{r['max_rel_diff']:8.1e} {r['saturated_steps']:5d} {wall:7.2f}"
            )

    print(
        f"\nprocessor-in-the-loop, {LOOP_STEPS} samples (plant in Python, every command from the MCU)"
    )
    c6 = json.loads((paths.RAW_DIR / "ch6_multilink" / "controller.json").read_text())
    ctrls = designs(True)
    loops = {
        "ch5": (ch5.plant(seed=20), references.Triangle(*ch5.SATURATION_SPAN, 5.0)),
        "ch6": (
            ArxFinger(
                c6["arx_A"],
                c6["arx_B"],
                dt=c6["dt_s"],
                noise_std=0.05,
                ripple_inflate_kpa=0.0,
                ripple_deflate_kpa=0.0,
                p_range_kpa=tuple(c6["p_limits"]),
                rng=1,
            ),
            references.Triangle(5.0, 60.0, 4.0),
        ),
        "ch7": (ArxFinger(rng=3), references.Triangle(200.0, 2600.0, 6.0)),
    }
    print(
        f"{'design':6} {'plant':14} {'max |Δp|':>10} {'max |Δy|':>10} {'sat.':>5} {'cycles max':>10} {'wall s':>7}"
    )
    for name, (plant, ref) in loops.items():
        ctrl = ctrls[name]
        src, _ = codegen.write_c(ctrl, tmp, f"dc_{name}_loop")
        t0 = time.perf_counter()
        r = firmware.closed_loop(src, plant, ref, ctrl, LOOP_STEPS)
        wall = time.perf_counter() - t0
        print(
            f"{name:6} {type(plant).__name__:14} {r['max_abs_diff_command']:10.3e} {r['max_abs_diff_y']:10.3e} "
            f"{r['saturated_steps']:5d} {r['cycles_max']:10d} {wall:7.2f}"
        )

    ctrl = ctrls["ch5"]
    src, _ = codegen.write_c(ctrl, tmp, "dc_ch5")
    for sensor in ("oscillator", "adc"):
        ino = firmware.sketch(
            src,
            controller=ctrl,
            threshold=ch5.THRESHOLD_KOHM,
            ref_low=ch5.TOUCH_SPAN[0],
            ref_high=ch5.TOUCH_SPAN[1],
            ref_period_s=4.0,
            sensor=sensor,
        )
        size = firmware.build_sketch(ino)
        print(
            f"\nsketch {ino.name} ({sensor}): flash {size['flash_bytes']} B, static RAM {size['ram_bytes']} B"
        )


if __name__ == "__main__":
    main()
