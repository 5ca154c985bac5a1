"""The generated controller on the dissertation's microcontroller: an emulated ATmega328P (Arduino Nano).

The C written by :mod:`kinesthetic.control.codegen` is compiled with ``avr-gcc -mmcu=atmega328p -Os``
and run cycle-accurately in simavr, where ``float`` is emulated in software and ``double`` is
32 bits, as on the Nano:

- :func:`measure` — open loop on an error sequence (e.g. :func:`excitation`, which saturates
  the command at both limits): flash and RAM (avr-size), cycles per step (timer 1), the share of
  the sample period at 16 MHz, and the largest difference from the Python controller;
- :func:`closed_loop` — processor-in-the-loop: a Python plant, each of whose measurements goes
  to the MCU and each of whose commands comes from it (:class:`McuController`, through simavr's
  GDB stub), against the same loop with the Python controller;
- :func:`sketch` / :func:`build_sketch` — an Arduino sketch beside the ``.c``/``.h`` with the
  dissertation's I/O as placeholders, compiled for the ATmega328P;
- :func:`available` / :func:`why_unavailable` — whether gcc-avr, avr-libc and simavr are installed.

Dissertation: §5.2.2, §5.3.1, §7.5.1 Eq. (7.14), Fig. 5.1C, App. A.2.
"""

from kinesthetic.control.firmware.harness import excitation, measure
from kinesthetic.control.firmware.pil import McuController, closed_loop
from kinesthetic.control.firmware.sketch import build_sketch, sketch
from kinesthetic.control.firmware.toolchain import available, why_unavailable

__all__ = [
    "available",
    "why_unavailable",
    "measure",
    "excitation",
    "closed_loop",
    "McuController",
    "sketch",
    "build_sketch",
]
