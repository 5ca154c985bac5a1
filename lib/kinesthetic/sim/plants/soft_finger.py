"""The Ch. 7 soft pneumatic finger in MuJoCo, on a Stretch-like base (§7.2–7.5).

Finger: ``n_segments`` rigid capsules (radius 8 mm: the finger is 16 mm wide, §7.6) joined by
compliant hinges (stiffness, damping, armature; MuJoCo 4's wheel has no elasticity plugin), one
hinge at the root of every segment, all in one bending plane. The pressure p [kPa] acts as a
uniform bending moment ``moment_per_kpa_nm·p_a`` on every hinge (a fixed tendon over all
hinges), where p_a follows the command through the regulator's first-order lag
(``regulator_tau_s``), clipped to 0–``p_max_kpa``. Gravity acts on the finger's mass in every
orientation; the finger is cast straight (rest angle 0), so its deflated curl is gravity's.

Reading (a Ch. 5-style static relation of the curvature): κ = Σθ_i / L [1/m] and
y = sign·(offset + gain·κ) [kΩ] plus white noise; ``sign`` = −1 gives the mirror-image finger
whose reading falls as it curls. The calibrated offset puts the deflated finger, curling down on
the 30° mount, near y = 0 (the ΔR_c of §7.4); curling to the side or up it reads below 0.

Contact truth and force: a MuJoCo touch sensor on every segment (a site enclosing its capsule);
``contact`` is True while their summed normal force is > 0, ``contact_force_n`` is that sum
(what the dissertation's second, ventral force sensor responds to, §7.3).

Mount and base (§7.5.2): the finger leaves the wrist along ``direction``·x (world), pitched
``mount_pitch_deg`` = 30° below the horizontal, curling ``"down"`` (in the vertical plane, toward
the table), ``"side"`` or ``"up"`` (the curl plane turned 90°/180° about the finger axis, as
:data:`kinesthetic.sim.plants.mujoco_finger.CURLS`). The base is the Stretch: the telescoping arm
(Stretch z) slides along world x — the sweep axis of the Ch. 7 scenes —, the base drive
(Stretch x) along world y, the lift (Stretch y) along world z, and the wrist rolls about the
finger's mount axis. :meth:`SoftFinger.set_base` sets a target; each joint moves toward it with
a trapezoidal velocity profile (``max_speed_m_s`` = 0.01 m/s, ``max_accel_m_s2``), planned once
per sample and followed by stiff integrated-velocity servos (piecewise-linear set points).

Physical (stated, not fitted): segment count, length 0.08 m (the Ch. 5 arc,
:class:`kinesthetic.sim.plants.static_map.FingerGeometry`), radius, mass (silicone, 1070 kg/m³ ×
π r² L), mount, p range; the Ch. 6 finger's solver settings (implicitfast, Newton, elliptic
cones, armature) with a 3 ms step and solref 0.006 = 2·step (the speed in contact). Calibrated once
(:mod:`kinesthetic.sim.plants.soft_finger_calibration`, values below): segment stiffness and the
moment per kPa from the finger's static shape, damping, regulator lag, sensor gain and offset
from the printed ARX (7.10)–(7.11).

Dissertation: §7.2–7.5, Eq. (7.10)–(7.11), Fig. 7.6–7.9.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import mujoco
import numpy as np

from kinesthetic.io.scenes import Scene
from kinesthetic.sim.plants.mujoco_finger import CURLS, MUJOCO_VERSION, _scene_xml, _v
from kinesthetic.sim.plants.mujoco_plant import MujocoPlant, SimulationError, steps_per_sample
from kinesthetic.sim.scenes import get_scene

__all__ = ["SoftFinger", "SoftFingerPhysics", "SimulationError", "CH7_DT_S"]

CH7_DT_S = 0.15  # §7.4: the model sample time
# calibrated once by `python -m kinesthetic.sim.plants.soft_finger_calibration` (seed 7)
SEGMENT_STIFFNESS_NM_RAD = 0.0611636
MOMENT_PER_KPA_NM = 0.000348236
SEGMENT_DAMPING_NMS_RAD = 0.00229032
REGULATOR_TAU_S = 0.126714
SENSOR_GAIN_KOHM_M = 88.849
SENSOR_OFFSET_KOHM = -298.666


@dataclass(frozen=True)
class SoftFingerPhysics:
    """Physical and calibrated parameters of the Ch. 7 finger, its base and the simulation (SI, kPa, kΩ).

    Attributes:
        n_segments: number of hinge segments (≥ 8).
        length_m: finger length (0.08 m, the Ch. 5 arc; not printed).
        radius_m: capsule radius (half the 16 mm width, §7.6).
        mass_kg: finger mass (1070 kg/m³ × π r² L; silicone, §7.3), spread evenly over segments.
        mount_pitch_deg: the mount's angle below the horizontal (30°, §7.5.2).
        direction: +1 or −1, the world x direction the finger leaves its wrist in.
        segment_stiffness_nm_rad, segment_damping_nms_rad: every hinge's k and b (calibrated).
        armature_kgm2: hinge armature (numerical conditioning of the light segments).
        moment_per_kpa_nm: bending moment on every hinge per kPa (calibrated).
        regulator_tau_s: first-order lag from the commanded to the applied pressure (calibrated).
        p_max_kpa: the regulator's range is 0–p_max_kpa (50 kPa, Ch. 5 / §7.4).
        sensor_gain_kohm_m, sensor_offset_kohm: y = sign·(offset + gain·κ) (calibrated).
        sign: +1 (the reading rises as the finger curls) or −1 (it falls).
        noise_std_kohm: white measurement noise on y.
        friction: sliding friction between the finger and the scene.
        timestep_s: physics step.
        settle_s: time at p = 0 that ``reset`` lets the finger settle.
        base_kp, base_kv: integrated-velocity servo gains of the slides [N/m, N·s/m] (critically
            damped; the base lags its set point by kv·v/kp, 0.15 mm at 0.01 m/s).
        max_speed_m_s, max_accel_m_s2: the base joints' trapezoidal profile (0.01 m/s, §7.5.2).
        max_roll_rate_rad_s, max_roll_accel_rad_s2: the wrist roll's profile.
        workspace_m: ((x_min, x_max), (y_min, y_max), (z_min, z_max)) reachable base positions.
    """

    n_segments: int = 8
    length_m: float = 0.08
    radius_m: float = 0.008
    mass_kg: float = 0.0172
    mount_pitch_deg: float = 30.0
    direction: int = -1
    segment_stiffness_nm_rad: float = SEGMENT_STIFFNESS_NM_RAD
    segment_damping_nms_rad: float = SEGMENT_DAMPING_NMS_RAD
    armature_kgm2: float = 2e-6
    moment_per_kpa_nm: float = MOMENT_PER_KPA_NM
    regulator_tau_s: float = REGULATOR_TAU_S
    p_max_kpa: float = 50.0
    sensor_gain_kohm_m: float = SENSOR_GAIN_KOHM_M
    sensor_offset_kohm: float = SENSOR_OFFSET_KOHM
    sign: int = 1
    noise_std_kohm: float = 0.4
    friction: float = 0.5
    timestep_s: float = 0.003
    settle_s: float = 2.0
    base_kp: float = 40000.0
    base_kv: float = 600.0
    max_speed_m_s: float = 0.01
    max_accel_m_s2: float = 0.02
    max_roll_rate_rad_s: float = 0.5
    max_roll_accel_rad_s2: float = 1.0
    workspace_m: tuple[tuple[float, float], ...] = ((-0.6, 0.8), (-0.6, 0.6), (0.02, 0.6))

    def __post_init__(self) -> None:
        if not isinstance(self.n_segments, int) or self.n_segments < 8:
            raise ValueError(f"n_segments={self.n_segments!r}: expected an integer ≥ 8")
        if self.direction not in (1, -1) or self.sign not in (1, -1):
            raise ValueError(
                f"direction={self.direction!r}, sign={self.sign!r}: expected +1 or -1 each"
            )
        signed = {"sensor_offset_kohm", "mount_pitch_deg"}
        non_negative = {"armature_kgm2", "noise_std_kohm", "friction", "settle_s", "base_kv"}
        for f in fields(self):
            if f.name in ("n_segments", "direction", "sign", "workspace_m"):
                continue
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"physics parameter {f.name}={v!r}: expected a finite number")
            if f.name in signed:
                continue
            if (v < 0) if f.name in non_negative else (v <= 0):
                want = "≥ 0" if f.name in non_negative else "> 0"
                raise ValueError(f"physics parameter {f.name}={v!r}: expected {want}")
        ws = np.asarray(self.workspace_m, float)
        if ws.shape != (3, 2) or not np.all(np.isfinite(ws)) or np.any(ws[:, 0] >= ws[:, 1]):
            raise ValueError(
                f"physics parameter workspace_m={self.workspace_m!r}: expected three (min, max) "
                "pairs with min < max"
            )


PHYSICS_NAMES: tuple[str, ...] = tuple(f.name for f in fields(SoftFingerPhysics))


def _frame(direction: int, pitch_deg: float, curl: str) -> tuple[np.ndarray, ...]:
    """Finger frame in the world: x = finger axis, y = hinge axis, −z = the curl direction."""
    c, s = math.cos(math.radians(pitch_deg)), math.sin(math.radians(pitch_deg))
    fx = np.array([direction * c, 0.0, -s])
    fz = np.array([direction * s, 0.0, c])  # ⟂ fx in the vertical plane, up: curls toward −fz
    fy = np.cross(fz, fx)
    phi = CURLS[curl]  # curl direction turned about the finger axis: down 0, side 90°, up 180°
    fy2 = math.cos(phi) * fy + math.sin(phi) * fz
    return fx, np.round(fy2, 12), np.round(np.cross(fx, fy2), 12)


def _mjcf(scene_xml: str, curl: str, ph: SoftFingerPhysics) -> str:
    """Assemble the MJCF model: table and scene, the Stretch-like base, the segment chain."""
    fx, fy, _ = _frame(ph.direction, ph.mount_pitch_deg, curl)
    n, r = ph.n_segments, ph.radius_m
    seg = ph.length_m / n
    m_seg = ph.mass_kg / n
    chain = ""
    for i in reversed(range(1, n + 1)):
        pos = "0 0 0" if i == 1 else f"{seg:.9g} 0 0"
        tip = f'<site name="tip" pos="{seg:.9g} 0 0" size="0.002"/>' if i == n else ""
        chain = (
            f'<body name="seg{i}" pos="{pos}"><joint name="j{i}"/>'
            f'<geom name="finger_{i}" class="finger" fromto="0 0 0 {seg:.9g} 0 0" mass="{m_seg:.9g}"/>'
            f'<site name="touch{i}" type="capsule" fromto="0 0 0 {seg:.9g} 0 0" size="{r + 0.001:.9g}"/>'
            f"{tip}{chain}</body>"
        )
    tendon = "".join(f'<joint joint="j{i}" coef="1"/>' for i in range(1, n + 1))
    touch = "".join(f'<touch name="touch{i}" site="touch{i}"/>' for i in range(1, n + 1))
    servo = f'kp="{ph.base_kp:.9g}" kv="{ph.base_kv:.9g}"'
    return f"""<mujoco model="kinesthetic_ch7_soft_finger">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{ph.timestep_s:.9g}" integrator="implicitfast" gravity="0 0 -9.81"
          solver="Newton" iterations="50" ls_iterations="20" tolerance="1e-8" cone="elliptic"/>
  <default>
    <joint type="hinge" axis="0 1 0" stiffness="{ph.segment_stiffness_nm_rad:.9g}"
           damping="{ph.segment_damping_nms_rad:.9g}" springref="0" armature="{ph.armature_kgm2:.9g}"/>
    <geom solref="0.006 1" solimp="0.95 0.99 0.001" friction="{ph.friction:.9g} 0.005 0.0001"/>
    <site group="3"/>
    <default class="finger">
      <geom type="capsule" size="{r:.9g}" contype="2" conaffinity="1"/>
    </default>
    <default class="scene"><geom contype="1" conaffinity="2"/></default>
    <default class="base"><joint damping="0" stiffness="0" armature="0"/></default>
  </default>
  <worldbody>
    <geom name="table__0" class="scene" type="plane" size="2 2 0.01"/>
    {scene_xml}
    <body name="base" gravcomp="1">
      <joint name="arm" type="slide" axis="1 0 0" class="base"/>
      <joint name="drive" type="slide" axis="0 1 0" class="base"/>
      <joint name="lift" type="slide" axis="0 0 1" class="base"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
      <body name="wrist" gravcomp="1">
        <joint name="roll" type="hinge" axis="{_v(fx)}" class="base"/>
        <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
        <body name="mount" xyaxes="{_v(np.concatenate([fx, fy]))}">{chain}</body>
      </body>
    </body>
  </worldbody>
  <tendon><fixed name="bend">{tendon}</fixed></tendon>
  <actuator>
    <general name="p" tendon="bend" dyntype="filterexact" dynprm="{ph.regulator_tau_s:.9g}"
             gainprm="{ph.moment_per_kpa_nm:.9g}" ctrlrange="0 {ph.p_max_kpa:.9g}"/>
    <intvelocity name="a_arm" joint="arm" {servo} actrange="-10 10"/>
    <intvelocity name="a_drive" joint="drive" {servo} actrange="-10 10"/>
    <intvelocity name="a_lift" joint="lift" {servo} actrange="-10 10"/>
    <intvelocity name="a_roll" joint="roll" kp="20" kv="0.3" actrange="-20 20"/>
  </actuator>
  <sensor>{touch}</sensor>
