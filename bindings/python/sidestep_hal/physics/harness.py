"""The harness: a soft 6-DoF spring-damper between the pelvis and a gantry that
follows the planned pelvis pose, as labs hang a robot when they first test a
walking controller. The feet carry the weight while the plan and the robot
agree; the spring takes over only when they do not, so a fall is impossible.

The planned pelvis pose comes from the gait reference: it gives the support
sole's world pose and both soles in the pelvis frame, so
``world_T_pelvis = world_T_support_sole * inverse(pelvis_T_support_sole)``.
"""

from dataclasses import dataclass

import mujoco
import numpy as np

#: Translational stiffness (N/m) and damping (N s/m): 5 kN/m holds the 32 kg
#: robot's weight at 63 mm of sag, so while the feet are loaded it is soft;
#: the damping is critical for the whole mass (2 sqrt(k m) ~ 800 N s/m).
K_LINEAR_N_M = 5000.0
D_LINEAR_N_S_M = 800.0
#: Rotational stiffness (N m/rad) and damping (N m s/rad): stiffer, so the pelvis
#: stays level within a few mrad when the stance hip's servo gives under the
#: upper body's weight (at 500 N m/rad the pelvis rolled 23 mrad in single
#: support and the swing foot landed 13 mm off its plan).
K_ANGULAR_NM_RAD = 3000.0
D_ANGULAR_NM_S_RAD = 60.0


@dataclass
class Pose:
    """A world pose: position (m) and unit quaternion [w, x, y, z]."""

    p: np.ndarray
    q: np.ndarray


def quat_mul(a, b):
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(a, float), np.asarray(b, float))
    return out


def quat_conj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def quat_rotate(q, v):
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.asarray(v, float), np.asarray(q, float))
    return out


def rotation_vector(q):
    """The rotation vector (axis * angle, rad) of a unit quaternion."""
    out = np.zeros(3)
    mujoco.mju_quat2Vel(out, np.asarray(q, float), 1.0)
    return out


def slerp(a, b, s):
    """Interpolates two unit quaternions (s in [0, 1])."""
    if np.dot(a, b) < 0:
        b = -np.asarray(b)
    rel = quat_mul(quat_conj(a), b)
    v = rotation_vector(rel) * s
    step = np.zeros(4)
    mujoco.mju_axisAngle2Quat(step, v / (np.linalg.norm(v) or 1.0), np.linalg.norm(v))
    return quat_mul(a, step)


def planned_pelvis_pose(gait):
    """``world_T_pelvis`` from a ``GaitReferenceV1``."""
    leg = int(gait.support_leg)
    w_p_s = np.array(gait.world_p_support_sole_m[:])
    w_q_s = np.array(gait.world_q_support_sole[:])
    p_p_s = np.array(gait.pelvis_p_sole_m[leg][:])
    p_q_s = np.array(gait.pelvis_q_sole[leg][:])
    s_q_p = quat_conj(p_q_s)
    w_q_p = quat_mul(w_q_s, s_q_p)
    w_p_p = w_p_s - quat_rotate(w_q_p, p_p_s)
    return Pose(w_p_p, w_q_p / np.linalg.norm(w_q_p))


class Harness:
    """Applies the spring-damper wrench to the floating base each physics step.

    The free joint's body (``base_link``) is the pelvis frame (the URDF welds
    ``Waist`` to it at the origin) and carries no mass, so its ``xfrc_applied``
    acts at the pelvis origin, where the spring is attached.
    """

    def __init__(self, model, free_body, free_qpos, free_dof, enabled=True):
        if np.any(np.abs(model.body_ipos[free_body]) > 1e-12):
            raise ValueError("the free joint's body must have its inertial frame at its origin")
        self.body = free_body
        self.qpos = free_qpos
        self.dof = free_dof
        self.enabled = enabled
        self.force_n = np.zeros(3)
        self.torque_nm = np.zeros(3)

    def apply(self, data, anchor_p, anchor_q, anchor_velocity_m_s, anchor_omega_rad_s):
        """Sets ``xfrc_applied`` from the anchor pose and twist (world)."""
        if not self.enabled:
            return
        qp, qv = data.qpos, data.qvel
        p = qp[self.qpos:self.qpos + 3]
        q = qp[self.qpos + 3:self.qpos + 7]
        v = qv[self.dof:self.dof + 3]
        # The free joint's angular velocity is in the body frame.
        omega = quat_rotate(q, qv[self.dof + 3:self.dof + 6])
        err = quat_mul(anchor_q, quat_conj(q))
        if err[0] < 0:
            err = -err
        self.force_n = K_LINEAR_N_M * (anchor_p - p) + D_LINEAR_N_S_M * (anchor_velocity_m_s - v)
        self.torque_nm = (K_ANGULAR_NM_RAD * rotation_vector(err)
                          + D_ANGULAR_NM_S_RAD * (anchor_omega_rad_s - omega))
        data.xfrc_applied[self.body, :3] = self.force_n
        data.xfrc_applied[self.body, 3:] = self.torque_nm
