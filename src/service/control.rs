//! `sidestep control`: the real-time service. One thread, pinned, every port made
//! before the first tick; each tick reads the newest inputs, validates them, runs
//! the pure tick and publishes joint targets, landing updates and telemetry.
//!
//! The loop never allocates (measured every tick by the counting allocator of the
//! `sidestep` binary, and published), never waits on a WaitSet, never writes a file.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use super::alloc_counter::{allocations, counting_active};
use super::convert::{
    gait_input_from_msg, joints_from_snapshot, landing_from_output, obstacle_set_from_msg,
    targets_from_output, wire_solve_path, wire_solver_status,
};
use super::input::InputChannel;
use crate::config::LoadedConfig;
use crate::control::{
    tick, ControllerModel, FaultFlags, GaitInput, ObstacleSet, TickInputs, TickOutput,
    TickWorkspace,
};
use crate::ipc::{self, IpcNode, LatestPublisher};
use crate::model::JointVector;
use crate::msg::{
    fresh_publisher_epoch, GaitReferenceV1, JointRanges, JointTargetsV1, LandingUpdateV1,
    MessageHeader, ObstaclesV1, SensorSnapshotV1, TelemetryV1, MAX_PAIRS,
};
use crate::qp::SolvePath;
use crate::rt::{self, DeadlineAccounting, PeriodicTimer, RtConfig, TickTiming};

/// How to run the service.
#[derive(Clone, Debug)]
pub struct ControlOptions {
    pub prefix: String,
    /// Stop after this many ticks (None: until SIGINT/SIGTERM).
    pub max_ticks: Option<u64>,
    /// Tick period (ns); the config's period unless overridden.
    pub period_ns: u64,
    /// Before the first tick, wait this long (s) for the sensor and gait publishers
    /// so their shared memory is mapped outside the loop (0: don't wait).
    pub connect_timeout_s: f64,
    pub rt: RtConfig,
}

/// What the service did, printed (and written as JSON) at exit.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ControlSummary {
    pub ticks: u64,
    pub targets_published: u64,
    pub deadline_misses: u64,
    pub missed_cycles: u64,
    pub hold_ticks: u64,
    pub stale_sensor_ticks: u64,
    pub qp_failures: u64,
    pub clarabel_ticks: u64,
    pub warm_ticks: u64,
    pub allocation_counting: bool,
    pub allocations_other_ticks: u64,
    pub allocations_clarabel_ticks: u64,
    /// The first ticks that allocated: (tick, allocations, reached Clarabel).
    pub allocating_ticks: Vec<(u64, u64, bool)>,
    pub sensor_rejects: RejectSummary,
    pub gait_rejects: RejectSummary,
    pub obstacle_rejects: RejectSummary,
    pub min_distance_m: f64,
    pub worst_compute_ns: u64,
    pub worst_wake_latency_ns: i64,
    pub rt_warnings: Vec<String>,
}

/// Rejected samples of one channel by reason.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RejectSummary {
    pub non_finite: u64,
    pub out_of_range: u64,
    pub wrong_version: u64,
    pub sequence: u64,
    pub stale: u64,
}

impl From<&crate::msg::RejectCounters> for RejectSummary {
    fn from(c: &crate::msg::RejectCounters) -> Self {
        Self {
            non_finite: c.non_finite,
            out_of_range: c.out_of_range,
            wrong_version: c.wrong_version,
            sequence: c.sequence,
            stale: c.stale,
        }
    }
}

/// How many allocating ticks the summary lists.
const ALLOCATING_TICKS_KEPT: usize = 32;

/// Numbered publisher: stamps each sample's header.
struct Stamped<T: ipc::IpcPayload> {
    port: LatestPublisher<T>,
    sequence: u64,
}

impl<T: ipc::IpcPayload + crate::msg::WireMessage> Stamped<T> {
    fn send(&mut self, epoch: u64, source_ns: u64, sample: &mut T) {
        self.sequence += 1;
        *sample.header_mut() =
            MessageHeader::new(self.sequence, epoch, source_ns, rt::monotonic_ns());
        // A failed send (no shared memory left) is not retried: the next tick sends anew.
        let _ = self.port.publish(sample);
    }
}

