//! Totals of what the ticks did, counted in one place for telemetry and the
//! exit summary.

use serde::Serialize;

use super::SupervisorReport;
use crate::control::faults::FaultFlags;
use crate::control::io::TickOutput;
use crate::qp::SolvePath;

/// Outcome totals since start (saturating).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ControlCounters {
    /// Published targets that were holds (HOLD set). Ticks before the first valid
    /// snapshot publish nothing and are not counted here.
    pub hold_ticks: u64,
    /// Ticks without a fresh snapshot (STALE_SENSOR).
    pub stale_sensor_ticks: u64,
    /// Ticks whose QP failed (infeasible, numerical error, iteration limit),
    /// whether the relaxed solve then saved them or not.
    pub qp_failures: u64,
    /// Ticks answered by the relaxed solve (RELAXED): the hard QP was infeasible.
    pub relaxed_ticks: u64,
    /// Ticks solved on the warm active-set path.
    pub warm_ticks: u64,
    /// Ticks solved by Clarabel.
    pub clarabel_ticks: u64,
    /// Smallest pair distance seen (m); +∞ before any.
    pub min_distance_m: f64,
}

impl ControlCounters {
    pub(super) fn new() -> Self {
        Self {
            hold_ticks: 0,
            stale_sensor_ticks: 0,
            qp_failures: 0,
            relaxed_ticks: 0,
            warm_ticks: 0,
            clarabel_ticks: 0,
            min_distance_m: f64::INFINITY,
        }
    }

    pub(super) fn record(&mut self, report: &SupervisorReport, out: &TickOutput, published: bool) {
        let inc = |c: &mut u64, yes: bool| *c = c.saturating_add(u64::from(yes));
        let faults = out.report.faults;
        inc(
            &mut self.hold_ticks,
            published && faults.contains(FaultFlags::HOLD),
        );
        inc(&mut self.stale_sensor_ticks, !report.sensor.fresh);
        let failed = FaultFlags::QP_INFEASIBLE
            | FaultFlags::QP_NUMERICAL_ERROR
            | FaultFlags::QP_ITERATION_LIMIT;
        inc(&mut self.qp_failures, faults.intersects(failed));
        match out.report.qp.path {
            SolvePath::Warm | SolvePath::WarmCorrected => inc(&mut self.warm_ticks, true),
            SolvePath::Clarabel => inc(&mut self.clarabel_ticks, true),
            SolvePath::Relaxed => inc(&mut self.relaxed_ticks, true),
            SolvePath::Failed => {}
        }
        self.min_distance_m = self.min_distance_m.min(out.report.min_distance_m);
    }
}
