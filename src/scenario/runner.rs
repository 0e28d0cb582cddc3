//! The closed loop of one scenario: gait → tick → plant, tick by tick, recorded.

use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2};

use super::metrics::{compute_metrics, Metrics, MetricsInputs};
use super::record::{Landing, TickRecord};
use crate::control::{assemble, tick, ControllerModel, TickInputs, TickOutput, TickWorkspace};
use crate::control::{gait_input_from_sample, obstacle_set_from, LandingFollower};
use crate::gait::{GaitGenerator, GaitSample, PlannedStep, ScenarioSpec, Support};
use crate::qp::tasks::rotation_error;
use crate::sim::{KinematicPlant, PlantSettings, Tracking};

/// How to run a scenario.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    /// Collision rows on (the product) or off (to show what they prevent).
    pub avoidance: bool,
    pub tracking: Tracking,
    /// Keep every tick's inputs (measured q and gait input) for replay in benches.
    pub record_inputs: bool,
    /// The obstacles reach only the controller, as perception publishes them: the
    /// gait generator plans (and arms eq 31) without knowing them.
    pub obstacles_to_controller_only: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            avoidance: true,
            tracking: Tracking::Perfect,
            record_inputs: false,
            obstacles_to_controller_only: false,
        }
    }
}

/// One tick's inputs, for replaying a run (benchmarks).
#[derive(Clone, Copy, Debug)]
pub struct RecordedInputs {
    pub q_rad: crate::model::JointVector,
    pub gait: crate::control::GaitInput,
    /// The run's [`RunOptions::avoidance`].
    pub avoidance: bool,
}

impl RecordedInputs {
    /// The tick's inputs for this recorded tick, with `obstacles` and no input faults.
    pub fn tick_inputs<'a>(&'a self, obstacles: &'a crate::control::ObstacleSet) -> TickInputs<'a> {
        TickInputs {
            q_rad: Some(&self.q_rad),
            gait: Some(&self.gait),
            obstacles,
            input_faults: Default::default(),
            avoidance: self.avoidance,
        }
    }
}

/// A finished run: its records, footsteps and metrics.
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    pub name: String,
    pub avoidance: bool,
    pub period_s: f64,
    pub row_names: Vec<String>,
    /// Row index → obstacle slot, for obstacle rows.
    pub row_obstacle: Vec<Option<usize>>,
    pub records: Vec<TickRecord>,
    /// Footsteps as first planned and as finally walked to.
    pub planned_footsteps: Vec<PlannedStep>,
    pub final_footsteps: Vec<PlannedStep>,
    pub initial_footsteps: [crate::gait::Footstep; 2],
    /// The sole rectangle the scenario was planned with.
    pub foot: crate::gait::FootRectangle,
    pub obstacles: Vec<crate::gait::ObstacleBox>,
    pub landings: Vec<Landing>,
    pub metrics: Metrics,
    /// The controller's security distance (m).
    pub d_s_m: f64,
    /// Every tick's inputs, when [`RunOptions::record_inputs`] asked for them.
    pub inputs: Vec<RecordedInputs>,
}

