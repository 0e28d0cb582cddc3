"""Checks of the MuJoCo model without any IPC, printed as JSON for
``tests/mujoco_model.rs`` (``python -m sidestep_hal.physics.selftest --config
config/robots/coman.toml``):

- what was built (mass, joints, geoms, which meshes loaded);
- the foot's swept-sphere box as MuJoCo primitives is the same solid: random
  points are inside the parts exactly when they are within the rounding radius
  of the inner box;
- standing 1 s at the stance in the harness: the F/T forces carry the weight
  the harness does not, the accelerometer reads g, the judge sees no contact and
  measures the same leg distances as the controller's kinematics would;
- standing 0.5 s with each tick's target the measured angles (q* = q + qdot* dt
  with qdot* = 0, as the controller integrates): the servos hold the stance, no
  joint creeping towards the load (a servo without integral action loses its
  steady error every tick);
- the harness's vertical rope: slack above the planned height, pulling up only
  below it;
- crossing the legs (a pose the controller would never command) makes the judge
  report leg-leg contacts in both sets: the judge can fail.
"""

import argparse
import json

import mujoco
import numpy as np

from . import config as config_mod
from .harness import Pose, rope_n
from .model import ComanModel, round_box_parts
from .sim import ComanSim


def _inside_parts(parts, p):
    for part in parts:
        if part[0] == "box":
            if np.all(np.abs(p - part[1]) <= part[2] + 1e-12):
                return True
        else:
            a, b, r = part[1], part[2], part[3]
            ab = b - a
            t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
            if np.linalg.norm(p - (a + t * ab)) <= r + 1e-12:
                return True
    return False


def round_box_check(segment, samples=20000, seed=1):
    """Disagreements between the parts and the exact swept-sphere box."""
    c, h, r = np.array(segment.center_m), np.array(segment.half_extents_m), segment.radius_m
    parts = round_box_parts(c, h, r)
    rng = np.random.default_rng(seed)
    pts = c + rng.uniform(-1.0, 1.0, size=(samples, 3)) * (h + r + 0.01)
    wrong = 0
    for p in pts:
        q = np.clip(p, c - h, c + h)
        exact = np.linalg.norm(p - q) <= r
        if exact != _inside_parts(parts, p):
            # Points within 1e-9 m of the surface may go either way.
            if abs(np.linalg.norm(p - q) - r) > 1e-9:
                wrong += 1
    return {"parts": [x[0] for x in parts], "samples": samples, "disagreements": wrong}


def standing(cm, seconds=1.0):
    sim = ComanSim(cm, harness=True)
    sim.reset(Pose(np.array([0.0, 0.0, 0.477]), np.array([1.0, 0.0, 0.0, 0.0])),
              np.array(cm.robot.stance_rad))
    anchor = Pose(np.array(sim.d.xpos[cm.pelvis_body]), np.array(sim.d.xquat[cm.pelvis_body]))
    worst_judge = float("inf")
    contacts = 0
    for _ in range(int(round(seconds / cm.robot.period_s))):
        sim.set_targets(cm.robot.stance_rad, [0.0] * len(cm.robot.joints))
        sim.step_tick(anchor, cm.robot.period_s)
        j = sim.judge()
        contacts += len(j.contacts)
        worst_judge = min(worst_judge, j.min_distance_m[("capsule", "leg_leg")])
    m = sim.measure()
    weight_n = cm.total_mass_kg * 9.81
    return {
        "sole_force_z_n": [float(m.sole_force_n[i][2]) for i in range(2)],
        "harness_force_z_n": float(sim.harness.force_n[2]),
        "weight_n": weight_n,
        "accelerometer_m_s2": m.pelvis_acceleration_m_s2.tolist(),
        "foot_contact": m.foot_contact,
        "judge_contacts": contacts,
        "judge_min_capsule_leg_leg_m": worst_judge,
        "joint_error_rad": float(np.max(np.abs(m.q_rad - np.array(cm.robot.stance_rad)))),
    }


def held_from_measured(cm, seconds=0.5):
    """Standing, each tick's target the measured angles: the largest joint drift
    (rad) from the settled stance."""
    sim = ComanSim(cm, harness=True)
    sim.reset(Pose(np.array([0.0, 0.0, 0.477]), np.array([1.0, 0.0, 0.0, 0.0])),
              np.array(cm.robot.stance_rad))
    anchor = Pose(np.array(sim.d.xpos[cm.pelvis_body]), np.array(sim.d.xquat[cm.pelvis_body]))
    zero = [0.0] * len(cm.robot.joints)
    for _ in range(40):  # settle on the stance first (0.2 s)
        sim.set_targets(cm.robot.stance_rad, zero)
        sim.step_tick(anchor, cm.robot.period_s)
    q0 = np.array(sim.measure().q_rad)
    for _ in range(int(round(seconds / cm.robot.period_s))):
        sim.set_targets(np.array(sim.measure().q_rad), zero)
        sim.step_tick(anchor, cm.robot.period_s)
    drift = np.abs(np.array(sim.measure().q_rad) - q0)
    return {"max_drift_rad": float(np.max(drift)),
            "worst_joint": cm.robot.joints[int(np.argmax(drift))]}


def rope():
    """The harness's vertical force above, at and below the planned height."""
    return {"above_n": rope_n(-0.01, 0.0), "above_rising_n": rope_n(-0.01, -0.3),
            "below_n": rope_n(0.01, 0.0), "below_rising_n": rope_n(0.01, -1.0)}


def crossed(cm):
    """The left foot swung across the right one: both judge sets must see it."""
    sim = ComanSim(cm, harness=True)
    q = np.array(cm.robot.stance_rad)
    names = list(cm.robot.joints)
    q[names.index("LHipLat")] = -0.35
    q[names.index("LAnkLat")] = 0.35
    sim.reset(Pose(np.array([0.0, 0.0, 0.6]), np.array([1.0, 0.0, 0.0, 0.0])), q)
    mujoco.mj_forward(sim.m, sim.d)
    j = sim.judge()
    per_set = {}
    for c in j.contacts:
        per_set.setdefault(c[0], []).append([c[4], c[5], c[6]])
    return {"contacts": per_set}


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--config", required=True)
    p.add_argument("--scenario", default="obstacle_avoidance")
    p.add_argument("--mesh-dir", default=None)
    args = p.parse_args(argv)
    robot = config_mod.load_robot(args.config)
    scenario = config_mod.load_scenario(config_mod.resolve_scenario(args.scenario, args.config))
    import os
    mesh_dir = args.mesh_dir or os.path.join(os.path.dirname(robot.urdf_path), "meshes", "coman_simple")
    cm = ComanModel(robot, scenario, mesh_dir)
    feet = [s for s in robot.segments if s.kind == "round_box"]
    out = {
        "model": cm.summary(),
        "round_box": [round_box_check(s) for s in feet],
        "standing": standing(cm),
        "held_from_measured": held_from_measured(cm),
        "rope": rope(),
        "crossed": crossed(cm),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
