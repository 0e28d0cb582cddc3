//! Inputs and outputs of the tick: plain fixed-size values, no heap after `new`.

use nalgebra::{Isometry3, Vector3};

use super::faults::FaultFlags;
use crate::config::MAX_OBSTACLES_LIMIT;
use crate::model::{JointVector, MAX_JOINTS};
use crate::qp::tasks::Twist;
use crate::qp::{QpOutcome, QpStatus, SolvePath};

/// The gait reference of one tick, already in the pelvis frame.
#[derive(Clone, Copy, Debug)]
pub struct GaitInput {
    /// Swinging leg (0 left, 1 right); None in double support.
    pub swing_leg: Option<usize>,
    /// Leg whose sole carries the obstacles (the stance leg; either in double support).
    pub support_leg: usize,
    /// Desired sole poses in the pelvis frame.
    pub pelvis_t_sole_des: [Isometry3<f64>; 2],
    /// Desired sole twists relative to the pelvis, pelvis axes [v; ω].
    pub sole_twist_des: [Twist; 2],
    /// Diagonal of W_e per sole [vx vy vz wx wy wz].
    pub w_e: [Twist; 2],
    /// World pose of the support sole (planned), to bring world obstacles into it.
    pub world_t_support_sole: Isometry3<f64>,
    /// Index of the footstep the swing leg is heading for.
    pub step_index: u32,
    /// The gait generator asks for eq 31 this swing (its planned landing comes near an
    /// obstacle it knows); the controller also arms it on its own obstacles.
    pub landing_modification_armed: bool,
    /// Planned landing point of the swing foot's sole, world x, y (m).
    pub world_landing_xy_m: [f64; 2],
}

/// An oriented box obstacle in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleBox {
    pub world_t_box: Isometry3<f64>,
    pub half_extents_m: Vector3<f64>,
}

/// A fixed-capacity obstacle list (up to the wire's 16; the tick picks which take
/// its `max_obstacles` slots).
#[derive(Clone, Copy, Debug)]
pub struct ObstacleSet {
    boxes: [ObstacleBox; MAX_OBSTACLES_LIMIT],
    count: usize,
}

impl Default for ObstacleSet {
    fn default() -> Self {
        Self {
            boxes: [ObstacleBox {
                world_t_box: Isometry3::identity(),
                half_extents_m: Vector3::zeros(),
            }; MAX_OBSTACLES_LIMIT],
            count: 0,
        }
    }
}

impl ObstacleSet {
    /// Removes every obstacle.
    pub fn clear(&mut self) {
        self.count = 0;
    }
    /// Adds one; false (and nothing stored) when full.
    pub fn push(&mut self, obstacle: ObstacleBox) -> bool {
        match self.boxes.get_mut(self.count) {
            Some(slot) => {
                *slot = obstacle;
                self.count += 1;
                true
            }
            None => false,
        }
    }
    /// The obstacles stored.
    pub fn as_slice(&self) -> &[ObstacleBox] {
        self.boxes.get(..self.count).unwrap_or(&[])
    }
    pub fn len(&self) -> usize {
        self.count
    }
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

/// Everything one tick reads.
#[derive(Clone, Copy, Debug)]
pub struct TickInputs<'a> {
    /// Measured joint angles (rad); None when no valid snapshot is left (hold).
    pub q_rad: Option<&'a JointVector>,
    /// None when no valid gait reference is left (hold).
    pub gait: Option<&'a GaitInput>,
    pub obstacles: &'a ObstacleSet,
    /// Faults the service found while validating the samples (carried into the report).
    pub input_faults: FaultFlags,
    /// Collision rows and eq 31 on (the product) or off (to show the collisions they
    /// prevent). An input of the tick, so the model stays frozen after setup.
    pub avoidance: bool,
}

/// The tick's report: what the solver did and where every pair stands.
#[derive(Clone, Debug)]
pub struct TickReport {
    pub faults: FaultFlags,
    pub qp: QpOutcome,
    /// Per row: the pair's signed distance (m); meaningful where `row_present`.
    pub row_distance_m: Vec<f64>,
    /// Per row: a pair was evaluated (self pairs always; obstacle rows while the slot is used).
    pub row_present: Vec<bool>,
    /// Per row: within d_i, so its velocity-damper constraint is in the QP.
    pub row_in_qp: Vec<bool>,
    /// Per row: the constraint is active at the solution.
    pub row_active: Vec<bool>,
    /// Joints whose lower / upper bound is active (false past the robot's n).
    pub bound_active_lower: [bool; MAX_JOINTS],
    pub bound_active_upper: [bool; MAX_JOINTS],
    /// Smallest distance over the present rows (m); +∞ when none.
    pub min_distance_m: f64,
    /// Obstacle slots filled this tick (the nearest held obstacles in reach).
    pub obstacles_used: usize,
}

/// Everything one tick writes.
#[derive(Clone, Debug)]
pub struct TickOutput {
    /// q̇* (rad/s): the QP solution, or zero when holding.
    pub qdot_rad_s: JointVector,
    /// q* = q + q̇*Δt (rad), or the held target.
    pub q_target_rad: JointVector,
    /// Whether `q_target_rad` is a target at all: false only for a hold with no
    /// fresh snapshot and no earlier target (nothing to hold; nothing is published).
    pub has_target: bool,
    /// Eq 11 per sole: ė = J q̇* − ẋ, pelvis axes.
    pub velocity_error: [Twist; 2],
    /// Eq 31: D_k − D_0 of the current swing in world x, y (m), while armed.
    pub landing_shift_xy_m: [f64; 2],
    pub landing_active: bool,
    pub landing_step_index: u32,
    pub report: TickReport,
}

impl TickOutput {
    /// Output buffers for a model with `n_rows` QP rows.
    pub fn new(n_rows: usize) -> Self {
        Self {
            qdot_rad_s: JointVector::zeros(),
            q_target_rad: JointVector::zeros(),
            has_target: false,
            velocity_error: [Twist::zeros(); 2],
            landing_shift_xy_m: [0.0; 2],
            landing_active: false,
            landing_step_index: 0,
            report: TickReport {
                faults: FaultFlags::NONE,
                qp: no_solve(),
                row_distance_m: vec![f64::INFINITY; n_rows],
                row_present: vec![false; n_rows],
                row_in_qp: vec![false; n_rows],
                row_active: vec![false; n_rows],
                bound_active_lower: [false; MAX_JOINTS],
                bound_active_upper: [false; MAX_JOINTS],
                min_distance_m: f64::INFINITY,
                obstacles_used: 0,
            },
        }
    }
}

/// The outcome reported for a tick that never reached the solver (a hold).
pub(crate) fn no_solve() -> QpOutcome {
    QpOutcome {
        status: QpStatus::InvalidInput,
        path: SolvePath::Failed,
        iterations: 0,
        corrections: 0,
        stationarity_residual: 0.0,
        max_violation: 0.0,
    }
}
