//! `sidestep control`: the real-time service. One thread, pinned, every port made
//! before the first tick; each tick polls the newest inputs, lets the pure
//! supervisor decide the fault rules, runs the pure tick and publishes joint
//! targets, landing updates and telemetry: poll → supervise → tick → publish.
//! Ticks are released by a [`Pacer`]: the controller's clock (`--trigger clock`)
//! or the HAL's `sensors_ready` event (`--trigger sensor`, see `pacing`).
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
use super::error::ServiceError;
use super::input::{poll_of, InputChannel};
use super::pacing::{Pacer, PacingCounts, SensorPacer, Trigger};
use crate::config::LoadedConfig;
use crate::control::{
    tick_staged, ControlCounters, ControllerModel, GaitInput, ObstacleSet, RejectCounts,
    Supervisor, SupervisorInputs, SupervisorReport, TickOutput, TickWorkspace,
};
use crate::ipc::{self, EventListener, EventNotifier, IpcNode, LatestPublisher};
use crate::model::JointVector;
use crate::msg::{
    fresh_publisher_epoch, GaitReferenceV1, JointRanges, JointTargetsV1, LandingUpdateV1,
    MessageHeader, ObstaclesV1, RejectCounters, SensorSnapshotV2, TelemetryV2, WireMessage,
    MAX_PAIRS,
};
use crate::qp::SolvePath;
use crate::rt::{self, DeadlineAccounting, PeriodicTimer, RtConfig, TickTiming};

/// How to run the service.
#[derive(Clone, Debug)]
pub struct ControlOptions {
    pub prefix: String,
    /// Stop after this many ticks (None: until SIGINT/SIGTERM).
    pub max_ticks: Option<u64>,
    /// Tick period (ns): both the timer's and the tick's integration step Δt (the
    /// config's `robot.period_s` unless overridden).
    pub period_ns: u64,
    /// Before the first tick, wait this long (s) for the sensor and gait publishers
    /// so their shared memory is mapped outside the loop (0: don't wait).
    pub connect_timeout_s: f64,
    /// What releases a tick: the clock (default) or the HAL's `sensors_ready`.
    pub trigger: Trigger,
    pub rt: RtConfig,
    /// Clock trigger: wake this long (ns) before each release to rehearse the tick
    /// (0: off; the config's `service.rehearse_lead_s`).
    pub rehearse_lead_ns: u64,
}

/// What the service did, printed (and written as JSON) at exit.
#[derive(Clone, Debug, Serialize)]
pub struct ControlSummary {
    pub ticks: u64,
    pub targets_published: u64,
    pub deadline_misses: u64,
    pub missed_cycles: u64,
    /// The supervisor's outcome totals (holds, stale ticks, QP failures, paths).
    #[serde(flatten)]
    pub outcome: ControlCounters,
    pub allocation_counting: bool,
    pub allocations_other_ticks: u64,
    pub allocations_clarabel_ticks: u64,
    /// The first ticks that allocated: (tick, allocations, reached Clarabel).
    pub allocating_ticks: Vec<(u64, u64, bool)>,
    pub sensor_rejects: RejectCounts,
    pub gait_rejects: RejectCounts,
    pub obstacle_rejects: RejectCounts,
    /// Samples received per channel (valid or not): sensors, gait, obstacles.
    pub received: [u64; 3],
    /// Solves of the active-set backend that ended on Clarabel (expected 0).
    pub solver_fallbacks: crate::qp::FallbackCounts,
    pub worst_compute_ns: u64,
    pub worst_wake_latency_ns: i64,
    /// The trigger the loop ran with.
    pub trigger: Trigger,
    /// Event ticks, timeouts and wait errors of `--trigger sensor`.
    pub pacing: PacingCounts,
    /// Ticks rehearsed before their release (`service.rehearse_lead_s`).
    pub rehearsals: u64,
    /// Largest snapshot-to-target latency (ns): target publish time minus the
    /// source time of its snapshot.
    pub worst_snapshot_to_target_ns: u64,
    pub rt_warnings: Vec<String>,
}

