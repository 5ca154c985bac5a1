"""A finger this repository never simulated, for tests: its own generator, not the virtual lab.

Truth, known exactly: an ARX(3, 3, nk) plant around an operating point,

    y(k) = c + a1 y(k-1) + a2 y(k-2) + a3 y(k-3) + s·(b1 u(k-nk) + b2 u(k-nk-1) + b3 u(k-nk-2)) + w(k),

poles 0.5, 0.4, 0.3, c = y_rest·(1 − Σa) so that the finger rests at ``y_rest`` with u = 0, white
equation noise w, and s = +1 (the reading rises as the finger curls, the dissertation's sensors)
or s = −1 (it falls). Two fingers that differ only in s are mirror images: same curl, same
contacts, opposite signals.

Contact: the curl c(k) = s·(y_free(k) − y_rest) ≥ 0 is capped at ``cap`` wherever an object lies
under the base (reach 0: the contact is under the base, world = base frame here); the reading is
y_rest + s·min(c, cap) plus sensor noise, while the plant's own state keeps following the
pressure. Under a PI with clamp anti-windup the command runs to its limit while blocked, so on
release the curl overshoots the reference: an error of the *opposite* sign (the release transient),
which is never a contact.

Records start from rest (u = 0, y = y_rest); identification input is a PRBS between 10 and 40 kPa
after 20 samples at rest (input mean far from 0). Closed-loop logs start settled at the reference.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

A = (1.2, -0.47, 0.06)  # (z − 0.5)(z − 0.4)(z − 0.3)
B = (0.05, 0.03, 0.02)  # G(1) = 0.1 / 0.21 ≈ 0.476 signal units per kPa (×scale)
U_MAX = 50.0  # kPa
CELL_STEP = 0.001  # m per sample along a drag or pass (0.01 m/s at h = 0.1 s)


@dataclass(frozen=True)
class Box:
    name: str
    x: tuple[float, float]
    y: tuple[float, float] = (-0.05, 0.05)
    height_m: float = 0.03


@dataclass(frozen=True)
class GeneratedFinger:
    """The truth of one generated finger (see the module docstring)."""

    sign: int = 1
    nk: int = 1
    h_s: float = 0.1
    unit: str = "kohm"  # "kohm" or "V": the signal's unit (scale 1 or 0.08)
    y_rest: float = 40.0
    noise: float = 0.01  # equation noise σ (signal units, before scale)
    sensor_noise: float = 0.02
    kp: float = 0.3
    ki: float = 0.6
    boxes: tuple[Box, ...] = field(
        default_factory=lambda: (Box("box", (0.080, 0.140), (-0.030, 0.030)),)
    )

    @property
    def scale(self) -> float:
        return 1.0 if self.unit == "kohm" else 0.08

    @property
    def b(self) -> np.ndarray:
        return self.sign * self.scale * np.array(B)

    @property
    def dcgain(self) -> float:
        return float(self.b.sum() / (1.0 - sum(A)))

    @property
    def rest(self) -> float:
        return self.y_rest * self.scale

    @property
    def theta(self) -> np.ndarray:
        """True [a1, a2, a3, b1, b2, b3] in the dissertation's sign (y = −Σ a… written as +)."""
        return np.r_[A, self.b]

    @property
    def intercept(self) -> float:
        return self.rest * (1.0 - sum(A))

    @property
    def reference_curl(self) -> float:
        """Curl of the drag/raster reference: the free curl at 20 kPa (signal units)."""
        return abs(self.dcgain) * 20.0

    @property
    def cap(self) -> float:
        return 0.4 * self.reference_curl

    @property
    def threshold(self) -> float:
        """On-board threshold: 30 % of the reference curl, far above the free tracking error."""
        return 0.3 * self.reference_curl

    # --- open loop -------------------------------------------------------------------------
    def respond(self, u: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The free plant's output to ``u`` from rest (with equation noise)."""
        y = np.full(u.size, self.rest)
        for k in range(3, u.size):
            past_u = [u[k - self.nk - j] if k - self.nk - j >= 0 else 0.0 for j in range(3)]
            y[k] = (
                self.intercept
                + A[0] * y[k - 1]
                + A[1] * y[k - 2]
                + A[2] * y[k - 3]
                + self.b @ past_u
                + rng.normal(0.0, self.noise * self.scale)
            )
        return y

    def identification(self, rng: np.random.Generator, n_est=3000, n_val=1500) -> pd.DataFrame:
        """Estimation and validation records from rest: 20 samples at u = 0, then a PRBS 10–40 kPa."""
        frames = []
        for role, n in (("estimation", n_est), ("validation", n_val)):
            hold = rng.integers(1, 8, size=n)
            levels = rng.choice([10.0, 40.0], size=n)
            u = np.repeat(levels, hold)[:n]
            u[:20] = 0.0
            y = self.respond(u, rng)
            frames.append(
                pd.DataFrame(
                    {
                        "experiment": "prbs",
                        "role": role,
                        "t_s": np.round(self.h_s * np.arange(n), 6),
                        "p_kpa": u,
                        "y": y,
                    }
                )
            )
        return pd.concat(frames, ignore_index=True)

    def characterization(self, rng: np.random.Generator) -> pd.DataFrame:
        """Static free and blocked relations, 7 pressure steps, 4 samples each (R in kΩ)."""
        rows = []
        for cond, obj, frac in (("free", "", 1.0), ("blocked", "sponge", 0.5)):
            for p in np.linspace(0.0, 48.0, 7):
                for _ in range(4):
                    r = self.y_rest + self.sign * frac * (abs(self.dcgain) * p + 0.002 * p**2)
                    rows.append(
                        {
                            "finger": "gen",
                            "condition": cond,
                            "object": obj,
                            "pressure_kpa": p,
                            "R_curv_kohm": r + rng.normal(0.0, 0.05),
                        }
                    )
        return pd.DataFrame(rows)

    # --- closed loop -----------------------------------------------------------------------
    def over_box(self, x: float, y: float) -> bool:
        return any(b.x[0] <= x <= b.x[1] and b.y[0] <= y <= b.y[1] for b in self.boxes)

    def closed_loop(
        self, xs: np.ndarray, y_pos: float, rng: np.random.Generator, touch=True
    ) -> pd.DataFrame:
        """A constant-reference run along base positions ``xs`` at lateral ``y_pos`` under the PI
        (velocity form, clamp anti-windup), starting settled at the reference."""
        r = self.rest + self.sign * self.reference_curl
        u_ss = self.reference_curl / abs(self.dcgain)
        n = xs.size
        settle = 200  # samples simulated before the log starts (the loop at rest on the ref)
        yf = np.full(n + settle, r)
        meas = np.full(n + settle, r)
        u = np.full(n + settle, u_ss)
        e_prev = 0.0
        err = np.zeros(n + settle)
        for k in range(3, n + settle):
            past_u = [u[k - self.nk - j] for j in range(3)]
            yf[k] = (
                self.intercept
                + A[0] * yf[k - 1]
                + A[1] * yf[k - 2]
                + A[2] * yf[k - 3]
                + self.b @ past_u
                + rng.normal(0.0, self.noise * self.scale)
            )
            curl = self.sign * (yf[k] - self.rest)
            if k >= settle and self.over_box(xs[k - settle], y_pos):
                curl = min(curl, self.cap)
            meas[k] = self.rest + self.sign * curl + rng.normal(0.0, self.sensor_noise * self.scale)
            e = r - meas[k]
            err[k] = e
            # the on-board PI acts on the error in the contact direction (its gain has the sign)
            du = self.sign * (self.kp * (e - e_prev) + self.ki * self.h_s * e) / abs(self.dcgain)
            u[k] = float(np.clip(u[k - 1] + du, 0.0, U_MAX))
            e_prev = e
        sl = slice(settle, None)
        e = err[sl]
        log = pd.DataFrame(
            {
                "t_s": np.round(self.h_s * np.arange(n), 6),
                "ref": r,
                "y": meas[sl],
                "error": e,
                "p_cmd_kpa": u[sl],
                "p_meas_kpa": u[sl],
                "mode": "track",
                "x_m": np.round(xs, 6),
                "y_m": round(y_pos, 6),
                "z_m": 0.1,
            }
        )
        if touch:
            log["touch"] = debounce(self.sign * e, self.threshold).astype(int)
        return log

    def truth_intervals(self, y_pos: float) -> list[tuple[float, float]]:
        """The x extents of the boxes a pass at ``y_pos`` crosses."""
        return [b.x for b in self.boxes if b.y[0] <= y_pos <= b.y[1]]


def debounce(contact_error: np.ndarray, threshold: float, n: int = 4) -> np.ndarray:
    """§6.5: n samples above T set the block, n samples below reset it."""
    state, count, out = False, 0, []
    for e in contact_error:
        count = count + 1 if (e > threshold) != state else 0
        if count >= n:
            state, count = not state, 0
        out.append(state)
    return np.array(out)


def drag_positions(x0=0.0, x1=0.22, rest_s=1.0, h=0.1) -> np.ndarray:
    """Base x: at rest for ``rest_s``, then one CELL_STEP per sample from x0 to x1."""
    moving = np.arange(x0, x1 + 1e-12, CELL_STEP)
    return np.r_[np.full(int(round(rest_s / h)), x0), moving]


PASS_Y = tuple(round(-0.057 + 0.008 * k, 6) for k in range(15))  # 8 mm pass step, none on an edge


def write_dataset(
    folder: Path,
    finger: GeneratedFinger,
    *,
    seed: int = 0,
    identification: bool = True,
    characterization: bool = False,
    drag: bool = True,
    raster: bool = False,
    touch: bool = True,
    truth: bool = True,
    declare_sign: bool = False,
) -> Path:
    """Write a dataset folder in the documented formats (data/raw/README.md); returns it."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    if identification:
        finger.identification(rng).to_csv(folder / "identification.csv", index=False)
    if characterization:
        finger.characterization(rng).to_csv(folder / "characterization.csv", index=False)
    logs, meta = [], []
    if drag:
        log = finger.closed_loop(drag_positions(h=finger.h_s), 0.0, rng, touch=touch)
        logs.append(log.assign(run="drag_1"))
        meta.append({"run": "drag_1", "task": "drag", "reference_kind": "constant", "seed": 1})
    if raster:
        xs = drag_positions(h=finger.h_s)
        for k, yp in enumerate(PASS_Y):
            run = f"pass_{k:02d}"
            logs.append(finger.closed_loop(xs, yp, rng, touch=touch).assign(run=run))
            meta.append(
                {
                    "run": run,
                    "task": "raster",
                    "reference_kind": "constant",
                    "seed": k,
                    "scene": "bench",
                }
            )
    if logs:
        runs = pd.concat(logs, ignore_index=True)
        runs = runs[["run"] + [c for c in runs.columns if c != "run"]]
        runs.to_csv(folder / "runs.csv", index=False, float_format="%.6g")
        meta_df = pd.DataFrame(meta)
        if drag and raster:
            meta_df["scene"] = meta_df["scene"].fillna("bench")
        elif drag:
            meta_df["scene"] = "bench"
        meta_df.to_csv(folder / "runs_meta.csv", index=False)
    setup: dict = {
        "description": f"generated test finger (sign {finger.sign:+d}, nk {finger.nk})",
        "simulated": True,
        "units": {"y": "kOhm" if finger.unit == "kohm" else "V", "p": "kPa"},
        "h_s": finger.h_s,
        "actuator": {"p_min": 0.0, "p_max": U_MAX},
        "thresholds": {"constant": round(finger.threshold, 6)},
    }
    if declare_sign:
        setup["contact_sign"] = finger.sign
    if truth:
        setup["scenes"] = {
            "bench": {
                "frame": "base",
                "objects": [
                    {"name": b.name, "x_m": list(b.x), "y_m": list(b.y), "height_m": b.height_m}
                    for b in finger.boxes
                ],
            }
        }
    (folder / "setup.json").write_text(json.dumps(setup, indent=2))
    return folder
