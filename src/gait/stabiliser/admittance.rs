//! A bounded one-axis admittance `M ẍ + D ẋ + K x = F`, integrated by semi-implicit
//! Euler (velocity first, then position with the new velocity) at a fixed period.
//! Allocation-free, panic-free; a non-finite force counts as none.

/// Gains and bounds of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmittanceGains {
    /// Virtual mass M (kg), > 0.
    pub mass_kg: f64,
    /// Damping D (N s/m), ≥ 0.
    pub damping_n_s_m: f64,
    /// Stiffness K (N/m), ≥ 0.
    pub stiffness_n_m: f64,
    /// The offset stays in `[min_offset_m, max_offset_m]` (m).
    pub min_offset_m: f64,
    pub max_offset_m: f64,
    /// |ẋ| ≤ this (m/s).
    pub max_velocity_m_s: f64,
}

/// State of one axis: the offset x and its rate ẋ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admittance {
    gains: AdmittanceGains,
    offset_m: f64,
    velocity_m_s: f64,
}

impl Admittance {
    /// At rest at 0.
    pub fn new(gains: AdmittanceGains) -> Self {
        Admittance {
            gains,
            offset_m: 0.0,
            velocity_m_s: 0.0,
        }
    }

    /// One period `dt_s` under `force_n`.
    pub fn step(&mut self, force_n: f64, dt_s: f64) {
        let g = &self.gains;
        let f = if force_n.is_finite() { force_n } else { 0.0 };
        let acc =
            (f - g.damping_n_s_m * self.velocity_m_s - g.stiffness_n_m * self.offset_m) / g.mass_kg;
        // min/max, not clamp: clamp panics on bounds that are NaN or crossed.
        let v = (self.velocity_m_s + dt_s * acc)
            .max(-g.max_velocity_m_s)
            .min(g.max_velocity_m_s);
        let x = self.offset_m + dt_s * v;
        let clamped = x.max(g.min_offset_m).min(g.max_offset_m);
        // At a bound the rate that pushes outwards is dropped (no wind-up).
        let v = if clamped != x { 0.0 } else { v };
        if clamped.is_finite() && v.is_finite() {
            self.offset_m = clamped;
            self.velocity_m_s = v;
        } else {
            self.reset();
        }
    }

    /// Back to rest at 0.
    pub fn reset(&mut self) {
        self.offset_m = 0.0;
        self.velocity_m_s = 0.0;
    }

    /// The offset x (m).
    pub fn offset_m(&self) -> f64 {
        self.offset_m
    }

    /// The rate ẋ (m/s).
    pub fn velocity_m_s(&self) -> f64 {
        self.velocity_m_s
    }
}
