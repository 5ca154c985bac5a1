"""Export a discrete controller as self-contained C (float only, static state, no allocation).

The generated ``<prefix>.c`` / ``<prefix>.h`` implement exactly the difference equation of
:class:`kinesthetic.control.controllers.DiscreteController` — same order of operations, same
saturation, same anti-windup rule — in single precision for an 8-bit target (Arduino Nano:
avr-gcc ``float`` and ``double`` are both 32-bit). For the double-integrator designs this is
the form of Eq. (7.14):

    b    = e(k) − (zc1 + zc2)·e(k−1) + zc1·zc2·e(k−2)
    p(k) = 2p(k−1) − p(k−2) + b·Kc          (Kc already including h·N if that reading is used)

with v(k) computed from the histories and p(k) = min(max(v(k), u_min), u_max). No library
writes such code, so the template is written here by hand.

API of the generated code:
    void  <prefix>_reset(void);           rest at the command given as ``u0`` (histories = u0, errors = 0)
    void  <prefix>_reset_to(float u0);    rest at a given command (Ch. 6's restore on release)
    float <prefix>_step(float error);     one sample: error in, pressure command out

Dissertation: §7.5.1, Eq. (7.14); anti-windup §5.3.1.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from kinesthetic.io.results import atomic_path
from kinesthetic.paths import output_dir

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,30}$")
_FLT_MAX = float(np.finfo(np.float32).max)


def c_identifier(name: str) -> str:
    """``name`` made a valid C identifier prefix (non-word characters → "_", leading digit guarded)."""
    ident = re.sub(r"\W", "_", str(name), flags=re.ASCII)[:31]
    return ident if ident and not ident[0].isdigit() else ("c_" + ident)[:31]


def _lit(x: float) -> str:
    """A C float literal that round-trips the float32 value of ``x``."""
    return f"{float(np.float32(x)):.9e}f"


def _limit(x: float, name: str) -> str:
    if math.isinf(x):
        return "FLT_MAX" if x > 0 else "(-FLT_MAX)"
    if abs(x) > _FLT_MAX:
        raise ValueError(f"controller {name}={x!r} does not fit in a C float")
    return _lit(x)


def achieved_lines(achieved: Mapping | None) -> list[str]:
    """Comment lines stating a design's achieved figures: worst ζ, 2 % settling time, overshoot,
    whether it meets its specification (and the specification text when given).

    ``achieved`` keys: ``zeta_min``, ``settling_s``, ``overshoot_pct``, ``meets_spec``, optional
    ``spec`` (text) and ``verdict`` (text). None → no lines.
    """
    if achieved is None:
        return []
    missing = {"zeta_min", "settling_s", "overshoot_pct", "meets_spec"} - set(achieved)
    if missing:
        raise ValueError(
            f"achieved: missing keys {sorted(missing)} (expected zeta_min, settling_s, "
            f"overshoot_pct, meets_spec)"
        )

    def num(x, fmt: str) -> str:
        return "n/a" if x is None or not math.isfinite(float(x)) else format(float(x), fmt)

    lines = [
        f"achieved: zeta_min {num(achieved['zeta_min'], '.3f')}, ts {num(achieved['settling_s'], '.3g')} s, "
        f"overshoot {num(achieved['overshoot_pct'], '.3g')} %, "
        f"meets_spec {'true' if achieved['meets_spec'] else 'false'}"
    ]
    if achieved.get("spec"):
        lines.append(f"spec: {achieved['spec']}")
    if achieved.get("verdict"):
        lines.append(f"verdict: {achieved['verdict']}")
    return [line.replace("*/", "* /") for line in lines]


def c_sources(
    controller,
    prefix: str,
    *,
    u0: float = 0.0,
    description: str = "",
    achieved: Mapping | None = None,
    contact_sign: int = 1,
) -> tuple[str, str]:
    """The C source and header text for ``controller``.

    Args:
        controller: a :class:`kinesthetic.control.controllers.DiscreteController` (attributes ``num``,
            ``den`` (monic), ``dt``, ``u_min``, ``u_max``, ``antiwindup``, ``order``).
        prefix: C identifier prefix of the functions and the file names.
        u0: the command ``<prefix>_reset()`` rests at.
        description: one line put in the file comments (e.g. the plant and specification).
        achieved: the design's achieved figures for the comments (:func:`achieved_lines`).
        contact_sign: the sign of the plant's p → y gain (:mod:`kinesthetic.io.contact_sign`), in
            the header as ``<PREFIX>_CONTACT_SIGN``: the controller's gain has it, and the
            contact-direction error is ``CONTACT_SIGN * e``.
    Returns:
        (source, header).
    Raises:
        ValueError: prefix not a C identifier, order 0, non-finite coefficients.

    Dissertation: §7.5.1 Eq. (7.14); anti-windup §5.3.1.
    """
    if not isinstance(prefix, str) or not _IDENT.match(prefix):
        raise ValueError(
            f"prefix={prefix!r}: expected a C identifier (letters, digits, _; ≤ 31 chars)"
        )
    num = np.asarray(controller.num, dtype=float)
    den = np.asarray(controller.den, dtype=float)
    n = int(controller.order)
    if n < 1 or len(den) != n + 1 or len(num) != n + 1 or abs(den[0] - 1.0) > 1e-12:
        raise ValueError(
            "controller: expected a monic den and a padded num of order >= 1 "
            f"(got num={num.tolist()}, den={den.tolist()})"
        )
    if (
        not (np.isfinite(num).all() and np.isfinite(den).all())
        or np.abs(np.r_[num, den]).max() > _FLT_MAX
    ):
        raise ValueError("controller coefficients must be finite C floats")
    if not math.isfinite(u0) or not controller.u_min <= u0 <= controller.u_max:
        raise ValueError(f"u0={u0!r}: expected a finite command within [u_min, u_max]")
    if contact_sign not in (1, -1):
        raise ValueError(f"contact_sign={contact_sign!r}: expected +1 or -1")
    P, G = prefix, prefix.upper()
    aw = bool(controller.antiwindup)
    b = ", ".join(_lit(x) for x in num)
    a = ", ".join(_lit(x) for x in den[1:])
    desc = "".join(
        f" * {line}\n"
        for line in ([description.replace("*/", "* /")] if description else [])
        + achieved_lines(achieved)
    )
    header = f"""/* {P}.h -- discrete controller generated by kinesthetic.control.codegen (do not edit by hand).
{desc} * D(z) = ({" ".join(f"{x:+.9g}" for x in num)}) / ({" ".join(f"{x:+.9g}" for x in den)}), z-powers {n}..0
 * sample time h = {controller.dt:g} s; command limits [{controller.u_min:g}, {controller.u_max:g}]
 */
