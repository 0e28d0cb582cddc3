"""A stand-in HAL in Python that drives ``sidestep control`` over iceoryx2.

What it does, every 5 ms (like ``sidestep fake-hw``, src/service/fake_hw.rs):
publishes a ``SensorSnapshotV1`` on ``<prefix>/sensors`` whose joint angles are
the latest valid ``JointTargetsV1`` it took from ``<prefix>/joint_targets``
(perfect tracking; it starts at the nominal stance). Every target it receives is
checked: format version, strictly increasing sequence per publisher epoch,
``joint_count == 12``, every used angle and velocity finite; its fault flags
are decoded with ``sidestep_msgs.fault_names``. A target that fails a check is
counted and never applied. It has no IMU and no foot sensors: ``imu_valid`` 0,
contact ``CONTACT_UNKNOWN``.

What it must never do: block the loop on anything but the period sleep, apply a
target it refused, or publish a sample whose header breaks the contract
(version, increasing sequence, ``publish >= source`` timestamps).

Usage::

    .venv/bin/python bindings/python/example_hal.py --prefix P [--seconds S] [--report FILE]

It runs until ``--seconds`` have passed or SIGINT/SIGTERM, then prints a JSON
report (and writes it to ``--report``): snapshots sent, targets received /
applied / refused (``targets_with_nan`` must be 0), the distinct fault names
seen, the last joint angles. Needs the iceoryx2 Python package of the
controller's version (``pip install iceoryx2==0.9.3``).
"""

import argparse
import ctypes
import json
import math
import os
import signal
import sys
import time
from importlib import metadata

import iceoryx2 as iox2

import sidestep_msgs as msgs

# The iceoryx2 version the Rust crate is built with; other versions refuse each other.
ICEORYX2_VERSION = "0.9.3"

# Tick period of the robot (config/coman.toml robot.period_s), ns.
PERIOD_NS = 5_000_000

# COMAN's leg joints: 6 per leg, left leg first.
JOINT_COUNT = 12

# Nominal stance (config/coman.toml stance_rad), per leg: HipSag, HipLat,
# HipYaw, KneeSag, AnkLat, AnkSag (rad); both legs alike.
STANCE_LEG_RAD = (-0.4363323, 0.0, 0.0, 0.8726646, 0.0, -0.4363323)
STANCE_RAD = STANCE_LEG_RAD * 2

# Service settings of the two channels used here, exactly as src/ipc/channel.rs.
# Every opener of a service must ask for the same settings as the Rust side
# (src/ipc/node.rs open_service), or iceoryx2 refuses the open.
SENSORS = {"name": "sensors", "max_publishers": 1, "max_subscribers": 8,
           "queue_depth": 1}
JOINT_TARGETS = {"name": "joint_targets", "max_publishers": 1,
                 "max_subscribers": 8, "queue_depth": 1}

# How long start-up cleanup waits for a dead node another process is cleaning.
CLEANUP_WAIT = iox2.Duration.from_millis(500)


def monotonic_ns():
    """CLOCK_MONOTONIC now (ns), the clock of every header timestamp."""
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def fresh_publisher_epoch():
    """A random non-zero publisher epoch, new at every start."""
    return int.from_bytes(os.urandom(8), "little") or 1


def open_service(node, prefix, channel, payload_type):
    """Opens or creates ``<prefix>/<channel>`` with the Rust side's settings."""
    name = iox2.ServiceName.new(f"{prefix}/{channel['name']}")
    return (node.service_builder(name)
            .publish_subscribe(payload_type)
            .subscriber_max_buffer_size(max(channel["queue_depth"], 1))
            .history_size(0)
            .enable_safe_overflow(True)
            .max_publishers(channel["max_publishers"])
            .max_subscribers(channel["max_subscribers"])
            .open_or_create())


def check_target(t, tracker):
    """Reason a received target is refused, or None when it is valid.

    ``tracker`` holds the (epoch, sequence) of the last accepted target and is
    updated on acceptance.
    """
    h = t.header
    if h.format_version != msgs.FORMAT_VERSION:
        return "wrong_version"
    if t.joint_count != JOINT_COUNT:
        return "joint_count"
    used = list(t.q_target_rad[:JOINT_COUNT]) + list(t.qdot_target_rad_s[:JOINT_COUNT])
    if not all(math.isfinite(v) for v in used):
        return "non_finite"
    if h.publish_timestamp_ns < h.source_timestamp_ns:
        return "timestamps"
    epoch, sequence = tracker.get("epoch"), tracker.get("sequence")
    if epoch == h.publisher_epoch and h.sequence <= sequence:
        return "sequence"
    tracker["epoch"], tracker["sequence"] = h.publisher_epoch, h.sequence
    return None


def receive_latest(subscriber, out):
    """Copies the newest pending sample into ``out``; True when one arrived."""
    got = False
    while True:
        sample = subscriber.receive()
        if sample is None:
            return got
        ctypes.memmove(ctypes.addressof(out), sample.payload_ptr, ctypes.sizeof(out))
        sample.delete()
        got = True


