//! Penetration depth and direction of two touching or overlapping cores (separating-axis test).
//!
//! Used only when the closest-point query finds the cores touching or overlapping. The
//! cores are polytopes (segments, boxes), so the candidate axes below contain every face
//! normal of their Minkowski difference and the largest projected separation is exactly
//! minus the penetration depth (an EPA without its heap-allocated polytope).

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::volume::Core;

/// Two separations closer than this (m) are a tie.
const TIE_M: f64 = 1.0e-12;
/// Cross products of unit edge directions shorter than this are parallel edges.
const MIN_CROSS_NORM: f64 = 1.0e-9;
/// Segments shorter than this (m) have no direction.
const MIN_SEGMENT_HALF_M: f64 = 1.0e-12;

/// The best separating axis of two cores, in the core-1 frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct SatAxis {
    /// Largest separation (m) of the projections over the candidate axes: for overlapping
    /// cores it is exactly minus the penetration depth; for separated cores a lower bound
    /// on their distance.
    pub separation_m: f64,
    /// Unit axis from core 2 towards core 1 (core-1 frame).
    pub normal: Vector3<f64>,
    /// The axis was an arbitrary choice: a tie between directions, or no direction at all.
    pub degenerate: bool,
}

/// Best separating axis of `core1` (at the identity) and `core2` (at `core1_T_core2`).
pub(super) fn best_separating_axis(
    core1: &Core,
    core2: &Core,
    core1_T_core2: &Isometry3<f64>,
) -> SatAxis {
    let rotation_12 = *core1_T_core2.rotation.to_rotation_matrix().matrix();
    // Centre of core 1 minus centre of core 2, in the core-1 frame.
    let center_offset = -core1_T_core2.translation.vector;
    let mut dirs1 = [Vector3::zeros(); 3];
    let mut dirs2 = [Vector3::zeros(); 3];
    let count1 = edge_directions(core1, &Matrix3::identity(), &mut dirs1);
    let count2 = edge_directions(core2, &rotation_12, &mut dirs2);

    let mut best = Best::default();
    let mut consider = |axis: &Vector3<f64>| {
        let separation = center_offset.dot(axis).abs()
            - half_width(core1, axis)
            - half_width(core2, &rotation_12.tr_mul(axis));
        best.consider(axis, &center_offset, separation);
    };
    for axis in dirs1.iter().take(count1).chain(dirs2.iter().take(count2)) {
        consider(axis);
    }
    let mut crossed = false;
    for u1 in dirs1.iter().take(count1) {
        for u2 in dirs2.iter().take(count2) {
            let cross = u1.cross(u2);
            let norm = cross.norm();
            if norm > MIN_CROSS_NORM {
                consider(&(cross / norm));
                crossed = true;
            }
        }
    }

    let both_segments =
        matches!(core1, Core::Segment { .. }) && matches!(core2, Core::Segment { .. });
    let mut arbitrary = false;
    if both_segments && !crossed {
        // Parallel segments, or a point: their Minkowski difference is a segment or a point,
        // which any perpendicular separates.
        let line = dirs1
            .iter()
            .take(count1)
            .chain(dirs2.iter().take(count2))
            .next()
            .copied();
        match line {
            Some(line) => {
                let off_line = center_offset - line * center_offset.dot(&line);
                let off_norm = off_line.norm();
                if off_norm > TIE_M {
                    consider(&(off_line / off_norm));
                } else {
                    consider(&any_perpendicular(&line));
                    arbitrary = true;
                }
            }
            None => {
                let norm = center_offset.norm();
                if norm > TIE_M {
                    consider(&(center_offset / norm));
                } else {
                    consider(&Vector3::z());
                    arbitrary = true;
                }
            }
        }
    }

    match best.axis {
        Some(normal) => SatAxis {
            separation_m: best.separation_m,
            normal,
            degenerate: best.tied || arbitrary || center_offset.dot(&normal).abs() <= TIE_M,
        },
        None => SatAxis {
            separation_m: 0.0,
            normal: Vector3::z(),
            degenerate: true,
        },
    }
}

/// Running maximum of the separation over the candidate axes.
#[derive(Default)]
struct Best {
    separation_m: f64,
    axis: Option<Vector3<f64>>,
    tied: bool,
}

impl Best {
    fn consider(&mut self, axis: &Vector3<f64>, center_offset: &Vector3<f64>, separation_m: f64) {
        let oriented = if center_offset.dot(axis) >= 0.0 {
            *axis
        } else {
            -axis
        };
        match self.axis {
            Some(best) if separation_m <= self.separation_m + TIE_M => {
                if separation_m >= self.separation_m - TIE_M
                    && best.dot(&oriented).abs() < 1.0 - MIN_CROSS_NORM
                {
                    self.tied = true;
                }
            }
            _ => {
                self.separation_m = separation_m;
                self.axis = Some(oriented);
                self.tied = false;
            }
        }
    }
}

/// Unit edge directions of a core, rotated by `rotation` into the core-1 frame; returns the count.
fn edge_directions(core: &Core, rotation: &Matrix3<f64>, out: &mut [Vector3<f64>; 3]) -> usize {
    match core {
        Core::Cuboid { .. } => {
            for (slot, column) in out.iter_mut().zip(rotation.column_iter()) {
                *slot = column.into_owned();
            }
            3
        }
        Core::Segment { half_m, .. } => {
            let norm = half_m.norm();
            match out.first_mut() {
                Some(slot) if norm > MIN_SEGMENT_HALF_M => {
                    *slot = rotation * (half_m / norm);
                    1
                }
                _ => 0,
            }
        }
    }
}

/// Half-width (m) of the core's projection on the unit `axis_core` (core frame).
fn half_width(core: &Core, axis_core: &Vector3<f64>) -> f64 {
    match core {
        Core::Segment { half_m, .. } => half_m.dot(axis_core).abs(),
        Core::Cuboid { half_extents_m, .. } => half_extents_m.dot(&axis_core.abs()),
    }
}

/// A unit vector perpendicular to the unit `line`.
fn any_perpendicular(line: &Vector3<f64>) -> Vector3<f64> {
    let least_aligned = if line.x.abs() <= line.y.abs() && line.x.abs() <= line.z.abs() {
        Vector3::x()
    } else if line.y.abs() <= line.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let perpendicular = line.cross(&least_aligned);
    let norm = perpendicular.norm();
    if norm > 0.0 {
        perpendicular / norm
    } else {
        Vector3::z()
    }
}

/// Support points of the cores (core-1 frame): core 1 furthest along −normal, core 2 along
/// +normal. Zero components pick the middle of a face, not a corner.
pub(super) fn support_points(
    core1: &Core,
    core2: &Core,
    core1_T_core2: &Isometry3<f64>,
    normal: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let p1 = local_support(core1, &-normal);
    let dir2 = core1_T_core2.rotation.inverse_transform_vector(normal);
    let p2 = core1_T_core2.transform_vector(&local_support(core2, &dir2))
        + core1_T_core2.translation.vector;
    (p1, p2)
}

fn local_support(core: &Core, dir: &Vector3<f64>) -> Vector3<f64> {
    match core {
        Core::Segment { half_m, .. } => {
            let along = half_m.dot(dir);
            if along > 0.0 {
                *half_m
            } else if along < 0.0 {
                -half_m
            } else {
                Vector3::zeros()
            }
        }
        Core::Cuboid { half_extents_m, .. } => half_extents_m.zip_map(dir, |h, d| {
            if d > 0.0 {
                h
            } else if d < 0.0 {
                -h
            } else {
                0.0
            }
        }),
    }
}
