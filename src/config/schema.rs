//! Typed controller configuration (`config/robots/coman.toml`): serde structs whose field
//! names carry units. Parsing only; the checks live in `validate.rs`. Unknown keys
//! are refused by the loader (`loader.rs`), every one at once, so the structs do
//! not `deny_unknown_fields` (serde would stop at the first).

use serde::{Deserialize, Serialize};

/// The whole controller configuration file.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ControllerConfig {
    pub robot: RobotSection,
    pub joints: JointsSection,
    pub segments: Vec<SegmentSection>,
    pub collision: CollisionSection,
    pub velocity_damper: VelocityDamperSection,
    pub joint_limit_damper: JointLimitDamperSection,
    pub cartesian: CartesianSection,
    pub joint_tasks: JointTasksSection,
    pub solver: SolverSection,
    pub service: ServiceSection,
}

/// `[robot]`: the URDF, the base link and the two leg chains.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RobotSection {
    /// URDF path, relative to the config file.
    pub urdf: String,
    /// Base link of both chains (the pelvis); every kinematic quantity is in its frame.
    pub base_link: String,
    /// Tick period Δt (s).
    pub period_s: f64,
    /// Exactly two legs: left, then right.
    pub legs: Vec<LegSection>,
}

/// `[[robot.legs]]`: one chain of 5 to 8 revolute joints from the base to a sole frame.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct LegSection {
    pub name: String,
    /// Joint names, proximal to distal.
    pub joints: Vec<String>,
    /// URDF link the sole is fixed to (a sole link, or the last ankle link).
    pub sole_frame: String,
    /// Optional: the sole's origin in the `sole_frame` link's frame (m); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sole_offset_xyz_m: Option<[f64; 3]>,
    /// Optional: the sole's rotation in that frame, URDF roll-pitch-yaw (rad); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sole_offset_rpy_rad: Option<[f64; 3]>,
}

/// `[joints]`: velocity limits and the nominal stance.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct JointsSection {
    /// Optional: one |q̇| limit for every joint (rad/s), for a URDF whose values are
    /// placeholders (COMAN's). Absent: each joint's URDF `<limit velocity>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_limit_rad_s: Option<f64>,
    /// Stance per leg, in chain order (rad); both legs use it.
    pub stance_rad: Vec<f64>,
}

/// `[[segments]]`: one swept-sphere volume in a link frame.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct SegmentSection {
    /// `<leg>_<part>`, e.g. `left_thigh`; part is thigh, calf, ankle or foot.
    pub name: String,
    pub link: String,
    /// `capsule` (a_m, b_m, radius_m) or `round_box` (center_m, half_extents_m, radius_m).
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_extents_m: Option<[f64; 3]>,
    pub radius_m: f64,
}

/// `[collision]`: self-collision pairs and obstacle pairs.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct CollisionSection {
    /// Segment-name pairs between the legs (the paper's 7).
    pub pairs: Vec<[String; 2]>,
    /// Parts of the swing leg checked against every obstacle (foot, calf, thigh).
    pub obstacle_segments: Vec<String>,
    /// Obstacles accepted at once; fixes the QP row count.
    pub max_obstacles: usize,
}

/// `[velocity_damper]`: eq 21.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct VelocityDamperSection {
    pub xi_m_s: f64,
    pub d_s_m: f64,
    pub d_i_m: f64,
}

/// `[joint_limit_damper]`: eq 25-27.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct JointLimitDamperSection {
    pub xi_q_rad_s: f64,
    pub q_s_rad: f64,
    pub q_i_rad: f64,
}

/// `[cartesian]`: eq 7-10.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct CartesianSection {
    /// K_cart per DoF [vx vy vz wx wy wz] (1/s).
    pub k_cart_1_s: [f64; 6],
    pub w_cart: f64,
}

/// `[joint_tasks]`: eq 12-20.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct JointTasksSection {
    pub w_jnt: f64,
    pub a_manipulability: f64,
    pub a_tikhonov: f64,
    pub a_previous: f64,
}

/// `[solver]`: Clarabel and the certified warm start.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct SolverSection {
    pub max_iter: u32,
    pub tol_feas: f64,
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
    pub warm_tol_stationarity: f64,
    pub warm_tol_feasibility: f64,
    pub warm_max_corrections: u32,
    /// Backend of the hard QP: `"active_set"` (default: the dual active-set
    /// solver, Clarabel only as its counted last resort) or `"clarabel"` (the
    /// certified warm start, else Clarabel).
    #[serde(default = "default_backend")]
    pub backend: String,
    /// Active-set backend: most steps per solve before falling back to Clarabel
    /// (default 200).
    #[serde(default = "default_active_set_max_iter")]
    pub active_set_max_iter: u32,
    /// Active-set backend: largest accepted violation of a row or bound
    /// (row units, rad/s for bounds; default 1e-10).
    #[serde(default = "default_active_set_tol_feasibility")]
    pub active_set_tol_feasibility: f64,
    /// ℓ1 weight of a slack in the relaxed QP, relative to the problem's scale
    /// (default 1e4: far above every task, so a row is given up only as far as the
    /// joint bounds force it).
    #[serde(default = "default_relaxed_weight_l1")]
    pub relaxed_weight_l1: f64,
    /// Quadratic weight of a slack in the relaxed QP (default 1).
    #[serde(default = "default_relaxed_weight_quadratic")]
    pub relaxed_weight_quadratic: f64,
}

/// The `[solver] backend` names.
pub const SOLVER_BACKENDS: [&str; 2] = ["active_set", "clarabel"];

fn default_backend() -> String {
    SOLVER_BACKENDS[0].to_string()
}

fn default_active_set_max_iter() -> u32 {
    200
}

fn default_active_set_tol_feasibility() -> f64 {
    1e-10
}

fn default_relaxed_weight_l1() -> f64 {
    1e4
}

fn default_relaxed_weight_quadratic() -> f64 {
    1.0
}

/// `[service]`: the real-time loop around the tick.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ServiceSection {
    pub stale_after_s: f64,
    pub gait_stale_after_s: f64,
    pub obstacles_stale_after_s: f64,
    pub joint_range_margin_rad: f64,
    /// Largest sequence step accepted within a publisher epoch; a larger leap is
    /// refused without becoming the reference (a poisoned counter).
    pub max_sequence_jump: u64,
    /// A snapshot whose joints moved faster than this many times their velocity
    /// limit since the last accepted one is refused as implausible (≥ 1).
    pub plausibility_margin: f64,
    /// Joint motion always allowed between two snapshots (rad): encoder noise.
    pub plausibility_tolerance_rad: f64,
    /// Core to pin the control thread to; −1 leaves it unpinned.
    pub cpu_core: i64,
    /// SCHED_FIFO priority 1-99; 0 leaves the default scheduler.
    pub fifo_priority: i32,
    pub lock_memory: bool,
    /// Clock trigger only: wake this long (s) before each release and rehearse the
    /// tick (`TickWorkspace::rehearse`) so that its working set is in the caches
    /// at the release. Optional; 0 (the default) turns it off.
    #[serde(default)]
    pub rehearse_lead_s: f64,
}
