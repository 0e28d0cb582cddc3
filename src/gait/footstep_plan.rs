//! The footstep plan: world footsteps (ankle-axis x, y and yaw), the phase timeline in
//! ticks, and landing shifts (paper eq 31).
//!
//! Timeline, in whole periods: an opening hold (double support), then per step a
//! double-support transfer (the ZMP moves onto the next support foot) and a swing;
//! after the last step a final transfer (the ZMP moves between the feet) and a
//! closing hold. Legs alternate. Queries are allocation-free and panic-free; only
//! `from_spec` allocates.

use nalgebra::Vector2;

use super::scenario_spec::ScenarioSpec;

/// A foot placement on the ground: ankle axis position and heading, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footstep {
    /// Ankle-axis (and sole-frame) position on the ground, world xy (m).
    pub position_m: Vector2<f64>,
    /// Heading about world z (rad).
    pub yaw_rad: f64,
}

/// One step: which leg moves, where it lands, and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedStep {
    /// Swing leg (0 = left, 1 = right).
    pub leg: usize,
    /// Landing footstep.
    pub pose: Footstep,
    /// First swing tick (lift-off).
    pub lift_tick: u64,
    /// Touchdown tick: the first double-support tick after the swing.
    pub land_tick: u64,
}

/// Phase durations in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlanTicks {
    /// Opening hold.
    pub hold: u64,
    /// Double-support transfer before each step and after the last one.
    pub double_support: u64,
    /// Swing.
    pub single_support: u64,
    /// Closing hold.
    pub final_hold: u64,
}

/// Where the timeline is at a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Opening hold, ZMP between the initial feet.
    InitialHold,
    /// Double support before step `next`; `elapsed` ticks into the transfer.
    Transfer { next: usize, elapsed: u64 },
    /// Swing of step `step`; `elapsed` ticks after lift-off.
    Swing { step: usize, elapsed: u64 },
    /// Double support after the last step; `elapsed` ticks into the final transfer.
    FinalTransfer { elapsed: u64 },
    /// Closing hold (and everything after the end).
    FinalHold,
}

/// Footsteps and timeline of one scenario; the current plan and the original one.
#[derive(Clone, Debug)]
pub struct FootstepPlan {
    initial: [Footstep; 2],
    planned: Vec<PlannedStep>,
    current: Vec<PlannedStep>,
    ticks: PlanTicks,
    period_s: f64,
}

/// A landing shift that cannot be applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LandingShiftError {
    /// The step index is past the end of the plan.
    #[error("no step with this index")]
    UnknownStep,
    /// The step has already landed (or is not the current or a later step).
    #[error("the step has already landed")]
    AlreadyLanded,
    /// The shift is NaN or infinite.
    #[error("the shift is not finite")]
    NotFinite,
}

fn ticks_of(duration_s: f64, period_s: f64) -> u64 {
    // Validated: finite, positive, a whole number of periods.
    (duration_s / period_s).round().max(1.0) as u64
}

impl FootstepPlan {
    /// Builds the plan from a validated scenario (setup code).
    pub fn from_spec(spec: &ScenarioSpec) -> Self {
        let t = &spec.timing;
        let ticks = PlanTicks {
            hold: ticks_of(t.initial_hold_s, t.period_s),
            double_support: ticks_of(t.double_support_s, t.period_s),
            single_support: ticks_of(t.single_support_s, t.period_s),
            final_hold: ticks_of(t.final_hold_s, t.period_s),
        };
        let half = 0.5 * spec.feet.initial_spacing_m;
        let side = |leg: usize| if leg == 0 { 1.0 } else { -1.0 };
        let initial = [0, 1].map(|leg| Footstep {
            position_m: Vector2::new(0.0, side(leg) * half),
            yaw_rad: 0.0,
        });
        let first = spec.feet.first_swing_leg.index();
        let mut x_m = 0.0;
        let mut offsets: Vec<(f64, f64)> = spec
            .footsteps
            .steps
            .iter()
            .map(|s| (s.length_m, s.inward_m))
            .collect();
        if spec.footsteps.closing_step {
            offsets.push((0.0, 0.0));
        }
        let cycle = ticks.double_support + ticks.single_support;
        let steps: Vec<PlannedStep> = offsets
            .iter()
            .enumerate()
            .map(|(k, &(length_m, inward_m))| {
                let leg = (first + k) % 2;
                x_m += length_m;
                let lift_tick = ticks.hold + ticks.double_support + k as u64 * cycle;
                PlannedStep {
                    leg,
                    pose: Footstep {
                        position_m: Vector2::new(x_m, side(leg) * (half - inward_m)),
                        yaw_rad: 0.0,
                    },
                    lift_tick,
                    land_tick: lift_tick + ticks.single_support,
                }
            })
            .collect();
        FootstepPlan {
            initial,
            planned: steps.clone(),
            current: steps,
            ticks,
            period_s: t.period_s,
        }
    }

