"""kinesthetic.control.codegen: the generated C compiles with the system compiler (`cc`) and gives the
Python controller's outputs on the same error sequence (linear range and saturation)."""

from __future__ import annotations

import shutil
import subprocess

import control as ct
import numpy as np
import pytest

from kinesthetic.control import codegen
from kinesthetic.control.controllers import DiscreteController

CC = shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None, reason="no system C compiler `cc`")

G7 = ct.tf([26.85, -0.2633], [1.0, -0.4305, 0.04118], 0.15)

DRIVER = r"""
#include <stdio.h>
#include "PFX.h"
int main(void) {
    float e;
    PFX_reset();
    while (scanf("%f", &e) == 1) printf("%.9g\n", (double)PFX_step(e));
    return 0;
}
"""


def build(ctrl, prefix, tmp_path, u0=0.0):
    src, hdr = codegen.write_c(ctrl, tmp_path, prefix, u0=u0, description="test build")
    drv = tmp_path / "main.c"
    drv.write_text(DRIVER.replace("PFX", prefix))
    exe = tmp_path / prefix
    subprocess.run(
        [
            CC,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
            "-o",
            str(exe),
            str(drv),
            str(src),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return exe


def run_c(exe, errors):
    text = "\n".join(f"{float(np.float32(e)):.9g}" for e in errors) + "\n"
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    return np.array([float(x) for x in out.split()])


def run_py(ctrl, errors, u0=0.0):
    ctrl.reset(u0)
    return np.array([ctrl.step(float(np.float32(e))) for e in errors])


def closed_loop_errors(ctrl, n=400):
    """Errors of the Python controller tracking a triangle on the Ch. 7 ARX plant."""
    t = np.arange(n) * 0.15
    ref = 200.0 * (1 - np.abs((t / 3.0) % 2 - 1))  # 6 s triangle, 0..200
    num, den = G7.num[0][0], G7.den[0][0]
    y = np.zeros(n)
    u = np.zeros(n)
    e = np.zeros(n)
    ctrl.reset(0.0)
    for k in range(n):
        if k >= 2:
            y[k] = -den[1] * y[k - 1] - den[2] * y[k - 2] + num[0] * u[k - 1] + num[1] * u[k - 2]
        e[k] = ref[k] - y[k]
        u[k] = ctrl.step(e[k])
    return e


@needs_cc
@pytest.mark.parametrize("antiwindup", [True, False])
def test_c_matches_python_in_linear_range(tmp_path, antiwindup):
    ctrl = DiscreteController.double_integrator(
        0.25, [0.35, 0.85], 0.15, u_min=-1e3, u_max=1e3, gain_scale=0.15, antiwindup=antiwindup
    )
    errors = closed_loop_errors(ctrl)
    exe = build(ctrl, "dc_ch7", tmp_path)
    c, py = run_c(exe, errors), run_py(ctrl, errors)
    assert np.all(np.abs(py) < 1e3)  # never saturated: the linear range
    # float32 rounding is integrated twice by (z − 1)², so it is measured relative to the
    # command's range (the relative error at a zero crossing of u is meaningless)
    assert np.max(np.abs(c - py)) / np.abs(py).max() <= 1e-4


@needs_cc
@pytest.mark.parametrize("antiwindup", [True, False])
def test_c_matches_python_when_saturated(tmp_path, antiwindup):
    ctrl = DiscreteController.double_integrator(
        0.1137, [0.8975], 0.05, u_min=0.0, u_max=50.0, antiwindup=antiwindup
    )
    k = np.arange(300)
    errors = 40.0 * np.sin(2 * np.pi * k / 120.0) + 5.0  # drives the command into both limits
    exe = build(ctrl, "dc_sat", tmp_path, u0=10.0)
    c, py = run_c(exe, errors), run_py(ctrl, errors, u0=10.0)
    sat = (py == 0.0) | (py == 50.0)
    assert sat.sum() > 20 and (~sat).sum() > 10
    np.testing.assert_array_equal(c[sat], py[sat])  # identical saturated values
    assert np.max(np.abs(c[~sat] - py[~sat])) / 50.0 <= 1e-4


def test_source_is_float_only_static_and_named(tmp_path):
    ctrl = DiscreteController.double_integrator(0.03, [0.36, 0.98], 0.15, u_min=0.0, u_max=50.0)
    src, hdr = codegen.c_sources(ctrl, "finger_dc")
    assert "void finger_dc_reset(void)" in src and "float finger_dc_step(float error)" in src
    assert "float finger_dc_step(float error);" in hdr and "#ifndef FINGER_DC_H" in hdr
    code = "\n".join(line for line in src.splitlines() if not line.lstrip().startswith(("/*", "*")))
    assert "double" not in code and "malloc" not in code
    assert "static float finger_dc_u_hist[FINGER_DC_ORDER]" in src
    # coefficients: Eq. (7.14) with K = 0.03: b = K[1, -(zc1+zc2), zc1 zc2], a = [-2, 1]
    assert codegen._lit(0.03 * -(0.36 + 0.98)) in src and codegen._lit(-2.0) in src


def test_bad_inputs():
    ctrl = DiscreteController.double_integrator(0.03, [0.36], 0.15, u_min=0.0, u_max=50.0)
    with pytest.raises(ValueError, match="prefix"):
        codegen.c_sources(ctrl, "9bad-name")
    with pytest.raises(ValueError, match="u0"):
        codegen.c_sources(ctrl, "ok", u0=60.0)
    with pytest.raises(ValueError, match="order"):
        codegen.c_sources(DiscreteController([2.0], [1.0], 0.1), "p_only")


def test_c_identifier():
    assert codegen.c_identifier("dc_id_run-1.b") == "dc_id_run_1_b"
    assert codegen.c_identifier("7up") == "c_7up"
    assert codegen._IDENT.match(codegen.c_identifier("x" * 40))


@needs_cc
def test_first_order_pi_controller_matches(tmp_path):
    # Kt (z − zt)/(z − 1): order 1, one history sample
    ctrl = DiscreteController([0.5, -0.45], [1.0, -1.0], 0.1, u_min=-2.0, u_max=2.0)
    # 1.03, not 1.0: with 1.0 the command hits 2.0 exactly in double and 1.9999993 in float
    errors = np.r_[np.full(40, 1.03), np.full(60, -0.3), 0.05 * np.arange(30)]
    exe = build(ctrl, "pi1", tmp_path)
    c, py = run_c(exe, errors), run_py(ctrl, errors)
    sat = np.abs(py) == 2.0
    assert sat.any() and (~sat).any()
    np.testing.assert_array_equal(c[sat], py[sat])
    assert np.max(np.abs(c - py)) / 2.0 <= 1e-4


def test_achieved_figures_in_the_comments():
    """Header and source state the design's achieved ζ, ts, overshoot and meets_spec (and keep the API)."""
    ctrl = DiscreteController.double_integrator(0.04, [0.36, 0.63], 0.15, u_min=0.0, u_max=50.0)
    achieved = {
        "zeta_min": 0.43216,
        "settling_s": 122.4,
        "overshoot_pct": 61.27,
        "meets_spec": False,
        "spec": "zeta >= 0.707, ts < 1.5 s",
        "verdict": "specification not met: settling 122 s >= 1.5 s",
    }
    src, hdr = codegen.c_sources(ctrl, "dc_x", achieved=achieved)
    for text in (src, hdr):
        assert "achieved: zeta_min 0.432, ts 122 s, overshoot 61.3 %, meets_spec false" in text
        assert (
            "spec: zeta >= 0.707, ts < 1.5 s" in text and "verdict: specification not met" in text
        )
    assert "void dc_x_reset(void);" in hdr and "float dc_x_step(float error);" in hdr
    nan = dict(achieved, settling_s=float("nan"), meets_spec=True)
    assert "ts n/a s" in codegen.c_sources(ctrl, "dc_x", achieved=nan)[1]
    with pytest.raises(ValueError, match="missing keys"):
        codegen.c_sources(ctrl, "dc_x", achieved={"zeta_min": 0.7})


@needs_cc
def test_c_with_achieved_comments_compiles(tmp_path):
    ctrl = DiscreteController.double_integrator(0.04, [0.36, 0.63], 0.15, u_min=0.0, u_max=50.0)
    achieved = {
        "zeta_min": 0.7,
        "settling_s": 0.9,
        "overshoot_pct": 45.0,
        "meets_spec": True,
        "verdict": "a */ inside",
    }
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_y", achieved=achieved)
    subprocess.run(
        [CC, "-std=c99", "-Wall", "-Werror", "-c", str(src), "-o", str(tmp_path / "y.o")],
        check=True,
        capture_output=True,
    )
