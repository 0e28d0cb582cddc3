//! `check-config` and `kinematics`: look at the model without running anything.

use std::path::PathBuf;

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{ControllerModel, PARTS};
use sidestep::model::{
    forward_kinematics, leg_manipulability, sole_jacobians, JointVector, KinematicsWorkspace,
};

use crate::volume_table::volume_table;

pub fn check_config(file: Option<PathBuf>) -> Result<(), String> {
    let path = file.unwrap_or_else(default_config_path);
    let loaded = load_controller_config(&path).map_err(|e| e.to_string())?;
    let model = ControllerModel::from_config(&loaded).map_err(|e| e.to_string())?;
    let robot = &model.robot;
    println!("config {} OK", path.display());
    println!("urdf   {}", loaded.urdf_path.display());
    println!("period {} ms", model.period_s * 1e3);
    println!("\njoints");
    println!(
        "  {:>2} {:<10} {:>11} {:>11} {:>18}",
        "q", "name", "lower (rad)", "upper (rad)", "|q̇| limit (rad/s)"
    );
    for (i, name) in robot.joint_names().iter().enumerate() {
        println!(
            "  {i:2} {name:<10} {:>+11.4} {:>+11.4} {:>18.2}",
            robot.lower_limits_rad()[i],
            robot.upper_limits_rad()[i],
            model.velocity_limit_rad_s[i]
        );
    }
    print_chains(&loaded, &model);
    println!("\ncollision volumes (outside = core swept by the radius)");
    for line in volume_table(&model, robot) {
        println!("{line}");
    }
    let parts: Vec<&str> = model.obstacle_parts.iter().map(|p| PARTS[*p]).collect();
    println!(
        "\nQP rows: {} = {} self pairs + {} obstacles x {} parts of the swing leg ({})",
        model.n_rows(),
        model.self_pair_count,
        model.max_obstacles,
        parts.len(),
        parts.join(", ")
    );
    for i in 0..model.self_pair_count {
        println!("  row {i:2}: {}", model.row_name(i));
    }
    let (d, j) = (&model.damper, &model.joint_damper);
    println!("\nsettings");
    let rows = [
        (
            "velocity damper (eq 21)",
            format!(
                "xi {} m/s, d_s {} mm, d_i {} mm",
                d.xi_m_s,
                d.d_s_m * 1e3,
                d.d_i_m * 1e3
            ),
        ),
        (
            "joint-limit damper (eq 25-27)",
            format!(
                "xi_q {} rad/s, q_s {} rad, q_i {} rad",
                j.xi_q_rad_s, j.q_s_rad, j.q_i_rad
            ),
        ),
        (
            "obstacle reach",
            format!("{:.0} mm from the pelvis", model.obstacle_reach_m * 1e3),
        ),
        (
            "QP solver",
            format!(
                "{:?} backend, Clarabel max_iter {}",
                model.solver.backend, model.solver.max_iter
            ),
        ),
    ];
    for (name, value) in rows {
        println!("  {name:<30} {value}");
    }
    Ok(())
}

/// Each leg's chain as the URDF gives it (joint, axis) and its sole (URDF link plus
/// offset), with the sole's pose at the stance.
fn print_chains(loaded: &sidestep::config::LoadedConfig, model: &ControllerModel) {
    let robot = &model.robot;
    let mut ws = KinematicsWorkspace::new(robot);
    forward_kinematics(robot, &mut ws, &model.stance_rad);
    let base = robot.link_name(sidestep::model::LinkId(0));
    for (leg, spec) in loaded.config.robot.legs.iter().enumerate().take(2) {
        println!("\n{} leg chain: {base}", spec.name);
        for (index, name) in robot.leg_joints(leg).zip(&spec.joints) {
            let axis = robot.joint_axis(index).unwrap_or_default();
            println!(
                "  -> {name} (axis {:+.3} {:+.3} {:+.3})",
                axis.x, axis.y, axis.z
            );
        }
        let sole = robot.sole_link(leg);
        let offset = robot.parent_T_link(sole);
        if robot.link_name(sole) == spec.sole_frame {
            println!("  -> sole: URDF link {}", spec.sole_frame);
        } else {
            let t = offset.translation.vector;
            let (r, p, y) = offset.rotation.euler_angles();
            println!(
                "  -> sole: URDF link {} + offset xyz [{:.4} {:.4} {:.4}] m, rpy [{:.4} {:.4} {:.4}] rad",
                spec.sole_frame, t.x, t.y, t.z, r, p, y
            );
        }
        let at = ws.pelvis_T_sole(leg).translation.vector;
        println!(
            "  sole at the stance: [{:+.4} {:+.4} {:+.4}] m in {base}",
            at.x, at.y, at.z
        );
    }
}

pub fn kinematics(config: Option<PathBuf>, q: &[f64], json: bool) -> Result<(), String> {
    let path = config.unwrap_or_else(default_config_path);
    let loaded = load_controller_config(&path).map_err(|e| e.to_string())?;
    let robot = &loaded.model;
    let n = robot.n_joints();
    if q.len() != n {
        return Err(format!(
            "--q needs {n} joint angles (rad) for {}, got {}",
            path.display(),
            q.len()
        ));
    }
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(format!("--q[{i}] is not finite"));
    }
    let mut qv = JointVector::zeros();
    qv.rows_mut(0, n).copy_from_slice(q);
    let mut ws = KinematicsWorkspace::new(robot);
    forward_kinematics(robot, &mut ws, &qv);
    sole_jacobians(robot, &mut ws);
    let mut legs = Vec::new();
    for leg in 0..2 {
        let pose = ws.pelvis_T_sole(leg);
        let jac = ws.sole_jacobian(leg);
        let m = leg_manipulability(&ws, leg);
        let r = pose.rotation.to_rotation_matrix();
        let rows = |n: usize, f: &dyn Fn(usize, usize) -> f64, c: usize| -> Vec<Vec<f64>> {
            (0..n).map(|i| (0..c).map(|j| f(i, j)).collect()).collect()
        };
        legs.push(serde_json::json!({
            "leg": robot.leg_name(leg),
            "position_m": pose.translation.vector.as_slice(),
            "rotation": rows(3, &|i, j| r[(i, j)], 3),
            "jacobian": rows(6, &|i, j| jac[(i, j)], n),
            "manipulability": m,
        }));
    }
    if json {
        let frame = robot.link_name(sidestep::model::LinkId(0));
        let doc = serde_json::json!({ "frame": frame, "q_rad": q, "soles": legs });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?
        );
        return Ok(());
    }
    for l in &legs {
        println!("{} sole (pelvis frame)", l["leg"].as_str().unwrap_or("?"));
        println!("  position_m {}", l["position_m"]);
        println!("  rotation");
        for row in l["rotation"].as_array().into_iter().flatten() {
            println!("    {row}");
        }
        println!("  jacobian 6x{n} (rows vx vy vz wx wy wz)");
        for row in l["jacobian"].as_array().into_iter().flatten() {
            let v: Vec<String> = row
                .as_array()
                .into_iter()
                .flatten()
                .map(|x| format!("{:+.4}", x.as_f64().unwrap_or(f64::NAN)))
                .collect();
            println!("    {}", v.join(" "));
        }
        println!(
            "  manipulability sqrt(det(J J^T)) = {}",
            l["manipulability"]
        );
    }
    Ok(())
}
