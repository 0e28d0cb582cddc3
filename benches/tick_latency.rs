//! Tick latency percentiles (HdrHistogram) on the real cross-legged inputs, warm
//! path vs Clarabel-only, for 0..16 obstacles, printed as one table with ratios:
//!
//!     cargo bench --bench tick_latency
//!
//! Each configuration replays the whole run several times (≥ 9,900 ticks) in order,
//! so the warm start sees the real tick-to-tick drift. Wall time of `tick()` only.

mod common;

use std::time::Instant;

use hdrhistogram::Histogram;
use sidestep::control::{tick, TickOutput, TickWorkspace};
use sidestep::qp::SolvePath;

struct Row {
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
    clarabel_share: f64,
}

fn measure(n_obstacles: usize, warm: bool, inputs: &[sidestep::scenario::RecordedInputs]) -> Row {
    let model = common::controller(n_obstacles.max(1));
    let obstacles = common::obstacles(n_obstacles);
    let mut ws = TickWorkspace::new(&model).expect("workspace");
    ws.solver_mut().set_warm_start_enabled(warm);
    let mut out = TickOutput::new(model.n_rows());
    let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3).expect("histogram");
    let passes = 9_900usize.div_ceil(inputs.len());
    let (mut ticks, mut clarabel) = (0usize, 0usize);
    for _ in 0..passes {
        ws.reset();
        for r in inputs {
            let i = r.tick_inputs(&obstacles);
            let t0 = Instant::now();
            tick(&model, &mut ws, &i, &mut out);
            let ns = t0.elapsed().as_nanos() as u64;
            h.saturating_record(ns.max(1));
            ticks += 1;
            clarabel += usize::from(out.report.qp.path == SolvePath::Clarabel);
        }
    }
    let us = |q: f64| h.value_at_quantile(q) as f64 / 1e3;
    Row {
        p50: us(0.5),
        p99: us(0.99),
        p999: us(0.999),
        max: h.max() as f64 / 1e3,
        clarabel_share: clarabel as f64 / ticks as f64,
    }
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing: run small then.
    let quick = !std::env::args().any(|a| a == "--bench");
    let mut inputs = common::cross_legged_inputs();
    if quick {
        inputs.truncate(200);
    }
    println!(
        "tick wall time (µs) on the cross-legged run, {} ticks per configuration",
        9_900usize.div_ceil(inputs.len()) * inputs.len()
    );
    println!(
        "{:>9} | {:>8} {:>8} {:>8} {:>8} {:>9} | {:>8} {:>8} {:>8} {:>8} | {:>9} {:>9}",
        "obstacles",
        "warm p50",
        "p99",
        "p99.9",
        "max",
        "clarabel%",
        "cl. p50",
        "p99",
        "p99.9",
        "max",
        "p50 ratio",
        "p99 ratio"
    );
    for &n in &common::SCALING {
        let w = measure(n, true, &inputs);
        let c = measure(n, false, &inputs);
        println!(
            "{:>9} | {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>8.2}% | {:>8.1} {:>8.1} {:>8.1} {:>8.1} | {:>8.1}x {:>8.1}x",
            n, w.p50, w.p99, w.p999, w.max, 100.0 * w.clarabel_share, c.p50, c.p99, c.p999, c.max,
            c.p50 / w.p50, c.p99 / w.p99
        );
    }
}
