"""One simulated COMAN: state, servos, harness, sensors and the contact judge.

Per 5 ms control tick: ``set_targets`` (newest JointTargetsV1), ``step_tick``
(5 physics steps of 1 ms, the harness anchor moving from the last planned pelvis
pose to the new one), then ``measure`` (what the snapshot publishes) and
``judge`` (MuJoCo's collision detection on the judge geoms). Deterministic: the
same targets and plan give bitwise the same states.
"""

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import model as model_mod
from .harness import Harness, Pose, quat_conj, quat_mul, rotation_vector

#: Substeps per control tick (5 ms / 1 ms).
SUBSTEPS = 5
#: Below this vertical force on the feet in contact the robot is in the air (or
#: falling): no ZMP (3 % of COMAN's 314 N weight).
ZMP_MIN_FORCE_N = 10.0
INTERPOLATE = True


@dataclass
class Measurement:
    """What the HAL publishes and logs, read after a tick."""

    q_rad: np.ndarray
    qdot_rad_s: np.ndarray
    world_q_pelvis: np.ndarray
    pelvis_omega_rad_s: np.ndarray
    pelvis_acceleration_m_s2: np.ndarray
    #: [left, right] ground-on-foot force and moment about the sole, sole axes,
    #: from the ankle F/T with the foot's weight removed
    sole_force_n: np.ndarray
    sole_torque_n_m: np.ndarray
    foot_contact: list
    world_p_pelvis_m: np.ndarray
    #: [left, right] sole positions (m) and yaw (rad), world
    world_p_sole_m: np.ndarray
    world_yaw_sole_rad: np.ndarray
    #: per leg joint, the servo's torque (N m) over the last physics step (logged
    #: only: a robot's HAL would read it from the motor currents)
    servo_torque_n_m: np.ndarray
    #: [left, right] sole orientations, world, row-major 3x3 (for the measured
    #: ZMP the log computes off the publish path: ``zmp_on_floor``)
    sole_xmat: np.ndarray = None


@dataclass
class JudgeResult:
    """MuJoCo's collision detection on the judge geoms at one instant."""

    #: (set, kind, geom1, geom2, body1, body2, dist_m) with dist <= 0
    contacts: list = field(default_factory=list)
    #: smallest distance per (set, kind) among pairs within the judge margin
    #: (+inf when none is that close); kind is "leg_leg" or "leg_obstacle"
    min_distance_m: dict = field(default_factory=dict)


