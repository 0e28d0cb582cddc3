//! Writing a run: the trajectory CSV (deterministic: no wall times in it), the
//! metrics JSON and the figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::runner::ScenarioRun;

/// The CSV text of a run: one row per tick, world frame, SI units. The q columns
/// are the plant after the row's tick; `d_<row>_at_input_q_m` are the distances the
/// tick saw (at the previous row's q), `d_<row>_at_row_q_m` those at the row's own q.
pub fn csv_text(run: &ScenarioRun) -> String {
    let mut s = String::new();
    let mut head: Vec<String> = ["time_s", "step", "support", "swing_leg"]
        .map(String::from)
        .to_vec();
    let n_joints = run.records.first().map_or(0, |r| r.q_rad.len());
    head.extend((0..n_joints).map(|i| format!("q{i}_rad")));
    for who in ["left_ref", "right_ref", "left", "right", "hip_ref", "hip"] {
        head.extend(["x", "y", "z"].map(|a| format!("{who}_{a}_m")));
    }
    // Each row's distances twice: at the q its tick was given (the previous row's
    // q columns), and at the row's own q columns.
    head.extend(run.row_names.iter().map(|n| format!("d_{n}_at_input_q_m")));
    head.extend(run.row_names.iter().map(|n| format!("d_{n}_at_row_q_m")));
    head.extend(["rows_in_qp", "rows_active"].map(String::from));
    head.extend((0..crate::gait::W_E_LEN).map(|i| format!("w_e{i}")));
    head.extend(
        [
            "solver_path",
            "solver_status",
            "iterations",
            "faults",
            "landing_active",
            "landing_shift_x_m",
            "landing_shift_y_m",
            "zmp_x_m",
            "zmp_y_m",
            "com_x_m",
            "com_y_m",
            "com_z_m",
        ]
        .map(String::from),
    );
    s.push_str(&head.join(","));
    s.push('\n');
    let mask = |b: &[bool]| {
        b.iter()
            .map(|x| if *x { '1' } else { '0' })
            .collect::<String>()
    };
    for r in &run.records {
        let mut f: Vec<String> = vec![
            r.time_s.to_string(),
            r.step_index.to_string(),
            r.support.to_string(),
            r.swing_leg.map_or("-".into(), |l| l.to_string()),
        ];
        f.extend(r.q_rad.iter().map(|v| v.to_string()));
        for p in [
            r.sole_ref_m[0],
            r.sole_ref_m[1],
            r.sole_m[0],
            r.sole_m[1],
            r.pelvis_ref_m,
            r.pelvis_m,
        ] {
            f.extend(p.iter().map(|v| v.to_string()));
        }
        let distance = |d: &Option<f64>| d.map_or(String::new(), |d| d.to_string());
        f.extend(r.row_distance_m.iter().map(distance));
        f.extend(r.row_distance_at_row_q_m.iter().map(distance));
        f.push(mask(&r.row_in_qp));
        f.push(mask(&r.row_active));
        f.extend(r.w_e.iter().map(|v| v.to_string()));
        f.push(format!("{:?}", r.path));
        f.push(format!("{:?}", r.status));
        f.push(r.iterations.to_string());
        f.push(r.faults.0.to_string());
        f.push(u8::from(r.landing_active).to_string());
        f.extend(r.landing_shift_m.iter().map(|v| v.to_string()));
        f.extend(r.zmp_m.iter().map(|v| v.to_string()));
        f.extend(r.com_m.iter().map(|v| v.to_string()));
        let _ = writeln!(s, "{}", f.join(","));
    }
    s
}

/// Writes the trajectory CSV of a run.
pub fn write_csv(run: &ScenarioRun, path: &Path) -> std::io::Result<()> {
    std::fs::write(path, csv_text(run))
}

/// Writes `<name>[_no_avoidance].{csv,json}` (and the figures) into `dir`; returns
/// the files written.
pub fn write_outputs(run: &ScenarioRun, dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let stem = file_stem(run);
    let csv = dir.join(format!("{stem}.csv"));
    write_csv(run, &csv)?;
    let json = dir.join(format!("{stem}.json"));
    let text = serde_json::to_string_pretty(&run.metrics).map_err(std::io::Error::other)?;
    std::fs::write(&json, text)?;
    Ok(vec![csv, json])
}

/// `cross_legged` or `cross_legged_no_avoidance`.
pub fn file_stem(run: &ScenarioRun) -> String {
    if run.avoidance {
        run.name.clone()
    } else {
        format!("{}_no_avoidance", run.name)
    }
}
