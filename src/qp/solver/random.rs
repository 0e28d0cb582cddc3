//! Seeded random QPs shaped like the controller's, for tests and benches.
//!
//! Not used by the tick. A sequence drifts slowly from tick to tick (so the warm
//! start is exercised) and jumps now and then (new targets, pairs entering or
//! leaving the influence distance, a fresh problem):
//! - n variables (12 for the controller's COMAN-sized QPs; any 1..=16), the
//!   first half one leg's, the rest the other's; the capacity's padding zero;
//! - P = AᵀA + εI with A 24 × n (weighted task Jacobians), ε log-uniform in
//!   [1e-6, 1e-2] (the Tikhonov term), g = −Aᵀb;
//! - rows are velocity dampers `C_i x ≥ −(d − d_s)/(d_i − d_s)` with a distance
//!   d per row; a row whose d is beyond d_i is disabled; half the rows involve
//!   one leg only (n/2 nonzero coefficients);
//! - bounds lb < 0 < ub mostly, sometimes a pinned joint (lb = ub) or a joint
//!   pushed back into its limits (0 < lb ≤ ub);
//! - every right-hand side is clipped so that the box-clamped origin is
//!   feasible: the problems are always feasible.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use rand::{RngExt, SeedableRng};
use rand_xorshift::XorShiftRng;

use super::problem::{QpProblem, VarMatrix, VarVector, MAX_VARS};

/// Rows of the task matrix A in P = AᵀA + εI.
pub const TASK_ROWS: usize = 24;

/// The task matrix over the variable capacity (columns n.. zero).
type TaskMatrix = SMatrix<f64, TASK_ROWS, MAX_VARS>;

/// εI over the first `n` variables (zero padding).
fn tikhonov(n: usize, epsilon: f64) -> VarMatrix {
    VarMatrix::from_fn(|i, j| if i == j && j < n { epsilon } else { 0.0 })
}

/// Whether variable `j` of `n` belongs to `leg` (the first half is leg 0's).
fn on_leg(j: usize, n: usize, leg: usize) -> bool {
    (j < n / 2) == (leg == 0)
}

/// Security distance d_s (m) of the generated dampers.
const D_S_M: f64 = 0.010;
/// Influence distance d_i (m) of the generated dampers.
const D_I_M: f64 = 0.050;

/// Seeded draws for test problems: the crate's one generator (rand's xorshift,
/// `sim::rng::SeededRng`, named here directly because `qp` imports nothing else
/// from the crate), with the few distributions the tests use.
#[derive(Clone, Debug)]
pub struct TestRng(XorShiftRng);

impl TestRng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(XorShiftRng::seed_from_u64(seed))
    }

    /// Next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0.random()
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.0.random::<f64>()
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform(f64::MIN_POSITIVE, 1.0);
        let u2 = self.uniform(0.0, 1.0);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.0.random_bool(p.clamp(0.0, 1.0))
    }

    /// Uniform integer in `lo..=hi`.
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        self.0.random_range(lo..=hi)
    }
}

