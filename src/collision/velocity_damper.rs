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
