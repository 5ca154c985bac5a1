"""The tap test of a record (notebook 04's plumbing around it): how many poles the free decay
needs (the AR order sweep on the variance rule), its damping by logarithmic decrement, and the
AR(2) damping against the analysis window.

Dissertation: §3.3.2, §7.4, Fig. 7.3; the log decrement and the window study are beyond the paper.
"""

from __future__ import annotations

import control as ct
import numpy as np

from kinesthetic.ident import free_decay, sysid

__all__ = ["WINDOWS_S", "analyse", "ar2_zeta", "decay_after_peak", "realistic_tap", "window_zetas"]

WINDOWS_S = (0.5, 1.0, 2.0, 3.0, 5.0)  #: the analysis windows after the peak (s)


def decay_after_peak(tap, min_snr: float) -> tuple[free_decay.Decay, np.ndarray, int]:
    """The log decrement of a tap, its signal minus the rest value, and the peak's index."""
    dec = free_decay.log_decrement(tap.t_s, tap.y, min_snr=min_snr)
    x = tap.y - dec.baseline  # the sensor's rest value before the tap
    return dec, x, int(np.argmax(np.abs(x)))


def ar2_zeta(x: np.ndarray, dt: float) -> float:
    """Damping ratio of the AR(2) fit of a free decay ``x``."""
    ar = sysid.fit_arx(x, None, 2, dt=dt)
    return float(ct.damp(ct.tf([1.0, 0.0, 0.0], ar.A, dt), doprint=False)[1][0])


def analyse(tap, *, window_s: float, max_order: int, stop_improvement: float, min_snr: float):
    """The tap's AR order sweep over ``window_s`` after its peak (variance rule) and its damping.

    Returns:
        (result entry of the results file, row of the notebook's table).
    """
    dec, x, k0 = decay_after_peak(tap, min_snr)
    decay = x[k0 : k0 + int(round(window_s / tap.dt_s))]
    sw = sysid.order_sweep(decay, None, max_order, stop_improvement, dt=tap.dt_s, rule="variance")
    wn, zeta, poles = ct.damp(
        ct.tf([1.0] + [0.0] * sw.selected_order, sw.selected.A, tap.dt_s), doprint=False
    )
    osc = np.abs(np.imag(poles)) > 0
    result = {
        "order": sw.selected_order,
        "poles": poles,
        "unexplained_pct": sw.table["unexplained_pct"].round(4).tolist(),
        "zeta_ar_window": float(zeta[osc][0]) if osc.any() else None,
        "f_n_hz_ar_window": float(wn[osc][0] / (2 * np.pi)) if osc.any() else None,
        "window_s": window_s,
        "zeta": dec.zeta,
        "f_n_hz": dec.f_n_hz,
        "zeta_method": f"log decrement of the first {dec.n_extrema} extrema above {min_snr:g}x noise",
        "noise_std": dec.noise_std,
        "data_window_s": dec.window_s,
    }
    row = {
        **{f"unexplained % n={n}": u for n, u in zip(sw.table["n"], sw.table["unexplained_pct"])},
        "selected n": sw.selected_order,
        f"ζ AR, {window_s:g} s": result["zeta_ar_window"],
        "ζ log decrement": dec.zeta,
        "f_n (Hz)": dec.f_n_hz,
        "extrema used": dec.n_extrema,
    }
    return result, row


def window_zetas(name: str, tap, result: dict, min_snr: float) -> list[dict]:
    """AR(2) damping over the windows :data:`WINDOWS_S` and the one chosen from the data,
    beside the log decrement: one row per window."""
    _, x, k0 = decay_after_peak(tap, min_snr)
    rows = []
    for w in [*WINDOWS_S, result["data_window_s"]]:
        rows.append(
            {
                "tap": name,
                "window (s)": w,
                "chosen from the data": w == result["data_window_s"],
                "ζ AR(2)": ar2_zeta(x[k0 : k0 + int(round(w / tap.dt_s))], tap.dt_s),
                "ζ log decrement": result["zeta"],
            }
        )
    return rows


def realistic_tap(tap, min_snr: float) -> tuple[dict, int]:
    """A second dataset's tap: the log decrement, the AR(2) damping by window, and the AR(2)
    damping over 3 s without removing the sensor's rest value (how far off that is).

    Returns:
        (its entry of the results file, the number of extrema the decrement used).
    """
    dec, x, k0 = decay_after_peak(tap, min_snr)
    zs = {
        f"{w:.3g}": ar2_zeta(x[k0 : k0 + int(round(w / tap.dt_s))], tap.dt_s)
        for w in [*WINDOWS_S, dec.window_s]
    }
    kept = ar2_zeta(tap.y[k0 : k0 + int(round(3.0 / tap.dt_s))], tap.dt_s)
    return {
        "zeta": dec.zeta,
        "f_n_hz": dec.f_n_hz,
        "data_window_s": dec.window_s,
        "zeta_by_window": zs,
        "zeta_ar_3s_offset_kept": kept,
    }, dec.n_extrema
