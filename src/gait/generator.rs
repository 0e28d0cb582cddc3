//! The gait generator: footstep plan → ZMP reference → CoM by preview control →
//! swing trajectories → feet poses and twists in the pelvis frame, plus the W_e
//! schedule and the landing-modification flag. It reads landing updates (eq 31) and
//! re-plans the remaining footsteps and the CoM.
//!
//! `new` allocates everything; `step`, `measure` and `apply_landing_update` never
//! allocate and never panic. The active compliance stabiliser modifies each sample
//! from the last measurement given to `measure`.

use nalgebra::{Isometry3, Vector2, Vector3};

use super::foot_geometry::{landing_near_obstacle, ObstacleBox};
use super::foot_rectangle::FootRectangle;
use super::footstep_plan::{Footstep, FootstepPlan, LandingShiftError, Phase, PlannedStep};
use super::frames::{pelvis_state, world_T_sole, write_frames_to};
use super::preview::{PreviewController, PreviewError, PreviewGains};
use super::sample::{GaitSample, Support};
use super::scenario_spec::{Problem, ScenarioSpec};
use super::scenario_validate::validate;
use super::stabiliser::{Measurement, Stabiliser};
use super::swing::{swing_state, FootState};
use super::weights::WeightSchedule;
use super::zmp_reference::zmp_reference_at;

/// A generator that cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum GaitError {
    /// The scenario does not validate.
    #[error("scenario {name:?} is invalid: {problems:?}")]
    InvalidSpec {
        name: String,
        problems: Vec<Problem>,
    },
    /// The preview gains cannot be computed.
    #[error("preview control: {0}")]
    Preview(#[from] PreviewError),
}

/// Walking pattern generator for one scenario.
#[derive(Clone, Debug)]
pub struct GaitGenerator {
    name: String,
    plan: FootstepPlan,
    preview: PreviewController,
    weights: WeightSchedule,
    rect: FootRectangle,
    obstacles: Vec<ObstacleBox>,
    clearance_m: f64,
    com_height_m: f64,
    pelvis_height_m: f64,
    pelvis_offset_m: Vector2<f64>,
    landing_modification: bool,
    landing_margin_m: f64,
    tick: u64,
    armed_step: Option<usize>,
    armed: bool,
    stabiliser: Stabiliser,
    /// The measurement for the next `step` (consumed by it: none until the next
    /// `measure`).
    measurement: Measurement,
}

fn standing_pose(f: &Footstep) -> Isometry3<f64> {
    world_T_sole(&FootState::standing(f))
}

impl GaitGenerator {
    /// Builds the plan, the preview gains (Riccati) and every buffer (setup code).
    pub fn new(spec: &ScenarioSpec) -> Result<Self, GaitError> {
        let problems = validate(spec);
        if !problems.is_empty() {
            return Err(GaitError::InvalidSpec {
                name: spec.name.clone(),
                problems,
            });
        }
        let plan = FootstepPlan::from_spec(spec);
        let dt = spec.timing.period_s;
        let n = (spec.preview.horizon_s / dt).round().max(1.0) as usize;
        let gains = PreviewGains::new(
            dt,
            spec.body.com_height_m,
            spec.preview.q,
            spec.preview.r,
            n,
        )?;
        let rect = spec.foot;
        let start = zmp_reference_at(&plan, &rect, 0);
        let mut preview = PreviewController::new(gains, start);
        preview.refill(|j| zmp_reference_at(&plan, &rect, j));
        Ok(GaitGenerator {
            name: spec.name.clone(),
            plan,
            preview,
            weights: WeightSchedule::from_spec(&spec.weights),
            rect,
            obstacles: spec.obstacles.iter().map(ObstacleBox::from_spec).collect(),
            clearance_m: spec.feet.clearance_m,
            com_height_m: spec.body.com_height_m,
            pelvis_height_m: spec.body.pelvis_height_m,
            pelvis_offset_m: Vector2::from(spec.body.pelvis_offset_from_com_m),
            landing_modification: spec.landing_modification,
            landing_margin_m: spec.landing_margin_m,
            tick: 0,
            armed_step: None,
            armed: false,
            stabiliser: Stabiliser::new(&spec.stabiliser, dt, spec.body.com_height_m),
            measurement: Measurement::default(),
        })
    }

