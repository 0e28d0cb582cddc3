//! The objective ½‖A q̇ − b‖² (eq 5-20): Cartesian tracking of both soles weighted by
//! W_e, plus the joint-space tasks; written straight into P = AᵀA and g = −Aᵀb
//! without forming A. Fixed-size, allocation-free.

use nalgebra::{Isometry3, SMatrix, SVector, UnitQuaternion, Vector3};

/// A twist [v; ω] (m/s, rad/s) or a pose error [Δp; Δθ] (m, rad), pelvis axes.
pub type Twist = SVector<f64, 6>;

/// Orientation error as a rotation vector: log(R_des R_fkᵀ) in the frame both are
/// expressed in (rad). Its derivative is the angular velocity, so it pairs with the
/// angular rows of the geometric Jacobian (no Euler-angle differences).
pub fn rotation_error(
    desired: &UnitQuaternion<f64>,
    measured: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    (desired * measured.inverse()).scaled_axis()
}

/// Pose error [p_des − p_fk; log(R_des R_fkᵀ)] of one sole, pelvis frame.
pub fn pose_error(pelvis_t_des: &Isometry3<f64>, pelvis_t_fk: &Isometry3<f64>) -> Twist {
    let dp = pelvis_t_des.translation.vector - pelvis_t_fk.translation.vector;
    let dr = rotation_error(&pelvis_t_des.rotation, &pelvis_t_fk.rotation);
    Twist::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Eq 10: ẋ = ẋ_des + K_cart (x_des − x_fk), per DoF gains `k_cart_1_s` (1/s).
pub fn cartesian_reference(
    pelvis_t_des: &Isometry3<f64>,
    twist_des: &Twist,
    pelvis_t_fk: &Isometry3<f64>,
    k_cart_1_s: &[f64; 6],
) -> Twist {
    let e = pose_error(pelvis_t_des, pelvis_t_fk);
    Twist::from_fn(|i, _| twist_des[i] + k_cart_1_s[i] * e[i])
}

/// Eq 13 with every selection matrix U_i = I: b_jnt = a_m ∇f + a_t q̇_ref + a_p q̇_prev,
/// with q̇_ref = 0 (Tikhonov regularisation, eq 17-18).
pub fn joint_task_target<const N: usize>(
    a_manipulability: f64,
    manipulability_gradient: &SVector<f64, N>,
    a_previous: f64,
    qdot_previous: &SVector<f64, N>,
) -> SVector<f64, N> {
    manipulability_gradient * a_manipulability + qdot_previous * a_previous
}

/// Weights of the objective (eq 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveWeights {
    pub w_cart: f64,
    pub w_jnt: f64,
    /// Σ a_i: the scale of A_jnt = Σ a_i U_i = (Σ a_i) I (1 for a valid config).
    pub a_sum: f64,
}

