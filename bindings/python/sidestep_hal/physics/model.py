"""COMAN in MuJoCo, built from ``config/coman.urdf`` and ``config/robots/coman.toml``.

Two compiled models share one body tree:

- the **physics** model: every link's inertia from the URDF, the waist and arm
  joints locked at home (the URDF zero posture), a free joint on the pelvis, the
  floor, the paper's 0.14 x 0.09 m foot boxes standing on it (and touching each
  other), the obstacles touching the legs through the controller's volumes,
  1 kHz physics, joint damping and armature, a position servo per leg joint, an
  IMU and an F/T sensor per ankle;
- the **judge** model: the same bodies with only the judge geoms enabled: the
  controller's volumes (capsules; the foot's swept-sphere box as one box plus
  four edge capsules, which is exactly the same solid) and, separately, the URDF's
  simplified leg meshes and foot collision boxes. It runs MuJoCo's own collision
  detection on the physics model's poses and never pushes anything. Leg volumes
  do not push each other (a run without avoidance shows how deep the legs would
  go, as the kinematic runs do); the feet's boxes do.

Numbers and where they come from are the module constants below.
"""

import math
import os
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

#: Physics step (s): 1 kHz, 5 substeps per 5 ms control tick.
TIMESTEP_S = 0.001
#: Position-servo gains per leg joint (N m/rad, N m s/rad), with the target
#: velocity as feed-forward. Upstream's ``coman_config/coman.yaml`` gives p 1000,
#: d 1 for every joint (gains of the robot's own motor boards, whose inner loops
#: MuJoCo does not have). With those the simulated legs sag under load and lag
#: the 200 Hz targets, and the controller, which integrates its target from the
#: measured q (q* = q + qdot* dt, with K_cart dt = 0.25), amplifies a steady servo
#: error 4x. Measured on cross_legged in lockstep (4.5 s, controller's minimum
#: distance / worst landing error): p 1000 d 1: -10.7 mm / 14.9 mm; p 1000 d 30:
#: 5.4 / 3.6 mm; p 1000 d 80: 7.8 / 3.2 mm; p 3000 d 100: 8.4 / 3.4 mm; p 10000
#: d 1: 1.9 / 6.5 mm. The HAL uses p 3000, d 100 (``--servo-kp``, ``--servo-kd``).
SERVO_KP_NM_RAD = 3000.0
SERVO_KD_NM_S_RAD = 100.0
#: Integral gain of the servo's velocity loop (N m/rad: torque per radian of
#: integrated velocity error). A drive in cyclic synchronous position mode runs
#: a P position loop into a PI velocity loop (CiA 402 drives; e.g. Moog DS2110,
#: Synapticon SOMANET manuals): the integral takes a steady load, so the joint
#: holds its set point without a steady error. Without it the stance leg sagged
#: under the body's weight (knee 0.8 mrad, hip roll 0.7 mrad behind the set
#: point), and because the controller integrates its target from the *measured*
#: angles (q* = q + qdot* dt) that sag came back every tick as an uncommanded
#: motion towards the load: 0.19 mm per tick on the foot-bar pair, which the
#: velocity damper can only balance 1.5 mm inside d_s (its rate xi (d_s - d) /
#: (d_i - d_s) equals 0.19 mm / 5 ms at d = 8.48 mm; overstepping sat at 8.45 mm).
#: 3000 puts the integral's corner ki/kd = 30 rad/s at the position loop's
#: kp/kd. Overstepping, controller's minimum: ki 1000 / 3000 / 10000: 8.92 /
#: 9.12 / 8.48 mm (ki 0: 7.82, all with the rope harness).
SERVO_KI_NM_RAD = 3000.0
#: Upstream's gains, for comparison runs.
UPSTREAM_KP_NM_RAD = 1000.0
UPSTREAM_KD_NM_S_RAD = 1.0
#: Servo torque limit (N m): the URDF's ``effort`` (marked fake upstream).
SERVO_TORQUE_LIMIT_NM = 50.0
#: Joint viscous damping (N m s/rad): the URDF's ``<dynamics damping="3.0">``
#: (imported by MuJoCo as it is).
JOINT_DAMPING_NM_S_RAD = 3.0
#: Reflected rotor inertia per leg joint (kg m^2). COMAN's is not published with
#: the model; 0.01 is a typical value for a 100:1 harmonic drive of this size.
JOINT_ARMATURE_KG_M2 = 0.01
#: The paper's foot for ground contact: 0.14 x 0.09 m, x from -0.06 to 0.08 m
#: about the ankle axis, its bottom at the sole; 0.02 m thick.
FOOT_BOX_X_M = (-0.06, 0.08)
FOOT_BOX_HALF_Y_M = 0.045
FOOT_BOX_THICKNESS_M = 0.02
#: Foot-floor friction (sliding, torsional, rolling).
FOOT_FRICTION = (1.0, 0.005, 0.0001)
#: The judge reports pairs closer than this (m) with their distance, so the
#: smallest MuJoCo-measured distance is known too (capsules: d_s + 20 mm;
#: meshes: 10 mm, as mesh distances are costly); dist <= 0 is a contact.
JUDGE_MARGIN_M = 0.03
MESH_JUDGE_MARGIN_M = 0.01
#: Joints locked at home: the waist and both arms (legs only are controlled).
LOCKED_JOINT_PREFIXES = ("Waist", "RSh", "LSh", "RElb", "LElb", "RFore", "LFore", "RWr", "LWr")
#: The URDF's simplified collision meshes of the paper's leg segments
#: (Leg1+Leg2 thigh, Leg3 calf, Leg4 ankle), shipped in config/meshes/coman_simple.
#: The foot has no mesh (the URDF's is a 0.20 x 0.10 m box, not the paper's
#: foot): the mesh set keeps the config's foot volume.
MESH_LINKS = ("RThighUpLeg", "RThighLowLeg", "RLowLeg", "RFootmot",
              "LThighUpLeg", "LThighLowLeg", "LLowLeg", "LFootmot")

