//! The one rule that carries a scenario written for COMAN (`config/scenarios/`) to
//! another biped: every length of the walk is scaled from the robot's legs, feet and
//! stance relative to COMAN's. Setup code only; applied when a scenario is loaded for
//! a robot other than COMAN (`scenario::scenario_for_robot`).
//!
//! - Forward lengths and heights (step lengths, swing clearance, obstacle depth and
//!   height, the CoM above the pelvis) scale by the leg-length ratio `s = L / L_coman`
//!   (L: first leg joint to sole, straight legs). The timing is kept: joint angles of a
//!   geometrically scaled walk are COMAN's, so with the same timing its joint speeds
//!   are COMAN's too (within every shipped robot's limits).
//! - The swing's heights (the clearance, and the height of every obstacle no taller than
//!   it: one to step over) scale by `min(s, lift / lift_coman)`, `lift` how high a level
//!   sole rises behind the hip with the ankle pitch at its limit: a trailing foot must
//!   clear the bar from there, and an ankle with less range than COMAN's (G1's −0.87 rad
//!   against −1.22) lifts it less than `s` says. Taller obstacles, which the legs pass
//!   beside, scale by `s`.
//! - The stance is the robot's own: the initial spacing is the soles' lateral distance at
//!   its stance, the pelvis height its stance pelvis height above the soles.
//! - A footstep's `inward_m` scales by the spacing ratio `S / S_coman`: the landing keeps
//!   its place between the robot's two foot lines, so a cross-legged step still crosses
//!   in front of the support leg.
//! - An obstacle's lateral edges map piecewise-linearly so that it covers the same part
//!   of the foot's path: the centre line and the feet's inner edges are fixed points
//!   (between them the gap ratio, beyond them the foot-width ratio).
//! - An obstacle's x scales by `s` about the foot centre (the ankles scale by `s`, the
//!   rectangle centre sits `c` ahead of them): a bar between a toe and the next heel
//!   keeps its place between them even where the foot is longer than `s` says (G1's).
//! - The foot rectangle is the robot's own (from its foot volumes).

use super::foot_rectangle::FootRectangle;
use super::scenario_spec::{ObstacleSpec, ScenarioSpec};

/// COMAN's level-sole lift (m): ankle pitch at −1.2017 rad (−1.2217 + q_s), knee 1.2017
/// rad, hip 0, pelvis at the stance 0.4768 m above the ground: 0.08850, here 0.1 mm
/// under, so that COMAN's own lift ratio is never below its `s` (its heights stay × s).
const COMAN_LEVEL_LIFT_M: f64 = 0.0884;

/// What the rule reads of a robot (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyDimensions {
    /// First leg joint to the sole with straight legs (vertical distance).
    pub leg_length_m: f64,
    /// Lateral distance between the two soles at the stance.
    pub stance_spacing_m: f64,
    /// Pelvis (base link) height above the soles at the stance.
    pub stance_pelvis_height_m: f64,
    /// How high a level sole lifts behind the hip: its height above the ground at the
    /// stance pelvis height with the thigh as at q = 0, the ankle pitch at its limit
    /// (less q_s) and the knee bent to keep the sole level.
    pub level_lift_m: f64,
    /// The sole rectangle.
    pub foot: FootRectangle,
}

impl BodyDimensions {
    /// COMAN as `config/robots/coman.toml` and the scenario files have it: 0.5168 m legs, soles
    /// 0.1452 m apart, pelvis 0.477 m high at the (−25°, 50°, −25°) stance, the paper's foot.
    pub const COMAN: BodyDimensions = BodyDimensions {
        leg_length_m: 0.5168,
        stance_spacing_m: 0.1452,
        stance_pelvis_height_m: 0.477,
        level_lift_m: COMAN_LEVEL_LIFT_M,
        foot: FootRectangle::PAPER,
    };

    /// Whether `self` is COMAN's to within 0.1 mm (the scenarios are then used as written).
    pub fn is_coman(&self) -> bool {
        let c = Self::COMAN;
        let near = |a: f64, b: f64| (a - b).abs() < 1e-4;
        near(self.leg_length_m, c.leg_length_m)
            && near(self.stance_spacing_m, c.stance_spacing_m)
            && near(self.stance_pelvis_height_m, c.stance_pelvis_height_m)
            && near(self.level_lift_m, c.level_lift_m)
            && near(self.foot.x_min_m, c.foot.x_min_m)
            && near(self.foot.x_max_m, c.foot.x_max_m)
            && near(self.foot.half_width_m, c.foot.half_width_m)
            && near(self.foot.height_m, c.foot.height_m)
    }
}

