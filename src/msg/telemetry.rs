//! `TelemetryV2`: one sample per controller tick for `sidestep monitor`,
//! published on `sidestep/telemetry`.
//!
//! V2 (over V1): `snapshot_to_target_ns`, `present_collision_rows`, absent pairs at +∞ instead of 0, the loop's
//! stage timings, the snapshot and target timestamps, `implausible` rejects and
//! `relaxed_ticks`.

use core::mem::offset_of;

use iceoryx2::prelude::ZeroCopySend;

use super::{check, MessageHeader, MsgField, RejectCounters, RejectReason, WireMessage};
use super::{SolvePath, SolverStatus, MAX_OBSTACLES, MAX_PAIRS};
use crate::control::FaultFlags;

/// Timing, solver outcome, pair distances and fault counters of one tick
/// (856 bytes). Counters are totals since the controller started.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("sidestep::TelemetryV2")]
pub struct TelemetryV2 {
    /// Common header; `source_timestamp_ns` is the tick's wake-up time.
    pub header: MessageHeader,
    /// Controller tick counter (0 at the first tick).
    pub tick: u64,
    /// Control period (ns).
    pub period_ns: u64,
    /// Wake-up time minus the scheduled release time (ns); negative if early.
    pub wake_latency_ns: i64,
    /// Time from wake-up to the end of the tick's computation (ns): the loop body.
    pub compute_ns: u64,
    /// Deadline minus the end of the tick (ns); negative when the deadline was
    /// missed.
    pub end_to_deadline_ns: i64,
    /// Age at this tick of the last accepted sensor snapshot, stale or not (ns);
    /// `i64::MAX` before the first.
    pub sensor_age_ns: i64,
    /// Age at this tick of the last accepted gait reference (ns); `i64::MAX` before the first.
    pub gait_age_ns: i64,
    /// Age at this tick of the last accepted obstacle set (ns); `i64::MAX` before the first.
    pub obstacles_age_ns: i64,
    /// Ticks that ended after their deadline (total).
    pub deadline_misses: u64,
    /// Release times skipped when re-anchoring after a stall (total).
    pub missed_cycles: u64,
    /// [`FaultFlags`] bits raised this tick.
    pub fault_flags: u32,
    /// Outcome of this tick's QP, a [`SolverStatus`] code.
    pub solver_status: u8,
    /// How the targets were produced, a [`SolvePath`] code.
    pub solve_path: u8,
    /// Interior-point iterations of the Clarabel solve (0 on the warm path).
    pub solver_iterations: u16,
    /// Number of pair slots: 7 self pairs + 3 × `max_obstacles` of the controller's
    /// config (31 for COMAN), whether the obstacle slots are in use or not.
    pub pair_count: u32,
    /// Obstacle slots in use this tick (the nearest obstacles in the legs' reach;
    /// 0 in double support, where obstacle rows are off).
    pub obstacle_count: u32,
    /// Smallest distance over the evaluated pairs (m); +∞ when none.
    pub min_distance_m: f64,
    /// Distance of every pair slot (m, negative when volumes overlap), in the
    /// controller's pair order: the 7 self pairs of `[collision].pairs`, then
    /// `obstacle_segments` against each obstacle slot. A slot not evaluated this tick
    /// (bit clear in `present_collision_rows`) holds +∞; entries from `pair_count`
    /// on are zero.
    pub pair_distance_m: [f64; MAX_PAIRS],
    /// Bit i set when pair i's collision row is active at the QP solution.
    pub active_collision_rows: u64,
    /// Bit i set when pair i was evaluated this tick (self pairs always; obstacle
    /// slots while in use).
    pub present_collision_rows: u64,
    /// Bit j set when joint j's lower velocity bound is active.
    pub active_lower_bounds: u16,
    /// Bit j set when joint j's upper velocity bound is active.
    pub active_upper_bounds: u16,
    /// Snapshot-to-target latency (ns): `targets_publish_timestamp_ns −
    /// sensor_source_timestamp_ns`, saturating at `u32::MAX` (4.29 s); 0 when the
    /// tick published no target.
    pub snapshot_to_target_ns: u32,
    /// Loop stage: receiving and checking the three inputs (ns).
    pub receive_ns: u32,
    /// Loop stage: the supervisor (ns).
    pub supervise_ns: u32,
    /// Loop stage: the tick up to the solve: kinematics, distances, the QP's data (ns).
    pub assemble_ns: u32,
    /// Loop stage: the solve, integration and eq 31 (ns).
    pub solve_ns: u32,
    /// Loop stage: publishing targets and the landing update (ns).
    pub publish_ns: u32,
    /// Explicit padding, zero.
    pub _pad1: u32,
    /// `source_timestamp_ns` of the snapshot this tick's targets were computed from
    /// (ns; 0 before the first).
    pub sensor_source_timestamp_ns: u64,
    /// When this tick's joint targets were handed to iceoryx2 (ns; 0 when none was
    /// published). Minus `sensor_source_timestamp_ns`: snapshot-to-target latency.
    pub targets_publish_timestamp_ns: u64,
    /// Rejected sensor snapshots per reason (total).
    pub sensor_rejects: RejectCounters,
    /// Rejected gait references per reason (total).
    pub gait_rejects: RejectCounters,
    /// Rejected obstacle sets per reason (total).
    pub obstacle_rejects: RejectCounters,
    /// Published targets that were holds (total; ticks before the first valid
    /// snapshot publish nothing and are not counted).
    pub hold_ticks: u64,
    /// Ticks whose QP failed: infeasible, numerical error or iteration limit (total,
    /// including those the relaxed solve then answered).
    pub qp_failures: u64,
    /// Ticks answered by the relaxed solve (RELAXED; total).
    pub relaxed_ticks: u64,
    /// Ticks solved by Clarabel (total).
    pub clarabel_ticks: u64,
    /// Ticks solved on the warm active-set path (total).
    pub warm_ticks: u64,
    /// Joint-target samples published (total): one per tick once a valid snapshot arrived.
    pub targets_published: u64,
    /// Heap allocations inside the loop on ticks that never reached Clarabel (total;
    /// the goal, and the measured value, is 0).
    pub allocations_other_ticks: u64,
    /// Heap allocations inside the loop on ticks that called Clarabel (total; Clarabel
    /// 0.11 allocates in its timers once per solve).
    pub allocations_clarabel_ticks: u64,
}

