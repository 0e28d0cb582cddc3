//! Support polygon of a gait sample and the ZMP stability margin: convex hull of the
//! sole rectangles on the ground (monotone chain) and the signed distance of a point
//! to its edges. Fixed capacity, no allocation, no panic: usable in metrics per tick.

use nalgebra::Vector2;

use super::foot_rectangle::FootRectangle;
use super::footstep_plan::Footstep;
use super::sample::{GaitSample, Support};

/// Most vertices a [`ConvexPolygon`] holds.
pub const MAX_VERTICES: usize = 16;

/// A convex polygon, counter-clockwise, at most [`MAX_VERTICES`] vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConvexPolygon {
    vertices: [Vector2<f64>; MAX_VERTICES],
    len: usize,
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull of `points` (Andrew's monotone chain; sorts `points` in place) into
/// `hull`, counter-clockwise without collinear vertices; returns how many vertices it
/// wrote (0 for fewer than 2 distinct points). `hull` needs 2 × `points.len()` slots;
/// a shorter one truncates, never panics. Allocation-free: the gait's support
/// polygon and the figures' outlines share it.
pub fn convex_hull_into(points: &mut [Vector2<f64>], hull: &mut [Vector2<f64>]) -> usize {
    points.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let mut k = 0usize;
    // Lower hull, then upper hull.
    for pass in 0..2 {
        let floor = if pass == 0 { 2 } else { k + 1 };
        let mut visit = |p: &Vector2<f64>, k: &mut usize| {
            while *k >= floor {
                let (Some(o), Some(a)) = (hull.get(*k - 2), hull.get(*k - 1)) else {
                    break;
                };
                if cross(o, a, p) > 0.0 {
                    break;
                }
                *k -= 1;
            }
            if let Some(slot) = hull.get_mut(*k) {
                *slot = *p;
                *k += 1;
            }
        };
        if pass == 0 {
            points.iter().for_each(|p| visit(p, &mut k));
        } else {
            points.iter().rev().skip(1).for_each(|p| visit(p, &mut k));
        }
    }
    // The last vertex written is the first one again.
    k.saturating_sub(1)
}

impl ConvexPolygon {
    /// Convex hull of `points` (collinear points dropped). `None` if there are more
    /// than [`MAX_VERTICES`] points, a non-finite one, or fewer than 3 hull vertices.
    pub fn hull_of(points: &[Vector2<f64>]) -> Option<Self> {
        let n = points.len();
        if n > MAX_VERTICES || points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
            return None;
        }
        let mut sorted = [Vector2::zeros(); MAX_VERTICES];
        sorted.get_mut(..n)?.copy_from_slice(points);
        let mut hull = [Vector2::zeros(); 2 * MAX_VERTICES];
        let len = convex_hull_into(sorted.get_mut(..n)?, &mut hull);
        if len < 3 {
            return None;
        }
        let mut vertices = [Vector2::zeros(); MAX_VERTICES];
        vertices.get_mut(..len)?.copy_from_slice(hull.get(..len)?);
        Some(ConvexPolygon { vertices, len })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        self.vertices.get(..self.len).unwrap_or(&[])
    }

    /// Signed margin of `p` (m): the smallest distance to an edge line, positive when
    /// `p` is inside (then it equals the distance to the boundary), negative outside.
    pub fn margin_m(&self, p: &Vector2<f64>) -> f64 {
        let v = self.vertices();
        v.iter()
            .zip(v.iter().cycle().skip(1))
            .map(|(a, b)| {
                let len = (b - a).norm();
                if len > 0.0 {
                    cross(a, b, p) / len
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// True when `p` is inside or on the boundary.
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        self.margin_m(p) >= 0.0
    }
}

/// Support polygon of `sample`: the support sole rectangle in single support, the hull
/// of both in double support (soles at their desired world poses).
pub fn support_polygon(sample: &GaitSample, rect: &FootRectangle) -> Option<ConvexPolygon> {
    let foot = |leg: usize| {
        sample.world_T_sole_des.get(leg).map(|t| Footstep {
            position_m: t.translation.vector.xy(),
            yaw_rad: t.rotation.euler_angles().2,
        })
    };
    let mut points = [Vector2::zeros(); 8];
    let legs: &[usize] = match sample.support {
        Support::Double => &[0, 1],
        Support::Left => &[0],
        Support::Right => &[1],
    };
    let mut n = 0;
    for &leg in legs {
        for c in rect.corners_world(&foot(leg)?) {
            *points.get_mut(n)? = c;
            n += 1;
        }
    }
    ConvexPolygon::hull_of(points.get(..n)?)
}

/// Margin (m) of the generated ZMP inside the support polygon of `sample`; negative
/// outside, `-inf` if there is no polygon.
pub fn zmp_margin_m(sample: &GaitSample, rect: &FootRectangle) -> f64 {
    support_polygon(sample, rect).map_or(f64::NEG_INFINITY, |p| p.margin_m(&sample.zmp_world_m))
}