def _cross_rows(a, b):
    """Row-wise cross products of two (n, 3) arrays, as an (n, 3) array.

    Python floats (n is 2, the feet): each component is the same two products
    and one difference as numpy's expression a[:, [1, 2, 0]] * b[:, [2, 0, 1]]
    - a[:, [2, 0, 1]] * b[:, [1, 2, 0]] (np.cross cost ~25 us a call here, that
    expression ~15 with its fancy indexing, this ~4)."""
    out = []
    for (a0, a1, a2), (b0, b1, b2) in zip(a.tolist(), b.tolist()):
        out.append([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return np.array(out)


def zmp_on_floor(soles, rotations, forces, torques, touching):
    """The ZMP on the floor plane z = 0 (world x, y) and the vertical force (N)
    of the feet ``touching``: each foot's ground-on-foot wrench (sole axes, about
    the sole) turned into the world (rotation rows ``rotations``, row-major 3x3)
    and moved to the world origin; the ZMP is where the summed moment has no
    horizontal part: x = -M_y / F_z, y = M_x / F_z. A foot pulling (world fz <=
    0: the foot's own inertia at lift-off) carries nothing and is left out.
    Exact for tilted feet too (the foot rolling on an edge). Plain floats."""
    fz_sum = mx = my = 0.0
    for (px, py, pz), r, (fx, fy, fz), (tx, ty, tz), on in zip(soles, rotations, forces,
                                                              torques, touching):
        if not on:
            continue
        wfx = r[0] * fx + r[1] * fy + r[2] * fz
        wfy = r[3] * fx + r[4] * fy + r[5] * fz
        wfz = r[6] * fx + r[7] * fy + r[8] * fz
        if wfz <= 0.0:
            continue
        wtx = r[0] * tx + r[1] * ty + r[2] * tz
        wty = r[3] * tx + r[4] * ty + r[5] * tz
        # moment about the origin: M + p x F (x and y parts)
        mx += wtx + py * wfz - pz * wfy
        my += wty + pz * wfx - px * wfz
        fz_sum += wfz
    if fz_sum < ZMP_MIN_FORCE_N:
        return (math.nan, math.nan, fz_sum)
    return (-my / fz_sum, mx / fz_sum, fz_sum)


def _geom_class(name):
    """("capsule" | "mesh", "leg" | "obstacle") of a judge geom name."""
    parts = name.split(":")
    if parts[0] == "judge":
        return parts[1], "leg"
    return None, "other"


class ComanSim:
    """The physics and judge data of one run."""

    def __init__(self, cm, harness=True):
        self.cm = cm
        self.m = cm.physics
        self.d = mujoco.MjData(self.m)
        self.jm = cm.judge
        self.jd = mujoco.MjData(self.jm)
        self.harness = Harness(self.m, cm.free_body, cm.free_qpos, cm.free_dof, enabled=harness)
        self.time_s = 0.0
        self._judge_names = [self.jm.geom(i).name for i in range(self.jm.ngeom)]
        self._judge_bodies = [self.jm.body(self.jm.geom_bodyid[i]).name for i in range(self.jm.ngeom)]
        self._judge_keys = [(s, k) for s in model_mod.JUDGE_SETS
                             for k in ("leg_leg", "leg_obstacle")]
        classes = [_geom_class(n) for n in self._judge_names]
        self._pair_key = [[((a[0] or b[0]), "leg_leg" if a[1] == b[1] == "leg" else "leg_obstacle")
                           for b in classes] for a in classes]
        legs = ("left", "right")
        idx = lambda name: np.arange(cm.sensor[name].start, cm.sensor[name].stop)
        self._ft_force_idx = np.array([idx(f"ft_force:{leg}") for leg in legs])
        self._ft_torque_idx = np.array([idx(f"ft_torque:{leg}") for leg in legs])
        self._imu_quat_idx, self._imu_gyro_idx, self._imu_acc_idx = (
            idx("imu_quat"), idx("imu_gyro"), idx("imu_acc"))
        self._sole_sites = np.array([cm.sole_site[leg] for leg in legs])
        self._foot_geoms = [cm.foot_geom_id[leg] for leg in legs]
        # Sensor site minus sole site, foot frame (both are fixed in the foot).
        self._ft_minus_sole_foot = np.array([
            self.m.site_pos[cm.ft_site[leg]] - self.m.site_pos[cm.sole_site[leg]] for leg in legs])
        self._foot_bodies = np.array([cm.foot_body[leg] for leg in legs])
        self._foot_mass = np.array([self.m.body_subtreemass[b] for b in self._foot_bodies])
        self._gravity = np.array(self.m.opt.gravity)
        self._com_minus_sole_foot = np.array([
            self.m.body_ipos[cm.foot_body[leg]] - self.m.site_pos[cm.sole_site[leg]] for leg in legs])
        for leg in legs:
            b = cm.foot_body[leg]
            if abs(self.m.body_subtreemass[b] - self.m.body_mass[b]) > 1e-9:
                raise ValueError("the frames below the foot must carry no mass")
            if self.m.site_bodyid[cm.ft_site[leg]] != self.m.site_bodyid[cm.sole_site[leg]]:
                raise ValueError("the F/T and sole sites must be on the same foot body")
        self._ff_gain = cm.servo_kd / cm.servo_kp
        self._sp_from = self._sp_to = None
        self._ff = None
        self._qdot_ff = None
        self._anchor = None
        # The drive's state and gains as Python floats: the servo update runs
        # 1000 times a second on 12 joints, where a numpy call costs more than
        # the arithmetic (numpy: 24 us per step, this: about half).
        self._vel_integral = [0.0] * len(cm.qpos_adr)
        self._ki = cm.servo_ki
        self._ki_over_kp = cm.servo_ki / cm.servo_kp
        self._pos_gain = cm.servo_kp / cm.servo_kd
        self._qpos_adr = [int(a) for a in cm.qpos_adr]
        self._dof_adr = [int(a) for a in cm.dof_adr]
        ids = [int(a) for a in cm.actuator_ids]
        # The leg actuators as a slice when contiguous (assigning to a slice of
        # ctrl is cheaper than through an index array).
        self._ctrl_slice = (slice(ids[0], ids[-1] + 1) if ids == list(range(ids[0], ids[0] + len(ids)))
                            else np.array(ids))

    # -- state ----------------------------------------------------------
    def reset(self, pelvis, q_rad, soles=None):
        """Puts the pelvis at ``pelvis`` (world), at rest, the legs at ``q_rad``
        or, given ``soles`` (world [(p, q_wxyz)] per leg), at the joint angles
        that put the soles there (damped least squares from ``q_rad``), then
        lowers the robot so the lower sole is on the floor."""
        m, d, cm = self.m, self.d, self.cm
        mujoco.mj_resetData(m, d)
        d.qpos[cm.qpos_adr] = q_rad
        d.qpos[cm.free_qpos:cm.free_qpos + 3] = pelvis.p
        d.qpos[cm.free_qpos + 3:cm.free_qpos + 7] = pelvis.q
        mujoco.mj_kinematics(m, d)
        if soles is not None:
            self._solve_soles(soles)
            q_rad = np.array(d.qpos[cm.qpos_adr])
        lowest = min(d.site_xpos[cm.sole_site[leg]][2] for leg in ("left", "right"))
        d.qpos[cm.free_qpos + 2] -= lowest
        d.ctrl[cm.actuator_ids] = q_rad
        self._vel_integral = [0.0] * len(cm.qpos_adr)
        mujoco.mj_forward(m, d)
        self._anchor = Pose(np.array(d.xpos[cm.pelvis_body]), np.array(d.xquat[cm.pelvis_body]))
        self.time_s = 0.0

    def _solve_soles(self, soles, iterations=50):
        """Leg joint angles that put both soles at ``soles`` (world poses)."""
        m, d, cm = self.m, self.d, self.cm
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for _ in range(iterations):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            rows, errs = [], []
            for leg, (p, q) in zip(("left", "right"), soles):
                site = cm.sole_site[leg]
                mujoco.mj_jacSite(m, d, jp, jr, site)
                cur = np.zeros(4)
                mujoco.mju_mat2Quat(cur, d.site_xmat[site])
                rows += [jp[:, cm.dof_adr].copy(), jr[:, cm.dof_adr].copy()]
                errs += [np.asarray(p) - d.site_xpos[site],
                         rotation_vector(quat_mul(np.asarray(q), quat_conj(cur)))]
            jac, err = np.vstack(rows), np.concatenate(errs)
            if np.linalg.norm(err) < 1e-12:
                break
            dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-10 * np.eye(12), err)
            d.qpos[cm.qpos_adr] += dq

    def set_targets(self, q_target_rad, qdot_target_rad_s):
        """Servo set points for the next tick: position, with the velocity as
        feed-forward. The drive is the cascade of a drive in cyclic synchronous
        position mode: a P position loop (gain kp/kd) feeding, with the target
        velocity added, a PI velocity loop (kd, ki): tau = kd (v_cmd - qdot) +
        ki * integral(v_cmd - qdot), v_cmd = kp/kd (q_sp - q) + qdot*, i.e.
        MuJoCo's position actuator with ctrl = q_sp + (kd qdot* + ki z)/kp.
        With ``INTERPOLATE`` the position set point moves linearly from the
        previous target to this one over the tick, as such a drive interpolates;
        otherwise it jumps."""
        self._sp_from = self._sp_to if self._sp_to is not None else np.asarray(q_target_rad, float)
        self._sp_to = np.asarray(q_target_rad, dtype=float)
        self._qdot_ff = np.asarray(qdot_target_rad_s, dtype=float)
        self._ff = self._ff_gain * self._qdot_ff
        if not INTERPOLATE:
            self._sp_from = self._sp_to
        self._sp_from_l, self._sp_to_l = self._sp_from.tolist(), self._sp_to.tolist()
        self._qdot_ff_l, self._ff_l = self._qdot_ff.tolist(), self._ff.tolist()

    def step_tick(self, anchor_to, tick_s):
        """Five 1 ms steps; the harness anchor moves linearly from the
        previous planned pelvis pose to ``anchor_to`` over the tick.

        The anchor's interpolation runs in Python floats: the same IEEE
        operations in the same order as the numpy expressions it replaced
        (a + s (b - a), the norm as sqrt(q . q) summed in index order), without
        numpy's per-call cost on 3- and 4-vectors five times a tick."""
        a0 = self._anchor if self._anchor is not None else anchor_to
        v = ((anchor_to.p - a0.p) / tick_s).tolist()
        rel = quat_mul(anchor_to.q, quat_conj(a0.q))
        if rel[0] < 0:
            rel = -rel
        omega = (rotation_vector(rel) / tick_s).tolist()
        dq = (anchor_to.q if np.dot(a0.q, anchor_to.q) >= 0 else -anchor_to.q).tolist()
        p0, p1, q0 = a0.p.tolist(), anchor_to.p.tolist(), a0.q.tolist()
        dp = [p1[i] - p0[i] for i in range(3)]
        dqq = [dq[i] - q0[i] for i in range(4)]
        d, m, harness = self.d, self.m, self.harness
        ctrl = d.ctrl
        for k in range(1, SUBSTEPS + 1):
            s = k / SUBSTEPS
            # Normalised linear interpolation: the planned pelvis turns by
            # milliradians per tick, where it equals slerp to 1e-9.
            q = [q0[i] + s * dqq[i] for i in range(4)]
            norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
            harness.apply(d, [p0[i] + s * dp[i] for i in range(3)], [x / norm for x in q],
                          v, omega)
            if self._sp_to is not None:
                ctrl[self._ctrl_slice] = self._drive_step(s)
            mujoco.mj_step(m, d)
        # mj_step leaves positions, contacts and sensors at the state before its
        # integration: recompute them for the state the tick ends in.
        mujoco.mj_forward(m, d)
        self._anchor = anchor_to
        self.time_s += tick_s

    def _drive_step(self, s):
        """The actuators' ctrl for one physics step at fraction ``s`` of the
        tick: the interpolated set point, the velocity feed-forward and the
        velocity loop's integral, advanced one step (explicit, on the state the
        step starts from). Anti-windup by conditional integration: a joint whose
        drive is at its torque limit in the direction of its velocity error does
        not integrate, as drives do."""
        sp_from, sp_to, ff = self._sp_from_l, self._sp_to_l, self._ff_l
        if self._ki <= 0.0:
            return [sp_from[i] + s * (sp_to[i] - sp_from[i]) + ff[i] for i in range(len(ff))]
        qpos, qvel = self.d.qpos.tolist(), self.d.qvel.tolist()
        qdot_ff, z = self._qdot_ff_l, self._vel_integral
        gain, kd, ki, ki_over_kp = self._pos_gain, self.cm.servo_kd, self._ki, self._ki_over_kp
        limit, dt = model_mod.SERVO_TORQUE_LIMIT_NM, model_mod.TIMESTEP_S
        ctrl = []
        for i, (qa, va) in enumerate(zip(self._qpos_adr, self._dof_adr)):
            sp = sp_from[i] + s * (sp_to[i] - sp_from[i])
            v_err = gain * (sp - qpos[qa]) + qdot_ff[i] - qvel[va]
            torque = kd * v_err + ki * z[i]
            if not (abs(torque) >= limit and torque * v_err > 0.0):
                z[i] = z[i] + v_err * dt
            ctrl.append(sp + ff[i] + z[i] * ki_over_kp)
        return ctrl

    # -- sensors ----------------------------------------------------------
    def _foot_contacts(self):
        """Per foot: does its box touch the floor or an obstacle (a contact
        MuJoCo keeps, dist <= 0)?"""
        d = self.d
        n = d.ncon
        if n == 0:
            return [False, False]
        # A handful of contacts: plain Python beats a dozen small numpy calls.
        touching = [tuple(g) for g, dist in zip(d.contact.geom[:n].tolist(),
                                                 d.contact.dist[:n].tolist()) if dist <= 0.0]
        return [any(g in pair for pair in touching) for g in self._foot_geoms]

    def measure(self):
        """Encoders, IMU, F/T at the soles, foot contact, and the poses logged."""
        d, cm = self.d, self.cm
        sd = d.sensordata
        # MuJoCo's force/torque sensors give what the child (the foot) exerts on
        # its parent (the leg) at the site, site (= foot) axes. Standing, that is
        # the ground's push minus the foot's own weight: what a real ankle F/T
        # reads. The wire's ground-on-foot convention is its negative; the moment
        # moves from the sensor to the sole by the lever arm (foot axes).
        forces = -sd[self._ft_force_idx]
        torques = -sd[self._ft_torque_idx] + _cross_rows(self._ft_minus_sole_foot, forces)
        # The foot's own weight below the sensor is removed (a HAL's static
        # calibration); its inertia in motion stays in, as on the robot.
        r_feet = d.xmat[self._foot_bodies].reshape(2, 3, 3)
        weight_foot = np.einsum("kji,j->ki", r_feet, self._gravity) * self._foot_mass[:, None]
        forces = forces - weight_foot
        torques = torques - _cross_rows(self._com_minus_sole_foot, weight_foot)
        soles = d.site_xpos[self._sole_sites]
        r = d.site_xmat[self._sole_sites]
        quat = sd[self._imu_quat_idx]
        contact = self._foot_contacts()
        return Measurement(
            q_rad=d.qpos[cm.qpos_adr],
            qdot_rad_s=d.qvel[cm.dof_adr],
            world_q_pelvis=quat / np.linalg.norm(quat),
            pelvis_omega_rad_s=sd[self._imu_gyro_idx],
            pelvis_acceleration_m_s2=sd[self._imu_acc_idx],
            sole_force_n=forces,
            sole_torque_n_m=torques,
            foot_contact=contact,
            world_p_pelvis_m=np.array(d.xpos[cm.pelvis_body]),
            world_p_sole_m=np.array(soles),
            world_yaw_sole_rad=np.arctan2(r[:, 3], r[:, 0]),
            servo_torque_n_m=np.array(d.actuator_force[cm.actuator_ids]),
            sole_xmat=r,
        )

    # -- judge ----------------------------------------------------------
    def judge(self):
        """MuJoCo's own collision detection between the judge geoms, on the
        current physics pose: contacts (dist <= 0) and the smallest distances."""
        jm, jd = self.jm, self.jd
        jd.qpos[:] = self.d.qpos
        mujoco.mj_kinematics(jm, jd)
        mujoco.mj_collision(jm, jd)
        result = JudgeResult(min_distance_m=dict.fromkeys(self._judge_keys, float("inf")))
        n = jd.ncon
        if n == 0:
            return result
        dists = jd.contact.dist[:n]
        geoms = jd.contact.geom[:n]
        for (g1, g2), dist in zip(geoms.tolist(), dists.tolist()):
            key = self._pair_key[g1][g2]
            if dist < result.min_distance_m[key]:
                result.min_distance_m[key] = dist
            if dist <= 0.0:
                result.contacts.append((key[0], key[1], self._judge_names[g1],
                                        self._judge_names[g2], self._judge_bodies[g1],
                                        self._judge_bodies[g2], dist))
        return result
