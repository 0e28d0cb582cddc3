//! Which instants the snapshots show (paper Figs 7, 11): the tick of the smallest
//! pair or obstacle distance, plus mid-swing instants of the steps around it.

use crate::scenario::ScenarioRun;

/// Most snapshots in one figure.
pub(crate) const MAX_SNAPSHOTS: usize = 4;
/// Closest two snapshots may be (s): nearer ones would show the same pose.
const MIN_GAP_S: f64 = 0.15;

/// Record index and value (m) of the smallest distance over every present row
/// (self pairs and obstacles); `None` if no row was ever present.
pub(crate) fn min_distance_tick(run: &ScenarioRun) -> Option<(usize, f64)> {
    run.records
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.row_distance_m.iter().flatten().map(move |d| (i, *d)))
        .filter(|(_, d)| d.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The swing phases in the records: (step, first record, last record).
fn swings(run: &ScenarioRun) -> Vec<(usize, usize, usize)> {
    let mut out: Vec<(usize, usize, usize)> = Vec::new();
    for (i, r) in run.records.iter().enumerate() {
        if r.swing_leg.is_none() {
            continue;
        }
        match out.last_mut() {
            Some(s) if s.0 == r.step_index && s.2 + 1 == i => s.2 = i,
            _ => out.push((r.step_index, i, i)),
        }
    }
    out
}

/// Record indices of the snapshots, in time order: the minimum-distance tick first
/// chosen, then mid-swing ticks of its step, the previous and the next steps (and one
/// further on), skipping any within 0.15 s of one already chosen; at most four.
pub(crate) fn snapshot_ticks(run: &ScenarioRun) -> Vec<usize> {
    let swings = swings(run);
    let mid = |j: usize| swings.get(j).map(|s| (s.1 + s.2) / 2);
    let min_tick = min_distance_tick(run).map(|(i, _)| i);
    // The swing containing (or nearest to) the minimum, else the first ones.
    let j = match min_tick {
        Some(m) => swings
            .iter()
            .enumerate()
            .min_by_key(|(_, s)| {
                if m < s.1 {
                    s.1 - m
                } else {
                    m.saturating_sub(s.2)
                }
            })
            .map_or(0, |(j, _)| j),
        None => 1,
    };
    let mut candidates: Vec<Option<usize>> = vec![min_tick, mid(j)];
    candidates.extend([j.checked_sub(1).and_then(mid), mid(j + 1), mid(j + 2)]);
    candidates.extend([
        j.checked_sub(2).and_then(mid),
        mid(0),
        mid(1),
        mid(2),
        mid(3),
    ]);
    let gap = (MIN_GAP_S / run.period_s.max(1e-6)).round() as usize;
    let mut chosen: Vec<usize> = Vec::with_capacity(MAX_SNAPSHOTS);
    for c in candidates.into_iter().flatten() {
        if chosen.len() == MAX_SNAPSHOTS {
            break;
        }
        if c < run.records.len() && chosen.iter().all(|&k| k.abs_diff(c) >= gap) {
            chosen.push(c);
        }
    }
    if chosen.is_empty() && !run.records.is_empty() {
        chosen.push(run.records.len() / 2);
    }
    chosen.sort_unstable();
    chosen
}
