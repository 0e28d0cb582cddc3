//! ZMP reference from the footstep plan: the centre of the support sole rectangle in
//! single support, a smooth (cubic) transfer between the soles in double support.
//! Allocation-free and panic-free: evaluated for each new preview sample.

use nalgebra::Vector2;

use super::foot_rectangle::FootRectangle;
use super::footstep_plan::{FootstepPlan, Phase};
use super::swing::smoothstep3;

/// ZMP reference (world xy, m) at `tick`.
pub fn zmp_reference_at(plan: &FootstepPlan, rect: &FootRectangle, tick: u64) -> Vector2<f64> {
    let center = |k: usize| plan.support_footstep(k).map(|f| rect.center_world_m(&f));
    let initial_mid =
        0.5 * (rect.center_world_m(&plan.initial(0)) + rect.center_world_m(&plan.initial(1)));
    let ds = plan.ticks().double_support.max(1) as f64;
    match plan.phase_at(tick) {
        Phase::InitialHold => initial_mid,
        Phase::Transfer { next, elapsed } => {
            let from = match next.checked_sub(1) {
                Some(prev) => center(prev).unwrap_or(initial_mid),
                None => initial_mid,
            };
            let to = center(next).unwrap_or(from);
            lerp(&from, &to, smoothstep3(elapsed as f64 / ds))
        }
        Phase::Swing { step, .. } => center(step).unwrap_or(initial_mid),
        Phase::FinalTransfer { elapsed } => {
            let (from, mid) = final_points(plan, rect).unwrap_or((initial_mid, initial_mid));
            lerp(&from, &mid, smoothstep3(elapsed as f64 / ds))
        }
        Phase::FinalHold => final_points(plan, rect).map_or(initial_mid, |(_, mid)| mid),
    }
}

/// Support centre of the last swing and the midpoint of the final two soles.
fn final_points(plan: &FootstepPlan, rect: &FootRectangle) -> Option<(Vector2<f64>, Vector2<f64>)> {
    let last = plan.step_count().checked_sub(1)?;
    let support = rect.center_world_m(&plan.support_footstep(last)?);
    let landed = rect.center_world_m(&plan.footstep(last)?.pose);
    Some((support, 0.5 * (support + landed)))
}

/// `a (1 − s) + b s`, exact at both ends.
pub fn lerp(a: &Vector2<f64>, b: &Vector2<f64>, s: f64) -> Vector2<f64> {
    a * (1.0 - s) + b * s
}