/// How many allocating ticks the summary lists.
const ALLOCATING_TICKS_KEPT: usize = 32;

/// Numbered publisher: stamps each sample's header.
struct Stamped<T: ipc::IpcPayload> {
    port: LatestPublisher<T>,
    sequence: u64,
}

impl<T: ipc::IpcPayload + WireMessage> Stamped<T> {
    /// Stamps and sends; returns the publish timestamp.
    fn send(&mut self, epoch: u64, source_ns: u64, sample: &mut T) -> u64 {
        self.sequence += 1;
        let now = rt::monotonic_ns();
        *sample.header_mut() = MessageHeader::new(self.sequence, epoch, source_ns, now);
        // A failed send (no shared memory left) is not retried: the next tick sends anew.
        let _ = self.port.publish(sample);
        now
    }
}

/// Wall-clock stamps of the loop's stages within one tick (ns).
#[derive(Clone, Copy, Debug, Default)]
struct Stages {
    received: u64,
    supervised: u64,
    assembled: u64,
    solved: u64,
    published: u64,
}

/// The service: model, workspace, ports and message buffers, all made in `new`.
pub struct ControlService {
    model: ControllerModel,
    ws: TickWorkspace,
    out: TickOutput,
    supervisor: Supervisor,
    report: SupervisorReport,
    sensors: InputChannel<SensorSnapshotV2>,
    gait: InputChannel<GaitReferenceV1>,
    obstacles: InputChannel<ObstaclesV1>,
    targets_port: Stamped<JointTargetsV1>,
    landing_port: Stamped<LandingUpdateV1>,
    telemetry_port: Stamped<TelemetryV2>,
    ranges: JointRanges,
    q_in: JointVector,
    gait_in: GaitInput,
    obstacles_in: ObstacleSet,
    targets: JointTargetsV1,
    landing: LandingUpdateV1,
    telemetry: TelemetryV2,
    epoch: u64,
    summary: ControlSummary,
    stages: Stages,
    targets_publish_ns: u64,
    period_ns: u64,
    last_deadline_missed: bool,
    /// `--trigger sensor`: the `sensors_ready` listener (moved into the pacer
    /// while `run` runs).
    sensors_ready: Option<EventListener>,
    /// `--trigger sensor`: `tick_done`, notified after each tick's telemetry so a
    /// lockstep gait node wakes on it instead of polling (nobody listens in real
    /// time, and a notify with no listener sends nothing). Its listeners are
    /// connected in `connect`; one that comes or goes later costs an allocation
    /// in that tick (iceoryx2 rebuilds its connection list), as a late publisher
    /// does.
    tick_done: Option<EventNotifier>,
    /// The sensor's stale margin (ns), added to the period for the event wait.
    sensor_stale_after_ns: u64,
    // Field order is drop order: ports above, the node last.
    _node: IpcNode,
}

