//! An in-process scenario run as MCAP (`sidestep scenario --mcap FILE`): the
//! tick inputs and outputs of every [`TickRecord`] on the topics the monitor
//! records, stamped with simulated time (log time = publish time). Field names
//! follow the wire messages where the meaning is the same (`tick`,
//! `min_distance_m`, `pair_distance_m`, `q_target_rad`, `fault_flags`, `faults`,
//! `solve_path_name`), so one Foxglove layout opens both kinds of recording.
//! Schemas are generated from these structs (schemars).

use std::path::Path;

use schemars::JsonSchema;
use serde::Serialize;

use super::mcap::{McapFile, TopicSpec};
use super::{
    RecordError, TOPIC_GAIT, TOPIC_OBSTACLES, TOPIC_SENSORS, TOPIC_TARGETS, TOPIC_TELEMETRY,
};
use crate::control::FaultFlags;
use crate::scenario::{ScenarioRun, TickRecord};

/// `/sidestep/telemetry` of a scenario run: the tick's solve and distances.
#[derive(Serialize, JsonSchema)]
struct Telemetry {
    /// Tick index from 0.
    tick: u64,
    /// Gait time of the tick (s).
    time_s: f64,
    /// How the targets were produced (`Warm`, `Clarabel`, …).
    solve_path_name: String,
    /// Outcome of the QP (`Solved`, …).
    solver_status_name: String,
    solver_iterations: u32,
    /// Fault bits raised this tick, and their names.
    fault_flags: u32,
    faults: Vec<&'static str>,
    /// Smallest distance over the rows evaluated this tick (m); null when none.
    min_distance_m: f64,
    /// Distance per QP row (m, the run's row order); null when not evaluated.
    pair_distance_m: Vec<f64>,
    /// Row in the QP / active at the solution, per row.
    row_in_qp: Vec<bool>,
    row_active: Vec<bool>,
    /// Eq 31 landing modification.
    landing_active: bool,
    landing_shift_xy_m: [f64; 2],
    /// Sole orientation error |log(R_ref R_fkᵀ)| [left, right] (rad).
    sole_rotation_error_rad: [f64; 2],
    /// Wall time of the tick (ns): the only non-deterministic field.
    compute_ns: u64,
}

/// `/sidestep/targets` of a scenario run.
#[derive(Serialize, JsonSchema)]
struct Targets {
    tick: u64,
    /// Joint targets q* (rad), the robot's n joints in its config's order (left leg,
    /// then right, each base → sole).
    q_target_rad: Vec<f64>,
    fault_flags: u32,
    solve_path_name: String,
}

/// `/sidestep/sensors` of a scenario run: the kinematic plant after tracking
/// the tick's targets, stamped one period after the tick.
#[derive(Serialize, JsonSchema)]
struct Sensors {
    /// Tick whose targets the plant tracked.
    tick: u64,
    /// Joint angles (rad), same order as `q_target_rad`.
    q_rad: Vec<f64>,
    /// Pelvis position and orientation `[w, x, y, z]`, world frame.
    world_p_pelvis_m: [f64; 3],
    world_q_pelvis: [f64; 4],
    /// Sole positions, world frame, `[left xyz, right xyz]` flattened.
    world_p_sole_m: [f64; 6],
}

/// `/sidestep/gait` of a scenario run: the gait sample the tick followed.
#[derive(Serialize, JsonSchema)]
struct Gait {
    tick: u64,
    time_s: f64,
    step_index: u64,
    /// 0 double, 1 left, 2 right (the wire's `Support` codes), and its name.
    support: u8,
    support_name: &'static str,
    /// Swinging leg (0 left, 1 right); -1 in double support.
    swing_leg: i64,
    /// Planned sole positions, world frame, `[left xyz, right xyz]` flattened.
    world_p_sole_ref_m: [f64; 6],
    world_p_pelvis_ref_m: [f64; 3],
    /// Diagonal of W_e.
    w_e: [f64; crate::gait::W_E_LEN],
    zmp_world_m: [f64; 2],
    com_world_m: [f64; 3],
}

/// One box of `/sidestep/obstacles`.
#[derive(Serialize, JsonSchema)]
struct ObstacleBox {
    name: String,
    world_p_center_m: [f64; 3],
    size_m: [f64; 3],
    yaw_rad: f64,
}

/// `/sidestep/obstacles` of a scenario run: the scenario's boxes, once at the start.
#[derive(Serialize, JsonSchema)]
struct Obstacles {
    obstacles: Vec<ObstacleBox>,
}

fn topic<T: JsonSchema>(topic: &'static str, name: &str) -> TopicSpec {
    let schema = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator()
        .into_root_schema_for::<T>();
    TopicSpec {
        topic,
        schema_name: format!("sidestep::scenario::{name}"),
        schema: schema.to_value(),
    }
}

