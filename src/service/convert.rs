//! Wire messages ↔ the tick's plain inputs and outputs. No allocation, no panic:
//! every index is bounded by the fixed array sizes.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::control::{GaitInput, ObstacleBox, ObstacleSet, TickOutput};
use crate::gait::{GaitSample, Support};
use crate::model::JointVector;
use crate::msg::{self, GaitReferenceV1, JointTargetsV1, LandingUpdateV1, ObstaclesV1};
use crate::qp::tasks::Twist;
use crate::qp::{QpStatus, SolvePath};

fn iso(p: &[f64; 3], q_wxyz: &[f64; 4]) -> Isometry3<f64> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3],
    ));
    Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), q)
}

fn quat_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    let c = q.coords;
    [c.w, c.x, c.y, c.z]
}

fn pos(t: &Isometry3<f64>) -> [f64; 3] {
    let v = t.translation.vector;
    [v.x, v.y, v.z]
}

/// The gait generator's sample as a wire message (header left to the publisher).
pub fn gait_reference_from_sample(s: &GaitSample, support_leg: usize, out: &mut GaitReferenceV1) {
    out.step_index = u32::try_from(s.step_index).unwrap_or(u32::MAX);
    out.support = match s.support {
        Support::Double => msg::Support::Double.as_u8(),
        Support::Left => msg::Support::Left.as_u8(),
        Support::Right => msg::Support::Right.as_u8(),
    };
    out.landing_modification_armed = u8::from(s.landing_modification_armed);
    out.support_leg = if support_leg == 0 {
        msg::Leg::Left
    } else {
        msg::Leg::Right
    }
    .as_u8();
    out.swing_progress = s.swing_progress.clamp(0.0, 1.0);
    out.time_s = s.time_s;
    for leg in 0..2 {
        out.pelvis_p_sole_m[leg] = pos(&s.pelvis_T_sole_des[leg]);
        out.pelvis_q_sole[leg] = quat_wxyz(&s.pelvis_T_sole_des[leg].rotation);
        for i in 0..6 {
            out.pelvis_twist_sole[leg][i] = s.pelvis_twist_sole_des[leg][i];
        }
    }
    out.w_e = s.w_e;
    out.world_p_support_sole_m = pos(&s.world_T_support_sole);
    out.world_q_support_sole = quat_wxyz(&s.world_T_support_sole.rotation);
    out.world_landing_xy_m = [s.landing_target_world_m.x, s.landing_target_world_m.y];
}

/// A validated gait message as the tick's input.
pub fn gait_input_from_msg(m: &GaitReferenceV1) -> GaitInput {
    let swing_leg = match msg::Support::from_u8(m.support) {
        Some(msg::Support::Left) => Some(1),
        Some(msg::Support::Right) => Some(0),
        _ => None,
    };
    GaitInput {
        swing_leg,
        support_leg: usize::from(m.support_leg == msg::Leg::Right.as_u8()),
        pelvis_t_sole_des: [0, 1].map(|l| iso(&m.pelvis_p_sole_m[l], &m.pelvis_q_sole[l])),
        sole_twist_des: [0, 1].map(|l| Twist::from_fn(|i, _| m.pelvis_twist_sole[l][i])),
        w_e: [0, 1].map(|l| Twist::from_fn(|i, _| m.w_e[6 * l + i])),
        world_t_support_sole: iso(&m.world_p_support_sole_m, &m.world_q_support_sole),
        step_index: m.step_index,
        landing_modification_armed: m.landing_modification_armed != 0,
        world_landing_xy_m: m.world_landing_xy_m,
    }
}

/// Obstacle boxes (world frame) as a wire message.
pub fn obstacles_msg_from(boxes: &[crate::gait::ObstacleBox], out: &mut ObstaclesV1) {
    out.count = 0;
    for (i, (slot, b)) in out.obstacles.iter_mut().zip(boxes).enumerate() {
        let t = b.world_t_box();
        let h = b.half_extents_m();
        slot.id = u32::try_from(i).unwrap_or(u32::MAX);
        slot.world_p_center_m = pos(&t);
        slot.world_q = quat_wxyz(&t.rotation);
        slot.half_extents_m = [h.x, h.y, h.z];
        out.count += 1;
    }
}

/// A validated obstacle message into the tick's obstacle set (every used entry: the
/// set holds as many as the message; the tick picks the nearest for its slots).
pub fn obstacle_set_from_msg(m: &ObstaclesV1, out: &mut ObstacleSet) {
    out.clear();
    for o in m.used() {
        let h = o.half_extents_m;
        let _ = out.push(ObstacleBox {
            world_t_box: iso(&o.world_p_center_m, &o.world_q),
            half_extents_m: Vector3::new(h[0], h[1], h[2]),
        });
    }
}

