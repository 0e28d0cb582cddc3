//! What target goes out: the QP's, or a hold; and the window that keeps
//! consecutive targets close.
//!
//! Two invariants, on every tick (q the snapshot the tick used, Δt the period):
//! 1. |q* − q| ≤ q̇_max·Δt per joint: a solved target is q + q̇*Δt with q̇* within the
//!    velocity bounds; a hold with a fresh snapshot holds that snapshot's q; a hold
//!    without one repeats the last target, which satisfied 1. against the snapshot
//!    it was built from.
//! 2. |q*_k − q*_{k−1}| ≤ |q_k − q_{k−1}| + q̇_max·Δt per joint, q_{k−1} being the
//!    snapshot the previous target was built from: the QP's velocity may differ from
//!    the one the previous target implied, (q*_{k−1} − q_{k−1})/Δt, by at most q̇_max
//!    (an acceleration bound of q̇_max/Δt, 800 rad/s² for COMAN, loose enough never to
//!    bind in the experiments). The measured motion |q_k − q_{k−1}| is itself bounded
//!    by the supervisor's plausibility rule.

use super::faults::FaultFlags;
use super::io::TickOutput;
use super::setup::ControllerModel;
use super::workspace::TickWorkspace;
use crate::model::{JointVector, MAX_JOINTS};
use crate::qp::tasks::Twist;
use crate::qp::VarVector;

/// Narrows the velocity bounds to q̇_implied ± q̇_max (invariant 2). If the window
/// misses [lb, ub] (a joint far outside its limits, whose damper demands a velocity
/// the window forbids), both bounds go to the window's edge nearest to it: the joint
/// still moves towards its range, as fast as the window allows.
pub fn limit_velocity_change(
    model: &ControllerModel,
    ws: &TickWorkspace,
    lower: &mut VarVector,
    upper: &mut VarVector,
) {
    let (Some(target), Some(q_used)) = (ws.hold_target, ws.last_q_used) else {
        return;
    };
    let dt = model.period_s;
    if dt.is_nan() || dt <= 0.0 {
        return;
    }
    for j in 0..lower.len().min(upper.len()) {
        let (Some(lb), Some(ub)) = (lower.get(j).copied(), upper.get(j).copied()) else {
            continue;
        };
        let v_max = model.velocity_limit_rad_s.get(j).copied().unwrap_or(0.0);
        let implied =
            (target.get(j).copied().unwrap_or(0.0) - q_used.get(j).copied().unwrap_or(0.0)) / dt;
        let (w_lo, w_hi) = (implied - v_max, implied + v_max);
        let (new_lb, new_ub) = if ub < w_lo {
            (w_lo, w_lo)
        } else if lb > w_hi {
            (w_hi, w_hi)
        } else {
            (lb.max(w_lo), ub.min(w_hi))
        };
        if new_lb.is_finite() && new_ub.is_finite() {
            if let Some(l) = lower.get_mut(j) {
                *l = new_lb;
            }
            if let Some(u) = upper.get_mut(j) {
                *u = new_ub;
            }
        }
    }
}

/// Records a solved target and the snapshot it was built from.
pub fn commit_target(ws: &mut TickWorkspace, q_used: &JointVector, target: &JointVector) {
    ws.hold_target = Some(*target);
    ws.last_q_used = Some(*q_used);
}

/// Ends the tick in a hold (q̇ = 0): the fresh snapshot's q if there is one, else
/// the last target. With neither (the only snapshot ever accepted went stale before a
/// target was built from it) there is nothing to hold: `has_target` is false and
/// the service publishes nothing.
pub fn hold(
    ws: &mut TickWorkspace,
    fresh_q: Option<&JointVector>,
    faults: FaultFlags,
    out: &mut TickOutput,
) {
    match (fresh_q, ws.hold_target) {
        (Some(q), _) => {
            out.q_target_rad = *q;
            out.has_target = true;
            commit_target(ws, q, q);
        }
        (None, Some(t)) => {
            out.q_target_rad = t;
            out.has_target = true;
        }
        (None, None) => {
            out.q_target_rad = JointVector::zeros();
            out.has_target = false;
        }
    }
    out.qdot_rad_s = JointVector::zeros();
    out.velocity_error = [Twist::zeros(); 2];
    ws.qdot_previous = JointVector::zeros();
    out.report.row_active.iter_mut().for_each(|a| *a = false);
    out.report.bound_active_lower = [false; MAX_JOINTS];
    out.report.bound_active_upper = [false; MAX_JOINTS];
    out.report.faults = faults | FaultFlags::HOLD;
}
