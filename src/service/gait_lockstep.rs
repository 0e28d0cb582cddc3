//! `sidestep gait --lockstep`: the gait generator stepped by the controller's
//! ticks instead of a clock, so a simulator in lockstep (the MuJoCo HAL) runs
//! deterministic and faster than real time.
//!
//! The cycle, for snapshot k: the HAL publishes snapshot k; `sidestep control
//! --trigger sensor` ticks on it with the newest gait reference and publishes
//! targets, the landing update (while eq 31 runs) and telemetry, last. This node
//! reads every telemetry sample in order; one that answers a new snapshot
//! (targets published, a sensor source time not seen before) is tick k done: it
//! applies the landing update of that tick, steps the generator one period and
//! publishes reference k+1, then the obstacles under the same header sequence.
//! The HAL waits for that reference (its `time_s` one period on) and for those
//! obstacles before it steps the physics and publishes snapshot k+1: iceoryx2
//! hands a sample to its subscribers one after another, so the reference alone
//! can reach the HAL while the controller's copy is still on its way; the
//! obstacles are sent only after the reference reached every subscriber.
//! Before the step, the node reads snapshot k from `sensors` (the one whose
//! source time tick k's telemetry names) for the stabiliser: the HAL publishes
//! snapshot k+1 only after reference k+1, so the measurement, like the rest of
//! the cycle, does not depend on timing.
//!
//! - A tick flagged NO_GAIT_REFERENCE did not consume a reference (at start-up
//!   the controller's connect wait swallows the first one): the same reference is
//!   published again instead of a step.
//! - Until the first telemetry sample the reference is re-published every 2 ms,
//!   so the controller's connect wait finds one whenever it starts. The content
//!   is the same each time, so the run does not depend on how many were sent.
//! - After the plan ends, the final reference is held while `time_s` keeps
//!   advancing one period per tick (the HAL counts on it), for `linger_s` of
//!   simulated time, then the node exits.
//!
//! Telemetry is a queued channel (1024 deep, two readers: this node and the
//! monitor), so no tick is missed. The node sleeps on the controller's
//! `tick_done` event (notified after each telemetry sample) and notifies
//! `gait_ready` after each reference and its obstacles, which the HAL sleeps
//! on: no process of the cycle polls. An event is only a hint to look: the
//! telemetry queue is read on every wake-up, and at the latest every
//! [`FALLBACK_WAIT_NS`], so a lost event costs one fallback wait. (It was a
//! 10 µs sleep poll: with the kernel's 50 µs timer slack up to 60 µs of
//! latency per tick, and wake-ups taking CPU from the controller and the HAL
//! on a 2-core machine.)

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector2;

use super::convert::{gait_reference_from_sample, obstacles_msg_from};
use super::error::ServiceError;
use super::gait_log::GaitLog;
use super::gait_node::finish_log;
use super::gait_sensors::{open_log, GaitSensing, SensorFeed, SensorFeedCounts};
use crate::control::{support_leg, LandingFollower};
use crate::control::{FaultFlags, SequenceRule};
use crate::gait::{GaitGenerator, GaitSample, ScenarioSpec};
use crate::ipc::{self, EventNotifier, IpcNode, LatestPublisher, LatestSubscriber};
use crate::msg::{
    fresh_publisher_epoch, GaitReferenceV1, LandingUpdateV1, MessageHeader, ObstaclesV1,
    TelemetryV2,
};
use crate::rt;

/// Longest wait on `tick_done` before the telemetry queue is read anyway (ns).
const FALLBACK_WAIT_NS: u64 = 5_000_000;
/// Pause after a failed event wait or receive (ns), so a broken port cannot spin.
const ERROR_PAUSE_NS: u64 = 1_000_000;
/// Re-publish period before the controller's first tick (ns).
const HEARTBEAT_NS: u64 = 2_000_000;

