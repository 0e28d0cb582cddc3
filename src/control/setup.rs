//! The frozen controller model: the robot, its collision volumes, the pair list,
//! the row layout of the QP and every gain, built once from a validated config.

use nalgebra::Vector3;

use super::supervisor::{Plausibility, SupervisorSettings};
use crate::collision::{CollisionVolume, VolumeShape};
use crate::config::schema::SegmentSection;
use crate::config::LoadedConfig;
use crate::model::{forward_kinematics, JointVector, KinematicsWorkspace, LinkId, RobotModel};
use crate::qp::bounds::JointLimitDamper;
use crate::qp::tasks::ObjectiveWeights;
use crate::qp::{SolverBackend, SolverSettings};

// A joint vector is the QP's variable vector: the two capacities are one.
const _: () = assert!(crate::qp::MAX_VARS == crate::model::MAX_JOINTS);

/// Segment parts of a leg, in index order.
pub const PARTS: [&str; 4] = crate::config::SEGMENT_PARTS;

/// Velocity damper of the collision pairs (eq 21).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityDamper {
    pub xi_m_s: f64,
    pub d_s_m: f64,
    pub d_i_m: f64,
}

/// One collision volume on a leg.
#[derive(Debug)]
pub struct Segment {
    pub name: String,
    pub leg: usize,
    /// Index into [`PARTS`].
    pub part: usize,
    pub link: LinkId,
    pub volume: CollisionVolume,
    /// Radius of the sphere about the volume's core centre that holds it (m).
    pub bounding_radius_m: f64,
}

/// What the QP row `i` stands for; row identity never changes between ticks, so the
/// previous tick's active set carries over to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// Self-collision pair (indices into `segments`).
    SelfPair { a: usize, b: usize },
    /// Obstacle slot `obstacle` against part `part` of the swing leg.
    Obstacle { obstacle: usize, part: usize },
}

/// Everything the tick reads and never writes.
#[derive(Debug)]
pub struct ControllerModel {
    pub robot: RobotModel,
    pub segments: Vec<Segment>,
    /// `segment_index[leg][part]`.
    pub segment_index: [[usize; 4]; 2],
    pub rows: Vec<RowKind>,
    pub self_pair_count: usize,
    pub obstacle_parts: Vec<usize>,
    /// Index of the foot in [`PARTS`] (the landing test of eq 31).
    pub foot_part: usize,
    pub max_obstacles: usize,
    /// An obstacle whose bounding sphere is farther than this from the pelvis can
    /// never come within d_i of a leg (m): the longest leg chain stretched, plus the
    /// largest segment, plus d_i. Such obstacles are culled.
    pub obstacle_reach_m: f64,
    /// The input rules of the supervisor.
    pub supervision: SupervisorSettings,
    pub period_s: f64,
    pub damper: VelocityDamper,
    pub joint_damper: JointLimitDamper,
    pub velocity_limit_rad_s: JointVector,
    pub k_cart_1_s: [f64; 6],
    pub weights: ObjectiveWeights,
    pub a_manipulability: f64,
    pub a_previous: f64,
    pub solver: SolverSettings,
    /// Nominal stance of both legs (rad).
    pub stance_rad: JointVector,
    /// Measured angles may exceed the URDF limits by this much before being refused (rad).
    pub joint_range_margin_rad: f64,
    /// Skip the exact distance of obstacle pairs that cannot come within d_i
    /// (on; off only to bench the path before issue 12).
    pub broad_phase_enabled: bool,
}

/// Setup failure after validation (should not happen for a validated config).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("segment `{segment}`: {reason}")]
    Segment { segment: String, reason: String },
}