/// Writes P = AᵀA and g = −Aᵀb for
/// A = [w_cart W_e J; w_jnt A_jnt], b = [w_cart W_e ẋ; w_jnt b_jnt] (eq 5-9, 12-13),
/// with `w_e` the diagonals of W_e per sole and `xdot` the references of eq 10.
/// Only the first `n_vars` variables are in use: the joint task's diagonal stops
/// there, so P's padding stays zero (the Jacobians' padding columns are zero).
pub fn objective_to<const N: usize>(
    n_vars: usize,
    jacobians: &[SMatrix<f64, 6, N>; 2],
    w_e: &[Twist; 2],
    xdot: &[Twist; 2],
    b_jnt: &SVector<f64, N>,
    weights: &ObjectiveWeights,
    (hessian, gradient): (&mut SMatrix<f64, N, N>, &mut SVector<f64, N>),
) {
    let wc2 = weights.w_cart * weights.w_cart;
    let wj2 = weights.w_jnt * weights.w_jnt;
    // Slice fills are memsets; nalgebra's `fill` walks the entries one by one, which
    // measured 18 % of the assembly on a 16 × 16 P.
    hessian.as_mut_slice().fill(0.0);
    gradient.as_mut_slice().fill(0.0);
    for ((jac, w), xd) in jacobians.iter().zip(w_e).zip(xdot) {
        // JᵀW²J = Σ_r w_r² j_rᵀ j_r over the 6 rows of J.
        for r in 0..6 {
            let w2 = wc2 * w[r] * w[r];
            if w2 == 0.0 {
                continue;
            }
            // A sole's Jacobian row is nonzero only over its own leg's joints:
            // update only the block its nonzero columns span.
            let row = jac.row(r);
            let Some(lo) = row.iter().position(|v| *v != 0.0) else {
                continue;
            };
            let hi = N - row.iter().rev().position(|v| *v != 0.0).unwrap_or(0);
            for b in lo..hi {
                let rb = w2 * row[b];
                for a in lo..hi {
                    hessian[(a, b)] += rb * row[a];
                }
                gradient[b] -= w2 * xd[r] * row[b];
            }
        }
    }
    let a = weights.a_sum;
    for i in 0..n_vars.min(N) {
        hessian[(i, i)] += wj2 * a * a;
    }
    gradient.axpy(-wj2 * a, b_jnt, 1.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Translation3};
    use proptest::prelude::*;

    fn arb_matrix<const R: usize, const C: usize>() -> impl Strategy<Value = SMatrix<f64, R, C>> {
        proptest::collection::vec(-2.0f64..2.0, R * C)
            .prop_map(|v| SMatrix::<f64, R, C>::from_column_slice(&v))
    }

    proptest! {
        /// P and g equal AᵀA and −Aᵀb of the explicitly stacked A and b of eq 6.
        #[test]
        fn objective_matches_the_stacked_least_squares(
            j0 in arb_matrix::<6, 4>(), j1 in arb_matrix::<6, 4>(),
            w0 in arb_matrix::<6, 1>(), w1 in arb_matrix::<6, 1>(),
            x0 in arb_matrix::<6, 1>(), x1 in arb_matrix::<6, 1>(),
            bj in arb_matrix::<4, 1>(), w_cart in 0.0f64..3.0, w_jnt in 0.0f64..1.0,
        ) {
            let weights = ObjectiveWeights { w_cart, w_jnt, a_sum: 1.0 };
            let (mut p, mut g) = (SMatrix::<f64, 4, 4>::zeros(), SVector::<f64, 4>::zeros());
            objective_to(4, &[j0, j1], &[w0, w1], &[x0, x1], &bj, &weights, (&mut p, &mut g));
            let mut a = DMatrix::<f64>::zeros(16, 4);
            let mut b = DVector::<f64>::zeros(16);
            for (k, (j, (w, x))) in [(j0, (w0, x0)), (j1, (w1, x1))].iter().enumerate() {
                for r in 0..6 {
                    for c in 0..4 { a[(6 * k + r, c)] = w_cart * w[r] * j[(r, c)]; }
                    b[6 * k + r] = w_cart * w[r] * x[r];
                }
            }
            for i in 0..4 { a[(12 + i, i)] = w_jnt; b[12 + i] = w_jnt * bj[i]; }
            let p_ref = a.transpose() * &a;
            let g_ref = -(a.transpose() * &b);
            for i in 0..4 {
                prop_assert!((g[i] - g_ref[i]).abs() < 1e-9);
                for c in 0..4 { prop_assert!((p[(i, c)] - p_ref[(i, c)]).abs() < 1e-9); }
            }
        }

        /// The log-map error integrates back: exp(e) R_fk = R_des.
        #[test]
        fn rotation_error_is_the_log_map(ax in -1.5f64..1.5, ay in -1.5f64..1.5, az in -1.5f64..1.5,
                                          bx in -1.5f64..1.5, by in -1.5f64..1.5, bz in -1.5f64..1.5) {
            let des = UnitQuaternion::from_scaled_axis(Vector3::new(ax, ay, az));
            let fk = UnitQuaternion::from_scaled_axis(Vector3::new(bx, by, bz));
            let e = rotation_error(&des, &fk);
            prop_assert!(e.norm() <= std::f64::consts::PI + 1e-9);
            let back = UnitQuaternion::from_scaled_axis(e) * fk;
            prop_assert!(back.angle_to(&des) < 1e-9);
        }
    }

    #[test]
    fn reference_adds_the_feedback_term() {
        let des = Isometry3::from_parts(
            Translation3::new(0.1, 0.0, -0.4),
            UnitQuaternion::identity(),
        );
        let fk = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, -0.4),
            UnitQuaternion::identity(),
        );
        let xd = cartesian_reference(&des, &Twist::zeros(), &fk, &[50.0; 6]);
        assert!((xd[0] - 5.0).abs() < 1e-12);
        assert!(xd.rows(1, 5).norm() < 1e-12);
    }

    #[test]
    fn leg_block_jacobians_give_the_dense_objective() {
        // Each sole's rows nonzero only over its own leg's joints (as in the tick),
        // one row entirely zero, one with an interior zero.
        let mut j = [SMatrix::<f64, 6, 12>::zeros(); 2];
        for (leg, jac) in j.iter_mut().enumerate() {
            for r in 0..6 {
                for c in 0..6 {
                    jac[(r, 6 * leg + c)] = ((r * 7 + c * 3 + leg) % 11) as f64 / 5.0 - 1.0;
                }
            }
        }
        j[0].row_mut(4).fill(0.0);
        j[1][(2, 8)] = 0.0;
        let w = [
            Twist::repeat(0.7),
            Twist::new(1.0, 0.05, 1.0, 1.0, 0.3, 1.0),
        ];
        let x = [
            Twist::new(0.1, -0.2, 0.3, 0.0, 0.1, -0.1),
            Twist::repeat(0.2),
        ];
        let bj = SVector::<f64, 12>::from_fn(|i, _| i as f64 * 0.01);
        let weights = ObjectiveWeights {
            w_cart: 1.3,
            w_jnt: 0.002,
            a_sum: 1.0,
        };
        let (mut p, mut g) = (SMatrix::<f64, 12, 12>::zeros(), SVector::<f64, 12>::zeros());
        objective_to(12, &j, &w, &x, &bj, &weights, (&mut p, &mut g));
        let (mut p_ref, mut g_ref) = (SMatrix::<f64, 12, 12>::zeros(), SVector::<f64, 12>::zeros());
        for leg in 0..2 {
            for r in 0..6 {
                let w2 = (weights.w_cart * w[leg][r]).powi(2);
                let row = j[leg].row(r).transpose();
                p_ref += row * row.transpose() * w2;
                g_ref -= row * (w2 * x[leg][r]);
            }
        }
        let wj2 = weights.w_jnt * weights.w_jnt;
        p_ref += SMatrix::<f64, 12, 12>::identity() * wj2;
        g_ref -= bj * wj2;
        assert!((p - p_ref).amax() <= 1e-14, "{}", (p - p_ref).amax());
        assert!((g - g_ref).amax() <= 1e-14);
    }
}
