//! RELAXED on a constructed infeasible tick (issue 8 item 5): the feet are inside
//! d_s and the joint velocity limit is too low for the damper's demand, so the hard
//! QP is infeasible. The tick must publish the relaxed QP's answer (no hold),
//! flagged QP_INFEASIBLE | QP_RELAXED, finite and within the bounds, and no pair may
//! end up below d_s on account of it: comparing the pair distances at q and at
//! q + q̇Δt, every pair ends at or above min(d(q), d_s), and the pairs inside d_s
//! move apart.

use nalgebra::Isometry3;
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{
    assemble, tick, ControllerModel, FaultFlags, GaitInput, ObstacleSet, TickInputs, TickOutput,
    TickWorkspace,
};
use sidestep::model::{forward_kinematics, JointVector, KinematicsWorkspace};
use sidestep::qp::tasks::Twist;
use sidestep::qp::{QpSolver, QpStatus, SolvePath, SolverBackend, SolverSettings, VarVector};

/// Joint velocity limit of the constructed case (rad/s): far below what the damper
/// asks for at a few mm inside d_s.
const SLOW_LIMIT_RAD_S: f64 = 0.01;

fn controller(velocity_limit_rad_s: f64) -> ControllerModel {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let mut model = ControllerModel::from_config(&loaded).unwrap();
    model.velocity_limit_rad_s = JointVector::repeat(velocity_limit_rad_s);
    model
}

/// A gait reference that asks every sole to stay where it is at `q`.
fn standing_gait(model: &ControllerModel, q: &JointVector) -> GaitInput {
    let mut kin = KinematicsWorkspace::new(&model.robot);
    forward_kinematics(&model.robot, &mut kin, q);
    GaitInput {
        swing_leg: Some(1),
        support_leg: 0,
        pelvis_t_sole_des: [*kin.pelvis_T_sole(0), *kin.pelvis_T_sole(1)],
        sole_twist_des: [Twist::zeros(); 2],
        w_e: [Twist::repeat(1.0); 2],
        world_t_support_sole: Isometry3::identity(),
        step_index: 0,
        landing_modification_armed: false,
        world_landing_xy_m: [5.0, 5.0],
    }
}

/// Distances of the self pairs at `q` (m), from the tick's own assembly.
fn self_pair_distances(model: &ControllerModel, q: &JointVector) -> Vec<f64> {
    let mut ws = TickWorkspace::new(model).unwrap();
    let mut out = TickOutput::new(model.n_rows());
    let gait = standing_gait(model, q);
    let obstacles = ObstacleSet::default();
    let inputs = TickInputs {
        q_rad: Some(q),
        gait: Some(&gait),
        obstacles: &obstacles,
        input_faults: FaultFlags::NONE,
        avoidance: true,
    };
    let _ = assemble(model, &mut ws, &inputs, &mut out);
    out.report.row_distance_m[..model.self_pair_count].to_vec()
}

/// The stance with both hips rolled inward by `roll_rad` (left +, right −).
fn feet_together(model: &ControllerModel, roll_rad: f64) -> JointVector {
    let mut q = model.stance_rad;
    q[1] = -roll_rad;
    q[7] = roll_rad;
    q
}

/// A pose whose smallest self-pair distance lies 3-7 mm (inside d_s = 10 mm).
fn pose_inside_security_distance(model: &ControllerModel) -> (JointVector, f64) {
    let d_s = model.damper.d_s_m;
    let min_at = |roll: f64| {
        self_pair_distances(model, &feet_together(model, roll))
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    };
    // The sign of an inward roll depends on the URDF's axes: take the one that closes.
    let sign = if min_at(0.05) < min_at(-0.05) {
        1.0
    } else {
        -1.0
    };
    let (mut lo, mut hi) = (0.0, 0.4);
    assert!(
        min_at(sign * hi) < 0.5 * d_s,
        "rolling the hips in by 0.4 rad does not bring the legs within d_s"
    );
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if min_at(sign * mid) > 0.5 * d_s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q = feet_together(model, sign * lo);
    let d = min_at(sign * lo);
    assert!(d > 0.3 * d_s && d < 0.7 * d_s, "min distance {d}");
    (q, d)
}

