"""The generated controller on the dissertation's microcontroller (ATmega328P, Arduino Nano).

processor-in-the-loop placeholder
"""
from kinesthetic.firmware.toolchain import available, why_unavailable
from kinesthetic.firmware.harness import excitation, measure
from kinesthetic.firmware.pil import McuController, closed_loop
from kinesthetic.firmware.sketch import build_sketch, sketch