impl ControlService {
    /// Builds everything the loop needs and opens every port. The model integrates
    /// with the service's period (`options.period_ns`), the same the timer uses.
    pub fn new(loaded: &LoadedConfig, options: &ControlOptions) -> Result<Self, ServiceError> {
        let mut model = ControllerModel::from_config(loaded)?;
        model.period_s = options.period_ns as f64 * 1e-9;
        let ws = TickWorkspace::new(&model)?;
        let out = TickOutput::new(model.n_rows());
        let supervisor = Supervisor::new(&model.supervision);
        let node = IpcNode::new(&options.prefix, "sidestep_control")?;
        let sensors =
            InputChannel::new(node.subscriber(&ipc::SENSORS)?, SensorSnapshotV2::zeroed());
        let gait = InputChannel::new(node.subscriber(&ipc::GAIT_REF)?, GaitReferenceV1::zeroed());
        let obstacles = InputChannel::new(node.subscriber(&ipc::OBSTACLES)?, ObstaclesV1::zeroed());
        let targets_port = Stamped {
            port: node.publisher(&ipc::JOINT_TARGETS)?,
            sequence: 0,
        };
        let landing_port = Stamped {
            port: node.publisher(&ipc::LANDING)?,
            sequence: 0,
        };
        let telemetry_port = Stamped {
            port: node.publisher(&ipc::TELEMETRY)?,
            sequence: 0,
        };
        let (sensors_ready, tick_done) = match options.trigger {
            Trigger::Clock => (None, None),
            Trigger::Sensor => (
                Some(node.listener(&ipc::SENSORS_READY)?),
                Some(node.notifier(&ipc::TICK_DONE)?),
            ),
        };
        let ranges = super::accepted_joint_ranges(&model)?;
        let telemetry = TelemetryV2 {
            period_ns: options.period_ns,
            pair_count: u32::try_from(model.n_rows().min(MAX_PAIRS)).unwrap_or(0),
            ..TelemetryV2::default()
        };
        Ok(Self {
            gait_in: crate::control::gait_input_from_sample(&Default::default()),
            summary: ControlSummary {
                ticks: 0,
                targets_published: 0,
                deadline_misses: 0,
                missed_cycles: 0,
                outcome: *supervisor.counters(),
                allocation_counting: false,
                allocations_other_ticks: 0,
                allocations_clarabel_ticks: 0,
                allocating_ticks: Vec::with_capacity(ALLOCATING_TICKS_KEPT),
                sensor_rejects: RejectCounts::default(),
                gait_rejects: RejectCounts::default(),
                obstacle_rejects: RejectCounts::default(),
                received: [0; 3],
                solver_fallbacks: Default::default(),
                worst_compute_ns: 0,
                worst_wake_latency_ns: 0,
                trigger: options.trigger,
                pacing: PacingCounts::default(),
                rehearsals: 0,
                worst_snapshot_to_target_ns: 0,
                rt_warnings: Vec::new(),
            },
            sensor_stale_after_ns: model.supervision.sensor_stale_after_ns,
            sensors_ready,
            tick_done,
            model,
            ws,
            out,
            supervisor,
            report: SupervisorReport::default(),
            sensors,
            gait,
            obstacles,
            targets_port,
            landing_port,
            telemetry_port,
            ranges,
            q_in: JointVector::zeros(),
            obstacles_in: ObstacleSet::default(),
            targets: JointTargetsV1::zeroed(),
            landing: LandingUpdateV1::zeroed(),
            telemetry,
            epoch: fresh_publisher_epoch(),
            stages: Stages::default(),
            targets_publish_ns: 0,
            period_ns: options.period_ns,
            last_deadline_missed: false,
            _node: node,
        })
    }

    /// The frozen model the loop runs (its `period_s` is the service's period).
    pub fn model(&self) -> &ControllerModel {
        &self.model
    }

