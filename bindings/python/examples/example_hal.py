"""A stand-in HAL in Python that drives ``sidestep control`` over iceoryx2, written
with the installed ``sidestep_hal`` package (``pip install ./bindings/python``).

Each cycle it publishes a ``SensorSnapshotV2`` on ``<prefix>/sensors`` (and
notifies ``<prefix>/sensors_ready``, which ``sidestep control --trigger sensor``
ticks on) whose joint angles are the latest valid ``JointTargetsV1`` taken from
``<prefix>/joint_targets`` (perfect tracking, from the nominal stance). Every
target is checked (``sidestep_hal.check_target``); a refused one is counted and
never applied; fault flags are decoded by name. With ``--read-telemetry`` it also
reads every ``TelemetryV2`` sample in order. No IMU, no foot sensors.

Pacing: ``--period-ms`` (default 5) on the HAL's own clock, or ``--lockstep``:
publish snapshot k, wait for the target computed from k
(``input_sensor_sequence == k``), apply it, repeat (needs ``--trigger sensor`` on
the controller).

It stops after ``--targets N`` applied targets, ``--seconds S``, or on
SIGINT/SIGTERM, then prints a JSON report (``--report FILE`` also writes it).
"""

import argparse
import json
import math
import signal
import sys
import time
from importlib import metadata

import sidestep_hal
from sidestep_hal import channels, monotonic_ns, msgs

# COMAN's leg joints: 6 per leg, left leg first.
JOINT_COUNT = 12

# Nominal stance (config/robots/coman.toml stance_rad), per leg: HipSag, HipLat,
# HipYaw, KneeSag, AnkLat, AnkSag (rad); both legs alike.
STANCE_LEG_RAD = (-0.4363323, 0.0, 0.0, 0.8726646, 0.0, -0.4363323)
STANCE_RAD = STANCE_LEG_RAD * 2


class Hal:
    """The HAL's ports, state and counters."""

    def __init__(self, prefix, read_telemetry=False):
        self.node = sidestep_hal.HalNode(prefix, "sidestep_python_hal")
        self.sensors = self.node.snapshot_publisher(notify=True)
        self.targets = self.node.latest(channels.JOINT_TARGETS)
        self.telemetry = self.node.telemetry() if read_telemetry else None
        # Telemetry samples read, whether their ticks rose strictly, the last tick.
        self.telemetry_counts = {"received": 0, "in_order": True, "last_tick": None,
                                 "fault_names_seen": []}
        self.q_rad = list(STANCE_RAD)
        self.qdot_rad_s = [0.0] * JOINT_COUNT
        self.tracker = {}
        self.counts = {"snapshots_sent": 0, "targets_received": 0,
                       "targets_applied": 0, "targets_refused": 0,
                       "targets_with_nan": 0, "lockstep_timeouts": 0,
                       "targets_for_their_snapshot": 0}
        self.refusals = {}
        self.fault_counts = {}
        # CLOCK_MONOTONIC (ns) of the first and the last applied target.
        self.first_applied_ns = None
        self.last_applied_ns = None

    def apply(self, t, snapshot_sequence):
        """Checks one received target and applies it when valid."""
        self.counts["targets_received"] += 1
        used = list(t.q_target_rad[:JOINT_COUNT]) + list(t.qdot_target_rad_s[:JOINT_COUNT])
        if any(math.isnan(v) for v in used):
            self.counts["targets_with_nan"] += 1
        for name in msgs.fault_names(t.fault_flags):
            self.fault_counts[name] = self.fault_counts.get(name, 0) + 1
        reason = sidestep_hal.check_target(t, self.tracker, JOINT_COUNT)
        if reason is not None:
            self.counts["targets_refused"] += 1
            self.refusals[reason] = self.refusals.get(reason, 0) + 1
            return
        self.counts["targets_applied"] += 1
        now = monotonic_ns()
        if self.first_applied_ns is None:
            self.first_applied_ns = now
        self.last_applied_ns = now
        if t.input_sensor_sequence == snapshot_sequence:
            self.counts["targets_for_their_snapshot"] += 1
        self.q_rad = list(t.q_target_rad[:JOINT_COUNT])
        self.qdot_rad_s = list(t.qdot_target_rad_s[:JOINT_COUNT])

    def read_telemetry(self):
        """Takes every queued telemetry sample, oldest first."""
        if self.telemetry is None:
            return
        c = self.telemetry_counts
        for sample in self.telemetry:
            c["received"] += 1
            if c["last_tick"] is not None and sample.tick <= c["last_tick"]:
                c["in_order"] = False
            c["last_tick"] = sample.tick
            for name in msgs.fault_names(sample.fault_flags):
                if name not in c["fault_names_seen"]:
                    c["fault_names_seen"].append(name)

    def publish_snapshot(self, source_ns):
        """Publishes the current joint state, read at ``source_ns``; returns its sequence."""
        s = msgs.SensorSnapshotV2()
        s.joint_count = JOINT_COUNT
        s.foot_contact[:] = [msgs.CONTACT_UNKNOWN] * 2
        s.imu_valid = 0
        s.world_q_pelvis[:] = msgs.IDENTITY_QUATERNION
        s.q_rad[:JOINT_COUNT] = self.q_rad
        s.qdot_rad_s[:JOINT_COUNT] = self.qdot_rad_s
        self.counts["snapshots_sent"] += 1
        return self.sensors.publish(s, source_ns)

    def report(self, prefix, elapsed_s):
        """The run's JSON-serialisable report."""
        change = max(abs(a - b) for a, b in zip(self.q_rad, STANCE_RAD))
        return {
            "prefix": prefix,
            "elapsed_s": round(elapsed_s, 3),
            # From the first applied target to the last (the controller's start-up excluded).
            "applied_span_s": (None if self.first_applied_ns is None
                               else (self.last_applied_ns - self.first_applied_ns) * 1e-9),
            **self.counts,
            "refusals": self.refusals,
            "fault_names_seen": sorted(self.fault_counts, key=list(msgs.FAULT_FLAGS).index),
            "fault_counts": self.fault_counts,
            "last_q_rad": self.q_rad,
            "stance_rad": list(STANCE_RAD),
            "max_abs_q_change_from_stance_rad": change,
            "telemetry": self.telemetry_counts,
            "modules": {"sidestep_hal": sidestep_hal.__file__, "sidestep_msgs": msgs.__file__},
        }