# Collision bits. Physics: bit 0 floor and foot boxes, bit 1 obstacles and the
# capsule set's leg volumes (see _split_collision_masks). Judge: the
# capsule set's left leg, right leg and obstacles on bits 1..3, the mesh set's on
# bits 4..6: each leg meets the other leg and the obstacles of its own set only.
_PHYS, _PHYS_OBSTACLE = 1, 2
_CAP_L, _CAP_R, _CAP_OBS = 2, 4, 8
_MESH_L, _MESH_R, _MESH_OBS = 16, 32, 64
JUDGE_SETS = ("capsule", "mesh")


def _leg_of_link(link):
    return "left" if link.startswith("L") else "right"


def prepare_urdf(urdf_path, mesh_dir):
    """The URDF as MuJoCo loads it: visuals dropped, collision geometry kept only
    for the leg meshes and foot boxes (mesh files looked up in ``mesh_dir``),
    the waist and arm joints fixed, the compiler options of DESIGN.md."""
    tree = ET.parse(urdf_path)
    robot = tree.getroot()
    for link in robot.findall("link"):
        for v in link.findall("visual"):
            link.remove(v)
        for c in link.findall("collision"):
            name = link.get("name")
            mesh = c.find("geometry/mesh")
            if name in MESH_LINKS and mesh is not None:
                mesh.set("filename", os.path.basename(mesh.get("filename")))
            else:
                link.remove(c)
    for joint in robot.findall("joint"):
        if joint.get("name", "").startswith(LOCKED_JOINT_PREFIXES):
            joint.set("type", "fixed")
    extension = ET.Element("mujoco")
    ET.SubElement(extension, "compiler", balanceinertia="true", fusestatic="false",
                  discardvisual="false", meshdir=os.path.abspath(mesh_dir), strippath="false")
    robot.insert(0, extension)
    return ET.tostring(robot, encoding="unicode")


