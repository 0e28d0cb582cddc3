//! The measured ZMP from the two sole wrenches, and which feet are loaded (contact
//! flags and f_z with hysteresis). Pure, allocation-free.

#![allow(non_snake_case)]

use nalgebra::{Isometry3, Point3, Vector2, Vector3};

/// One foot's measured wrench: the force the ground applies to the foot and its
/// moment about the sole frame's origin, both in sole axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleWrench {
    /// Force (N), sole axes; standing, z ≈ +the load the foot carries.
    pub force_n: Vector3<f64>,
    /// Moment about the sole origin (N m), sole axes.
    pub torque_n_m: Vector3<f64>,
}

impl SoleWrench {
    /// Every component finite.
    pub fn is_finite(&self) -> bool {
        self.force_n
            .iter()
            .chain(self.torque_n_m.iter())
            .all(|v| v.is_finite())
    }

    /// Centre of pressure in the sole frame (m), `(−τy / fz, τx / fz)`; `None`
    /// when `fz ≤ min_fz_n` or anything is not finite.
    pub fn cop_in_sole_m(&self, min_fz_n: f64) -> Option<Vector2<f64>> {
        let fz = self.force_n.z;
        if !self.is_finite() || fz.is_nan() || fz <= min_fz_n {
            return None;
        }
        Some(Vector2::new(
            -self.torque_n_m.y / fz,
            self.torque_n_m.x / fz,
        ))
    }
}

/// The combined ZMP of the feet that are `loaded` (world xy, m) and the total f_z of
/// the feet that entered it: the f_z-weighted mean of each foot's CoP, mapped to the
/// world with `world_T_sole`. `None` when no foot entered.
pub fn measured_zmp_world(
    wrenches: &[Option<SoleWrench>; 2],
    loaded: &[bool; 2],
    world_T_sole: &[Isometry3<f64>; 2],
    min_foot_fz_n: f64,
) -> Option<(Vector2<f64>, f64)> {
    let mut sum = Vector2::zeros();
    let mut total = 0.0;
    for ((w, on), pose) in wrenches.iter().zip(loaded).zip(world_T_sole) {
        let Some(w) = w.filter(|_| *on) else { continue };
        let Some(cop) = w.cop_in_sole_m(min_foot_fz_n) else {
            continue;
        };
        let p = pose.transform_point(&Point3::new(cop.x, cop.y, 0.0));
        sum += w.force_n.z * Vector2::new(p.x, p.y);
        total += w.force_n.z;
    }
    (total > 0.0).then(|| (sum / total, total))
}

/// Loaded-foot hysteresis: a foot becomes loaded above `on_n`, unloaded below
/// `off_n` or when its contact flag says no contact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadedFeet {
    /// Per foot `[left, right]`.
    pub loaded: [bool; 2],
}

impl LoadedFeet {
    /// Updates from the contact flags (`None`: unknown) and the measured f_z
    /// (`None`: no F/T; the contact flag alone decides).
    pub fn update(
        &mut self,
        contact: &[Option<bool>; 2],
        fz_n: &[Option<f64>; 2],
        on_n: f64,
        off_n: f64,
    ) {
        for ((state, c), f) in self.loaded.iter_mut().zip(contact).zip(fz_n) {
            let f = f.filter(|v| v.is_finite());
            *state = match (c, f) {
                (Some(false), _) => false,
                (_, Some(f)) if f > on_n => true,
                (_, Some(f)) if f < off_n => false,
                (_, Some(_)) => *state,
                (Some(true), None) => true,
                (None, None) => false,
            };
        }
    }
}