/// What the lockstep gait node did.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct LockstepGaitSummary {
    /// Generator steps taken (one per answered snapshot while the plan runs).
    pub steps: u64,
    /// Ticks after the plan's end (the final reference held, time advancing).
    pub linger_ticks: u64,
    /// References published: the first, heartbeats, repeats, steps.
    pub published: u64,
    /// Heartbeats before the controller's first tick.
    pub heartbeats: u64,
    /// Ticks that held no reference (NO_GAIT_REFERENCE): answered by a repeat.
    pub repeats: u64,
    /// Telemetry samples read, and those that answered no new snapshot.
    pub telemetry_seen: u64,
    pub telemetry_ignored: u64,
    pub landing_updates: u64,
    pub landing_rejected: u64,
    pub receive_faults: u64,
    /// Waits on `tick_done` that failed (each followed by a 1 ms pause).
    pub event_wait_errors: u64,
    /// The sensor input of the stabiliser.
    pub sensors: SensorFeedCounts,
}

/// The node's ports and state.
struct Node {
    gait_port: LatestPublisher<GaitReferenceV1>,
    obstacle_port: LatestPublisher<ObstaclesV1>,
    gait_ready: EventNotifier,
    landing_port: LatestSubscriber<LandingUpdateV1>,
    sensors: SensorFeed,
    log: Option<GaitLog<std::fs::File>>,
    gait: GaitGenerator,
    sample: GaitSample,
    reference: GaitReferenceV1,
    obstacles: ObstaclesV1,
    landing: LandingUpdateV1,
    follower: LandingFollower,
    landing_seq: SequenceRule,
    epoch: u64,
    seq: u64,
    summary: LockstepGaitSummary,
}

impl Node {
    /// Publishes the current sample as the next reference (and the obstacles),
    /// then notifies `gait_ready`.
    fn publish(&mut self) {
        gait_reference_from_sample(&self.sample, support_leg(&self.sample), &mut self.reference);
        self.seq += 1;
        let now = rt::monotonic_ns();
        self.reference.header = MessageHeader::new(self.seq, self.epoch, now, now);
        self.obstacles.header = MessageHeader::new(self.seq, self.epoch, now, now);
        let _ = self.gait_port.publish(&self.reference);
        let _ = self.obstacle_port.publish(&self.obstacles);
        // Best effort: the HAL re-checks on its own timeout.
        let _ = self.gait_ready.notify();
        self.summary.published += 1;
    }

    /// Applies the landing update the controller published in the tick just
    /// finished, if it did (the same rule as the real-time gait node).
    fn apply_landing(&mut self) {
        if let Ok(true) = self.landing_port.receive_latest(&mut self.landing) {
            let h = self.landing.header;
            let ok = self
                .landing
                .validate()
                .is_ok_and(|()| self.landing_seq.accept(h.publisher_epoch, h.sequence));
            if ok && self.landing.active != 0 {
                let l = &self.landing;
                let d = self.follower.increment(l.step_index, l.world_shift_xy_m);
                if self
                    .gait
                    .apply_landing_update(l.step_index as usize, &Vector2::new(d[0], d[1]))
                    .is_ok()
                {
                    self.follower.applied(l.step_index, l.world_shift_xy_m);
                    self.summary.landing_updates += 1;
                } else {
                    self.summary.landing_rejected += 1;
                }
            } else if !ok {
                self.summary.landing_rejected += 1;
            }
        }
    }

    /// One period on: a generator step fed with the measurement of the snapshot
    /// with source time `source_ns` (0: none), or after the plan the held
    /// reference with its time advanced. Returns false once the linger is over.
    fn advance(&mut self, linger_ticks: u64, source_ns: u64) -> bool {
        if self.gait.finished() {
            if self.summary.linger_ticks >= linger_ticks {
                return false;
            }
            self.summary.linger_ticks += 1;
            self.sample.tick += 1;
            self.sample.time_s = self.sample.tick as f64 * self.gait.period_s();
        } else {
            self.sensors.poll();
            let measurement = self.sensors.measurement_of(source_ns);
            self.gait.measure(&measurement);
            self.gait.step(&mut self.sample);
            if let Some(log) = &mut self.log {
                log.row(&self.sample, self.gait.stabiliser().report());
            }
            self.summary.steps += 1;
        }
        true
    }
}