const _: () = {
    assert!(
        MAX_PAIRS <= 64,
        "active_collision_rows holds one bit per pair"
    );
    assert!(
        super::MAX_JOINTS <= 16,
        "active_*_bounds hold one bit per joint"
    );
    assert!(core::mem::size_of::<TelemetryV2>() == 856);
    assert!(core::mem::align_of::<TelemetryV2>() == 8);
    assert!(offset_of!(TelemetryV2, tick) == 40);
    assert!(offset_of!(TelemetryV2, wake_latency_ns) == 56);
    assert!(offset_of!(TelemetryV2, deadline_misses) == 104);
    assert!(offset_of!(TelemetryV2, fault_flags) == 120);
    assert!(offset_of!(TelemetryV2, solver_status) == 124);
    assert!(offset_of!(TelemetryV2, solve_path) == 125);
    assert!(offset_of!(TelemetryV2, solver_iterations) == 126);
    assert!(offset_of!(TelemetryV2, pair_count) == 128);
    assert!(offset_of!(TelemetryV2, min_distance_m) == 136);
    assert!(offset_of!(TelemetryV2, pair_distance_m) == 144);
    assert!(offset_of!(TelemetryV2, active_collision_rows) == 584);
    assert!(offset_of!(TelemetryV2, present_collision_rows) == 592);
    assert!(offset_of!(TelemetryV2, receive_ns) == 608);
    assert!(offset_of!(TelemetryV2, sensor_source_timestamp_ns) == 632);
    assert!(offset_of!(TelemetryV2, sensor_rejects) == 648);
    assert!(offset_of!(TelemetryV2, gait_rejects) == 696);
    assert!(offset_of!(TelemetryV2, obstacle_rejects) == 744);
    assert!(offset_of!(TelemetryV2, hold_ticks) == 792);
    assert!(offset_of!(TelemetryV2, warm_ticks) == 824);
    assert!(offset_of!(TelemetryV2, allocations_clarabel_ticks) == 848);
};

impl TelemetryV2 {
    /// All bytes zero.
    #[must_use]
    pub const fn zeroed() -> Self {
        Self {
            header: MessageHeader::zeroed(),
            tick: 0,
            period_ns: 0,
            wake_latency_ns: 0,
            compute_ns: 0,
            end_to_deadline_ns: 0,
            sensor_age_ns: 0,
            gait_age_ns: 0,
            obstacles_age_ns: 0,
            deadline_misses: 0,
            missed_cycles: 0,
            fault_flags: 0,
            solver_status: 0,
            solve_path: 0,
            solver_iterations: 0,
            pair_count: 0,
            obstacle_count: 0,
            min_distance_m: 0.0,
            pair_distance_m: [0.0; MAX_PAIRS],
            active_collision_rows: 0,
            present_collision_rows: 0,
            active_lower_bounds: 0,
            active_upper_bounds: 0,
            snapshot_to_target_ns: 0,
            receive_ns: 0,
            supervise_ns: 0,
            assemble_ns: 0,
            solve_ns: 0,
            publish_ns: 0,
            _pad1: 0,
            sensor_source_timestamp_ns: 0,
            targets_publish_timestamp_ns: 0,
            sensor_rejects: RejectCounters::zeroed(),
            gait_rejects: RejectCounters::zeroed(),
            obstacle_rejects: RejectCounters::zeroed(),
            hold_ticks: 0,
            qp_failures: 0,
            relaxed_ticks: 0,
            clarabel_ticks: 0,
            warm_ticks: 0,
            targets_published: 0,
            allocations_other_ticks: 0,
            allocations_clarabel_ticks: 0,
        }
    }

