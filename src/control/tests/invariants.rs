//! The target invariants over 10⁵ seeded ticks of glitches, holds, resumes, stale,
//! refused and poisoned inputs, obstacles appearing and vanishing (`command.rs`):
//! 1. |q* − q| ≤ q̇_max·Δt, q the snapshot the target was built from;
//! 2. |q*_k − q*_{k−1}| ≤ |q_k − q_{k−1}| + q̇_max·Δt.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::{Feed, Rig};
use crate::control::{FaultFlags as F, ObstacleBox, RejectClass, ALL_REJECT_CLASSES};
use crate::model::JointVector;
use crate::sim::rng::{seeded, RngExt};

#[test]
fn targets_stay_near_the_measured_pose_and_never_jump() {
    let mut rig = Rig::new();
    let mut rng = seeded(0x5eed_0008);
    let (lower, upper) = (
        *rig.model.robot.lower_limits_rad(),
        *rig.model.robot.upper_limits_rad(),
    );
    let mut previous: Option<(JointVector, JointVector)> = None;
    let (mut sensor_gap, mut gait_gap, mut obstacle_gap) = (0u32, 0u32, 0u32);
    let mut counts = [0u64; 8]; // published, holds, glitches, stale, rejects, poisons, gait holds, relaxed or infeasible
    let mut worst = [0.0f64; 2];
    for k in 0..100_000u32 {
        // Sensor: dropouts, glitches, refusals, poisoned and repeated sequences.
        let sensor = if sensor_gap > 0 {
            sensor_gap -= 1;
            Feed::Nothing
        } else {
            match rng.random_range(0..1000) {
                0..=7 => {
                    sensor_gap = rng.random_range(1..12);
                    Feed::Nothing
                }
                8..=37 => {
                    counts[2] += 1;
                    let mut q = rig.q;
                    let j = rng.random_range(0..12);
                    let jump =
                        rng.random_range(0.1..0.5) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    q[j] = (q[j] + jump).clamp(lower[j], upper[j]);
                    rig.sensor_seq += 1;
                    Feed::Value(rig.stamp(rig.sensor_seq), q)
                }
                38..=67 => {
                    counts[4] += 1;
                    Feed::Reject(ALL_REJECT_CLASSES[rng.random_range(0..3)])
                }
                68..=72 => {
                    counts[5] += 1;
                    Feed::Value(
                        rig.stamp(rng.random_range(rig.sensor_seq + 2000..u64::MAX)),
                        rig.q,
                    )
                }
                73..=77 => Feed::Value(rig.stamp(rig.sensor_seq), rig.q),
                _ => Feed::Good,
            }
        };
        let gait = if gait_gap > 0 {
            gait_gap -= 1;
            Feed::Nothing
        } else {
            match rng.random_range(0..1000) {
                0..=3 => {
                    gait_gap = rng.random_range(1..20);
                    Feed::Nothing
                }
                4..=13 => Feed::Reject(RejectClass::OutOfRange),
                _ => Feed::Good,
            }
        };
        if k % 250 == 0 && rig.gait.swing_leg.is_some() {
            refill_obstacles(&mut rig, &mut rng);
        }
        let obstacles = if obstacle_gap > 0 {
            obstacle_gap -= 1;
            Feed::Nothing
        } else if rng.random_range(0..1000) < 2 {
            obstacle_gap = rng.random_range(50..150);
            Feed::Nothing
        } else {
            Feed::Good
        };
        rig.deadline_missed = rng.random_range(0..1000) < 3;
        let f = rig.tick(sensor, gait, obstacles);
        // Measured q: the plant tracks the target with a little encoder noise.
        for j in 0..12 {
            rig.q[j] =
                (rig.q[j] + rng.random_range(-2e-4..2e-4)).clamp(lower[j] - 0.1, upper[j] + 0.1);
        }
        let Some(used) = rig.q_used() else {
            continue;
        };
        let target = rig.out.q_target_rad;
        counts[0] += 1;
        counts[1] += u64::from(f.contains(F::HOLD));
        counts[3] += u64::from(f.contains(F::STALE_SENSOR));
        counts[6] += u64::from(f.contains(F::NO_GAIT_REFERENCE));
        counts[7] += u64::from(f.contains(F::QP_INFEASIBLE));
        assert!(target.iter().all(|v| v.is_finite()), "tick {k}");
        for j in 0..12 {
            let limit = rig.step_limit(j);
            let off = (target[j] - used[j]).abs();
            worst[0] = worst[0].max(off / limit);
            assert!(
                off <= limit + 1e-9,
                "tick {k} joint {j}: |q* − q| = {off} > {limit} ({:?})",
                f.names()
            );
            if let Some((t_prev, q_prev)) = previous {
                let step = (target[j] - t_prev[j]).abs();
                let allowed = (used[j] - q_prev[j]).abs() + limit;
                worst[1] = worst[1].max(step - (used[j] - q_prev[j]).abs());
                assert!(
                    step <= allowed + 1e-9,
                    "tick {k} joint {j}: target step {step} > {allowed} ({:?})",
                    f.names()
                );
            }
        }
        previous = Some((target, used));
    }
    eprintln!(
        "10^5 ticks: {} published, {} holds, {} glitches, {} stale, {} refused, {} poisoned, {} without gait, {} infeasible; \
         worst |q*-q|/(qdot_max dt) {:.3}, worst target step beyond the measured motion {:.2e} rad",
        counts[0], counts[1], counts[2], counts[3], counts[4], counts[5], counts[6], counts[7], worst[0], worst[1]
    );
    assert!(
        counts[1] > 100 && counts[3] > 50 && counts[6] > 50,
        "{counts:?}: the run must exercise holds"
    );
    assert!(
        rig.sup.sensor_rejects().implausible as f64 > 0.9 * counts[2] as f64,
        "glitches refused"
    );
}

/// 0..=10 boxes in the world: some near the swing sole, some far.
fn refill_obstacles(rig: &mut Rig, rng: &mut crate::sim::rng::SeededRng) {
    let g = rig.gait;
    let Some(swing) = g.swing_leg else { return };
    let k = rig.ws.kinematics();
    let world_t_pelvis = g.world_t_support_sole * k.pelvis_T_sole(g.support_leg).inverse();
    let sole = (world_t_pelvis * k.pelvis_T_sole(swing)).translation.vector;
    rig.obstacles.clear();
    for _ in 0..rng.random_range(0..=10) {
        let near = rng.random_bool(0.5);
        let spread = if near { 0.25 } else { 50.0 };
        let p = sole
            + Vector3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(0.0..0.2),
            );
        let _ = rig.obstacles.push(ObstacleBox {
            world_t_box: Isometry3::from_parts(
                Translation3::from(p),
                UnitQuaternion::from_euler_angles(0.0, 0.0, rng.random_range(-1.0..1.0)),
            ),
            half_extents_m: Vector3::new(
                rng.random_range(0.005..0.05),
                rng.random_range(0.005..0.05),
                rng.random_range(0.01..0.1),
            ),
        });
    }
}