def _quat_to_mat(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def round_box_parts(center, half, r):
    """A swept-sphere box (box ``half`` inflated by ``r``) as MuJoCo primitives:
    three slab boxes and the twelve edge capsules; slabs or edges of zero size are
    left out (they lie inside the rest). Returns [("box", pos, half) |
    ("capsule", a, b, r)]."""
    c = np.asarray(center, dtype=float)
    h = np.asarray(half, dtype=float)
    parts = []
    for axis in range(3):
        size = h.copy()
        size[axis] += r
        if np.all(size > 1e-12):
            parts.append(("box", c, size))
    corners = [np.array([sx, sy, sz]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    edges = set()
    for i, a in enumerate(corners):
        for j, b in enumerate(corners):
            if j > i and np.sum(a != b) == 1:
                pa, pb = tuple(c + a * h), tuple(c + b * h)
                if np.linalg.norm(np.subtract(pa, pb)) > 1e-12:
                    edges.add((min(pa, pb), max(pa, pb)))
    for pa, pb in sorted(edges):
        parts.append(("capsule", np.array(pa), np.array(pb), r))
    return parts


class ComanModel:
    """Both compiled models and the indices the HAL reads."""

    def __init__(self, robot, scenario, mesh_dir, servo_kp=SERVO_KP_NM_RAD,
                 servo_kd=SERVO_KD_NM_S_RAD, servo_ki=SERVO_KI_NM_RAD):
        self.servo_kp, self.servo_kd = float(servo_kp), float(servo_kd)
        self.servo_ki = float(servo_ki)
        self.robot = robot
        self.scenario = scenario
        self.mesh_dir = mesh_dir
        spec = mujoco.MjSpec.from_string(prepare_urdf(robot.urdf_path, mesh_dir))
        self.mesh_geoms = self._label_urdf_geoms(spec)
        frames = self._frames(spec)
        self._add_world(spec)
        self._add_feet(spec, frames)
        self._add_capsule_judges(spec)
        self._add_obstacles(spec)
        self._add_sensors(spec, frames)
        self._add_servos(spec)
        self.spec = spec
        # Fuse the bodies welded together (locked arms and waist, the URDF's fixed
        # frames) into one body each: 68 bodies become 14, the physics is the same
        # and a step is cheaper. Their frames were read above, unfused.
        spec.compiler.fusestatic = True
        self.physics = spec.compile()
        self.judge = spec.compile()
        self._split_collision_masks()
        self._index()

    # -- building ---------------------------------------------------------
    def _label_urdf_geoms(self, spec):
        """Names the imported URDF collision geoms and returns them per leg."""
        out = []
        for body in spec.bodies:
            for k, g in enumerate(body.geoms):
                link = body.name
                if link in MESH_LINKS:
                    g.name = f"judge:mesh:{_leg_of_link(link)}:{link}:mesh{k}"
                    g.margin = MESH_JUDGE_MARGIN_M
                    g.density = 0.0
                    g.mass = 0.0
                    out.append(g.name)
        return out

    def _frames(self, spec):
        """Fixed frames of the URDF, read from a first compile at q = 0: the sole
        and the F/T sensor in the foot frame, the IMU in the pelvis frame."""
        m = spec.compile()
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)

        def rel(parent, child):
            pi, ci = m.body(parent).id, m.body(child).id
            rp = d.xmat[pi].reshape(3, 3)
            return rp.T @ (d.xpos[ci] - d.xpos[pi])

        return {
            "sole_in_foot": {leg: rel(foot, sole) for leg, foot, sole in
                             (("left", "LFoot", "l_sole"), ("right", "RFoot", "r_sole"))},
            "ft_in_foot": {leg: rel(foot, ft) for leg, foot, ft in
                           (("left", "LFoot", "l_leg_ft"), ("right", "RFoot", "r_leg_ft"))},
            "imu_in_pelvis": rel("Waist", "imu_link"),
        }

    def _add_world(self, spec):
        spec.option.timestep = TIMESTEP_S
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        floor = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                        size=[5.0, 5.0, 0.1])
        floor.contype, floor.conaffinity = _PHYS, _PHYS
        floor.friction = FOOT_FRICTION
        for j in spec.joints:
            if j.type == mujoco.mjtJoint.mjJNT_HINGE:
                j.armature = JOINT_ARMATURE_KG_M2
                # MuJoCo 4 stores damping as a polynomial [linear, ., .].
                j.damping = [JOINT_DAMPING_NM_S_RAD, 0.0, 0.0]

    def _add_feet(self, spec, frames):
        self.foot_geoms = {}
        for leg, foot in (("left", "LFoot"), ("right", "RFoot")):
            sole = frames["sole_in_foot"][leg]
            x0, x1 = FOOT_BOX_X_M
            g = spec.body(foot).add_geom(
                name=f"foot_box:{leg}", type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[(x1 - x0) / 2, FOOT_BOX_HALF_Y_M, FOOT_BOX_THICKNESS_M / 2],
                pos=[sole[0] + (x0 + x1) / 2, sole[1], sole[2] + FOOT_BOX_THICKNESS_M / 2])
            g.contype, g.conaffinity = _PHYS, _PHYS
            g.friction = FOOT_FRICTION
            g.density, g.mass = 0.0, 0.0
            g.condim = 3
            self.foot_geoms[leg] = g.name
            spec.body(foot).add_site(name=f"sole:{leg}", pos=list(sole))

    def _add_capsule_judges(self, spec):
        self.capsule_geoms = []
        jobs = [("capsule", s) for s in self.robot.segments]
        jobs += [("mesh", s) for s in self.robot.segments if s.part == "foot"]
        for judge_set, s in jobs:
            body = spec.body(s.link)
            if s.kind == "capsule":
                parts = [("capsule", np.array(s.a_m), np.array(s.b_m), s.radius_m)]
            else:
                parts = round_box_parts(s.center_m, s.half_extents_m, s.radius_m)
            for k, p in enumerate(parts):
                name = f"judge:{judge_set}:{s.leg}:{s.name}:{p[0]}{k}"
                if p[0] == "capsule":
                    a, b = p[1], p[2]
                    if np.linalg.norm(b - a) < 1e-9:
                        g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                          size=[p[3], 0, 0], pos=list(a))
                    else:
                        g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                                          size=[p[3], 0, 0], fromto=list(a) + list(b))
                else:
                    g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                                      size=list(p[2]), pos=list(p[1]))
                g.density, g.mass = 0.0, 0.0
                g.margin = JUDGE_MARGIN_M if judge_set == "capsule" else MESH_JUDGE_MARGIN_M
                g.group = 3
                (self.capsule_geoms if judge_set == "capsule" else self.mesh_geoms).append(name)

    def _add_obstacles(self, spec):
        self.obstacle_geoms = []
        for o in self.scenario.obstacles:
            for role in ("physics", "judge"):
                g = spec.worldbody.add_geom(
                    name=f"obstacle:{role}:{o.name}", type=mujoco.mjtGeom.mjGEOM_BOX,
                    size=[v / 2 for v in o.size_m], pos=list(o.center_m), quat=list(o.quat_wxyz))
                # A pair's margin is the larger of the two: the leg geoms' own.
                g.margin = 0.0
                g.friction = FOOT_FRICTION
                if role == "judge":
                    self.obstacle_geoms.append(g.name)

    def _add_sensors(self, spec, frames):
        waist = spec.body("Waist")
        waist.add_site(name="imu", pos=list(frames["imu_in_pelvis"]))
        for typ, name in ((mujoco.mjtSensor.mjSENS_FRAMEQUAT, "imu_quat"),
                          (mujoco.mjtSensor.mjSENS_GYRO, "imu_gyro"),
                          (mujoco.mjtSensor.mjSENS_ACCELEROMETER, "imu_acc")):
            spec.add_sensor(name=name, type=typ, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")
        for leg, foot in (("left", "LFoot"), ("right", "RFoot")):
            spec.body(foot).add_site(name=f"ft:{leg}", pos=list(frames["ft_in_foot"][leg]))
            for typ, kind in ((mujoco.mjtSensor.mjSENS_FORCE, "force"),
                              (mujoco.mjtSensor.mjSENS_TORQUE, "torque")):
                spec.add_sensor(name=f"ft_{kind}:{leg}", type=typ,
                                objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"ft:{leg}")

    def _add_servos(self, spec):
        for j in self.robot.joints:
            a = spec.add_actuator(name=f"servo:{j}", target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.set_to_position(kp=self.servo_kp, kv=self.servo_kd)
            a.forcelimited = True
            a.forcerange = [-SERVO_TORQUE_LIMIT_NM, SERVO_TORQUE_LIMIT_NM]

    def _split_collision_masks(self):
        """Physics: the foot boxes touch the floor and each other (bit 0); the
        obstacles touch the capsule set's leg volumes (bit 1), so a leg meets an
        obstacle with exactly the volume the controller keeps clear (a sharp foot
        box would catch the bar first); leg volumes never push each other.
        Judge: only the judge geoms, each leg against the other leg and the
        obstacles of its own set, with their reporting margins."""
        for model, role in ((self.physics, "physics"), (self.judge, "judge")):
            for gid in range(model.ngeom):
                name = model.geom(gid).name
                contype, conaffinity = 0, 0
                if role == "physics":
                    if name == "floor" or name.startswith("foot_box:"):
                        contype, conaffinity = _PHYS, _PHYS
                    elif name.startswith("obstacle:physics:"):
                        contype, conaffinity = _PHYS_OBSTACLE, _PHYS_OBSTACLE
                    elif name.startswith("judge:capsule:"):
                        contype = _PHYS_OBSTACLE
                    # Only the judge reports near pairs; physics contacts start at 0.
                    model.geom_margin[gid] = 0.0
                else:
                    if name.startswith("judge:capsule:left"):
                        contype, conaffinity = _CAP_L, _CAP_R | _CAP_OBS
                    elif name.startswith("judge:capsule:right"):
                        contype, conaffinity = _CAP_R, _CAP_L | _CAP_OBS
                    elif name.startswith("judge:mesh:left"):
                        contype, conaffinity = _MESH_L, _MESH_R | _MESH_OBS
                    elif name.startswith("judge:mesh:right"):
                        contype, conaffinity = _MESH_R, _MESH_L | _MESH_OBS
                    elif name.startswith("obstacle:judge:"):
                        contype, conaffinity = _CAP_OBS | _MESH_OBS, 0
                model.geom_contype[gid] = contype
                model.geom_conaffinity[gid] = conaffinity

    # -- indices ------------------------------------------------------------
    def _index(self):
        m = self.physics
        self.qpos_adr = np.array([m.jnt_qposadr[m.joint(j).id] for j in self.robot.joints])
        self.dof_adr = np.array([m.jnt_dofadr[m.joint(j).id] for j in self.robot.joints])
        self.actuator_ids = np.array([m.actuator(f"servo:{j}").id for j in self.robot.joints])
        free = [i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise ValueError(f"expected one free joint, found {len(free)}")
        self.free_qpos = m.jnt_qposadr[free[0]]
        self.free_dof = m.jnt_dofadr[free[0]]
        self.free_body = m.jnt_bodyid[free[0]]
        # The pelvis (Waist) is welded to the free joint's body at its origin and
        # fused into it.
        self.pelvis_body = self.free_body
        self.foot_body = {leg: m.body(b).id for leg, b in (("left", "LFoot"), ("right", "RFoot"))}
        self.sole_site = {leg: m.site(f"sole:{leg}").id for leg in ("left", "right")}
        self.ft_site = {leg: m.site(f"ft:{leg}").id for leg in ("left", "right")}
        self.foot_geom_id = {leg: m.geom(n).id for leg, n in self.foot_geoms.items()}
        self.floor_geom = m.geom("floor").id

        def sensor_slice(name):
            s = m.sensor(name)
            return slice(s.adr[0], s.adr[0] + s.dim[0])

        self.sensor = {n: sensor_slice(n) for n in
                       ("imu_quat", "imu_gyro", "imu_acc", "ft_force:left", "ft_torque:left",
                        "ft_force:right", "ft_torque:right")}
        self.total_mass_kg = float(np.sum(m.body_mass))

    def summary(self):
        """What was built (for the log's header)."""
        m = self.physics
        return {
            "nq": int(m.nq), "nv": int(m.nv), "nbody": int(m.nbody), "ngeom": int(m.ngeom),
            "total_mass_kg": self.total_mass_kg,
            "timestep_s": float(m.opt.timestep),
            "servo_kp_nm_rad": self.servo_kp, "servo_kd_nm_s_rad": self.servo_kd,
            "servo_ki_nm_rad": self.servo_ki,
            "servo_torque_limit_nm": SERVO_TORQUE_LIMIT_NM,
            "joint_damping_nm_s_rad": JOINT_DAMPING_NM_S_RAD,
            "joint_armature_kg_m2": JOINT_ARMATURE_KG_M2,
            "foot_box_m": [FOOT_BOX_X_M[1] - FOOT_BOX_X_M[0], 2 * FOOT_BOX_HALF_Y_M,
                           FOOT_BOX_THICKNESS_M],
            "judge_geoms": {"capsule": len(self.capsule_geoms), "mesh": len(self.mesh_geoms),
                            "obstacle": len(self.obstacle_geoms)},
            "mesh_geoms": list(self.mesh_geoms),
            "obstacles": [o.name for o in self.scenario.obstacles],
        }