#ifndef {G}_H
#define {G}_H

#ifdef __cplusplus
extern "C" {{
#endif

#define {G}_SAMPLE_TIME_S {_lit(controller.dt)}
/* Sign of the plant's p -> y gain ({"rising" if contact_sign > 0 else "falling"} sensor); the controller gain has it.
 * Contact pushes the error in this direction: touch when {G}_CONTACT_SIGN * e > T. */
#define {G}_CONTACT_SIGN ({contact_sign:+d})
#define {G}_REST_COMMAND {_lit(u0)}

/* Rest at the generated rest command ({u0:g}): command history = rest command, errors = 0. */
void {P}_reset(void);
/* Rest at command u0 (used to restore a saved command after contact). */
void {P}_reset_to(float u0);
/* One sample: error e(k) = reference - measurement in, command u(k) (pressure) out. */
float {P}_step(float error);

#ifdef __cplusplus
}}
#endif

#endif /* {G}_H */
"""
    store = "u" if aw else "v"
    rule = (
        "anti-windup ON: the CLAMPED command enters the history, so the integrators stop\n"
        " * accumulating while the command sits at a limit"
        if aw
        else "anti-windup OFF: the UNCLAMPED value enters the history (integrators wind up);\n"
        " * only the returned command is clamped"
    )
    source = f"""/* {P}.c -- discrete controller generated by kinesthetic.control.codegen (do not edit by hand).
{desc} * Mirrors kinesthetic.control.controllers.DiscreteController.step line by line, in float:
 *   v(k) = b0 e(k) + sum_i b_i e(k-i) - sum_i a_i u(k-i)      (i = 1..{n})
 *   u(k) = min(max(v(k), U_MIN), U_MAX)
 * {rule}.
 * For Dc(z) = K (z - zc1)(z - zc2)/(z - 1)^2 this is Eq. (7.14):
 *   b = e(k) - (zc1 + zc2) e(k-1) + zc1 zc2 e(k-2);  p(k) = 2 p(k-1) - p(k-2) + b K.
 * Static state only, no allocation, no math library.
 */
