//! Whole runs of the four scenario files: ZMP inside the support polygon, swing
//! clearance and landing, W_e schedule, frames, determinism.

use nalgebra::Vector2;

use super::{run, spec, SCENARIOS};
use crate::gait::foot_geometry::rectangle_distance_m;
use crate::gait::{zmp_margin_m, FootRectangle, Footstep, GaitGenerator, GaitSample, Support};

/// Smallest ZMP margin (m) inside the paper's 0.14 × 0.09 m feet over a run, and when.
fn min_margin(samples: &[GaitSample]) -> (f64, f64) {
    samples
        .iter()
        .map(|s| (zmp_margin_m(s, &FootRectangle::PAPER), s.time_s))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

#[test]
fn zmp_of_the_generated_com_stays_inside_the_support_polygon() {
    for name in SCENARIOS {
        let samples = run(&spec(name));
        let (margin, at) = min_margin(&samples);
        eprintln!(
            "{name}: min ZMP margin {:.1} mm at t = {at:.3} s over {} ticks",
            margin * 1e3,
            samples.len()
        );
        // DESIGN.md: an independent implementation keeps it >= 35 mm.
        assert!(
            margin >= 0.035,
            "{name}: ZMP leaves the support polygon at t = {at} s ({margin} m)"
        );
    }
}

#[test]
fn generated_zmp_tracks_its_reference_and_the_com_sways_over_the_feet() {
    for name in SCENARIOS {
        let samples = run(&spec(name));
        let track = samples
            .iter()
            .map(|s| (s.zmp_world_m - s.zmp_ref_world_m).norm())
            .fold(0.0, f64::max);
        let (lo, hi) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.com_world_m.y), hi.max(s.com_world_m.y))
            });
        eprintln!(
            "{name}: max |zmp - zmp_ref| {:.2} mm, CoM y in [{:.1}, {:.1}] mm",
            track * 1e3,
            lo * 1e3,
            hi * 1e3
        );
        assert!(track < 0.005, "{name}: ZMP tracking error {track} m");
        assert!(hi - lo > 0.02, "{name}: the CoM hardly sways ({lo}..{hi})");
    }
}

#[test]
fn runs_start_at_rest_between_the_feet_and_end_in_double_support_between_the_last_feet() {
    for name in SCENARIOS {
        let sp = spec(name);
        let g = GaitGenerator::new(&sp).expect("generator");
        let samples = run(&sp);
        let first = samples.first().expect("samples");
        let last = samples.last().expect("samples");
        assert_eq!(first.time_s, 0.0);
        assert!((last.time_s - g.duration_s()).abs() < 1e-9);
        assert_eq!(first.com_velocity_world_m_s.norm(), 0.0, "{name}");
        assert_eq!(last.support, Support::Double);
        let feet_mid = 0.5
            * (last.world_T_sole_des[0].translation.vector
                + last.world_T_sole_des[1].translation.vector);
        let zmp_mid = feet_mid.xy() + FootRectangle::PAPER.center_sole_m();
        assert!(
            (last.zmp_ref_world_m - zmp_mid).norm() < 1e-12,
            "{name}: ZMP reference ends between the feet"
        );
        assert!(
            (last.zmp_world_m - zmp_mid).norm() < 2e-3,
            "{name}: the CoM settles between the feet"
        );
        let spacing = (last.world_T_sole_des[0].translation.vector
            - last.world_T_sole_des[1].translation.vector)
            .xy();
        assert!(
            (spacing - Vector2::new(0.0, sp.feet.initial_spacing_m)).norm() < 1e-12,
            "{name}: feet side by side"
        );
        // Every sample up to the last is in the schedule; stepping on keeps holding.
        assert_eq!(samples.len() as u64, g.plan().end_tick() + 1);
    }
}

