//! Property tests of the pure pieces: swing polynomials, W_e blends, convex hull and
//! polygon margin, rectangle distance, the landing-arming test.

use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

use crate::gait::foot_geometry::{rectangle_distance_m, rotate};
use crate::gait::scenario_spec::{CartesianDof, WeightsSpec};
use crate::gait::swing::{lift_profile, quintic, swing_state, wrap_angle};
use crate::gait::{
    landing_near_obstacle, ConvexPolygon, FootRectangle, Footstep, ObstacleBox, WeightSchedule,
};

fn foot(x: f64, y: f64, yaw: f64) -> Footstep {
    Footstep {
        position_m: Vector2::new(x, y),
        yaw_rad: yaw,
    }
}

fn bar(x: f64) -> ObstacleBox {
    ObstacleBox {
        name: "bar".into(),
        center_m: Vector3::new(x, 0.0, 0.05),
        size_m: Vector3::new(0.02, 0.6, 0.1),
        yaw_rad: 0.0,
    }
}

proptest! {
    #[test]
    fn swing_is_exact_at_both_ends_and_its_velocity_is_the_derivative(
        x0 in -1.0f64..1.0, y0 in -1.0f64..1.0, x1 in -1.0f64..1.0, y1 in -1.0f64..1.0,
        yaw0 in -3.0f64..3.0, yaw1 in -3.0f64..3.0, h in 0.01f64..0.2, s in 0.01f64..0.99, t in 0.3f64..1.5,
    ) {
        let (a, b) = (foot(x0, y0, yaw0), foot(x1, y1, yaw1));
        let start = swing_state(&a, &b, h, 0.0, t);
        let end = swing_state(&a, &b, h, 1.0, t);
        prop_assert_eq!(start.position_m, Vector3::new(x0, y0, 0.0));
        prop_assert_eq!(end.position_m, Vector3::new(x1, y1, 0.0));
        prop_assert_eq!(end.yaw_rad, yaw1);
        prop_assert_eq!(start.velocity_m_s.norm() + end.velocity_m_s.norm(), 0.0);
        prop_assert_eq!(start.yaw_rate_rad_s + end.yaw_rate_rad_s, 0.0);
        prop_assert!((swing_state(&a, &b, h, 0.5, t).position_m.z - h).abs() < 1e-15);
        let e = 1e-6;
        let (m, p) = (swing_state(&a, &b, h, s - e, t), swing_state(&a, &b, h, s + e, t));
        let fd = (p.position_m - m.position_m) / (2.0 * e * t);
        let mid = swing_state(&a, &b, h, s, t);
        prop_assert!((fd - mid.velocity_m_s).norm() < 1e-6 * (1.0 + mid.velocity_m_s.norm()));
        let fd_yaw = (p.yaw_rad - m.yaw_rad) / (2.0 * e * t);
        prop_assert!((fd_yaw - mid.yaw_rate_rad_s).abs() < 1e-6 * (1.0 + mid.yaw_rate_rad_s.abs()));
        prop_assert!(mid.position_m.z >= 0.0 && mid.position_m.z <= h);
    }

    #[test]
    fn blend_polynomials_match_their_derivatives(s in 0.001f64..0.999) {
        let e = 1e-7;
        for f in [quintic, lift_profile] {
            let fd = (f(s + e).0 - f(s - e).0) / (2.0 * e);
            prop_assert!((fd - f(s).1).abs() < 1e-6);
        }
    }

    #[test]
    fn relaxed_weights_are_continuous_and_default_at_both_ends(t in 0.0f64..0.7, h in 1e-5f64..1e-3) {
        let spec = WeightsSpec { default: 1.0, relaxed: 0.05, blend_s: 0.1, relaxed_swing: vec![CartesianDof::X], relaxed_support: vec![] };
        let w = WeightSchedule::from_spec(&spec);
        prop_assert_eq!(w.relaxed_weight_at(0.0, 0.7), 1.0);
        prop_assert_eq!(w.relaxed_weight_at(0.7, 0.7), 1.0);
        prop_assert_eq!(w.relaxed_weight_at(0.35, 0.7), 0.05);
        let (a, b) = (w.relaxed_weight_at(t, 0.7), w.relaxed_weight_at(t + h, 0.7));
        prop_assert!((0.05..=1.0).contains(&a));
        prop_assert!((a - b).abs() <= 1.5 * 0.95 / 0.1 * h + 1e-12, "{} -> {}", a, b);
    }

    #[test]
    fn hull_contains_its_points_and_their_convex_combinations(
        pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..16),
        weights in proptest::collection::vec(0.0f64..1.0, 16),
    ) {
        let pts: Vec<Vector2<f64>> = pts.into_iter().map(|(x, y)| Vector2::new(x, y)).collect();
        let Some(hull) = ConvexPolygon::hull_of(&pts) else { return Ok(()) };
        let v = hull.vertices();
        for i in 0..v.len() {
            let (a, b, c) = (v[i], v[(i + 1) % v.len()], v[(i + 2) % v.len()]);
            prop_assert!((b - a).perp(&(c - b)) > 0.0, "counter-clockwise and strictly convex");
        }
        for p in &pts {
            prop_assert!(hull.margin_m(p) >= -1e-12);
        }
        let total: f64 = weights.iter().take(pts.len()).sum();
        if total > 0.0 {
            let c = pts.iter().zip(&weights).fold(Vector2::zeros(), |acc, (p, w)| acc + p * *w) / total;
            prop_assert!(hull.contains(&c) || hull.margin_m(&c) > -1e-12);
        }
        prop_assert!(!hull.contains(&Vector2::new(1.5, 0.0)));
    }

    #[test]
    fn rectangle_distance_is_symmetric_and_exact_for_a_gap(
        x in -0.5f64..0.5, y in -0.5f64..0.5, yaw in -3.0f64..3.0, gap in 0.001f64..0.3,
    ) {
        let r = FootRectangle::PAPER;
        let (a, b) = (r.corners_world(&foot(0.0, 0.0, 0.0)), r.corners_world(&foot(x, y, yaw)));
        prop_assert!((rectangle_distance_m(&a, &b) - rectangle_distance_m(&b, &a)).abs() < 1e-15);
        prop_assert_eq!(rectangle_distance_m(&a, &a), 0.0);
        // Two level feet one behind the other, `gap` between toe and heel.
        let ahead = r.corners_world(&foot(0.14 + gap, 0.0, 0.0));
        prop_assert!((rectangle_distance_m(&a, &ahead) - gap).abs() < 1e-12);
        // Rotating both about the same point keeps the distance.
        let ra: Vec<_> = a.iter().map(|p| rotate(yaw, p)).collect();
        let rb: Vec<_> = ahead.iter().map(|p| rotate(yaw, p)).collect();
        prop_assert!((rectangle_distance_m(&ra, &rb) - gap).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_is_in_range_and_equivalent(a in -50.0f64..50.0) {
        let w = wrap_angle(a);
        prop_assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
        prop_assert!(((a - w) / std::f64::consts::TAU - ((a - w) / std::f64::consts::TAU).round()).abs() < 1e-9);
    }
}

#[test]
fn polygon_margin_of_a_foot_is_its_inradius_at_the_centre() {
    let r = FootRectangle::PAPER;
    let f = foot(0.3, -0.07, 0.4);
    let poly = ConvexPolygon::hull_of(&r.corners_world(&f)).expect("rectangle");
    assert_eq!(poly.vertices().len(), 4);
    assert!((poly.margin_m(&r.center_world_m(&f)) - 0.045).abs() < 1e-12);
    assert!(ConvexPolygon::hull_of(&[
        Vector2::zeros(),
        Vector2::new(1.0, 1.0),
        Vector2::new(2.0, 2.0)
    ])
    .is_none());
}

#[test]
fn landing_arms_within_the_margin_of_an_obstacle() {
    let r = FootRectangle::PAPER;
    // Toe at 0.28: the bar over the footstep, then 5 mm and 30 mm in front of the toe.
    assert!(landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[bar(0.24)],
        0.01
    ));
    assert!(landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[bar(0.295)],
        0.01
    ));
    assert!(!landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[bar(0.295)],
        0.004
    ));
    assert!(!landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[bar(0.32)],
        0.01
    ));
    assert!(!landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[],
        0.01
    ));
    // A box hanging above the foot does not arm it.
    let mut high = bar(0.24);
    high.center_m.z = 0.3;
    assert!(!landing_near_obstacle(
        &r,
        &foot(0.2, -0.07, 0.0),
        &[high],
        0.01
    ));
}
