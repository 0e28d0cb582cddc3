"""The MuJoCo HAL: COMAN simulated in MuJoCo, speaking the wire a robot's HAL
speaks (``python -m sidestep_hal.mujoco_hal --prefix P --config config/robots/coman.toml
--scenario X [--lockstep] [--harness]``).

Each 5 ms tick it publishes a ``SensorSnapshotV2`` (encoders, IMU, F/T at the
soles, foot contact) and notifies ``<prefix>/sensors_ready``, applies the newest
``JointTargetsV1`` to the position servos (velocity as feed-forward) and steps
the physics 5 x 1 ms. With ``--harness`` the pelvis hangs in a soft spring-damper
following the planned pelvis pose of the newest ``GaitReferenceV1``; without it
the robot walks free, and the fall detector (``physics/fall.py``: pelvis below
``--fall-min-pelvis-z-m`` or tilted beyond ``--fall-max-tilt-deg``) ends the run
when it falls: ``mujoco_hal: fell at t=... s (reason)`` on stderr, ``fall`` in
``hal_summary.json``, the log written, exit code 0.

Pacing:

- real time (default): an absolute 5 ms schedule on CLOCK_MONOTONIC. Each
  release applies the newest valid target, steps, judges and publishes the new
  state, stamped with the publish moment as its source time.
- ``--lockstep`` (with ``sidestep control --trigger sensor`` and ``sidestep gait
  --lockstep``): publish snapshot k, wait for the target computed from k
  (``input_sensor_sequence == k``) and for the gait's next reference (its
  ``time_s`` one period on, which ``gait --lockstep`` publishes after the
  controller's tick k), step, repeat. Deterministic and faster than real time.
  At start-up the controller may swallow the first snapshots while it connects,
  or answer one before it holds a gait reference (NO_GAIT_REFERENCE): the HAL
  then publishes the same state again, so the run starts identically every time.

It stops at ``--seconds`` of simulated time in both modes (in real time a missed
release is skipped on the wall clock, not in the simulation, so a loaded machine
takes longer but runs the same number of cycles), or on SIGINT/SIGTERM, and writes its log (``physics/log.py``) into ``--out``.
"""

import argparse
import gc
import json
import math
import os
import signal
import sys
import time

import numpy as np

import sidestep_hal
from sidestep_hal import channels, msgs
from sidestep_hal.client import monotonic_ns
from sidestep_hal.physics import config as config_mod
from sidestep_hal.physics import fall as fall_mod
from sidestep_hal.physics import harness as harness_mod
from sidestep_hal.physics.log import HalLog
from sidestep_hal.physics import model as model_mod
from sidestep_hal.physics.model import ComanModel
from sidestep_hal.physics.sim import ComanSim

#: Target faults that mean "the controller was not ready yet" at start-up.
_NOT_READY = msgs.FAULT_FLAGS["NO_GAIT_REFERENCE"] | msgs.FAULT_FLAGS["STALE_SENSOR"]
#: Poll period of the real-time mode's wait for the first gait reference (s).
_POLL_S = 0.00002
#: Lockstep: longest sleep on ``gait_ready`` before the channels are read
#: anyway (s; iceoryx2 rounds it up to the socket timer, about 10 ms). Only a
#: lost notification waits this long.
_EVENT_FALLBACK_S = 0.005


class Stop:
    """Set by SIGINT/SIGTERM (install after the HalNode: iceoryx2 sets its own first)."""

    def __init__(self):
        self.signal = 0
        signal.signal(signal.SIGINT, self._set)
        signal.signal(signal.SIGTERM, self._set)

    def _set(self, signum, _frame):
        self.signal = signum

    def __bool__(self):
        return self.signal != 0


def ref_soles_world(gait, pelvis):
    """Both planned sole poses in the world from a gait reference: [(p, q)]."""
    return [(pelvis.p + harness_mod.quat_rotate(pelvis.q, np.array(gait.pelvis_p_sole_m[leg][:])),
             harness_mod.quat_mul(pelvis.q, np.array(gait.pelvis_q_sole[leg][:])))
            for leg in (0, 1)]


