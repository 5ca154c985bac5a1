"""The Ch. 6 compliant multi-link finger in MuJoCo, on a kinematically driven base.

Four rigid capsule links joined by three compliant hinges (stiffness, damping, rest angle); one
dimensionless input p drives all three hinges through a fixed tendon (a torque ``torque_per_p·p``
at every hinge, i.e. a uniform internal bending moment — what an inflation pressure does to a
bending actuator), with a first-order lag standing in for the pressure dynamics; gravity on.
The base (standing in for the UR5 flange) has x/y/z slides and yaw and wrist-roll hinges, each
driven by a stiff position servo toward a set point that moves toward the commanded target at a
bounded speed (``max_speed_m_s``, ``max_rate_rad_s``).

The model is assembled as an MJCF string from the constructor's parameters (``_mjcf``); MuJoCo
is imported only in this module, so controllers, detectors and the loop never depend on it.
The settings that keep contact stiff and stable (implicitfast, Newton, elliptic cones,
solref 0.005 ≥ 2·step, armature on the hinges, margin 0 with a 2 mm detection gap under the
MuJoCo ≥ 3.9 margin/gap semantics) are those of a compliant MuJoCo finger verified before this
one was written; the physics step is 2 ms rather than its 1 ms (the same static map to 1e-3 mm,
deepest penetration in the three-box drag 0.10 mm instead of 0.04 mm, half the steps).

Measurement, Eq. (6.1): s_i = θ_i (r_i + d), r_i = l / tan(θ_i / 2), s_i = 2l at θ_i = 0. The
text defines s_i as "the length difference between the arc from B_i to A_{i+1} … and 2l" and
calls the signal a change ΔR_cf; the printed formula is the arc itself (2l at rest). This
finger reports the change, y = K·Σ(s_i − 2l) in mm, which is 0 for the straight finger and
makes the dissertation's references (23–25 mm) and thresholds (1 and 3 mm) fall inside the
working range; :func:`curvature_eq61` keeps the formula exactly as printed.

Dissertation: §6.2, Eq. (6.1), Fig. 6.1–6.2, 6.8–6.10.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

import mujoco
import numpy as np

from kinesthetic.io.scenes import BoxPart, CapsulePart, Scene
from kinesthetic.sim.plants.mujoco_plant import MujocoPlant, SimulationError, steps_per_sample
from kinesthetic.sim.scenes import get_scene

MUJOCO_VERSION: str = mujoco.__version__
MOUNTS: tuple[str, ...] = ("horizontal", "vertical")
CURLS: dict[str, float] = {"down": 0.0, "side": math.pi / 2, "up": math.pi}


@dataclass(frozen=True)
class FingerPhysics:
    """Physical parameters of the finger, its base and the simulation (SI units).

    Attributes:
        link_length_m: length of each of the 4 links (joint to joint).
        link_radius_m: capsule radius of the links.
        density_kg_m3: link density (silicone-like; 4.1 g per link at the defaults).
        mount_length_m: distance from the flange to the first link.
        joint_stiffness_nm_rad: hinge stiffness k.
        joint_damping_nms_rad: hinge damping b (b/k = 0.15 s: heavily overdamped).
        rest_angle_rad: hinge spring rest angle.
        armature_kgm2: hinge armature (keeps the light distal link well conditioned).
        torque_per_p_nm: hinge torque per unit of p (p = 2 → 0.02 N·m, full flexion ≈ 150°).
        p_max: upper limit of p (the actuator clamps commands to [0, p_max]).
        pressure_tau_s: time constant of the first-order lag p_cmd → p_meas.
        sensor_gain: K of Eq. (6.1) (dimensionless; y in mm = K · 1000 · Σ(s_i − 2l) [m]).
        sensor_half_gap_m: l of Eq. (6.1): half the sensor length bridging a joint.
        sensor_offset_m: d of Eq. (6.1): joint axis to the sensor on the top of the finger.
        noise_std_mm: standard deviation of white measurement noise added to y.
        friction: sliding friction coefficient between finger and scene.
        timestep_s: physics time step.
        settle_s: simulated time at p = 0 that ``reset`` lets the finger settle.
        base_kp, base_kv: position servo gains of the base slides [N/m, N·s/m].
        max_speed_m_s: largest base speed toward a commanded target.
        max_rate_rad_s: largest roll/yaw rate toward a commanded target.
        contact_tol_m: distance below which a finger–scene pair counts as contact (ground truth).
        workspace_m: ((x_min, x_max), (y_min, y_max), (z_min, z_max)) reachable base positions.
    """

    link_length_m: float = 0.025
    link_radius_m: float = 0.006
    density_kg_m3: float = 1100.0
    mount_length_m: float = 0.012
    joint_stiffness_nm_rad: float = 0.023
    joint_damping_nms_rad: float = 0.0035
    rest_angle_rad: float = 0.0
    armature_kgm2: float = 2e-6
    torque_per_p_nm: float = 0.01
    p_max: float = 2.0
    pressure_tau_s: float = 0.05
    sensor_gain: float = 3.0
    sensor_half_gap_m: float = 0.003
    sensor_offset_m: float = 0.008
    noise_std_mm: float = 0.02
    friction: float = 0.3
    timestep_s: float = 0.002
    settle_s: float = 1.5
    base_kp: float = 4000.0
    base_kv: float = 200.0
    max_speed_m_s: float = 0.1
    max_rate_rad_s: float = 2.0
    contact_tol_m: float = 0.0002
    workspace_m: tuple[tuple[float, float], ...] = ((-0.6, 0.8), (-0.6, 0.6), (0.02, 0.6))

    def __post_init__(self) -> None:
        positive = [
            "link_length_m",
            "link_radius_m",
            "density_kg_m3",
            "joint_stiffness_nm_rad",
            "torque_per_p_nm",
            "p_max",
            "pressure_tau_s",
            "sensor_gain",
            "sensor_half_gap_m",
            "timestep_s",
            "base_kp",
            "max_speed_m_s",
            "max_rate_rad_s",
            "contact_tol_m",
        ]
        non_negative = [
            "mount_length_m",
            "joint_damping_nms_rad",
            "armature_kgm2",
            "sensor_offset_m",
            "noise_std_mm",
            "friction",
            "settle_s",
            "base_kv",
        ]
        for name in positive + non_negative + ["rest_angle_rad"]:
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"physics parameter {name}={v!r}: expected a finite number")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"physics parameter {name}={getattr(self, name)!r}: expected > 0")
        for name in non_negative:
            if getattr(self, name) < 0:
                raise ValueError(f"physics parameter {name}={getattr(self, name)!r}: expected ≥ 0")
        ws = np.asarray(self.workspace_m, float)
        if ws.shape != (3, 2) or not np.all(np.isfinite(ws)) or np.any(ws[:, 0] >= ws[:, 1]):
            raise ValueError(
                f"physics parameter workspace_m={self.workspace_m!r}: expected three (min, max) "
                "pairs with min < max"
            )


def curvature_eq61(theta: np.ndarray, l: float, d: float, K: float) -> float:  # noqa: E741 (l of Eq. 6.1)
    """Eq. (6.1) exactly as printed: K Σ s_i, s_i = θ_i (l / tan(θ_i/2) + d), s_i = 2l at θ_i = 0.

    Args:
        theta: joint angles [rad]; l, d: half gap and sensor offset (any length unit); K: scale.
    Returns:
        K Σ s_i in the unit of l and d (6·K·l for a straight finger).
    """
    th = np.asarray(theta, float)
    small = np.abs(th) < 1e-9
    ths = np.where(small, 1.0, th)
    s = np.where(small, 2.0 * l, ths * (l / np.tan(ths / 2.0) + d))
    return float(K * s.sum())


def _s_minus_2l(theta: float, l: float, d: float) -> float:  # noqa: E741 (l of Eq. 6.1)
    """s_i − 2l of Eq. (6.1) for one joint (scalar; same values as :func:`curvature_eq61`)."""
    if abs(theta) < 1e-9:
        return 0.0
    return theta * (l / math.tan(theta / 2.0) + d) - 2.0 * l


def _frame(mount: str, curl: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Finger frame in the base frame: x = finger axis, y = hinge axis, −z = curl direction."""
    if mount == "horizontal":  # finger points to −x (trails a base moving +x); curls down (−z)
        x, y, z = np.array([-1.0, 0, 0]), np.array([0, -1.0, 0]), np.array([0, 0, 1.0])
    else:  # vertical: the same mount pitched to point down (−z); "down" curls toward +x
        x, y, z = np.array([0, 0, -1.0]), np.array([0, -1.0, 0]), np.array([-1.0, 0, 0])
    phi = CURLS[curl]  # curl direction rotated about the finger axis: down 0, side 90°, up 180°
    y2 = math.cos(phi) * y + math.sin(phi) * z
    return x, np.round(y2, 12), np.round(np.cross(x, y2), 12)


