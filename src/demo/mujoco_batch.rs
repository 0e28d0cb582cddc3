//! `sidestep scenario --hal mujoco`: scenarios over the MuJoCo HAL in lockstep
//! (in the harness, or free), each beside the same scenario on the kinematic
//! plant, with the kinematic run's outputs and figures, the MuJoCo figures and
//! one summary table (markdown and JSON) of both.
//!
//! One directory per run (`<out>/<scenario>[_no_avoidance]/`): the kinematic
//! `<stem>.csv`, `<stem>.json` and figures, the HAL's log, `control_summary.json`
//! and `<stem>_mujoco_{top,heights,zmp}` figures. `<out>/mujoco_summary.md` and
//! `<out>/mujoco_summary.json` hold the table.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::Serialize;
use serde_json::Value;

use super::mujoco_graph::{default_seconds, read_json, run_mujoco_graph, MujocoGraphOptions};
use super::run::{kinematic_run, mujoco_figures, resolve_scenario};
use super::walk_report::{fall_line, markdown_table};
use crate::service::pacing::Trigger;

/// What to run.
#[derive(Clone, Debug)]
pub struct MujocoBatchOptions {
    /// Scenario names (`config/scenarios/`) or files.
    pub scenarios: Vec<String>,
    pub out: PathBuf,
    pub avoidance: bool,
    /// Without the harness (the HAL's fall detector on).
    pub free: bool,
    /// The gait's compliance stabiliser (free runs only).
    pub stabiliser: bool,
    /// Skip every figure (the tables and logs only).
    pub figures: bool,
    /// Extra arguments for `sidestep control`, the HAL and `sidestep gait`.
    pub control_args: Vec<String>,
    pub hal_args: Vec<String>,
    pub gait_args: Vec<String>,
    /// The HAL and the gait above normal processes
    /// ([`MujocoGraphOptions::raise_lockstep_priority`]).
    pub raise_lockstep_priority: bool,
}

/// One run's row of the summary table (distances in m, angles in rad).
#[derive(Clone, Debug, Serialize)]
pub struct BatchRow {
    pub scenario: String,
    pub avoidance: bool,
    pub free: bool,
    /// The gait's compliance stabiliser was on.
    pub stabiliser: bool,
    pub dir: PathBuf,
    /// The kinematic plant's smallest distance (every pair and obstacle).
    pub kinematic_min_distance_m: f64,
    /// The controller's smallest distance in the MuJoCo run (its telemetry).
    pub controller_min_distance_m: Option<f64>,
    /// MuJoCo's judge: smallest distances (None: nothing within its margin).
    pub mujoco_min_distance_m: Value,
    /// Ticks with a judge contact per `set:kind`.
    pub contact_ticks: Value,
    /// The fall (`hal_summary.json`'s), or None.
    pub fall: Value,
    pub fall_text: String,
    pub ticks: u64,
    /// Swings that landed, of the plan's steps.
    pub landings: usize,
    pub planned_steps: usize,
    pub max_landing_error_m: Option<f64>,
    /// The larger of the two feet's distance from their final planned footprint,
    /// at the end of the run.
    pub final_footprint_error_m: Option<f64>,
    pub max_heading_drift_rad: Option<f64>,
    pub max_tilt_deg: Option<f64>,
    pub peak_vertical_force_n: Option<f64>,
    pub min_zmp_margin_m: Option<f64>,
    pub max_abs_touchdown_delay_s: Option<f64>,
    /// Wall time of the MuJoCo run (s).
    pub wall_s: f64,
}

/// Every run's row, and the files of the summary.
#[derive(Clone, Debug)]
pub struct MujocoBatchReport {
    pub rows: Vec<BatchRow>,
    pub markdown: PathBuf,
    pub json: PathBuf,
    pub table: String,
}