</mujoco>
"""


def _trapezoid_velocity(
    err: float, v: float, v_target: float, vmax: float, amax: float, h: float
) -> float:
    """Next sample's velocity toward a target ``err`` away that moves at ``v_target`` (a tiny
    trapezoidal planner: accelerate at ``amax`` up to ``vmax``, brake to land on the target and
    move with it; a path within the limits, e.g. a lab's trapezoidal sweep, is followed exactly)."""
    d = err - v_target * h  # what is left after moving with the target for one sample
    v_rel = math.copysign(min(math.sqrt(2.0 * amax * abs(d)), abs(d) / h), d)
    want = min(max(v_target + v_rel, -vmax), vmax)
    return min(max(want, v - amax * h), v + amax * h)


class SoftFinger(MujocoPlant):
    """The Ch. 7 soft finger as a :class:`~kinesthetic.sim.plants.base.Plant` (see the module doc).

    Args:
        scene: a name from :data:`kinesthetic.sim.scenes.SCENES`, or a
            :class:`kinesthetic.io.scenes.Scene` (a scene built for one experiment, e.g. a box
            placed relative to this finger's resting tip).
        curl: ``"down"``, ``"side"`` or ``"up"``.
        dt: sample period [s] (0.15 s, §7.4); an integer multiple of ``timestep_s``.
        seed: seed of the measurement-noise generator.
        **physics: any field of :class:`SoftFingerPhysics`.

    ``truth`` after each ``reset``/``step``: ``t_s``, ``contact``, ``contact_force_n``,
    ``contact_objects``, ``penetration_m``, ``contact_xyz_m`` (mean world point of the
    finger–scene contacts, NaN when free), ``tip_xyz_m`` (the end of the finger's axis),
    ``base_xyz_m``, ``base_roll_rad``,
    ``joint_angles_rad``, ``curvature_per_m`` (κ), ``p_meas`` (applied pressure, kPa),
    ``y_clean`` (the reading without noise, kΩ).

    Dissertation: §7.2–7.5.2, Eq. (7.10)–(7.11).
    """

    pressure_unit = "kpa"
    STABILITY_PARAMETERS = (
        "segment_stiffness_nm_rad",
        "segment_damping_nms_rad",
        "armature_kgm2",
        "timestep_s",
        "moment_per_kpa_nm",
        "base_kp",
        "base_kv",
    )

    def __init__(
        self,
        scene: str | Scene = "free",
        curl: str = "down",
        dt: float = CH7_DT_S,
        seed: int = 0,
        **physics: Any,
    ) -> None:
        if curl not in CURLS:
            raise ValueError(f"curl={curl!r}: expected one of {list(CURLS)}")
        unknown = sorted(set(physics) - set(PHYSICS_NAMES))
        if unknown:
            raise TypeError(f"unknown physics parameter(s) {unknown}; known: {list(PHYSICS_NAMES)}")
        self.physics = ph = SoftFingerPhysics(**physics)
        n = steps_per_sample(dt, ph.timestep_s)
        self.scene = scene if isinstance(scene, Scene) else get_scene(scene)
        self.curl, self.dt, self.seed, self._nstep = curl, float(dt), int(seed), n
        self.xml = _mjcf(_scene_xml(self.scene), curl, ph)
        self.model = m = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(m)

        def jadr(name: str) -> int:
            return int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)])

        self._base_qadr = np.array([jadr(j) for j in ("arm", "drive", "lift", "roll")])
        self._hinge_qadr = np.array([jadr(f"j{i}") for i in range(1, ph.n_segments + 1)])
        self._act_p = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "p")
        self._act_base = np.array(
            [
                mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
                for a in ("a_arm", "a_drive", "a_lift", "a_roll")
            ]
        )
        self._act_base_adr = m.actuator_actadr[self._act_base]
        self._p_adr = int(m.actuator_actadr[self._act_p])
        self._base_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        self._tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tip")
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
        self._is_finger = [nm.startswith("finger_") for nm in names]
        self._geom_object = [nm.split("__")[0] for nm in names]
        self._init_warnings()
        st = self.scene.start
        self._target = np.array([st.x, st.y, st.z, st.roll], float)
        self._setpoint = self._target.copy()
        self._last_target = self._target.copy()
        self._vel = np.zeros(4)
        self._rng = np.random.default_rng(self.seed)
        self.truth: dict[str, Any] = {}

    # ------------------------------------------------------------------ base
    def set_base(self, x: float, y: float, z: float, roll: float = 0.0, yaw: float = 0.0) -> None:
        """Command the base target: arm x, drive y, lift z [m] and wrist roll [rad] (world frame).

        ``yaw`` is accepted for the loop's base paths and must be 0 (the Stretch's base does
        not turn during the experiments).

        Raises:
            ValueError: a non-finite value, a position outside ``workspace_m`` (naming the
                axis), |roll| > 4π or a yaw ≠ 0.
        """
        self._check_base_target({"x": x, "y": y, "z": z, "roll": roll, "yaw": yaw})
        if abs(roll) > 4 * math.pi or yaw != 0:
            raise ValueError(f"set_base roll={roll!r}, yaw={yaw!r}: expected |roll| ≤ 4π, yaw 0")
        self._target = np.array([x, y, z, roll], float)

    def _drive_base(self) -> None:
        """This sample's base velocities (trapezoidal profiles) into the servos' controls."""
        if not self._vel.any() and np.array_equal(self._target, self._setpoint):
            return  # at rest on its target: the servos' controls stay 0
        ph, h = self.physics, self.dt
        for i in range(4):
            vmax, amax = (
                (ph.max_speed_m_s, ph.max_accel_m_s2)
                if i < 3
                else (ph.max_roll_rate_rad_s, ph.max_roll_accel_rad_s2)
            )
            err = self._target[i] - self._setpoint[i]
            v_target = (self._target[i] - self._last_target[i]) / h
            self._vel[i] = _trapezoid_velocity(err, self._vel[i], v_target, vmax, amax, h)
            self._setpoint[i] += self._vel[i] * h
        self._last_target = self._target.copy()
        self.data.ctrl[self._act_base] = self._vel

    # ------------------------------------------------------------------ plant
    def _p_expected(self) -> str:
        return "a finite pressure in kPa"

    def _place_base(self) -> None:
        """At reset: the base on its target, at rest, its servos there."""
        d = self.data
        self._setpoint = self._target.copy()
        self._last_target = self._target.copy()
        self._vel[:] = 0.0
        d.ctrl[self._act_base] = 0.0
        d.qpos[self._base_qadr] = self._setpoint
        d.act[self._act_base_adr] = self._setpoint

    def curvature(self) -> float:
        """Mean curvature κ = Σθ_i / L of the finger now [1/m]."""
        return float(self.data.qpos[self._hinge_qadr].sum()) / self.physics.length_m

    def _observe(self) -> float:
        d, ph = self.data, self.physics
        kappa = self.curvature()
        y_clean = ph.sign * (ph.sensor_offset_kohm + ph.sensor_gain_kohm_m * kappa)
        force = float(d.sensordata.sum())
        objects: set[str] = set()
        pen, where, n_touching = 0.0, (math.nan, math.nan, math.nan), 0
        if force > 0.0:
            c = d.contact
            geom, dist, pos = c.geom.tolist(), c.dist.tolist(), c.pos.tolist()
            total = [0.0, 0.0, 0.0]
            for (g1, g2), gap, xyz in zip(geom, dist, pos):
                if gap < 0 and self._is_finger[g1] != self._is_finger[g2]:
                    objects.add(self._geom_object[g2 if self._is_finger[g1] else g1])
                    pen = max(pen, -gap)
                    total = [a + b for a, b in zip(total, xyz)]
                    n_touching = n_touching + 1
            if n_touching:
                where = tuple(v / n_touching for v in total)
        noise = self._rng.normal(0.0, ph.noise_std_kohm) if ph.noise_std_kohm > 0 else 0.0
        qb = d.qpos[self._base_qadr].tolist()
        self.truth = {
            "t_s": float(d.time),
            "contact": force > 0.0,
            "contact_force_n": force,
            "contact_objects": tuple(sorted(objects)),
            "penetration_m": pen,
            "contact_xyz_m": where,
            "tip_xyz_m": tuple(d.site_xpos[self._tip].tolist()),
            "base_xyz_m": tuple(qb[:3]),
            "base_roll_rad": qb[3],
            "joint_angles_rad": tuple(d.qpos[self._hinge_qadr].tolist()),
            "curvature_per_m": kappa,
            "p_meas": float(d.act[self._p_adr]),
            "y_clean": y_clean,
        }
        return y_clean + noise

    def meta(self) -> dict[str, Any]:
        """Scene, curl, dt, seed, MuJoCo version and all physics parameters (for READMEs)."""
        return {
            "scene": self.scene.name,
            "curl": self.curl,
            "dt_s": self.dt,
            "seed": self.seed,
            "mujoco_version": MUJOCO_VERSION,
            "integrator": "implicitfast",
            **asdict(self.physics),
        }