class Hal:
    """The HAL's ports, state and counters."""

    def __init__(self, prefix):
        iox2.set_log_level(iox2.LogLevel.Error)
        config = iox2.config.global_config()
        # Removes the leftovers of crashed peers (they keep publisher slots).
        iox2.Node.blocking_cleanup_dead_nodes(iox2.ServiceType.Ipc, config, CLEANUP_WAIT)
        self.node = (iox2.NodeBuilder.new()
                     .name(iox2.NodeName.new("sidestep_python_hal"))
                     .create(iox2.ServiceType.Ipc))
        sensors = open_service(self.node, prefix, SENSORS, msgs.SensorSnapshotV1)
        targets = open_service(self.node, prefix, JOINT_TARGETS, msgs.JointTargetsV1)
        self.publisher = sensors.publisher_builder().create()
        self.subscriber = (targets.subscriber_builder()
                           .buffer_size(max(JOINT_TARGETS["queue_depth"], 1))
                           .create())
        # Keeps the port factories (services) alive as long as the ports.
        self._services = (sensors, targets)
        # iceoryx2 installs its signal handler on first use; do it now so the
        # handlers installed afterwards (install_stop_handler) stay in place.
        self.node.wait(iox2.Duration.from_nanos(0))
        self.epoch = fresh_publisher_epoch()
        self.sequence = 0
        self.q_rad = list(STANCE_RAD)
        self.qdot_rad_s = [0.0] * JOINT_COUNT
        self.incoming = msgs.JointTargetsV1()
        self.tracker = {}
        self.counts = {"snapshots_sent": 0, "targets_received": 0,
                       "targets_applied": 0, "targets_refused": 0,
                       "targets_with_nan": 0}
        self.refusals = {}
        self.fault_counts = {}

    def take_target(self):
        """Receives the newest target, checks it and applies it when valid."""
        if not receive_latest(self.subscriber, self.incoming):
            return
        t = self.incoming
        self.counts["targets_received"] += 1
        used = list(t.q_target_rad[:JOINT_COUNT]) + list(t.qdot_target_rad_s[:JOINT_COUNT])
        if any(math.isnan(v) for v in used):
            self.counts["targets_with_nan"] += 1
        for name in msgs.fault_names(t.fault_flags):
            self.fault_counts[name] = self.fault_counts.get(name, 0) + 1
        reason = check_target(t, self.tracker)
        if reason is not None:
            self.counts["targets_refused"] += 1
            self.refusals[reason] = self.refusals.get(reason, 0) + 1
            return
        self.counts["targets_applied"] += 1
        self.q_rad = list(t.q_target_rad[:JOINT_COUNT])
        self.qdot_rad_s = list(t.qdot_target_rad_s[:JOINT_COUNT])

    def publish_snapshot(self, source_ns):
        """Publishes the current joint state, read at ``source_ns``."""
        s = msgs.SensorSnapshotV1()
        s.joint_count = JOINT_COUNT
        s.foot_contact[:] = [msgs.CONTACT_UNKNOWN] * 2
        s.imu_valid = 0
        s.world_q_pelvis[:] = msgs.IDENTITY_QUATERNION
        s.q_rad[:JOINT_COUNT] = self.q_rad
        s.qdot_rad_s[:JOINT_COUNT] = self.qdot_rad_s
        self.sequence += 1
        s.header = msgs.make_header(self.sequence, self.epoch, source_ns,
                                    max(monotonic_ns(), source_ns))
        self.publisher.send_copy(s)
        self.counts["snapshots_sent"] += 1

    def close(self):
        """Releases the ports now (the node goes with the process)."""
        self.subscriber.delete()
        self.publisher.delete()

    def report(self, prefix, elapsed_s):
        """The run's JSON-serialisable report."""
        change = max(abs(a - b) for a, b in zip(self.q_rad, STANCE_RAD))
        return {
            "prefix": prefix,
            "elapsed_s": round(elapsed_s, 3),
            **self.counts,
            "refusals": self.refusals,
            "fault_names_seen": sorted(self.fault_counts, key=list(msgs.FAULT_FLAGS).index),
            "fault_counts": self.fault_counts,
            "last_q_rad": self.q_rad,
            "stance_rad": list(STANCE_RAD),
            "max_abs_q_change_from_stance_rad": change,
        }


def install_stop_handler():
    """A one-element list set to the signal number on SIGINT/SIGTERM."""
    stop = [0]

    def handler(signum, _frame):
        stop[0] = signum

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop


def run(prefix, seconds):
    """Runs the HAL loop; returns the report."""
    hal = Hal(prefix)
    stop = install_stop_handler()
    # Readiness line (stderr): the ports exist, the services are created or opened.
    print(f"example_hal: ready on {prefix}/{SENSORS['name']} and {prefix}/{JOINT_TARGETS['name']}",
          file=sys.stderr, flush=True)
    start_ns = monotonic_ns()
    end_ns = None if seconds is None else start_ns + int(seconds * 1e9)
    release_ns = start_ns + PERIOD_NS
    while not stop[0]:
        now = monotonic_ns()
        if end_ns is not None and now >= end_ns:
            break
        if release_ns > now:
            time.sleep((release_ns - now) * 1e-9)
            if stop[0]:
                break
        wake_ns = monotonic_ns()
        # Late by more than a period: skip the missed releases, keep the phase.
        missed = max(0, (wake_ns - release_ns) // PERIOD_NS)
        release_ns += (missed + 1) * PERIOD_NS
        hal.take_target()
        hal.publish_snapshot(wake_ns)
    report = hal.report(prefix, (monotonic_ns() - start_ns) * 1e-9)
    hal.close()
    return report


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--prefix", required=True, help="service-name prefix, as `sidestep control --prefix`")
    parser.add_argument("--seconds", type=float, default=None, help="stop after this long (default: until SIGINT/SIGTERM)")
    parser.add_argument("--report", default=None, help="also write the JSON report to this file")
    args = parser.parse_args(argv)
    version = metadata.version("iceoryx2")
    if version != ICEORYX2_VERSION:
        sys.exit(f"example_hal: iceoryx2 {version} installed, the controller uses {ICEORYX2_VERSION}")
    if args.seconds is not None and not args.seconds > 0:
        sys.exit("example_hal: --seconds must be > 0")
    report = run(args.prefix, args.seconds)
    text = json.dumps(report, indent=2)
    print(text)
    if args.report:
        with open(args.report, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