/// Runs every scenario in turn (stopping at the first that fails, or on `stop`).
pub fn run_mujoco_batch(
    o: &MujocoBatchOptions,
    stop: &AtomicBool,
) -> Result<MujocoBatchReport, String> {
    use crate::service::python_env::{provision, target_dir_of, Extras};
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let env = provision(&target_dir_of(&exe), Extras::Mujoco).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for name in &o.scenarios {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Err("stopped".into());
        }
        let spec = resolve_scenario(name)?;
        let stem = if o.avoidance {
            spec.name.clone()
        } else {
            format!("{}_no_avoidance", spec.name)
        };
        let dir = o.out.join(&stem);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let seconds = default_seconds(&spec)?;
        eprintln!(
            "{stem}: MuJoCo, lockstep, {}, {seconds:.2} s simulated",
            if o.free { "free" } else { "harness" }
        );
        let graph = run_mujoco_graph(
            &MujocoGraphOptions {
                exe: exe.clone(),
                python: env.python.clone(),
                scenario: name.clone(),
                out: dir.clone(),
                prefix: format!("sidestep_batch_{}_{stem}", std::process::id()),
                lockstep: true,
                harness: !o.free,
                stabiliser: o.free && o.stabiliser,
                avoidance: o.avoidance,
                trigger: Trigger::Sensor,
                seconds,
                monitor: false,
                control_args: o.control_args.clone(),
                hal_args: o.hal_args.clone(),
                gait_args: o.gait_args.clone(),
                timeout_s: 60.0 + 20.0 * seconds,
                raise_lockstep_priority: o.raise_lockstep_priority,
            },
            stop,
        )?;
        let (kin, model, loaded) = kinematic_run(&spec, o.avoidance, &graph.control_config)?;
        crate::scenario::write_outputs(&kin, &dir).map_err(|e| e.to_string())?;
        if o.figures {
            crate::scenario::plots::write_figures(&kin, &model, &loaded.config.segments, &dir)
                .map_err(|e| e.to_string())?;
            mujoco_figures(&kin, &dir)?;
        }
        let hal = read_json(&dir, "hal_summary.json")?;
        let control = read_json(&dir, "control_summary.json")?;
        let walk = &hal["walk"];
        rows.push(BatchRow {
            scenario: spec.name.clone(),
            avoidance: o.avoidance,
            free: o.free,
            stabiliser: o.free && o.stabiliser,
            dir: dir.clone(),
            kinematic_min_distance_m: kin.metrics.min_distance_m,
            controller_min_distance_m: control["min_distance_m"].as_f64(),
            mujoco_min_distance_m: hal["min_distance_m"].clone(),
            contact_ticks: hal["contacts"]
                .as_object()
                .map(|m| {
                    m.iter()
                        .map(|(k, v)| (k.clone(), v["ticks"].clone()))
                        .collect()
                })
                .unwrap_or_default(),
            fall: hal["fall"].clone(),
            fall_text: fall_line(&hal),
            ticks: hal["ticks"].as_u64().unwrap_or(0),
            landings: hal["landings"].as_array().map_or(0, Vec::len),
            planned_steps: spec.footsteps.steps.len() + usize::from(spec.footsteps.closing_step),
            max_landing_error_m: hal["max_landing_error_m"].as_f64(),
            final_footprint_error_m: ["left", "right"]
                .iter()
                .filter_map(|leg| walk["final_footprints"][leg]["error_m"].as_f64())
                .reduce(f64::max),
            max_heading_drift_rad: walk["max_heading_drift_rad"].as_f64(),
            max_tilt_deg: walk["max_tilt_deg"].as_f64(),
            peak_vertical_force_n: walk["peak_vertical_force_n"].as_f64(),
            min_zmp_margin_m: walk["min_zmp_margin_m"].as_f64(),
            max_abs_touchdown_delay_s: walk["max_abs_touchdown_delay_s"].as_f64(),
            wall_s: graph.wall_s,
        });
        eprintln!(
            "{stem}: {} ({:.1} s wall)",
            rows.last().map_or("", |r| r.fall_text.as_str()),
            graph.wall_s
        );
    }
    write_summary(&o.out, rows)
}