/// `spec` (written for `from`) carried to the robot `to`.
pub fn scale_scenario(
    spec: &ScenarioSpec,
    from: &BodyDimensions,
    to: &BodyDimensions,
) -> ScenarioSpec {
    let s = to.leg_length_m / from.leg_length_m;
    let h = swing_height_ratio(s, from, to);
    let spacing = to.stance_spacing_m / from.stance_spacing_m;
    let mut out = spec.clone();
    out.feet.initial_spacing_m = to.stance_spacing_m;
    let clearance_m = spec.feet.clearance_m;
    out.feet.clearance_m *= h;
    for step in &mut out.footsteps.steps {
        step.length_m *= s;
        step.inward_m *= spacing;
    }
    let b = &mut out.body;
    let com_above_pelvis_m = b.com_height_m - b.pelvis_height_m;
    b.pelvis_height_m = to.stance_pelvis_height_m;
    b.com_height_m = to.stance_pelvis_height_m + com_above_pelvis_m * s;
    b.pelvis_offset_from_com_m = b.pelvis_offset_from_com_m.map(|v| v * s);
    for o in &mut out.obstacles {
        // An obstacle no taller than the swing's clearance is one to step over.
        let height = if o.size_m[2] <= clearance_m { h } else { s };
        scale_obstacle(o, s, height, from, to);
    }
    out.foot = to.foot;
    out
}

/// The ratio for the swing's heights: `s`, unless the robot's level sole lifts less
/// than `s` times COMAN's (its ankle pitch range is smaller), then the lift ratio.
pub fn swing_height_ratio(s: f64, from: &BodyDimensions, to: &BodyDimensions) -> f64 {
    let lift = to.level_lift_m / from.level_lift_m;
    if lift.is_finite() && lift > 0.0 {
        s.min(lift)
    } else {
        s
    }
}

fn scale_obstacle(
    o: &mut ObstacleSpec,
    s: f64,
    height: f64,
    from: &BodyDimensions,
    to: &BodyDimensions,
) {
    let half_y = 0.5 * o.size_m[1];
    let lo = lateral_m(o.center_m[1] - half_y, from, to);
    let hi = lateral_m(o.center_m[1] + half_y, from, to);
    let centre = |d: &BodyDimensions| 0.5 * (d.foot.x_min_m + d.foot.x_max_m);
    let x = centre(to) + s * (o.center_m[0] - centre(from));
    o.center_m = [x, 0.5 * (lo + hi), o.center_m[2] * height];
    o.size_m = [o.size_m[0] * s, hi - lo, o.size_m[2] * height];
}

