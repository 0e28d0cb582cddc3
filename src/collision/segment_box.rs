//! Exact closest points of a segment and a box, in closed form.
//!
//! Along the segment p(t) = a + t (b − a), t ∈ [0, 1], the squared distance to the box
//! Σᵢ max(0, |pᵢ(t)| − hᵢ)² is a quadratic in t between the (at most six) parameters where
//! the segment crosses a face plane. The piece holding the minimum is found from the sign
//! of the slope at those parameters and minimised exactly, so the distance is exact to
//! rounding. Fixed-size arrays only: no allocation, no panic.

use nalgebra::Vector3;

/// Closest points of the segment a–b and the axis-aligned box of `half_extents` centred on
/// the origin, all in the box frame: (point on the segment, point on the box). The two
/// coincide when the segment touches or enters the box.
pub(super) fn closest_points_segment_box(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    half_extents: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let d = b - a;
    // Interval ends: 0, every face-plane crossing strictly inside, 1. Unused slots stay at
    // 1 and become empty intervals at the end.
    let mut ends = [1.0_f64; 8];
    let mut slots = ends.iter_mut();
    if let Some(first) = slots.next() {
        *first = 0.0;
    }
    for ((&ai, &di), &hi) in a.iter().zip(d.iter()).zip(half_extents.iter()) {
        if di != 0.0 {
            for plane in [-hi, hi] {
                let t = (plane - ai) / di;
                if t > 0.0 && t < 1.0 {
                    if let Some(slot) = slots.next() {
                        *slot = t;
                    }
                }
            }
        }
    }
    ends.sort_unstable_by(f64::total_cmp);

    // The squared distance to a convex set is convex and C¹, so its derivative
    // 2 (p − clamp(p))·d is nondecreasing: the minimum is at 0, at 1, or inside the first
    // interval whose right end has a nonnegative slope.
    let mut best_t = 1.0;
    let mut lo = 0.0;
    for &hi in &ends {
        if slope(a, &d, half_extents, hi) >= 0.0 {
            best_t = if hi > lo {
                piece_minimiser(a, &d, half_extents, lo, hi)
            } else {
                hi
            };
            break;
        }
        lo = hi;
    }
    let on_segment = a + d * best_t;
    let on_box = on_segment.zip_map(half_extents, |x, h| x.clamp(-h, h));
    (on_segment, on_box)
}

/// Minimiser over [lo, hi] of the quadratic piece of the squared distance whose active
/// faces are those outside of which the segment lies at the middle of the interval.
fn piece_minimiser(
    a: &Vector3<f64>,
    d: &Vector3<f64>,
    half_extents: &Vector3<f64>,
    lo: f64,
    hi: f64,
) -> f64 {
    let mid = 0.5 * (lo + hi);
    // Σ (offsetᵢ + t dᵢ)² over active axes = q2 t² + q1 t + const.
    let (mut q2, mut q1) = (0.0, 0.0);
    for ((&ai, &di), &hi_extent) in a.iter().zip(d.iter()).zip(half_extents.iter()) {
        let x = ai + mid * di;
        let offset = if x > hi_extent {
            ai - hi_extent
        } else if x < -hi_extent {
            ai + hi_extent
        } else {
            continue;
        };
        q2 += di * di;
        q1 += 2.0 * di * offset;
    }
    if q2 > 0.0 {
        (-q1 / (2.0 * q2)).clamp(lo, hi)
    } else {
        lo
    }
}

/// Half the derivative of the squared distance along the segment at parameter t.
fn slope(a: &Vector3<f64>, d: &Vector3<f64>, half_extents: &Vector3<f64>, t: f64) -> f64 {
    let p = a + d * t;
    let outside = p.zip_map(half_extents, |x, h| x - x.clamp(-h, h));
    outside.dot(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::{Pose, Vector};
    use parry3d_f64::query;
    use parry3d_f64::shape::{Cuboid, Segment};
    use proptest::prelude::*;

    fn vector(limit: f64) -> impl Strategy<Value = Vector3<f64>> {
        (-limit..limit, -limit..limit, -limit..limit).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    fn half_extents() -> impl Strategy<Value = Vector3<f64>> {
        let h = || prop_oneof![1 => Just(0.0), 3 => 0.001..0.1];
        (h(), h(), h()).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1024))]

        #[test]
        fn agrees_with_parry_distance(a in vector(0.3), b in vector(0.3), h in half_extents()) {
            let (on_segment, on_box) = closest_points_segment_box(&a, &b, &h);
            let ours = (on_segment - on_box).norm();
            let segment = Segment::new(Vector::new(a.x, a.y, a.z), Vector::new(b.x, b.y, b.z));
            let cuboid = Cuboid::new(Vector::new(h.x, h.y, h.z));
            let parry = query::distance(&Pose::IDENTITY, &segment, &Pose::IDENTITY, &cuboid).unwrap().distance;
            prop_assert!((ours - parry).abs() <= 1e-9, "ours {} parry {}", ours, parry);
            // The points are on their shapes.
            let t = (on_segment - a).dot(&(b - a)) / (b - a).norm_squared().max(1e-300);
            prop_assert!(((a + (b - a) * t) - on_segment).norm() <= 1e-12);
            prop_assert!(on_box.iter().zip(h.iter()).all(|(x, e)| x.abs() <= *e + 1e-15));
        }
    }
}