def install_stop_handler():
    """A one-element list set to the signal number on SIGINT/SIGTERM."""
    stop = [0]

    def handler(signum, _frame):
        stop[0] = signum

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop


def run(args):
    """Runs the HAL loop; returns the report."""
    hal = Hal(args.prefix, args.read_telemetry)
    stop = install_stop_handler()  # after HalNode: iceoryx2's handler is set up by then
    print(f"example_hal: ready on {args.prefix}/{channels.SENSORS.name} and "
          f"{args.prefix}/{channels.JOINT_TARGETS.name}", file=sys.stderr, flush=True)
    period_ns = int(args.period_ms * 1e6)
    start_ns = monotonic_ns()
    end_ns = None if args.seconds is None else start_ns + int(args.seconds * 1e9)
    release_ns = start_ns + period_ns
    done = lambda: (args.targets is not None
                    and hal.counts["targets_applied"] >= args.targets)
    while not stop[0] and not done():
        now = monotonic_ns()
        if end_ns is not None and now >= end_ns:
            break
        hal.read_telemetry()
        if args.lockstep:
            k = hal.publish_snapshot(now)
            t = hal.targets.wait_for(lambda t: t.input_sensor_sequence >= k, args.lockstep_timeout_s)
            if t is None:
                hal.counts["lockstep_timeouts"] += 1
            else:
                hal.apply(t, k)
            continue
        if release_ns > now:
            time.sleep((release_ns - now) * 1e-9)
            if stop[0]:
                break
        wake_ns = monotonic_ns()
        # Late by more than a period: skip the missed releases, keep the phase.
        release_ns += (max(0, (wake_ns - release_ns) // period_ns) + 1) * period_ns
        t = hal.targets.latest()
        if t is not None:
            hal.apply(t, hal.sensors.sequence)
        hal.publish_snapshot(wake_ns)
    hal.read_telemetry()
    report = hal.report(args.prefix, (monotonic_ns() - start_ns) * 1e-9)
    hal.sensors.close()
    hal.targets.close()
    return report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--prefix", required=True, help="service-name prefix, as `sidestep control --prefix`")
    parser.add_argument("--seconds", type=float, default=None, help="stop after this long (default: no limit)")
    parser.add_argument("--targets", type=int, default=None, help="stop after applying this many targets")
    parser.add_argument("--period-ms", type=float, default=5.0, help="snapshot period on the HAL's clock (ms)")
    parser.add_argument("--lockstep", action="store_true", help="wait for the target of each snapshot before the next")
    parser.add_argument("--lockstep-timeout-s", type=float, default=1.0, help="how long to wait for a target in lockstep")
    parser.add_argument("--report", default=None, help="also write the JSON report to this file")
    parser.add_argument("--read-telemetry", action="store_true",
                        help="also read every telemetry sample (counted in the report)")
    args = parser.parse_args(argv)
    version = metadata.version("iceoryx2")
    if version != sidestep_hal.ICEORYX2_VERSION:
        sys.exit(f"example_hal: iceoryx2 {version} installed, the controller uses {sidestep_hal.ICEORYX2_VERSION}")
    if args.seconds is not None and not args.seconds > 0:
        sys.exit("example_hal: --seconds must be > 0")
    if not args.period_ms > 0:
        sys.exit("example_hal: --period-ms must be > 0")
    report = run(args)
    text = json.dumps(report, indent=2)
    print(text)
    if args.report:
        with open(args.report, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
