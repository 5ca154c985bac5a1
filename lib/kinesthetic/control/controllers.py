"""Controllers: continuous transfer functions (Ch. 4) and discrete difference equations (Ch. 5–7).

A :class:`DiscreteController` is D(z) = num(z)/den(z) stepped one sample at a time as the
difference equation a microcontroller runs, with pressure limits and anti-windup. The continuous
designs of Ch. 4 are python-control transfer functions; :func:`discretize` turns them into
discrete controllers by the forward (Euler) approximation s → (z − 1)/h that Ch. 5 names, or by
ZOH / Tustin through :func:`control.sample_system` for comparison.

Relation to the printed gains (forward approximation, worked out by hand):
    Kc (s + zc)/s²  →  Kc·h · (z − (1 − zc·h)) / (z − 1)²
    Kt (s + zt)/s   →  Kt · (z − (1 − zt·h)) / (z − 1)
so a printed discrete pair (K, z_d) of the form K (z − z_d)/(z − 1)² corresponds to the
continuous Kc = K/h and zc = (1 − z_d)/h. The forward approximation can never produce a zero
at z = −zc < 0 for zc·h < 1, which is one way to see that Eq. (5.7)'s "(z + zc)" is a
printing error (notebook 03 shows the stability argument).

The difference equation is written by hand (python-control has no stateful one-sample stepper
with saturation); :meth:`DiscreteController.transfer_function` returns the same D(z) as a
``control.TransferFunction`` for analysis.

Dissertation: §4.4, §5.3.1, §6.4.1, §6.4.4, §7.5.1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

# python-control is imported where it is used: Monte Carlo workers only step controllers
if TYPE_CHECKING:
    import control as ct

__all__ = [
    "DiscreteController",
    "SaveFreezeRestore",
    "curvature_controller_s",
    "force_controller_s",
    "discretize",
    "forward_gains",
    "from_entry",
    "to_entry",
]


class DiscreteController:
    """D(z) = num(z)/den(z), stepped sample by sample, output clamped to [u_min, u_max].

    With den normalised to monic, den = [1, a1, …, an] and num padded (leading zeros) to
    [b0, b1, …, bn], the controller computes at sample k

        v(k) = −a1·u(k−1) − … − an·u(k−n) + b0·e(k) + b1·e(k−1) + … + bn·e(k−n)
        u(k) = min(max(v(k), u_min), u_max)                       (the pressure command)

    Anti-windup rule (conditional integration), exactly:
        ``antiwindup=True``: the CLAMPED value u(k) is what enters the output history, so while
        the command sits at a limit the integrators stop accumulating (for (z − 1)² the
        recursion u(k) = 2u(k−1) − u(k−2) + … restarts from the limit, with zero "velocity").
        ``antiwindup=False``: the UNCLAMPED value v(k) enters the history (the integrators wind
        up) and only the returned command is clamped.
    The error history always holds the raw errors.

    Args:
        num, den: z-polynomial coefficients, highest power first; proper (len(num) ≤ len(den)).
        dt: sample time in s.
        u_min, u_max: command limits (pressure unit of the plant).
        antiwindup: see the rule above.

    Dissertation: §5.3.1 Eq. (5.7), §7.5.1 Eq. (7.13)–(7.14), anti-windup §5.3.1, [9].
    """

    def __init__(
        self,
        num: Sequence[float],
        den: Sequence[float],
        dt: float,
        *,
        u_min: float = -math.inf,
        u_max: float = math.inf,
        antiwindup: bool = True,
    ) -> None:
        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        den = np.trim_zeros(den, "f")
        if den.size == 0 or not np.isfinite(den).all() or not np.isfinite(num).all():
            raise ValueError(
                f"DiscreteController: den={den.tolist()} / num={num.tolist()} must be finite, den non-zero"
            )
        num = np.trim_zeros(num, "f") if np.any(num) else np.zeros(1)
        if num.size > den.size:
            raise ValueError(
                f"DiscreteController: improper D(z) (num degree {num.size - 1} > den degree {den.size - 1})"
            )
        if not (isinstance(dt, (int, float)) and dt > 0 and math.isfinite(dt)):
            raise ValueError(f"DiscreteController: dt={dt!r} must be a positive sample time in s")
        if not u_min < u_max:
            raise ValueError(f"DiscreteController: u_min={u_min} must be < u_max={u_max}")
        lead = den[0]
        self.den = den / lead
        self.num = np.concatenate([np.zeros(den.size - num.size), num]) / lead
        self.dt = float(dt)
        self.u_min = float(u_min)
        self.u_max = float(u_max)
        self.antiwindup = bool(antiwindup)
        self.order = den.size - 1
        self.reset()

    # --- construction ------------------------------------------------------------------
    @classmethod
    def double_integrator(
        cls,
        gain: float,
        zeros: float | Sequence[float],
        dt: float,
        *,
        u_min: float = -math.inf,
        u_max: float = math.inf,
        gain_scale: float = 1.0,
        antiwindup: bool = True,
        current_error: bool = False,
    ) -> DiscreteController:
        """Kc·gain_scale·∏(z − zc_i)/(z − 1)² with one or two zeros.

        ``gain_scale`` = h·N is the reading of Eq. (7.14), p(k) = 2p(k−1) − p(k−2) + b·h·N·Kc.
        ``current_error=True`` (one zero only) writes the difference equation in z⁻¹ the way
        Eq. (7.14) does, p(k) = 2p(k−1) − p(k−2) + Kc·(e(k) − zc·e(k−1)), i.e. the controller
        z·D(z) = Kc·z(z − zc)/(z − 1)²: the command at k uses the error at k. Driving a plant that
        answers one sample later (every sampled plant in :mod:`kinesthetic.control.loop`), the loop is
        then exactly the D(z)·∂ΔR/∂p loop analysed in Eq. (5.8).

        Dissertation: Eq. (5.7) (one zero), Eq. (6.14)/(7.13) (one/two zeros).
        """
        zs = [float(zeros)] if np.isscalar(zeros) else [float(z) for z in zeros]
        if not 1 <= len(zs) <= 2:
            raise ValueError(f"double_integrator: zeros={zeros!r}: expected one or two zeros")
        num = float(gain) * float(gain_scale) * np.poly(zs)
        if current_error:
            if len(zs) != 1:
                raise ValueError(
                    "double_integrator(current_error=True): only for one zero (two zeros are biproper already)"
                )
            num = np.append(num, 0.0)
        return cls(num, [1.0, -2.0, 1.0], dt, u_min=u_min, u_max=u_max, antiwindup=antiwindup)

    # --- stepping ----------------------------------------------------------------------
    def reset(self, u0: float = 0.0) -> None:
        """Rest at command ``u0`` with zero error: output history = u0, error history = 0."""
        self._u = np.full(self.order, float(u0))  # u(k−1), …, u(k−n)
        self._e = np.zeros(self.order)  # e(k−1), …, e(k−n)
        self.u_last = float(u0)

    def step(self, error: float) -> float:
        """One sample: enter error e(k) (reference − measurement) and return the command u(k)."""
        e = float(error)
        if not math.isfinite(e):
            raise ValueError(f"DiscreteController.step: error={error!r} is not finite")
        v = self.num[0] * e + float(self.num[1:] @ self._e) - float(self.den[1:] @ self._u)
        u = min(max(v, self.u_min), self.u_max)
        if self.order:  # histories shifted by one sample in place (numpy copies overlapping slices)
            self._u[1:] = self._u[:-1]
            self._u[0] = u if self.antiwindup else v
            self._e[1:] = self._e[:-1]
            self._e[0] = e
        self.u_last = u
        return u

    def transfer_function(self) -> ct.TransferFunction:
        """D(z) as a python-control TransferFunction with dt."""
        import control as ct

        return ct.tf(self.num, self.den, self.dt)

    def __repr__(self) -> str:
        return (
            f"DiscreteController(num={np.round(self.num, 6).tolist()}, den={np.round(self.den, 6).tolist()}, "
            f"dt={self.dt}, u_min={self.u_min}, u_max={self.u_max}, antiwindup={self.antiwindup})"
        )


class SaveFreezeRestore:
    """Ch. 6's anti-windup for dragging over objects (§6.4.4), wrapped around a controller.

    Rule, per sample, given the error e(k) and the contact flag c(k) (the detector's output):
        1. c(k) true  → freeze: the inner controller is NOT stepped (no error enters, no
           integration); return the last command (``hold="last"``) or the saved pre-contact
           command (``hold="saved"``: the finger "was allowed to relax", §6.5 — with the last
           command held, the effort wound up during the detection delay keeps the finger curled
           past the reference after it leaves an object and the release may never be detected).
        2. c(k) false and c(k−1) true (release) → restore: the inner controller is reset to rest
           at the saved command (:meth:`DiscreteController.reset`), then stepped with e(k).
        3. c(k) false otherwise → step the inner controller normally.
        4. after 2 or 3: if |e(k)| < ``save_below`` the returned command becomes the saved one.
    ``reset(u0)`` resets the inner controller and sets the saved command to u0.

    Args:
        controller: the inner :class:`DiscreteController`.
        save_below: |e| below which the command is saved (0.25 in §6.4.4).
        hold: command while in contact, ``"last"`` or ``"saved"`` (see rule 1).

    Dissertation: §6.4.4, §6.5 ("when the error was small, e(k) < 0.25").
    """

    uses_contact = True

    def __init__(
        self, controller: DiscreteController, save_below: float = 0.25, *, hold: str = "last"
    ) -> None:
        if not save_below > 0:
            raise ValueError(f"SaveFreezeRestore: save_below={save_below!r} must be > 0")
        if hold not in ("last", "saved"):
            raise ValueError(f"SaveFreezeRestore: hold={hold!r}, expected 'last' or 'saved'")
        self.inner = controller
        self.save_below = float(save_below)
        self.hold = hold
        self.reset()

    @property
    def dt(self) -> float:
        return self.inner.dt

    @property
    def u_min(self) -> float:
        return self.inner.u_min

    @property
    def u_max(self) -> float:
        return self.inner.u_max

    @property
    def u_last(self) -> float:
        return self.inner.u_last

    def reset(self, u0: float = 0.0) -> None:
        """Reset the inner controller to rest at ``u0``; saved command = u0; not in contact."""
        self.inner.reset(u0)
        self.saved_u = float(u0)
        self._contact = False

    def step(self, error: float, contact: bool = False) -> float:
        """One sample of the rule above; returns the command."""
        if contact:
            self._contact = True
            return self.saved_u if self.hold == "saved" else self.inner.u_last
        if self._contact:
            self.inner.reset(self.saved_u)
            self._contact = False
        u = self.inner.step(error)
        if abs(float(error)) < self.save_below:
            self.saved_u = u
        return u

    def transfer_function(self) -> ct.TransferFunction:
        """The inner D(z) (the wrapper is linear only between contact events)."""
        return self.inner.transfer_function()


# --- continuous designs (Ch. 4) ----------------------------------------------------------
def curvature_controller_s(Kc: float, zc: float) -> ct.TransferFunction:
    """Dc(s) = Kc (s + zc)/s², the type-2 curvature tracking controller.

    Dissertation: §4.4.1 Eq. (4.11), §5.3.1 Eq. (5.6).
    """
    import control as ct

    return ct.tf([Kc, Kc * zc], [1.0, 0.0, 0.0])


def force_controller_s(Kt: float, zt: float) -> ct.TransferFunction:
    """Dt(s) = Kt (s + zt)/s, the PI force controller.

    Dissertation: §4.4.2 Eq. (4.13)–(4.14).
    """
    import control as ct

    return ct.tf([Kt, Kt * zt], [1.0, 0.0])


def forward_gains(Kc: float, zc: float, h: float) -> tuple[float, float]:
    """Discrete (K, z_d) of Kc(s + zc)/s² under s → (z − 1)/h: K = Kc·h, z_d = 1 − zc·h.

    Written out by hand: Kc((z−1)/h + zc)/((z−1)/h)² = Kc·h·(z − 1 + zc·h)/(z − 1)².
    The same map holds for the PI form Kt(s + zt)/s with K = Kt, z_d = 1 − zt·h.
    """
    return Kc * h, 1.0 - zc * h


def discretize(
    sys_c: ct.TransferFunction,
    dt: float,
    method: str = "forward",
    *,
    u_min: float = -math.inf,
    u_max: float = math.inf,
    antiwindup: bool = True,
) -> DiscreteController:
    """A continuous controller as a :class:`DiscreteController` at sample time ``dt``.

    Args:
        sys_c: continuous SISO transfer function (proper).
        dt: sample time in s.
        method: ``"forward"`` (Euler, s → (z − 1)/h, as Ch. 5 says; python-control's
            ``"euler"``), ``"zoh"``, ``"tustin"`` or ``"backward_diff"``.
    Returns:
        The discrete controller (limits and anti-windup as given).

    Dissertation: §5.3.1 ("forward approximation method").
    """
    methods = {
        "forward": "euler",
        "euler": "euler",
        "zoh": "zoh",
        "tustin": "tustin",
        "backward_diff": "backward_diff",
    }
    if method not in methods:
        raise ValueError(f"discretize(method={method!r}): expected one of {sorted(methods)}")
    if not (dt > 0):
        raise ValueError(f"discretize(dt={dt!r}): expected a positive sample time in s")
    import control as ct

    sys_d = ct.sample_system(sys_c, dt, method=methods[method])
    num = np.asarray(sys_d.num[0][0], dtype=float)
    den = np.asarray(sys_d.den[0][0], dtype=float)
    return DiscreteController(num, den, dt, u_min=u_min, u_max=u_max, antiwindup=antiwindup)


def from_entry(entry: dict) -> DiscreteController | SaveFreezeRestore:
    """A fresh controller from a ``controllers`` entry of a dataset's setup.json.

    ``entry`` holds ``num``, ``den`` (z-polynomials, highest power first), ``h_s``, optional
    ``limits`` [low, high], ``antiwindup`` (``clamp``: the clamped command enters the history;
    ``none``: the integrators wind up; ``save_freeze_restore``: Ch. 6's variant with
    ``save_below`` and ``hold``), as validated by :func:`kinesthetic.io.load_setup`.

    Dissertation: §5.3.1, §6.5, §7.5.1 (the on-board controllers and their anti-windup).
    """
    lo, hi = entry.get("limits", (-math.inf, math.inf))
    base = DiscreteController(
        entry["num"],
        entry["den"],
        entry["h_s"],
        u_min=lo,
        u_max=hi,
        antiwindup=entry.get("antiwindup", "clamp") != "none",
    )
    if entry.get("antiwindup") == "save_freeze_restore":
        return SaveFreezeRestore(
            base, save_below=entry.get("save_below", 0.25), hold=entry.get("hold", "last")
        )
    return base


def to_entry(controller: DiscreteController | SaveFreezeRestore, description: str = "") -> dict:
    """The setup.json entry of ``controller`` (:func:`from_entry` rebuilds it exactly)."""
    inner = controller.inner if isinstance(controller, SaveFreezeRestore) else controller
    entry = {
        "num": inner.num.tolist(),
        "den": inner.den.tolist(),
        "h_s": inner.dt,
        "antiwindup": "clamp" if inner.antiwindup else "none",
    }
    if math.isfinite(inner.u_min) and math.isfinite(inner.u_max):
        entry["limits"] = [inner.u_min, inner.u_max]
    if isinstance(controller, SaveFreezeRestore):
        entry.update(
            antiwindup="save_freeze_restore", save_below=controller.save_below, hold=controller.hold
        )
    if description:
        entry["description"] = description
    return entry
