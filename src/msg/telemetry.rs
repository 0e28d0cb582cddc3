//! `TelemetryV1`: one sample per controller tick for `sidestep monitor`,
//! published on `sidestep/telemetry`.

use core::mem::offset_of;

use iceoryx2::prelude::ZeroCopySend;

use super::{check, MessageHeader, MsgField, RejectCounters, RejectReason, WireMessage};
use super::{SolvePath, SolverStatus, MAX_OBSTACLES, MAX_PAIRS};
use crate::control::FaultFlags;

/// Timing, solver outcome, pair distances and fault counters of one tick
/// (776 bytes). Counters are totals since the controller started.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("sidestep::TelemetryV1")]
pub struct TelemetryV1 {
    /// Common header; `source_timestamp_ns` is the tick's wake-up time.
    pub header: MessageHeader,
    /// Controller tick counter (0 at the first tick).
    pub tick: u64,
    /// Control period (ns).
    pub period_ns: u64,
    /// Wake-up time minus the scheduled release time (ns); negative if early.
    pub wake_latency_ns: i64,
    /// Time from wake-up to the end of the tick's computation (ns).
    pub compute_ns: u64,
    /// Deadline minus the end of the tick (ns); negative when the deadline was
    /// missed.
    pub end_to_deadline_ns: i64,
    /// Age of the sensor snapshot used, at wake-up (ns); `i64::MAX` if none yet.
    pub sensor_age_ns: i64,
    /// Age of the gait reference used, at wake-up (ns); `i64::MAX` if none yet.
    pub gait_age_ns: i64,
    /// Age of the obstacle set used, at wake-up (ns); `i64::MAX` if none yet.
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
    /// Collision pairs evaluated (7 self pairs + 3 per obstacle).
    pub pair_count: u32,
    /// Obstacles in use this tick.
    pub obstacle_count: u32,
    /// Smallest entry of `pair_distance_m` (m); +∞ when `pair_count` is 0.
    pub min_distance_m: f64,
    /// Distance of every pair (m, negative when volumes overlap), in the
    /// controller's pair order: the 7 self pairs of `[collision].pairs`, then
    /// `obstacle_segments` against each obstacle. Entries from `pair_count` on
    /// are zero.
    pub pair_distance_m: [f64; MAX_PAIRS],
    /// Bit i set when pair i's collision row is active at the QP solution.
    pub active_collision_rows: u64,
    /// Bit j set when joint j's lower velocity bound is active.
    pub active_lower_bounds: u16,
    /// Bit j set when joint j's upper velocity bound is active.
    pub active_upper_bounds: u16,
    /// Snapshot-to-target latency (ns): publish time of this tick's joint target
    /// minus the source time of the snapshot it was computed from, saturating at
    /// `u32::MAX` (4.29 s); 0 when the tick published no target. (Was padding.)
    pub snapshot_to_target_ns: u32,
    /// Rejected sensor snapshots per reason (total).
    pub sensor_rejects: RejectCounters,
    /// Rejected gait references per reason (total).
    pub gait_rejects: RejectCounters,
    /// Rejected obstacle sets per reason (total).
    pub obstacle_rejects: RejectCounters,
    /// Ticks that published a hold target (total).
    pub hold_ticks: u64,
    /// Ticks whose QP failed (infeasible, numerical error, iteration limit; total).
    pub qp_failures: u64,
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
    assert!(core::mem::size_of::<TelemetryV1>() == 776);
    assert!(core::mem::align_of::<TelemetryV1>() == 8);
    assert!(offset_of!(TelemetryV1, tick) == 40);
    assert!(offset_of!(TelemetryV1, wake_latency_ns) == 56);
    assert!(offset_of!(TelemetryV1, deadline_misses) == 104);
    assert!(offset_of!(TelemetryV1, fault_flags) == 120);
    assert!(offset_of!(TelemetryV1, solver_status) == 124);
    assert!(offset_of!(TelemetryV1, solve_path) == 125);
    assert!(offset_of!(TelemetryV1, solver_iterations) == 126);
    assert!(offset_of!(TelemetryV1, pair_count) == 128);
    assert!(offset_of!(TelemetryV1, min_distance_m) == 136);
    assert!(offset_of!(TelemetryV1, pair_distance_m) == 144);
    assert!(offset_of!(TelemetryV1, active_collision_rows) == 584);
    assert!(offset_of!(TelemetryV1, sensor_rejects) == 600);
    assert!(offset_of!(TelemetryV1, gait_rejects) == 640);
    assert!(offset_of!(TelemetryV1, obstacle_rejects) == 680);
    assert!(offset_of!(TelemetryV1, hold_ticks) == 720);
    assert!(offset_of!(TelemetryV1, warm_ticks) == 744);
};

impl TelemetryV1 {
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
            active_lower_bounds: 0,
            active_upper_bounds: 0,
            snapshot_to_target_ns: 0,
            sensor_rejects: RejectCounters::zeroed(),
            gait_rejects: RejectCounters::zeroed(),
            obstacle_rejects: RejectCounters::zeroed(),
            hold_ticks: 0,
            qp_failures: 0,
            clarabel_ticks: 0,
            warm_ticks: 0,
            targets_published: 0,
            allocations_other_ticks: 0,
            allocations_clarabel_ticks: 0,
        }
    }

    /// Checks version, timestamps, counts within capacity, the path and status
    /// codes, every used pair distance finite and `min_distance_m` not NaN.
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
        check::finite(MsgField::PairDistanceM, self.pair_distance_m_used_n(n), 0)?;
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

    /// The used pair distances (m): the first `pair_count`, clamped to
    /// [`MAX_PAIRS`].
    #[must_use]
    pub fn pair_distance_m_used(&self) -> &[f64] {
        self.pair_distance_m_used_n(self.pair_count as usize)
    }

    fn pair_distance_m_used_n(&self, n: usize) -> &[f64] {
        self.pair_distance_m.get(..n.min(MAX_PAIRS)).unwrap_or(&[])
    }
}

impl Default for TelemetryV1 {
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

impl WireMessage for TelemetryV1 {
    const TYPE_NAME: &'static str = "sidestep::TelemetryV1";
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
        let mut t = TelemetryV1::default();
        assert_eq!(t.validate(), Ok(()));
        t.pair_count = 7;
        t.pair_distance_m[8] = f64::NAN;
        assert_eq!(t.validate(), Ok(()));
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
        let derived = unsafe { <TelemetryV1 as ZeroCopySend>::type_name() };
        assert_eq!(derived, TelemetryV1::TYPE_NAME);
    }

    proptest! {
        #[test]
        fn any_bytes_are_handled(bytes in proptest::collection::vec(any::<u8>(), 776), pairs in 0u32..70) {
            let mut t: TelemetryV1 = arbitrary(&bytes);
            let _ = t.validate();
            t.header = MessageHeader::default();
            t.pair_count = pairs;
            let _ = t.validate();
            let _ = t.pair_distance_m_used();
        }
    }
}