/// Column headings of the summary table.
const HEADINGS: [&str; 16] = [
    "scenario",
    "avoidance",
    "stabiliser",
    "kinematic min mm",
    "MuJoCo controller min mm",
    "judge min leg-leg / leg-obstacle mm (capsules)",
    "contact ticks capsule leg-leg / leg-obstacle",
    "contact ticks mesh leg-leg / leg-obstacle",
    "fall",
    "landed / planned steps",
    "max landing err mm",
    "final footprint err mm",
    "max heading drift deg",
    "max tilt deg",
    "peak landing force N",
    "min ZMP margin mm",
];

fn mm(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map_or("-".into(), |x| format!("{:.1}", x * 1e3))
}

fn cells(r: &BatchRow) -> [String; 16] {
    let judge = |k: &str| mm(r.mujoco_min_distance_m[k].as_f64());
    let ticks = |k: &str| r.contact_ticks[k].as_u64().unwrap_or(0);
    [
        r.scenario.clone(),
        if r.avoidance { "on" } else { "off" }.into(),
        if r.stabiliser { "on" } else { "off" }.into(),
        mm(Some(r.kinematic_min_distance_m)),
        mm(r.controller_min_distance_m),
        format!(
            "{} / {}",
            judge("capsule:leg_leg"),
            judge("capsule:leg_obstacle")
        ),
        format!(
            "{} / {}",
            ticks("capsule:leg_leg"),
            ticks("capsule:leg_obstacle")
        ),
        format!("{} / {}", ticks("mesh:leg_leg"), ticks("mesh:leg_obstacle")),
        match r.fall.as_object() {
            Some(f) => format!(
                "at {:.2} s ({})",
                f.get("time_s").and_then(Value::as_f64).unwrap_or(f64::NAN),
                f.get("reason").and_then(Value::as_str).unwrap_or("?")
            ),
            None if r.free => "none".into(),
            None => "harness".into(),
        },
        format!("{} / {}", r.landings, r.planned_steps),
        mm(r.max_landing_error_m),
        mm(r.final_footprint_error_m),
        r.max_heading_drift_rad
            .map_or("-".into(), |x| format!("{:.2}", x.to_degrees())),
        r.max_tilt_deg.map_or("-".into(), |x| format!("{x:.2}")),
        r.peak_vertical_force_n
            .map_or("-".into(), |x| format!("{x:.0}")),
        mm(r.min_zmp_margin_m),
    ]
}

/// Writes `mujoco_summary.md` and `mujoco_summary.json` into `out`.
fn write_summary(out: &Path, rows: Vec<BatchRow>) -> Result<MujocoBatchReport, String> {
    let table = markdown_table(&HEADINGS, &rows.iter().map(cells).collect::<Vec<_>>());
    let markdown = out.join("mujoco_summary.md");
    let json = out.join("mujoco_summary.json");
    let text = format!(
        "# MuJoCo runs beside the kinematic plant\n\nLockstep, {}; distances: the kinematic \
         plant's and the controller's minimum (its telemetry) over every pair and obstacle, \
         MuJoCo's judge on the controller's volumes; ZMP margin: the measured ZMP's signed \
         distance to the support polygon (+ inside); heading drift: pelvis yaw measured - \
         planned.\n\n{table}",
        if rows.iter().all(|r| r.free) {
            "free (no harness)"
        } else {
            "in the harness"
        }
    );
    std::fs::write(&markdown, text).map_err(|e| format!("{}: {e}", markdown.display()))?;
    let body = serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?;
    std::fs::write(&json, body).map_err(|e| format!("{}: {e}", json.display()))?;
    Ok(MujocoBatchReport {
        rows,
        markdown,
        json,
        table,
    })
}