    /// Number of steps, the closing step included.
    pub fn step_count(&self) -> usize {
        self.current.len()
    }

    /// Phase durations in ticks.
    pub fn ticks(&self) -> PlanTicks {
        self.ticks
    }

    /// Period (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Last tick of the run (end of the closing hold).
    pub fn end_tick(&self) -> u64 {
        let t = &self.ticks;
        t.hold
            + self.current.len() as u64 * (t.double_support + t.single_support)
            + t.double_support
            + t.final_hold
    }

    /// Initial foot of `leg` (world).
    pub fn initial(&self, leg: usize) -> Footstep {
        let [left, right] = self.initial;
        if leg == 0 {
            left
        } else {
            right
        }
    }

    /// Current (possibly shifted) step `k`.
    pub fn footstep(&self, k: usize) -> Option<&PlannedStep> {
        self.current.get(k)
    }

    /// All current steps.
    pub fn footsteps(&self) -> &[PlannedStep] {
        &self.current
    }

    /// The original steps from the scenario, never shifted.
    pub fn planned_footsteps(&self) -> &[PlannedStep] {
        &self.planned
    }

    /// Stance foot while step `k` swings (footstep k − 1, or the other initial foot).
    pub fn support_footstep(&self, k: usize) -> Option<Footstep> {
        let step = self.current.get(k)?;
        match k.checked_sub(1) {
            Some(j) => self.current.get(j).map(|s| s.pose),
            None => Some(self.initial(1 - step.leg)),
        }
    }

    /// Where step `k`'s swing starts (that leg's previous footstep).
    pub fn swing_start_footstep(&self, k: usize) -> Option<Footstep> {
        let step = self.current.get(k)?;
        match k.checked_sub(2) {
            Some(j) => self.current.get(j).map(|s| s.pose),
            None => Some(self.initial(step.leg)),
        }
    }

    /// Latest footstep of `leg` once the first `completed` steps have landed.
    pub fn latest_footstep(&self, leg: usize, completed: usize) -> Footstep {
        let mine = |j: usize| self.current.get(j).filter(|s| s.leg == leg).map(|s| s.pose);
        let last = completed.min(self.current.len());
        last.checked_sub(1)
            .and_then(mine)
            .or_else(|| last.checked_sub(2).and_then(mine))
            .unwrap_or(self.initial(leg))
    }

    /// Phase at `tick`.
    pub fn phase_at(&self, tick: u64) -> Phase {
        let t = &self.ticks;
        let Some(r) = tick.checked_sub(t.hold) else {
            return Phase::InitialHold;
        };
        let cycle = (t.double_support + t.single_support).max(1);
        let k = r / cycle;
        if k < self.current.len() as u64 {
            let w = r % cycle;
            return if w < t.double_support {
                Phase::Transfer {
                    next: k as usize,
                    elapsed: w,
                }
            } else {
                Phase::Swing {
                    step: k as usize,
                    elapsed: w - t.double_support,
                }
            };
        }
        let r2 = r - self.current.len() as u64 * cycle;
        if r2 < t.double_support {
            Phase::FinalTransfer { elapsed: r2 }
        } else {
            Phase::FinalHold
        }
    }

    /// Steps landed at `phase`.
    pub fn completed_steps(&self, phase: &Phase) -> usize {
        match *phase {
            Phase::InitialHold => 0,
            Phase::Transfer { next, .. } => next,
            Phase::Swing { step, .. } => step,
            Phase::FinalTransfer { .. } | Phase::FinalHold => self.current.len(),
        }
    }

    /// Moves step `k` and every later step by `shift_m` (world xy); landing
    /// modification, paper eq 31. The timeline is unchanged.
    pub fn apply_landing_shift(
        &mut self,
        k: usize,
        shift_m: &Vector2<f64>,
    ) -> Result<(), LandingShiftError> {
        if !(shift_m.x.is_finite() && shift_m.y.is_finite()) {
            return Err(LandingShiftError::NotFinite);
        }
        let later = self
            .current
            .get_mut(k..)
            .ok_or(LandingShiftError::UnknownStep)?;
        if later.is_empty() {
            return Err(LandingShiftError::UnknownStep);
        }
        for s in later {
            s.pose.position_m += shift_m;
        }
        Ok(())
    }
}
