//! The plain-text summary table of several runs: one row per run, the paper's
//! headline numbers (distances, contact, landings, hip rise, solver share, tick time).

use crate::scenario::ScenarioRun;

/// Column headings, in order.
const HEADINGS: [&str; 11] = [
    "scenario",
    "avoidance",
    "min pair mm",
    "min obstacle mm",
    "contact",
    "max landing err mm",
    "max landing shift mm",
    "hip rise mm",
    "clarabel %",
    "tick p50 us",
    "tick p99 us",
];

/// Millimetres with one decimal; "-" for a distance never measured (infinite/NaN).
fn mm(v_m: f64) -> String {
    if v_m.is_finite() {
        format!("{:.1}", v_m * 1e3)
    } else {
        "-".into()
    }
}

/// The cells of one run's row, in [`HEADINGS`] order.
fn row(run: &ScenarioRun) -> [String; 11] {
    let m = &run.metrics;
    let min_of = |v: &[crate::scenario::PairMinimum]| {
        v.iter()
            .map(|p| p.min_distance_m)
            .fold(f64::INFINITY, f64::min)
    };
    let landing_err = m
        .landings
        .iter()
        .filter(|l| !l.modified)
        .map(|l| l.error_m)
        .fold(f64::NEG_INFINITY, f64::max);
    [
        run.name.clone(),
        if run.avoidance { "on" } else { "off" }.into(),
        mm(min_of(&m.pairs)),
        mm(min_of(&m.obstacles)),
        if m.contact { "yes" } else { "no" }.into(),
        mm(landing_err),
        mm(m.max_landing_shift_m),
        mm(m.max_hip_rise_m),
        format!("{:.1}", m.solver.clarabel_share * 100.0),
        format!("{:.1}", m.tick_time_us.p50),
        format!("{:.1}", m.tick_time_us.p99),
    ]
}

/// A plain-text table with one row per run: scenario, avoidance on/off, smallest self
/// pair and obstacle distance (mm), contact yes/no, largest landing error of the
/// footsteps eq 31 did not move (mm), largest eq 31 shift (mm), hip rise (mm), share
/// of ticks solved by Clarabel (%), tick wall time p50 and p99 (µs). Columns are
/// padded to line up; "-" marks a value that was never measured.
pub fn write_summary_table(runs: &[&ScenarioRun]) -> String {
    let rows: Vec<[String; 11]> = runs.iter().map(|r| row(r)).collect();
    let mut widths = HEADINGS.map(str::len);
    for r in &rows {
        for (w, cell) in widths.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &mut dyn Iterator<Item = &str>| {
        cells
            .zip(widths)
            .enumerate()
            .map(|(i, (c, w))| {
                if i == 0 {
                    format!("{c:<w$}")
                } else {
                    format!("{c:>w$}")
                }
            })
            .collect::<Vec<_>>()
            .join("  ")
    };
    let mut out = vec![line(&mut HEADINGS.iter().copied())];
    out.push(
        widths
            .iter()
            .map(|w| "-".repeat(*w))
            .collect::<Vec<_>>()
            .join("  "),
    );
    for r in &rows {
        out.push(line(&mut r.iter().map(String::as_str)));
    }
    out.join("\n")
}