    /// Checks version, timestamps, counts within capacity, the path and status
    /// codes, no used pair distance NaN or −∞ (absent ones are +∞), and
    /// `min_distance_m` not NaN.
    pub fn validate(&self) -> Result<(), RejectReason> {
        self.header.validate()?;
        let n = check::count(MsgField::PairCount, self.pair_count, MAX_PAIRS)?;
        check::count(MsgField::ObstacleCount, self.obstacle_count, MAX_OBSTACLES)?;
        check::code(MsgField::SolverStatus, self.solver_status, 0, |v| {
            SolverStatus::from_u8(v).is_some()
        })?;
        check::code(MsgField::SolvePath, self.solve_path, 0, |v| {
            SolvePath::from_u8(v).is_some()
        })?;
        for (i, d) in self.pair_distance_m_used_n(n).iter().enumerate() {
            if d.is_nan() || *d == f64::NEG_INFINITY {
                return Err(RejectReason::NonFinite {
                    field: MsgField::PairDistanceM,
                    index: u16::try_from(i).unwrap_or(u16::MAX),
                });
            }
        }
        if self.min_distance_m.is_nan() {
            return Err(RejectReason::NonFinite {
                field: MsgField::MinDistanceM,
                index: 0,
            });
        }
        Ok(())
    }

    /// The fault bits as [`FaultFlags`].
    #[must_use]
    pub const fn faults(&self) -> FaultFlags {
        FaultFlags(self.fault_flags)
    }

    /// The used pair slots (m): the first `pair_count`, clamped to [`MAX_PAIRS`];
    /// absent slots are +∞.
    #[must_use]
    pub fn pair_distance_m_used(&self) -> &[f64] {
        self.pair_distance_m_used_n(self.pair_count as usize)
    }

    fn pair_distance_m_used_n(&self, n: usize) -> &[f64] {
        self.pair_distance_m.get(..n.min(MAX_PAIRS)).unwrap_or(&[])
    }
}

impl Default for TelemetryV2 {
    /// Current version, no pairs (`min_distance_m` = +∞), no inputs yet (ages
    /// `i64::MAX`), all counters zero.
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            sensor_age_ns: i64::MAX,
            gait_age_ns: i64::MAX,
            obstacles_age_ns: i64::MAX,
            min_distance_m: f64::INFINITY,
            ..Self::zeroed()
        }
    }
}

impl WireMessage for TelemetryV2 {
    const TYPE_NAME: &'static str = "sidestep::TelemetryV2";
    fn header(&self) -> &MessageHeader {
        &self.header
    }
    fn header_mut(&mut self) -> &mut MessageHeader {
        &mut self.header
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::arbitrary;
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn default_is_valid_and_used_distances_are_checked() {
        let mut t = TelemetryV2::default();
        assert_eq!(t.validate(), Ok(()));
        t.pair_count = 7;
        t.pair_distance_m[8] = f64::NAN;
        t.pair_distance_m[5] = f64::INFINITY;
        assert_eq!(
            t.validate(),
            Ok(()),
            "unused entries and absent (+inf) slots pass"
        );
        t.pair_distance_m[6] = f64::NEG_INFINITY;
        assert_eq!(
            t.validate(),
            Err(RejectReason::NonFinite {
                field: MsgField::PairDistanceM,
                index: 6
            })
        );
        assert_eq!(t.pair_distance_m_used().len(), 7);
        t.pair_count = MAX_PAIRS as u32 + 1;
        assert!(matches!(t.validate(), Err(RejectReason::BadCount { .. })));
        assert_eq!(t.pair_distance_m_used().len(), MAX_PAIRS);
    }

    #[test]
    fn type_name_matches_the_derive() {
        // SAFETY: calling `type_name` has no precondition.
        let derived = unsafe { <TelemetryV2 as ZeroCopySend>::type_name() };
        assert_eq!(derived, TelemetryV2::TYPE_NAME);
    }

    proptest! {
        /// Whatever the bytes, a sample that validates has its used fields in range.
        #[test]
        fn accepted_samples_are_in_range(bytes in proptest::collection::vec(any::<u8>(), 856), pairs in 0u32..70, valid_header in any::<bool>()) {
            let mut t: TelemetryV2 = arbitrary(&bytes);
            if valid_header {
                t.header = MessageHeader::default();
                t.pair_count = pairs;
            }
            if t.validate().is_ok() {
                prop_assert_eq!(t.header.format_version, super::super::FORMAT_VERSION);
                prop_assert!(t.header.publisher_epoch != 0);
                prop_assert!(t.pair_count as usize <= MAX_PAIRS);
                prop_assert!(t.obstacle_count as usize <= MAX_OBSTACLES);
                prop_assert!(SolverStatus::from_u8(t.solver_status).is_some());
                prop_assert!(SolvePath::from_u8(t.solve_path).is_some());
                prop_assert!(t.pair_distance_m_used().iter().all(|d| !d.is_nan() && *d > f64::NEG_INFINITY));
                prop_assert!(!t.min_distance_m.is_nan());
            }
        }
    }
}
