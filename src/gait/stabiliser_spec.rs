//! The `[stabiliser]` table of a scenario file: gains, limits and thresholds of the
//! active compliance stabiliser ([`super::stabiliser`]). The table and each of its
//! keys are optional; the defaults below are the tuned values (README
//! "Stabiliser"), so the shipped scenario files carry no table. Setup code only.
//!
//! Gain reasoning (horizontal, per axis). The law is `M Δc̈ + D Δċ + K Δc = F` with
//! `F = m g (p_measured − p_ref) / z_c`. Taking `M = m` makes the open-loop part
//! Caron et al.'s `Δc̈ = (g / z_c) (p_measured − p_ref)`: the CoM accelerates
//! towards the side the measured ZMP is on, which pulls the ZMP back
//! (`p = c − z_c c̈ / g`). Quasi-statically, a CoM offset Δc moves the measured ZMP
//! by about Δc, i.e. a negative stiffness `m g / z_c ≈ 608 N/m` (COMAN, z_c =
//! 0.517 m): K must exceed it, with margin. K = 1500 N/m (2.5×) gives a static
//! offset of 0.4 × the ZMP error and `ω_n = √(K/M) = 6.8 rad/s` (1.1 Hz), slower
//! than the 0.9 s step's ZMP swing would need to be followed and far below the
//! 200 Hz loop; `ζ = 1` gives `D = 2 √(K M) ≈ 440 N s/m`. Semi-implicit Euler at
//! 5 ms is stable for `Δt ω_n ≪ 2` (0.034 here); validation refuses
//! `Δt √(K/M) > 0.5` and `Δt D / M > 1`.
//!
//! Vertical: `M_z Δz̈ + D_z Δż + K_z Δz = −max(Σf_z − m g, 0)`, the legs shorten
//! while the feet carry more than the weight (a landing impact). Off by default:
//! measured in MuJoCo it did not lower the landing peaks (README "Stabiliser").

use serde::Deserialize;

/// COMAN's total mass (kg): the sum of the 35 `<mass>` elements of
/// `config/coman.urdf` (32.054 kg; a test recomputes it).
pub const COMAN_MASS_KG: f64 = 32.054;

/// The `[stabiliser]` table; every key optional (see the module comment).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(default)]
pub struct StabiliserSpec {
    /// Run the stabiliser (the paper has it on throughout). It acts only on valid
    /// F/T wrenches; the kinematic fake HAL publishes none. Default true.
    pub enabled: bool,
    /// Robot mass m (kg), for `F` and the weight `m g`. Default [`COMAN_MASS_KG`].
    pub mass_kg: f64,
    /// Horizontal admittance virtual mass M (kg). Default m.
    pub virtual_mass_kg: f64,
    /// Horizontal admittance damping D (N s/m). Default 440.
    pub damping_n_s_m: f64,
    /// Horizontal admittance stiffness K (N/m), ≥ 0. Default 1500.
    pub stiffness_n_m: f64,
    /// Largest horizontal CoM offset |Δc_x|, |Δc_y| (m). Default 0.03.
    pub max_offset_m: f64,
    /// Largest offset rate |Δċ| per axis (m/s), horizontal and vertical. Default 0.2.
    pub max_velocity_m_s: f64,
    /// Vertical leg compliance on landing impacts. Default false (see above).
    pub vertical: bool,
    /// Vertical virtual mass M_z (kg). Default m.
    pub vertical_virtual_mass_kg: f64,
    /// Vertical damping D_z (N s/m). Default 800 (ζ = 1 with K_z, M_z).
    pub vertical_damping_n_s_m: f64,
    /// Vertical stiffness K_z (N/m), ≥ 0. Default 5000 (100 N over the weight:
    /// 20 mm).
    pub vertical_stiffness_n_m: f64,
    /// Largest lowering of the pelvis |Δc_z| (m). Default 0.02.
    pub max_vertical_offset_m: f64,
    /// A foot's CoP enters the ZMP when its f_z exceeds this (N). Default 10.
    pub min_foot_force_n: f64,
    /// The measured ZMP is valid when Σf_z exceeds this fraction of m g. Default 0.2.
    pub min_total_force_fraction: f64,
    /// Measured support: a foot becomes loaded above this f_z (N). Default 40.
    pub contact_on_n: f64,
    /// … and unloaded below this f_z (N), < `contact_on_n`. Default 20.
    pub contact_off_n: f64,
    /// Express the foot references in the measured pelvis frame (IMU roll and
    /// pitch, planned yaw). Default true.
    pub use_measured_tilt: bool,
    /// With `use_measured_tilt`, only the swinging foot's reference: the support
    /// foot's holds the pelvis attitude, and expressed in the measured frame it
    /// lets the tilt grow (the free MuJoCo robot fell). Default true.
    pub measured_tilt_swing_only: bool,
}

impl Default for StabiliserSpec {
    fn default() -> Self {
        StabiliserSpec {
            enabled: true,
            mass_kg: COMAN_MASS_KG,
            virtual_mass_kg: COMAN_MASS_KG,
            damping_n_s_m: 440.0,
            stiffness_n_m: 1500.0,
            max_offset_m: 0.03,
            max_velocity_m_s: 0.2,
            vertical: false,
            vertical_virtual_mass_kg: COMAN_MASS_KG,
            vertical_damping_n_s_m: 800.0,
            vertical_stiffness_n_m: 5000.0,
            max_vertical_offset_m: 0.02,
            min_foot_force_n: 10.0,
            min_total_force_fraction: 0.2,
            contact_on_n: 40.0,
            contact_off_n: 20.0,
            use_measured_tilt: true,
            measured_tilt_swing_only: true,
        }
    }
}
