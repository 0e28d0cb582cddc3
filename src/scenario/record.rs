//! What a scenario run records: one row of its trajectory per tick (what the CSV
//! holds) and one landing per touchdown.

use serde::Serialize;

use crate::control::FaultFlags;
use crate::qp::{QpStatus, SolvePath};

/// Everything recorded at one tick (world frame unless named otherwise).
#[derive(Clone, Debug)]
pub struct TickRecord {
    pub time_s: f64,
    pub step_index: usize,
    /// 0 double, 1 left, 2 right.
    pub support: u8,
    pub swing_leg: Option<usize>,
    /// The plant's joint angles (rad), the robot's n joints.
    pub q_rad: Vec<f64>,
    /// The tick's joint targets q* (rad); `q_rad` is the plant after tracking them.
    pub q_target_rad: Vec<f64>,
    /// Planned sole positions [left, right] and measured ones (plant).
    pub sole_ref_m: [[f64; 3]; 2],
    pub sole_m: [[f64; 3]; 2],
    /// Planned and measured pelvis (hip) position.
    pub pelvis_ref_m: [f64; 3],
    pub pelvis_m: [f64; 3],
    /// Measured pelvis orientation, quaternion [w, x, y, z].
    pub pelvis_quat: [f64; 4],
    /// Per QP row: distance (m) where present, at the q the tick was given: the
    /// previous row's `q_rad` (the start stance for the first row).
    pub row_distance_m: Vec<Option<f64>>,
    /// Per QP row: distance (m) where present, at this row's own `q_rad` (the plant
    /// after the tick's target), with this row's gait and obstacles: what an
    /// independent check recomputes from the row alone.
    pub row_distance_at_row_q_m: Vec<Option<f64>>,
    pub row_in_qp: Vec<bool>,
    pub row_active: Vec<bool>,
    pub w_e: [f64; crate::gait::W_E_LEN],
    pub path: SolvePath,
    pub status: QpStatus,
    pub iterations: u32,
    pub faults: FaultFlags,
    pub landing_active: bool,
    pub landing_shift_m: [f64; 2],
    pub zmp_m: [f64; 2],
    pub com_m: [f64; 3],
    /// Sole orientation error |log(R_ref R_fkᵀ)| [left, right] (rad).
    pub sole_rotation_error_rad: [f64; 2],
    /// Wall time of the tick (ns). Not in the CSV: the CSV is deterministic.
    pub tick_ns: u64,
}

/// One touchdown against the plan.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Landing {
    pub step: usize,
    pub leg: usize,
    /// Footstep as first planned, world xy (m).
    pub planned_m: [f64; 2],
    /// Footstep as finally targeted (after eq 31 shifts), world xy (m).
    pub target_m: [f64; 2],
    /// Measured sole at touchdown, world xyz (m).
    pub landed_m: [f64; 3],
}

impl Landing {
    /// Horizontal distance between the measured landing and its final target (m).
    pub fn error_m(&self) -> f64 {
        (self.landed_m[0] - self.target_m[0]).hypot(self.landed_m[1] - self.target_m[1])
    }
    /// How far eq 31 moved this footstep (m), world xy.
    pub fn shift_m(&self) -> [f64; 2] {
        [
            self.target_m[0] - self.planned_m[0],
            self.target_m[1] - self.planned_m[1],
        ]
    }
    /// True when eq 31 moved this footstep by more than 1 mm.
    pub fn modified(&self) -> bool {
        let s = self.shift_m();
        s[0].hypot(s[1]) > 1e-3
    }
}
