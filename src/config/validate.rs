//! Loading and validation of the controller config. Every check runs, so the user
//! sees every problem of a file in one go.

use std::path::{Path, PathBuf};

use super::loader::parse_toml;
use super::problems::{read_text, ConfigError, Problems};
use super::schema::{ControllerConfig, LegSection, SegmentSection};
use crate::model::{LegSpec, ModelError, RobotModel, MAX_LEG_JOINTS, MIN_LEG_JOINTS};

/// Segment parts each leg must have, in the order the controller indexes them.
pub const SEGMENT_PARTS: [&str; 4] = ["thigh", "calf", "ankle", "foot"];

/// Largest obstacle count the wire format carries (`msg::MAX_OBSTACLES`).
pub const MAX_OBSTACLES_LIMIT: usize = 16;

/// A config that passed every check, with the model built from its URDF.
#[derive(Debug)]
pub struct LoadedConfig {
    pub path: PathBuf,
    pub urdf_path: PathBuf,
    pub config: ControllerConfig,
    pub model: RobotModel,
}

/// Reads, parses and validates a controller config; returns every problem found.
pub fn load_controller_config(path: &Path) -> Result<LoadedConfig, ConfigError> {
    let text = read_text(path)?;
    let mut problems = Problems::default();
    let Some(config) = parse_toml::<ControllerConfig>(&text, &mut problems) else {
        return Err(problems.refuse(path));
    };
    let base_dir = path.parent().unwrap_or_else(|| Path::new("."));
    let urdf_path = base_dir.join(&config.robot.urdf);
    let model = build_model(&config, &urdf_path, &mut problems);
    check_numbers(&config, model.as_ref(), &mut problems);
    if let Some(model) = model.as_ref() {
        check_segments(&config, model, &mut problems);
    }
    match model {
        Some(model) if problems.is_empty() => Ok(LoadedConfig {
            path: path.to_path_buf(),
            urdf_path,
            config,
            model,
        }),
        _ => Err(problems.refuse(path)),
    }
}

fn build_model(
    config: &ControllerConfig,
    urdf: &Path,
    problems: &mut Problems,
) -> Option<RobotModel> {
    if config.robot.legs.len() != 2 {
        problems.push(
            "robot.legs",
            format!(
                "need exactly 2 legs (left, right), found {}",
                config.robot.legs.len()
            ),
        );
        return None;
    }
    let mut ok = true;
    for (i, leg) in config.robot.legs.iter().enumerate() {
        let offset = [&leg.sole_offset_xyz_m, &leg.sole_offset_rpy_rad];
        for (key, value) in ["sole_offset_xyz_m", "sole_offset_rpy_rad"]
            .iter()
            .zip(offset)
        {
            if value.is_some_and(|v| !v.iter().all(|x| x.is_finite())) {
                problems.push(format!("robot.legs[{i}].{key}"), "must be finite");
                ok = false;
            }
        }
        if !(MIN_LEG_JOINTS..=MAX_LEG_JOINTS).contains(&leg.joints.len()) {
            problems.push(
                format!("robot.legs[{i}].joints"),
                format!(
                    "need {MIN_LEG_JOINTS} to {MAX_LEG_JOINTS} joints, found {}",
                    leg.joints.len()
                ),
            );
            ok = false;
        }
    }
    // One `joints.stance_rad` serves both legs, so they have the same length.
    let counts: Vec<usize> = config.robot.legs.iter().map(|l| l.joints.len()).collect();
    if ok && counts.first() != counts.last() {
        problems.push(
            "robot.legs[1].joints",
            format!(
                "both legs need the same number of joints (joints.stance_rad serves both): \
                 {} and {}",
                counts[0], counts[1]
            ),
        );
        ok = false;
    }
    if !urdf.is_file() {
        problems.push("robot.urdf", format!("{} is not a file", urdf.display()));
        return None;
    }
    if !ok {
        return None;
    }
    let specs = [0, 1].map(|i| {
        let leg = &config.robot.legs[i];
        LegSpec {
            name: leg.name.clone(),
            joints: leg.joints.clone(),
            sole_frame: leg.sole_frame.clone(),
            sole_offset: sole_offset(leg),
        }
    });
    match RobotModel::from_urdf_file(urdf, &config.robot.base_link, &specs) {
        Ok(m) => Some(m),
        Err(e) => {
            problems.push(model_error_key(&e, config), e.to_string());
            None
        }
    }
}