    /// Writes the sample of the current tick into `out`, then advances one period.
    pub fn step(&mut self, out: &mut GaitSample) {
        let tick = self.tick;
        let dt = self.plan.period_s();
        let phase = self.plan.phase_at(tick);
        let completed = self.plan.completed_steps(&phase);
        let n_steps = self.plan.step_count();
        let ss_ticks = self.plan.ticks().single_support.max(1);
        let swing_s = ss_ticks as f64 * dt;

        let (swing, step_index) = match phase {
            Phase::Swing { step, elapsed } => (Some((step, elapsed)), step),
            Phase::Transfer { next, .. } => (None, next),
            Phase::InitialHold => (None, 0),
            Phase::FinalTransfer { .. } | Phase::FinalHold => (None, n_steps),
        };
        let swing_step = swing.and_then(|(k, e)| self.plan.footstep(k).map(|s| (k, e, *s)));

        // Landing modification is armed at lift-off, for the whole swing.
        match swing_step {
            Some((k, _, step)) if self.armed_step != Some(k) => {
                self.armed_step = Some(k);
                self.armed = self.landing_modification
                    && landing_near_obstacle(
                        &self.rect,
                        &step.pose,
                        &self.obstacles,
                        self.landing_margin_m,
                    );
            }
            Some(_) => {}
            None => self.armed = false,
        }

        let feet: [FootState; 2] = [0, 1].map(|leg| match swing_step {
            Some((k, elapsed, step)) if step.leg == leg => {
                let start = self.plan.swing_start_footstep(k).unwrap_or(step.pose);
                let s = elapsed as f64 / ss_ticks as f64;
                swing_state(&start, &step.pose, self.clearance_m, s, swing_s)
            }
            _ => FootState::standing(&self.plan.latest_footstep(leg, completed)),
        });

        let (com, com_vel, com_acc) = self.preview.com();
        let pelvis = pelvis_state(
            &com,
            &com_vel,
            &feet,
            &self.pelvis_offset_m,
            self.pelvis_height_m,
        );
        write_frames_to(&pelvis, &feet, out);

        out.time_s = tick as f64 * dt;
        out.tick = tick;
        out.step_index = step_index;
        out.swing_leg = swing_step.map(|(_, _, s)| s.leg);
        out.support = match out.swing_leg {
            Some(0) => Support::Right,
            Some(_) => Support::Left,
            None => Support::Double,
        };
        out.swing_progress = swing_step.map_or(0.0, |(_, e, _)| e as f64 / ss_ticks as f64);
        self.weights.write_to(
            swing_step.map(|(_, e, s)| (s.leg, e as f64 * dt, swing_s)),
            &mut out.w_e,
        );

        let last = self.plan.footsteps().last().map(|s| s.pose);
        let support_foot = match phase {
            Phase::Swing { step: k, .. } | Phase::Transfer { next: k, .. } => {
                self.plan.support_footstep(k)
            }
            Phase::InitialHold => self.plan.support_footstep(0),
            Phase::FinalTransfer { .. } | Phase::FinalHold => last,
        };
        out.world_T_support_sole =
            support_foot.map_or_else(Isometry3::identity, |f| standing_pose(&f));
        out.landing_target_world_m = self
            .plan
            .footstep(step_index)
            .map(|s| s.pose)
            .or(last)
            .map_or_else(Vector2::zeros, |f| f.position_m);
        out.landing_modification_armed = self.armed;

        out.com_world_m = Vector3::new(com.x, com.y, self.com_height_m);
        out.com_velocity_world_m_s = Vector3::new(com_vel.x, com_vel.y, 0.0);
        out.com_acceleration_world_m_s2 = Vector3::new(com_acc.x, com_acc.y, 0.0);
        out.zmp_ref_world_m = self.preview.current_reference_m();
        out.zmp_world_m = self.preview.zmp_m();
        // The stabiliser modifies the planned sample of this tick; the plan and
        // the preview never see it (the CoM offset is not fed back into them).
        self.stabiliser.step(&self.measurement, out);
        self.measurement = Measurement::default();

        let far = tick + 1 + self.preview.horizon_samples() as u64;
        let far_ref = zmp_reference_at(&self.plan, &self.rect, far);
        self.preview.advance(&far_ref);
        self.tick = tick + 1;
    }

