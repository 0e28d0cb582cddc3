//! The active compliance stabiliser (paper Sec III, its ref [19]): it takes the
//! desired trajectories and the sensors' feedback and modifies the CoM by an
//! admittance law, and expresses the foot references in the measured pelvis frame.
//!
//! Per tick, against the generator's planned sample:
//! - the measured ZMP ([`zmp`]) from the two sole wrenches, mapped to the world with
//!   the sample's planned sole poses, over the feet the measured support says are
//!   loaded; valid when both wrenches are, and Σf_z > a fraction of m g;
//! - per horizontal axis `M Δc̈ + D Δċ + K Δc = m g (p_measured − p_ref) / z_c`
//!   (Caron et al. 2019's `c̈ = c̈_d + A (p_m − p_ref)` with `A = g / z_c` when
//!   `M = m`): a ZMP ahead of its reference accelerates the CoM forward, which pulls
//!   the ZMP back; with no valid measurement F = 0 and the spring returns Δc to 0;
//! - optionally the vertical `M_z Δz̈ + D_z Δż + K_z Δz = −max(Σf_z − m g, 0)`;
//! - Δc moves the pelvis (the pelvis is the CoM minus a constant offset), so every
//!   pelvis-frame foot reference `Rᵀ (world_sole − world_pelvis)` changes; with
//!   `use_measured_tilt`, R has the IMU's roll and pitch and the planned yaw, for
//!   the swinging foot only by default: the support foot's reference is what holds
//!   the pelvis attitude on a position-controlled robot, and re-expressing it in the
//!   measured frame each tick integrates the servos' sag (measured in MuJoCo: the
//!   free robot pitched over within 3 s; README "Stabiliser").
//!
//! It acts only on snapshots with both sole wrenches: without F/T (the kinematic
//! fake HAL) the samples stay the plan. Allocation-free and panic-free; non-finite
//! inputs count as no measurement.

#![allow(non_snake_case)]

pub mod admittance;
pub mod tilt;
pub mod zmp;

#[cfg(test)]
mod tests;

use nalgebra::{Quaternion, Vector2, Vector3};

pub use admittance::{Admittance, AdmittanceGains};
pub use zmp::{measured_zmp_world, LoadedFeet, SoleWrench};

use super::frames::write_relative_frames;
use super::sample::{GaitSample, Support};
use super::stabiliser_spec::StabiliserSpec;

/// Standard gravity (m/s²).
const GRAVITY_M_S2: f64 = 9.81;

/// What the sensors said in one tick (plain data; `Default` = nothing measured).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Per foot `[left, right]`: the F/T wrench at the sole, `None` without one.
    pub sole_wrench: [Option<SoleWrench>; 2],
    /// Per foot: contact flag, `None` when the HAL cannot tell.
    pub contact: [Option<bool>; 2],
    /// IMU orientation of the pelvis (world ← pelvis), `None` without an IMU.
    pub world_q_pelvis: Option<Quaternion<f64>>,
}

/// What the stabiliser saw and did in the last tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabiliserReport {
    /// Feet loaded by the measurement; `None` when none is (flight, no sensing).
    pub support_measured: Option<Support>,
    /// Measured ZMP, world xy (m); NaN when `zmp_valid` is false.
    pub zmp_measured_world_m: Vector2<f64>,
    /// The measured ZMP was valid and entered the law.
    pub zmp_valid: bool,
    /// Σ f_z of the feet with a valid wrench (N); NaN when none has one.
    pub normal_force_n: f64,
    /// The CoM (and pelvis) offset applied to the sample, world (m).
    pub com_offset_m: Vector3<f64>,
    /// Measured pelvis roll and pitch (rad); NaN without a valid IMU.
    pub pelvis_roll_measured_rad: f64,
    pub pelvis_pitch_measured_rad: f64,
    /// The foot references were expressed in the measured pelvis frame.
    pub tilt_applied: bool,
}

impl Default for StabiliserReport {
    fn default() -> Self {
        StabiliserReport {
            support_measured: None,
            zmp_measured_world_m: Vector2::repeat(f64::NAN),
            zmp_valid: false,
            normal_force_n: f64::NAN,
            com_offset_m: Vector3::zeros(),
            pelvis_roll_measured_rad: f64::NAN,
            pelvis_pitch_measured_rad: f64::NAN,
            tilt_applied: false,
        }
    }
}

/// The stabiliser's state: three admittance axes (x, y, z world) and the
/// loaded-feet hysteresis.
#[derive(Clone, Debug)]
pub struct Stabiliser {
    enabled: bool,
    vertical: bool,
    use_measured_tilt: bool,
    tilt_swing_only: bool,
    period_s: f64,
    weight_n: f64,
    /// m g / z_c (N/m): force per metre of ZMP error.
    force_per_zmp_error_n_m: f64,
    min_total_force_n: f64,
    min_foot_force_n: f64,
    contact_on_n: f64,
    contact_off_n: f64,
    axes: [Admittance; 3],
    feet: LoadedFeet,
    report: StabiliserReport,
}