def _v(a: Any) -> str:
    return " ".join(f"{float(c):.9g}" for c in np.atleast_1d(a))


def _scene_xml(scene: Scene) -> str:
    out = []
    for obj in scene.objects:
        for i, part in enumerate(obj.parts):
            name = f"{obj.name}__{i}"
            if isinstance(part, BoxPart):
                (cx, cy), (dx, dy, dz) = part.center_xy, part.size
                out.append(
                    f'<geom name="{name}" class="scene" type="box" pos="{_v([cx, cy, part.z0 + dz / 2])}" '
                    f'size="{_v([dx / 2, dy / 2, dz / 2])}"/>'
                )
            elif isinstance(part, CapsulePart):
                (x0, y0), (x1, y1) = part.start, part.end
                out.append(
                    f'<geom name="{name}" class="scene" type="capsule" size="{part.radius:.9g}" '
                    f'fromto="{_v([x0, y0, part.z, x1, y1, part.z])}"/>'
                )
    return "\n    ".join(out)


def _mjcf(scene: Scene, mount: str, curl: str, ph: FingerPhysics) -> str:
    """Assemble the MJCF model from the scene and the physics parameters."""
    fx, fy, fz = _frame(mount, curl)
    L, r = ph.link_length_m, ph.link_radius_m
    link = f'fromto="0 0 0 {L:.9g} 0 0"'
    return f"""<mujoco model="kinesthetic_ch6_finger">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{ph.timestep_s:.9g}" integrator="implicitfast" gravity="0 0 -9.81"
          solver="Newton" iterations="50" ls_iterations="20" tolerance="1e-8" cone="elliptic"/>
  <default>
    <joint type="hinge" axis="0 1 0" stiffness="{ph.joint_stiffness_nm_rad:.9g}"
           damping="{ph.joint_damping_nms_rad:.9g}" springref="{ph.rest_angle_rad:.9g}"
           armature="{ph.armature_kgm2:.9g}"/>
    <geom solref="0.005 1" solimp="0.95 0.99 0.001" friction="{ph.friction:.9g} 0.005 0.0001"/>
    <default class="finger">
      <geom type="capsule" size="{r:.9g}" density="{ph.density_kg_m3:.9g}" contype="2" conaffinity="1"
            margin="0" gap="0.002"/>
    </default>
    <default class="scene"><geom contype="1" conaffinity="2"/></default>
    <default class="base"><joint damping="0" stiffness="0" armature="0"/></default>
  </default>
  <worldbody>
    <geom name="table__0" class="scene" type="plane" size="2 2 0.01"/>
    {_scene_xml(scene)}
    <body name="base" gravcomp="1">
      <joint name="bx" type="slide" axis="1 0 0" class="base"/>
      <joint name="by" type="slide" axis="0 1 0" class="base"/>
      <joint name="bz" type="slide" axis="0 0 1" class="base"/>
      <joint name="byaw" type="hinge" axis="0 0 1" class="base"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
      <body name="wrist" gravcomp="1">
        <joint name="broll" type="hinge" axis="{_v(fx)}" class="base"/>
        <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
        <body name="mount" xyaxes="{_v(np.concatenate([fx, fy]))}">
          <geom name="mount" type="box" pos="{ph.mount_length_m / 2:.9g} 0 0"
                size="{max(ph.mount_length_m / 2, 1e-3):.9g} 0.012 0.01" contype="0" conaffinity="0" mass="0.01"/>
          <body name="link1" pos="{ph.mount_length_m:.9g} 0 0">
            <geom name="finger_1" class="finger" {link}/>
            <body name="link2" pos="{L:.9g} 0 0">
              <joint name="j1"/>
              <geom name="finger_2" class="finger" {link}/>
              <body name="link3" pos="{L:.9g} 0 0">
                <joint name="j2"/>
                <geom name="finger_3" class="finger" {link}/>
                <body name="link4" pos="{L:.9g} 0 0">
                  <joint name="j3"/>
                  <geom name="finger_4" class="finger" {link}/>
                  <site name="tip" pos="{L + r:.9g} 0 0" size="0.002"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="bend"><joint joint="j1" coef="1"/><joint joint="j2" coef="1"/><joint joint="j3" coef="1"/></fixed>
  </tendon>
  <actuator>
    <general name="p" tendon="bend" dyntype="filterexact" dynprm="{ph.pressure_tau_s:.9g}"
             gainprm="{ph.torque_per_p_nm:.9g}" ctrlrange="0 {ph.p_max:.9g}"/>
    <position name="a_bx" joint="bx" kp="{ph.base_kp:.9g}" kv="{ph.base_kv:.9g}" timeconst="0.02"/>
    <position name="a_by" joint="by" kp="{ph.base_kp:.9g}" kv="{ph.base_kv:.9g}" timeconst="0.02"/>
    <position name="a_bz" joint="bz" kp="{ph.base_kp:.9g}" kv="{ph.base_kv:.9g}" timeconst="0.02"/>
    <position name="a_byaw" joint="byaw" kp="20" kv="1" timeconst="0.02"/>
    <position name="a_broll" joint="broll" kp="2" kv="0.1" timeconst="0.02"/>
  </actuator>
</mujoco>
"""