#[test]
fn swing_foot_reaches_the_clearance_and_lands_exactly_with_zero_velocity() {
    for name in SCENARIOS {
        let sp = spec(name);
        let g = GaitGenerator::new(&sp).expect("generator");
        let samples = run(&sp);
        for step in g.footsteps() {
            let leg = step.leg;
            let swing = samples
                .get(step.lift_tick as usize..step.land_tick as usize)
                .expect("swing ticks");
            assert!(
                swing.iter().all(|s| s.swing_leg == Some(leg)),
                "{name}: swing leg during the swing"
            );
            let peak = swing
                .iter()
                .map(|s| s.world_T_sole_des[leg].translation.z)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (peak - sp.feet.clearance_m).abs() < 1e-12,
                "{name}: peak {peak} vs clearance {}",
                sp.feet.clearance_m
            );
            let lift = swing.first().expect("lift");
            assert_eq!(
                lift.world_twist_sole_des[leg].norm(),
                0.0,
                "{name}: zero velocity at lift-off"
            );
            let land = &samples[step.land_tick as usize];
            let sole = land.world_T_sole_des[leg];
            assert_eq!(
                sole.translation.vector.xy(),
                step.pose.position_m,
                "{name}: lands exactly on the footstep"
            );
            assert_eq!(sole.translation.z, 0.0);
            assert_eq!(
                land.world_twist_sole_des[leg].norm(),
                0.0,
                "{name}: zero velocity at touchdown"
            );
            assert_eq!(land.support, Support::Double);
            // The last swing tick is already almost there (no jump at touchdown).
            let before = swing.last().expect("last swing tick");
            let gap =
                (before.world_T_sole_des[leg].translation.vector - sole.translation.vector).norm();
            let v = before.world_twist_sole_des[leg].fixed_rows::<3>(0).norm();
            assert!(
                gap < 1e-4 && v < 0.05,
                "{name}: touchdown gap {gap} m, speed {v} m/s"
            );
            assert!(
                swing
                    .iter()
                    .all(|s| s.world_T_sole_des[leg].rotation.angle() == 0.0),
                "{name}: feet level"
            );
        }
    }
}

#[test]
fn stance_feet_do_not_move_and_support_follows_the_swing() {
    for name in SCENARIOS {
        for s in run(&spec(name)) {
            for leg in 0..2 {
                if s.swing_leg != Some(leg) {
                    assert_eq!(s.world_twist_sole_des[leg].norm(), 0.0);
                    assert_eq!(s.world_T_sole_des[leg].translation.z, 0.0);
                }
            }
            let expected = match s.swing_leg {
                None => Support::Double,
                Some(0) => Support::Right,
                Some(_) => Support::Left,
            };
            assert_eq!(s.support, expected);
            let support_leg = match s.support {
                Support::Left => Some(0),
                Support::Right => Some(1),
                Support::Double => None,
            };
            if let Some(leg) = support_leg {
                assert_eq!(
                    s.world_T_support_sole, s.world_T_sole_des[leg],
                    "{name}: support sole pose"
                );
            }
        }
    }
}

#[test]
fn w_e_is_default_outside_swing_relaxed_mid_swing_and_continuous() {
    for name in SCENARIOS {
        let sp = spec(name);
        let w = &sp.weights;
        let max_slope = 1.5 * (w.default - w.relaxed) / w.blend_s * sp.timing.period_s;
        let samples = run(&sp);
        for pair in samples.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            for (x, y) in a.w_e.iter().zip(&b.w_e) {
                assert!(
                    (x - y).abs() <= max_slope + 1e-12,
                    "{name}: W_e jumps {x} -> {y} at t = {}",
                    b.time_s
                );
            }
        }
        for s in &samples {
            let Some(swing_leg) = s.swing_leg else {
                assert!(
                    s.w_e.iter().all(|&x| x == w.default),
                    "{name}: default outside swing at t = {}",
                    s.time_s
                );
                continue;
            };
            for (i, &x) in s.w_e.iter().enumerate() {
                let (leg, dof) = (i / 6, i % 6);
                let list = if leg == swing_leg {
                    &w.relaxed_swing
                } else {
                    &w.relaxed_support
                };
                if !list.iter().any(|d| d.index() == dof) {
                    assert_eq!(x, w.default, "{name}: entry {i} is not relaxed");
                } else if (s.swing_progress - 0.5).abs() < 0.01 {
                    assert_eq!(x, w.relaxed, "{name}: entry {i} relaxed mid-swing");
                }
            }
        }
    }
}