/// The sole in its URDF link's frame: the optional offset keys, URDF rpy convention
/// (fixed X, then Y, then Z, as the model reads joint origins).
fn sole_offset(leg: &LegSection) -> nalgebra::Isometry3<f64> {
    let [x, y, z] = leg.sole_offset_xyz_m.unwrap_or_default();
    let [roll, pitch, yaw] = leg.sole_offset_rpy_rad.unwrap_or_default();
    nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// Maps a model error to the config key that caused it.
fn model_error_key(e: &ModelError, config: &ControllerConfig) -> String {
    let text = e.to_string();
    if text.contains(&config.robot.base_link) && text.to_lowercase().contains("base") {
        return "robot.base_link".into();
    }
    for (i, leg) in config.robot.legs.iter().enumerate() {
        if let Some(j) = leg.joints.iter().position(|j| text.contains(j.as_str())) {
            return format!("robot.legs[{i}].joints[{j}]");
        }
        if text.contains(&leg.sole_frame) {
            return format!("robot.legs[{i}].sole_frame");
        }
    }
    "robot.urdf".into()
}

fn check_numbers(c: &ControllerConfig, model: Option<&RobotModel>, p: &mut Problems) {
    p.positive("robot.period_s", c.robot.period_s, f64::INFINITY);
    if let Some(v) = c.joints.velocity_limit_rad_s {
        p.positive("joints.velocity_limit_rad_s", v, f64::INFINITY);
    }
    // One angle per joint of a leg, proximal → distal; without a model (the URDF
    // failed), the length the legs list.
    let leg_joints = c.robot.legs.first().map_or(0, |l| l.joints.len());
    if c.joints.stance_rad.len() != leg_joints {
        p.push(
            "joints.stance_rad",
            format!(
                "need {leg_joints} angles (one per joint of a leg), found {}",
                c.joints.stance_rad.len()
            ),
        );
    } else if let Some(m) = model {
        for leg in 0..2 {
            for (q, k) in c.joints.stance_rad.iter().zip(m.leg_joints(leg)) {
                let j = k - m.leg_joints(leg).start;
                let (lo, hi) = (m.lower_limits_rad()[k], m.upper_limits_rad()[k]);
                if !(lo..=hi).contains(q) {
                    p.push(
                        format!("joints.stance_rad[{j}]"),
                        format!(
                            "{q} rad is outside {}'s limits [{lo}, {hi}]",
                            m.joint_names()[k]
                        ),
                    );
                }
            }
        }
    }
    let vd = &c.velocity_damper;
    p.positive("velocity_damper.xi_m_s", vd.xi_m_s, f64::INFINITY);
    p.at_least("velocity_damper.d_s_m", vd.d_s_m, 0.0);
    p.positive("velocity_damper.d_i_m", vd.d_i_m, f64::INFINITY);
    if vd.d_s_m >= vd.d_i_m {
        p.push(
            "velocity_damper.d_s_m",
            format!("d_s = {} m must be below d_i = {} m", vd.d_s_m, vd.d_i_m),
        );
    }
    let jd = &c.joint_limit_damper;
    p.positive(
        "joint_limit_damper.xi_q_rad_s",
        jd.xi_q_rad_s,
        f64::INFINITY,
    );
    p.at_least("joint_limit_damper.q_s_rad", jd.q_s_rad, 0.0);
    p.positive("joint_limit_damper.q_i_rad", jd.q_i_rad, f64::INFINITY);
    if jd.q_s_rad >= jd.q_i_rad {
        p.push(
            "joint_limit_damper.q_s_rad",
            format!(
                "q_s = {} rad must be below q_i = {} rad",
                jd.q_s_rad, jd.q_i_rad
            ),
        );
    }
    for (i, k) in c.cartesian.k_cart_1_s.iter().enumerate() {
        p.at_least(&format!("cartesian.k_cart_1_s[{i}]"), *k, 0.0);
    }
    p.at_least("cartesian.w_cart", c.cartesian.w_cart, 0.0);
    let jt = &c.joint_tasks;
    p.positive("joint_tasks.w_jnt", jt.w_jnt, f64::INFINITY);
    for (key, a) in [
        ("joint_tasks.a_manipulability", jt.a_manipulability),
        ("joint_tasks.a_tikhonov", jt.a_tikhonov),
        ("joint_tasks.a_previous", jt.a_previous),
    ] {
        p.range(key, a, 0.0, 1.0);
    }
    let sum = jt.a_manipulability + jt.a_tikhonov + jt.a_previous;
    if (sum - 1.0).abs() > 1e-9 {
        p.push(
            "joint_tasks",
            format!("the weights a_i must sum to 1 (eq 12-13), they sum to {sum}"),
        );
    }
    if jt.a_tikhonov <= 0.0 {
        p.push(
            "joint_tasks.a_tikhonov",
            "must be > 0: the Tikhonov term keeps the QP strictly convex near singularities",
        );
    }
    let s = &c.solver;
    if s.max_iter == 0 {
        p.push("solver.max_iter", "must be at least 1");
    }
    if !super::schema::SOLVER_BACKENDS.contains(&s.backend.as_str()) {
        p.push(
            "solver.backend",
            format!(
                "`{}` is not a backend: use one of {:?}",
                s.backend,
                super::schema::SOLVER_BACKENDS
            ),
        );
    }
    if s.active_set_max_iter == 0 {
        p.push("solver.active_set_max_iter", "must be at least 1");
    }
    for (key, v) in [
        ("solver.tol_feas", s.tol_feas),
        ("solver.tol_gap_abs", s.tol_gap_abs),
        ("solver.tol_gap_rel", s.tol_gap_rel),
        ("solver.warm_tol_stationarity", s.warm_tol_stationarity),
        ("solver.warm_tol_feasibility", s.warm_tol_feasibility),
        (
            "solver.active_set_tol_feasibility",
            s.active_set_tol_feasibility,
        ),
        ("solver.relaxed_weight_l1", s.relaxed_weight_l1),
        (
            "solver.relaxed_weight_quadratic",
            s.relaxed_weight_quadratic,
        ),
    ] {
        p.positive(key, v, f64::INFINITY);
    }
    let sv = &c.service;
    p.positive("service.stale_after_s", sv.stale_after_s, f64::INFINITY);
    p.positive(
        "service.gait_stale_after_s",
        sv.gait_stale_after_s,
        f64::INFINITY,
    );
    p.positive(
        "service.obstacles_stale_after_s",
        sv.obstacles_stale_after_s,
        f64::INFINITY,
    );
    p.at_least(
        "service.joint_range_margin_rad",
        sv.joint_range_margin_rad,
        0.0,
    );
    if sv.max_sequence_jump == 0 {
        p.push("service.max_sequence_jump", "must be at least 1");
    }
    p.at_least("service.plausibility_margin", sv.plausibility_margin, 1.0);
    p.at_least(
        "service.plausibility_tolerance_rad",
        sv.plausibility_tolerance_rad,
        0.0,
    );
    if !(0..=99).contains(&sv.fifo_priority) {
        p.push("service.fifo_priority", "must be 0 (off) or 1..=99");
    }
    p.range(
        "service.rehearse_lead_s",
        sv.rehearse_lead_s,
        0.0,
        c.robot.period_s,
    );
    if sv.cpu_core < -1 {
        p.push("service.cpu_core", "must be a core index or -1 (unpinned)");
    }
    if c.collision.max_obstacles > MAX_OBSTACLES_LIMIT {
        p.push(
            "collision.max_obstacles",
            format!("at most {MAX_OBSTACLES_LIMIT} (the ObstaclesV1 message capacity)"),
        );
    }
}

fn check_segments(c: &ControllerConfig, model: &RobotModel, p: &mut Problems) {
    let legs: Vec<&str> = c.robot.legs.iter().map(|l| l.name.as_str()).collect();
    for (i, s) in c.segments.iter().enumerate() {
        let key = |k: &str| format!("segments[{i}].{k}");
        if c.segments[..i].iter().any(|o| o.name == s.name) {
            p.push(key("name"), format!("duplicate segment name `{}`", s.name));
        }
        match s.name.split_once('_') {
            Some((leg, part)) if legs.contains(&leg) && SEGMENT_PARTS.contains(&part) => {
                if let Some(id) = model.link_id(&s.link) {
                    let leg_index = legs.iter().position(|l| *l == leg);
                    if model.link_leg(id) != leg_index {
                        p.push(key("link"), format!("`{}` is not on the {leg} leg", s.link));
                    }
                } else {
                    p.push(
                        key("link"),
                        format!("`{}` is not a link of either leg chain in the URDF", s.link),
                    );
                }
            }
            _ => p.push(
                key("name"),
                format!(
                    "`{}` must be <leg>_<part> with leg in {legs:?} and part in {SEGMENT_PARTS:?}",
                    s.name
                ),
            ),
        }
        check_shape(s, &key, p);
    }
    for leg in &legs {
        for part in SEGMENT_PARTS {
            let name = format!("{leg}_{part}");
            if !c.segments.iter().any(|s| s.name == name) {
                p.push("segments", format!("missing segment `{name}`"));
            }
        }
    }
    for (i, [a, b]) in c.collision.pairs.iter().enumerate() {
        for (j, n) in [a, b].into_iter().enumerate() {
            if !c.segments.iter().any(|s| &s.name == n) {
                p.push(
                    format!("collision.pairs[{i}][{j}]"),
                    format!("unknown segment `{n}`"),
                );
            }
        }
        let leg_of = |n: &str| n.split_once('_').map(|(l, _)| l.to_string());
        if leg_of(a) == leg_of(b) {
            p.push(
                format!("collision.pairs[{i}]"),
                format!("`{a}` and `{b}` are on the same leg; pairs are between the legs"),
            );
        }
    }
    for (i, part) in c.collision.obstacle_segments.iter().enumerate() {
        if !SEGMENT_PARTS.contains(&part.as_str()) {
            p.push(
                format!("collision.obstacle_segments[{i}]"),
                format!("`{part}` is not one of {SEGMENT_PARTS:?}"),
            );
        }
    }
}

/// `(key, present)` pairs: which optional shape keys a segment kind needs or forbids.
type KeyPresence<'a> = &'a [(&'a str, bool)];

fn check_shape(s: &SegmentSection, key: &dyn Fn(&str) -> String, p: &mut Problems) {
    if !s.radius_m.is_finite() || s.radius_m < 0.0 {
        p.push(
            key("radius_m"),
            format!("{} m: a radius must be finite and ≥ 0", s.radius_m),
        );
    }
    let finite = |k: &str, v: &Option<[f64; 3]>, p: &mut Problems| {
        if let Some(v) = v {
            if v.iter().any(|x| !x.is_finite()) {
                p.push(key(k), "every component must be finite");
            }
        }
    };
    for (k, v) in [
        ("a_m", &s.a_m),
        ("b_m", &s.b_m),
        ("center_m", &s.center_m),
        ("half_extents_m", &s.half_extents_m),
    ] {
        finite(k, v, p);
    }
    let (needs, forbids): (KeyPresence, KeyPresence) = match s.kind.as_str() {
        "capsule" => (
            &[("a_m", s.a_m.is_some()), ("b_m", s.b_m.is_some())],
            &[
                ("center_m", s.center_m.is_some()),
                ("half_extents_m", s.half_extents_m.is_some()),
            ],
        ),
        "round_box" => (
            &[
                ("center_m", s.center_m.is_some()),
                ("half_extents_m", s.half_extents_m.is_some()),
            ],
            &[("a_m", s.a_m.is_some()), ("b_m", s.b_m.is_some())],
        ),
        other => {
            p.push(
                key("kind"),
                format!("`{other}` is not `capsule` or `round_box`"),
            );
            return;
        }
    };
    for (k, present) in needs {
        if !present {
            p.push(key(k), format!("required for kind = \"{}\"", s.kind));
        }
    }
    for (k, present) in forbids {
        if *present {
            p.push(key(k), format!("not used by kind = \"{}\"", s.kind));
        }
    }
    if let Some(h) = s.half_extents_m {
        if h.iter().any(|x| *x < 0.0) {
            p.push(key("half_extents_m"), "half extents must be ≥ 0");
        }
    }
}
