//! Semantic checks of a parsed [`ScenarioSpec`]: every problem is collected, none
//! stops the others. Setup code only.

use super::foot_geometry::rectangle_distance_m;
use super::footstep_plan::FootstepPlan;
use super::scenario_spec::{CartesianDof, Problem, ScenarioSpec, StabiliserSpec};
use crate::config::Problems;

/// Largest preview horizon accepted, in periods (sizes the ring buffer).
const MAX_PREVIEW_SAMPLES: f64 = 4000.0;

/// `value` is a whole number of `period` (only checked when both are sane).
fn whole_periods(p: &mut Problems, key: &str, value: f64, period: f64) {
    if value.is_finite() && period.is_finite() && period > 0.0 && value >= 0.0 {
        let n = value / period;
        if (n - n.round()).abs() > 1e-6 {
            p.push(
                key,
                format!("{value} s is not a whole number of periods ({period} s)"),
            );
        }
    }
}

/// No DoF listed twice.
fn distinct_dofs(p: &mut Problems, key: &str, dofs: &[CartesianDof]) {
    for (i, d) in dofs.iter().enumerate() {
        if dofs.get(..i).is_some_and(|seen| seen.contains(d)) {
            p.push(format!("{key}[{i}]"), format!("{d:?} is listed twice"));
        }
    }
}

/// Every problem of `spec` (empty when it is valid).
pub fn validate(spec: &ScenarioSpec) -> Vec<Problem> {
    let mut p = Problems::default();
    let valid_name = !spec.name.is_empty()
        && spec
            .name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !valid_name {
        p.push(
            "name",
            format!("{:?} must be non-empty [a-z0-9_]", spec.name),
        );
    }
    p.range("landing_margin_m", spec.landing_margin_m, 0.0, 0.1);

    let t = &spec.timing;
    p.positive("timing.period_s", t.period_s, 0.1);
    p.positive("timing.initial_hold_s", t.initial_hold_s, 60.0);
    p.positive("timing.double_support_s", t.double_support_s, 10.0);
    p.positive("timing.single_support_s", t.single_support_s, 10.0);
    p.positive("timing.final_hold_s", t.final_hold_s, 60.0);
    for (key, v) in [
        ("timing.initial_hold_s", t.initial_hold_s),
        ("timing.double_support_s", t.double_support_s),
        ("timing.single_support_s", t.single_support_s),
        ("timing.final_hold_s", t.final_hold_s),
        ("preview.horizon_s", spec.preview.horizon_s),
    ] {
        whole_periods(&mut p, key, v, t.period_s);
    }
    if t.initial_hold_s.is_finite()
        && spec.preview.horizon_s.is_finite()
        && t.initial_hold_s <= spec.preview.horizon_s
    {
        p.push(
            "timing.initial_hold_s",
            format!(
                "{} s must exceed preview.horizon_s ({} s), else the preview's start-up transient moves the ZMP",
                t.initial_hold_s, spec.preview.horizon_s
            ),
        );
    }

    p.positive("feet.initial_spacing_m", spec.feet.initial_spacing_m, 0.5);
    p.positive("feet.clearance_m", spec.feet.clearance_m, 0.3);
    if spec.footsteps.steps.is_empty() {
        p.push("footsteps.steps", "at least one step is needed");
    }
    for (i, s) in spec.footsteps.steps.iter().enumerate() {
        p.range(
            &format!("footsteps.steps[{i}].length_m"),
            s.length_m,
            -0.5,
            0.5,
        );
        p.range(
            &format!("footsteps.steps[{i}].inward_m"),
            s.inward_m,
            -0.3,
            0.3,
        );
    }

    let w = &spec.weights;
    p.positive("weights.default", w.default, 1e6);
    p.positive("weights.relaxed", w.relaxed, 1e6);
    if w.relaxed.is_finite() && w.default.is_finite() && w.relaxed > w.default {
        p.push(
            "weights.relaxed",
            format!("{} exceeds weights.default ({})", w.relaxed, w.default),
        );
    }
    p.positive("weights.blend_s", w.blend_s, 10.0);
    if w.blend_s.is_finite()
        && t.single_support_s.is_finite()
        && 2.0 * w.blend_s > t.single_support_s
    {
        p.push(
            "weights.blend_s",
            format!(
                "two blends of {} s do not fit in single_support_s ({} s)",
                w.blend_s, t.single_support_s
            ),
        );
    }
    distinct_dofs(&mut p, "weights.relaxed_swing", &w.relaxed_swing);
    distinct_dofs(&mut p, "weights.relaxed_support", &w.relaxed_support);

    let b = &spec.body;
    p.range("body.com_height_m", b.com_height_m, 0.05, 3.0);
    p.range("body.pelvis_height_m", b.pelvis_height_m, 0.05, 3.0);
    p.range(
        "body.pelvis_offset_from_com_m[0]",
        b.pelvis_offset_from_com_m[0],
        -0.2,
        0.2,
    );
    p.range(
        "body.pelvis_offset_from_com_m[1]",
        b.pelvis_offset_from_com_m[1],
        -0.2,
        0.2,
    );

    p.positive(
        "preview.horizon_s",
        spec.preview.horizon_s,
        MAX_PREVIEW_SAMPLES * t.period_s.max(0.0),
    );
    p.positive("preview.q", spec.preview.q, 1e12);
    p.positive("preview.r", spec.preview.r, 1e12);

    for (i, o) in spec.obstacles.iter().enumerate() {
        let key = format!("obstacles[{i}]");
        if o.name.is_empty() {
            p.push(format!("{key}.name"), "must be non-empty");
        } else if spec
            .obstacles
            .get(..i)
            .is_some_and(|s| s.iter().any(|x| x.name == o.name))
        {
            p.push(format!("{key}.name"), format!("{:?} is used twice", o.name));
        }
        for (a, v) in o.center_m.iter().enumerate() {
            p.range(&format!("{key}.center_m[{a}]"), *v, -100.0, 100.0);
        }
        for (a, v) in o.size_m.iter().enumerate() {
            p.positive(&format!("{key}.size_m[{a}]"), *v, 100.0);
        }
        p.range(&format!("{key}.yaw_rad"), o.yaw_rad, -10.0, 10.0);
    }

    check_stabiliser(&mut p, &spec.stabiliser, t.period_s);

    if p.0.is_empty() {
        check_footsteps_apart(spec, &mut p);
    }
    p.0
}

