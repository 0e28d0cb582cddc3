//! Clipping to the plot: plotters pins points outside a chart's ranges to its border,
//! so lines and shapes that may leave the plot are cut to it before drawing.

use super::outline::P2;

/// Splits a polyline where it leaves `lo..=hi` in y (interpolating the crossings) or
/// has a non-finite point; returns the pieces inside. Plotters pins points outside
/// the range to the border, so lines must be clipped before drawing.
pub(crate) fn clip_runs(points: &[(f64, Option<f64>)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let flush = |cur: &mut Vec<(f64, f64)>, runs: &mut Vec<Vec<(f64, f64)>>| {
        if cur.len() >= 2 {
            runs.push(std::mem::take(cur));
        }
        cur.clear();
    };
    let valid = |p: &(f64, Option<f64>)| {
        p.1.filter(|y| y.is_finite() && p.0.is_finite())
            .map(|y| (p.0, y))
    };
    for pair in points.windows(2) {
        let (Some(a), Some(b)) = (valid(&pair[0]), valid(&pair[1])) else {
            flush(&mut cur, &mut runs);
            continue;
        };
        let Some((t0, t1)) = band_interval(a.1, b.1, lo, hi) else {
            flush(&mut cur, &mut runs);
            continue;
        };
        // Exact end points where the segment does not cross a border.
        let at = |t: f64| {
            if t <= 0.0 {
                a
            } else if t >= 1.0 {
                b
            } else {
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            }
        };
        if t0 > 0.0 || cur.is_empty() {
            flush(&mut cur, &mut runs);
            cur.push(at(t0));
        }
        cur.push(at(t1));
        if t1 < 1.0 {
            flush(&mut cur, &mut runs);
        }
    }
    flush(&mut cur, &mut runs);
    runs
}

/// Parameter interval `[t0, t1]` ⊂ [0, 1] of the segment from height `ya` to `yb` that
/// lies within `lo..=hi` (Liang-Barsky in one axis); `None` if it misses the band.
fn band_interval(ya: f64, yb: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let dy = yb - ya;
    if dy == 0.0 {
        return (ya >= lo && ya <= hi).then_some((0.0, 1.0));
    }
    let (ta, tb) = ((lo - ya) / dy, (hi - ya) / dy);
    let (t0, t1) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
    (t0 <= t1).then_some((t0, t1))
}

/// Clips the convex polygon `poly` to the box `x` × `y` (Sutherland-Hodgman); empty
/// when it lies outside. Plotters pins points outside a chart to its border, so
/// shapes are clipped before drawing.
pub(crate) fn clip_to_box(poly: &[P2], x: (f64, f64), y: (f64, f64)) -> Vec<P2> {
    // Each border as (axis, bound, keep-if-greater).
    let borders = [
        (0, x.0, true),
        (0, x.1, false),
        (1, y.0, true),
        (1, y.1, false),
    ];
    let mut out: Vec<P2> = poly.to_vec();
    for (axis, bound, greater) in borders {
        let inside = |p: &P2| {
            if greater {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let input = std::mem::take(&mut out);
        for (i, cur) in input.iter().enumerate() {
            let prev = input[(i + input.len() - 1) % input.len()];
            let cross = |a: &P2, b: &P2| {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            };
            match (inside(&prev), inside(cur)) {
                (true, true) => out.push(*cur),
                (true, false) => out.push(cross(&prev, cur)),
                (false, true) => {
                    out.push(cross(&prev, cur));
                    out.push(*cur);
                }
                (false, false) => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::outline::{convex_hull, signed_distance};
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Clipped pieces stay inside the band, and every inside sample is kept.
        #[test]
        fn clip_runs_stay_inside(ys in prop::collection::vec(prop::option::weighted(0.9, -2.0..2.0f64), 2..60)) {
            let pts: Vec<(f64, Option<f64>)> = ys.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect();
            let runs = clip_runs(&pts, -1.0, 1.0);
            for p in runs.iter().flatten() {
                prop_assert!(p.1 >= -1.0 - 1e-12 && p.1 <= 1.0 + 1e-12);
            }
            for (i, y) in ys.iter().enumerate() {
                let neighbours_inside = [i.checked_sub(1), Some(i + 1)].iter().flatten()
                    .any(|&j| ys.get(j).copied().flatten().is_some());
                if let Some(y) = y.filter(|y| y.abs() <= 1.0) {
                    if neighbours_inside {
                        prop_assert!(runs.iter().flatten().any(|p| p.0 == i as f64 && p.1 == y));
                    }
                }
            }
        }

        /// Clipped vertices lie in the box, and hull points inside the box stay inside
        /// the clipped polygon.
        #[test]
        fn clipped_polygon_is_in_box(p in prop::collection::vec([-2.0..2.0f64, -2.0..2.0f64], 3..10),
                                     probe in [-1.0..1.0f64, -1.0..1.0f64]) {
            let hull = convex_hull(&p);
            prop_assume!(hull.len() >= 3);
            let c = clip_to_box(&hull, (-1.0, 1.0), (-1.0, 1.0));
            for v in &c {
                prop_assert!(v[0].abs() <= 1.0 + 1e-9 && v[1].abs() <= 1.0 + 1e-9);
            }
            if signed_distance(&hull, &probe) < -1e-6 {
                prop_assert!(c.len() >= 3);
                prop_assert!(signed_distance(&convex_hull(&c), &probe) <= 1e-6);
            }
        }
    }
}
