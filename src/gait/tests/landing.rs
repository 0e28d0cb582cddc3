//! Landing modification: arming, shifts of the current and later footsteps, re-planning.

use nalgebra::Vector2;
use proptest::prelude::*;

use super::{run, spec};
use crate::gait::{
    zmp_margin_m, FootRectangle, FootstepPlan, GaitGenerator, GaitSample, LandingShiftError,
};

#[test]
fn armed_only_in_the_swing_onto_the_bar() {
    let samples = run(&spec("landing_modification"));
    let g = GaitGenerator::new(&spec("landing_modification")).expect("generator");
    let step = g.footsteps()[1];
    for s in &samples {
        let in_swing = s.tick >= step.lift_tick && s.tick < step.land_tick;
        assert_eq!(s.landing_modification_armed, in_swing, "t = {}", s.time_s);
    }
    assert!(samples.iter().any(|s| s.landing_modification_armed));
}

#[test]
fn never_armed_where_every_landing_is_clear() {
    for name in ["overstepping", "obstacle_avoidance", "cross_legged"] {
        let mut sp = spec(name);
        sp.landing_modification = true;
        assert!(
            run(&sp).iter().all(|s| !s.landing_modification_armed),
            "{name}"
        );
    }
    // The bar over footstep 2, but landing modification off.
    let mut sp = spec("landing_modification");
    sp.landing_modification = false;
    assert!(run(&sp).iter().all(|s| !s.landing_modification_armed));
}

/// Runs landing_modification, applying eq 31-like increments that add up to `total`
/// during the first 60 % of the armed swing.
fn run_with_shift(total: Vector2<f64>) -> (GaitGenerator, Vec<GaitSample>) {
    let mut g = GaitGenerator::new(&spec("landing_modification")).expect("generator");
    let step = g.footsteps()[1];
    let n = ((step.land_tick - step.lift_tick) as f64 * 0.6) as u64;
    let mut s = GaitSample::default();
    let mut out = Vec::new();
    while !g.finished() {
        g.step(&mut s);
        out.push(s);
        if s.landing_modification_armed && s.tick < step.lift_tick + n {
            assert_eq!(s.step_index, 1);
            g.apply_landing_update(1, &(total / n as f64))
                .expect("shift");
        }
    }
    (g, out)
}

#[test]
fn a_landing_shift_moves_that_footstep_and_every_later_one() {
    let total = Vector2::new(-0.06, 0.004);
    let (g, samples) = run_with_shift(total);
    let (planned, current) = (g.planned_footsteps(), g.footsteps());
    assert_eq!(planned[0], current[0], "the landed step stays");
    for (p, c) in planned.iter().zip(current).skip(1) {
        assert!(
            (c.pose.position_m - p.pose.position_m - total).norm() < 1e-12,
            "{p:?} -> {c:?}"
        );
        assert_eq!(
            (c.lift_tick, c.land_tick, c.leg),
            (p.lift_tick, p.land_tick, p.leg)
        );
    }
    // The swing lands exactly on the moved footstep, at rest, and the ZMP stays inside.
    for step in current {
        let land = &samples[step.land_tick as usize];
        assert_eq!(
            land.world_T_sole_des[step.leg].translation.vector.xy(),
            step.pose.position_m
        );
        assert_eq!(land.world_twist_sole_des[step.leg].norm(), 0.0);
    }
    let margin = samples
        .iter()
        .map(|s| zmp_margin_m(s, &FootRectangle::PAPER))
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "landing_modification with a {total:?} shift: min ZMP margin {:.1} mm",
        margin * 1e3
    );
    assert!(margin > 0.0);
    // Re-planning keeps the swing foot continuous and the CoM jerk of the order of
    // the nominal run's.
    let max_da = |v: &[GaitSample]| {
        v.windows(2)
            .map(|w| (w[1].com_acceleration_world_m_s2 - w[0].com_acceleration_world_m_s2).norm())
            .fold(0.0, f64::max)
    };
    let nominal = max_da(&run(&spec("landing_modification")));
    let shifted = max_da(&samples);
    eprintln!(
        "max CoM acceleration change per tick: nominal {nominal:.4}, shifted {shifted:.4} m/s2"
    );
    assert!(
        shifted < 2.0 * nominal,
        "re-planning jerks the CoM: {shifted} vs {nominal}"
    );
    for w in samples.windows(2) {
        let df = (w[1].world_T_sole_des[1].translation.vector
            - w[0].world_T_sole_des[1].translation.vector)
            .norm();
        assert!(df < 5e-3, "swing foot jumps {df} m at t = {}", w[1].time_s);
    }
}

#[test]
fn landed_unknown_and_non_finite_shifts_are_refused() {
    let (mut g, _) = run_with_shift(Vector2::new(-0.05, 0.0));
    let d = Vector2::new(0.01, 0.0);
    assert_eq!(
        g.apply_landing_update(0, &d),
        Err(LandingShiftError::AlreadyLanded)
    );
    assert_eq!(
        g.apply_landing_update(99, &d),
        Err(LandingShiftError::UnknownStep)
    );
    let mut g = GaitGenerator::new(&spec("landing_modification")).expect("generator");
    assert_eq!(
        g.apply_landing_update(1, &Vector2::new(f64::NAN, 0.0)),
        Err(LandingShiftError::NotFinite)
    );
    let before = g.footsteps().to_vec();
    assert_eq!(
        g.apply_landing_update(0, &Vector2::new(0.0, f64::INFINITY)),
        Err(LandingShiftError::NotFinite)
    );
    assert_eq!(
        g.footsteps(),
        &before[..],
        "a refused shift changes nothing"
    );
}

#[test]
fn setting_a_landing_target_is_the_absolute_form_of_a_shift() {
    let mut a = GaitGenerator::new(&spec("landing_modification")).expect("generator");
    let mut b = a.clone();
    let target = Vector2::new(0.15, -0.07);
    a.set_landing_target(1, &target).expect("target");
    b.apply_landing_update(1, &(target - b.footsteps()[1].pose.position_m))
        .expect("shift");
    assert_eq!(a.footsteps()[1].pose.position_m, target);
    assert_eq!(a.footsteps(), b.footsteps());
}

proptest! {
    #[test]
    fn shifts_move_exactly_the_later_steps(k in 0usize..6, dx in -0.2f64..0.2, dy in -0.2f64..0.2) {
        let mut plan = FootstepPlan::from_spec(&spec("overstepping"));
        let before = plan.footsteps().to_vec();
        let shift = Vector2::new(dx, dy);
        prop_assert!(plan.apply_landing_shift(k, &shift).is_ok());
        for (j, (b, a)) in before.iter().zip(plan.footsteps()).enumerate() {
            let expect = if j >= k { b.pose.position_m + shift } else { b.pose.position_m };
            prop_assert_eq!(a.pose.position_m, expect);
        }
        prop_assert_eq!(plan.planned_footsteps(), &before[..]);
    }
}