    /// The sensors' measurement for the next `step` (the stabiliser's input); a
    /// step without one runs the stabiliser on no measurement. Hot path.
    pub fn measure(&mut self, m: &Measurement) {
        self.measurement = *m;
    }

    /// The stabiliser (its report of the last step).
    pub fn stabiliser(&self) -> &Stabiliser {
        &self.stabiliser
    }

    /// Moves step `step_index` and every later step by `shift_m` (world xy) and
    /// re-plans the CoM; refused for steps that have landed. Hot path.
    pub fn apply_landing_update(
        &mut self,
        step_index: usize,
        shift_m: &Vector2<f64>,
    ) -> Result<(), LandingShiftError> {
        let first_open = match self.plan.phase_at(self.tick) {
            Phase::InitialHold => 0,
            Phase::Transfer { next, .. } => next,
            Phase::Swing { step, .. } => step,
            Phase::FinalTransfer { .. } | Phase::FinalHold => self.plan.step_count(),
        };
        if step_index >= self.plan.step_count() {
            return Err(LandingShiftError::UnknownStep);
        }
        if step_index < first_open {
            return Err(LandingShiftError::AlreadyLanded);
        }
        self.plan.apply_landing_shift(step_index, shift_m)?;
        let (plan, rect, tick) = (&self.plan, &self.rect, self.tick);
        self.preview
            .refill(|j| zmp_reference_at(plan, rect, tick + j));
        Ok(())
    }

    /// Sets the landing target of `step_index` to `target_m` (world xy), shifting every
    /// later step by the same amount (the absolute form of eq 31's D_k).
    pub fn set_landing_target(
        &mut self,
        step_index: usize,
        target_m: &Vector2<f64>,
    ) -> Result<(), LandingShiftError> {
        let current = self
            .plan
            .footstep(step_index)
            .ok_or(LandingShiftError::UnknownStep)?
            .pose
            .position_m;
        self.apply_landing_update(step_index, &(target_m - current))
    }

    /// True once every tick of the run (0..=end) has been produced.
    pub fn finished(&self) -> bool {
        self.tick > self.plan.end_tick()
    }

    /// Length of the run (s): the time of its last tick.
    pub fn duration_s(&self) -> f64 {
        self.plan.end_tick() as f64 * self.plan.period_s()
    }

    /// Period (s).
    pub fn period_s(&self) -> f64 {
        self.plan.period_s()
    }

    /// Index of the next tick `step` will produce.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Scenario name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Current footsteps (after landing shifts).
    pub fn footsteps(&self) -> &[PlannedStep] {
        self.plan.footsteps()
    }

    /// Footsteps as planned in the scenario file.
    pub fn planned_footsteps(&self) -> &[PlannedStep] {
        self.plan.planned_footsteps()
    }

    /// Initial foot of `leg` (0 = left, 1 = right).
    pub fn initial_footstep(&self, leg: usize) -> Footstep {
        self.plan.initial(leg)
    }

    /// The whole plan (timeline queries).
    pub fn plan(&self) -> &FootstepPlan {
        &self.plan
    }

    /// Obstacles of the scenario, world frame.
    pub fn obstacles(&self) -> &[ObstacleBox] {
        &self.obstacles
    }

    /// Preview-control gains.
    pub fn preview_gains(&self) -> &PreviewGains {
        self.preview.gains()
    }
}
