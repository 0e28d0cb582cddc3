//! Scenario files (`config/scenarios/*.toml`): the footsteps, timing, W_e relaxation,
//! body heights, preview-control weights and obstacles of one walking experiment.
//!
//! Read by the crate's one setup-file loader (`config/loader.rs`: every unknown key
//! with a did-you-mean, every wrong value) and validated once at start-up; a refused
//! file yields a [`ScenarioError`] naming the file and every problem found (key and
//! reason). Every key is required unless its doc comment says otherwise. Frames: world,
//! x forward, y left, z up, ground at z = 0. This module never runs in the tick.

use serde::Deserialize;

pub use super::stabiliser_spec::StabiliserSpec;

pub use crate::config::Problem;

/// A refused scenario file: the file and every problem found in it (the one
/// setup-file error of the crate, shared with the controller config).
pub type ScenarioError = crate::config::ConfigError;

/// Which leg: `"left"` (index 0) or `"right"` (index 1).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LegName {
    /// Left leg, index 0.
    Left,
    /// Right leg, index 1.
    Right,
}

impl LegName {
    /// Leg index: 0 = left, 1 = right.
    pub fn index(self) -> usize {
        match self {
            LegName::Left => 0,
            LegName::Right => 1,
        }
    }
}

/// A Cartesian DoF of a sole task, in W_e order `vx vy vz wx wy wz` (pelvis axes).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CartesianDof {
    /// Translation along x (index 0).
    X,
    /// Translation along y (index 1).
    Y,
    /// Translation along z (index 2).
    Z,
    /// Rotation about x (index 3).
    Wx,
    /// Rotation about y (index 4).
    Wy,
    /// Rotation about z (index 5).
    Wz,
}

impl CartesianDof {
    /// Index of this DoF inside one sole's 6 W_e entries.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ScenarioSpec {
    /// Scenario name; equals the file stem (`cross_legged`).
    pub name: String,
    /// One-line description for reports.
    pub description: String,
    /// Landing modification (paper eq 31) allowed in swings whose planned landing comes
    /// within `landing_margin_m` of an obstacle.
    pub landing_modification: bool,
    /// Margin (m) around the foot rectangle for arming landing modification; the
    /// controller's d_s.
    pub landing_margin_m: f64,
    /// Phase durations.
    pub timing: TimingSpec,
    /// Initial feet, first swing leg, swing clearance.
    pub feet: FeetSpec,
    /// The footstep list.
    pub footsteps: FootstepsSpec,
    /// W_e schedule (paper Sec II-A.1).
    pub weights: WeightsSpec,
    /// Body heights for the cart-table model and the pelvis.
    pub body: BodySpec,
    /// Preview control (Kajita et al. 2003).
    pub preview: PreviewSpec,
    /// Obstacle boxes in the world frame. Optional: none if absent.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The sole rectangle of the robot that walks it. Optional: COMAN's (the paper's
    /// 0.14 × 0.09 m); a scenario scaled to another robot carries that robot's
    /// (`gait::scaling`).
    #[serde(default)]
    pub foot: super::foot_rectangle::FootRectangle,
    /// Active compliance stabiliser (paper Sec III, its ref [19]). Optional table,
    /// every key optional: the defaults of [`StabiliserSpec`].
    #[serde(default)]
    pub stabiliser: StabiliserSpec,
}

/// Phase durations (s); each a whole number of periods.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct TimingSpec {
    /// Generator period (s); must equal the controller's.
    pub period_s: f64,
    /// Opening double-support hold (s), ZMP between the feet; longer than the preview
    /// horizon.
    pub initial_hold_s: f64,
    /// Double support before every step (s); the ZMP moves onto the next support foot.
    pub double_support_s: f64,
    /// Single support (swing) of every step (s).
    pub single_support_s: f64,
    /// Closing double-support hold after the last step's weight transfer (s).
    pub final_hold_s: f64,
}

/// Initial feet and swing height.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct FeetSpec {
    /// Lateral distance between the ankle axes at the start (m); the centre line is y = 0.
    pub initial_spacing_m: f64,
    /// Leg that swings first; legs alternate.
    pub first_swing_leg: LegName,
    /// Peak height of the sole above the ground in swing (m).
    pub clearance_m: f64,
}

/// Footsteps as step lengths from the previous footstep.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct FootstepsSpec {
    /// Steps in order; step k lands `length_m` ahead (x) of footstep k − 1 (the
    /// initial feet count as footstep −1 at x = 0).
    pub steps: Vec<StepSpec>,
    /// Append a closing step that brings the trailing foot alongside the last
    /// footstep at the initial width, so the run ends feet side by side.
    pub closing_step: bool,
}

/// One step of the list.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct StepSpec {
    /// Forward spacing from the previous footstep to this one (m).
    pub length_m: f64,
    /// Lateral offset of this footstep towards the centre line (m), from the leg's
    /// initial y. Optional, default 0.
    #[serde(default)]
    pub inward_m: f64,
}

/// W_e schedule: relaxed entries drop to `relaxed` during swing, cubic blends at both ends.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct WeightsSpec {
    /// Default W_e diagonal entry (all 2 × 6 task rows).
    pub default: f64,
    /// Relaxed W_e entry in mid-swing.
    pub relaxed: f64,
    /// Duration of each cubic blend (s), at lift-off and before touchdown.
    pub blend_s: f64,
    /// Swing sole DoFs relaxed during swing.
    pub relaxed_swing: Vec<CartesianDof>,
    /// Support sole DoFs relaxed during swing.
    pub relaxed_support: Vec<CartesianDof>,
}

/// Body heights above the soles (ground).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct BodySpec {
    /// Cart-table height z_c of the CoM above the sole (m).
    pub com_height_m: f64,
    /// Pelvis (Waist frame) height above the soles (m).
    pub pelvis_height_m: f64,
    /// Pelvis = CoM − this offset, horizontal, in pelvis axes (m).
    pub pelvis_offset_from_com_m: [f64; 2],
}

/// Preview control weights and horizon.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct PreviewSpec {
    /// Preview horizon (s); a whole number of periods.
    pub horizon_s: f64,
    /// Weight on the ZMP error (1/m²).
    pub q: f64,
    /// Weight on the jerk increment (s⁶/m²).
    pub r: f64,
}

/// An obstacle box standing in the world frame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ObstacleSpec {
    /// Name for metrics and plots; unique in the file.
    pub name: String,
    /// Box centre in the world frame (m).
    pub center_m: [f64; 3],
    /// Full box size along its own x, y, z axes (m).
    pub size_m: [f64; 3],
    /// Rotation of the box about world z (rad).
    pub yaw_rad: f64,
}
