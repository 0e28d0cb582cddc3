//! The measured pelvis tilt: roll and pitch from the IMU orientation, composed with
//! the planned heading (an IMU's yaw drifts; the plan's heading is the reference).

use nalgebra::{Quaternion, UnitQuaternion};

use super::super::frames::write_relative_frames;
use super::super::sample::GaitSample;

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

/// Expresses the foot references of `out` in the pelvis frame with the measured
/// `roll`, `pitch` and the planned yaw: both feet (`world_T_pelvis` then has the
/// measured tilt), or with `swing_only` the swinging foot alone (the support
/// foot's reference, which holds the pelvis attitude, stays in the planned frame,
/// as does `world_T_pelvis`; nothing changes in double support). Returns whether
/// a reference changed frame.
pub fn apply_measured_tilt(
    out: &mut GaitSample,
    roll_rad: f64,
    pitch_rad: f64,
    swing_only: bool,
) -> bool {
    let (_, _, yaw) = out.world_T_pelvis.rotation.euler_angles();
    let rotation = tilted_rotation(roll_rad, pitch_rad, yaw);
    if !swing_only {
        out.world_T_pelvis.rotation = rotation;
        write_relative_frames(out);
        return true;
    }
    let Some(leg) = out.swing_leg else {
        return false;
    };
    let mut tilted = *out;
    tilted.world_T_pelvis.rotation = rotation;
    write_relative_frames(&mut tilted);
    if let (Some(p), Some(t), Some(tp), Some(tt)) = (
        out.pelvis_T_sole_des.get_mut(leg),
        out.pelvis_twist_sole_des.get_mut(leg),
        tilted.pelvis_T_sole_des.get(leg),
        tilted.pelvis_twist_sole_des.get(leg),
    ) {
        *p = *tp;
        *t = *tt;
        return true;
    }
    false
}
