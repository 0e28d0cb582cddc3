//! Manipulability of both legs (eq 16) and its analytic gradient (eq 17's ∇f), hot path.
//!
//! Each sole Jacobian J_i is nonzero only over its own leg's L columns, its block B_i
//! (6 × L), so J_i J_iᵀ = B_i B_iᵀ. With B_i = U Σ Vᵀ, the measure is the product of its
//! min(6, L) largest singular values: sqrt(det(B Bᵀ)) for L ≥ 6 (Yoshikawa's), and
//! sqrt(det(Bᵀ B)) for a 5-joint leg, whose B Bᵀ is always singular (the volume of the
//! velocities it can reach, not zero everywhere). For the square L = 6 of COMAN, TALOS and
//! the G1 it is |det B_i|, computed directly: that avoids the square root of a
//! rounding-negative determinant near a singularity (straight knee) and an SVD per tick.
//! Units: m³ (three linear rows). Nothing here allocates or panics.

#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use nalgebra::{Matrix6, SMatrix, Vector3, Vector6, SVD};

use super::{
    forward_kinematics, sole_jacobians, JointVector, KinematicsWorkspace, RobotModel, SoleJacobian,
    MAX_LEG_JOINTS,
};

/// A leg's own columns of its sole Jacobian, L used and the rest zero.
type LegBlock = SMatrix<f64, 6, MAX_LEG_JOINTS>;

/// Rows of a sole Jacobian (the twist's), so the square leg of the fast path.
const TWIST_ROWS: usize = 6;

/// SVD iteration cap: a 6×6 converges in a few dozen sweeps; a cap keeps a pathological
/// input from looping (nalgebra's 0 means "no cap").
const SVD_MAX_ITERATIONS: usize = 200;

/// The leg's own block of its sole Jacobian: columns `first..first + len` of `jacobian`.
fn leg_block(jacobian: &SoleJacobian, first: usize, len: usize) -> LegBlock {
    let mut block = LegBlock::zeros();
    for (k, mut column) in block.column_iter_mut().enumerate().take(len) {
        if let Some(source) = jacobian.column_iter().nth(first + k) {
            column.copy_from(&source);
        }
    }
    block
}

/// The square 6 × 6 part of a block (its first six columns).
fn square(block: &LegBlock) -> Matrix6<f64> {
    block.fixed_view::<6, 6>(0, 0).into_owned()
}

/// One leg's term of eq 16 (m³): |det B| for six joints, else the product of the
/// min(6, L) largest singular values of B; 0 when B is not finite or its SVD fails.
fn block_manipulability(block: &LegBlock, len: usize) -> f64 {
    if len == TWIST_ROWS {
        return square(block).determinant().abs();
    }
    if !block.iter().all(|v| v.is_finite()) {
        return 0.0;
    }
    let eps = f64::EPSILON * 5.0;
    SVD::try_new_unordered(*block, false, false, eps, SVD_MAX_ITERATIONS).map_or(0.0, |svd| {
        let mut sigma: [f64; TWIST_ROWS] = svd.singular_values.into();
        sigma.sort_unstable_by(|a, b| b.total_cmp(a));
        sigma.iter().take(len.min(TWIST_ROWS)).product()
    })
}

/// Eq 16: f(q) = Σ_legs sqrt(det(J_i J_iᵀ)) (m³), from the sole Jacobians in `ws`
/// (call [`sole_jacobians`] first). A singular leg (e.g. straight knee) adds zero.
pub fn manipulability(ws: &KinematicsWorkspace) -> f64 {
    (0..2).map(|leg| leg_manipulability(ws, leg)).sum()
}

