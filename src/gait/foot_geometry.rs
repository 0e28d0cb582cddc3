//! Planar foot and obstacle geometry for the gait generator: the paper's 0.14 × 0.09 m
//! sole rectangle, obstacle boxes standing in the world, and the test that arms
//! landing modification (paper eq 31, DESIGN.md tick step 7).
//!
//! Everything here is allocation-free and panic-free (hot path: the arming test runs
//! at every lift-off).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};

use super::foot_rectangle::FootRectangle;
use super::footstep_plan::Footstep;
use super::scenario_spec::ObstacleSpec;
use crate::collision::point_segment_distance_m;

impl FootRectangle {
    /// Centre of the rectangle in the world for a foot at `foot` (m).
    pub fn center_world_m(&self, foot: &Footstep) -> Vector2<f64> {
        foot.position_m + rotate(foot.yaw_rad, &self.center_sole_m())
    }

    /// Corners in the world, counter-clockwise, for a foot at `foot` (m).
    pub fn corners_world(&self, foot: &Footstep) -> [Vector2<f64>; 4] {
        let (x0, x1, h) = (self.x_min_m, self.x_max_m, self.half_width_m);
        [
            Vector2::new(x0, -h),
            Vector2::new(x1, -h),
            Vector2::new(x1, h),
            Vector2::new(x0, h),
        ]
        .map(|c| foot.position_m + rotate(foot.yaw_rad, &c))
    }
}

/// An obstacle box standing in the world frame (yaw only).
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleBox {
    /// Name from the scenario file.
    pub name: String,
    /// Box centre, world frame (m).
    pub center_m: Vector3<f64>,
    /// Full size along the box's own x, y, z (m).
    pub size_m: Vector3<f64>,
    /// Rotation about world z (rad).
    pub yaw_rad: f64,
}

impl ObstacleBox {
    /// From a validated scenario entry.
    pub fn from_spec(spec: &ObstacleSpec) -> Self {
        ObstacleBox {
            name: spec.name.clone(),
            center_m: Vector3::from(spec.center_m),
            size_m: Vector3::from(spec.size_m),
            yaw_rad: spec.yaw_rad,
        }
    }

    /// Pose of the box frame (at its centre) in the world.
    pub fn world_t_box(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.center_m),
            UnitQuaternion::from_euler_angles(0.0, 0.0, self.yaw_rad),
        )
    }

    /// Half extents along the box axes (m).
    pub fn half_extents_m(&self) -> Vector3<f64> {
        0.5 * self.size_m
    }

    /// Footprint corners in the world xy plane, counter-clockwise (m).
    pub fn footprint_world(&self) -> [Vector2<f64>; 4] {
        let (hx, hy) = (0.5 * self.size_m.x, 0.5 * self.size_m.y);
        let c = self.center_m.xy();
        [
            Vector2::new(-hx, -hy),
            Vector2::new(hx, -hy),
            Vector2::new(hx, hy),
            Vector2::new(-hx, hy),
        ]
        .map(|p| c + rotate(self.yaw_rad, &p))
    }

    /// Height range `(bottom, top)` of the box (m, world z).
    pub fn z_range_m(&self) -> (f64, f64) {
        (
            self.center_m.z - 0.5 * self.size_m.z,
            self.center_m.z + 0.5 * self.size_m.z,
        )
    }
}

/// Whether a foot landing at `landing` would come within `margin_m` of any obstacle:
/// the sole rectangle inflated by `margin_m` meets an obstacle footprint, and the
/// obstacle reaches below the foot's top plus the margin. Arms landing modification.
pub fn landing_near_obstacle(
    rect: &FootRectangle,
    landing: &Footstep,
    obstacles: &[ObstacleBox],
    margin_m: f64,
) -> bool {
    let foot = rect.corners_world(landing);
    obstacles.iter().any(|o| {
        let (bottom_m, top_m) = o.z_range_m();
        if bottom_m > rect.height_m + margin_m || top_m < -margin_m {
            return false;
        }
        let d = rectangle_distance_m(&foot, &o.footprint_world());
        d <= 0.0 || d < margin_m
    })
}

/// Euclidean distance between two convex polygons (m); 0 when they overlap.
pub fn rectangle_distance_m(a: &[Vector2<f64>], b: &[Vector2<f64>]) -> f64 {
    if !separated(a, b) && !separated(b, a) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (p, q) in [(a, b), (b, a)] {
        for v in p {
            for (s0, s1) in edges(q) {
                best = best.min(point_segment_distance_m(v, &s0, &s1));
            }
        }
    }
    best
}

/// True if some edge normal of `a` separates `a` from `b` (separating axis test).
fn separated(a: &[Vector2<f64>], b: &[Vector2<f64>]) -> bool {
    edges(a).any(|(s0, s1)| {
        let e = s1 - s0;
        let axis = Vector2::new(-e.y, e.x);
        let (amin, amax) = project(a, &axis);
        let (bmin, bmax) = project(b, &axis);
        amax < bmin || bmax < amin
    })
}

fn project(points: &[Vector2<f64>], axis: &Vector2<f64>) -> (f64, f64) {
    points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = p.dot(axis);
            (lo.min(d), hi.max(d))
        })
}

/// Closed polygon edges `(v_i, v_{i+1})`.
fn edges(poly: &[Vector2<f64>]) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>)> + '_ {
    poly.iter()
        .zip(poly.iter().cycle().skip(1))
        .map(|(a, b)| (*a, *b))
}

/// Rotates a planar vector by `yaw_rad` about z.
pub fn rotate(yaw_rad: f64, v: &Vector2<f64>) -> Vector2<f64> {
    let (s, c) = yaw_rad.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}