#: the physics parameter names (fields of :class:`FingerPhysics`), in order
PHYSICS_NAMES: tuple[str, ...] = tuple(f.name for f in fields(FingerPhysics))


class MujocoFinger(MujocoPlant):
    """The compliant multi-link finger of Ch. 6 as a :class:`~kinesthetic.sim.plants.base.Plant`.

    Args:
        scene: a name from :data:`kinesthetic.sim.scenes.SCENES`.
        mount: ``"horizontal"`` (finger parallel to the table) or ``"vertical"`` (hanging).
        curl: ``"down"``, ``"side"`` or ``"up"``: the bending direction about the finger axis.
        dt: sample period [s]; an integer multiple of ``timestep_s``.
        seed: seed of the measurement-noise generator.
        **physics: any field of :class:`FingerPhysics`.

    Attributes:
        dt, pressure_unit (``""``: p is dimensionless, p ∈ [0, 2]), truth, physics, scene, xml.

    ``truth`` after each ``reset``/``step``: ``t_s``, ``contact`` (any finger–scene pair closer
    than ``contact_tol_m``), ``contact_force_n`` (sum of normal forces), ``contact_objects``,
    ``penetration_m`` (deepest overlap, ≥ 0), ``tip_xyz_m``, ``base_xyz_m``, ``base_roll_rad``,
    ``base_yaw_rad``, ``joint_angles_rad``, ``p_meas`` (the lagged p acting on the hinges),
    ``y_clean`` (the signal without noise) [mm].

    Base motion: :meth:`set_base` stores a target; at every step the servo set point moves
    toward it by at most ``max_speed_m_s·dt`` (position, Euclidean) and ``max_rate_rad_s·dt``
    (each angle), and the servos (with a 20 ms set-point filter) follow the set point.

    Dissertation: §6.2, Eq. (6.1); §6.4.2 (mounts, curls, arm motions).
    """

    pressure_unit = ""
    STABILITY_PARAMETERS = (
        "joint_stiffness_nm_rad",
        "joint_damping_nms_rad",
        "armature_kgm2",
        "timestep_s",
        "torque_per_p_nm",
        "base_kp",
        "base_kv",
    )

    def _p_expected(self) -> str:
        return f"a finite number in [0, {self.physics.p_max}]"

    def __init__(
        self,
        scene: str = "free",
        mount: str = "horizontal",
        curl: str = "down",
        dt: float = 0.05,
        seed: int = 0,
        **physics: Any,
    ) -> None:
        if mount not in MOUNTS:
            raise ValueError(f"mount={mount!r}: expected one of {list(MOUNTS)}")
        if curl not in CURLS:
            raise ValueError(f"curl={curl!r}: expected one of {list(CURLS)}")
        unknown = sorted(set(physics) - set(PHYSICS_NAMES))
        if unknown:
            raise TypeError(f"unknown physics parameter(s) {unknown}; known: {list(PHYSICS_NAMES)}")
        self.physics = FingerPhysics(**physics)
        n = steps_per_sample(dt, self.physics.timestep_s)
        self.scene = get_scene(scene)
        self.mount, self.curl, self.dt, self.seed = mount, curl, float(dt), int(seed)
        self._nstep = n
        self.xml = _mjcf(self.scene, mount, curl, self.physics)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        jid = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)
            for j in ("bx", "by", "bz", "byaw", "broll")
        ]
        self._base_qadr = np.array([m.jnt_qposadr[j] for j in jid])
        self._hinge_qadr = np.array(
            [
                m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"j{i}")]
                for i in (1, 2, 3)
            ]
        )
        self._act_p = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "p")
        self._act_base = np.array(
            [
                mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
                for a in ("a_bx", "a_by", "a_bz", "a_byaw", "a_broll")
            ]
        )
        self._base_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        self._tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tip")
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
        self._is_finger = np.array([nm.startswith("finger_") for nm in names])
        self._geom_object = np.array(
            [nm.split("__")[0] if "__" in nm else "" for nm in names], dtype=object
        )
        self._init_warnings()
        self._force = np.zeros(6)
        st = self.scene.start
        self._target = np.array(
            [st.x, st.y, st.z, st.yaw, st.roll], float
        )  # internal order x y z yaw roll
        self._setpoint = self._target.copy()
        self._rng = np.random.default_rng(self.seed)
        self.truth: dict[str, Any] = {}

    # ------------------------------------------------------------------ base
    def set_base(self, x: float, y: float, z: float, roll: float = 0.0, yaw: float = 0.0) -> None:
        """Command the base target: position (x, y, z) [m], wrist roll and yaw [rad].

        Raises:
            ValueError: a non-finite value, or a position outside ``workspace_m`` (naming the axis).
        """
        vals = {"x": x, "y": y, "z": z, "roll": roll, "yaw": yaw}
        self._check_base_target(vals)
        for k in ("roll", "yaw"):
            if abs(vals[k]) > 4 * math.pi:
                raise ValueError(f"set_base {k}={vals[k]!r} rad: expected |{k}| ≤ 4π")
        self._target = np.array([x, y, z, yaw, roll], float)

    def _advance_setpoint(self) -> None:
        tgt, sp = self._target, self._setpoint
        dp = [tgt[i] - sp[i] for i in range(3)]
        dist = math.sqrt(dp[0] ** 2 + dp[1] ** 2 + dp[2] ** 2)
        vmax = self.physics.max_speed_m_s * self.dt
        scale = 1.0 if dist <= vmax else vmax / dist
        wmax = self.physics.max_rate_rad_s * self.dt
        for i in range(3):
            sp[i] += dp[i] * scale
        for i in (3, 4):
            sp[i] += min(max(tgt[i] - sp[i], -wmax), wmax)

    # ------------------------------------------------------------------ plant
    def _place_base(self) -> None:
        """At reset: the base on its target, its servos there, the hinges at their rest angle."""
        m, d = self.model, self.data
        self._setpoint = self._target.copy()
        d.qpos[self._base_qadr] = self._setpoint
        d.ctrl[self._act_base] = self._setpoint
        d.act[m.actuator_actadr[self._act_base]] = self._setpoint
        d.qpos[self._hinge_qadr] = self.physics.rest_angle_rad

    def _drive_base(self) -> None:
        self._advance_setpoint()
        self.data.ctrl[self._act_base] = self._setpoint

    def _observe(self) -> float:
        m, d, ph = self.model, self.data, self.physics
        theta = d.qpos[self._hinge_qadr].tolist()
        y_clean = (
            1000.0
            * ph.sensor_gain
            * sum(_s_minus_2l(th, ph.sensor_half_gap_m, ph.sensor_offset_m) for th in theta)
        )
        force, pen, objects = 0.0, 0.0, set()
        ncon = d.ncon
        if ncon:
            c = d.contact
            g1, g2, dist = c.geom1[:ncon], c.geom2[:ncon], c.dist[:ncon]
            pair = (self._is_finger[g1] ^ self._is_finger[g2]) & (dist < ph.contact_tol_m)
            for i in np.flatnonzero(pair):
                other = g2[i] if self._is_finger[g1[i]] else g1[i]
                objects.add(self._geom_object[other])
                pen = max(pen, -float(dist[i]))
                if c.efc_address[i] >= 0:
                    mujoco.mj_contactForce(m, d, int(i), self._force)
                    force += float(self._force[0])
        noise = self._rng.normal(0.0, ph.noise_std_mm) if ph.noise_std_mm > 0 else 0.0
        y = y_clean + noise
        if not math.isfinite(y):
            raise SimulationError(
                f"the curvature signal is not finite (joint angles {theta}); check the "
                f"physics parameters sensor_half_gap_m={ph.sensor_half_gap_m}, "
                f"sensor_offset_m={ph.sensor_offset_m}, sensor_gain={ph.sensor_gain}"
            )
        qb = d.qpos[self._base_qadr]
        self.truth = {
            "t_s": float(d.time),
            "contact": bool(objects),
            "contact_force_n": force,
            "contact_objects": tuple(sorted(objects)),
            "penetration_m": max(pen, 0.0),
            "tip_xyz_m": tuple(float(v) for v in d.site_xpos[self._tip]),
            "base_xyz_m": tuple(float(v) for v in d.xpos[self._base_body]),
            "base_roll_rad": float(qb[4]),
            "base_yaw_rad": float(qb[3]),
            "joint_angles_rad": tuple(theta),
            "p_meas": float(d.act[m.actuator_actadr[self._act_p]]),
            "y_clean": y_clean,
        }
        return y

    def meta(self) -> dict[str, Any]:
        """Scene, mount, curl, dt, seed, MuJoCo version and all physics parameters (for READMEs)."""
        return {
            "scene": self.scene.name,
            "mount": self.mount,
            "curl": self.curl,
            "dt_s": self.dt,
            "seed": self.seed,
            "mujoco_version": mujoco.__version__,
            "integrator": "implicitfast",
            **asdict(self.physics),
        }
