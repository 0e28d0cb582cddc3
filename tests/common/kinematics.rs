//! Sole Jacobians against central differences of the forward kinematics, for the
//! robot tests (`tests/robots.rs`, `tests/leg7.rs`).

use sidestep::model::{
    forward_kinematics, sole_jacobians, JointVector, KinematicsWorkspace, RobotModel, MAX_JOINTS,
};
use sidestep::qp::tasks::rotation_error;

/// `q` moved by ±h along joint `j`: (q + h e_j, q − h e_j).
pub fn nudged(q: &JointVector, j: usize, h: f64) -> (JointVector, JointVector) {
    let (mut plus, mut minus) = (*q, *q);
    plus[j] += h;
    minus[j] -= h;
    (plus, minus)
}

/// Largest |J − J_fd| over both soles' Jacobians at `q`, every column of the capacity
/// (those past the robot's n must be zero both ways), central differences with h = 1e-6.
pub fn sole_jacobian_fd_error(robot: &RobotModel, q: &JointVector) -> f64 {
    let mut ws = KinematicsWorkspace::new(robot);
    forward_kinematics(robot, &mut ws, q);
    sole_jacobians(robot, &mut ws);
    let jac = [*ws.sole_jacobian(0), *ws.sole_jacobian(1)];
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in 0..MAX_JOINTS {
        let (q_plus, q_minus) = nudged(q, j, h);
        forward_kinematics(robot, &mut ws, &q_plus);
        let plus = [*ws.pelvis_T_sole(0), *ws.pelvis_T_sole(1)];
        forward_kinematics(robot, &mut ws, &q_minus);
        let minus = [*ws.pelvis_T_sole(0), *ws.pelvis_T_sole(1)];
        for leg in 0..2 {
            let v = (plus[leg].translation.vector - minus[leg].translation.vector) / (2.0 * h);
            // Angular velocity in pelvis axes: the rotation from minus to plus.
            let w = rotation_error(&plus[leg].rotation, &minus[leg].rotation) / (2.0 * h);
            for r in 0..3 {
                worst = worst.max((jac[leg][(r, j)] - v[r]).abs());
                worst = worst.max((jac[leg][(r + 3, j)] - w[r]).abs());
            }
        }
    }
    worst
}