impl ControllerModel {
    /// Builds the frozen model from a validated config.
    pub fn from_config(loaded: &LoadedConfig) -> Result<Self, SetupError> {
        let c = &loaded.config;
        let robot = loaded.model.clone();
        let mut segments = Vec::with_capacity(c.segments.len());
        let mut segment_index = [[usize::MAX; 4]; 2];
        for s in &c.segments {
            let bad = |reason: String| SetupError::Segment {
                segment: s.name.clone(),
                reason,
            };
            let (leg_name, part_name) =
                s.name.split_once('_').ok_or_else(|| bad("no leg".into()))?;
            let leg = c
                .robot
                .legs
                .iter()
                .position(|l| l.name == leg_name)
                .ok_or_else(|| bad("unknown leg".into()))?;
            let part = PARTS
                .iter()
                .position(|p| *p == part_name)
                .ok_or_else(|| bad("unknown part".into()))?;
            let link = robot
                .link_id(&s.link)
                .ok_or_else(|| bad("unknown link".into()))?;
            let volume = CollisionVolume::new(&shape_of(s)).map_err(|e| bad(e.to_string()))?;
            segment_index[leg][part] = segments.len();
            let bounding_radius_m = volume.shape().bounding_radius_m();
            segments.push(Segment {
                name: s.name.clone(),
                leg,
                part,
                link,
                volume,
                bounding_radius_m,
            });
        }
        let find = |name: &str| segments.iter().position(|s| s.name == name);
        let mut rows = Vec::new();
        for [a, b] in &c.collision.pairs {
            let (Some(a), Some(b)) = (find(a), find(b)) else {
                return Err(SetupError::Segment {
                    segment: format!("{a}/{b}"),
                    reason: "pair names an unknown segment".into(),
                });
            };
            rows.push(RowKind::SelfPair { a, b });
        }
        let self_pair_count = rows.len();
        let obstacle_parts: Vec<usize> = c
            .collision
            .obstacle_segments
            .iter()
            .filter_map(|p| PARTS.iter().position(|q| q == p))
            .collect();
        for obstacle in 0..c.collision.max_obstacles {
            for &part in &obstacle_parts {
                rows.push(RowKind::Obstacle { obstacle, part });
            }
        }
        let mut stance_rad = JointVector::zeros();
        for leg in 0..2 {
            for (k, q) in robot.leg_joints(leg).zip(&c.joints.stance_rad) {
                stance_rad[k] = *q;
            }
        }
        let jt = &c.joint_tasks;
        let obstacle_reach_m = leg_reach_m(&robot, &segments) + c.velocity_damper.d_i_m;
        // One limit for all joints when the config gives it (COMAN's URDF values are
        // placeholders), else each joint's URDF limit.
        let velocity_limit_rad_s = match c.joints.velocity_limit_rad_s {
            Some(v) => JointVector::from_fn(|j, _| if j < robot.n_joints() { v } else { 0.0 }),
            None => *robot.velocity_limits_rad_s(),
        };
        let sv = &c.service;
        let ns = |s: f64| (s * 1e9).round().max(0.0) as u64;
        let supervision = SupervisorSettings {
            sensor_stale_after_ns: ns(sv.stale_after_s),
            gait_stale_after_ns: ns(sv.gait_stale_after_s),
            obstacles_stale_after_ns: ns(sv.obstacles_stale_after_s),
            max_sequence_jump: sv.max_sequence_jump,
            plausibility: Plausibility {
                velocity_limit_rad_s,
                margin: sv.plausibility_margin,
                tolerance_rad: sv.plausibility_tolerance_rad,
            },
        };
        let foot_part = PARTS
            .iter()
            .position(|p| *p == "foot")
            .unwrap_or(PARTS.len() - 1);
        Ok(Self {
            robot,
            segments,
            segment_index,
            rows,
            self_pair_count,
            obstacle_parts,
            foot_part,
            max_obstacles: c.collision.max_obstacles,
            obstacle_reach_m,
            supervision,
            period_s: c.robot.period_s,
            damper: VelocityDamper {
                xi_m_s: c.velocity_damper.xi_m_s,
                d_s_m: c.velocity_damper.d_s_m,
                d_i_m: c.velocity_damper.d_i_m,
            },
            joint_damper: JointLimitDamper {
                xi_q_rad_s: c.joint_limit_damper.xi_q_rad_s,
                q_s_rad: c.joint_limit_damper.q_s_rad,
                q_i_rad: c.joint_limit_damper.q_i_rad,
            },
            velocity_limit_rad_s,
            k_cart_1_s: c.cartesian.k_cart_1_s,
            weights: ObjectiveWeights {
                w_cart: c.cartesian.w_cart,
                w_jnt: jt.w_jnt,
                a_sum: jt.a_manipulability + jt.a_tikhonov + jt.a_previous,
            },
            a_manipulability: jt.a_manipulability,
            a_previous: jt.a_previous,
            solver: SolverSettings {
                max_iter: c.solver.max_iter,
                tol_feas: c.solver.tol_feas,
                tol_gap_abs: c.solver.tol_gap_abs,
                tol_gap_rel: c.solver.tol_gap_rel,
                warm_tol_stationarity: c.solver.warm_tol_stationarity,
                warm_tol_feasibility: c.solver.warm_tol_feasibility,
                warm_max_corrections: c.solver.warm_max_corrections,
                warm_start_enabled: true,
                backend: if c.solver.backend == "clarabel" {
                    SolverBackend::Clarabel
                } else {
                    SolverBackend::ActiveSet
                },
                active_set_max_iter: c.solver.active_set_max_iter,
                active_set_tol_feasibility: c.solver.active_set_tol_feasibility,
                relaxed_weight_l1: c.solver.relaxed_weight_l1,
                relaxed_weight_quadratic: c.solver.relaxed_weight_quadratic,
            },
            stance_rad,
            joint_range_margin_rad: c.service.joint_range_margin_rad,
            broad_phase_enabled: true,
        })
    }

