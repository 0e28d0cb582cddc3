//! The "conventional" swing trajectory (paper Sec II): it joins two footsteps with
//! smooth polynomials. Horizontal position and yaw follow a quintic (zero velocity and
//! acceleration at lift-off and touchdown); the sole height follows the quartic
//! `16 h s²(1 − s)²`, which peaks at the clearance `h` at mid-swing and has zero
//! velocity at both ends. The foot stays level. Pure functions, no allocation.

use nalgebra::{Vector2, Vector3};

use super::footstep_plan::Footstep;

/// A foot's desired state in the world: sole position, heading and their rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootState {
    /// Sole-frame origin in the world (m); z is the height above the ground.
    pub position_m: Vector3<f64>,
    /// Heading about world z (rad); roll and pitch are zero (level foot).
    pub yaw_rad: f64,
    /// Linear velocity, world axes (m/s).
    pub velocity_m_s: Vector3<f64>,
    /// Yaw rate about world z (rad/s).
    pub yaw_rate_rad_s: f64,
}

impl FootState {
    /// A foot standing still on `foot`.
    pub fn standing(foot: &Footstep) -> Self {
        FootState {
            position_m: Vector3::new(foot.position_m.x, foot.position_m.y, 0.0),
            yaw_rad: foot.yaw_rad,
            velocity_m_s: Vector3::zeros(),
            yaw_rate_rad_s: 0.0,
        }
    }
}

/// Cubic smoothstep `3x² − 2x³` on [0, 1], clamped outside.
pub fn smoothstep3(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Quintic blend `10s³ − 15s⁴ + 6s⁵` and its derivative d/ds, `s` clamped to [0, 1].
pub fn quintic(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let s2 = s * s;
    (
        s2 * s * (10.0 + s * (-15.0 + 6.0 * s)),
        30.0 * s2 * (1.0 - s) * (1.0 - s),
    )
}

/// Lift profile `16 s²(1 − s)²` (peak 1 at s = 0.5) and its derivative d/ds.
pub fn lift_profile(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let u = s * (1.0 - s);
    (16.0 * u * u, 32.0 * u * (1.0 - 2.0 * s))
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

/// Desired swing-foot state at progress `s ∈ [0, 1]` of a swing lasting `duration_s`
/// from `start` to `end` with peak sole height `clearance_m`. Exact at both ends.
pub fn swing_state(
    start: &Footstep,
    end: &Footstep,
    clearance_m: f64,
    s: f64,
    duration_s: f64,
) -> FootState {
    let (b, db) = quintic(s);
    let (h, dh) = lift_profile(s);
    let ds_dt = if duration_s > 0.0 {
        1.0 / duration_s
    } else {
        0.0
    };
    let xy: Vector2<f64> = start.position_m * (1.0 - b) + end.position_m * b;
    let dxy = (end.position_m - start.position_m) * (db * ds_dt);
    let turn = wrap_angle(end.yaw_rad - start.yaw_rad);
    let yaw = if b >= 1.0 {
        end.yaw_rad
    } else {
        start.yaw_rad + turn * b
    };
    FootState {
        position_m: Vector3::new(xy.x, xy.y, clearance_m * h),
        yaw_rad: yaw,
        velocity_m_s: Vector3::new(dxy.x, dxy.y, clearance_m * dh * ds_dt),
        yaw_rate_rad_s: turn * db * ds_dt,
    }
}
