"""Checks of the fall detector and of the walking metrics' geometry without
any IPC, printed as JSON for ``tests/mujoco_free.rs`` (``python -m
sidestep_hal.physics.falltest --config config/robots/coman.toml --out DIR``):

- the robot standing free (no harness) at the stance for 1 s, servos holding
  it: the detector stays quiet (it must not end a good run);
- the same robot pushed sideways at the pelvis (``PUSH_N`` for ``PUSH_S``, far
  beyond what its 0.09 m wide feet resist): it topples and the detector reports
  the fall (time, tick, reason, pelvis height, tilt);
- that fall goes through the HAL's log into ``hal_summary.json`` (written to a
  scratch directory given by ``--out``), as the HAL writes it;
- the measured ZMP and its margin on wrenches with a known answer: a flat foot's
  centre of pressure, two feet, a foot tilted 10 deg rolling on its toe edge (the
  ZMP is that edge on the floor), a pulling foot left out, the margin of a
  foot's centre (its half width) and of a point beyond its toe (negative).
"""

import argparse
import json
import math
import os

import numpy as np

from . import config as config_mod
from .fall import FallDetector
from .harness import Pose
from .log import HalLog
from .model import ComanModel
from .sim import ComanSim, zmp_on_floor
from .steps import convex_hull, foot_rectangle, signed_distance

#: The push: 300 N for 0.2 s is a 60 N s impulse on a 32 kg robot, 1.9 m/s
#: sideways at the pelvis.
PUSH_N = 300.0
PUSH_S = 0.2


def run(cm, seconds, push_n):
    """Stands free at the stance for ``seconds``, pushed sideways with ``push_n``
    for the first ``PUSH_S``; the detector's fall (or None) and the lowest pelvis."""
    sim = ComanSim(cm, harness=False)
    sim.reset(Pose(np.array([0.0, 0.0, 0.477]), np.array([1.0, 0.0, 0.0, 0.0])),
              np.array(cm.robot.stance_rad))
    # The harness is off: its anchor only has to be a pose.
    anchor = Pose(np.array(sim.d.xpos[cm.pelvis_body]), np.array(sim.d.xquat[cm.pelvis_body]))
    detector = FallDetector()
    zero = [0.0] * len(cm.robot.joints)
    period = cm.robot.period_s
    lowest = float("inf")
    for tick in range(int(round(seconds / period))):
        m = sim.measure()
        lowest = min(lowest, float(m.world_p_pelvis_m[2]))
        if detector.check(tick, sim.time_s, m.world_p_pelvis_m.tolist(),
                          m.world_q_pelvis.tolist()):
            break
        pushing = tick * period < PUSH_S
        sim.d.xfrc_applied[cm.free_body] = [0.0, push_n if pushing else 0.0, 0.0, 0.0, 0.0, 0.0]
        sim.set_targets(cm.robot.stance_rad, zero)
        sim.step_tick(anchor, period)
    return detector, lowest


def _rot_y(a):
    """Row-major rotation about y by ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return [c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c]


def _sole_wrench(rot, sole, point, force):
    """The ground-on-foot wrench in sole axes about the sole of a world force
    ``force`` acting at the world ``point``: (f, tau) = R^T (F, (p - sole) x F)."""
    r = [(p - q) for p, q in zip(point, sole)]
    m = [r[1] * force[2] - r[2] * force[1], r[2] * force[0] - r[0] * force[2],
         r[0] * force[1] - r[1] * force[0]]
    to_sole = lambda v: [sum(rot[3 * i + k] * v[i] for i in range(3)) for k in range(3)]
    return to_sole(force), to_sole(m)


def zmp_checks():
    """ZMP and margin on wrenches with a known answer (see the module doc)."""
    flat = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    one = zmp_on_floor([[0.3, 0.1, 0.0]], [flat], [[0.0, 0.0, 300.0]],
                       [[300.0 * 0.01, -300.0 * 0.05, 0.0]], [True])
    two = zmp_on_floor([[0.0, 0.1, 0.0], [0.2, -0.1, 0.0]], [flat, flat],
                       [[0.0, 0.0, 100.0], [0.0, 0.0, 300.0]], [[0.0] * 3, [0.0] * 3],
                       [True, True])
    # Tilted 10 deg nose down about y, standing on its toe edge (sole x 0.08) at
    # the floor: the sole origin is above the floor behind the toe.
    tilt = math.radians(10.0)
    rot = _rot_y(tilt)
    toe = [0.5, 0.02, 0.0]
    sole = [toe[0] - 0.08 * math.cos(tilt), toe[1], 0.08 * math.sin(tilt)]
    f, tau = _sole_wrench(rot, sole, toe, [0.0, 0.0, 250.0])
    tilted = zmp_on_floor([sole], [rot], [f], [tau], [True])
    pulling = zmp_on_floor([[0.0, 0.0, 0.0], [0.2, 0.0, 0.0]], [flat, flat],
                           [[0.0, 0.0, -5.0], [0.0, 0.0, 100.0]], [[0.0] * 3, [0.0] * 3],
                           [True, True])
    airborne = zmp_on_floor([[0.0, 0.0, 0.0]], [flat], [[0.0, 0.0, 5.0]], [[0.0] * 3],
                            [True])
    hull = convex_hull(foot_rectangle(0.3, 0.1, 0.0))
    return {
        "flat": {"zmp": one[:2], "expected": [0.35, 0.11]},
        "two_feet": {"zmp": two[:2], "expected": [0.15, -0.05]},
        "tilted_on_toe": {"zmp": tilted[:2], "expected": toe[:2]},
        "pulling_foot_left_out": {"zmp": pulling[:2], "expected": [0.2, 0.0]},
        "airborne_is_nan": all(math.isnan(v) for v in airborne[:2]),
        "margin_centre_m": signed_distance(hull, (0.31, 0.1)),
        "margin_beyond_toe_m": signed_distance(hull, (0.3 + 0.08 + 0.01, 0.1)),
    }


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--config", required=True)
    p.add_argument("--scenario", default="cross_legged")
    p.add_argument("--out", required=True, help="scratch directory for hal_summary.json")
    args = p.parse_args(argv)
    robot = config_mod.load_robot(args.config)
    scenario = config_mod.load_scenario(config_mod.resolve_scenario(args.scenario, args.config))
    mesh_dir = os.path.join(os.path.dirname(robot.urdf_path), "meshes", "coman_simple")
    cm = ComanModel(robot, scenario, mesh_dir)
    standing, standing_lowest = run(cm, 1.0, 0.0)
    pushed, pushed_lowest = run(cm, 3.0, PUSH_N)
    log = HalLog(robot.joints)
    log.fall, log.fall_detector = pushed.fall, pushed.settings()
    summary = log.write(args.out, {"scenario": scenario.name, "harness": False}, {})
    with open(os.path.join(args.out, "hal_summary.json"), encoding="utf-8") as f:
        written = json.load(f)
    print(json.dumps({
        "standing": {"fall": standing.fall, "lowest_pelvis_z_m": standing_lowest},
        "pushed": {"push_n": PUSH_N, "push_s": PUSH_S, "fall": pushed.fall,
                   "lowest_pelvis_z_m": pushed_lowest},
        "summary_fall": written.get("fall"),
        "summary_fall_detector": written.get("fall_detector"),
        "summary_ticks": summary["ticks"],
        "zmp": zmp_checks(),
    }))


if __name__ == "__main__":
    main()
