//! The tick: inputs -> validate -> kinematics -> distances -> QP -> q̇*, q*, ė, eq 31.
//!
//! Pure: no clock, no I/O, no lock, no heap allocation (the Clarabel call aside, which
//! only the cold path reaches), no panic on any input. Whatever goes wrong, the output
//! is a finite, safe command with its fault flags set.

use nalgebra::{Isometry3, Vector3};

use super::command::{commit_target, hold, limit_velocity_change};
use super::faults::FaultFlags;
use super::io::{GaitInput, TickInputs, TickOutput};
use super::landing::{landing_armed, landing_modification};
use super::obstacles::{place_obstacles, Placement};
use super::setup::{ControllerModel, RowKind};
use super::workspace::TickWorkspace;
use crate::collision::{distance_lower_bound, pair_geometry_to, velocity_damper_rhs};
use crate::model::{
    forward_kinematics, manipulability_gradient_to, point_jacobian_to, sole_jacobians, JointVector,
    MAX_JOINTS,
};
use crate::qp::bounds::joint_bounds_to;
use crate::qp::tasks::{cartesian_reference, joint_task_target, objective_to};
use crate::qp::{QpStatus, SolvePath};

/// Runs one control tick. See the module header for the contract.
///
/// The libraries underneath (parry's GJK, Clarabel) carry internal assertions that
/// our inputs are kept far from; should one ever fire, the panic is caught here and
/// the tick ends in a flagged hold instead of taking the controller down. (Catching
/// costs nothing unless it happens.)
pub fn tick(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    inputs: &TickInputs<'_>,
    out: &mut TickOutput,
) {
    tick_staged(model, ws, inputs, out, || {});
}

/// [`tick`], calling `on_assembled` between the assembly and the solve, so that a
/// caller can time the two stages (the tick itself reads no clock).
pub fn tick_staged(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    inputs: &TickInputs<'_>,
    out: &mut TickOutput,
    mut on_assembled: impl FnMut(),
) {
    let run = std::panic::AssertUnwindSafe(|| {
        let assembled = assemble(model, ws, inputs, &mut *out);
        on_assembled();
        if let Some(assembled) = assembled {
            solve(model, ws, &assembled, &mut *out);
        }
    });
    if std::panic::catch_unwind(run).is_err() {
        let q = inputs.q_rad.filter(|q| q.iter().all(|v| v.is_finite()));
        let faults = inputs.input_faults | FaultFlags::QP_NUMERICAL_ERROR;
        out.report.qp = super::io::no_solve();
        hold(ws, q, faults, out);
    }
}

