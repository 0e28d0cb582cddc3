//! The measured pelvis tilt: roll and pitch from the IMU orientation, composed with
//! the planned heading (an IMU's yaw drifts; the plan's heading is the reference).

use nalgebra::{Quaternion, UnitQuaternion};

/// Largest |‖q‖ − 1| accepted for an IMU quaternion.
const UNIT_TOLERANCE: f64 = 1e-3;

/// Roll and pitch (rad, `R = Rz(yaw) Ry(pitch) Rx(roll)`) of the measured pelvis
/// orientation `q` (world ← pelvis); `None` unless `q` is finite and unit.
pub fn measured_roll_pitch(q: &Quaternion<f64>) -> Option<(f64, f64)> {
    let finite = q.coords.iter().all(|v| v.is_finite());
    if !finite || (q.norm() - 1.0).abs() > UNIT_TOLERANCE {
        return None;
    }
    let (roll, pitch, _) = UnitQuaternion::from_quaternion(*q).euler_angles();
    Some((roll, pitch))
}

/// The pelvis rotation with the measured `roll`, `pitch` and the planned `yaw`.
pub fn tilted_rotation(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, yaw_rad)
}
