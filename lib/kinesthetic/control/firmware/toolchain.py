"""The AVR toolchain and emulator behind :mod:`kinesthetic.control.firmware`: find, compile, size, run.

Target: the ATmega328P of the dissertation's Arduino Nano (16 MHz, 32 KB flash, 2 KB RAM,
no FPU: avr-gcc emulates ``float`` in software and ``double`` is 32 bits). The tools are the
Debian packages ``gcc-avr`` (avr-gcc, avr-g++, avr-size, avr-nm), ``avr-libc`` and ``simavr``
(a cycle-accurate emulator). Flags follow the Arduino IDE's: ``-Os``, one section per
function, unused sections dropped at link time, and ``-lm`` (avr-libc's assembler float
routines replace libgcc's slower generic ones).

Dissertation: §5.2.2 (the Arduino Nano of Fig. 5.1C), App. A.2.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

MCU = "atmega328p"
F_CPU_HZ = 16_000_000  #: the Arduino Nano's crystal
FLASH_BYTES = 32 * 1024  #: ATmega328P program memory (the Nano's bootloader takes 2 KB of it)
RAM_BYTES = 2 * 1024  #: ATmega328P SRAM
TOOLS = ("avr-gcc", "avr-g++", "avr-size", "avr-nm", "simavr")
INSTALL_HINT = "apt-get install gcc-avr avr-libc simavr"
CFLAGS = ["-mmcu=" + MCU, "-Os", "-Wall", "-Wextra", "-ffunction-sections", "-fdata-sections"]
LDFLAGS = ["-Wl,--gc-sections", "-lm"]
_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def why_unavailable() -> str:
    """ "" when the toolchain and the emulator are installed, otherwise the reason (what is missing)."""
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        return f"missing {', '.join(missing)} (Debian: {INSTALL_HINT})"
    probe = subprocess.run(
        ["avr-gcc", "-mmcu=" + MCU, "-print-file-name=libm.a"], capture_output=True, text=True
    )
    if probe.returncode != 0 or not Path(probe.stdout.strip()).is_file():
        return f"avr-libc is not installed (libm.a for {MCU} not found; Debian: {INSTALL_HINT})"
    return ""


def available() -> bool:
    """True when avr-gcc, avr-libc and simavr are all installed (see :func:`why_unavailable`)."""
    return why_unavailable() == ""


def require() -> None:
    """Raise RuntimeError naming the missing tools when the toolchain is not complete."""
    reason = why_unavailable()
    if reason:
        raise RuntimeError(
            f"kinesthetic.control.firmware needs the AVR toolchain and simavr: {reason}"
        )


def _run(cmd: list[str], what: str, timeout_s: float = 120.0) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    if proc.returncode != 0:
        raise RuntimeError(
            f"{what} failed (exit {proc.returncode}): {' '.join(cmd)}\n{proc.stderr.strip()}"
        )
    return proc


def compile_elf(
    sources: list[Path], elf: Path, include_dirs: list[Path], *, cxx: bool = False
) -> Path:
    """Compile and link ``sources`` (C; C++ when ``cxx``, ``.ino`` read as C++) into ``elf`` for the ATmega328P."""
    objs = []
    for src in sources:
        obj = elf.parent / f"{elf.stem}_{Path(src).name}.o"
        is_cxx = cxx and Path(src).suffix in (".cpp", ".ino")
        cmd = (
            ["avr-g++", "-x", "c++", "-std=gnu++11", "-fno-exceptions"]
            if is_cxx
            else ["avr-gcc", "-std=gnu99"]
        )
        cmd += CFLAGS + [f"-I{d}" for d in include_dirs] + ["-c", str(src), "-o", str(obj)]
        _run(cmd, f"compiling {src}")
        objs.append(str(obj))
    _run(
        ["avr-g++" if cxx else "avr-gcc", "-mmcu=" + MCU, *objs, "-o", str(elf), *LDFLAGS],
        f"linking {elf.name}",
    )
    return elf


def size(elf: Path) -> dict[str, int]:
    """avr-size of ``elf``: flash_bytes = .text + .data, ram_bytes = .data + .bss (static RAM, stack not counted)."""
    out = _run(["avr-size", "--format=berkeley", str(elf)], "avr-size").stdout.splitlines()
    text, data, bss = (int(v) for v in out[1].split()[:3])
    return {"flash_bytes": text + data, "ram_bytes": data + bss}


def symbols(elf: Path) -> dict[str, int]:
    """Symbol name → address from avr-nm (data addresses carry avr-gcc's 0x800000 SRAM offset)."""
    out = _run(["avr-nm", str(elf)], "avr-nm").stdout
    table = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            table[parts[2]] = int(parts[0], 16)
    return table


def simavr_uart_lines(elf: Path, timeout_s: float = 120.0) -> list[str]:
    """Run ``elf`` in simavr until it sleeps with interrupts off; return the lines it sent on UART0.

    simavr prints each UART line on its console (stderr) when the firmware sends '\\n', with
    colour codes and control characters shown as '.'; both are removed here.
    """
    proc = _run(
        ["simavr", "-m", MCU, "-f", str(F_CPU_HZ), str(elf)], f"simavr {elf.name}", timeout_s
    )
    lines = []
    for raw in _ANSI.sub("", proc.stderr).splitlines():
        if raw.endswith("."):
            lines.append(raw[:-1])
    return lines