/// The service: model, workspace, ports and message buffers, all made in `new`.
pub struct ControlService {
    model: ControllerModel,
    ws: TickWorkspace,
    out: TickOutput,
    sensors: InputChannel<SensorSnapshotV1>,
    gait: InputChannel<GaitReferenceV1>,
    obstacles: InputChannel<ObstaclesV1>,
    targets_port: Stamped<JointTargetsV1>,
    landing_port: Stamped<LandingUpdateV1>,
    telemetry_port: Stamped<TelemetryV1>,
    ranges: JointRanges,
    q: JointVector,
    gait_input: GaitInput,
    obstacle_set: ObstacleSet,
    targets: JointTargetsV1,
    landing: LandingUpdateV1,
    telemetry: TelemetryV1,
    epoch: u64,
    summary: ControlSummary,
    period_ns: u64,
    ever_measured: bool,
    last_deadline_missed: bool,
    // Field order is drop order: ports above, the node last.
    _node: IpcNode,
}

fn secs_to_ns(s: f64) -> u64 {
    (s * 1e9).round().max(0.0) as u64
}

impl ControlService {
    /// Builds everything the loop needs and opens every port.
    pub fn new(loaded: &LoadedConfig, options: &ControlOptions) -> Result<Self, String> {
        let model = ControllerModel::from_config(loaded).map_err(|e| e.to_string())?;
        let ws = TickWorkspace::new(&model).map_err(|e| e.to_string())?;
        let out = TickOutput::new(model.n_rows());
        let node = IpcNode::new(&options.prefix, "sidestep_control").map_err(|e| e.to_string())?;
        let svc = &loaded.config.service;
        let e = |e: ipc::IpcError| e.to_string();
        let sensors = InputChannel::new(
            node.subscriber(&ipc::SENSORS).map_err(e)?,
            SensorSnapshotV1::zeroed(),
            secs_to_ns(svc.stale_after_s),
        );
        let gait = InputChannel::new(
            node.subscriber(&ipc::GAIT_REF).map_err(e)?,
            GaitReferenceV1::zeroed(),
            secs_to_ns(svc.gait_stale_after_s),
        );
        let obstacles = InputChannel::new(
            node.subscriber(&ipc::OBSTACLES).map_err(e)?,
            ObstaclesV1::zeroed(),
            secs_to_ns(svc.obstacles_stale_after_s),
        );
        let targets_port = Stamped {
            port: node.publisher(&ipc::JOINT_TARGETS).map_err(e)?,
            sequence: 0,
        };
        let landing_port = Stamped {
            port: node.publisher(&ipc::LANDING).map_err(e)?,
            sequence: 0,
        };
        let telemetry_port = Stamped {
            port: node.publisher(&ipc::TELEMETRY).map_err(e)?,
            sequence: 0,
        };
        let ranges = super::accepted_joint_ranges(&model)?;
        let mut telemetry = TelemetryV1::zeroed();
        telemetry.period_ns = options.period_ns;
        telemetry.pair_count = u32::try_from(model.n_rows().min(MAX_PAIRS)).unwrap_or(0);
        Ok(Self {
            gait_input: crate::scenario::gait_input_from_sample(&Default::default()),
            model,
            ws,
            out,
            sensors,
            gait,
            obstacles,
            targets_port,
            landing_port,
            telemetry_port,
            ranges,
            q: JointVector::zeros(),
            obstacle_set: ObstacleSet::default(),
            targets: JointTargetsV1::zeroed(),
            landing: LandingUpdateV1::zeroed(),
            telemetry,
            epoch: fresh_publisher_epoch(),
            summary: ControlSummary {
                min_distance_m: f64::INFINITY,
                allocating_ticks: Vec::with_capacity(ALLOCATING_TICKS_KEPT),
                ..Default::default()
            },
            period_ns: options.period_ns,
            ever_measured: false,
            last_deadline_missed: false,
            _node: node,
        })
    }

    /// Connects every port to the peers present, waiting up to `timeout_s` for a
    /// first sensor and gait sample: mapping a peer's shared memory allocates, and
    /// must happen before the loop. Returns whether both inputs were seen.
    pub fn connect(&mut self, timeout_s: f64, stop: &AtomicBool) -> bool {
        let deadline = rt::monotonic_ns() + secs_to_ns(timeout_s);
        loop {
            for ok in [
                self.sensors.update_connections(),
                self.gait.update_connections(),
                self.obstacles.update_connections(),
                self.targets_port.port.update_connections(),
                self.landing_port.port.update_connections(),
                self.telemetry_port.port.update_connections(),
            ] {
                let _ = ok;
            }
            let ranges = &self.ranges;
            let (s, _) = self.sensors.poll(|m| m.validate(ranges));
            let (g, now) = self.gait.poll(|m| m.validate());
            let _ = self.obstacles.poll(|m| m.validate());
            if (s.fresh && g.fresh) || now >= deadline || stop.load(Ordering::Relaxed) {
                return s.fresh && g.fresh;
            }
            rt::sleep_until_ns(now + 1_000_000);
        }
    }