#include <float.h>
#include "{P}.h"

#define {G}_ORDER {n}
#define {G}_ANTIWINDUP {1 if aw else 0}

static const float {P}_b[{G}_ORDER + 1] = {{{b}}};  /* num, b0..b{n} */
static const float {P}_a[{G}_ORDER] = {{{a}}};  /* monic den, a1..a{n} */
static const float {P}_u_min = {_limit(controller.u_min, "u_min")};
static const float {P}_u_max = {_limit(controller.u_max, "u_max")};
static const float {P}_u_rest = {_lit(u0)};

static float {P}_u_hist[{G}_ORDER];  /* u(k-1) .. u(k-{n}) */
static float {P}_e_hist[{G}_ORDER];  /* e(k-1) .. e(k-{n}) */

void {P}_reset_to(float u0)
{{
    unsigned char i;
    for (i = 0; i < {G}_ORDER; ++i) {{
        {P}_u_hist[i] = u0;
        {P}_e_hist[i] = 0.0f;
    }}
}}

void {P}_reset(void)
{{
    {P}_reset_to({P}_u_rest);
}}

float {P}_step(float error)
{{
    float acc_e = 0.0f, acc_u = 0.0f, v, u;
    unsigned char i;
    for (i = 0; i < {G}_ORDER; ++i) {{
        acc_e += {P}_b[i + 1] * {P}_e_hist[i];
        acc_u += {P}_a[i] * {P}_u_hist[i];
    }}
    v = {P}_b[0] * error + acc_e - acc_u;
    u = v;
    if (u < {P}_u_min) u = {P}_u_min;
    if (u > {P}_u_max) u = {P}_u_max;
    for (i = {G}_ORDER - 1; i > 0; --i) {{
        {P}_u_hist[i] = {P}_u_hist[i - 1];
        {P}_e_hist[i] = {P}_e_hist[i - 1];
    }}
    {P}_u_hist[0] = {store};
    {P}_e_hist[0] = error;
    return u;
}}
"""
    return source, header


def write_c(
    controller,
    out_dir: str | os.PathLike,
    prefix: str,
    *,
    u0: float = 0.0,
    description: str = "",
    achieved: Mapping | None = None,
    contact_sign: int = 1,
) -> tuple[Path, Path]:
    """Write ``<out_dir>/<prefix>.c`` and ``<prefix>.h`` (each atomically); returns both paths.

    Dissertation: §7.5.1 Eq. (7.14).
    """
    source, header = c_sources(
        controller,
        prefix,
        u0=u0,
        description=description,
        achieved=achieved,
        contact_sign=contact_sign,
    )
    folder = output_dir(out_dir)
    paths = (folder / f"{prefix}.c", folder / f"{prefix}.h")
    for path, text in zip(paths, (source, header)):
        with atomic_path(path) as tmp:
            tmp.write_text(text, encoding="utf-8")
    return paths