#[test]
fn infeasible_tick_publishes_the_relaxed_answer_and_no_pair_sinks_below_d_s() {
    let model = controller(SLOW_LIMIT_RAD_S);
    let (q, d_min) = pose_inside_security_distance(&model);
    let gait = standing_gait(&model, &q);
    let obstacles = ObstacleSet::default();
    let inputs = TickInputs {
        q_rad: Some(&q),
        gait: Some(&gait),
        obstacles: &obstacles,
        input_faults: FaultFlags::NONE,
        avoidance: true,
    };

    // The hard QP really is infeasible: Clarabel alone says so.
    let mut ws = TickWorkspace::new(&model).unwrap();
    let mut out = TickOutput::new(model.n_rows());
    assert!(assemble(&model, &mut ws, &inputs, &mut out).is_some());
    let clarabel_settings = SolverSettings {
        backend: SolverBackend::Clarabel,
        warm_start_enabled: false,
        ..SolverSettings::default()
    };
    let mut clarabel =
        QpSolver::new(model.robot.n_joints(), model.n_rows(), &clarabel_settings).unwrap();
    let mut x = VarVector::zeros();
    let oracle = clarabel.solve(ws.problem(), &mut x);
    assert_eq!(oracle.status, QpStatus::Infeasible);

    let mut ws = TickWorkspace::new(&model).unwrap();
    tick(&model, &mut ws, &inputs, &mut out);
    let f = out.report.faults;
    assert!(
        f.contains(FaultFlags::QP_INFEASIBLE | FaultFlags::QP_RELAXED),
        "{:?}",
        f.names()
    );
    assert!(!f.contains(FaultFlags::HOLD), "{:?}", f.names());
    assert!(f.contains(FaultFlags::INSIDE_SECURITY_DISTANCE));
    assert_eq!(out.report.qp.path, SolvePath::Relaxed);
    assert_eq!(out.report.qp.status, QpStatus::Infeasible);
    assert!(out.report.qp.max_violation > 0.0);

    // Finite, within the hard bounds, integrated into the target.
    let problem = ws.problem();
    let qdot = out.qdot_rad_s;
    assert!(qdot.iter().all(|v| v.is_finite()));
    for j in 0..12 {
        assert!(
            qdot[j] >= problem.lower[j] && qdot[j] <= problem.upper[j],
            "joint {j}: {} outside [{}, {}]",
            qdot[j],
            problem.lower[j],
            problem.upper[j]
        );
        assert!(qdot[j].abs() <= SLOW_LIMIT_RAD_S);
    }
    let q_next = q + qdot * model.period_s;
    assert!((out.q_target_rad - q_next).amax() <= 1e-15);
    assert!(
        qdot.amax() > 0.5 * SLOW_LIMIT_RAD_S,
        "the relaxed answer should push apart at the limit: {qdot}"
    );

    // No pair ends below d_s on account of the relaxed answer.
    let d_s = model.damper.d_s_m;
    let before = self_pair_distances(&model, &q);
    let after = self_pair_distances(&model, &q_next);
    for (i, (b, a)) in before.iter().zip(&after).enumerate() {
        let name = model.row_name(i);
        assert!(
            *a >= b.min(d_s) - 1e-9,
            "{name}: {b} m -> {a} m, below min(d, d_s)"
        );
        if *b < d_s {
            assert!(
                *a > *b,
                "{name}: inside d_s at {b} m and not moving apart ({a} m)"
            );
        }
    }
    println!(
        "min distance {:.4} mm -> {:.4} mm; |q̇|∞ {:.4} rad/s; relaxed violation {:.3e} m/s",
        1e3 * d_min,
        1e3 * after.iter().copied().fold(f64::INFINITY, f64::min),
        qdot.amax(),
        out.report.qp.max_violation
    );
}

#[test]
fn the_same_pose_with_the_real_velocity_limit_is_solved_hard() {
    let slow = controller(SLOW_LIMIT_RAD_S);
    let (q, _) = pose_inside_security_distance(&slow);
    let model = controller(4.0);
    let gait = standing_gait(&model, &q);
    let obstacles = ObstacleSet::default();
    let inputs = TickInputs {
        q_rad: Some(&q),
        gait: Some(&gait),
        obstacles: &obstacles,
        input_faults: FaultFlags::NONE,
        avoidance: true,
    };
    let mut ws = TickWorkspace::new(&model).unwrap();
    let mut out = TickOutput::new(model.n_rows());
    tick(&model, &mut ws, &inputs, &mut out);
    let f = out.report.faults;
    assert!(out.report.qp.status.has_solution(), "{:?}", out.report.qp);
    assert!(!f.contains(FaultFlags::QP_RELAXED) && !f.contains(FaultFlags::QP_INFEASIBLE));
    assert!(!f.contains(FaultFlags::HOLD));
}
