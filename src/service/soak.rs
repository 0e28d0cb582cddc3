//! `sidestep soak`: the controller's input path (message checks → supervisor →
//! tick) in process, for millions of ticks of randomized inputs: valid samples
//! from the four scenarios on a tracking plant, and bad ones of every kind
//! (`sim::corrupt`, random bytes included), missing ones, extra and far obstacles.
//! It counts panics, non-finite outputs, the largest target steps, allocations
//! (with the binary's counting allocator) and times every tick.
//!
//! Deterministic for a seed, except the tick times.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2};
use serde::Serialize;

use super::alloc_counter::{allocations, counting_active};
use super::convert::{
    gait_input_from_msg, gait_reference_from_sample, joints_from_snapshot, obstacle_set_from_msg,
    obstacles_msg_from,
};
use super::error::ServiceError;
use super::input::poll_of;
use crate::config::LoadedConfig;
use crate::control::{support_leg, LandingFollower};
use crate::control::{
    tick, ControllerModel, FaultFlags, GaitInput, ObstacleSet, RejectCounts, Supervisor,
    SupervisorInputs, TickOutput, TickWorkspace,
};
use crate::gait::{load_scenario_named, scenarios_dir, GaitGenerator, GaitSample, ScenarioSpec};
use crate::model::JointVector;
use crate::msg::{self, GaitReferenceV1, MessageHeader, ObstaclesV1, SensorSnapshotV2};
use crate::qp::SolvePath;
use crate::sim::corrupt::{
    corrupt_gait, corrupt_obstacles, corrupt_sensor, Corruption, CorruptionCounts,
};
use crate::sim::rng::{seeded, RngExt, SeededRng};
use crate::sim::{KinematicPlant, PlantSettings, Tracking};
use crate::telemetry::LatencyHistogram;

/// How to soak.
#[derive(Clone, Copy, Debug)]
pub struct SoakOptions {
    pub ticks: u64,
    pub seed: u64,
    /// Probability that a channel's sample is bad (each channel drawn on its own).
    pub bad_fraction: f64,
    /// Probability that a channel delivers nothing new this tick.
    pub missing_fraction: f64,
}

impl Default for SoakOptions {
    fn default() -> Self {
        Self {
            ticks: 100_000,
            seed: 1,
            bad_fraction: 0.35,
            missing_fraction: 0.03,
        }
    }
}

/// What a soak found.
#[derive(Clone, Debug, Serialize)]
pub struct SoakReport {
    pub ticks: u64,
    pub seed: u64,
    pub seconds: f64,
    pub ticks_per_s: f64,
    /// Time of the controller's part of a tick (message checks, supervisor, tick), ns.
    pub tick_ns_p50: u64,
    pub tick_ns_p99: u64,
    pub tick_ns_p999: u64,
    pub tick_ns_max: u64,
    /// Panics that escaped (the tick catches its own; this counts the rest).
    pub panics: u64,
    /// Ticks whose target or velocity held a NaN or ±Inf.
    pub non_finite_outputs: u64,
    /// Largest change between consecutive targets (rad).
    pub largest_target_step_rad: f64,
    /// Largest |q* − q| over q̇_max·Δt (≤ 1 by construction).
    pub largest_target_offset_ratio: f64,
    /// Bad samples sent, per kind, over the three channels.
    pub bad_sent: CorruptionCounts,
    /// Share of channel samples that were bad.
    pub bad_share: f64,
    pub sensor_rejects: RejectCounts,
    pub gait_rejects: RejectCounts,
    pub obstacle_rejects: RejectCounts,
    pub holds: u64,
    /// Published targets that followed the QP (not holds): the soak drove the
    /// controller, not only its refusals.
    pub solved_ticks: u64,
    pub clarabel_ticks: u64,
    pub allocation_counting: bool,
    pub allocations_other_ticks: u64,
    pub allocations_clarabel_ticks: u64,
    /// The tick-time histogram, for the `.hgrm` dump.
    #[serde(skip)]
    pub tick_ns: Option<LatencyHistogram>,
}

const DT_NS: u64 = 5_000_000;

/// One scenario's gait and a plant following the targets.
struct World {
    specs: Vec<ScenarioSpec>,
    next: usize,
    gait: GaitGenerator,
    sample: GaitSample,
    landing: LandingFollower,
}