/// Each landing footstep must leave a gap to the support foot it lands beside.
fn check_footsteps_apart(spec: &ScenarioSpec, p: &mut Problems) {
    let plan = FootstepPlan::from_spec(spec);
    let rect = spec.foot;
    for k in 0..plan.step_count() {
        let (Some(landing), Some(support)) = (plan.footstep(k), plan.support_footstep(k)) else {
            continue;
        };
        let gap_m = rectangle_distance_m(
            &rect.corners_world(&landing.pose),
            &rect.corners_world(&support),
        );
        if gap_m <= 0.0 {
            let key = if k < spec.footsteps.steps.len() {
                format!("footsteps.steps[{k}]")
            } else {
                "footsteps.closing_step".into()
            };
            p.push(
                key,
                format!(
                    "footstep {} overlaps the support foot it lands beside",
                    k + 1
                ),
            );
        }
    }
}

/// The `[stabiliser]` table: finite, positive masses, damping and limits,
/// non-negative stiffness, thresholds in order, and gains the semi-implicit Euler
/// integration at `period_s` keeps stable.
fn check_stabiliser(p: &mut Problems, s: &StabiliserSpec, period_s: f64) {
    let key = |k: &str| format!("stabiliser.{k}");
    p.positive(&key("mass_kg"), s.mass_kg, 1e4);
    for (name, mass, damping, stiffness) in [
        (
            ["virtual_mass_kg", "damping_n_s_m", "stiffness_n_m"],
            s.virtual_mass_kg,
            s.damping_n_s_m,
            s.stiffness_n_m,
        ),
        (
            [
                "vertical_virtual_mass_kg",
                "vertical_damping_n_s_m",
                "vertical_stiffness_n_m",
            ],
            s.vertical_virtual_mass_kg,
            s.vertical_damping_n_s_m,
            s.vertical_stiffness_n_m,
        ),
    ] {
        let [m_key, d_key, k_key] = name.map(key);
        p.positive(&m_key, mass, 1e4);
        p.positive(&d_key, damping, 1e6);
        p.range(&k_key, stiffness, 0.0, 1e7);
        let sane = [mass, damping, stiffness, period_s]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
            && mass > 0.0;
        if sane && period_s * (stiffness / mass).sqrt() > 0.5 {
            p.push(
                k_key,
                format!("{stiffness} N/m is too stiff for {mass} kg at a {period_s} s period (Δt √(K/M) must stay ≤ 0.5)"),
            );
        }
        if sane && period_s * damping / mass > 1.0 {
            p.push(
                d_key,
                format!("{damping} N s/m is too much damping for {mass} kg at a {period_s} s period (Δt D/M must stay ≤ 1)"),
            );
        }
    }
    p.positive(&key("max_offset_m"), s.max_offset_m, 0.2);
    p.positive(&key("max_velocity_m_s"), s.max_velocity_m_s, 5.0);
    p.positive(&key("max_vertical_offset_m"), s.max_vertical_offset_m, 0.2);
    p.positive(&key("min_foot_force_n"), s.min_foot_force_n, 1e4);
    p.positive(
        &key("min_total_force_fraction"),
        s.min_total_force_fraction,
        1.0,
    );
    p.positive(&key("contact_on_n"), s.contact_on_n, 1e4);
    p.positive(&key("contact_off_n"), s.contact_off_n, 1e4);
    if s.contact_off_n.is_finite()
        && s.contact_on_n.is_finite()
        && s.contact_off_n >= s.contact_on_n
    {
        p.push(
            key("contact_off_n"),
            format!(
                "{} N must be below stabiliser.contact_on_n ({} N): the hysteresis needs a gap",
                s.contact_off_n, s.contact_on_n
            ),
        );
    }
}
