//! Every mutable buffer of the tick, sized once from the [`ControllerModel`].

use super::setup::{ControllerModel, RowKind};
use crate::collision::{pair_geometry_to, CollisionVolume, PairGeometry, VolumeShape};
use crate::model::{
    forward_kinematics, sole_jacobians, JointVector, KinematicsWorkspace, PointJacobian,
};
use crate::qp::tasks::Twist;
use crate::qp::{QpProblem, QpSetupError, QpSolver};
use nalgebra::{Isometry3, Vector3};

/// Why a workspace could not be made.
#[derive(Debug, thiserror::Error)]
pub enum WorkspaceError {
    #[error("QP solver setup: {0}")]
    Solver(QpSetupError),
    #[error("obstacle volume: {0}")]
    Volume(String),
}

/// The tick's working memory: reuse one instance for every tick.
pub struct TickWorkspace {
    pub(crate) kin: KinematicsWorkspace,
    pub(crate) problem: QpProblem,
    pub(crate) solver: QpSolver,
    pub(crate) obstacle_volumes: Vec<CollisionVolume>,
    pub(crate) pair: PairGeometry,
    pub(crate) jac_a: PointJacobian,
    pub(crate) jac_b: PointJacobian,
    pub(crate) xdot: [Twist; 2],
    pub(crate) grad_f: JointVector,
    pub(crate) qdot_previous: JointVector,
    pub(crate) x: JointVector,
    /// Last target: what a hold without a fresh snapshot keeps commanding.
    pub(crate) hold_target: Option<JointVector>,
    /// The snapshot `hold_target` was built from (the velocity-change window).
    pub(crate) last_q_used: Option<JointVector>,
    /// Input obstacle index in each obstacle slot (valid for the slots in use).
    pub(crate) slot_obstacle: Vec<usize>,
    /// Scratch volume for the landing test against every held obstacle.
    pub(crate) arming_volume: CollisionVolume,
    /// Footstep whose swing armed eq 31 (latched until the next footstep).
    pub(crate) armed_step: Option<u32>,
    pub(crate) landing_step: Option<u32>,
    pub(crate) landing_shift_xy_m: [f64; 2],
}

impl TickWorkspace {
    /// Allocates every buffer and sets up the solver once.
    pub fn new(model: &ControllerModel) -> Result<Self, WorkspaceError> {
        let n_rows = model.n_rows();
        let n_vars = model.robot.n_joints();
        let placeholder = VolumeShape::OrientedBox {
            frame_T_box: Isometry3::identity(),
            half_extents_m: Vector3::new(0.01, 0.01, 0.01),
        };
        let obstacle_volumes = (0..model.max_obstacles)
            .map(|_| CollisionVolume::new(&placeholder))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| WorkspaceError::Volume(e.to_string()))?;
        let arming_volume = CollisionVolume::new(&placeholder)
            .map_err(|e| WorkspaceError::Volume(e.to_string()))?;
        Ok(Self {
            kin: KinematicsWorkspace::new(&model.robot),
            problem: QpProblem::new(n_vars, n_rows),
            solver: QpSolver::new(n_vars, n_rows, &model.solver).map_err(WorkspaceError::Solver)?,
            obstacle_volumes,
            pair: PairGeometry::default(),
            jac_a: PointJacobian::zeros(),
            jac_b: PointJacobian::zeros(),
            xdot: [Twist::zeros(); 2],
            grad_f: JointVector::zeros(),
            qdot_previous: JointVector::zeros(),
            x: JointVector::zeros(),
            hold_target: None,
            last_q_used: None,
            slot_obstacle: vec![0; model.max_obstacles],
            arming_volume,
            armed_step: None,
            landing_step: None,
            landing_shift_xy_m: [0.0; 2],
        })
    }

    /// Kinematics of the last tick (poses and Jacobians at its measured q).
    pub fn kinematics(&self) -> &KinematicsWorkspace {
        &self.kin
    }

    /// The snapshot the last target was built from (invariant 1 of `command.rs`
    /// holds against it); None before the first.
    pub fn last_q_used(&self) -> Option<&JointVector> {
        self.last_q_used.as_ref()
    }

    /// The QP of the last assembled tick (for differential tests and benches).
    pub fn problem(&self) -> &QpProblem {
        &self.problem
    }

    /// The QP solver (its fallback counts, multipliers).
    pub fn solver(&self) -> &QpSolver {
        &self.solver
    }

    /// The QP solver (to switch the warm start off, or read its multipliers).
    pub fn solver_mut(&mut self) -> &mut QpSolver {
        &mut self.solver
    }

    /// Brings the tick's working set into the caches shortly before a release
    /// (issue 12, Build item 4): the kinematics and the self-pair distances at the
    /// last target, and a re-solve of the last QP into a scratch vector. Nothing
    /// the next tick reads is changed: the kinematics and pair buffers are
    /// rewritten by every tick, and the same QP gives the solver the same answer
    /// and active set back. Allocation-free on the `active_set` backend (on
    /// `clarabel` the re-solve may reach Clarabel). Not on the tick's path: call
    /// it on waking a little before the release time.
    pub fn rehearse(&mut self, model: &ControllerModel) {
        if let Some(q) = self.hold_target {
            forward_kinematics(&model.robot, &mut self.kin, &q);
            sole_jacobians(&model.robot, &mut self.kin);
            for kind in &model.rows {
                if let RowKind::SelfPair { a, b } = *kind {
                    let (Some(sa), Some(sb)) = (model.segments.get(a), model.segments.get(b))
                    else {
                        continue;
                    };
                    let pose_a = *self.kin.pelvis_T_link(sa.link);
                    let pose_b = *self.kin.pelvis_T_link(sb.link);
                    let _ =
                        pair_geometry_to(&sa.volume, &pose_a, &sb.volume, &pose_b, &mut self.pair);
                }
            }
        }
        let mut scratch = JointVector::zeros();
        let _ = self.solver.solve(&self.problem, &mut scratch);
    }

    /// Forgets the hold target and the previous solution (a fresh start).
    pub fn reset(&mut self) {
        self.hold_target = None;
        self.last_q_used = None;
        self.armed_step = None;
        self.qdot_previous = JointVector::zeros();
        self.landing_step = None;
        self.landing_shift_xy_m = [0.0; 2];
    }
}