    /// Runs until `stop` is set or `max_ticks` have run. Enters RT mode first.
    pub fn run(&mut self, options: &ControlOptions, stop: &AtomicBool) -> ControlSummary {
        if options.connect_timeout_s > 0.0 && !self.connect(options.connect_timeout_s, stop) {
            eprintln!(
                "sidestep control: warning: no sensor or gait sample within {} s; starting anyway (peers connecting later cost one allocation burst each)",
                options.connect_timeout_s
            );
        }
        let report = rt::enter_rt(&options.rt);
        self.summary.rt_warnings = report.warnings.iter().map(|w| w.to_string()).collect();
        for w in &self.summary.rt_warnings {
            eprintln!("sidestep control: warning: {w}");
        }
        let mut timer = PeriodicTimer::new(self.period_ns, rt::monotonic_ns() + self.period_ns);
        let mut accounting = DeadlineAccounting::new(self.period_ns);
        let max = options.max_ticks.unwrap_or(u64::MAX);
        let mut ticks = 0u64;
        while !stop.load(Ordering::Relaxed) && ticks < max {
            let timing = timer.wait_next();
            let allocations_before = allocations();
            let reached_clarabel = self.step(&timing);
            let end_ns = rt::monotonic_ns();
            let record = accounting.end_tick(&timing, end_ns);
            self.last_deadline_missed = record.deadline_missed;
            self.publish_telemetry(&timing, &record, end_ns);
            let allocated = allocations().saturating_sub(allocations_before);
            let kept = &mut self.summary.allocating_ticks;
            // Capacity reserved at start-up: pushing never reallocates.
            if allocated > 0 && kept.len() < ALLOCATING_TICKS_KEPT {
                kept.push((timing.tick, allocated, reached_clarabel));
            }
            if reached_clarabel {
                self.summary.allocations_clarabel_ticks += allocated;
            } else {
                self.summary.allocations_other_ticks += allocated;
            }
            ticks += 1;
        }
        rt::leave_rt(&report);
        let d = accounting.summary();
        let s = &mut self.summary;
        s.ticks = d.ticks;
        s.deadline_misses = d.deadline_misses;
        s.missed_cycles = d.missed_cycles;
        s.worst_compute_ns = d.worst_compute_ns;
        s.worst_wake_latency_ns = d.worst_wake_latency_ns;
        s.allocation_counting = counting_active();
        s.sensor_rejects = (&self.sensors.rejects).into();
        s.gait_rejects = (&self.gait.rejects).into();
        s.obstacle_rejects = (&self.obstacles.rejects).into();
        s.targets_published = self.targets_port.sequence;
        self.summary.clone()
    }