#[test]
fn pelvis_frame_outputs_match_the_world_ones_and_their_finite_differences() {
    for name in SCENARIOS {
        let sp = spec(name);
        let dt = sp.timing.period_s;
        let samples = run(&sp);
        for s in &samples {
            let p = s.world_T_pelvis;
            assert!(
                (p.translation.z - sp.body.pelvis_height_m).abs() < 1e-15
                    && p.rotation.angle() == 0.0
            );
            assert!(
                (p.translation.vector.xy() - s.com_world_m.xy()).norm() < 1e-15,
                "{name}: zero offset"
            );
            for leg in 0..2 {
                let expect = p.inverse() * s.world_T_sole_des[leg];
                assert!(
                    (expect.translation.vector - s.pelvis_T_sole_des[leg].translation.vector)
                        .norm()
                        < 1e-12
                );
                assert!(expect.rotation.angle_to(&s.pelvis_T_sole_des[leg].rotation) < 1e-12);
            }
        }
        // Forward differences of the positions against the mean of the reported
        // twists at both ends (exact for piecewise constant acceleration).
        let mut worst: f64 = 0.0;
        for w in samples.windows(2) {
            for leg in 0..2 {
                let rel = (w[1].pelvis_T_sole_des[leg].translation.vector
                    - w[0].pelvis_T_sole_des[leg].translation.vector)
                    / dt;
                let rel_twist =
                    0.5 * (w[0].pelvis_twist_sole_des[leg] + w[1].pelvis_twist_sole_des[leg]);
                let abs = (w[1].world_T_sole_des[leg].translation.vector
                    - w[0].world_T_sole_des[leg].translation.vector)
                    / dt;
                let abs_twist =
                    0.5 * (w[0].world_twist_sole_des[leg] + w[1].world_twist_sole_des[leg]);
                worst = worst.max((rel - rel_twist.fixed_rows::<3>(0)).norm());
                worst = worst.max((abs - abs_twist.fixed_rows::<3>(0)).norm());
            }
            let com = (w[1].com_world_m - w[0].com_world_m) / dt;
            worst = worst.max(
                (com - 0.5 * (w[0].pelvis_velocity_world_m_s + w[1].pelvis_velocity_world_m_s))
                    .norm(),
            );
        }
        eprintln!(
            "{name}: worst |finite difference - pelvis twist| {:.2e} m/s",
            worst
        );
        assert!(
            worst < 1e-3,
            "{name}: pelvis-frame twist differs from finite differences by {worst} m/s"
        );
    }
}

#[test]
fn same_scenario_gives_bitwise_the_same_samples() {
    for name in SCENARIOS {
        let a = run(&spec(name));
        let b = run(&spec(name));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                format!("{x:?}"),
                format!("{y:?}"),
                "{name}: runs differ at t = {}",
                x.time_s
            );
        }
    }
}

/// Ticks at which the reference swing sole's volume (0.14 x 0.09 x 0.04 m) meets the
/// support sole's, or an obstacle box.
fn reference_collisions(name: &str) -> (usize, usize) {
    let rect = FootRectangle::PAPER;
    let g = GaitGenerator::new(&spec(name)).expect("generator");
    let (mut feet, mut obstacle) = (0, 0);
    for s in run(&spec(name)) {
        let Some(leg) = s.swing_leg else { continue };
        let sole = |l: usize| {
            let t = s.world_T_sole_des[l];
            (
                t.translation.z,
                rect.corners_world(&Footstep {
                    position_m: t.translation.vector.xy(),
                    yaw_rad: 0.0,
                }),
            )
        };
        let (z, swing) = sole(leg);
        let (_, support) = sole(1 - leg);
        if z < rect.height_m && rectangle_distance_m(&swing, &support) == 0.0 {
            feet += 1;
        }
        for o in g.obstacles() {
            if z < o.z_range_m().1 && rectangle_distance_m(&swing, &o.footprint_world()) == 0.0 {
                obstacle += 1;
            }
        }
    }
    (feet, obstacle)
}

#[test]
fn the_reference_trajectories_collide_as_the_paper_says() {
    // Cross-legged: the conventional swing runs into the support foot.
    let (feet, _) = reference_collisions("cross_legged");
    assert!(feet > 0, "cross_legged reference should collide");
    // The obstacle and the bar are in the reference swing's way.
    for name in ["obstacle_avoidance", "overstepping", "landing_modification"] {
        let (feet, obstacle) = reference_collisions(name);
        eprintln!("{name}: reference swing meets the obstacle on {obstacle} ticks, the support foot on {feet}");
        assert!(
            obstacle > 0 && feet == 0,
            "{name}: obstacle {obstacle}, feet {feet}"
        );
    }
}
