//! Tick latency percentiles (HdrHistogram) on the real cross-legged inputs, the path
//! before issue 12 and the new one side by side in one table:
//!
//!     cargo bench --bench tick_latency
//!
//! - paths: "old" = the `clarabel` backend (certified warm start, else Clarabel) with
//!   every obstacle pair computed exactly; "new" = the `active_set` backend with the
//!   broad phase;
//! - obstacles (8 slots in every configuration): none; 2 near the swing leg; 6 far;
//!   2 near + 6 far;
//! - modes: hot (ticks back to back), cold (a 5 ms sleep before each tick, as in the
//!   service), cold + interference (8 MiB of memory swept, then the 5 ms sleep: what
//!   the HAL and gait processes do to the caches on a shared PC);
//! - and cold + interference + rehearsal: `TickWorkspace::rehearse` after the sleep,
//!   before the tick (what a loop that wakes a little early and warms the working set
//!   would do; its own time is not counted);
//! - per tick: the whole tick and its two stages, assemble (validation, kinematics,
//!   distances, objective, bounds) and solve (the QP, integration, eq 31).
//!
//! - new path only: cold with the last 100 µs before the release spent spinning on
//!   the core, and swept + rehearsed + spinning.
//!
//! - new path only: spin-gap rows, the core spinning (never asleep) for 10 µs … 5 ms
//!   before each tick: how the cost grows with the wall time since the last tick when
//!   nothing of this process sleeps or sweeps (`TICK_LATENCY_ONLY=spin-gap` alone).
//!
//! Each hot configuration replays the run in order (≥ 9,900 ticks), so the warm start
//! sees the real tick-to-tick drift; the old and the new path's hot rows take turns,
//! one whole replay each, after an untimed replay of each, so that both see the same
//! stretch of a host whose speed changes within a second. Each cold row is 1,000
//! ticks. Wall time only.
//!
//! `TICK_LATENCY_ONLY=hot-new` runs only the new path's hot rows (10× as many
//! ticks), so that `perf record` on the bench binary sees nothing else.

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use sidestep::control::{assemble, solve, ControllerModel, ObstacleSet, TickOutput, TickWorkspace};
use sidestep::qp::{SolvePath, SolverBackend};
use sidestep::scenario::RecordedInputs;

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Hot,
    Cold,
    ColdSwept,
    /// Cold + interference, then `TickWorkspace::rehearse` before the tick (as a
    /// loop that wakes a little early and warms the working set would).
    ColdSweptRehearsed,
    /// Cold, but the last `SPIN` of the 5 ms spent spinning on the core (as a loop
    /// that wakes early and busy-waits to the release would).
    ColdSpun,
    /// Cold + interference, rehearsed, then spinning the last `SPIN`.
    ColdSweptRehearsedSpun,
    /// No sleep at all: the thread spins on its core for the gap before each tick
    /// (nothing else of this process runs, nothing is swept). Whatever the tick loses
    /// against `Hot` here was taken from the core's caches and predictors by
    /// something outside the process in that wall time.
    SpinGap(Duration),
}

/// The gaps of the spin-gap rows (µs): how the tick's cost grows with the wall time
/// since the previous tick when the core never sleeps.
const SPIN_GAPS_US: [u64; 6] = [10, 50, 200, 1_000, 2_000, 5_000];

/// The stretch before the release spent spinning in the `*Spun` modes.
const SPIN: Duration = Duration::from_micros(100);

/// Spins on the core until `total` has passed.
fn spin_for(total: Duration) {
    let release = Instant::now() + total;
    while Instant::now() < release {
        std::hint::spin_loop();
    }
}

/// Sleeps `total` less `SPIN`, then calls `before_spin` and spins to `total`.
fn sleep_then_spin(total: Duration, before_spin: impl FnOnce()) {
    let release = Instant::now() + total;
    std::thread::sleep(total - SPIN);
    before_spin();
    while Instant::now() < release {
        std::hint::spin_loop();
    }
}

