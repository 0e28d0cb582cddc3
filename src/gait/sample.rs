//! The gait reference of one tick ([`GaitSample`]): everything the controller needs
//! from the gait generator, in the world and in the pelvis frame. Plain data, `Copy`,
//! written in place by [`super::GaitGenerator::step`].

#![allow(non_snake_case)]

use nalgebra::{Isometry3, Vector2, Vector3, Vector6};

/// Entries of the W_e diagonal: a twist's six per sole, two soles (task-space rows,
/// not joints).
pub const W_E_LEN: usize = 2 * 6;

/// Which feet are on the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Support {
    /// Both feet on the ground.
    #[default]
    Double,
    /// Left foot on the ground, right foot swinging.
    Left,
    /// Right foot on the ground, left foot swinging.
    Right,
}

/// One tick of the gait reference. Twists are `[v; ω]`; W_e order per sole is
/// `vx vy vz wx wy wz` in pelvis axes, left sole first. Legs: 0 = left, 1 = right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSample {
    /// Time since the start of the run (s).
    pub time_s: f64,
    /// Tick index (time_s / period).
    pub tick: u64,
    /// Feet on the ground.
    pub support: Support,
    /// Swinging leg, if any.
    pub swing_leg: Option<usize>,
    /// Swing progress in [0, 1); 0 in double support.
    pub swing_progress: f64,
    /// The step swinging now, or the next one to lift in double support; the step
    /// count after the last landing.
    pub step_index: usize,
    /// Pelvis (Waist) pose in the world: over the CoM minus the configured offset,
    /// at the configured height, level.
    pub world_T_pelvis: Isometry3<f64>,
    /// Pelvis linear velocity, world axes (m/s).
    pub pelvis_velocity_world_m_s: Vector3<f64>,
    /// Pelvis angular velocity, world axes (rad/s).
    pub pelvis_angular_velocity_world_rad_s: Vector3<f64>,
    /// Desired sole poses in the world `[left, right]`.
    pub world_T_sole_des: [Isometry3<f64>; 2],
    /// Desired sole twists in the world, world axes `[left, right]` (m/s, rad/s).
    pub world_twist_sole_des: [Vector6<f64>; 2],
    /// Desired sole poses in the pelvis frame `[left, right]`.
    pub pelvis_T_sole_des: [Isometry3<f64>; 2],
    /// Desired sole twists relative to the pelvis, pelvis axes `[left, right]`:
    /// d/dt of `pelvis_T_sole_des` (m/s, rad/s).
    pub pelvis_twist_sole_des: [Vector6<f64>; 2],
    /// Diagonal of W_e, 6 per sole (left, right), order vx vy vz wx wy wz.
    pub w_e: [f64; W_E_LEN],
    /// Pose of the support sole in the world (in double support: the next step's
    /// support foot; after the last step: the foot that landed last).
    pub world_T_support_sole: Isometry3<f64>,
    /// Landing target of the swinging (or next) step, world xy (m).
    pub landing_target_world_m: Vector2<f64>,
    /// Landing modification (eq 31) should run in this swing: the planned landing
    /// comes within the margin of an obstacle. Decided at lift-off for the whole swing.
    pub landing_modification_armed: bool,
    /// CoM position, world (m); z is the cart-table height.
    pub com_world_m: Vector3<f64>,
    /// CoM velocity, world (m/s).
    pub com_velocity_world_m_s: Vector3<f64>,
    /// CoM acceleration, world (m/s²).
    pub com_acceleration_world_m_s2: Vector3<f64>,
    /// ZMP reference from the footsteps, world xy (m).
    pub zmp_ref_world_m: Vector2<f64>,
    /// ZMP of the generated CoM, `c − z_c c̈ / g`, world xy (m).
    pub zmp_world_m: Vector2<f64>,
}

impl Default for GaitSample {
    fn default() -> Self {
        GaitSample {
            time_s: 0.0,
            tick: 0,
            support: Support::Double,
            swing_leg: None,
            swing_progress: 0.0,
            step_index: 0,
            world_T_pelvis: Isometry3::identity(),
            pelvis_velocity_world_m_s: Vector3::zeros(),
            pelvis_angular_velocity_world_rad_s: Vector3::zeros(),
            world_T_sole_des: [Isometry3::identity(); 2],
            world_twist_sole_des: [Vector6::zeros(); 2],
            pelvis_T_sole_des: [Isometry3::identity(); 2],
            pelvis_twist_sole_des: [Vector6::zeros(); 2],
            w_e: [1.0; W_E_LEN],
            world_T_support_sole: Isometry3::identity(),
            landing_target_world_m: Vector2::zeros(),
            landing_modification_armed: false,
            com_world_m: Vector3::zeros(),
            com_velocity_world_m_s: Vector3::zeros(),
            com_acceleration_world_m_s2: Vector3::zeros(),
            zmp_ref_world_m: Vector2::zeros(),
            zmp_world_m: Vector2::zeros(),
        }
    }
}