/// A random feasible QP over `n_vars` variables from `seed`: P = AᵀA + εI (A 24
/// × n dense, ε in [1e-6, 1e-1]), dense rows tight or slack at a point x0 in the
/// box, each row left disabled with probability `disabled`.
pub fn feasible_problem(seed: u64, n_vars: usize, n_rows: usize, disabled: f64) -> QpProblem {
    let mut rng = TestRng::new(seed);
    let mut problem = QpProblem::new(n_vars, n_rows);
    let n = problem.n_vars();
    let draw = |j: usize, scale: f64, rng: &mut TestRng| {
        if j < n {
            scale * rng.normal()
        } else {
            0.0
        }
    };
    let a = TaskMatrix::from_fn(|_, j| draw(j, 1.0, &mut rng));
    problem.hessian = a.transpose() * a + tikhonov(n, 10f64.powf(rng.uniform(-6.0, -1.0)));
    problem.gradient = VarVector::from_fn(|j, _| draw(j, 3.0, &mut rng));
    let box_side = |j: usize, sign: f64, rng: &mut TestRng| {
        if j < n {
            sign * rng.uniform(0.1, 2.0)
        } else {
            0.0
        }
    };
    problem.lower = VarVector::from_fn(|j, _| box_side(j, -1.0, &mut rng));
    problem.upper = VarVector::from_fn(|j, _| box_side(j, 1.0, &mut rng));
    let x0 = VarVector::from_fn(|j, _| {
        if j < n {
            rng.uniform(problem.lower[j], problem.upper[j])
        } else {
            0.0
        }
    });
    for i in 0..n_rows {
        if rng.chance(disabled) {
            continue; // stays disabled
        }
        let mut cx = 0.0;
        for j in 0..n {
            let v = rng.normal();
            problem.rows[(i, j)] = v;
            cx += v * x0[j];
        }
        problem.rows_rhs[i] = cx
            - if rng.chance(0.3) {
                0.0
            } else {
                rng.uniform(0.0, 1.0)
            };
    }
    problem
}

/// A drifting sequence of random QPs with a fixed row count.
#[derive(Clone, Debug)]
pub struct RandomQpSequence {
    rng: TestRng,
    /// Variables n in use.
    n_vars: usize,
    task: TaskMatrix,
    target: SVector<f64, TASK_ROWS>,
    tikhonov: f64,
    rows: DMatrix<f64>,
    distance_m: DVector<f64>,
    lower: VarVector,
    upper: VarVector,
    /// Probability per step of a jump (new target, rows re-drawn, or a fresh problem).
    pub jump_probability: f64,
}

impl RandomQpSequence {
    /// A sequence of problems over `n_vars` variables (clamped to 1..=16) with
    /// `n_rows` rows from `seed`.
    pub fn new(seed: u64, n_vars: usize, n_rows: usize) -> Self {
        let mut sequence = Self {
            rng: TestRng::new(seed),
            n_vars: n_vars.clamp(1, MAX_VARS),
            task: SMatrix::zeros(),
            target: SVector::zeros(),
            tikhonov: 1e-3,
            rows: DMatrix::zeros(n_rows, MAX_VARS),
            distance_m: DVector::zeros(n_rows),
            lower: VarVector::zeros(),
            upper: VarVector::zeros(),
            jump_probability: 0.02,
        };
        sequence.reset();
        sequence
    }

