"""A falling sensor (negative plant gain, issue 21 item 1): tuned on −G, the controller negated,
checked on the full G, exported as C with the sign; the rising mirror image gives the mirror design."""

from __future__ import annotations

import numpy as np
import pytest

from generated_finger import GeneratedFinger
from kinesthetic.control import codegen, design_spec, firmware, plant_forms, tuning
from kinesthetic.control.controllers import DiscreteController
from test_codegen import CC, build, run_c, run_py

SPEC = design_spec.Spec(0.6, 8.0)  # what one zero reaches on this 3-sample-delay plant


def plant(finger: GeneratedFinger):
    a = np.r_[1.0, -np.asarray(finger.theta[:3])]
    b = np.r_[np.zeros(finger.nk - 1), finger.b]
    return plant_forms.arx_plant(a, b, finger.h_s, name=f"generated sign {finger.sign:+d}")


@pytest.fixture(scope="module")
def designs():
    return {s: tuning.tune(plant(GeneratedFinger(sign=s, nk=3)), "one_zero", SPEC) for s in (1, -1)}


def test_negative_plant_gets_a_stable_design_with_the_plant_sign(designs):
    G = plant(GeneratedFinger(sign=-1, nk=3))
    assert plant_forms.plant_sign(G) == -1
    res = designs[-1]
    assert res.feasible and res.best.meets_spec and res.best.gain < 0
    full = design_spec.evaluate(G, res.best.gain, res.best.zeros, SPEC)  # on the full G
    assert full.stable and full.meets_spec and full.max_abs_pole < 1
    flipped = design_spec.evaluate(G, -res.best.gain, res.best.zeros)  # the wrong sign
    assert not flipped.stable


def test_mirror_fingers_get_mirror_designs(designs):
    up, down = designs[1].best, designs[-1].best
    assert down.gain == pytest.approx(-up.gain, rel=1e-9)
    assert down.zeros == pytest.approx(up.zeros)
    assert np.allclose(np.sort_complex(down.poles), np.sort_complex(up.poles), atol=1e-9)


@pytest.mark.skipif(CC is None, reason="no system C compiler `cc`")
def test_negative_design_exported_as_c_matches_python_and_carries_the_sign(designs, tmp_path):
    finger = GeneratedFinger(sign=-1, nk=3)
    d = designs[-1].best
    ctrl = DiscreteController.double_integrator(d.gain, d.zeros, d.dt, u_min=0.0, u_max=50.0)
    a = np.r_[1.0, -np.asarray(finger.theta[:3])]
    b = np.r_[np.zeros(finger.nk - 1), finger.b]  # z⁻¹ … z⁻ᴹ
    u0 = 20.0  # rest command; the errors of a closed loop on the falling plant (deviations)
    n = 300
    ref = np.where(np.arange(n) < 10, 0.0, -5.0)  # a curl step: the falling reading goes down
    y, u, e = np.zeros(n), np.full(n, u0), np.zeros(n)
    ctrl.reset(u0)
    for k in range(len(b), n):
        y[k] = -a[1:] @ y[k - np.arange(1, 4)] + b @ (u[k - np.arange(1, len(b) + 1)] - u0)
        e[k] = ref[k] - y[k]
        u[k] = ctrl.step(e[k])
    assert np.abs(e[-50:]).max() < 0.01 * np.ptp(ref)  # it settles: the sign is right
    exe = build(ctrl, "dc_falling", tmp_path, u0=u0)
    assert np.allclose(run_c(exe, e), run_py(ctrl, e, u0), rtol=1e-4, atol=1e-3)
    _, header = codegen.c_sources(ctrl, "dc_falling", u0=u0, contact_sign=-1)
    assert "#define DC_FALLING_CONTACT_SIGN (-1)" in header
    with pytest.raises(ValueError, match="contact_sign"):
        codegen.c_sources(ctrl, "dc_x", contact_sign=0)


def test_sketch_touch_block_uses_the_contact_direction(designs, tmp_path):
    d = designs[-1].best
    ctrl = DiscreteController.double_integrator(d.gain, d.zeros, d.dt, u_min=0.0, u_max=50.0)
    src, _ = codegen.write_c(ctrl, tmp_path, "dc_falling", u0=20.0, contact_sign=-1)
    text = firmware.sketch(
        src, controller=ctrl, threshold=2.0, ref_low=-8.0, ref_high=-1.0, ref_period_s=6.0
    ).read_text()
    assert "#define CONTACT_SIGN DC_FALLING_CONTACT_SIGN" in text
    assert "CONTACT_SIGN * e > THRESHOLD" in text and "-e > THRESHOLD" not in text
