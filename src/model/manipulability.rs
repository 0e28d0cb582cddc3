//! Manipulability of both legs (eq 16) and its analytic gradient (eq 17's ∇f), hot path.
//!
//! Each sole Jacobian J_i is 6×12 with the other leg's columns zero, so J_i J_iᵀ = B_i B_iᵀ
//! with B_i the leg's square 6×6 block and sqrt(det(J_i J_iᵀ)) = |det B_i| = Π σ(B_i).
//! Computing |det B_i| directly avoids the square root of a rounding-negative
//! determinant near a singularity (straight knee). Units: m³ (three linear rows).
//! Nothing here allocates or panics.

#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use nalgebra::{Matrix6, Vector3, Vector6, SVD};

use super::{
    forward_kinematics, sole_jacobians, JointVector, KinematicsWorkspace, RobotModel, SoleJacobian,
    LEG_JOINTS,
};

/// SVD iteration cap: a 6×6 converges in a few dozen sweeps; a cap keeps a pathological
/// input from looping (nalgebra's 0 means "no cap").
const SVD_MAX_ITERATIONS: usize = 200;

/// The leg's own 6×6 block of its sole Jacobian (columns leg*6 .. leg*6+6).
fn leg_block(jacobian: &SoleJacobian, leg: usize) -> Matrix6<f64> {
    if leg == 0 {
        jacobian.fixed_view::<6, LEG_JOINTS>(0, 0).into_owned()
    } else {
        jacobian
            .fixed_view::<6, LEG_JOINTS>(0, LEG_JOINTS)
            .into_owned()
    }
}

/// Eq 16: f(q) = Σ_legs sqrt(det(J_i J_iᵀ)) (m³), from the sole Jacobians in `ws`
/// (call [`sole_jacobians`] first). A singular leg (e.g. straight knee) adds zero.
pub fn manipulability(ws: &KinematicsWorkspace) -> f64 {
    (0..2)
        .map(|leg| leg_block(ws.sole_jacobian(leg), leg).determinant().abs())
        .sum()
}

/// ∇f(q) (m³/rad, joint-vector order) written to `out`, analytic.
///
/// Runs [`forward_kinematics`] and [`sole_jacobians`] at `q` first, so `ws` afterwards
/// holds poses and Jacobians at `q`. Per leg, with B = U Σ Vᵀ:
/// ∂(Π σ)/∂q_k = Σ_i (Π_{j≠i} σ_j) u_iᵀ (∂B/∂q_k) v_i, and the columns of ∂B/∂q_k come from
/// the joint axes: for column j ≥ k, ∂[v_j; ω_j] = [z_k × v_j; z_k × ω_j]; for j < k,
/// ∂[v_j; ω_j] = [z_j × v_k; 0]. At an exact singularity (a straight knee, e.g. q = 0)
/// |det B| has a kink: the result is a one-sided derivative whose sign is whatever the
/// SVD's singular vectors give (f grows either way); keep the stance off it. A leg whose
/// Jacobian is not finite, or whose SVD fails, gets zeros. Cost: one 6×6 LU per leg, an
/// SVD only near a singularity.
pub fn manipulability_gradient_to(
    model: &RobotModel,
    ws: &mut KinematicsWorkspace,
    q: &JointVector,
    out: &mut JointVector,
) {
    forward_kinematics(model, ws, q);
    sole_jacobians(model, ws);
    out.fill(0.0);
    for leg in 0..2 {
        let block = leg_block(ws.sole_jacobian(leg), leg);
        let mut leg_gradient = Vector6::zeros();
        leg_gradient_to(&block, &mut leg_gradient);
        let mut target = if leg == 0 {
            out.fixed_rows_mut::<LEG_JOINTS>(0)
        } else {
            out.fixed_rows_mut::<LEG_JOINTS>(LEG_JOINTS)
        };
        target.copy_from(&leg_gradient);
    }
}

/// Below this ratio |det B| / Π‖b_j‖ (Hadamard: 1 for orthogonal columns, 0 when
/// singular) the leg counts as near-singular and the weight comes from the SVD; above it
/// from the LU inverse, whose relative error is about ε·cond(B) ≲ 1e-10.
const NEAR_SINGULAR_HADAMARD_RATIO: f64 = 1e-6;