struct Percentiles {
    tick: Histogram<u64>,
    assemble: Histogram<u64>,
    solve: Histogram<u64>,
    clarabel: usize,
    ticks: usize,
}

fn histogram() -> Histogram<u64> {
    Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3).expect("histogram")
}

fn us(h: &Histogram<u64>, q: f64) -> f64 {
    h.value_at_quantile(q) as f64 / 1e3
}

/// Sweeps `buffer` (reads and writes every cache line), evicting the caches.
fn sweep(buffer: &mut [u8]) {
    for chunk in buffer.chunks_mut(64) {
        chunk[0] = chunk[0].wrapping_add(1);
    }
    black_box(&buffer);
}

/// One path's replay state: its workspace, output and histograms, and where in the
/// recorded run it is.
struct Replay {
    ws: TickWorkspace,
    out: TickOutput,
    p: Percentiles,
    k: usize,
}

impl Replay {
    fn new(model: &ControllerModel) -> Self {
        Self {
            ws: TickWorkspace::new(model).expect("workspace"),
            out: TickOutput::new(model.n_rows()),
            p: Percentiles {
                tick: histogram(),
                assemble: histogram(),
                solve: histogram(),
                clarabel: 0,
                ticks: 0,
            },
            k: 0,
        }
    }

    /// The next recorded tick after `mode`'s pause, timed (the workspace is reset
    /// whenever the replay starts the run again).
    fn tick(
        &mut self,
        model: &ControllerModel,
        obstacles: &ObstacleSet,
        inputs: &[RecordedInputs],
        mode: Mode,
        buffer: &mut [u8],
    ) {
        let (ws, out, p) = (&mut self.ws, &mut self.out, &mut self.p);
        if self.k % inputs.len() == 0 {
            ws.reset();
        }
        let r = &inputs[self.k % inputs.len()];
        self.k += 1;
        let i = r.tick_inputs(obstacles);
        match mode {
            Mode::Hot => {}
            Mode::Cold => std::thread::sleep(Duration::from_millis(5)),
            Mode::ColdSwept => {
                sweep(buffer);
                std::thread::sleep(Duration::from_millis(5));
            }
            Mode::ColdSweptRehearsed => {
                sweep(buffer);
                std::thread::sleep(Duration::from_millis(5));
                ws.rehearse(model);
            }
            Mode::SpinGap(gap) => spin_for(gap),
            Mode::ColdSpun => sleep_then_spin(Duration::from_millis(5), || {}),
            Mode::ColdSweptRehearsedSpun => {
                sweep(buffer);
                sleep_then_spin(Duration::from_millis(5), || ws.rehearse(model));
            }
        }
        let t0 = Instant::now();
        let assembled = assemble(model, ws, &i, out);
        let t1 = Instant::now();
        if let Some(a) = assembled {
            solve(model, ws, &a, out);
        }
        let t2 = Instant::now();
        let ns = |d: Duration| (d.as_nanos() as u64).max(1);
        p.tick.saturating_record(ns(t2 - t0));
        p.assemble.saturating_record(ns(t1 - t0));
        p.solve.saturating_record(ns(t2 - t1));
        p.ticks += 1;
        p.clarabel +=
            usize::from(out.report.qp.path == SolvePath::Clarabel || out.report.qp.iterations > 0);
    }
}

fn measure(
    model: &ControllerModel,
    obstacles: &ObstacleSet,
    inputs: &[RecordedInputs],
    mode: Mode,
    ticks: usize,
    buffer: &mut [u8],
) -> Percentiles {
    let mut replay = Replay::new(model);
    while replay.p.ticks < ticks {
        replay.tick(model, obstacles, inputs, mode, buffer);
    }
    replay.p
}

