//! Signed distance, closest points and normal of one pair of posed volumes.
//!
//! A swept-sphere volume is its core ⊕ a ball, so the signed distance of two volumes is the
//! signed distance of their cores minus both radii, exactly. The cores are polytopes:
//! - separated cores: parry's closed-form segment–segment query, the closed form of
//!   `segment_box.rs`, or parry's GJK on support maps for box–box (exact for polytopes,
//!   allocation-free);
//! - touching or overlapping cores: the separating-axis test of `penetration.rs` gives the
//!   exact depth and direction, and the closest-point query above on the cores backed
//!   off along that direction gives the witness points (parry's EPA would allocate).

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use parry3d_f64::math::{Pose, Real, Rotation};
use parry3d_f64::query::details::{
    closest_points_segment_segment_with_locations_nD,
    closest_points_support_map_support_map_with_params,
};
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;

use super::penetration::{best_separating_axis, support_points};
use super::segment_box::closest_points_segment_box;
use super::volume::{from_pvector, to_pvector, CollisionVolume, Core};

/// Core distances (m) at or below this are checked for overlap by the separating-axis test.
const TOUCH_TOL_M: f64 = 1.0e-6;
/// Separation (m) of the backed-off cores used to find witness points of an overlap.
const BACKOFF_M: f64 = 1.0e-4;
/// Largest pose translation (m) accepted; beyond it the pair is reported degenerate.
const MAX_POSE_TRANSLATION_M: f64 = 1.0e6;
/// Below this (m) a point difference gives no direction.
const MIN_DIRECTION_M: f64 = 1.0e-12;

/// Closest-point geometry of one pair, all in the pelvis frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairGeometry {
    /// Signed distance (m): > 0 separated, ≤ 0 touching or penetrating (minus the depth).
    pub distance_m: f64,
    /// Point of volume 1 closest to (or deepest into) volume 2 (m, pelvis frame).
    pub p1_pelvis: Point3<f64>,
    /// Point of volume 2 closest to (or deepest into) volume 1 (m, pelvis frame).
    pub p2_pelvis: Point3<f64>,
    /// Unit normal pointing from volume 2 towards volume 1: moving p1 along it increases d.
    /// = (p1 − p2)/‖p1 − p2‖ when separated, and also when the rounded volumes overlap but
    /// their cores do not (then p1 − p2 = d·n points against it); the exact minimum
    /// translation direction (a contact normal) when the cores touch or overlap.
    pub normal_pelvis: Vector3<f64>,
}

/// Distance and closest points of two posed volumes. Never returns NaN: any degenerate case
/// (coincident points, parry returning nothing) yields a finite, unit normal
/// (e.g. along the line between the shape centres, else +z) and the returned bool says whether it was degenerate.
///
/// `pelvis_T_1`, `pelvis_T_2` place the volumes' owning frames in the pelvis frame. A pose
/// that is not finite (or farther than 10⁶ m) gives distance 0, both points at the
/// pelvis-frame centre of volume 1 when finite, normal +z, and `true`.
/// No allocation, no panic.
pub fn pair_geometry_to(
    v1: &CollisionVolume,
    pelvis_T_1: &Isometry3<f64>,
    v2: &CollisionVolume,
    pelvis_T_2: &Isometry3<f64>,
    out: &mut PairGeometry,
) -> bool {
    if !pose_ok(pelvis_T_1) || !pose_ok(pelvis_T_2) {
        set_degenerate(out, pelvis_T_1, v1);
        return true;
    }
    if let Some((p1, p2)) = separated_cores_pelvis(v1, pelvis_T_1, v2, pelvis_T_2) {
        let delta = p1 - p2;
        let core_distance_m = delta.norm();
        // The same test and outputs as `core_geometry`'s separated case, in the
        // pelvis frame directly (both are exact to rounding).
        if core_distance_m > TOUCH_TOL_M && core_distance_m.is_finite() {
            let normal = delta / core_distance_m;
            out.distance_m = core_distance_m - v1.radius_m - v2.radius_m;
            out.p1_pelvis = Point3::from(p1 - normal * v1.radius_m);
            out.p2_pelvis = Point3::from(p2 + normal * v2.radius_m);
            out.normal_pelvis = normal;
            return false;
        }
    }
    let pelvis_T_core1 = pelvis_T_1 * v1.frame_T_core;
    let pelvis_T_core2 = pelvis_T_2 * v2.frame_T_core;
    let core1_T_core2 = pelvis_T_core1.inv_mul(&pelvis_T_core2);
    let core = core_geometry(&v1.core, &v2.core, &core1_T_core2);

    let normal = core.normal;
    let p1 = core.p1 - normal * v1.radius_m;
    let p2 = core.p2 + normal * v2.radius_m;
    out.distance_m = core.distance_m - v1.radius_m - v2.radius_m;
    out.p1_pelvis = pelvis_T_core1 * Point3::from(p1);
    out.p2_pelvis = pelvis_T_core1 * Point3::from(p2);
    out.normal_pelvis = pelvis_T_core1.rotation * normal;

    let finite = out.distance_m.is_finite()
        && out.p1_pelvis.coords.iter().all(|x| x.is_finite())
        && out.p2_pelvis.coords.iter().all(|x| x.is_finite())
        && out.normal_pelvis.iter().all(|x| x.is_finite());
    if !finite {
        set_degenerate(out, pelvis_T_1, v1);
        return true;
    }
    core.degenerate
}

