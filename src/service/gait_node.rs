//! `sidestep gait`: runs the gait generator of a scenario in real time and publishes
//! its reference and obstacles every period; applies the controller's landing
//! updates (eq 31) to the remaining footsteps. Doubles as the stress tool for the
//! gait and perception side: corrupted references and obstacle sets on a schedule.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector2;

use super::convert::{gait_reference_from_sample, obstacles_msg_from};
use super::error::ServiceError;
use super::gait_sensors::{open_log, GaitSensing, SensorFeed, SensorFeedCounts};
use crate::control::{support_leg, LandingFollower};
use crate::gait::{GaitGenerator, GaitSample, ScenarioSpec};
use crate::ipc::{self, IpcNode};
use crate::msg::{
    fresh_publisher_epoch, GaitReferenceV1, LandingUpdateV1, MessageHeader, ObstaclesV1,
};
use crate::rt::{self, PeriodicTimer};
use crate::sim::corrupt::{corrupt_gait, corrupt_obstacles, CorruptionCounts, Schedule};
use crate::sim::rng::seeded;

/// Bad samples the gait node sends on purpose.
#[derive(Clone, Debug, Default)]
pub struct GaitCorruption {
    pub gait: Schedule,
    pub obstacles: Schedule,
    pub seed: u64,
}

/// What the gait node did.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaitSummary {
    pub ticks: u64,
    pub landing_updates: u64,
    pub landing_rejected: u64,
    pub gait_corrupted: CorruptionCounts,
    pub obstacles_corrupted: CorruptionCounts,
    /// The sensor input of the stabiliser.
    pub sensors: SensorFeedCounts,
}

/// Runs `spec` to its end (then for `linger_s` more, holding the last reference),
/// or until `stop`. Before each generator step the newest valid sensor snapshot,
/// if fresh, feeds the stabiliser.
pub fn run_gait(
    spec: &ScenarioSpec,
    prefix: &str,
    linger_s: f64,
    corruption: &GaitCorruption,
    sensing: &GaitSensing,
    stop: &AtomicBool,
) -> Result<GaitSummary, ServiceError> {
    let node = IpcNode::new(prefix, "sidestep_gait")?;
    let mut sensors = SensorFeed::new(&node, sensing.ranges)?;
    let _ = sensors.update_connections();
    let mut log = open_log(sensing)?;
    let mut gait_port = node.publisher::<GaitReferenceV1>(&ipc::GAIT_REF)?;
    let mut obstacle_port = node.publisher::<ObstaclesV1>(&ipc::OBSTACLES)?;
    let mut landing_port = node.subscriber::<LandingUpdateV1>(&ipc::LANDING)?;
    let mut gait = GaitGenerator::new(spec)?;
    let period_ns = (spec.timing.period_s * 1e9).round() as u64;
    let epoch = fresh_publisher_epoch();
    let (mut sample, mut reference, mut obstacles, mut landing) = (
        GaitSample::default(),
        GaitReferenceV1::default(),
        ObstaclesV1::default(),
        LandingUpdateV1::zeroed(),
    );
    obstacles_msg_from(gait.obstacles(), &mut obstacles);
    let mut follower = LandingFollower::default();
    let mut landing_seq = crate::control::SequenceRule::new(super::MAX_SEQUENCE_JUMP);
    let mut summary = GaitSummary::default();
    let mut timer = PeriodicTimer::new(period_ns, rt::monotonic_ns() + period_ns);
    let linger_ticks = (linger_s / spec.timing.period_s).round() as u64;
    let mut lingered = 0u64;
    let mut seq = 0u64;
    let mut rng = seeded(corruption.seed);
    // The last good samples: a frozen buffer repeats them.
    let mut previous = (reference, obstacles);
    while !stop.load(Ordering::Relaxed) {
        let timing = timer.wait_next();
        if let Ok(true) = landing_port.receive_latest(&mut landing) {
            let h = landing.header;
            let ok = landing
                .validate()
                .is_ok_and(|()| landing_seq.accept(h.publisher_epoch, h.sequence));
            if ok && landing.active != 0 {
                let d = follower.increment(landing.step_index, landing.world_shift_xy_m);
                if gait
                    .apply_landing_update(landing.step_index as usize, &Vector2::new(d[0], d[1]))
                    .is_ok()
                {
                    follower.applied(landing.step_index, landing.world_shift_xy_m);
                    summary.landing_updates += 1;
                } else {
                    summary.landing_rejected += 1;
                }
            } else if !ok {
                summary.landing_rejected += 1;
            }
        }
        if gait.finished() {
            lingered += 1;
            if lingered > linger_ticks {
                break;
            }
        } else {
            sensors.poll();
            let measurement = sensors.fresh_measurement(rt::monotonic_ns(), sensing.stale_after_ns);
            gait.measure(&measurement);
            gait.step(&mut sample);
            if let Some(log) = &mut log {
                log.row(&sample, gait.stabiliser().report());
            }
            summary.ticks += 1;
        }
        gait_reference_from_sample(&sample, support_leg(&sample), &mut reference);
        seq += 1;
        let now = rt::monotonic_ns();
        reference.header = MessageHeader::new(seq, epoch, timing.wake_ns, now);
        obstacles.header = MessageHeader::new(seq, epoch, timing.wake_ns, now);
        let k = seq - 1;
        let (mut gait_out, mut obstacles_out) = (reference, obstacles);
        if let Some(kind) = corruption.gait.pick(k, &mut rng) {
            corrupt_gait(&mut gait_out, kind, &previous.0, &mut rng);
            summary.gait_corrupted.record(kind);
        } else {
            previous.0 = gait_out;
        }
        if let Some(kind) = corruption.obstacles.pick(k, &mut rng) {
            corrupt_obstacles(&mut obstacles_out, kind, &previous.1, &mut rng);
            summary.obstacles_corrupted.record(kind);
        } else {
            previous.1 = obstacles_out;
        }
        let _ = gait_port.publish(&gait_out);
        let _ = obstacle_port.publish(&obstacles_out);
    }
    summary.sensors = sensors.counts();
    finish_log(log, sensing)?;
    Ok(summary)
}

/// Flushes the `--log` file, if any; a write error of the run is reported now.
pub(super) fn finish_log(
    log: Option<super::gait_log::GaitLog<std::fs::File>>,
    sensing: &GaitSensing,
) -> Result<(), ServiceError> {
    match (log, &sensing.log) {
        (Some(log), Some(path)) => log.finish().map(drop).map_err(|e| ServiceError::Output {
            path: path.clone(),
            reason: e.to_string(),
        }),
        _ => Ok(()),
    }
}