    /// Number of QP inequality rows: self pairs + max_obstacles × obstacle parts.
    pub fn n_rows(&self) -> usize {
        self.rows.len()
    }

    /// Human-readable name of row `i` (setup code; allocates).
    pub fn row_name(&self, i: usize) -> String {
        match self.rows.get(i) {
            Some(RowKind::SelfPair { a, b }) => {
                format!("{}-{}", self.segments[*a].name, self.segments[*b].name)
            }
            Some(RowKind::Obstacle { obstacle, part }) => {
                format!("swing_{}-obstacle{}", PARTS[*part], obstacle)
            }
            None => format!("row{i}"),
        }
    }
}

/// Upper bound of the distance from the pelvis to any point of any segment (m), for
/// any q: the distances between consecutive joint origins of a chain do not depend
/// on q, so their sum (pelvis → first joint → … → sole) bounds how far a chain
/// reaches; each segment adds its centre offset and bounding radius.
fn leg_reach_m(robot: &RobotModel, segments: &[Segment]) -> f64 {
    let mut kin = KinematicsWorkspace::new(robot);
    forward_kinematics(robot, &mut kin, &JointVector::zeros());
    let mut chain = 0.0f64;
    for leg in 0..2 {
        let mut length = 0.0;
        let mut previous = nalgebra::Point3::origin();
        for j in robot.leg_joints(leg) {
            let origin = kin.joint_origin_pelvis(j);
            length += (origin - previous).norm();
            previous = origin;
        }
        length += (kin.pelvis_T_sole(leg).translation.vector - previous.coords).norm();
        chain = chain.max(length);
    }
    let segment = segments
        .iter()
        .map(|s| s.volume.center_m().coords.norm() + s.bounding_radius_m)
        .fold(0.0, f64::max);
    chain + segment
}

fn shape_of(s: &SegmentSection) -> VolumeShape {
    let p = |v: Option<[f64; 3]>| {
        let v = v.unwrap_or_default();
        nalgebra::Point3::new(v[0], v[1], v[2])
    };
    match s.kind.as_str() {
        "capsule" => VolumeShape::Capsule {
            a_m: p(s.a_m),
            b_m: p(s.b_m),
            radius_m: s.radius_m,
        },
        _ => {
            let h = s.half_extents_m.unwrap_or_default();
            VolumeShape::RoundBox {
                center_m: p(s.center_m),
                half_extents_m: Vector3::new(h[0], h[1], h[2]),
                radius_m: s.radius_m,
            }
        }
    }
}
