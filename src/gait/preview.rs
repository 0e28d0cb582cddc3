//! ZMP preview control of the cart-table model (Kajita et al. 2003, integral-action
//! form of Katayama et al. 1985), one instance for both horizontal axes.
//!
//! State per axis `[c, ċ, c̈]`, input the jerk, output the ZMP `p = c − z_c c̈ / g`.
//! The gains come from the discrete algebraic Riccati equation of the augmented system
//! `[e; Δx]`, iterated once at start-up; the control law is
//! `u_k = −G_i Σ e − G_x x_k − Σ_{j=1..N} G_p(j) p_ref(k + j)`. The future references
//! live in a ring buffer sized at start-up; `advance` never allocates or panics.

use nalgebra::{Matrix3, Matrix4, RowVector3, RowVector4, Vector2, Vector3, Vector4};

/// Standard gravity (m/s²) for the cart-table model.
pub const GRAVITY_M_S2: f64 = 9.81;

/// Preview gains that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreviewError {
    /// A parameter is not finite or not positive.
    #[error("preview parameter {name} = {value} must be finite and > 0")]
    BadParameter { name: &'static str, value: f64 },
    /// The Riccati iteration did not converge.
    #[error("Riccati iteration did not converge in {iterations} iterations (relative change {change:e})")]
    NotConverged { iterations: usize, change: f64 },
}

/// Discrete cart-table model and its preview-control gains.
#[derive(Clone, Debug)]
pub struct PreviewGains {
    /// State transition over one period.
    pub a: Matrix3<f64>,
    /// Jerk input vector.
    pub b: Vector3<f64>,
    /// ZMP output row `[1, 0, −z_c/g]`.
    pub c: RowVector3<f64>,
    /// Integral gain G_i on the summed ZMP error (m/s³ per m).
    pub g_i: f64,
    /// State feedback gain G_x.
    pub g_x: RowVector3<f64>,
    /// Preview gains G_p(j), j = 1..N (index j − 1).
    pub g_p: Vec<f64>,
    /// Riccati solution of the augmented system.
    pub p: Matrix4<f64>,
    /// Riccati iterations used.
    pub iterations: usize,
}

fn check(name: &'static str, value: f64) -> Result<(), PreviewError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PreviewError::BadParameter { name, value })
    }
}

/// Augmented system of the incremental state `[e; Δx]` (Katayama et al. 1985):
/// `Ã = [1, CA; 0, A]`, `B̃ = [CB; B]`.
fn augmented(
    a: &Matrix3<f64>,
    b: &Vector3<f64>,
    c: &RowVector3<f64>,
) -> (Matrix4<f64>, Vector4<f64>) {
    let ca = c * a;
    let cb = c.dot(&b.transpose());
    #[rustfmt::skip]
    let at = Matrix4::new(
        1.0, ca.x, ca.y, ca.z,
        0.0, a.m11, a.m12, a.m13,
        0.0, a.m21, a.m22, a.m23,
        0.0, a.m31, a.m32, a.m33,
    );
    (at, Vector4::new(cb, b.x, b.y, b.z))
}

impl PreviewGains {
    /// Gains for period `dt_s`, CoM height `z_c_m`, weights `q` (ZMP error) and `r`
    /// (jerk increment), preview length `n` samples (setup code).
    pub fn new(dt_s: f64, z_c_m: f64, q: f64, r: f64, n: usize) -> Result<Self, PreviewError> {
        check("period_s", dt_s)?;
        check("com_height_m", z_c_m)?;
        check("q", q)?;
        check("r", r)?;
        check("samples", n as f64)?;
        let dt = dt_s;
        let a = Matrix3::new(1.0, dt, 0.5 * dt * dt, 0.0, 1.0, dt, 0.0, 0.0, 1.0);
        let b = Vector3::new(dt * dt * dt / 6.0, 0.5 * dt * dt, dt);
        let c = RowVector3::new(1.0, 0.0, -z_c_m / GRAVITY_M_S2);
        let (at, bt) = augmented(&a, &b, &c);
        let qt = Matrix4::from_diagonal(&Vector4::new(q, 0.0, 0.0, 0.0));

        let mut p = qt;
        let mut iterations = 0;
        let mut change = f64::INFINITY;
        const MAX_ITER: usize = 100_000;
        while iterations < MAX_ITER {
            let pb = p * bt;
            let s = r + bt.dot(&pb);
            let pa = p * at;
            let k = (bt.transpose() * pa) / s;
            let next = qt + at.transpose() * pa - (at.transpose() * pb) * k;
            let next = 0.5 * (next + next.transpose());
            change = (next - p).norm() / next.norm().max(f64::MIN_POSITIVE);
            p = next;
            iterations += 1;
            if !change.is_finite() {
                break;
            }
            if change < 1e-15 {
                break;
            }
        }
        if !(change.is_finite() && change < 1e-12) {
            return Err(PreviewError::NotConverged { iterations, change });
        }
        let s = r + bt.dot(&(p * bt));
        let k: RowVector4<f64> = (bt.transpose() * p * at) / s;
        let g_i = k.x;
        let g_x = RowVector3::new(k.y, k.z, k.w);
        let ac = at - bt * k;
        let mut x = -(ac.transpose() * p * Vector4::new(1.0, 0.0, 0.0, 0.0));
        let mut g_p = Vec::with_capacity(n);
        g_p.push(-g_i);
        for _ in 1..n {
            g_p.push(bt.dot(&x) / s);
            x = ac.transpose() * x;
        }
        Ok(PreviewGains {
            a,
            b,
            c,
            g_i,
            g_x,
            g_p,
            p,
            iterations,
        })
    }