/// The hot rows of the old and the new path, one whole replay of the run each in
/// turn, so that both see the same stretch of the host (whose speed switches by
/// 1.3–1.9× within a second here), after one untimed replay of each (the core
/// comes out of the cold rows' sleeps). `ticks` per path, rounded up to whole replays.
fn measure_hot_pair(
    (old, new): (&ControllerModel, &ControllerModel),
    obstacles: &ObstacleSet,
    inputs: &[RecordedInputs],
    ticks: usize,
    buffer: &mut [u8],
) -> (Percentiles, Percentiles) {
    for model in [old, new] {
        measure(model, obstacles, inputs, Mode::Hot, inputs.len(), buffer);
    }
    let mut replays = [Replay::new(old), Replay::new(new)];
    while replays[1].p.ticks < ticks {
        for (replay, model) in replays.iter_mut().zip([old, new]) {
            for _ in 0..inputs.len() {
                replay.tick(model, obstacles, inputs, Mode::Hot, buffer);
            }
        }
    }
    let [old, new] = replays;
    (old.p, new.p)
}

fn controller(new: bool) -> ControllerModel {
    let mut model = common::controller(8);
    model.solver.backend = if new {
        SolverBackend::ActiveSet
    } else {
        SolverBackend::Clarabel
    };
    model.broad_phase_enabled = new;
    model
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` passes nothing: run small then.
    let quick = !std::env::args().any(|a| a == "--bench");
    let only = std::env::var("TICK_LATENCY_ONLY").unwrap_or_default();
    let hot_new_only = only == "hot-new";
    let mut inputs = common::cross_legged_inputs();
    if quick {
        inputs.truncate(200);
    }
    let hot_ticks = if quick {
        200
    } else {
        9_900usize.div_ceil(inputs.len()) * inputs.len()
    };
    let cold_ticks = if quick { 10 } else { 1_000 };
    let mut buffer = vec![0u8; 8 << 20];
    let configs = [
        ("none", common::near_and_far(0, 0)),
        ("2 near", common::near_and_far(2, 0)),
        ("6 far", common::near_and_far(0, 6)),
        ("2n + 6f", common::near_and_far(2, 6)),
    ];
    println!(
        "tick wall time (µs), cross-legged run, 8 obstacle slots; hot {hot_ticks} ticks, cold {cold_ticks} ticks per row"
    );
    println!(
        "{:>8} {:>4} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} | {:>6} | {:>6} {:>6}",
        "obst.", "path",
        "hot50", "p99", "asm50", "slv50",
        "cold50", "p99", "asm50", "slv50",
        "swpt50", "p99", "asm50", "slv50",
        "max hot", "cold", "swept", "clar.%", "reh50", "p99"
    );
    let mut p50_new_hot = Vec::new();
    if hot_new_only {
        for (name, obstacles) in &configs {
            let model = controller(true);
            let hot = measure(
                &model,
                obstacles,
                &inputs,
                Mode::Hot,
                10 * hot_ticks,
                &mut buffer,
            );
            println!(
                "{:>8} new | hot p50 {:>6.2} p99 {:>6.2} asm50 {:>6.2} slv50 {:>6.2}",
                name,
                us(&hot.tick, 0.5),
                us(&hot.tick, 0.99),
                us(&hot.assemble, 0.5),
                us(&hot.solve, 0.5)
            );
        }
        return;
    }
    if only == "spin-gap" {
        print_spin_gaps(&configs, &inputs, cold_ticks, &mut buffer);
        return;
    }
    for (name, obstacles) in &configs {
        let hot_pair = measure_hot_pair(
            (&controller(false), &controller(true)),
            obstacles,
            &inputs,
            hot_ticks,
            &mut buffer,
        );
        for (new, hot) in [(false, hot_pair.0), (true, hot_pair.1)] {
            let model = controller(new);
            let cold = measure(
                &model,
                obstacles,
                &inputs,
                Mode::Cold,
                cold_ticks,
                &mut buffer,
            );
            let swept = measure(
                &model,
                obstacles,
                &inputs,
                Mode::ColdSwept,
                cold_ticks,
                &mut buffer,
            );
            let warmed = measure(
                &model,
                obstacles,
                &inputs,
                Mode::ColdSweptRehearsed,
                cold_ticks,
                &mut buffer,
            );
            if new {
                p50_new_hot.push(us(&hot.tick, 0.5));
            }
            println!(
                "{:>8} {:>4} | {:>6.2} {:>6.2} {:>6.2} {:>6.2} | {:>6.2} {:>6.2} {:>6.2} {:>6.2} | {:>6.2} {:>6.2} {:>6.2} {:>6.2} | {:>6.1} {:>6.1} {:>6.1} | {:>5.2}% | {:>6.2} {:>6.2}",
                name,
                if new { "new" } else { "old" },
                us(&hot.tick, 0.5), us(&hot.tick, 0.99), us(&hot.assemble, 0.5), us(&hot.solve, 0.5),
                us(&cold.tick, 0.5), us(&cold.tick, 0.99), us(&cold.assemble, 0.5), us(&cold.solve, 0.5),
                us(&swept.tick, 0.5), us(&swept.tick, 0.99), us(&swept.assemble, 0.5), us(&swept.solve, 0.5),
                hot.tick.max() as f64 / 1e3, cold.tick.max() as f64 / 1e3, swept.tick.max() as f64 / 1e3,
                100.0 * hot.clarabel as f64 / hot.ticks as f64,
                us(&warmed.tick, 0.5), us(&warmed.tick, 0.99),
            );
        }
    }
    println!(
        "new path, spinning the last {} µs before the release (p50 / p99, µs):",
        SPIN.as_micros()
    );
    for (name, obstacles) in &configs {
        let model = controller(true);
        let spun = measure(
            &model,
            obstacles,
            &inputs,
            Mode::ColdSpun,
            cold_ticks,
            &mut buffer,
        );
        let both = measure(
            &model,
            obstacles,
            &inputs,
            Mode::ColdSweptRehearsedSpun,
            cold_ticks,
            &mut buffer,
        );
        println!(
            "{:>8} new | cold+spin {:>6.2} / {:>6.2} | swept+rehearsed+spin {:>6.2} / {:>6.2}",
            name,
            us(&spun.tick, 0.5),
            us(&spun.tick, 0.99),
            us(&both.tick, 0.5),
            us(&both.tick, 0.99),
        );
    }
    print_spin_gaps(&configs, &inputs, cold_ticks, &mut buffer);
    if let [none, near, far, both] = p50_new_hot[..] {
        println!(
            "new path, hot p50: each near obstacle adds {:.3} µs, each far one {:.3} µs (2 near + 6 far vs 2 near: {:.3} µs each)",
            (near - none) / 2.0,
            (far - none) / 6.0,
            (both - near) / 6.0
        );
    }
}

/// New path, no obstacles and 2 near + 6 far: p50 / p99 of the whole tick after a
/// spinning gap of each of `SPIN_GAPS_US` (the core never sleeps).
fn print_spin_gaps(
    configs: &[(&str, ObstacleSet)],
    inputs: &[RecordedInputs],
    ticks: usize,
    buffer: &mut [u8],
) {
    println!(
        "new path, the core spinning (never asleep) for a gap before each tick, whole tick p50 / p99 (µs):"
    );
    print!("{:>8}     ", "gap µs");
    for gap in SPIN_GAPS_US {
        print!(" | {gap:>15}");
    }
    println!();
    for (name, obstacles) in configs
        .iter()
        .filter(|(n, _)| *n == "none" || *n == "2n + 6f")
    {
        let model = controller(true);
        print!("{name:>8} new ");
        for gap in SPIN_GAPS_US {
            let gap = Duration::from_micros(gap);
            let p = measure(&model, obstacles, inputs, Mode::SpinGap(gap), ticks, buffer);
            print!(" | {:>6.2} / {:>6.2}", us(&p.tick, 0.5), us(&p.tick, 0.99));
        }
        println!();
    }
}