/// Closest points of the two cores in the pelvis frame, for the pairs with a closed
/// form (segment–segment, segment–box): the segments' ends are posed straight into
/// the pelvis frame (segment–segment) or into the box's frame (segment–box), which
/// costs two rotations per segment instead of composing core frames. None for
/// box–box (GJK in `core_geometry`). The caller checks the distance: touching or
/// overlapping cores go through `core_geometry`.
fn separated_cores_pelvis(
    v1: &CollisionVolume,
    pelvis_T_1: &Isometry3<f64>,
    v2: &CollisionVolume,
    pelvis_T_2: &Isometry3<f64>,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    match (&v1.core, &v2.core) {
        (Core::Segment { half_m: h1, .. }, Core::Segment { half_m: h2, .. }) => {
            let (a1, b1) = segment_ends(v1, h1, pelvis_T_1);
            let (a2, b2) = segment_ends(v2, h2, pelvis_T_2);
            let (pa1, pb1, pa2, pb2) = (
                to_pvector(&a1),
                to_pvector(&b1),
                to_pvector(&a2),
                to_pvector(&b2),
            );
            let (loc1, loc2) =
                closest_points_segment_segment_with_locations_nD((&pa1, &pb1), (&pa2, &pb2));
            let s1 = parry3d_f64::shape::Segment::new(pa1, pb1);
            let s2 = parry3d_f64::shape::Segment::new(pa2, pb2);
            Some((
                from_pvector(s1.point_at(&loc1)),
                from_pvector(s2.point_at(&loc2)),
            ))
        }
        (Core::Segment { half_m, .. }, Core::Cuboid { half_extents_m, .. }) => Some(
            segment_box_pelvis((v1, half_m, pelvis_T_1), (v2, half_extents_m, pelvis_T_2)),
        ),
        (Core::Cuboid { half_extents_m, .. }, Core::Segment { half_m, .. }) => {
            let (on_segment, on_box) =
                segment_box_pelvis((v2, half_m, pelvis_T_2), (v1, half_extents_m, pelvis_T_1));
            Some((on_box, on_segment))
        }
        (Core::Cuboid { .. }, Core::Cuboid { .. }) => None,
    }
}

/// The ends of a segment core placed by `frame_T` (which maps the volume's owning
/// frame into the target frame). A segment core's frame is a pure translation of its
/// owning frame (volume.rs).
fn segment_ends(
    v: &CollisionVolume,
    half_m: &Vector3<f64>,
    frame_T: &Isometry3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let centre = frame_T * Point3::from(v.frame_T_core.translation.vector);
    let half = frame_T.rotation * half_m;
    (centre.coords - half, centre.coords + half)
}

/// (point on the segment, point on the box), pelvis frame: the segment's ends taken
/// into the box's frame, the closed form there, the two points back.
fn segment_box_pelvis(
    (segment, half_m, pelvis_T_s): (&CollisionVolume, &Vector3<f64>, &Isometry3<f64>),
    (cuboid, half_extents_m, pelvis_T_c): (&CollisionVolume, &Vector3<f64>, &Isometry3<f64>),
) -> (Vector3<f64>, Vector3<f64>) {
    let pelvis_T_box = pelvis_T_c * cuboid.frame_T_core;
    let (a, b) = segment_ends(segment, half_m, &pelvis_T_box.inv_mul(pelvis_T_s));
    let (on_segment, on_box) = closest_points_segment_box(&a, &b, half_extents_m);
    (
        pelvis_T_box
            .transform_point(&Point3::from(on_segment))
            .coords,
        pelvis_T_box.transform_point(&Point3::from(on_box)).coords,
    )
}

/// Signed distance geometry of two cores, in the core-1 frame.
struct CoreGeometry {
    distance_m: f64,
    p1: Vector3<f64>,
    p2: Vector3<f64>,
    /// Unit, from core 2 towards core 1.
    normal: Vector3<f64>,
    degenerate: bool,
}

