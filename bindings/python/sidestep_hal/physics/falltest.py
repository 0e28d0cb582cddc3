"""Checks of the fall detector without any IPC, printed as JSON for
``tests/mujoco_free.rs`` (``python -m sidestep_hal.physics.falltest --config
config/coman.toml``):

- the robot standing free (no harness) at the stance for 1 s, servos holding
  it: the detector stays quiet (it must not end a good run);
- the same robot pushed sideways at the pelvis (``PUSH_N`` for ``PUSH_S``, far
  beyond what its 0.09 m wide feet resist): it topples and the detector reports
  the fall (time, tick, reason, pelvis height, tilt);
- that fall goes through the HAL's log into ``hal_summary.json`` (written to a
  scratch directory given by ``--out``), as the HAL writes it.
"""

import argparse
import json
import os

import numpy as np

from . import config as config_mod
from .fall import FallDetector
from .harness import Pose
from .log import HalLog
from .model import ComanModel
from .sim import ComanSim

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


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--config", required=True)
    p.add_argument("--scenario", default="cross_legged")
    p.add_argument("--out", required=True, help="scratch directory for hal_summary.json")
    args = p.parse_args(argv)
    robot = config_mod.load_robot(args.config)
    scenario = config_mod.load_scenario(config_mod.resolve_scenario(args.scenario, args.config))
    mesh_dir = os.path.join(os.path.dirname(robot.path), "meshes", "coman_simple")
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
    }))


if __name__ == "__main__":
    main()