/// W with ∂|det B|/∂q_k = <∂B/∂q_k, W>_F, i.e. W = |det B|·B⁻ᵀ = U diag(Π_{j≠i} σ_j) Vᵀ.
fn gradient_weight(block: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    if !block.iter().all(|v| v.is_finite()) {
        return None;
    }
    let lu = block.lu();
    let det_abs = lu.determinant().abs();
    let column_norms: f64 = block.column_iter().map(|c| c.norm()).product();
    if det_abs > NEAR_SINGULAR_HADAMARD_RATIO * column_norms {
        if let Some(inverse) = lu.try_inverse() {
            return Some(inverse.transpose() * det_abs);
        }
    }
    gradient_weight_svd(block)
}

/// The SVD form of [`gradient_weight`], valid at a singularity too (σ may be 0).
fn gradient_weight_svd(block: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    let eps = f64::EPSILON * 5.0;
    let svd = SVD::try_new_unordered(*block, true, true, eps, SVD_MAX_ITERATIONS)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    // c_i = Π_{j≠i} σ_j by prefix and suffix products (no division: σ may be 0).
    let sigma = svd.singular_values;
    let mut cofactor = Vector6::repeat(1.0);
    let mut prefix = 1.0;
    for (c, s) in cofactor.iter_mut().zip(sigma.iter()) {
        *c = prefix;
        prefix *= s;
    }
    let mut suffix = 1.0;
    for (c, s) in cofactor.iter_mut().zip(sigma.iter()).rev() {
        *c *= suffix;
        suffix *= s;
    }
    Some(u * Matrix6::from_diagonal(&cofactor) * v_t)
}

/// Gradient of Π σ(B) (= |det B|) with respect to the leg's six joints.
fn leg_gradient_to(block: &Matrix6<f64>, out: &mut Vector6<f64>) {
    out.fill(0.0);
    let Some(weight) = gradient_weight(block) else {
        return;
    };
    let linear = |j: usize| -> Vector3<f64> { block.fixed_view::<3, 1>(0, j).into_owned() };
    let angular = |j: usize| -> Vector3<f64> { block.fixed_view::<3, 1>(3, j).into_owned() };
    for (k, g) in out.iter_mut().enumerate() {
        let z_k = angular(k);
        let v_k = linear(k);
        let mut sum = 0.0;
        for j in 0..LEG_JOINTS {
            let w_linear = weight.fixed_view::<3, 1>(0, j);
            let w_angular = weight.fixed_view::<3, 1>(3, j);
            if j >= k {
                sum += z_k.cross(&linear(j)).dot(&w_linear);
                sum += z_k.cross(&angular(j)).dot(&w_angular);
            } else {
                sum += angular(j).cross(&v_k).dot(&w_linear);
            }
        }
        *g = sum;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]

    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// The LU and SVD forms of the weight agree wherever both apply.
        #[test]
        fn lu_and_svd_weights_agree(entries in proptest::array::uniform32(-1.0f64..1.0), extra in proptest::array::uniform4(-1.0f64..1.0)) {
            let block = Matrix6::from_iterator(entries.iter().chain(extra.iter()).copied());
            let det_abs = block.determinant().abs();
            let lu_weight = block.try_inverse().unwrap().transpose() * det_abs;
            let svd_weight = gradient_weight_svd(&block).unwrap();
            let scale = lu_weight.amax().max(1e-12);
            prop_assert!((lu_weight - svd_weight).amax() <= 1e-9 * scale);
            prop_assert!((gradient_weight(&block).unwrap() - svd_weight).amax() <= 1e-9 * scale);
        }
    }

    #[test]
    fn singular_block_uses_the_svd_form() {
        let mut block = Matrix6::<f64>::identity();
        block[(5, 5)] = 0.0;
        let weight = gradient_weight(&block).unwrap();
        // ∂|det|/∂B[5,5] = ±1 (a kink: the sign is the SVD's); every other entry's is 0.
        let mut expected = Matrix6::zeros();
        expected[(5, 5)] = 1.0;
        assert!((weight.abs() - expected).amax() < 1e-12, "{weight}");
    }
}