/// Joint angles of a validated snapshot (its `joint_count` joints, the model's n;
/// the rest of the vector zero).
pub fn joints_from_snapshot(m: &msg::SensorSnapshotV2, out: &mut JointVector) {
    let n = m.joint_count as usize;
    for (j, (dst, src)) in out.iter_mut().zip(m.q_rad.iter()).enumerate() {
        *dst = if j < n { *src } else { 0.0 };
    }
}

/// Wire code of a solve path.
pub fn wire_solve_path(path: SolvePath, held: bool) -> u8 {
    let p = if held {
        msg::SolvePath::Hold
    } else {
        match path {
            SolvePath::Warm | SolvePath::WarmCorrected => msg::SolvePath::Warm,
            SolvePath::Clarabel => msg::SolvePath::Clarabel,
            SolvePath::Relaxed => msg::SolvePath::Relaxed,
            SolvePath::Failed => msg::SolvePath::Hold,
        }
    };
    p.as_u8()
}

/// Wire code of a solver status.
pub fn wire_solver_status(status: QpStatus, ran: bool) -> u8 {
    let s = if !ran {
        msg::SolverStatus::NotRun
    } else {
        match status {
            QpStatus::Solved => msg::SolverStatus::Solved,
            QpStatus::AlmostSolved => msg::SolverStatus::AlmostSolved,
            QpStatus::Infeasible => msg::SolverStatus::PrimalInfeasible,
            QpStatus::NumericalError => msg::SolverStatus::NumericalError,
            QpStatus::IterationLimit => msg::SolverStatus::MaxIterations,
            QpStatus::InvalidInput => msg::SolverStatus::NotRun,
        }
    };
    s.as_u8()
}

/// The tick's output as joint targets for a robot of `n_joints` joints (header
/// left to the publisher); the unused entries are zero.
pub fn targets_from_output(
    o: &TickOutput,
    n_joints: usize,
    tick: u64,
    sensor_seq: u64,
    out: &mut JointTargetsV1,
) {
    let n = n_joints.min(out.q_target_rad.len());
    out.joint_count = n as u32;
    let (q, qdot) = (&mut out.q_target_rad, &mut out.qdot_target_rad_s);
    for (i, (q, qdot)) in q.iter_mut().zip(qdot.iter_mut()).enumerate() {
        let used = i < n;
        *q = if used { o.q_target_rad[i] } else { 0.0 };
        *qdot = if used { o.qdot_rad_s[i] } else { 0.0 };
    }
    out.fault_flags = o.report.faults.0;
    let held = o.report.faults.contains(crate::control::FaultFlags::HOLD);
    out.solve_path = wire_solve_path(o.report.qp.path, held);
    out.solver_status = wire_solver_status(
        o.report.qp.status,
        o.report.qp.path != SolvePath::Failed || o.report.qp.iterations > 0,
    );
    out.tick = tick;
    out.input_sensor_sequence = sensor_seq;
}

/// The landing modification of the tick (eq 31), when active.
pub fn landing_from_output(o: &TickOutput, swing_leg: usize, tick: u64, out: &mut LandingUpdateV1) {
    out.step_index = o.landing_step_index;
    out.swing_leg = if swing_leg == 0 {
        msg::Leg::Left
    } else {
        msg::Leg::Right
    }
    .as_u8();
    out.active = u8::from(o.landing_active);
    out.world_shift_xy_m = o.landing_shift_xy_m;
    out.tick = tick;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::{load_scenario_named, scenarios_dir, GaitGenerator};

    /// A gait sample survives the wire: message → input equals the in-process bridge.
    #[test]
    fn gait_sample_round_trips_through_the_wire_message() {
        let spec = load_scenario_named(&scenarios_dir(), "cross_legged").unwrap();
        let mut g = GaitGenerator::new(&spec).unwrap();
        let mut s = GaitSample::default();
        let mut m = GaitReferenceV1::default();
        for k in 0..1200 {
            g.step(&mut s);
            let direct = crate::control::gait_input_from_sample(&s);
            gait_reference_from_sample(&s, direct.support_leg, &mut m);
            m.validate().unwrap_or_else(|e| panic!("tick {k}: {e}"));
            let wired = gait_input_from_msg(&m);
            assert_eq!(wired.swing_leg, direct.swing_leg, "tick {k}");
            assert_eq!(wired.support_leg, direct.support_leg);
            assert_eq!(wired.step_index, direct.step_index);
            for l in 0..2 {
                let a = wired.pelvis_t_sole_des[l];
                let b = direct.pelvis_t_sole_des[l];
                assert!((a.translation.vector - b.translation.vector).norm() < 1e-15);
                assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
                assert_eq!(wired.w_e[l], direct.w_e[l]);
                assert_eq!(wired.sole_twist_des[l], direct.sole_twist_des[l]);
            }
        }
    }
}
