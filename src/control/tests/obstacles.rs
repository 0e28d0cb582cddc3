//! Obstacle slots: the nearest to the swing leg are kept, far ones culled, never a hold.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::Rig;
use crate::control::{FaultFlags as F, ObstacleBox};

fn box_at(p: Vector3<f64>) -> ObstacleBox {
    ObstacleBox {
        world_t_box: Isometry3::from_parts(Translation3::from(p), UnitQuaternion::identity()),
        half_extents_m: Vector3::new(0.01, 0.01, 0.05),
    }
}

fn swing_sole_world(rig: &Rig) -> Vector3<f64> {
    let g = &rig.gait;
    let k = rig.ws.kinematics();
    let world_t_pelvis = g.world_t_support_sole * k.pelvis_T_sole(g.support_leg).inverse();
    (world_t_pelvis * k.pelvis_T_sole(g.swing_leg.unwrap()))
        .translation
        .vector
}

#[test]
fn the_nearest_obstacles_to_the_swing_leg_take_the_slots() {
    let mut rig = Rig::new();
    rig.until_swing();
    let slots = rig.model.max_obstacles;
    assert_eq!(slots, 8);
    let sole = swing_sole_world(&rig);
    // 12 boxes ahead of the swing sole, published farthest first: 0.60, 0.56, … 0.16 m.
    let n = 12;
    for i in 0..n {
        let ahead = 0.16 + 0.04 * (n - 1 - i) as f64;
        rig.obstacles
            .push(box_at(sole + Vector3::new(ahead, 0.0, 0.05)));
    }
    let f = rig.good();
    assert!(f.contains(F::OBSTACLES_TRUNCATED), "{:?}", f.names());
    assert!(!f.contains(F::HOLD));
    assert_eq!(rig.out.report.obstacles_used, slots);
    let mut kept: Vec<usize> = rig.ws.slot_obstacle[..slots].to_vec();
    kept.sort_unstable();
    assert_eq!(
        kept,
        (n - slots..n).collect::<Vec<_>>(),
        "the last published are the nearest"
    );
    assert_eq!(rig.ws.slot_obstacle[0], n - 1, "slot 0 holds the nearest");
    // Fewer than the slots: no truncation.
    rig.obstacles.clear();
    for i in 0..3 {
        rig.obstacles.push(box_at(
            sole + Vector3::new(0.2 + 0.05 * i as f64, 0.0, 0.05),
        ));
    }
    let f = rig.good();
    assert!(!f.contains(F::OBSTACLES_TRUNCATED));
    assert_eq!(rig.out.report.obstacles_used, 3);
}

#[test]
fn an_obstacle_out_of_reach_is_culled_without_a_hold() {
    let mut rig = Rig::new();
    rig.until_swing();
    let sole = swing_sole_world(&rig);
    // Within the wire's ±1000 m bound but far out of the legs' reach.
    rig.obstacles.push(box_at(Vector3::new(999.0, -999.0, 0.5)));
    rig.obstacles
        .push(box_at(sole + Vector3::new(0.2, 0.0, 0.05)));
    rig.obstacles
        .push(box_at(sole + Vector3::new(0.0, 0.0, 5.0)));
    for _ in 0..20 {
        let f = rig.good();
        if rig.gait.swing_leg.is_none() {
            continue;
        }
        assert!(
            !f.intersects(F::HOLD | F::NON_FINITE | F::OBSTACLES_TRUNCATED),
            "{:?}",
            f.names()
        );
        assert_eq!(rig.out.report.obstacles_used, 1, "only the near one");
        assert_eq!(rig.ws.slot_obstacle[0], 1);
    }
    let reach = rig.model.obstacle_reach_m;
    eprintln!("obstacle reach {reach:.3} m");
    assert!(reach > 0.5 && reach < 1.5, "{reach}");
}

#[test]
fn the_controller_arms_landing_modification_on_its_own_obstacles() {
    let mut rig = Rig::new();
    rig.until_swing();
    let g = rig.gait;
    assert!(!g.landing_modification_armed, "the gait knows no obstacle");
    let [x, y] = g.world_landing_xy_m;
    let z = g.world_t_support_sole.translation.vector.z;
    // A box on the planned landing point: eq 31 runs this swing.
    rig.obstacles.push(box_at(Vector3::new(x, y, z + 0.05)));
    rig.good();
    assert!(rig.out.landing_active, "armed by the controller");
    let step = rig.out.landing_step_index;
    // It stays armed for the rest of the swing even when the box goes away.
    rig.obstacles.clear();
    rig.good();
    if rig.gait.swing_leg.is_some() && rig.gait.step_index == step {
        assert!(rig.out.landing_active);
    }
    // A box well clear of the landing (0.3 m to the side) does not arm the next swing.
    let mut rig = Rig::new();
    rig.until_swing();
    let [x, y] = rig.gait.world_landing_xy_m;
    rig.obstacles.push(box_at(Vector3::new(x, y + 0.3, 0.05)));
    rig.good();
    assert!(!rig.out.landing_active);
}