/// Runs `spec` with `model` (frozen: avoidance on or off is an input of each tick)
/// to the end of its plan.
pub fn run_scenario(
    spec: &ScenarioSpec,
    model: &ControllerModel,
    options: RunOptions,
) -> Result<ScenarioRun, String> {
    if (spec.timing.period_s - model.period_s).abs() > 1e-12 {
        return Err(format!(
            "scenario period {} s differs from the controller's {} s",
            spec.timing.period_s, model.period_s
        ));
    }
    let all_obstacles = GaitGenerator::new(spec)
        .map_err(|e| e.to_string())?
        .obstacles()
        .to_vec();
    let mut gait = if options.obstacles_to_controller_only {
        let mut blind = spec.clone();
        blind.obstacles.clear();
        GaitGenerator::new(&blind)
    } else {
        GaitGenerator::new(spec)
    }
    .map_err(|e| e.to_string())?;
    let mut ws = TickWorkspace::new(model).map_err(|e| e.to_string())?;
    let mut out = TickOutput::new(model.n_rows());
    // A second workspace that only measures: the distances at each row's own q.
    let mut probe_ws = TickWorkspace::new(model).map_err(|e| e.to_string())?;
    let mut probe_out = TickOutput::new(model.n_rows());
    let obstacles = obstacle_set_from(&all_obstacles);
    let planned_footsteps = gait.planned_footsteps().to_vec();
    let initial_footsteps = [gait.initial_footstep(0), gait.initial_footstep(1)];
    let first_support = 1 - spec.feet.first_swing_leg.index();
    let anchor = footstep_pose(&initial_footsteps[first_support]);
    let mut plant = KinematicPlant::new(
        &model.robot,
        model.stance_rad,
        first_support,
        anchor,
        PlantSettings {
            tracking: options.tracking,
        },
    );
    let mut sample = GaitSample::default();
    let mut records = Vec::new();
    let mut landings = Vec::new();
    let mut landing = LandingFollower::default();
    let mut last_support = Support::Double;
    let mut recorded = Vec::new();
    while !gait.finished() {
        gait.step(&mut sample);
        let input = gait_input_from_sample(&sample);
        let q = *plant.q_rad();
        let inputs = TickInputs {
            q_rad: Some(&q),
            gait: Some(&input),
            obstacles: &obstacles,
            input_faults: Default::default(),
            avoidance: options.avoidance,
        };
        if options.record_inputs {
            recorded.push(RecordedInputs {
                q_rad: q,
                gait: input,
                avoidance: options.avoidance,
            });
        }
        let started = Instant::now();
        tick(model, &mut ws, &inputs, &mut out);
        let tick_ns = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);

        // Eq 31: hand the growth of D_k − D_0 to the gait generator, which moves this
        // footstep and every later one by the same amount.
        if out.landing_active {
            let step = out.landing_step_index;
            let d = landing.increment(step, out.landing_shift_xy_m);
            if gait
                .apply_landing_update(step as usize, &Vector2::new(d[0], d[1]))
                .is_ok()
            {
                landing.applied(step, out.landing_shift_xy_m);
            }
        }

        plant.step(&model.robot, &out.q_target_rad, model.period_s);
        match sample.support {
            Support::Left => plant.set_anchor_leg(0),
            Support::Right => plant.set_anchor_leg(1),
            Support::Double => {}
        }
        // Touchdown: the first double-support tick after a swing.
        if sample.support == Support::Double && last_support != Support::Double {
            let leg = if last_support == Support::Left { 1 } else { 0 };
            let k = sample.step_index.saturating_sub(1);
            if let (Some(plan), Some(now)) = (planned_footsteps.get(k), gait.footsteps().get(k)) {
                let sole = plant.world_t_sole(leg).translation.vector;
                landings.push(Landing {
                    step: k,
                    leg,
                    planned_m: [plan.pose.position_m.x, plan.pose.position_m.y],
                    target_m: [now.pose.position_m.x, now.pose.position_m.y],
                    landed_m: [sole.x, sole.y, sole.z],
                });
            }
        }
        last_support = sample.support;
        let mut row = record(model, &sample, &plant, &out, tick_ns);
        row.row_distance_at_row_q_m = distances_at(
            model,
            &mut probe_ws,
            &mut probe_out,
            &TickInputs {
                q_rad: Some(plant.q_rad()),
                ..inputs
            },
        );
        records.push(row);
    }
    let row_obstacle: Vec<Option<usize>> = model
        .rows
        .iter()
        .map(|r| match r {
            crate::control::RowKind::Obstacle { obstacle, .. } => Some(*obstacle),
            _ => None,
        })
        .collect();
    let row_names: Vec<String> = (0..model.n_rows()).map(|i| model.row_name(i)).collect();
    let metrics = compute_metrics(
        &MetricsInputs {
            name: &spec.name,
            avoidance: options.avoidance,
            d_s_m: model.damper.d_s_m,
            row_names: &row_names,
            row_obstacle: &row_obstacle,
            obstacle_count: all_obstacles.len(),
            records: &records,
            landings: &landings,
        },
        spec,
    );
    Ok(ScenarioRun {
        name: spec.name.clone(),
        avoidance: options.avoidance,
        period_s: model.period_s,
        row_names,
        row_obstacle,
        records,
        planned_footsteps,
        final_footsteps: gait.footsteps().to_vec(),
        initial_footsteps,
        foot: spec.foot,
        obstacles: all_obstacles,
        landings,
        metrics,
        d_s_m: model.damper.d_s_m,
        inputs: recorded,
    })
}

