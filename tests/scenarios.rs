//! The paper's four experiments (Sec III), each with and without avoidance: the
//! regression tests of the scenario runner (real gait, real tick, real solver).

mod common;

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::ControllerModel;
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::scenario::{csv_text, run_scenario, RunOptions, ScenarioRun};

const SCENARIOS: [&str; 4] = [
    "cross_legged",
    "obstacle_avoidance",
    "overstepping",
    "landing_modification",
];

fn run(name: &str, avoidance: bool) -> ScenarioRun {
    run_with(
        name,
        RunOptions {
            avoidance,
            ..Default::default()
        },
    )
}

fn run_with(name: &str, options: RunOptions) -> ScenarioRun {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
    run_scenario(&spec, &model, options).unwrap()
}

/// World x-range of the bar (the scenario's only obstacle).
fn bar_x_range(run: &ScenarioRun) -> (f64, f64) {
    let bar = &run.obstacles[0];
    let xs = bar.footprint_world().map(|p| p.x);
    (
        xs.iter().cloned().fold(f64::INFINITY, f64::min),
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    )
}

#[test]
fn with_avoidance_nothing_comes_closer_than_d_s_and_footsteps_land_on_plan() {
    for name in SCENARIOS {
        let r = run(name, true);
        let m = &r.metrics;
        let floor = m.d_s_m - 1e-3;
        for p in m.pairs.iter().chain(&m.obstacles) {
            assert!(
                p.min_distance_m >= floor,
                "{name}: {} reached {:.5} m at {} s",
                p.name,
                p.min_distance_m,
                p.at_time_s
            );
        }
        assert!(!m.landings.is_empty(), "{name}: no landing recorded");
        for l in &m.landings {
            assert!(
                l.error_m <= 5e-3,
                "{name}: step {} landed {:.4} m from its target",
                l.landing.step,
                l.error_m
            );
            if !l.modified {
                let planned = l.landing.planned_m;
                let d =
                    (l.landing.landed_m[0] - planned[0]).hypot(l.landing.landed_m[1] - planned[1]);
                assert!(
                    d <= 5e-3,
                    "{name}: unmodified step {} is {d} m off its plan",
                    l.landing.step
                );
            }
        }
        assert_eq!(
            m.solver.failed, 0,
            "{name}: {} failed solves",
            m.solver.failed
        );
    }
}

#[test]
fn without_avoidance_the_references_collide() {
    for name in ["cross_legged", "obstacle_avoidance", "overstepping"] {
        let r = run(name, false);
        assert!(
            r.metrics.min_distance_m <= 0.0,
            "{name}: without avoidance the closest pair stayed {} m apart",
            r.metrics.min_distance_m
        );
        assert!(r.metrics.landings.iter().all(|l| !l.modified));
    }
    // The self-collision of the cross-legged reference is between the legs.
    let cross = run("cross_legged", false);
    assert!(cross.metrics.pairs.iter().any(|p| p.min_distance_m <= 0.0));
}

#[test]
fn overstepping_lifts_the_foot_over_the_bar_and_the_hip_above_its_reference() {
    let r = run("overstepping", true);
    let (bar_x0, bar_x1) = bar_x_range(&r);
    let bar_top = r.obstacles[0].z_range_m().1;
    // Every swing sole that crosses the bar's x-range does so above the bar.
    let mut crossed = 0;
    for rec in &r.records {
        if let Some(s) = rec.swing_leg {
            let x = rec.sole_m[s][0];
            if (bar_x0..=bar_x1).contains(&x) {
                crossed += 1;
                assert!(
                    rec.sole_m[s][2] > bar_top,
                    "sole at {:?} under the bar top {bar_top}",
                    rec.sole_m[s]
                );
            }
        }
    }
    assert!(crossed > 0, "no swing crossed the bar");
    // The paper's Fig 9: the hip rises above its reference, the foot above its 0.1 m lift.
    assert!(
        r.metrics.max_hip_rise_m > 5e-3,
        "hip rise {}",
        r.metrics.max_hip_rise_m
    );
    assert!(
        r.metrics.max_swing_height_m > bar_top,
        "swing height {}",
        r.metrics.max_swing_height_m
    );
    // Both feet end beyond the bar.
    let last = r.records.last().unwrap();
    assert!(last.sole_m[0][0] > bar_x1 && last.sole_m[1][0] > bar_x1);
}

