//! Joint bounds (eq 25-27): a velocity damper towards each position limit,
//! intersected with the velocity limits. Always returns lb ≤ ub, also when q starts
//! outside its limits (then both bounds push it back in, at most at the velocity limit).

use nalgebra::SVector;

/// Parameters of the joint-limit damper (eq 26-27).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimitDamper {
    /// ξ_q (rad/s): the approach speed allowed at q_i from a limit.
    pub xi_q_rad_s: f64,
    /// q_s (rad): the security margin the joint never crosses.
    pub q_s_rad: f64,
    /// q_i (rad): the influence margin where damping starts.
    pub q_i_rad: f64,
}

/// Writes eq 25-27's `f_min(q) ≤ q̇ ≤ f_max(q)` into `lower`/`upper` (rad/s).
/// Non-finite `q` entries get the hold bounds [0, 0].
pub fn joint_bounds_to<const N: usize>(
    q_rad: &SVector<f64, N>,
    lower_limit_rad: &SVector<f64, N>,
    upper_limit_rad: &SVector<f64, N>,
    velocity_limit_rad_s: &SVector<f64, N>,
    damper: &JointLimitDamper,
    lower: &mut SVector<f64, N>,
    upper: &mut SVector<f64, N>,
) {
    let span = damper.q_i_rad - damper.q_s_rad;
    for j in 0..N {
        let (q, v) = (q_rad[j], velocity_limit_rad_s[j].abs());
        if !q.is_finite() {
            lower[j] = 0.0;
            upper[j] = 0.0;
            continue;
        }
        let to_lower = q - lower_limit_rad[j];
        let to_upper = upper_limit_rad[j] - q;
        let mut lb = if to_lower <= damper.q_i_rad {
            -damper.xi_q_rad_s * (to_lower - damper.q_s_rad) / span
        } else {
            -v
        };
        let mut ub = if to_upper <= damper.q_i_rad {
            damper.xi_q_rad_s * (to_upper - damper.q_s_rad) / span
        } else {
            v
        };
        lb = lb.clamp(-v, v);
        ub = ub.clamp(-v, v);
        if lb > ub {
            // Only reachable when the limits are closer than 2 q_i: meet in the middle.
            let mid = 0.5 * (lb + ub);
            lb = mid;
            ub = mid;
        }
        lower[j] = lb;
        upper[j] = ub;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    type V = SVector<f64, 1>;
    const D: JointLimitDamper = JointLimitDamper {
        xi_q_rad_s: 4.0,
        q_s_rad: 0.02,
        q_i_rad: 0.15,
    };

    fn bounds(q: f64) -> (f64, f64) {
        let (mut lb, mut ub) = (V::zeros(), V::zeros());
        joint_bounds_to(
            &V::new(q),
            &V::new(-1.0),
            &V::new(1.0),
            &V::new(4.0),
            &D,
            &mut lb,
            &mut ub,
        );
        (lb[0], ub[0])
    }

    #[test]
    fn far_from_limits_is_the_velocity_limit() {
        assert_eq!(bounds(0.0), (-4.0, 4.0));
    }

    #[test]
    fn damper_is_eq_26_inside_the_influence_margin() {
        let q = -1.0 + 0.1;
        let (lb, ub) = bounds(q);
        assert!((lb - (-4.0 * (0.1 - 0.02) / 0.13)).abs() < 1e-12);
        assert_eq!(ub, 4.0);
        // At the security margin the joint may not move further towards the limit.
        let (lb, _) = bounds(-1.0 + 0.02);
        assert!(lb.abs() < 1e-12);
    }

    #[test]
    fn outside_the_limits_pushes_back_in() {
        let (lb, ub) = bounds(-1.3);
        assert!(lb > 0.0 && lb <= ub, "{lb} {ub}");
        let (lb, ub) = bounds(1.3);
        assert!(ub < 0.0 && lb <= ub, "{lb} {ub}");
    }

    proptest! {
        #[test]
        fn lower_never_exceeds_upper(q in -10.0f64..10.0, lo in -3.0f64..0.0, width in 0.0f64..4.0, v in 0.1f64..10.0) {
            let (mut lb, mut ub) = (V::zeros(), V::zeros());
            joint_bounds_to(&V::new(q), &V::new(lo), &V::new(lo + width), &V::new(v), &D, &mut lb, &mut ub);
            prop_assert!(lb[0] <= ub[0]);
            prop_assert!(lb[0] >= -v && ub[0] <= v);
            prop_assert!(lb[0].is_finite() && ub[0].is_finite());
        }
    }
}