impl World {
    fn new() -> Result<Self, ServiceError> {
        let names = [
            "cross_legged",
            "obstacle_avoidance",
            "overstepping",
            "landing_modification",
        ];
        let specs = names
            .iter()
            .map(|n| {
                load_scenario_named(&scenarios_dir(), n)
                    .map_err(|e| ServiceError::Scenario(Box::new(e)))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let gait = GaitGenerator::new(&specs[0])?;
        Ok(Self {
            specs,
            next: 1,
            gait,
            sample: GaitSample::default(),
            landing: LandingFollower::default(),
        })
    }

    fn step(&mut self) -> Result<(), ServiceError> {
        if self.gait.finished() {
            let spec = &self.specs[self.next % self.specs.len()];
            self.next += 1;
            self.gait = GaitGenerator::new(spec)?;
            self.landing = LandingFollower::default();
        }
        self.gait.step(&mut self.sample);
        Ok(())
    }
}

/// Random boxes: some near the feet, some far (culled), sometimes more than the slots.
fn extra_obstacles(rng: &mut SeededRng, base: &ObstaclesV1, out: &mut ObstaclesV1) {
    *out = *base;
    let extra = rng.random_range(0..=12usize);
    for i in 0..extra {
        let Some(slot) = out.obstacles.get_mut(out.count as usize) else {
            break;
        };
        let far = i % 3 == 2;
        let spread = if far { 900.0 } else { 0.6 };
        slot.id = 100 + i as u32;
        slot.world_p_center_m = [
            rng.random_range(-spread..spread) + 0.3,
            rng.random_range(-spread..spread),
            rng.random_range(0.0..0.3),
        ];
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, rng.random_range(-3.0..3.0)).coords;
        slot.world_q = [q.w, q.x, q.y, q.z];
        slot.half_extents_m = [
            rng.random_range(0.0..0.05),
            rng.random_range(0.0..0.05),
            rng.random_range(0.0..0.1),
        ];
        out.count += 1;
    }
}

/// Runs the soak. Setup allocates; the measured part of every tick should not.
pub fn run_soak(loaded: &LoadedConfig, options: &SoakOptions) -> Result<SoakReport, ServiceError> {
    let model = ControllerModel::from_config(loaded)?;
    let mut ws = TickWorkspace::new(&model)?;
    let mut out = TickOutput::new(model.n_rows());
    let mut supervisor = Supervisor::new(&model.supervision);
    let ranges = super::accepted_joint_ranges(&model)?;
    let robot = &model.robot;
    let (lower, upper) = (*robot.lower_limits_rad(), *robot.upper_limits_rad());
    let mut world = World::new()?;
    let mut plant = KinematicPlant::new(
        robot,
        model.stance_rad,
        0,
        Isometry3::from_parts(Translation3::identity(), UnitQuaternion::identity()),
        PlantSettings {
            tracking: Tracking::Perfect,
        },
    );
    let mut rng = seeded(options.seed);
    let mut hist = LatencyHistogram::new();
    let (mut sensor, mut gait, mut obstacles, mut base_obstacles) = (
        SensorSnapshotV2::default(),
        GaitReferenceV1::default(),
        ObstaclesV1::default(),
        ObstaclesV1::default(),
    );
    let (mut prev_sensor, mut prev_gait, mut prev_obstacles) = (sensor, gait, obstacles);
    let mut good_obstacles = obstacles;
    let (mut q_in, mut gait_in, mut obstacles_in) = (
        JointVector::zeros(),
        crate::control::gait_input_from_sample(&GaitSample::default()),
        ObstacleSet::default(),
    );
    let epoch = 0x50a4;
    let mut target = model.stance_rad;
    let mut last_target: Option<JointVector> = None;
    let mut report = SoakReport {
        ticks: options.ticks,
        seed: options.seed,
        seconds: 0.0,
        ticks_per_s: 0.0,
        tick_ns_p50: 0,
        tick_ns_p99: 0,
        tick_ns_p999: 0,
        tick_ns_max: 0,
        panics: 0,
        non_finite_outputs: 0,
        largest_target_step_rad: 0.0,
        largest_target_offset_ratio: 0.0,
        bad_sent: CorruptionCounts::default(),
        bad_share: 0.0,
        sensor_rejects: RejectCounts::default(),
        gait_rejects: RejectCounts::default(),
        obstacle_rejects: RejectCounts::default(),
        holds: 0,
        solved_ticks: 0,
        clarabel_ticks: 0,
        allocation_counting: counting_active(),
        allocations_other_ticks: 0,
        allocations_clarabel_ticks: 0,
        tick_ns: None,
    };
    let mut samples = 0u64;
    let started = Instant::now();
    for k in 0..options.ticks {
        // The world: gait, landing updates, plant, and this tick's good samples.
        world.step()?;
        if out.landing_active {
            let step = out.landing_step_index;
            let d = world.landing.increment(step, out.landing_shift_xy_m);
            if world
                .gait
                .apply_landing_update(step as usize, &Vector2::new(d[0], d[1]))
                .is_ok()
            {
                world.landing.applied(step, out.landing_shift_xy_m);
            }
        }
        plant.step(robot, &target, DT_NS as f64 * 1e-9);
        let now_ns = 1_000_000_000 + k * DT_NS;
        let header = MessageHeader::new(k + 1, epoch, now_ns - 1_000_000, now_ns - 900_000);
        // Good samples are built afresh every tick: a corruption never lingers.
        sensor = SensorSnapshotV2::default();
        gait = GaitReferenceV1::default();
        sensor.header = header;
        sensor.joint_count = model.robot.n_joints() as u32;
        for j in 0..model.robot.n_joints() {
            sensor.q_rad[j] = plant.q_rad()[j];
            sensor.qdot_rad_s[j] = plant.qdot_rad_s()[j];
        }
        sensor.imu_valid = 0;
        sensor.foot_contact = [msg::Contact::Made.as_u8(); 2];
        let s = &world.sample;
        gait_reference_from_sample(s, support_leg(s), &mut gait);
        gait.header = header;
        if k % 500 == 0 {
            obstacles_msg_from(world.gait.obstacles(), &mut base_obstacles);
            extra_obstacles(&mut rng, &base_obstacles, &mut good_obstacles);
        }
        obstacles = good_obstacles;
        obstacles.header = header;
        let good = (sensor, gait, obstacles);
        // Bad and missing samples.
        let mut deliver = [true; 3];
        for (c, d) in deliver.iter_mut().enumerate() {
            samples += 1;
            if rng.random_bool(options.missing_fraction) {
                *d = false;
                continue;
            }
            if !rng.random_bool(options.bad_fraction) {
                continue;
            }
            let kinds = Corruption::all(c == 0);
            let kind = kinds[rng.random_range(0..kinds.len())];
            report.bad_sent.record(kind);
            match c {
                0 => corrupt_sensor(
                    &mut sensor,
                    kind,
                    &prev_sensor,
                    lower.as_slice(),
                    upper.as_slice(),
                    &mut rng,
                ),
                1 => corrupt_gait(&mut gait, kind, &prev_gait, &mut rng),
                _ => corrupt_obstacles(&mut obstacles, kind, &prev_obstacles, &mut rng),
            }
        }

        // The controller's part, timed and counted.
        let allocations_before = allocations();
        let t0 = Instant::now();
        let run = catch_unwind(AssertUnwindSafe(|| {
            let sensor_poll = poll_of(
                deliver[0].then_some(&sensor),
                |m| m.validate(&ranges),
                joints_from_snapshot,
                &mut q_in,
            );
            let gait_poll = poll_of(
                deliver[1].then_some(&gait),
                GaitReferenceV1::validate,
                |m, g: &mut GaitInput| *g = gait_input_from_msg(m),
                &mut gait_in,
            );
            let obstacle_poll = poll_of(
                deliver[2].then_some(&obstacles),
                ObstaclesV1::validate,
                obstacle_set_from_msg,
                &mut obstacles_in,
            );
            let (inputs, sup_report) = supervisor.supervise(&SupervisorInputs {
                now_ns,
                sensor: sensor_poll,
                gait: gait_poll,
                obstacles: obstacle_poll,
                previous_deadline_missed: false,
            });
            tick(&model, &mut ws, &inputs, &mut out);
            let published = out.has_target && supervisor.sensor_stamp().is_some();
            supervisor.record_outcome(&sup_report, &out, published);
            published
        }));
        let elapsed = u64::try_from(t0.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let allocated = allocations().saturating_sub(allocations_before);
        hist.record_u64(elapsed);
        let reached_clarabel =
            out.report.qp.path == SolvePath::Clarabel || out.report.qp.iterations > 0;
        if reached_clarabel {
            report.allocations_clarabel_ticks += allocated;
        } else {
            report.allocations_other_ticks += allocated;
        }
        let Ok(published) = run else {
            report.panics += 1;
            continue;
        };
        // Keep the last good samples for the "frozen" repeats.
        (prev_sensor, prev_gait, prev_obstacles) = good;
        if !published {
            continue;
        }
        let t = out.q_target_rad;
        if !(t.iter().chain(out.qdot_rad_s.iter()).all(|v| v.is_finite())) {
            report.non_finite_outputs += 1;
            continue;
        }
        if let Some(last) = last_target {
            report.largest_target_step_rad = report.largest_target_step_rad.max((t - last).amax());
        }
        if let Some(used) = ws.last_q_used() {
            for j in 0..model.robot.n_joints() {
                let limit = model.velocity_limit_rad_s[j] * model.period_s;
                report.largest_target_offset_ratio = report
                    .largest_target_offset_ratio
                    .max((t[j] - used[j]).abs() / limit);
            }
        }
        let held = out.report.faults.contains(FaultFlags::HOLD);
        report.holds += u64::from(held);
        report.solved_ticks += u64::from(!held);
        last_target = Some(t);
        target = t;
    }
    report.seconds = started.elapsed().as_secs_f64();
    report.ticks_per_s = options.ticks as f64 / report.seconds.max(1e-9);
    let h = &hist.hist;
    report.tick_ns_p50 = h.value_at_quantile(0.5);
    report.tick_ns_p99 = h.value_at_quantile(0.99);
    report.tick_ns_p999 = h.value_at_quantile(0.999);
    report.tick_ns_max = h.max();
    report.bad_share = report.bad_sent.total() as f64 / samples.max(1) as f64;
    report.sensor_rejects = *supervisor.sensor_rejects();
    report.gait_rejects = *supervisor.gait_rejects();
    report.obstacle_rejects = *supervisor.obstacle_rejects();
    report.clarabel_ticks = supervisor.counters().clarabel_ticks;
    report.tick_ns = Some(hist);
    Ok(report)
}
