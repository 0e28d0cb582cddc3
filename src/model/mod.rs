//! Leg kinematics of COMAN in the pelvis frame (paper Sec II-A.1).
//!
//! Setup reads the URDF once and freezes a [`RobotModel`]: two chains of
//! [`MIN_LEG_JOINTS`]..=[`MAX_LEG_JOINTS`] revolute joints from the base link (COMAN's
//! `Waist`, the pelvis) to each sole frame, with joint limits; the config names them. Every tick then
//! runs [`forward_kinematics`], [`sole_jacobians`], [`point_jacobian_to`] and the
//! manipulability terms (eq 16) over a [`KinematicsWorkspace`] made once from the model.
//!
//! Everything is expressed in the pelvis (base link) frame: x forward, y left, z up.
//! Joint vector order: the left leg's joints, then the right leg's, each proximal →
//! distal (`config/robots/coman.toml`). The vectors and Jacobians have a fixed capacity
//! of [`MAX_JOINTS`] (the wire's); a model with n joints uses entries 0..n and keeps the
//! rest at zero, so sums, norms and products over the whole capacity are those over n.
//!
//! This stage must never allocate or panic after construction: hot functions take
//! fixed-size nalgebra types or workspace buffers sized in `new()`, and an out-of-range
//! [`LinkId`] or leg index yields an identity pose or a zero Jacobian instead of a panic.
//! It never reads the clock, files or the floating base (the world pose belongs to `sim`).

// `a_T_b` names a transform taking b-frame coordinates to a-frame (`pelvis_T_sole`).
#![allow(non_snake_case)]

mod chain;
mod error;
mod kinematics;
mod manipulability;
mod robot;

#[cfg(test)]
mod tests;

pub use chain::LegSpec;
pub use error::ModelError;
pub use kinematics::{forward_kinematics, point_jacobian_to, sole_jacobians, KinematicsWorkspace};
pub use manipulability::{leg_manipulability, manipulability, manipulability_gradient_to};
pub use robot::RobotModel;

/// Fewest revolute joints a leg chain may have (a 5-joint leg still places its sole in
/// x, y, z, pitch and roll).
pub const MIN_LEG_JOINTS: usize = 5;
/// Most revolute joints a leg chain may have.
pub const MAX_LEG_JOINTS: usize = 8;
/// Capacity of a [`JointVector`]: two of the longest legs, also the wire's joint capacity.
pub const MAX_JOINTS: usize = 2 * MAX_LEG_JOINTS;

/// Joint positions (rad) or velocities (rad/s): the left leg's n_L joints at 0..n_L,
/// the right leg's at n_L..n ([`RobotModel::leg_joints`]); entries n.. stay zero.
pub type JointVector = nalgebra::SVector<f64, MAX_JOINTS>;
/// 6 × capacity: rows 0..3 linear velocity of the sole point (m/s per rad/s), rows 3..6
/// angular velocity (rad/s per rad/s), both in pelvis axes. Only the leg's own columns
/// are nonzero.
pub type SoleJacobian = nalgebra::SMatrix<f64, 6, MAX_JOINTS>;
/// 3 × capacity linear-velocity Jacobian (m/s per rad/s) of a point fixed to a link,
/// pelvis axes; only the columns of the joints that move the link are nonzero.
pub type PointJacobian = nalgebra::SMatrix<f64, 3, MAX_JOINTS>;

/// A joint vector holding `values` at 0..len (at most [`MAX_JOINTS`] of them; the
/// rest zero). Setup and offline code: the tick reads its vectors as they come.
pub fn joint_vector_from(values: &[f64]) -> JointVector {
    JointVector::from_fn(|i, _| values.get(i).copied().unwrap_or(0.0))
}

/// Index of a link of the model's chains (base, then left chain, then right chain).
///
/// Get one from [`RobotModel::link_id`] or [`RobotModel::sole_link`]. The field is public,
/// so an id can be out of range (or from another model): every function taking one then
/// answers with an identity pose, an empty name or a zero Jacobian, never a panic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LinkId(pub u16);