    /// One tick of I/O around the pure tick. Returns whether Clarabel was called.
    fn step(&mut self, timing: &TickTiming) -> bool {
        let mut faults = FaultFlags::NONE;
        if self.last_deadline_missed {
            faults |= FaultFlags::DEADLINE_MISS;
        }
        let ranges = &self.ranges;
        let (s, t_sensor) = self.sensors.poll(|m| m.validate(ranges));
        let (g, t_gait) = self.gait.poll(|m| m.validate());
        let (o, now) = self.obstacles.poll(|m| m.validate());
        for (rejected, flag) in [
            (s.rejected, FaultFlags::SENSOR_REJECTED),
            (g.rejected, FaultFlags::GAIT_REJECTED),
            (o.rejected, FaultFlags::OBSTACLES_REJECTED),
        ] {
            if rejected {
                faults |= flag;
            }
        }
        let q = if s.fresh {
            joints_from_snapshot(self.sensors.sample(), &mut self.q);
            self.ever_measured = true;
            Some(&self.q)
        } else {
            faults |= FaultFlags::STALE_SENSOR;
            self.summary.stale_sensor_ticks += 1;
            None
        };
        let gait = if g.fresh {
            self.gait_input = gait_input_from_msg(self.gait.sample());
            Some(&self.gait_input)
        } else {
            None
        };
        if o.fresh {
            if !obstacle_set_from_msg(
                self.obstacles.sample(),
                self.model.max_obstacles,
                &mut self.obstacle_set,
            ) {
                faults |= FaultFlags::OBSTACLES_TRUNCATED;
            }
        } else {
            if !self.obstacle_set.is_empty() {
                faults |= FaultFlags::STALE_OBSTACLES;
            }
            self.obstacle_set.clear();
        }
        let inputs = TickInputs {
            q_rad: q,
            gait,
            obstacles: &self.obstacle_set,
            input_faults: faults,
        };
        tick(&self.model, &mut self.ws, &inputs, &mut self.out);
        let report = &self.out.report;
        let reached_clarabel = report.qp.path == SolvePath::Clarabel || report.qp.iterations > 0;
        let sm = &mut self.summary;
        match report.qp.path {
            SolvePath::Warm | SolvePath::WarmCorrected => sm.warm_ticks += 1,
            SolvePath::Clarabel => sm.clarabel_ticks += 1,
            SolvePath::Relaxed | SolvePath::Failed => {}
        }
        if report.faults.contains(FaultFlags::HOLD) {
            sm.hold_ticks += 1;
        }
        if report.faults.0
            & (FaultFlags::QP_INFEASIBLE
                | FaultFlags::QP_NUMERICAL_ERROR
                | FaultFlags::QP_ITERATION_LIMIT)
                .0
            != 0
        {
            sm.qp_failures += 1;
        }
        sm.min_distance_m = sm.min_distance_m.min(report.min_distance_m);
        // No target before the first valid snapshot: there is no pose to hold yet.
        if self.ever_measured {
            targets_from_output(
                &self.out,
                timing.tick,
                self.sensors.header().sequence,
                &mut self.targets,
            );
            self.targets_port
                .send(self.epoch, timing.wake_ns, &mut self.targets);
        }
        if self.out.landing_active {
            landing_from_output(
                &self.out,
                self.gait_input.swing_leg.unwrap_or(0),
                timing.tick,
                &mut self.landing,
            );
            self.landing_port
                .send(self.epoch, timing.wake_ns, &mut self.landing);
        }
        let t = &mut self.telemetry;
        t.sensor_age_ns = self.sensors.age_ns(t_sensor);
        t.gait_age_ns = self.gait.age_ns(t_gait);
        t.obstacles_age_ns = self.obstacles.age_ns(now);
        reached_clarabel
    }

    fn publish_telemetry(&mut self, timing: &TickTiming, record: &rt::TickRecord, end_ns: u64) {
        let report = &self.out.report;
        let sm = &self.summary;
        let t = &mut self.telemetry;
        t.tick = timing.tick;
        t.wake_latency_ns = timing.wake_latency_ns;
        t.compute_ns = end_ns.saturating_sub(timing.wake_ns);
        t.end_to_deadline_ns = record.end_minus_deadline_ns.saturating_neg();
        t.deadline_misses += u64::from(record.deadline_missed);
        t.missed_cycles += record.missed_cycles;
        t.fault_flags = report.faults.0;
        let held = report.faults.contains(FaultFlags::HOLD);
        t.solve_path = wire_solve_path(report.qp.path, held);
        t.solver_status = wire_solver_status(
            report.qp.status,
            report.qp.path != SolvePath::Failed || report.qp.iterations > 0,
        );
        t.solver_iterations = u16::try_from(report.qp.iterations).unwrap_or(u16::MAX);
        t.obstacle_count = u32::try_from(self.obstacle_set.len()).unwrap_or(0);
        t.min_distance_m = report.min_distance_m;
        let mut active = 0u64;
        for (i, slot) in t.pair_distance_m.iter_mut().enumerate() {
            let present = report.row_present.get(i).copied().unwrap_or(false);
            *slot = if present {
                report.row_distance_m.get(i).copied().unwrap_or(0.0)
            } else {
                0.0
            };
            if report.row_active.get(i).copied().unwrap_or(false) && i < 64 {
                active |= 1 << i;
            }
        }
        t.active_collision_rows = active;
        let bits = |b: &[bool; 12]| {
            b.iter()
                .enumerate()
                .fold(0u16, |acc, (i, x)| acc | (u16::from(*x) << i))
        };
        t.active_lower_bounds = bits(&report.bound_active_lower);
        t.active_upper_bounds = bits(&report.bound_active_upper);
        t.sensor_rejects = self.sensors.rejects;
        t.gait_rejects = self.gait.rejects;
        t.obstacle_rejects = self.obstacles.rejects;
        t.hold_ticks = sm.hold_ticks;
        t.qp_failures = sm.qp_failures;
        t.clarabel_ticks = sm.clarabel_ticks;
        t.warm_ticks = sm.warm_ticks;
        t.targets_published = self.targets_port.sequence;
        t.allocations_other_ticks = sm.allocations_other_ticks;
        t.allocations_clarabel_ticks = sm.allocations_clarabel_ticks;
        self.telemetry_port
            .send(self.epoch, timing.wake_ns, &mut self.telemetry);
    }
}