    /// Number of variables.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.distance_m.len()
    }

    /// Draws a fresh problem.
    pub fn reset(&mut self) {
        let (rng, n) = (&mut self.rng, self.n_vars);
        self.task = SMatrix::from_fn(|_, j| if j < n { 0.3 * rng.normal() } else { 0.0 });
        self.target = SVector::from_fn(|_, _| 0.5 * rng.normal());
        self.tikhonov = 10f64.powf(rng.uniform(-6.0, -2.0));
        for i in 0..self.n_rows() {
            self.redraw_row(i);
        }
        for j in 0..n {
            self.redraw_bounds(j);
        }
    }

    fn redraw_row(&mut self, i: usize) {
        let one_leg = self.rng.chance(0.5);
        let leg = self.rng.range(0, 1);
        for j in 0..self.n_vars {
            let used = !one_leg || on_leg(j, self.n_vars, leg);
            self.rows[(i, j)] = if used { 0.3 * self.rng.normal() } else { 0.0 };
        }
        self.distance_m[i] = self.rng.uniform(0.0, 1.4 * D_I_M);
    }

    fn redraw_bounds(&mut self, j: usize) {
        let kind = self.rng.uniform(0.0, 1.0);
        if kind < 0.02 {
            let v = self.rng.uniform(-0.5, 0.5);
            (self.lower[j], self.upper[j]) = (v, v);
        } else if kind < 0.07 {
            self.lower[j] = self.rng.uniform(0.0, 0.5);
            self.upper[j] = self.lower[j] + self.rng.uniform(0.0, 2.0);
        } else {
            self.lower[j] = -self.rng.uniform(0.05, 4.0);
            self.upper[j] = self.rng.uniform(0.05, 4.0);
        }
    }

    /// Moves to the next problem: a small drift, or with `jump_probability` a jump.
    pub fn step(&mut self) {
        if self.rng.chance(self.jump_probability) {
            match self.rng.range(0, 3) {
                0 => {
                    let rng = &mut self.rng;
                    self.target = SVector::from_fn(|_, _| 0.5 * rng.normal());
                }
                1 => {
                    let i = self.rng.range(0, self.n_rows().saturating_sub(1));
                    if i < self.n_rows() {
                        self.redraw_row(i);
                    }
                }
                2 => {
                    let j = self.rng.range(0, self.n_vars - 1);
                    self.redraw_bounds(j);
                }
                _ => self.reset(),
            }
            return;
        }
        let rng = &mut self.rng;
        self.task.apply(|v| *v += 0.002 * rng.normal());
        self.target.apply(|v| *v += 0.01 * rng.normal());
        for v in self.rows.iter_mut() {
            if *v != 0.0 {
                *v += 0.002 * rng.normal();
            }
        }
        self.distance_m
            .apply(|d| *d = (*d + 0.0005 * rng.normal()).clamp(-0.005, 1.4 * D_I_M));
        for j in 0..self.n_vars {
            if self.lower[j] < self.upper[j] {
                self.lower[j] += 0.005 * rng.normal();
                self.upper[j] += 0.005 * rng.normal();
                if self.lower[j] > self.upper[j] {
                    std::mem::swap(&mut self.lower[j], &mut self.upper[j]);
                }
            }
        }
    }

    /// Writes the current problem into `problem` (same variable and row count) in
    /// place.
    pub fn fill(&self, problem: &mut QpProblem) {
        let hessian: VarMatrix =
            self.task.transpose() * self.task + tikhonov(self.n_vars, self.tikhonov);
        problem.hessian = hessian;
        problem.gradient = -(self.task.transpose() * self.target);
        problem.lower = self.lower;
        problem.upper = self.upper;
        let origin = VarVector::from_fn(|j, _| 0.0_f64.clamp(self.lower[j], self.upper[j]));
        for i in 0..self.n_rows().min(problem.n_rows()) {
            let d = self.distance_m[i];
            if d >= D_I_M {
                problem.disable_row(i);
                continue;
            }
            let mut at_origin = 0.0;
            for j in 0..self.n_vars {
                problem.rows[(i, j)] = self.rows[(i, j)];
                at_origin += self.rows[(i, j)] * origin[j];
            }
            let damper = -(d - D_S_M) / (D_I_M - D_S_M);
            problem.rows_rhs[i] = damper.min(at_origin);
        }
    }
}

