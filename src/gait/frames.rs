//! From world-frame feet and CoM to the controller's frames: the pelvis pose and
//! twist (level, heading between the feet, over the CoM minus a constant offset),
//! and the soles relative to the pelvis in pelvis axes. Allocation-free.

#![allow(non_snake_case)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};

use super::foot_geometry::rotate;
use super::sample::GaitSample;
use super::swing::{wrap_angle, FootState};

/// Desired pelvis pose and velocity in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PelvisState {
    /// Pelvis (Waist) pose in the world.
    pub world_T_pelvis: Isometry3<f64>,
    /// Linear velocity, world axes (m/s).
    pub velocity_m_s: Vector3<f64>,
    /// Angular velocity, world axes (rad/s); about z only.
    pub omega_rad_s: Vector3<f64>,
}

/// The pelvis over the CoM (`com_m`, `com_velocity_m_s`, world xy) minus
/// `offset_m` (pelvis axes), at `height_m`, level, heading midway between the feet.
pub fn pelvis_state(
    com_m: &Vector2<f64>,
    com_velocity_m_s: &Vector2<f64>,
    feet: &[FootState; 2],
    offset_m: &Vector2<f64>,
    height_m: f64,
) -> PelvisState {
    let [left, right] = feet;
    let yaw = left.yaw_rad + 0.5 * wrap_angle(right.yaw_rad - left.yaw_rad);
    let omega = Vector3::new(0.0, 0.0, 0.5 * (left.yaw_rate_rad_s + right.yaw_rate_rad_s));
    let offset_world = rotate(yaw, offset_m);
    let xy = com_m - offset_world;
    let lever = Vector3::new(offset_world.x, offset_world.y, 0.0);
    PelvisState {
        world_T_pelvis: Isometry3::from_parts(
            Translation3::new(xy.x, xy.y, height_m),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        ),
        velocity_m_s: Vector3::new(com_velocity_m_s.x, com_velocity_m_s.y, 0.0)
            - omega.cross(&lever),
        omega_rad_s: omega,
    }
}

/// Pose of a level foot in the world.
pub fn world_T_sole(foot: &FootState) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(foot.position_m),
        UnitQuaternion::from_euler_angles(0.0, 0.0, foot.yaw_rad),
    )
}

/// Writes the pelvis and both soles (world and pelvis frame, poses and twists) into
/// `out`.
pub fn write_frames_to(pelvis: &PelvisState, feet: &[FootState; 2], out: &mut GaitSample) {
    out.world_T_pelvis = pelvis.world_T_pelvis;
    out.pelvis_velocity_world_m_s = pelvis.velocity_m_s;
    out.pelvis_angular_velocity_world_rad_s = pelvis.omega_rad_s;
    for ((wt, ww), f) in out
        .world_T_sole_des
        .iter_mut()
        .zip(out.world_twist_sole_des.iter_mut())
        .zip(feet)
    {
        *wt = world_T_sole(f);
        ww.fixed_rows_mut::<3>(0).copy_from(&f.velocity_m_s);
        ww.fixed_rows_mut::<3>(3)
            .copy_from(&Vector3::new(0.0, 0.0, f.yaw_rate_rad_s));
    }
    write_relative_frames(out);
}

/// Rewrites the soles in the pelvis frame from the world soles and the pelvis of
/// `out` (after the stabiliser moved or tilted the pelvis). The relative twist is
/// d/dt of `pelvis_T_sole` in pelvis axes:
/// `v = Rᵀ (v_sole − v_pelvis − ω_pelvis × (p_sole − p_pelvis))`, `ω = Rᵀ (ω_sole − ω_pelvis)`.
pub fn write_relative_frames(out: &mut GaitSample) {
    let p = out.world_T_pelvis;
    let (v_pelvis, w_pelvis) = (
        out.pelvis_velocity_world_m_s,
        out.pelvis_angular_velocity_world_rad_s,
    );
    let slots = out
        .world_T_sole_des
        .iter()
        .zip(out.world_twist_sole_des.iter())
        .zip(out.pelvis_T_sole_des.iter_mut())
        .zip(out.pelvis_twist_sole_des.iter_mut());
    for (((sole, twist), pt), pw) in slots {
        let v_sole: Vector3<f64> = twist.fixed_rows::<3>(0).into_owned();
        let w_sole: Vector3<f64> = twist.fixed_rows::<3>(3).into_owned();
        let r = sole.translation.vector - p.translation.vector;
        let v_rel = v_sole - v_pelvis - w_pelvis.cross(&r);
        *pt = p.inv_mul(sole);
        pw.fixed_rows_mut::<3>(0)
            .copy_from(&p.rotation.inverse_transform_vector(&v_rel));
        pw.fixed_rows_mut::<3>(3)
            .copy_from(&p.rotation.inverse_transform_vector(&(w_sole - w_pelvis)));
    }
}