/// Every row's distance (where present) at `inputs.q_rad`, from the tick's own
/// assembly on a workspace of its own (the run's workspace is left untouched).
fn distances_at(
    model: &ControllerModel,
    ws: &mut TickWorkspace,
    out: &mut TickOutput,
    inputs: &TickInputs<'_>,
) -> Vec<Option<f64>> {
    let finite = inputs
        .q_rad
        .is_some_and(|q| q.iter().all(|v| v.is_finite()));
    // Only a non-finite q ends the assembly before the distances (then none).
    let _ = assemble(model, ws, inputs, out);
    let r = &out.report;
    (0..model.n_rows())
        .map(|i| (finite && r.row_present[i]).then_some(r.row_distance_m[i]))
        .collect()
}

fn footstep_pose(f: &crate::gait::Footstep) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(f.position_m.x, f.position_m.y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, f.yaw_rad),
    )
}

fn record(
    model: &ControllerModel,
    sample: &GaitSample,
    plant: &KinematicPlant,
    out: &TickOutput,
    tick_ns: u64,
) -> TickRecord {
    let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    let pelvis = plant.world_t_pelvis();
    let soles = [plant.world_t_sole(0), plant.world_t_sole(1)];
    let r = &out.report;
    let q = plant.q_rad();
    let n_joints = model.robot.n_joints();
    TickRecord {
        time_s: sample.time_s,
        step_index: sample.step_index,
        support: match sample.support {
            Support::Double => 0,
            Support::Left => 1,
            Support::Right => 2,
        },
        swing_leg: sample.swing_leg,
        q_rad: q.iter().take(n_joints).copied().collect(),
        q_target_rad: out.q_target_rad.iter().take(n_joints).copied().collect(),
        sole_ref_m: [0, 1].map(|l| v3(&sample.world_T_sole_des[l].translation.vector)),
        sole_m: [0, 1].map(|l| v3(&soles[l].translation.vector)),
        pelvis_ref_m: v3(&sample.world_T_pelvis.translation.vector),
        pelvis_m: v3(&pelvis.translation.vector),
        pelvis_quat: {
            let c = pelvis.rotation.coords;
            [c.w, c.x, c.y, c.z]
        },
        row_distance_m: (0..model.n_rows())
            .map(|i| r.row_present[i].then_some(r.row_distance_m[i]))
            .collect(),
        row_distance_at_row_q_m: Vec::new(),
        row_in_qp: r.row_in_qp.clone(),
        row_active: r.row_active.clone(),
        w_e: sample.w_e,
        path: r.qp.path,
        status: r.qp.status,
        iterations: r.qp.iterations,
        faults: r.faults,
        landing_active: out.landing_active,
        landing_shift_m: out.landing_shift_xy_m,
        zmp_m: [sample.zmp_world_m.x, sample.zmp_world_m.y],
        com_m: v3(&sample.com_world_m),
        sole_rotation_error_rad: [0, 1].map(|l| {
            rotation_error(&sample.world_T_sole_des[l].rotation, &soles[l].rotation).norm()
        }),
        tick_ns,
    }
}