#[test]
fn landing_modification_moves_the_second_footstep_in_front_of_the_bar() {
    let r = run("landing_modification", true);
    let (bar_x0, bar_x1) = bar_x_range(&r);
    let second = r
        .metrics
        .landings
        .iter()
        .find(|l| l.landing.step == 1)
        .expect("the 2nd footstep landed");
    assert!(
        second.modified,
        "the 2nd footstep was not moved: {:?}",
        second.shift_m
    );
    assert!(
        second.shift_m[0] < 0.0,
        "moved {:?}, not back",
        second.shift_m
    );
    // Its whole sole (front edge 0.08 m ahead of the ankle) lands in front of the bar.
    assert!(
        second.landing.landed_m[0] + 0.08 < bar_x0,
        "2nd footstep at x = {} reaches past the bar's front face {bar_x0}",
        second.landing.landed_m[0]
    );
    assert!(r.metrics.max_landing_shift_m > 0.0);
    // Then the robot steps over the bar and walks the (shifted) plan to its end.
    let beyond = r
        .metrics
        .landings
        .iter()
        .filter(|l| l.landing.landed_m[0] - 0.06 > bar_x1)
        .count();
    assert!(beyond >= 2, "only {beyond} footsteps beyond the bar");
    for l in r.metrics.landings.iter().filter(|l| l.landing.step > 1) {
        assert!(
            l.error_m <= 5e-3,
            "step {} off its plan by {}",
            l.landing.step,
            l.error_m
        );
        let s = l.shift_m;
        let s1 = second.shift_m;
        assert!(
            (s[0] - s1[0]).hypot(s[1] - s1[1]) < 1e-9,
            "later footsteps shift by the same amount"
        );
    }
}

/// Perception publishes the bar to the controller only: the gait generator plans
/// the 2nd footstep onto it without knowing, and the controller arms eq 31 itself.
#[test]
fn perception_boxes_on_a_planned_footstep_move_the_landing() {
    let r = run_with(
        "landing_modification",
        RunOptions {
            obstacles_to_controller_only: true,
            ..Default::default()
        },
    );
    common::walks::assert_safe(&r, "landing_modification, obstacles to the controller only");
    let m = &r.metrics;
    let (bar_x0, _) = bar_x_range(&r);
    let second = m
        .landings
        .iter()
        .find(|l| l.landing.step == 1)
        .expect("the 2nd footstep landed");
    assert!(
        second.modified && second.shift_m[0] < 0.0,
        "{:?}",
        second.shift_m
    );
    assert!(second.landing.landed_m[0] + 0.08 < bar_x0);
}

#[test]
fn runs_are_deterministic() {
    for name in ["cross_legged", "landing_modification"] {
        let a = csv_text(&run(name, true));
        let b = csv_text(&run(name, true));
        assert!(a == b, "{name}: two runs wrote different CSV");
        assert!(a.lines().count() > 1000);
    }
}

/// The CSV carries each row's distances twice: at the q its tick was given (the
/// previous row's q) and at the row's own q. A self pair's distance depends on q
/// alone, so a row's own-q distance is the next tick's input-q distance, bit for bit.
#[test]
fn csv_rows_carry_the_distances_at_their_own_q() {
    let run = run("cross_legged", true);
    let self_rows: Vec<usize> = (0..run.row_names.len())
        .filter(|&i| run.row_obstacle[i].is_none())
        .collect();
    assert!(!self_rows.is_empty());
    let mut shifted_mm = 0.0_f64;
    for (k, w) in run.records.windows(2).enumerate() {
        for &i in &self_rows {
            let own = w[0].row_distance_at_row_q_m[i].expect("self pairs are always present");
            assert_eq!(Some(own), w[1].row_distance_m[i], "row {k}, pair {i}");
            let seen = w[0].row_distance_m[i].expect("present");
            shifted_mm = shifted_mm.max(1e3 * (own - seen).abs());
        }
    }
    // The two columns do differ (the tick moves the legs), so a shifted column shows.
    assert!(shifted_mm > 0.1, "largest difference {shifted_mm} mm");
    let text = csv_text(&run);
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for name in &run.row_names {
        assert!(header.contains(&format!("d_{name}_at_input_q_m").as_str()));
        assert!(header.contains(&format!("d_{name}_at_row_q_m").as_str()));
    }
    let fields = text.lines().nth(1).unwrap().split(',').count();
    assert_eq!(fields, header.len());
}
