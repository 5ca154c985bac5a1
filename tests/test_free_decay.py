"""kinesthetic.ident.free_decay: the damping of a noisy free decay, independent of the analysis window."""

from __future__ import annotations

import numpy as np
import pytest

from kinesthetic.ident.free_decay import log_decrement


def ring(zeta, f_n, noise, offset=0.0, seed=0, h=0.05, n=160):
    rng = np.random.default_rng(seed)
    t = h * np.arange(n)
    wn = 2 * np.pi * f_n
    s = np.clip(t - 1.0, 0.0, None)
    return t, offset + 20 * np.exp(-zeta * wn * s) * np.sin(
        wn * np.sqrt(1 - zeta**2) * s
    ) + rng.normal(0, noise, n)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_log_decrement_recovers_zeta_and_f_n_with_an_offset_and_noise(seed):
    t, y = ring(0.08, 1.6, 0.4, offset=15.0, seed=seed)
    d = log_decrement(t, y)
    assert d.zeta == pytest.approx(0.08, abs=0.012) and d.f_n_hz == pytest.approx(1.6, rel=0.02)
    assert d.baseline == pytest.approx(15.0, abs=0.3) and d.noise_std == pytest.approx(
        0.4, abs=0.2
    )  # from the 20 samples before the tap
    assert d.n_extrema >= 4 and 0.5 < d.window_s < 7.0


def test_a_decay_lost_in_noise_is_refused():
    t, y = ring(0.6, 1.6, 3.0)
    with pytest.raises(ValueError, match="extrema above 10× the noise level"):
        log_decrement(t, y)
