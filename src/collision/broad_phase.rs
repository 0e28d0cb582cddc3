//! Broad phase: a cheap lower bound on a pair's signed distance, so that the exact
//! query of `pair.rs` runs only for pairs that can come within the influence
//! distance d_i (issue 12, Build item 3).
//!
//! The bound uses one volume's bounding sphere (its core's centre, radius = the
//! core's half-length or half-diagonal plus the sweep radius) against the other
//! volume's exact core when that is a box (a point-to-box distance: tight for
//! the thin posts and bars obstacles are), and the other's bounding sphere
//! otherwise. Every point of a core lies within its half-diagonal of the
//! centre, so the bound never exceeds the true distance whenever it is
//! positive — the only case a caller skips a pair on. A few dozen flops; no
//! allocation, no panic, NaN-safe (a non-finite pose gives −∞: never skipped).

use nalgebra::{Isometry3, Point3, Vector3};

use super::volume::{CollisionVolume, Core};

/// Lower bound (m) on the signed distance of two posed volumes, valid where it
/// is positive (see the module header). `pelvis_T_1`, `pelvis_T_2` place the
/// volumes' owning frames as for [`super::pair_geometry_to`].
#[must_use]
pub fn distance_lower_bound(
    v1: &CollisionVolume,
    pelvis_T_1: &Isometry3<f64>,
    v2: &CollisionVolume,
    pelvis_T_2: &Isometry3<f64>,
) -> f64 {
    let finite = |t: &Isometry3<f64>| {
        t.translation.vector.iter().all(|v| v.is_finite())
            && t.rotation.coords.iter().all(|v| v.is_finite())
    };
    if !finite(pelvis_T_1) || !finite(pelvis_T_2) {
        return f64::NEG_INFINITY;
    }
    let pelvis_T_core1 = pelvis_T_1 * v1.frame_T_core;
    let pelvis_T_core2 = pelvis_T_2 * v2.frame_T_core;
    let bound = match (&v1.core, &v2.core) {
        (_, Core::Cuboid { half_extents_m, .. }) => {
            let c1 = Point3::from(pelvis_T_core1.translation.vector);
            point_to_box(&pelvis_T_core2, half_extents_m, &c1) - core_reach(&v1.core)
        }
        (Core::Cuboid { half_extents_m, .. }, _) => {
            let c2 = Point3::from(pelvis_T_core2.translation.vector);
            point_to_box(&pelvis_T_core1, half_extents_m, &c2) - core_reach(&v2.core)
        }
        _ => {
            let between =
                (pelvis_T_core1.translation.vector - pelvis_T_core2.translation.vector).norm();
            between - core_reach(&v1.core) - core_reach(&v2.core)
        }
    } - v1.radius_m
        - v2.radius_m;
    if bound.is_finite() {
        bound
    } else {
        f64::NEG_INFINITY
    }
}

/// Largest distance (m) of a core point from the core's centre.
fn core_reach(core: &Core) -> f64 {
    match core {
        Core::Segment { half_m, .. } => half_m.norm(),
        Core::Cuboid { half_extents_m, .. } => half_extents_m.norm(),
    }
}

/// Distance (m) from point `p` (pelvis frame) to the box `half_extents_m`
/// centred on `pelvis_T_box` (0 inside).
fn point_to_box(
    pelvis_T_box: &Isometry3<f64>,
    half_extents_m: &Vector3<f64>,
    p: &Point3<f64>,
) -> f64 {
    let local = pelvis_T_box.inverse_transform_point(p);
    let outside = Vector3::new(
        (local.x.abs() - half_extents_m.x).max(0.0),
        (local.y.abs() - half_extents_m.y).max(0.0),
        (local.z.abs() - half_extents_m.z).max(0.0),
    );
    outside.norm()
}
