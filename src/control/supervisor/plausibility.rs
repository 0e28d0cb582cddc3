//! The encoder-glitch rule: a snapshot whose joint angles moved further than the
//! velocity limits allow since the last accepted snapshot is refused.

use crate::model::JointVector;

/// `|q_new − q_last|_j ≤ margin · q̇_max,j · Δt + tolerance_rad` on every joint j,
/// with Δt the difference of the two snapshots' source timestamps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plausibility {
    /// Per-joint velocity limit q̇_max (rad/s), `[joints].velocity_limit_rad_s`.
    pub velocity_limit_rad_s: JointVector,
    /// How much faster than q̇_max a measured joint may move
    /// (`service.plausibility_margin`, ≥ 1): servo overshoot, impacts.
    pub margin: f64,
    /// Motion always allowed, whatever Δt (`service.plausibility_tolerance_rad`):
    /// encoder noise and quantisation.
    pub tolerance_rad: f64,
}

impl Plausibility {
    /// Largest step joint `j` may take in `dt_s` seconds (rad).
    #[must_use]
    pub fn allowed_step_rad(&self, j: usize, dt_s: f64) -> f64 {
        let v = self.velocity_limit_rad_s.get(j).copied().unwrap_or(0.0);
        self.margin * v * dt_s.max(0.0) + self.tolerance_rad
    }

    /// Whether `q` taken at `t_ns` can follow `q_last` taken at `t_last_ns`.
    #[must_use]
    pub fn is_plausible(
        &self,
        q_last: &JointVector,
        t_last_ns: u64,
        q: &JointVector,
        t_ns: u64,
    ) -> bool {
        let dt_s = t_ns.saturating_sub(t_last_ns) as f64 * 1e-9;
        q.iter()
            .zip(q_last.iter())
            .enumerate()
            .all(|(j, (a, b))| (a - b).abs() <= self.allowed_step_rad(j, dt_s))
    }
}
