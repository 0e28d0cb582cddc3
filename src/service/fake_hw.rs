//! `sidestep fake-hw`: the kinematic plant as a HAL stand-in. Publishes a sensor
//! snapshot every period, follows the newest valid joint targets, anchors the
//! support sole (from the gait reference) for the floating base. Doubles as the
//! stress tool: publish rate and jitter, drop-outs, and every kind of bad sample
//! of `sim::corrupt` (NaN, out of range, wrong version, backwards, frozen,
//! poisoned sequence, random bytes, encoder glitches) on a schedule.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Isometry3;

use super::error::ServiceError;
use crate::control::ControllerModel;
use crate::ipc::{self, IpcNode};
use crate::msg::{
    self, fresh_publisher_epoch, GaitReferenceV1, JointTargetsV1, MessageHeader, SensorSnapshotV2,
};
use crate::rt::{self, PeriodicTimer};
use crate::sim::corrupt::{corrupt_sensor, CorruptionCounts, Schedule};
use crate::sim::rng::{seeded, RngExt};
use crate::sim::{KinematicPlant, PlantSettings, Tracking};

/// Fake-HAL options.
#[derive(Clone, Debug)]
pub struct FakeHwOptions {
    pub prefix: String,
    /// Publish period (ns); the plant integrates over it (`--rate-hz`).
    pub period_ns: u64,
    pub tracking: Tracking,
    /// Which snapshots are corrupted, and how.
    pub corruption: Schedule,
    /// Each snapshot is published up to this long after its release (uniform), ns.
    pub jitter_ns: u64,
    /// Every Nth snapshot starts a drop-out of `dropout_ns` without publishing (0: never).
    pub dropout_every: u64,
    pub dropout_ns: u64,
    /// Seed of the jitter and corruption draws.
    pub seed: u64,
    /// Stop after this many snapshots (None: until SIGINT/SIGTERM).
    pub max_samples: Option<u64>,
}

/// What the fake HAL did.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct FakeHwSummary {
    /// Snapshots published, corrupted ones included.
    pub published: u64,
    /// Corrupted snapshots published, per kind.
    pub corrupted: CorruptionCounts,
    /// Drop-outs started.
    pub dropouts: u64,
    pub targets_received: u64,
    pub targets_rejected: u64,
}

/// Runs the fake HAL until `stop` (or `max_samples`).
pub fn run_fake_hw(
    model: &ControllerModel,
    options: &FakeHwOptions,
    stop: &AtomicBool,
) -> Result<FakeHwSummary, ServiceError> {
    let node = IpcNode::new(&options.prefix, "sidestep_fake_hw")?;
    let mut sensor_port = node.publisher::<SensorSnapshotV2>(&ipc::SENSORS)?;
    let mut targets_port = node.subscriber::<JointTargetsV1>(&ipc::JOINT_TARGETS)?;
    let mut gait_port = node.subscriber::<GaitReferenceV1>(&ipc::GAIT_REF)?;
    let robot = &model.robot;
    let ranges = super::accepted_joint_ranges(model)?;
    let (lower, upper) = (robot.lower_limits_rad(), robot.upper_limits_rad());
    let mut plant = KinematicPlant::new(
        robot,
        model.stance_rad,
        0,
        Isometry3::identity(),
        PlantSettings {
            tracking: options.tracking,
        },
    );
    let (mut snapshot, mut targets, mut gait) = (
        SensorSnapshotV2::zeroed(),
        JointTargetsV1::zeroed(),
        GaitReferenceV1::zeroed(),
    );
    let mut previous = SensorSnapshotV2::zeroed();
    let mut target_q = model.stance_rad;
    let n_joints = robot.n_joints();
    let mut target_seq = crate::control::SequenceRule::new(super::MAX_SEQUENCE_JUMP);
    let mut rng = seeded(options.seed);
    let epoch = fresh_publisher_epoch();
    let dt_s = options.period_ns as f64 * 1e-9;
    let mut summary = FakeHwSummary::default();
    let mut timer = PeriodicTimer::new(options.period_ns, rt::monotonic_ns() + options.period_ns);
    let mut seq = 0u64;
    let mut silent_until_ns = 0u64;
    let max = options.max_samples.unwrap_or(u64::MAX);
    while !stop.load(Ordering::Relaxed) && summary.published < max {
        let timing = timer.wait_next();
        if let Ok(true) = targets_port.receive_latest(&mut targets) {
            let h = targets.header;
            match targets
                .validate(&ranges)
                .map(|()| target_seq.accept(h.publisher_epoch, h.sequence))
            {
                Ok(true) => {
                    summary.targets_received += 1;
                    // Validated: joint_count is the robot's n.
                    for (i, q) in targets.q_target_rad.iter().take(n_joints).enumerate() {
                        target_q[i] = *q;
                    }
                }
                Ok(false) | Err(_) => summary.targets_rejected += 1,
            }
        }
        plant.step(robot, &target_q, dt_s);
        if let Ok(true) = gait_port.receive_latest(&mut gait) {
            match msg::Support::from_u8(gait.support) {
                Some(msg::Support::Left) => plant.set_anchor_leg(0),
                Some(msg::Support::Right) => plant.set_anchor_leg(1),
                _ => {}
            }
        }
        if timing.wake_ns < silent_until_ns {
            continue;
        }
        let k = seq;
        if options.dropout_every > 0 && k % options.dropout_every == options.dropout_every - 1 {
            silent_until_ns = timing.wake_ns + options.dropout_ns;
            summary.dropouts += 1;
            seq += 1; // the lost sample's number stays unused: a gap, as on a real bus
            continue;
        }
        if options.jitter_ns > 0 {
            rt::sleep_until_ns(timing.wake_ns + rng.random_range(0..options.jitter_ns));
        }
        snapshot.joint_count = n_joints as u32;
        for i in 0..n_joints {
            snapshot.q_rad[i] = plant.q_rad()[i];
            snapshot.qdot_rad_s[i] = plant.qdot_rad_s()[i];
        }
        let anchor = plant.anchor_leg();
        snapshot.foot_contact = [0, 1].map(|leg| {
            let on =
                leg == anchor || msg::Support::from_u8(gait.support) == Some(msg::Support::Double);
            if on {
                msg::Contact::Made
            } else {
                msg::Contact::None
            }
            .as_u8()
        });
        let c = plant.world_t_pelvis().rotation.coords;
        snapshot.world_q_pelvis = [c.w, c.x, c.y, c.z];
        snapshot.imu_valid = 1;
        seq += 1;
        // Stamped with the cycle's slot, as a bus master with synchronised clocks
        // stamps its samples: the plant moved at the slot, so two snapshots are a
        // period apart in time however the wake-ups jitter (a late wake followed by
        // an on-time one would otherwise put a whole step into 0.3 ms, which the
        // encoder-glitch rule rightly refuses).
        let read_ns = rt::monotonic_ns();
        snapshot.header = MessageHeader::new(seq, epoch, timing.deadline_ns, read_ns);
        let mut out = snapshot;
        // `previous` is the last good sample: a frozen buffer repeats it.
        if let Some(kind) = options.corruption.pick(k, &mut rng) {
            corrupt_sensor(
                &mut out,
                kind,
                &previous,
                lower.as_slice(),
                upper.as_slice(),
                &mut rng,
            );
            summary.corrupted.record(kind);
        } else {
            previous = out;
        }
        let _ = sensor_port.publish(&out);
        summary.published += 1;
    }
    Ok(summary)
}