    /// Residual of the Riccati equation, ‖P − (Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA)‖ / ‖P‖,
    /// for the weights the gains were built with.
    pub fn riccati_residual(&self, q: f64, r: f64) -> f64 {
        let (at, bt) = self.augmented();
        let qt = Matrix4::from_diagonal(&Vector4::new(q, 0.0, 0.0, 0.0));
        let p = self.p;
        let s = r + bt.dot(&(p * bt));
        let rhs =
            qt + at.transpose() * p * at - at.transpose() * p * bt * (bt.transpose() * p * at) / s;
        (p - rhs).norm() / p.norm()
    }

    /// The augmented pair (Ã, B̃).
    pub fn augmented(&self) -> (Matrix4<f64>, Vector4<f64>) {
        augmented(&self.a, &self.b, &self.c)
    }

    /// Closed-loop matrix Ã − B̃ [G_i G_x].
    pub fn closed_loop(&self) -> Matrix4<f64> {
        let (at, bt) = self.augmented();
        let k = RowVector4::new(self.g_i, self.g_x.x, self.g_x.y, self.g_x.z);
        at - bt * k
    }
}

/// The running preview controller for x and y: cart state, error integral and the
/// ring of future ZMP references.
#[derive(Clone, Debug)]
pub struct PreviewController {
    gains: PreviewGains,
    /// Cart state `[c, ċ, c̈]` of the x and y axes (m, m/s, m/s²).
    state: [Vector3<f64>; 2],
    error_sum_m: Vector2<f64>,
    current_ref_m: Vector2<f64>,
    /// p_ref(k + j) for j = 1..N at `(head + j − 1) mod N`.
    ring: Vec<Vector2<f64>>,
    head: usize,
}

impl PreviewController {
    /// A controller at rest with the CoM at `com_xy_m` on a constant reference there
    /// (setup code; sizes the ring).
    pub fn new(gains: PreviewGains, com_xy_m: Vector2<f64>) -> Self {
        let n = gains.g_p.len();
        let state = [
            Vector3::new(com_xy_m.x, 0.0, 0.0),
            Vector3::new(com_xy_m.y, 0.0, 0.0),
        ];
        // The truncated preview leaves G_x[0] + Σ G_p ≠ 0; start the integral where
        // the jerk at rest on a constant reference at `com_xy_m` is exactly zero.
        let tail = gains.g_x.x + gains.g_p.iter().sum::<f64>();
        PreviewController {
            error_sum_m: if gains.g_i != 0.0 {
                -com_xy_m * (tail / gains.g_i)
            } else {
                Vector2::zeros()
            },
            gains,
            state,
            current_ref_m: com_xy_m,
            ring: vec![com_xy_m; n],
            head: 0,
        }
    }

    /// Preview samples N.
    pub fn horizon_samples(&self) -> usize {
        self.ring.len()
    }

    /// The gains.
    pub fn gains(&self) -> &PreviewGains {
        &self.gains
    }

    /// CoM position, velocity, acceleration (world xy).
    pub fn com(&self) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let [x, y] = &self.state;
        (
            Vector2::new(x.x, y.x),
            Vector2::new(x.y, y.y),
            Vector2::new(x.z, y.z),
        )
    }

    /// ZMP of the current cart state, `c − z_c c̈ / g` (world xy, m).
    pub fn zmp_m(&self) -> Vector2<f64> {
        let [x, y] = &self.state;
        Vector2::new(
            self.gains.c.dot(&x.transpose()),
            self.gains.c.dot(&y.transpose()),
        )
    }

    /// ZMP reference at the current tick (m).
    pub fn current_reference_m(&self) -> Vector2<f64> {
        self.current_ref_m
    }

    /// Rewrites the current reference (`reference(0)`) and the whole preview window
    /// (`reference(j)`, j = 1..N), e.g. after the footsteps changed. No allocation.
    pub fn refill(&mut self, mut reference: impl FnMut(u64) -> Vector2<f64>) {
        self.current_ref_m = reference(0);
        let split = self.head.min(self.ring.len());
        let (tail, front) = self.ring.split_at_mut(split);
        for (j, slot) in front.iter_mut().chain(tail.iter_mut()).enumerate() {
            *slot = reference(j as u64 + 1);
        }
    }

    /// One period: applies the control law to the current state, integrates the cart,
    /// and shifts the window, appending `far_ref_m` = p_ref(k + 1 + N).
    pub fn advance(&mut self, far_ref_m: &Vector2<f64>) {
        let g = &self.gains;
        let error = self.zmp_m() - self.current_ref_m;
        self.error_sum_m += error;
        let split = self.head.min(self.ring.len());
        let (tail, front) = self.ring.split_at(split);
        let mut preview = Vector2::zeros();
        for (gp, r) in g.g_p.iter().zip(front.iter().chain(tail.iter())) {
            preview += r * *gp;
        }
        let u = -g.g_i * self.error_sum_m - preview;
        for (s, u) in self.state.iter_mut().zip([u.x, u.y]) {
            let jerk = u - g.g_x.dot(&s.transpose());
            *s = g.a * *s + g.b * jerk;
        }
        if let Some(slot) = self.ring.get_mut(self.head) {
            self.current_ref_m = *slot;
            *slot = *far_ref_m;
        }
        self.head += 1;
        if self.head >= self.ring.len() {
            self.head = 0;
        }
    }
}