impl Stabiliser {
    /// From a validated spec, the generator period and the cart-table height.
    pub fn new(spec: &StabiliserSpec, period_s: f64, com_height_m: f64) -> Self {
        let horizontal = AdmittanceGains {
            mass_kg: spec.virtual_mass_kg,
            damping_n_s_m: spec.damping_n_s_m,
            stiffness_n_m: spec.stiffness_n_m,
            min_offset_m: -spec.max_offset_m,
            max_offset_m: spec.max_offset_m,
            max_velocity_m_s: spec.max_velocity_m_s,
        };
        // The legs only shorten: the vertical offset stays at or below 0.
        let vertical = AdmittanceGains {
            mass_kg: spec.vertical_virtual_mass_kg,
            damping_n_s_m: spec.vertical_damping_n_s_m,
            stiffness_n_m: spec.vertical_stiffness_n_m,
            min_offset_m: -spec.max_vertical_offset_m,
            max_offset_m: 0.0,
            max_velocity_m_s: spec.max_velocity_m_s,
        };
        let weight_n = spec.mass_kg * GRAVITY_M_S2;
        Stabiliser {
            enabled: spec.enabled,
            vertical: spec.vertical,
            use_measured_tilt: spec.use_measured_tilt,
            tilt_swing_only: spec.measured_tilt_swing_only,
            period_s,
            weight_n,
            force_per_zmp_error_n_m: weight_n / com_height_m,
            min_total_force_n: spec.min_total_force_fraction * weight_n,
            min_foot_force_n: spec.min_foot_force_n,
            contact_on_n: spec.contact_on_n,
            contact_off_n: spec.contact_off_n,
            axes: [
                Admittance::new(horizontal),
                Admittance::new(horizontal),
                Admittance::new(vertical),
            ],
            feet: LoadedFeet::default(),
            report: StabiliserReport::default(),
        }
    }

    /// Whether it modifies the samples (the measurement is reported either way).
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// The last tick's report.
    pub fn report(&self) -> &StabiliserReport {
        &self.report
    }

    /// One tick: reads `m` against the planned sample `out` (its world soles and
    /// ZMP reference), integrates the admittance and, when enabled, moves (and with
    /// measured tilt turns) the pelvis of `out` and rewrites its pelvis-frame
    /// references.
    pub fn step(&mut self, m: &Measurement, out: &mut GaitSample) {
        let wrenches = m.sole_wrench.map(|w| w.filter(SoleWrench::is_finite));
        let fz = wrenches.map(|w| w.map(|w| w.force_n.z));
        self.feet
            .update(&m.contact, &fz, self.contact_on_n, self.contact_off_n);
        let [left, right] = fz;
        let both = left.zip(right).map(|(l, r)| l + r);
        let normal_force_n = both.or(left).or(right).unwrap_or(f64::NAN);
        let zmp = both
            .filter(|total| *total > self.min_total_force_n)
            .and_then(|_| {
                measured_zmp_world(
                    &wrenches,
                    &self.feet.loaded,
                    &out.world_T_sole_des,
                    self.min_foot_force_n,
                )
            })
            .map(|(p, _)| p)
            .filter(|p| p.iter().all(|v| v.is_finite()));

        let force_xy = zmp.map_or_else(Vector2::zeros, |p| {
            self.force_per_zmp_error_n_m * (p - out.zmp_ref_world_m)
        });
        let force_z = match both {
            Some(total) if self.vertical => -(total - self.weight_n).max(0.0),
            _ => 0.0,
        };
        let [ax, ay, az] = &mut self.axes;
        if self.enabled {
            ax.step(force_xy.x, self.period_s);
            ay.step(force_xy.y, self.period_s);
            if self.vertical {
                az.step(force_z, self.period_s);
            } else {
                az.reset();
            }
        } else {
            self.axes.iter_mut().for_each(Admittance::reset);
        }
        let [ax, ay, az] = &self.axes;
        let offset = Vector3::new(ax.offset_m(), ay.offset_m(), az.offset_m());
        let rate = Vector3::new(ax.velocity_m_s(), ay.velocity_m_s(), az.velocity_m_s());
        let roll_pitch = m.world_q_pelvis.and_then(|q| tilt::measured_roll_pitch(&q));

        let mut tilt_applied = false;
        if self.enabled {
            out.world_T_pelvis.translation.vector += offset;
            out.pelvis_velocity_world_m_s += rate;
            out.com_world_m += offset;
            out.com_velocity_world_m_s += rate;
            write_relative_frames(out);
            // Only with both wrenches: a HAL without F/T (the kinematic fake
            // HAL) is a position-perfect plant, and its references stay the plan.
            let tilt = roll_pitch.filter(|_| self.use_measured_tilt && both.is_some());
            if let Some((roll, pitch)) = tilt {
                tilt_applied = tilt::apply_measured_tilt(out, roll, pitch, self.tilt_swing_only);
            }
        }
        let [l, r] = self.feet.loaded;
        self.report = StabiliserReport {
            support_measured: match (l, r) {
                (true, true) => Some(Support::Double),
                (true, false) => Some(Support::Left),
                (false, true) => Some(Support::Right),
                (false, false) => None,
            },
            zmp_measured_world_m: zmp.unwrap_or_else(|| Vector2::repeat(f64::NAN)),
            zmp_valid: zmp.is_some(),
            normal_force_n,
            com_offset_m: offset,
            pelvis_roll_measured_rad: roll_pitch.map_or(f64::NAN, |(r, _)| r),
            pelvis_pitch_measured_rad: roll_pitch.map_or(f64::NAN, |(_, p)| p),
            tilt_applied,
        };
    }
}
