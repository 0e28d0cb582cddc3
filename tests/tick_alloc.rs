//! A counting global allocator around 12,000 ticks with obstacles appearing and
//! vanishing, constraints switching on and off, NaN inputs and an infeasible
//! problem: no tick allocates, except inside the Clarabel call (counted per solve).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{
    tick, ControllerModel, FaultFlags, GaitInput, ObstacleBox, ObstacleSet, TickInputs, TickOutput,
    TickWorkspace,
};
use sidestep::model::{forward_kinematics, KinematicsWorkspace};
use sidestep::qp::tasks::Twist;
use sidestep::qp::SolvePath;

struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticks_allocate_only_inside_clarabel() {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    let mut ws = TickWorkspace::new(&model).unwrap();
    let mut out = TickOutput::new(model.n_rows());
    let mut kin = KinematicsWorkspace::new(&model.robot);
    let mut q = model.stance_rad;
    forward_kinematics(&model.robot, &mut kin, &q);
    let stance = [*kin.pelvis_T_sole(0), *kin.pelvis_T_sole(1)];
    // The world frame is the left (support) sole frame.
    let world_t_support = Isometry3::identity();
    let support_t_pelvis = stance[0].inverse();
    let mut obstacles = ObstacleSet::default();
    let mut nan_q = q;
    nan_q[4] = f64::NAN;

    let (mut ticks, mut clarabel_ticks, mut clarabel_allocs, mut other_allocs) =
        (0u64, 0u64, 0u64, 0u64);
    let (mut holds, mut infeasible, mut nan_holds, mut max_obstacles_seen) = (0, 0, 0, 0);
    let (mut obstacle_rows_on, mut rows_active, mut switches, mut last_in_qp) = (0, 0, 0, 0usize);
    for k in 0..12_000u32 {
        let t = f64::from(k) * model.period_s;
        // A slow figure of eight for the right foot around its stance, relaxed in x, y.
        let phase = t * 1.3;
        let offset = Vector3::new(0.05 * phase.sin(), 0.09 * (0.5 * phase).sin() + 0.03, 0.03);
        let right = Isometry3::from_parts(
            Translation3::from(stance[1].translation.vector + offset),
            stance[1].rotation,
        );
        let mut relaxed = Twist::repeat(1.0);
        relaxed[0] = 0.05;
        relaxed[1] = 0.05;
        let gait = GaitInput {
            swing_leg: Some(1),
            support_leg: 0,
            pelvis_t_sole_des: [stance[0], right],
            sole_twist_des: [Twist::zeros(); 2],
            w_e: [Twist::repeat(1.0), relaxed],
            world_t_support_sole: world_t_support,
            step_index: k / 1000,
            landing_modification_armed: (k / 500) % 2 == 0,
            world_landing_xy_m: [5.0, 5.0],
        };
        // Obstacles appear and vanish: 0..=5 boxes in front of the right foot, some near.
        obstacles.clear();
        let n = ((k / 300) % 6) as usize;
        for i in 0..n {
            let p_pelvis =
                stance[1].translation.vector + Vector3::new(0.15 + 0.03 * i as f64, 0.0, 0.0);
            let world_p = support_t_pelvis * nalgebra::Point3::from(p_pelvis);
            obstacles.push(ObstacleBox {
                world_t_box: Isometry3::from_parts(
                    Translation3::from(world_p.coords),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1 * i as f64),
                ),
                half_extents_m: Vector3::new(0.01, 0.02, 0.09),
            });
        }
        max_obstacles_seen = max_obstacles_seen.max(obstacles.len());
        // Every 997th tick: an obstacle through the swing foot, deep enough to be infeasible.
        let infeasible_tick = k % 997 == 500;
        if infeasible_tick {
            obstacles.clear();
            let foot = support_t_pelvis * kin.pelvis_T_sole(1);
            obstacles.push(ObstacleBox {
                world_t_box: Isometry3::from_parts(foot.translation, UnitQuaternion::identity()),
                half_extents_m: Vector3::new(0.3, 0.3, 0.3),
            });
        }
        let nan_tick = k % 1009 == 7;
        let inputs = TickInputs {
            q_rad: Some(if nan_tick { &nan_q } else { &q }),
            gait: Some(&gait),
            obstacles: &obstacles,
            input_faults: FaultFlags::NONE,
        };

        let before = ALLOCATIONS.load(Ordering::Relaxed);
        tick(&model, &mut ws, &inputs, &mut out);
        let allocs = ALLOCATIONS.load(Ordering::Relaxed) - before;

        ticks += 1;
        // A tick whose warm start was refused calls Clarabel (path Clarabel, or Failed after it).
        let reached_clarabel =
            out.report.qp.iterations > 0 || out.report.qp.path == SolvePath::Clarabel;
        if reached_clarabel {
            clarabel_ticks += 1;
            clarabel_allocs += allocs;
        } else {
            other_allocs += allocs;
        }
        assert!(out.q_target_rad.iter().all(|v| v.is_finite()), "tick {k}");
        let in_qp = out.report.row_in_qp.iter().filter(|b| **b).count();
        if out.report.row_in_qp[model.self_pair_count..]
            .iter()
            .any(|b| *b)
        {
            obstacle_rows_on += 1;
        }
        if out.report.row_active.iter().any(|b| *b) {
            rows_active += 1;
        }
        if in_qp != last_in_qp {
            switches += 1;
            last_in_qp = in_qp;
        }
        let f = out.report.faults;
        if f.contains(FaultFlags::HOLD) {
            holds += 1;
        }
        if f.contains(FaultFlags::QP_INFEASIBLE) {
            infeasible += 1;
        }
        if nan_tick {
            assert!(
                f.contains(FaultFlags::NON_FINITE | FaultFlags::HOLD),
                "tick {k}: {:?}",
                f.names()
            );
            nan_holds += 1;
        }
        if !f.contains(FaultFlags::HOLD) {
            q = out.q_target_rad;
            forward_kinematics(&model.robot, &mut kin, &q);
        }
    }
    println!(
        "ticks {ticks}: {clarabel_ticks} reached Clarabel with {clarabel_allocs} allocations \
         ({:.2} per Clarabel tick); {} other ticks with {other_allocs} allocations; \
         holds {holds}, infeasible {infeasible}, NaN holds {nan_holds}, up to {max_obstacles_seen} obstacles; \
         obstacle rows in the QP on {obstacle_rows_on} ticks, some row active on {rows_active}, \
         {switches} changes of the constraint set",
        clarabel_allocs as f64 / clarabel_ticks.max(1) as f64,
        ticks - clarabel_ticks
    );
    assert!(ticks >= 10_000);
    assert!(
        infeasible >= 10,
        "the infeasible ticks were not infeasible ({infeasible})"
    );
    assert!(nan_holds >= 10);
    assert!(max_obstacles_seen == 5);
    assert!(obstacle_rows_on > 1000 && rows_active > 1000 && switches > 100);
    assert_eq!(
        other_allocs, 0,
        "ticks that never reached Clarabel allocated"
    );
}