/// One leg's term of [`manipulability`] (m³); 0 for a leg other than 0, 1.
pub fn leg_manipulability(ws: &KinematicsWorkspace, leg: usize) -> f64 {
    let range = ws.leg_joint_range(leg);
    let block = leg_block(ws.sole_jacobian(leg), range.start, range.len());
    block_manipulability(&block, range.len())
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
/// Jacobian is not finite, or whose SVD fails, gets zeros. Cost: one 6×6 LU per
/// six-joint leg, an SVD only near a singularity (and always for other lengths).
pub fn manipulability_gradient_to(
    model: &RobotModel,
    ws: &mut KinematicsWorkspace,
    q: &JointVector,
    out: &mut JointVector,
) {
    forward_kinematics(model, ws, q);
    sole_jacobians(model, ws);
    out.as_mut_slice().fill(0.0);
    for leg in 0..2 {
        let range = ws.leg_joint_range(leg);
        let block = leg_block(ws.sole_jacobian(leg), range.start, range.len());
        let mut leg_gradient = [0.0; MAX_LEG_JOINTS];
        leg_gradient_to(&block, range.len(), &mut leg_gradient);
        for (dst, src) in out
            .iter_mut()
            .skip(range.start)
            .zip(&leg_gradient)
            .take(range.len())
        {
            *dst = *src;
        }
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

/// W (6 × L) with ∂f/∂q_k = <∂B/∂q_k, W>_F for a leg of `len` joints: the square
/// forms above for six, else U diag(c) Vᵀ over the min(6, L) largest singular values
/// (c_i the product of the others; zero for the smallest of a 5-joint leg).
fn leg_weight(block: &LegBlock, len: usize) -> Option<LegBlock> {
    if len == TWIST_ROWS {
        let weight = gradient_weight(&square(block))?;
        let mut out = LegBlock::zeros();
        out.fixed_view_mut::<6, 6>(0, 0).copy_from(&weight);
        return Some(out);
    }
    if !block.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eps = f64::EPSILON * 5.0;
    let svd = SVD::try_new_unordered(*block, true, true, eps, SVD_MAX_ITERATIONS)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    // Singular values ranked largest first, with their index in the SVD.
    let mut ranked = [(0.0, 0usize); TWIST_ROWS];
    for (slot, (i, sigma)) in ranked
        .iter_mut()
        .zip(svd.singular_values.iter().enumerate())
    {
        *slot = (*sigma, i);
    }
    ranked.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
    // The smallest singular value is left out of a leg with fewer joints than rows.
    let keep = len.min(TWIST_ROWS);
    let mut cofactor = [0.0; TWIST_ROWS];
    for (rank, &(_, i)) in ranked.iter().enumerate().take(keep) {
        let others: f64 = ranked
            .iter()
            .take(keep)
            .enumerate()
            .filter(|&(other, _)| other != rank)
            .map(|(_, &(sigma, _))| sigma)
            .product();
        if let Some(c) = cofactor.get_mut(i) {
            *c = others;
        }
    }
    let mut weight = LegBlock::zeros();
    for (i, c) in cofactor.iter().enumerate() {
        if *c != 0.0 {
            weight += u.column(i) * v_t.row(i) * *c;
        }
    }
    Some(weight)
}

/// Gradient of the leg's term of eq 16 with respect to its `len` joints.
fn leg_gradient_to(block: &LegBlock, len: usize, out: &mut [f64; MAX_LEG_JOINTS]) {
    out.fill(0.0);
    let Some(weight) = leg_weight(block, len) else {
        return;
    };
    let linear = |j: usize| -> Vector3<f64> { block.fixed_view::<3, 1>(0, j).into_owned() };
    let angular = |j: usize| -> Vector3<f64> { block.fixed_view::<3, 1>(3, j).into_owned() };
    for (k, g) in out.iter_mut().enumerate().take(len) {
        let z_k = angular(k);
        let v_k = linear(k);
        let mut sum = 0.0;
        for j in 0..len {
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

    proptest! {
        /// For legs of 5 and 7 joints, W is the derivative of the measure with respect
        /// to each entry of the block (central differences), and the measure is the
        /// square root of the Gram determinant (B Bᵀ for 7, Bᵀ B for 5).
        #[test]
        fn other_lengths_weight_is_the_derivative_of_the_measure(
            entries in proptest::collection::vec(-1.0f64..1.0, 6 * MAX_LEG_JOINTS),
            seven in any::<bool>(),
        ) {
            let len = if seven { 7 } else { 5 };
            let block = LegBlock::from_fn(|r, c| if c < len { entries[c * 6 + r] } else { 0.0 });
            let f = block_manipulability(&block, len);
            let used = block.columns(0, len).into_owned();
            let gram = if len > 6 {
                (&used * used.transpose()).determinant()
            } else {
                (used.transpose() * &used).determinant()
            };
            prop_assert!((f - gram.max(0.0).sqrt()).abs() <= 1e-9 * f.max(1e-3));
            let weight = leg_weight(&block, len).unwrap();
            let h = 1e-6;
            for c in 0..MAX_LEG_JOINTS {
                for r in 0..6 {
                    let (mut plus, mut minus) = (block, block);
                    plus[(r, c)] += h;
                    minus[(r, c)] -= h;
                    let fd = if c < len {
                        (block_manipulability(&plus, len) - block_manipulability(&minus, len)) / (2.0 * h)
                    } else {
                        0.0
                    };
                    let scale = weight.amax().max(1e-3);
                    prop_assert!((weight[(r, c)] - fd).abs() <= 1e-6 * scale, "({r}, {c}): {} vs {fd}", weight[(r, c)]);
                }
            }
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