/// Fills `problem` (≥ 16 rows for a degenerate vertex) with a QP whose optimum
/// x0 lies on `tight` > n rows at once (more than the n variables: a
/// degenerate vertex, multipliers not unique), some of them with zero
/// multiplier (weakly active); the rest of the rows are slack or disabled.
/// g = −P x0 + Cᵀλ with λ ≥ 0 on the tight rows makes x0 the optimum.
pub fn degenerate_problem(rng: &mut TestRng, problem: &mut QpProblem) {
    let (m, n) = (problem.n_rows(), problem.n_vars());
    let task = TaskMatrix::from_fn(|_, j| if j < n { 0.3 * rng.normal() } else { 0.0 });
    let hessian: VarMatrix =
        task.transpose() * task + tikhonov(n, 10f64.powf(rng.uniform(-6.0, -2.0)));
    problem.hessian = hessian;
    for j in 0..n {
        problem.lower[j] = -rng.uniform(0.5, 4.0);
        problem.upper[j] = rng.uniform(0.5, 4.0);
    }
    let x0 = VarVector::from_fn(|j, _| {
        if j < n {
            0.5 * rng.uniform(problem.lower[j], problem.upper[j])
        } else {
            0.0
        }
    });
    let tight = rng.range((n + 1).min(m), m.min(2 * n));
    let mut gradient = -(hessian * x0);
    for i in 0..m {
        if i >= tight && rng.chance(0.3) {
            problem.disable_row(i);
            continue;
        }
        let one_leg = rng.chance(0.5);
        let leg = rng.range(0, 1);
        let mut cx = 0.0;
        for j in 0..n {
            let used = !one_leg || on_leg(j, n, leg);
            let v = if used { 0.3 * rng.normal() } else { 0.0 };
            problem.rows[(i, j)] = v;
            cx += v * x0[j];
        }
        if i < tight {
            problem.rows_rhs[i] = cx;
            // A third of the tight rows are weakly active (λ = 0).
            let lambda = if rng.chance(0.33) {
                0.0
            } else {
                rng.uniform(0.01, 2.0)
            };
            for j in 0..n {
                gradient[j] += lambda * problem.rows[(i, j)];
            }
        } else {
            problem.rows_rhs[i] = cx - rng.uniform(0.01, 1.0);
        }
    }
    problem.gradient = gradient;
}

/// Fills `problem` (≥ 2 rows) with an infeasible QP shaped like the
/// controller's, one of three kinds: two rows that contradict each other
/// (C x ≥ c₁ and −C x ≥ c₂ with c₁ + c₂ > 0), a damper inside d_s asking for a
/// separation speed beyond what the joint bounds allow, or a row that no point
/// of the box satisfies. The other rows are random dampers, kept feasible at
/// the box-clamped origin as in [`RandomQpSequence`].
pub fn infeasible_problem(rng: &mut TestRng, problem: &mut QpProblem) {
    let (m, n) = (problem.n_rows(), problem.n_vars());
    let sequence = RandomQpSequence::new(rng.next_u64(), n, m);
    sequence.fill(problem);
    if m < 2 {
        return;
    }
    let a = rng.range(0, m - 1);
    let b = (a + 1 + rng.range(0, m - 2)) % m;
    let row = VarVector::from_fn(|j, _| if j < n { 0.3 * rng.normal() } else { 0.0 });
    // The largest value C x can reach over the box.
    let reach: f64 = (0..n)
        .map(|j| (row[j] * problem.upper[j]).max(row[j] * problem.lower[j]))
        .sum();
    match rng.range(0, 2) {
        0 => {
            let c1 = rng.uniform(-0.5, 0.5);
            let c2 = -c1 + rng.uniform(0.01, 0.5);
            for j in 0..n {
                problem.rows[(a, j)] = row[j];
                problem.rows[(b, j)] = -row[j];
            }
            problem.rows_rhs[a] = c1;
            problem.rows_rhs[b] = c2;
        }
        1 => {
            // Slow joints: the damper's demand (d < d_s) is out of reach.
            for j in 0..n {
                let limit = rng.uniform(0.001, 0.05);
                (problem.lower[j], problem.upper[j]) = (-limit, limit);
            }
            let reach: f64 = (0..n).map(|j| row[j].abs() * problem.upper[j]).sum();
            for j in 0..n {
                problem.rows[(a, j)] = row[j];
            }
            problem.rows_rhs[a] = reach + rng.uniform(0.01, 0.3);
            // Keep the other rows satisfiable at the origin of the new box.
            for i in (0..m).filter(|i| *i != a) {
                problem.rows_rhs[i] = problem.rows_rhs[i].min(0.0);
            }
        }
        _ => {
            for j in 0..n {
                problem.rows[(a, j)] = row[j];
            }
            problem.rows_rhs[a] = reach + rng.uniform(1e-3, 1.0);
        }
    }
}