class MujocoHal:
    """Ports, simulation, log and counters of one run."""

    def __init__(self, args):
        self.args = args
        robot = config_mod.load_robot(args.config)
        scenario = config_mod.load_scenario(config_mod.resolve_scenario(args.scenario, args.config))
        mesh_dir = args.mesh_dir or os.path.join(os.path.dirname(robot.urdf_path), "meshes", "coman_simple")
        self.robot, self.scenario = robot, scenario
        self.cm = ComanModel(robot, scenario, mesh_dir, args.servo_kp, args.servo_kd,
                             args.servo_ki)
        self.sim = ComanSim(self.cm, harness=args.harness)
        self.period_s = robot.period_s
        self.n = len(robot.joints)
        self.node = sidestep_hal.HalNode(args.prefix, "sidestep_mujoco_hal")
        self.sensors = self.node.snapshot_publisher(notify=True)
        self.targets = self.node.latest(channels.JOINT_TARGETS)
        self.gait_reader = self.node.latest(channels.GAIT_REF)
        self.obstacles_reader = self.node.latest(channels.OBSTACLES)
        # Lockstep: the gait node notifies gait_ready after each reference and
        # its obstacles, the last link of the cycle (the target is published
        # before it), so every lockstep wait sleeps on it. It was a 20 us sleep
        # poll: each wake-up took CPU from the controller and the gait on a
        # 2-core machine, and sleeping cost up to ~80 us per wait.
        self.gait_ready = (self.node.event_waiter(channels.GAIT_READY) if args.lockstep
                           else None)
        self.log = HalLog(robot.joints)
        self.log.period_s = self.period_s
        # A robot in the harness cannot fall: the detector runs free only.
        self.fall = fall_mod.FallDetector(args.fall_min_pelvis_z_m, args.fall_max_tilt_deg,
                                          enabled=not args.harness)
        self.log.fall_detector = self.fall.settings() if not args.harness else None
        self.tracker = {}
        self.counts = {"snapshots": 0, "targets_applied": 0, "targets_refused": 0,
                       "targets_with_nan": 0, "startup_retries": 0, "lockstep_timeouts": 0,
                       "gait_timeouts": 0, "lockstep_gait_mismatches": 0,
                       "targets_flagged_deadline_miss": 0}
        self.setpoint_q = np.array(robot.stance_rad)
        self.setpoint_qdot = np.zeros(self.n)
        self.gait = None
        self._pelvis_cache = (None, None)
        self.tick_wall_ns = []
        # CLOCK_MONOTONIC of the first lockstep tick's start and the last one's end.
        self.first_tick_ns = None
        self.last_tick_ns = None
        # Per lockstep tick: the HAL's own work (log, servos, physics, judge), ns.
        self.busy_ns = []
        # Per lockstep tick: from the snapshot's publish until the target and the
        # gait's answer are in hand (controller, gait and the wake-ups), ns.
        self.wait_ns = []
        # Per lockstep tick: reading the sensors (before the publish), ns.
        self.measure_ns = []

    # -- wire -------------------------------------------------------------
    def publish(self, meas, source_ns=None):
        s = msgs.SensorSnapshotV2()
        s.joint_count = self.n
        s.q_rad[:self.n] = meas.q_rad.tolist()
        s.qdot_rad_s[:self.n] = meas.qdot_rad_s.tolist()
        s.foot_contact[:] = [msgs.CONTACT_MADE if c else msgs.CONTACT_NONE for c in meas.foot_contact]
        s.imu_valid = 1
        s.world_q_pelvis[:] = meas.world_q_pelvis.tolist()
        s.pelvis_omega_rad_s[:] = meas.pelvis_omega_rad_s.tolist()
        s.pelvis_acceleration_m_s2[:] = meas.pelvis_acceleration_m_s2.tolist()
        s.sole_wrench_valid[:] = [1, 1]
        for i in range(2):
            s.sole_force_n[i][:] = meas.sole_force_n[i].tolist()
            s.sole_torque_n_m[i][:] = meas.sole_torque_n_m[i].tolist()
        self.counts["snapshots"] += 1
        return self.sensors.publish(s, source_ns)

    def accept(self, t):
        """Whether a received target may be applied (counted either way)."""
        used = list(t.q_target_rad[:self.n]) + list(t.qdot_target_rad_s[:self.n])
        if any(math.isnan(v) for v in used):
            self.counts["targets_with_nan"] += 1
        if sidestep_hal.check_target(t, self.tracker, self.n) is not None:
            self.counts["targets_refused"] += 1
            return False
        return True

    def wait(self, reader, accept, timeout_s, stop):
        """The first new sample of ``reader`` that ``accept`` takes, or None after
        ``timeout_s`` (or on stop). Lockstep: sleeps on ``gait_ready`` between
        looks; real time: a short sleep poll."""
        deadline = time.monotonic() + timeout_s
        while not stop:
            sample = reader.latest()
            if sample is not None and accept(sample):
                return sample
            left = deadline - time.monotonic()
            if left <= 0.0:
                return None
            if self.gait_ready is not None:
                self.gait_ready.wait(min(left, _EVENT_FALLBACK_S))
            else:
                time.sleep(_POLL_S)
        return None

    def wait_reference(self, accept, timeout_s, stop):
        """The gait reference ``accept`` takes, once the controller has it too.

        ``gait --lockstep`` publishes each reference, then the obstacles under the
        same header sequence. iceoryx2 hands a sample to its subscribers one after
        another, so this HAL can see reference k+1 while the controller's copy is
        still on its way (the gait node preempted between the two deliveries); a
        snapshot published then ticks the controller on reference k, and two runs
        differ (seen under load: one target in ~700 off by 1e-3 rad). The obstacles
        go out only after the reference reached every subscriber, so waiting for
        them closes the race (their content is the scenario's, the same each tick)."""
        g = self.wait(self.gait_reader, accept, timeout_s, stop)
        if g is None:
            return None
        seq = g.header.sequence
        if self.wait(self.obstacles_reader, lambda o: o.header.sequence >= seq,
                     timeout_s, stop) is None:
            return None
        return g

    def first_gait(self, stop):
        g = self.wait(self.gait_reader, lambda g: True, self.args.startup_timeout_s, stop)
        if g is None:
            raise SystemExit(f"mujoco_hal: no gait reference on {self.args.prefix}/gait_ref "
                             f"within {self.args.startup_timeout_s} s")
        return g

    def reset(self):
        """The robot at the first planned pose: pelvis and both soles where the
        gait reference puts them (the legs solved for it from the stance)."""
        pelvis = harness_mod.planned_pelvis_pose(self.gait)
        self.sim.reset(pelvis, np.array(self.robot.stance_rad), ref_soles_world(self.gait, pelvis))
        self.setpoint_q = np.array(self.sim.d.qpos[self.cm.qpos_adr])

    # -- one tick -----------------------------------------------------------
    def planned_pelvis(self, gait):
        """The planned pelvis pose of a gait sample (each sample is used twice:
        as the next anchor, then as the current reference)."""
        if self._pelvis_cache[0] is not gait:
            self._pelvis_cache = (gait, harness_mod.planned_pelvis_pose(gait))
        return self._pelvis_cache[1]

    def fell(self, tick, meas):
        """True when the state of ``tick`` counts as a fall (said once on stderr)."""
        if not self.fall.check(tick, self.sim.time_s, meas.world_p_pelvis_m.tolist(),
                               meas.world_q_pelvis.tolist()):
            return False
        f = self.fall.fall
        self.log.fall = f
        print(f"mujoco_hal: fell at t={f['time_s']:.3f} s ({f['reason']})", file=sys.stderr,
              flush=True)
        return True

    def record(self, tick, meas, target, gait_now):
        """Logs the state of ``tick`` (and the target computed from it)."""
        pelvis_now = (self._pelvis_cache[1] if self._pelvis_cache[0] is gait_now
                      else harness_mod.planned_pelvis_pose(gait_now))
        self.log.record(tick, self.sim.time_s, gait_now, meas, self.setpoint_q, target,
                        [p for p, _ in ref_soles_world(gait_now, pelvis_now)], pelvis_now,
                        self.sim.harness.force_n, self.judge)

    def step_and_log(self, tick, meas, target, gait_now, gait_next):
        """Logs the state of ``tick`` and steps the physics to the next one."""
        self.record(tick, meas, target, gait_now)
        if target is not None and target.fault_flags & msgs.FAULT_FLAGS["DEADLINE_MISS"]:
            self.counts["targets_flagged_deadline_miss"] += 1
        if target is not None and self.accept(target):
            self.counts["targets_applied"] += 1
            self.setpoint_q = np.array(target.q_target_rad[:self.n])
            self.setpoint_qdot = np.array(target.qdot_target_rad_s[:self.n])
        self.sim.set_targets(self.setpoint_q, self.setpoint_qdot)
        self.sim.step_tick(self.planned_pelvis(gait_next), self.period_s)
        self.judge = self.sim.judge()

    def run_lockstep(self, stop):
        # Python's cyclic collector ran about every 14 ticks here (0.3 ms each,
        # 20 us a tick on average, and a tail for the tick it hits); the loop
        # makes no reference cycles worth collecting, so it is off until the
        # run ends. Meanwhile only reference counting frees, which it did
        # anyway: the numbers do not change.
        gc.disable()
        try:
            self._run_lockstep(stop)
        finally:
            gc.enable()

    def _run_lockstep(self, stop):
        args = self.args
        self.gait = self.first_gait(stop)
        self.reset()
        self.judge = self.sim.judge()
        started = False
        tick = 0
        end_s = args.seconds if args.seconds is not None else math.inf
        while not stop and self.sim.time_s < end_s - 1e-9:
            wall0 = monotonic_ns()
            meas = self.sim.measure()
            measured_ns = monotonic_ns()
            k = self.publish(meas)
            published_ns = monotonic_ns()
            timeout = args.lockstep_timeout_s if started else args.startup_retry_s
            t = self.wait(self.targets, lambda t: t.input_sensor_sequence == k, timeout, stop)
            if t is None:
                self.counts["lockstep_timeouts" if started else "startup_retries"] += 1
                if started and self.counts["lockstep_timeouts"] > args.max_timeouts:
                    raise SystemExit(f"mujoco_hal: {self.counts['lockstep_timeouts']} lockstep "
                                     "timeouts: is `sidestep control --trigger sensor` running?")
                continue
            if not started and t.fault_flags & _NOT_READY:
                # The controller ticked before it held a gait reference: let the
                # gait answer that tick, then offer the same state again.
                published = t.header.publish_timestamp_ns
                self.wait_reference(lambda g: g.header.source_timestamp_ns >= published,
                                    args.startup_retry_s, stop)
                self.counts["startup_retries"] += 1
                continue
            if not started and self.gait_ready is not None:
                self.gait_ready_timeouts_at_start = self.gait_ready.timeouts
            started = True
            # The gait's answer to this tick: its reference one period on.
            g = self.wait_reference(lambda g: g.time_s > self.gait.time_s + 1e-9,
                                    args.lockstep_timeout_s, stop)
            if g is None:
                self.counts["gait_timeouts"] += 1
                if stop:
                    break
                raise SystemExit("mujoco_hal: the gait did not answer within "
                                 f"{args.lockstep_timeout_s} s: is `sidestep gait --lockstep` running?")
            if abs(g.time_s - (self.gait.time_s + self.period_s)) > 1e-6:
                self.counts["lockstep_gait_mismatches"] += 1
            if self.first_tick_ns is None:
                self.first_tick_ns = wall0
            busy0 = monotonic_ns()
            self.wait_ns.append(busy0 - published_ns)
            self.measure_ns.append(measured_ns - wall0)
            if self.fell(tick, meas):
                # The fallen state is logged as the run's last tick, not stepped.
                self.record(tick, meas, t, self.gait)
                break
            self.step_and_log(tick, meas, t, self.gait, g)
            self.busy_ns.append(monotonic_ns() - busy0)
            self.gait = g
            tick += 1
            self.last_tick_ns = monotonic_ns()
            self.tick_wall_ns.append(self.last_tick_ns - wall0)

    def run_realtime(self, stop):
        args = self.args
        self.gait = self.first_gait(stop)
        self.reset()
        self.judge = self.sim.judge()
        period_ns = int(round(self.period_s * 1e9))
        start = monotonic_ns()
        end_s = args.seconds if args.seconds is not None else math.inf
        release = start + period_ns
        tick = 0
        self.missed_releases = 0
        self.publish(self.sim.measure())
        while not stop and self.sim.time_s < end_s - 1e-9:
            now = monotonic_ns()
            if release > now:
                time.sleep((release - now) * 1e-9)
            wake = monotonic_ns()
            late = (wake - release) // period_ns
            if late > 0:
                self.missed_releases += late
            release += (max(0, late) + 1) * period_ns
            meas = self.sim.measure()
            t = self.targets.latest()
            g = self.gait_reader.latest() or self.gait
            if self.fell(tick, meas):
                self.record(tick, meas, t, self.gait)
                break
            self.step_and_log(tick, meas, t, self.gait, g)
            self.gait = g
            tick += 1
            self.publish(self.sim.measure())
            self.tick_wall_ns.append(monotonic_ns() - wake)

    def finish(self, wall_s):
        extra = {
            "scenario": self.scenario.name,
            "mode": "lockstep" if self.args.lockstep else "realtime",
            "harness": bool(self.args.harness),
            "period_s": self.period_s,
            "sim_time_s": self.sim.time_s,
            "model": self.cm.summary(),
            "joints": list(self.robot.joints),
            "counts_sim": {k: self.counts[k] for k in ("targets_refused", "targets_with_nan",
                                                       "lockstep_gait_mismatches")},
        }
        walls = np.array(self.tick_wall_ns, dtype=float) * 1e-3
        busy = np.array(self.busy_ns, dtype=float) * 1e-3
        waits = np.array(self.wait_ns, dtype=float) * 1e-3
        measures = np.array(self.measure_ns, dtype=float) * 1e-3
        span_s = (None if self.first_tick_ns is None
                  else (self.last_tick_ns - self.first_tick_ns) * 1e-9)
        ticks = len(self.tick_wall_ns)
        timing = {
            "wall_s": wall_s,
            "sim_time_s": self.sim.time_s,
            # Lockstep: simulated time over the wall time from the first tick's
            # start to the last tick's end (start-up and writing excluded).
            "lockstep_span_s": span_s,
            "real_time_factor": (ticks * self.period_s / span_s) if span_s else None,
            "tick_wall_us": ({"p50": float(np.percentile(walls, 50)),
                              "p99": float(np.percentile(walls, 99)),
                              "max": float(np.max(walls))} if len(walls) else None),
            "step_log_judge_us": ({"p50": float(np.percentile(busy, 50)),
                                   "p99": float(np.percentile(busy, 99))} if len(busy) else None),
            # Lockstep: publish -> target and reference in hand; the rest of a
            # tick (tick_wall_us minus this) is the HAL's own work.
            "measure_us": ({"p50": float(np.percentile(measures, 50)),
                            "p99": float(np.percentile(measures, 99))} if len(measures) else None),
            "wait_us": ({"p50": float(np.percentile(waits, 50)),
                         "p99": float(np.percentile(waits, 99))} if len(waits) else None),
            "counts": self.counts,
            # Waits on gait_ready: woken by a notification, timed out (before
            # the first target: the controller still connecting).
            "gait_ready": ({"woken": self.gait_ready.woken, "timeouts": self.gait_ready.timeouts,
                            "timeouts_before_start": getattr(self, "gait_ready_timeouts_at_start", 0)}
                           if self.gait_ready is not None else None),
            "missed_releases": getattr(self, "missed_releases", 0),
        }
        return self.log.write(self.args.out, extra, timing)


