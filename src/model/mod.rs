//! Leg kinematics of COMAN in the pelvis frame (paper Sec II-A.1).
//!
//! Setup reads the URDF once and freezes a [`RobotModel`]: two 6-joint chains from the
//! base link (`Waist`, the pelvis) to each sole frame, with joint limits. Every tick then
//! runs [`forward_kinematics`], [`sole_jacobians`], [`point_jacobian_to`] and the
//! manipulability terms (eq 16) over a [`KinematicsWorkspace`] made once from the model.
//!
//! Everything is expressed in the pelvis (base link) frame: x forward, y left, z up.
//! Joint vector order: the left leg's six joints, then the right leg's, each proximal →
//! distal (`config/robots/coman.toml`).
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
pub use manipulability::{manipulability, manipulability_gradient_to};
pub use robot::RobotModel;

/// Joints per leg chain (hip pitch, hip roll, hip yaw, knee, ankle roll, ankle pitch).
pub const LEG_JOINTS: usize = 6;
/// Joints of both legs: the length of [`JointVector`].
pub const N_JOINTS: usize = 2 * LEG_JOINTS;

/// Joint positions (rad) or velocities (rad/s): left leg 0..6, right leg 6..12.
pub type JointVector = nalgebra::SVector<f64, N_JOINTS>;
/// 6×12: rows 0..3 linear velocity of the sole point (m/s per rad/s), rows 3..6 angular
/// velocity (rad/s per rad/s), both in pelvis axes. The other leg's columns are zero.
pub type SoleJacobian = nalgebra::SMatrix<f64, 6, N_JOINTS>;
/// 3×12 linear-velocity Jacobian (m/s per rad/s) of a point fixed to a link, pelvis axes.
pub type PointJacobian = nalgebra::SMatrix<f64, 3, N_JOINTS>;

/// Index of a link of the model's chains (base, then left chain, then right chain).
///
/// Get one from [`RobotModel::link_id`] or [`RobotModel::sole_link`]. The field is public,
/// so an id can be out of range (or from another model): every function taking one then
/// answers with an identity pose, an empty name or a zero Jacobian, never a panic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LinkId(pub u16);