/// Runs `spec` stepped by the controller's ticks until the linger after its end
/// is over, or until `stop`. The step after tick k is fed snapshot k (the one
/// that tick's telemetry names by its source time: the HAL publishes it before
/// the controller ticks and the next only after this node's reference), so the
/// run stays deterministic.
pub fn run_gait_lockstep(
    spec: &ScenarioSpec,
    prefix: &str,
    linger_s: f64,
    sensing: &GaitSensing,
    stop: &AtomicBool,
) -> Result<LockstepGaitSummary, ServiceError> {
    let ipc_node = IpcNode::new(prefix, "sidestep_gait_lockstep")?;
    let sensors = SensorFeed::new(&ipc_node, sensing.ranges)?;
    let _ = sensors.update_connections();
    let mut telemetry_port = ipc_node.subscriber::<TelemetryV2>(&ipc::TELEMETRY)?;
    let mut tick_done = ipc_node.listener(&ipc::TICK_DONE)?;
    let mut node = Node {
        gait_port: ipc_node.publisher(&ipc::GAIT_REF)?,
        obstacle_port: ipc_node.publisher(&ipc::OBSTACLES)?,
        gait_ready: ipc_node.notifier(&ipc::GAIT_READY)?,
        landing_port: ipc_node.subscriber(&ipc::LANDING)?,
        sensors,
        log: open_log(sensing)?,
        gait: GaitGenerator::new(spec)?,
        sample: GaitSample::default(),
        reference: GaitReferenceV1::default(),
        obstacles: ObstaclesV1::default(),
        landing: LandingUpdateV1::zeroed(),
        follower: LandingFollower::default(),
        landing_seq: SequenceRule::new(super::MAX_SEQUENCE_JUMP),
        epoch: fresh_publisher_epoch(),
        seq: 0,
        summary: LockstepGaitSummary::default(),
    };
    obstacles_msg_from(node.gait.obstacles(), &mut node.obstacles);
    let linger_ticks = (linger_s.max(0.0) / spec.timing.period_s).round() as u64;
    let mut telemetry = TelemetryV2::default();
    let mut last_source_ns = 0u64;
    let mut controller_seen = false;
    node.advance(linger_ticks, 0);
    node.publish();
    let mut next_heartbeat_ns = rt::monotonic_ns() + HEARTBEAT_NS;
    while !stop.load(Ordering::Relaxed) {
        match telemetry_port.receive_next(&mut telemetry) {
            Ok(true) => {
                node.summary.telemetry_seen += 1;
                controller_seen = true;
                let source = telemetry.sensor_source_timestamp_ns;
                if telemetry.targets_publish_timestamp_ns == 0 || source == last_source_ns {
                    node.summary.telemetry_ignored += 1;
                    continue;
                }
                last_source_ns = source;
                if telemetry.fault_flags & FaultFlags::NO_GAIT_REFERENCE.0 != 0 {
                    node.summary.repeats += 1;
                    node.publish();
                    continue;
                }
                node.apply_landing();
                if !node.advance(linger_ticks, source) {
                    break;
                }
                node.publish();
            }
            Ok(false) => {
                let now = rt::monotonic_ns();
                if !controller_seen && now >= next_heartbeat_ns {
                    node.summary.heartbeats += 1;
                    node.publish();
                    next_heartbeat_ns = now + HEARTBEAT_NS;
                }
                let until = if controller_seen {
                    now + FALLBACK_WAIT_NS
                } else {
                    next_heartbeat_ns
                };
                if tick_done.wait_until_ns(until).is_err() {
                    node.summary.event_wait_errors += 1;
                    rt::sleep_until_ns(rt::monotonic_ns() + ERROR_PAUSE_NS);
                }
            }
            Err(_) => {
                node.summary.receive_faults += 1;
                rt::sleep_until_ns(rt::monotonic_ns() + ERROR_PAUSE_NS);
            }
        }
    }
    node.summary.sensors = node.sensors.counts();
    finish_log(node.log.take(), sensing)?;
    Ok(node.summary)
}
