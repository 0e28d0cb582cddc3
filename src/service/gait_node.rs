//! `sidestep gait`: runs the gait generator of a scenario in real time and publishes
//! its reference and obstacles every period; applies the controller's landing
//! updates (eq 31) to the remaining footsteps.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector2;

use super::convert::{gait_reference_from_sample, obstacles_msg_from};
use crate::gait::{GaitGenerator, GaitSample, ScenarioSpec};
use crate::ipc::{self, IpcNode};
use crate::msg::{
    fresh_publisher_epoch, GaitReferenceV1, LandingUpdateV1, MessageHeader, ObstaclesV1,
};
use crate::rt::{self, PeriodicTimer};
use crate::scenario::{support_leg, LandingFollower};

/// What the gait node did.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaitSummary {
    pub ticks: u64,
    pub landing_updates: u64,
    pub landing_rejected: u64,
}

/// Runs `spec` to its end (then for `linger_s` more, holding the last reference),
/// or until `stop`.
pub fn run_gait(
    spec: &ScenarioSpec,
    prefix: &str,
    linger_s: f64,
    stop: &AtomicBool,
) -> Result<GaitSummary, String> {
    let e = |e: ipc::IpcError| e.to_string();
    let node = IpcNode::new(prefix, "sidestep_gait").map_err(e)?;
    let mut gait_port = node
        .publisher::<GaitReferenceV1>(&ipc::GAIT_REF)
        .map_err(e)?;
    let mut obstacle_port = node.publisher::<ObstaclesV1>(&ipc::OBSTACLES).map_err(e)?;
    let mut landing_port = node
        .subscriber::<LandingUpdateV1>(&ipc::LANDING)
        .map_err(e)?;
    let mut gait = GaitGenerator::new(spec).map_err(|e| e.to_string())?;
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
            gait.step(&mut sample);
            summary.ticks += 1;
        }
        gait_reference_from_sample(&sample, support_leg(&sample), &mut reference);
        seq += 1;
        let now = rt::monotonic_ns();
        reference.header = MessageHeader::new(seq, epoch, timing.wake_ns, now);
        obstacles.header = MessageHeader::new(seq, epoch, timing.wake_ns, now);
        let _ = gait_port.publish(&reference);
        let _ = obstacle_port.publish(&obstacles);
    }
    Ok(summary)
}