    /// Connects every port to the peers present, waiting up to `timeout_s` until a
    /// sensor and a gait sample (valid or not) have been received: mapping a peer's
    /// shared memory allocates, and must happen before the loop. Returns the names of
    /// the channels that delivered nothing (empty when both did).
    pub fn connect(&mut self, timeout_s: f64, stop: &AtomicBool) -> Vec<&'static str> {
        let deadline = rt::monotonic_ns() + (timeout_s * 1e9).round().max(0.0) as u64;
        loop {
            for ok in [
                self.sensors.update_connections(),
                self.gait.update_connections(),
                self.obstacles.update_connections(),
                self.targets_port.port.update_connections(),
                self.landing_port.port.update_connections(),
                self.telemetry_port.port.update_connections(),
                self.tick_done
                    .as_ref()
                    .is_none_or(EventNotifier::update_connections),
            ] {
                let _ = ok;
            }
            // Judged like the loop's samples, so the first tick starts from them.
            self.report = self.poll_and_judge();
            let now = rt::monotonic_ns();
            let missing: Vec<&'static str> = [
                (self.sensors.received(), "sensors"),
                (self.gait.received(), "gait_ref"),
            ]
            .into_iter()
            .filter(|(n, _)| *n == 0)
            .map(|(_, name)| name)
            .collect();
            if missing.is_empty() || now >= deadline || stop.load(Ordering::Relaxed) {
                return missing;
            }
            rt::sleep_until_ns(now + 1_000_000);
        }
    }

    /// Runs until `stop` is set or `max_ticks` have run. Enters RT mode first.
    pub fn run(&mut self, options: &ControlOptions, stop: &AtomicBool) -> ControlSummary {
        if options.connect_timeout_s > 0.0 {
            let missing = self.connect(options.connect_timeout_s, stop);
            if !missing.is_empty() {
                eprintln!(
                    "sidestep control: warning: nothing received on {} within {} s; starting anyway (a publisher connecting later costs one allocation burst)",
                    missing.join(" and "),
                    options.connect_timeout_s
                );
            }
        }
        let report = rt::enter_rt(&options.rt);
        self.summary.rt_warnings = report.warnings.iter().map(|w| w.to_string()).collect();
        for w in &self.summary.rt_warnings {
            eprintln!("sidestep control: warning: {w}");
        }
        let mut pacer = match self.sensors_ready.take() {
            Some(listener) => {
                let mut p = SensorPacer::new(
                    listener,
                    self.period_ns,
                    self.sensor_stale_after_ns,
                    rt::monotonic_ns(),
                );
                // Announcements from the connect wait are old news.
                p.discard_pending();
                Pacer::Sensor(Box::new(p))
            }
            None => Pacer::Clock(PeriodicTimer::new(
                self.period_ns,
                rt::monotonic_ns() + self.period_ns,
            )),
        };
        // Sensor trigger: the deadline counts from the arrival (pacing.rs).
        let mut accounting = DeadlineAccounting::new(self.period_ns);
        let max = options.max_ticks.unwrap_or(u64::MAX);
        let mut ticks = 0u64;
        while !stop.load(Ordering::Relaxed) && ticks < max {
            let allocations_before = allocations();
            // Waking a little early to run the tick's data paths once brings its
            // working set back into the caches the 5 ms between ticks gave to other
            // work; the release itself stays on the deadline.
            // A wake-up that came too late to rehearse before the release is let go:
            // the release never waits for a rehearsal.
            if let Some(at_ns) = pacer.rehearse_at_ns(options.rehearse_lead_ns) {
                let latest_ns = at_ns + options.rehearse_lead_ns / 2;
                if rt::monotonic_ns() < at_ns {
                    rt::sleep_until_ns(at_ns);
                    if rt::monotonic_ns() < latest_ns {
                        self.ws.rehearse(&self.model);
                        self.summary.rehearsals += 1;
                    }
                }
            }
            let mut timing = pacer.wait_next();
            let reached_clarabel = self.step(&timing);
            if self.report.sensor.accepted
                && matches!(pacer, Pacer::Sensor(_))
                && timing.missed_cycles == 0
            {
                // Released by the snapshot's announcement: the wake-up latency is
                // the delivery time from the HAL's publish to this wake-up.
                timing.wake_latency_ns = rt::signed_difference_ns(
                    timing.wake_ns,
                    self.sensors.last_received_header().publish_timestamp_ns,
                );
            }
            let to_target_ns = match (self.targets_publish_ns, self.supervisor.sensor_stamp()) {
                (0, _) | (_, None) => 0,
                (published, Some(s)) => published.saturating_sub(s.source_ns).max(1),
            };
            self.telemetry.snapshot_to_target_ns = u32::try_from(to_target_ns).unwrap_or(u32::MAX);
            self.summary.worst_snapshot_to_target_ns =
                self.summary.worst_snapshot_to_target_ns.max(to_target_ns);
            let end_ns = rt::monotonic_ns();
            let record = accounting.end_tick(&timing, end_ns);
            self.last_deadline_missed = record.deadline_missed;
            self.publish_telemetry(&timing, &record, end_ns);
            if let Some(n) = &self.tick_done {
                // Best effort: a waiter that misses it falls back on its timeout.
                let _ = n.notify();
            }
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
        self.summary.trigger = pacer.trigger();
        self.summary.pacing = pacer.counts();
        if let Pacer::Sensor(p) = pacer {
            self.sensors_ready = Some(p.into_listener());
        }
        let d = accounting.summary();
        let s = &mut self.summary;
        s.ticks = d.ticks;
        s.deadline_misses = d.deadline_misses;
        s.missed_cycles = d.missed_cycles;
        s.worst_compute_ns = d.worst_compute_ns;
        s.worst_wake_latency_ns = d.worst_wake_latency_ns;
        s.allocation_counting = counting_active();
        s.outcome = *self.supervisor.counters();
        s.sensor_rejects = *self.supervisor.sensor_rejects();
        s.gait_rejects = *self.supervisor.gait_rejects();
        s.obstacle_rejects = *self.supervisor.obstacle_rejects();
        s.received = [
            self.sensors.received(),
            self.gait.received(),
            self.obstacles.received(),
        ];
        s.targets_published = self.targets_port.sequence;
        s.solver_fallbacks = self.ws.solver().fallbacks();
        self.summary.clone()
    }

    /// Receives and checks the three inputs and lets the supervisor judge them
    /// (the tick's inputs are then `self.supervisor.tick_inputs(&report)`).
    fn poll_and_judge(&mut self) -> SupervisorReport {
        let ranges = &self.ranges;
        let sensor = poll_of(
            self.sensors.receive(),
            |m| m.validate(ranges),
            joints_from_snapshot,
            &mut self.q_in,
        );
        let gait = poll_of(
            self.gait.receive(),
            GaitReferenceV1::validate,
            |m, g| *g = gait_input_from_msg(m),
            &mut self.gait_in,
        );
        let obstacles = poll_of(
            self.obstacles.receive(),
            ObstaclesV1::validate,
            obstacle_set_from_msg,
            &mut self.obstacles_in,
        );
        // The clock is read after the receives: a sample published a moment ago is
        // never taken for one from the future.
        let now_ns = rt::monotonic_ns();
        self.stages.received = now_ns;
        self.supervisor.judge(&SupervisorInputs {
            now_ns,
            sensor,
            gait,
            obstacles,
            previous_deadline_missed: self.last_deadline_missed,
        })
    }

    /// One tick: poll → supervise → tick → publish. Returns whether Clarabel was called.
    fn step(&mut self, timing: &TickTiming) -> bool {
        let report = self.poll_and_judge();
        let inputs = self.supervisor.tick_inputs(&report);
        let stages = &mut self.stages;
        stages.supervised = rt::monotonic_ns();
        let mut assembled_ns = 0;
        tick_staged(&self.model, &mut self.ws, &inputs, &mut self.out, || {
            assembled_ns = rt::monotonic_ns();
        });
        stages.assembled = assembled_ns;
        stages.solved = rt::monotonic_ns();
        self.report = report;

        let qp = self.out.report.qp;
        let reached_clarabel = qp.path == SolvePath::Clarabel || qp.iterations > 0;
        // No target until one is built from a fresh snapshot: before that there is
        // no pose to hold (a snapshot that went stale unused is not one).
        let stamp = self
            .supervisor
            .sensor_stamp()
            .filter(|_| self.out.has_target);
        self.targets_publish_ns = 0;
        if let Some(stamp) = stamp {
            let n_joints = self.model.robot.n_joints();
            targets_from_output(
                &self.out,
                n_joints,
                timing.tick,
                stamp.sequence,
                &mut self.targets,
            );
            self.targets_publish_ns =
                self.targets_port
                    .send(self.epoch, timing.wake_ns, &mut self.targets);
        }
        if self.out.landing_active {
            landing_from_output(
                &self.out,
                self.gait_in.swing_leg.unwrap_or(0),
                timing.tick,
                &mut self.landing,
            );
            self.landing_port
                .send(self.epoch, timing.wake_ns, &mut self.landing);
        }
        self.stages.published = rt::monotonic_ns();
        self.supervisor
            .record_outcome(&self.report, &self.out, stamp.is_some());
        reached_clarabel
    }

    fn publish_telemetry(&mut self, timing: &TickTiming, record: &rt::TickRecord, end_ns: u64) {
        let report = &self.out.report;
        let counters = self.supervisor.counters();
        let t = &mut self.telemetry;
        t.tick = timing.tick;
        t.wake_latency_ns = timing.wake_latency_ns;
        t.compute_ns = end_ns.saturating_sub(timing.wake_ns);
        t.end_to_deadline_ns = record.end_minus_deadline_ns.saturating_neg();
        t.deadline_misses += u64::from(record.deadline_missed);
        t.missed_cycles += record.missed_cycles;
        t.sensor_age_ns = self.report.sensor.age_ns;
        t.gait_age_ns = self.report.gait.age_ns;
        t.obstacles_age_ns = self.report.obstacles.age_ns;
        t.fault_flags = report.faults.0;
        let held = report.faults.contains(crate::control::FaultFlags::HOLD);
        t.solve_path = wire_solve_path(report.qp.path, held);
        t.solver_status = wire_solver_status(
            report.qp.status,
            report.qp.path != SolvePath::Failed || report.qp.iterations > 0,
        );
        // Clarabel's interior-point iterations, else the active-set steps (adds and
        // drops; 0 when the previous active set was already optimal).
        let iterations = if report.qp.path == SolvePath::Clarabel {
            report.qp.iterations
        } else {
            report.qp.corrections
        };
        t.solver_iterations = u16::try_from(iterations).unwrap_or(u16::MAX);
        t.obstacle_count = u32::try_from(report.obstacles_used).unwrap_or(0);
        t.min_distance_m = report.min_distance_m;
        let (mut active, mut present) = (0u64, 0u64);
        let pairs = usize::try_from(t.pair_count).unwrap_or(0);
        for (i, slot) in t.pair_distance_m.iter_mut().enumerate().take(pairs) {
            let here = report.row_present.get(i).copied().unwrap_or(false);
            *slot = if here {
                report
                    .row_distance_m
                    .get(i)
                    .copied()
                    .unwrap_or(f64::INFINITY)
            } else {
                f64::INFINITY
            };
            if here && i < 64 {
                present |= 1 << i;
            }
            if report.row_active.get(i).copied().unwrap_or(false) && i < 64 {
                active |= 1 << i;
            }
        }
        t.active_collision_rows = active;
        t.present_collision_rows = present;
        let bits = |b: &[bool; crate::model::MAX_JOINTS]| {
            b.iter()
                .enumerate()
                .fold(0u16, |acc, (i, x)| acc | (u16::from(*x) << i))
        };
        t.active_lower_bounds = bits(&report.bound_active_lower);
        t.active_upper_bounds = bits(&report.bound_active_upper);
        let st = &self.stages;
        let span = |a: u64, b: u64| u32::try_from(b.saturating_sub(a)).unwrap_or(u32::MAX);
        t.receive_ns = span(timing.wake_ns, st.received);
        t.supervise_ns = span(st.received, st.supervised);
        t.assemble_ns = span(st.supervised, st.assembled);
        t.solve_ns = span(st.assembled, st.solved);
        t.publish_ns = span(st.solved, st.published);
        t.sensor_source_timestamp_ns = self.supervisor.sensor_stamp().map_or(0, |s| s.source_ns);
        t.targets_publish_timestamp_ns = self.targets_publish_ns;
        t.sensor_rejects = RejectCounters::from(self.supervisor.sensor_rejects());
        t.gait_rejects = RejectCounters::from(self.supervisor.gait_rejects());
        t.obstacle_rejects = RejectCounters::from(self.supervisor.obstacle_rejects());
        t.hold_ticks = counters.hold_ticks;
        t.qp_failures = counters.qp_failures;
        t.relaxed_ticks = counters.relaxed_ticks;
        t.clarabel_ticks = counters.clarabel_ticks;
        t.warm_ticks = counters.warm_ticks;
        t.targets_published = self.targets_port.sequence;
        t.allocations_other_ticks = self.summary.allocations_other_ticks;
        t.allocations_clarabel_ticks = self.summary.allocations_clarabel_ticks;
        self.telemetry_port
            .send(self.epoch, timing.wake_ns, &mut self.telemetry);
    }
}
