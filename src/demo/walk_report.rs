//! The walk of a MuJoCo run as text: whether the robot fell (the HAL's fall
//! detector, free runs) or walked to the end, and one line per planned step
//! (landing error, touchdown against the plan, landing impact, ZMP margin,
//! heading drift, tilt), all read from the HAL's `hal_summary.json`.

use serde_json::Value;

/// `v` in thousandths with `digits` decimals; "-" when missing.
fn milli(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map_or("-".into(), |x| format!("{:.digits$}", x * 1e3))
}

fn plain(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn degrees(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map_or("-".into(), |x| format!("{:.digits$}", x.to_degrees()))
}

/// "fell at t=… s (reason)", "walked to the end" (free) or "in the harness".
pub fn fall_line(hal: &Value) -> String {
    match (&hal["fall"], hal["harness"].as_bool()) {
        (Value::Object(f), _) => format!(
            "fell at t={} s, tick {} ({})",
            plain(&f["time_s"], 3),
            f["tick"],
            f["reason"].as_str().unwrap_or("?")
        ),
        (_, Some(true)) => "in the harness (no fall detector)".into(),
        _ => "walked to the end (no fall)".into(),
    }
}

/// Column headings of [`step_table`].
const HEADINGS: [&str; 10] = [
    "step",
    "leg",
    "landing err mm",
    "touchdown plan s",
    "touchdown meas s",
    "delay ms",
    "impact N",
    "min ZMP margin mm",
    "heading drift deg",
    "max tilt deg",
];

/// The per-step rows of a HAL summary, in [`HEADINGS`] order.
pub fn step_rows(hal: &Value) -> Vec<[String; 10]> {
    let Some(steps) = hal["steps"].as_array() else {
        return Vec::new();
    };
    steps
        .iter()
        .map(|s| {
            [
                s["step_index"].to_string(),
                s["leg"].as_str().unwrap_or("?").to_owned(),
                milli(&s["landing_error_m"], 1),
                plain(&s["touchdown_planned_s"], 3),
                plain(&s["touchdown_measured_s"], 3),
                milli(&s["touchdown_delay_s"], 0),
                plain(&s["peak_vertical_force_n"], 0),
                milli(&s["min_zmp_margin_m"], 1),
                degrees(&s["heading_drift_at_landing_rad"], 2),
                plain(&s["max_tilt_deg"], 2),
            ]
        })
        .collect()
}

/// A markdown table of `headings` and `rows` (cells as given).
pub fn markdown_table<const N: usize>(headings: &[&str; N], rows: &[[String; N]]) -> String {
    let mut out = format!("| {} |\n", headings.join(" | "));
    out.push_str(&format!("|{}\n", "---|".repeat(N)));
    for r in rows {
        out.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    out
}

/// The fall line, the per-step table (markdown) and the whole run's worst values.
pub fn walk_report(hal: &Value) -> String {
    let w = &hal["walk"];
    let mut out = format!("MuJoCo walk: {}\n", fall_line(hal));
    out.push_str(&markdown_table(&HEADINGS, &step_rows(hal)));
    out.push_str(&format!(
        "whole run: max heading drift {} deg (final {} deg), max tilt {} deg, min ZMP margin {} mm, \
         peak landing force {} N, final footprints off the plan by {} / {} mm (left / right)",
        degrees(&w["max_heading_drift_rad"], 2),
        degrees(&w["final_heading_drift_rad"], 2),
        plain(&w["max_tilt_deg"], 2),
        milli(&w["min_zmp_margin_m"], 1),
        plain(&w["peak_vertical_force_n"], 0),
        milli(&w["final_footprints"]["left"]["error_m"], 1),
        milli(&w["final_footprints"]["right"]["error_m"], 1),
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fall_and_its_steps_are_reported() {
        let hal = serde_json::json!({
            "harness": false,
            "fall": {"time_s": 3.25, "tick": 650, "reason": "pelvis tilt 31.0 deg > 30.0 deg",
                     "pelvis_z_m": 0.41, "tilt_deg": 31.0},
            "steps": [{"step_index": 1, "leg": "left", "landing_error_m": 0.0123,
                       "touchdown_planned_s": 2.6, "touchdown_measured_s": 2.565,
                       "touchdown_delay_s": -0.035, "peak_vertical_force_n": 204.3,
                       "min_zmp_margin_m": -0.0039, "heading_drift_at_landing_rad": 0.0066,
                       "max_tilt_deg": 0.64}],
            "walk": {"max_heading_drift_rad": -0.0983, "final_heading_drift_rad": -0.0929,
                     "max_tilt_deg": 2.05, "min_zmp_margin_m": -0.0039,
                     "peak_vertical_force_n": 436.0,
                     "final_footprints": {"left": {"error_m": 0.0282}, "right": {"error_m": 0.0336}}}
        });
        let text = walk_report(&hal);
        assert!(
            text.contains("fell at t=3.250 s, tick 650 (pelvis tilt"),
            "{text}"
        );
        assert!(
            text.contains("| 1 | left | 12.3 | 2.600 | 2.565 | -35 | 204 | -3.9 | 0.38 | 0.64 |"),
            "{text}"
        );
        assert!(text.contains("max heading drift -5.63 deg"), "{text}");
        let walked = serde_json::json!({"harness": false, "fall": null});
        assert_eq!(fall_line(&walked), "walked to the end (no fall)");
        let harness = serde_json::json!({"harness": true, "fall": null});
        assert!(fall_line(&harness).starts_with("in the harness"));
        // A summary without steps (an older HAL) gives the headings only.
        assert_eq!(step_rows(&harness).len(), 0);
    }
}