fn core_geometry(core1: &Core, core2: &Core, core1_T_core2: &Isometry3<f64>) -> CoreGeometry {
    let closest = closest_points(core1, core2, core1_T_core2);
    if let Some((p1, p2)) = closest {
        let delta = p1 - p2;
        let distance_m = delta.norm();
        if distance_m > TOUCH_TOL_M {
            return CoreGeometry {
                distance_m,
                p1,
                p2,
                normal: delta / distance_m,
                degenerate: false,
            };
        }
    }

    let axis = best_separating_axis(core1, core2, core1_T_core2);
    if axis.separation_m > 0.0 {
        // Separated by less than the touch tolerance, or the closest-point query failed.
        return match closest {
            Some((p1, p2)) => {
                let delta = p1 - p2;
                let distance_m = delta.norm();
                let from_points = distance_m > MIN_DIRECTION_M;
                CoreGeometry {
                    distance_m,
                    p1,
                    p2,
                    normal: if from_points {
                        delta / distance_m
                    } else {
                        axis.normal
                    },
                    degenerate: !from_points && axis.degenerate,
                }
            }
            None => {
                let (p1, p2) = support_points(core1, core2, core1_T_core2, &axis.normal);
                CoreGeometry {
                    distance_m: axis.separation_m,
                    p1,
                    p2,
                    normal: axis.normal,
                    degenerate: true,
                }
            }
        };
    }

    // Overlapping cores: the depth is exact; find witnesses on the cores moved apart.
    let shift_m = BACKOFF_M - axis.separation_m;
    let backed_off = Translation3::from(-axis.normal * shift_m) * core1_T_core2;
    let (p1, p2) = match closest_points(core1, core2, &backed_off) {
        Some((q1, q2)) => (q1, q2 + axis.normal * shift_m),
        None => support_points(core1, core2, core1_T_core2, &axis.normal),
    };
    CoreGeometry {
        distance_m: axis.separation_m,
        p1,
        p2,
        normal: axis.normal,
        degenerate: axis.degenerate,
    }
}

/// Closest points of two cores (both in the core-1 frame), `None` if parry finds none.
fn closest_points(
    core1: &Core,
    core2: &Core,
    core1_T_core2: &Isometry3<f64>,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    match (core1, core2) {
        (Core::Segment { parry: s1, .. }, Core::Segment { parry: s2, .. }) => {
            let pos12 = to_pose(core1_T_core2);
            let s2_1 = s2.transformed(&pos12);
            let (loc1, loc2) = closest_points_segment_segment_with_locations_nD(
                (&s1.a, &s1.b),
                (&s2_1.a, &s2_1.b),
            );
            Some((
                from_pvector(s1.point_at(&loc1)),
                from_pvector(s2_1.point_at(&loc2)),
            ))
        }
        (Core::Segment { half_m, .. }, Core::Cuboid { half_extents_m, .. }) => {
            let a = core1_T_core2
                .inverse_transform_vector(&(-half_m - core1_T_core2.translation.vector));
            let b = core1_T_core2
                .inverse_transform_vector(&(half_m - core1_T_core2.translation.vector));
            let (on_segment, on_box) = closest_points_segment_box(&a, &b, half_extents_m);
            Some((
                core1_T_core2.transform_vector(&on_segment) + core1_T_core2.translation.vector,
                core1_T_core2.transform_vector(&on_box) + core1_T_core2.translation.vector,
            ))
        }
        (Core::Cuboid { half_extents_m, .. }, Core::Segment { half_m, .. }) => {
            let a = core1_T_core2.transform_vector(&-half_m) + core1_T_core2.translation.vector;
            let b = core1_T_core2.transform_vector(half_m) + core1_T_core2.translation.vector;
            let (on_segment, on_box) = closest_points_segment_box(&a, &b, half_extents_m);
            Some((on_box, on_segment))
        }
        (Core::Cuboid { parry: c1, .. }, Core::Cuboid { parry: c2, .. }) => {
            gjk(&to_pose(core1_T_core2), c1, c2)
        }
    }
}

fn gjk<G1: SupportMap, G2: SupportMap>(
    pos12: &Pose,
    g1: &G1,
    g2: &G2,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let mut simplex = VoronoiSimplex::new();
    match closest_points_support_map_support_map_with_params(
        pos12,
        g1,
        g2,
        Real::MAX,
        &mut simplex,
        None,
    ) {
        // Both points are in the frame of shape 1.
        GJKResult::ClosestPoints(p1, p2, _) => Some((from_pvector(p1), from_pvector(p2))),
        _ => None,
    }
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = &iso.rotation.coords;
    Pose::from_parts(
        to_pvector(&iso.translation.vector),
        Rotation::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

fn pose_ok(iso: &Isometry3<f64>) -> bool {
    iso.translation
        .vector
        .iter()
        .all(|x| x.is_finite() && x.abs() <= MAX_POSE_TRANSLATION_M)
        && iso.rotation.coords.iter().all(|x| x.is_finite())
}

fn set_degenerate(out: &mut PairGeometry, pelvis_T_1: &Isometry3<f64>, v1: &CollisionVolume) {
    let center = pelvis_T_1 * v1.center_m();
    let center = if center.coords.iter().all(|x| x.is_finite()) {
        center
    } else {
        Point3::origin()
    };
    out.distance_m = 0.0;
    out.p1_pelvis = center;
    out.p2_pelvis = center;
    out.normal_pelvis = Vector3::z();
}