def parse(argv):
    p = argparse.ArgumentParser(prog="python -m sidestep_hal.mujoco_hal",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--prefix", required=True, help="iceoryx2 service-name prefix")
    p.add_argument("--config", required=True, help="robot config (config/robots/coman.toml)")
    p.add_argument("--scenario", required=True, help="scenario name or file (for its obstacles)")
    p.add_argument("--mesh-dir", default=None,
                   help="leg collision meshes (default: meshes/coman_simple beside the URDF)")
    p.add_argument("--lockstep", action="store_true", help="wait for each target and gait step")
    p.add_argument("--harness", action="store_true",
                   help="hang the pelvis in a spring-damper following the planned pelvis pose")
    p.add_argument("--servo-kp", type=float, default=model_mod.SERVO_KP_NM_RAD,
                   help="servo stiffness (N m/rad); upstream's coman.yaml has 1000")
    p.add_argument("--servo-kd", type=float, default=model_mod.SERVO_KD_NM_S_RAD,
                   help="servo damping (N m s/rad); upstream's coman.yaml has 1")
    p.add_argument("--servo-ki", type=float, default=model_mod.SERVO_KI_NM_RAD,
                   help="integral gain of the servo's velocity loop (N m/rad); 0 = none")
    p.add_argument("--seconds", type=float, default=None,
                   help="stop after this much simulated time (s), in lockstep and real time")
    p.add_argument("--out", default="out/mujoco_hal", help="directory for the log")
    p.add_argument("--lockstep-timeout-s", type=float, default=10.0,
                   help="lockstep: give up waiting for a target or gait step after this long")
    p.add_argument("--startup-retry-s", type=float, default=0.3,
                   help="lockstep: before the first target, offer the state again this often")
    p.add_argument("--startup-timeout-s", type=float, default=30.0,
                   help="wait this long for the first gait reference")
    p.add_argument("--fall-min-pelvis-z-m", type=float, default=fall_mod.MIN_PELVIS_Z_M,
                   help="free runs: fallen when the pelvis is lower than this (m; the stance "
                   "puts it at 0.477 m)")
    p.add_argument("--fall-max-tilt-deg", type=float, default=fall_mod.MAX_TILT_DEG,
                   help="free runs: fallen when the pelvis tilts more than this (deg)")
    p.add_argument("--max-timeouts", type=int, default=3,
                   help="lockstep: stop after this many target timeouts once started")
    return p.parse_args(argv)


def main(argv=None):
    args = parse(argv)
    hal = MujocoHal(args)
    stop = Stop()
    print(f"mujoco_hal: ready on {args.prefix} ({hal.scenario.name}, "
          f"{'lockstep' if args.lockstep else 'real time'}, "
          f"{'harness' if args.harness else 'free'})", file=sys.stderr, flush=True)
    t0 = time.monotonic()
    try:
        (hal.run_lockstep if args.lockstep else hal.run_realtime)(stop)
    finally:
        wall_s = time.monotonic() - t0
        # Said before the log is written (which takes a moment), so whoever
        # started the graph can stop the controller while it still has fresh
        # snapshots.
        print("mujoco_hal: finished", file=sys.stderr, flush=True)
        summary = hal.finish(wall_s)
        hal.sensors.close()
        hal.targets.close()
        hal.gait_reader.close()
        hal.obstacles_reader.close()
        if hal.gait_ready is not None:
            hal.gait_ready.close()
    print(json.dumps({"ticks": summary["ticks"], "sim_time_s": summary["sim_time_s"],
                      "contacts": summary["contacts"],
                      "max_landing_error_m": summary["max_landing_error_m"],
                      "fall": summary["fall"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
