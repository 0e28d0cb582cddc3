//! The velocity damper of paper eq 21: how fast a pair may approach, given its distance.

/// Eq 21 right-hand side (m/s): `Some(−ξ (d − d_s)/(d_i − d_s))` for d < d_i, `None` beyond
/// (constraint absent). The row it bounds is ḋ = nᵀ(J_p1 − J_p2) q̇ ≥ rhs (eq 22, with eq 21's
/// denominator). It is 0 at d = d_s, tends to −ξ as d → d_i, and is positive below d_s
/// (the pair must move apart).
///
/// `distance_m` d, `d_s_m` security distance, `d_i_m` influence distance (m), `xi_m_s` ξ (m/s).
/// Requires d_s < d_i (config validation checks it); `None` if it does not hold or d is NaN,
/// so the result is always finite.
#[must_use]
pub fn velocity_damper_rhs(distance_m: f64, d_s_m: f64, d_i_m: f64, xi_m_s: f64) -> Option<f64> {
    let span_m = d_i_m - d_s_m;
    // Written so that NaN anywhere fails the test.
    if !(distance_m < d_i_m && span_m > 0.0) {
        return None;
    }
    let rhs_m_s = -xi_m_s * (distance_m - d_s_m) / span_m;
    rhs_m_s.is_finite().then_some(rhs_m_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn damper_is_absent_at_and_beyond_d_i(extra in 0.0..1.0_f64, d_s in -0.01..0.02_f64, span in 0.001..0.1_f64, xi in 0.01..5.0_f64) {
            prop_assert_eq!(velocity_damper_rhs(d_s + span + extra, d_s, d_s + span, xi), None);
        }

        #[test]
        fn damper_is_eq_21_below_d_i(frac in -3.0..1.0_f64, d_s in -0.01..0.02_f64, span in 0.001..0.1_f64, xi in 0.01..5.0_f64) {
            let d_i = d_s + span;
            let d = d_s + frac * span;
            prop_assume!(d < d_i);
            let rhs = velocity_damper_rhs(d, d_s, d_i, xi).unwrap();
            let expected = -xi * (d - d_s) / (d_i - d_s);
            prop_assert!((rhs - expected).abs() <= 1e-12 * expected.abs().max(1.0));
            // Zero at d_s, between −ξ and 0 up to d_i, positive (push apart) below d_s.
            if d > d_s {
                prop_assert!(rhs < 0.0 && rhs > -xi);
            } else if d < d_s {
                prop_assert!(rhs > 0.0);
            }
        }
    }

    #[test]
    fn damper_is_zero_at_d_s_and_refuses_bad_parameters() {
        assert_eq!(velocity_damper_rhs(0.01, 0.01, 0.05, 1.0), Some(0.0));
        assert_eq!(velocity_damper_rhs(0.0, 0.05, 0.05, 1.0), None);
        assert_eq!(velocity_damper_rhs(f64::NAN, 0.01, 0.05, 1.0), None);
    }
}