#[cfg(test)]
thread_local! {
    /// Test hook: the next tick on this thread panics inside the catch.
    pub(crate) static PANIC_NEXT_TICK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// What [`assemble`] hands to [`solve`]: the gait it used and the faults so far.
#[derive(Clone, Copy, Debug)]
pub struct Assembled {
    gait: GaitInput,
    q_rad: JointVector,
    faults: FaultFlags,
    landing_armed: bool,
}

/// Steps 1-4 of the tick: validation, kinematics, distances, and the QP's data.
/// Returns None when the tick already ended in a hold (written to `out`).
pub fn assemble(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    inputs: &TickInputs<'_>,
    out: &mut TickOutput,
) -> Option<Assembled> {
    let mut faults = inputs.input_faults;
    out.report.qp = super::io::no_solve();
    out.landing_active = false;
    out.report.obstacles_used = 0;
    #[cfg(test)]
    if PANIC_NEXT_TICK.with(|p| p.replace(false)) {
        panic!("injected by a test");
    }

    let Some(q) = inputs.q_rad.filter(|q| q.iter().all(|v| v.is_finite())) else {
        if inputs.q_rad.is_some() {
            faults |= FaultFlags::NON_FINITE;
        }
        hold(ws, None, faults, out);
        return None;
    };
    let lower = model.robot.lower_limits_rad();
    let upper = model.robot.upper_limits_rad();
    if (0..q.len()).any(|j| q[j] < lower[j] || q[j] > upper[j]) {
        faults |= FaultFlags::JOINT_OUT_OF_LIMITS;
    }

    // Kinematics first: distances are reported even while holding.
    forward_kinematics(&model.robot, &mut ws.kin, q);
    sole_jacobians(&model.robot, &mut ws.kin);

    let gait = match inputs.gait {
        Some(g) if gait_is_finite(g) => Some(g),
        Some(_) => {
            faults |= FaultFlags::NON_FINITE;
            None
        }
        None => {
            faults |= FaultFlags::NO_GAIT_REFERENCE;
            None
        }
    };
    let placement = match gait {
        Some(g) if g.swing_leg.is_some() => place_obstacles(model, ws, g, inputs.obstacles),
        _ => Placement::default(),
    };
    out.report.obstacles_used = placement.used;
    if placement.truncated > 0 {
        faults |= FaultFlags::OBSTACLES_TRUNCATED;
    }
    let constraints_ok = collision_rows(model, ws, gait, placement.used, inputs.avoidance, out);
    if out.report.min_distance_m < model.damper.d_s_m {
        faults |= FaultFlags::INSIDE_SECURITY_DISTANCE;
    }
    // Eq 31 is part of the avoidance: off with the collision rows (the arming is
    // still followed, so a swing armed before avoidance comes on stays armed).
    let armed =
        gait.is_some_and(|g| landing_armed(model, ws, g, inputs.obstacles)) && inputs.avoidance;
    let Some(gait) = gait.filter(|_| constraints_ok) else {
        if !constraints_ok {
            faults |= FaultFlags::NON_FINITE;
        }
        hold(ws, Some(q), faults, out);
        return None;
    };

    // Cartesian references (eq 10) and the objective (eq 5-20).
    for leg in 0..2 {
        ws.xdot[leg] = cartesian_reference(
            &gait.pelvis_t_sole_des[leg],
            &gait.sole_twist_des[leg],
            ws.kin.pelvis_T_sole(leg),
            &model.k_cart_1_s,
        );
    }
    if model.a_manipulability > 0.0 {
        manipulability_gradient_to(&model.robot, &mut ws.kin, q, &mut ws.grad_f);
    } else {
        ws.grad_f.as_mut_slice().fill(0.0);
    }
    let b_jnt = joint_task_target(
        model.a_manipulability,
        &ws.grad_f,
        model.a_previous,
        &ws.qdot_previous,
    );
    let jacobians = [*ws.kin.sole_jacobian(0), *ws.kin.sole_jacobian(1)];
    objective_to(
        model.robot.n_joints(),
        &jacobians,
        &gait.w_e,
        &ws.xdot,
        &b_jnt,
        &model.weights,
        (&mut ws.problem.hessian, &mut ws.problem.gradient),
    );
    joint_bounds_to(
        q,
        lower,
        upper,
        &model.velocity_limit_rad_s,
        &model.joint_damper,
        &mut ws.problem.lower,
        &mut ws.problem.upper,
    );
    let (mut lower, mut upper) = (ws.problem.lower, ws.problem.upper);
    limit_velocity_change(model, ws, &mut lower, &mut upper);
    (ws.problem.lower, ws.problem.upper) = (lower, upper);
    Some(Assembled {
        gait: *gait,
        q_rad: *q,
        faults,
        landing_armed: armed,
    })
}

/// Steps 5-7: solve, integrate, ė (eq 11) and the landing modification (eq 31).
pub fn solve(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    assembled: &Assembled,
    out: &mut TickOutput,
) {
    let (gait, q, mut faults) = (&assembled.gait, &assembled.q_rad, assembled.faults);
    let outcome = ws.solver.solve(&ws.problem, &mut ws.x);
    out.report.qp = outcome;
    match outcome.status {
        QpStatus::Solved | QpStatus::AlmostSolved => {}
        // Infeasible, but the relaxed QP answered: publish it, flagged.
        QpStatus::Infeasible if outcome.path == SolvePath::Relaxed => {
            faults |= FaultFlags::QP_INFEASIBLE | FaultFlags::QP_RELAXED;
        }
        status => {
            faults |= match status {
                QpStatus::Infeasible => FaultFlags::QP_INFEASIBLE,
                QpStatus::IterationLimit => FaultFlags::QP_ITERATION_LIMIT,
                QpStatus::InvalidInput => FaultFlags::NON_FINITE,
                _ => FaultFlags::QP_NUMERICAL_ERROR,
            };
            hold(ws, Some(q), faults, out);
            return;
        }
    }
    if !ws.x.iter().all(|v| v.is_finite()) {
        hold(ws, Some(q), faults | FaultFlags::QP_NUMERICAL_ERROR, out);
        return;
    }

    // Integrate and report (eq 11).
    out.qdot_rad_s = ws.x;
    out.q_target_rad = q + ws.x * model.period_s;
    out.has_target = true;
    for leg in 0..2 {
        out.velocity_error[leg] = ws.kin.sole_jacobian(leg) * ws.x - ws.xdot[leg];
    }
    ws.qdot_previous = ws.x;
    commit_target(ws, q, &out.q_target_rad);
    record_active_set(ws, out);
    landing_modification(model, ws, gait, assembled.landing_armed, out);
    out.report.faults = faults;
}

fn gait_is_finite(g: &GaitInput) -> bool {
    let iso_ok = |t: &Isometry3<f64>| {
        t.translation.vector.iter().all(|v| v.is_finite())
            && t.rotation.coords.iter().all(|v| v.is_finite())
    };
    g.pelvis_t_sole_des.iter().all(iso_ok)
        && iso_ok(&g.world_t_support_sole)
        && g.sole_twist_des
            .iter()
            .all(|t| t.iter().all(|v| v.is_finite()))
        && g.w_e
            .iter()
            .all(|w| w.iter().all(|v| v.is_finite() && *v >= 0.0))
        && g.swing_leg.is_none_or(|l| l < 2)
        && g.support_leg < 2
}

/// Distances of every pair, and the velocity-damper rows of those within d_i
/// (eq 21-24). Rows keep their slot whether used or not. Returns false when a row
/// came out non-finite (then the tick holds).
fn collision_rows(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    gait: Option<&GaitInput>,
    obstacles_used: usize,
    avoidance: bool,
    out: &mut TickOutput,
) -> bool {
    let report = &mut out.report;
    report.min_distance_m = f64::INFINITY;
    let mut ok = true;
    // Obstacle slots were filled in the support sole frame (paper Sec II-A.3).
    let obstacle_leg = gait.and_then(|g| g.swing_leg.map(|s| (s, g)));
    for (row, kind) in model.rows.iter().enumerate() {
        let (link_a, pose_a, volume_a, link_b, pose_b, volume_b) = match *kind {
            RowKind::SelfPair { a, b } => {
                let (Some(sa), Some(sb)) = (model.segments.get(a), model.segments.get(b)) else {
                    continue;
                };
                (
                    sa.link,
                    *ws.kin.pelvis_T_link(sa.link),
                    &sa.volume,
                    sb.link,
                    *ws.kin.pelvis_T_link(sb.link),
                    &sb.volume,
                )
            }
            RowKind::Obstacle { obstacle, part } => {
                let used = obstacle < obstacles_used;
                let seg = obstacle_leg
                    .filter(|_| used)
                    .and_then(|(swing, _)| model.segment_index.get(swing)?.get(part).copied())
                    .and_then(|i| model.segments.get(i));
                let (Some(seg), Some(volume), Some((swing, g))) =
                    (seg, ws.obstacle_volumes.get(obstacle), obstacle_leg)
                else {
                    set_row_absent(ws, report, row);
                    continue;
                };
                let _ = swing;
                let sole = model.robot.sole_link(g.support_leg);
                (
                    seg.link,
                    *ws.kin.pelvis_T_link(seg.link),
                    &seg.volume,
                    sole,
                    *ws.kin.pelvis_T_link(sole),
                    volume,
                )
            }
        };
        // Broad phase (obstacle pairs): a pair that cannot come within d_i skips the
        // exact query; its row stays disabled and its distance reads as the bound.
        if model.broad_phase_enabled && matches!(kind, RowKind::Obstacle { .. }) {
            let bound = distance_lower_bound(volume_a, &pose_a, volume_b, &pose_b);
            if bound >= model.damper.d_i_m {
                set_row_far(ws, report, row, bound);
                continue;
            }
        }
        pair_geometry_to(volume_a, &pose_a, volume_b, &pose_b, &mut ws.pair);
        let d = ws.pair.distance_m;
        if let Some(x) = report.row_distance_m.get_mut(row) {
            *x = d;
        }
        if let Some(x) = report.row_present.get_mut(row) {
            *x = true;
        }
        report.min_distance_m = report.min_distance_m.min(d);
        let damper = &model.damper;
        let rhs =
            velocity_damper_rhs(d, damper.d_s_m, damper.d_i_m, damper.xi_m_s).filter(|_| avoidance);
        let Some(rhs) = rhs else {
            ws.problem.disable_row(row);
            if let Some(x) = report.row_in_qp.get_mut(row) {
                *x = false;
            }
            continue;
        };
        // nᵀ(J_p1 − J_p2) q̇ ≥ −ξ (d − d_s)/(d_i − d_s)   (eq 22, denominator as eq 21)
        point_jacobian_to(
            &model.robot,
            &ws.kin,
            link_a,
            &ws.pair.p1_pelvis,
            &mut ws.jac_a,
        );
        point_jacobian_to(
            &model.robot,
            &ws.kin,
            link_b,
            &ws.pair.p2_pelvis,
            &mut ws.jac_b,
        );
        let n: Vector3<f64> = ws.pair.normal_pelvis;
        let coefficients = n.transpose() * (ws.jac_a - ws.jac_b);
        let finite = coefficients.iter().all(|v| v.is_finite()) && rhs.is_finite();
        if !finite {
            ok = false;
            ws.problem.disable_row(row);
            continue;
        }
        // Column-major C: row `row`'s coefficients at row + j·m (a plain strided
        // write; nalgebra's row view goes element by element).
        let m = ws.problem.rows.nrows();
        if row < m {
            let data = ws.problem.rows.as_mut_slice();
            for (j, v) in coefficients.iter().enumerate() {
                if let Some(dst) = data.get_mut(j * m + row) {
                    *dst = *v;
                }
            }
        }
        if let Some(c) = ws.problem.rows_rhs.get_mut(row) {
            *c = rhs;
        }
        if let Some(x) = report.row_in_qp.get_mut(row) {
            *x = true;
        }
    }
    ok
}

/// A present pair beyond d_i by the broad phase's bound (m): out of the QP.
fn set_row_far(
    ws: &mut TickWorkspace,
    report: &mut super::io::TickReport,
    row: usize,
    bound_m: f64,
) {
    ws.problem.disable_row(row);
    if let Some(x) = report.row_distance_m.get_mut(row) {
        *x = bound_m;
    }
    if let Some(x) = report.row_present.get_mut(row) {
        *x = true;
    }
    if let Some(x) = report.row_in_qp.get_mut(row) {
        *x = false;
    }
    report.min_distance_m = report.min_distance_m.min(bound_m);
}

fn set_row_absent(ws: &mut TickWorkspace, report: &mut super::io::TickReport, row: usize) {
    ws.problem.disable_row(row);
    for flags in [&mut report.row_present, &mut report.row_in_qp] {
        if let Some(x) = flags.get_mut(row) {
            *x = false;
        }
    }
    if let Some(x) = report.row_distance_m.get_mut(row) {
        *x = f64::INFINITY;
    }
}

fn record_active_set(ws: &TickWorkspace, out: &mut TickOutput) {
    let report = &mut out.report;
    for (dst, src) in report.row_active.iter_mut().zip(ws.solver.active_rows()) {
        *dst = *src;
    }
    for j in 0..MAX_JOINTS {
        report.bound_active_lower[j] = ws.solver.lower_multipliers()[j] > 0.0;
        report.bound_active_upper[j] = ws.solver.upper_multipliers()[j] > 0.0;
    }
}