fn topics() -> Vec<TopicSpec> {
    vec![
        topic::<Telemetry>(TOPIC_TELEMETRY, "Telemetry"),
        topic::<Targets>(TOPIC_TARGETS, "Targets"),
        topic::<Sensors>(TOPIC_SENSORS, "Sensors"),
        topic::<Gait>(TOPIC_GAIT, "Gait"),
        topic::<Obstacles>(TOPIC_OBSTACLES, "Obstacles"),
    ]
}

fn json<T: Serialize>(v: &T) -> Result<serde_json::Value, RecordError> {
    serde_json::to_value(v).map_err(RecordError::Json)
}

/// Simulated seconds as MCAP nanoseconds (negative or non-finite: 0).
fn sim_ns(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

fn flat(p: &[[f64; 3]; 2]) -> [f64; 6] {
    [p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2]]
}

fn fault_names(f: FaultFlags) -> Vec<&'static str> {
    FaultFlags::NAMES
        .iter()
        .filter(|(flag, _)| f.contains(*flag))
        .map(|(_, n)| *n)
        .collect()
}

fn telemetry(tick: u64, r: &TickRecord) -> Telemetry {
    let distances: Vec<f64> = r
        .row_distance_m
        .iter()
        .map(|d| d.unwrap_or(f64::NAN))
        .collect();
    let min = r
        .row_distance_m
        .iter()
        .flatten()
        .fold(f64::INFINITY, |a, b| a.min(*b));
    Telemetry {
        tick,
        time_s: r.time_s,
        solve_path_name: format!("{:?}", r.path),
        solver_status_name: format!("{:?}", r.status),
        solver_iterations: r.iterations,
        fault_flags: r.faults.0,
        faults: fault_names(r.faults),
        min_distance_m: min,
        pair_distance_m: distances,
        row_in_qp: r.row_in_qp.clone(),
        row_active: r.row_active.clone(),
        landing_active: r.landing_active,
        landing_shift_xy_m: r.landing_shift_m,
        sole_rotation_error_rad: r.sole_rotation_error_rad,
        compute_ns: r.tick_ns,
    }
}

fn gait(tick: u64, r: &TickRecord) -> Gait {
    Gait {
        tick,
        time_s: r.time_s,
        step_index: r.step_index as u64,
        support: r.support,
        support_name: match r.support {
            0 => "DOUBLE",
            1 => "LEFT",
            _ => "RIGHT",
        },
        swing_leg: r.swing_leg.map_or(-1, |l| l as i64),
        world_p_sole_ref_m: flat(&r.sole_ref_m),
        world_p_pelvis_ref_m: r.pelvis_ref_m,
        w_e: r.w_e,
        zmp_world_m: r.zmp_m,
        com_world_m: r.com_m,
    }
}

/// Writes `run` to `path` as MCAP; returns the message count per topic.
pub fn write_scenario_mcap(
    run: &ScenarioRun,
    path: &Path,
) -> Result<super::mcap::McapSummary, RecordError> {
    let mut file = McapFile::create(path, &topics())?;
    let obstacles = Obstacles {
        obstacles: run
            .obstacles
            .iter()
            .map(|o| ObstacleBox {
                name: o.name.clone(),
                world_p_center_m: [o.center_m.x, o.center_m.y, o.center_m.z],
                size_m: [o.size_m.x, o.size_m.y, o.size_m.z],
                yaw_rad: o.yaw_rad,
            })
            .collect(),
    };
    let t0 = sim_ns(run.records.first().map_or(0.0, |r| r.time_s));
    file.write(4, t0, t0, &json(&obstacles)?)?;
    for (k, r) in run.records.iter().enumerate() {
        let tick = k as u64;
        let t = sim_ns(r.time_s);
        file.write(3, t, t, &json(&gait(tick, r))?)?;
        file.write(0, t, t, &json(&telemetry(tick, r))?)?;
        let targets = Targets {
            tick,
            q_target_rad: r.q_target_rad.clone(),
            fault_flags: r.faults.0,
            solve_path_name: format!("{:?}", r.path),
        };
        file.write(1, t, t, &json(&targets)?)?;
        let measured = sim_ns(r.time_s + run.period_s);
        let sensors = Sensors {
            tick,
            q_rad: r.q_rad.clone(),
            world_p_pelvis_m: r.pelvis_m,
            world_q_pelvis: r.pelvis_quat,
            world_p_sole_m: flat(&r.sole_m),
        };
        file.write(2, measured, measured, &json(&sensors)?)?;
    }
    file.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_schemas_keep_to_the_subset_foxglove_reads() {
        for t in topics() {
            super::super::check_foxglove_schema(&t.schema)
                .unwrap_or_else(|e| panic!("{}: {e}", t.topic));
        }
    }
}