/// A world y (m) mapped so that the centre line, the feet's inner edges and their
/// centre lines land on the robot's.
fn lateral_m(y: f64, from: &BodyDimensions, to: &BodyDimensions) -> f64 {
    let inner = |d: &BodyDimensions| (0.5 * d.stance_spacing_m - d.foot.half_width_m).max(1e-6);
    let (edge_from, edge_to) = (inner(from), inner(to));
    let width = to.foot.half_width_m / from.foot.half_width_m;
    let a = y.abs();
    let mapped = if a <= edge_from {
        a * edge_to / edge_from
    } else {
        edge_to + (a - edge_from) * width
    };
    mapped.copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::load_scenario_named;
    use crate::gait::scenarios_dir;

    const BIG: BodyDimensions = BodyDimensions {
        leg_length_m: 2.0 * 0.5168,
        stance_spacing_m: 0.2,
        stance_pelvis_height_m: 1.0,
        level_lift_m: 2.0 * COMAN_LEVEL_LIFT_M,
        foot: FootRectangle {
            x_min_m: -0.1,
            x_max_m: 0.12,
            half_width_m: 0.06,
            height_m: 0.05,
        },
    };

    #[test]
    fn coman_to_coman_is_the_identity() {
        for name in ["cross_legged", "obstacle_avoidance", "overstepping"] {
            let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
            let c = BodyDimensions::COMAN;
            assert!(c.is_coman());
            let same = scale_scenario(&spec, &c, &c);
            assert_eq!(same.footsteps, spec.footsteps);
            assert_eq!(same.obstacles.len(), spec.obstacles.len());
            for (a, b) in same.obstacles.iter().zip(&spec.obstacles) {
                for k in 0..3 {
                    assert!((a.center_m[k] - b.center_m[k]).abs() < 1e-12);
                    assert!((a.size_m[k] - b.size_m[k]).abs() < 1e-12);
                }
            }
            assert!((same.body.com_height_m - spec.body.com_height_m).abs() < 1e-12);
        }
    }

    #[test]
    fn a_robot_twice_as_tall_walks_twice_as_far_and_keeps_its_obstacle_on_the_foot() {
        let spec = load_scenario_named(&scenarios_dir(), "obstacle_avoidance").unwrap();
        let big = scale_scenario(&spec, &BodyDimensions::COMAN, &BIG);
        assert!(!BIG.is_coman());
        assert!((big.footsteps.steps[0].length_m - 0.32).abs() < 1e-12);
        assert!((big.feet.clearance_m - 0.10).abs() < 1e-12);
        assert_eq!(big.feet.initial_spacing_m, 0.2);
        assert_eq!(big.body.pelvis_height_m, 1.0);
        assert!((big.body.com_height_m - (1.0 + 2.0 * 0.04)).abs() < 1e-9);
        assert_eq!(big.foot, BIG.foot);
        // COMAN's box reaches 25 mm into the right foot (inner edge y = -0.0276, foot
        // 90 mm wide); the big foot is 120 mm wide, so 25 * 120 / 90 mm.
        let o = &big.obstacles[0];
        let outer = o.center_m[1] - 0.5 * o.size_m[1];
        let inner_edge = -(0.1 - 0.06);
        assert!(((inner_edge - outer) - 0.025 * 0.12 / 0.09).abs() < 1e-9);
        // x 0.48 m scaled by 2 about the foot centre (COMAN's 0.01 m, the big foot's
        // 0.01 m ahead of the ankle).
        assert!((o.center_m[0] - (0.01 + 2.0 * (0.48 - 0.01))).abs() < 1e-12);
        assert!((o.size_m[2] - 0.36).abs() < 1e-12);
    }

    #[test]
    fn a_stiff_ankle_lowers_the_bar_and_the_clearance_but_not_a_tall_box() {
        let stiff = BodyDimensions {
            level_lift_m: 0.5 * COMAN_LEVEL_LIFT_M,
            ..BIG
        };
        let spec = load_scenario_named(&scenarios_dir(), "overstepping").unwrap();
        let over = scale_scenario(&spec, &BodyDimensions::COMAN, &stiff);
        assert!((over.feet.clearance_m - 0.05).abs() < 1e-12);
        assert!((over.obstacles[0].size_m[2] - 0.05).abs() < 1e-12);
        assert!((over.obstacles[0].center_m[2] - 0.025).abs() < 1e-12);
        // The bar's depth and the steps are still × s = 2.
        assert!((over.obstacles[0].size_m[0] - 0.04).abs() < 1e-12);
        assert!((over.footsteps.steps[2].length_m - 0.44).abs() < 1e-12);
        let spec = load_scenario_named(&scenarios_dir(), "obstacle_avoidance").unwrap();
        let beside = scale_scenario(&spec, &BodyDimensions::COMAN, &stiff);
        assert!((beside.feet.clearance_m - 0.025).abs() < 1e-12);
        assert!((beside.obstacles[0].size_m[2] - 0.36).abs() < 1e-12);
    }

    #[test]
    fn inward_steps_keep_their_place_between_the_foot_lines() {
        let spec = load_scenario_named(&scenarios_dir(), "cross_legged").unwrap();
        let big = scale_scenario(&spec, &BodyDimensions::COMAN, &BIG);
        let before = spec.footsteps.steps[0].inward_m / (0.5 * 0.1452);
        let after = big.footsteps.steps[0].inward_m / (0.5 * 0.2);
        assert!((before - after).abs() < 1e-12);
    }
}
