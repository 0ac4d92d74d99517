//! The whole `vinsect run` process against the flight it runs (docs/performance.md, the
//! within-stroke section; the target: the process within 1.1× of `fly()`).
//!
//! A process is the binary's start-up, the configuration, the hover design (trim,
//! linearisation, CARE), the flight with `trajectory.csv` streamed, `summary.json` and
//! `scenario.toml`, the fsyncs and the publishing of the output set. `fly()` is
//! `Simulation::run` of an already built simulation of the same scenario (the default
//! preset, the paper's point-to-point flight), as in the `flight` bench of
//! `vinsect-scenario`.
//!
//! Criterion measures each alone; because this machine's speed can move by 25 % between
//! two benchmarks, the bench then flies paired rounds (one process and one `fly()` per
//! round, the order alternating) and prints the median of the per-round ratios, which is
//! the figure to compare with the target.
//!
//! Run: `cargo bench -p vinsect-cli --bench process` (with `VINSECT_BENCH_BIN=PATH`, the
//! process is that binary instead of this package's).

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use vinsect_scenario::{Simulation, presets};

/// The binary measured: this package's `vinsect`, or the one `VINSECT_BENCH_BIN` names (to
/// compare two builds against the same `fly()`).
fn binary() -> PathBuf {
    std::env::var_os("VINSECT_BENCH_BIN").map_or_else(
        || PathBuf::from(env!("CARGO_BIN_EXE_vinsect")),
        PathBuf::from,
    )
}

/// One `vinsect run --out DIR` process of the default scenario, waited for (wall clock).
fn process(out: &Path) -> Duration {
    let t0 = Instant::now();
    let status = Command::new(binary())
        .arg("run")
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("vinsect starts");
    let t = t0.elapsed();
    assert!(status.success(), "vinsect run failed: {status}");
    t
}

fn simulation() -> Simulation {
    let config = presets::load(presets::DEFAULT_PRESET).expect("preset");
    Simulation::new(&config).expect("setup")
}

fn whole_process(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let out = dir.path().join("run");
    let mut group = c.benchmark_group("default scenario");
    group.sample_size(20);
    group.bench_function("vinsect run (process)", |b| {
        b.iter_custom(|iters| (0..iters).map(|_| process(&out)).sum())
    });
    let mut sim = simulation();
    group.bench_function("fly()", |b| b.iter(|| black_box(sim.run())));
    group.finish();
}

/// Paired rounds: the median, first and third quartile of process / `fly()`.
fn paired(rounds: usize) -> [f64; 3] {
    let dir = tempfile::tempdir().expect("temporary folder");
    let out = dir.path().join("run");
    let mut sim = simulation();
    let mut fly = || {
        let t0 = Instant::now();
        black_box(sim.run());
        t0.elapsed()
    };
    // One of each first: the page cache, the binary's pages and the output folder warm.
    process(&out);
    fly();
    let mut ratios: Vec<f64> = (0..rounds)
        .map(|round| {
            let (p, f) = if round % 2 == 0 {
                let p = process(&out);
                (p, fly())
            } else {
                let f = fly();
                (process(&out), f)
            };
            p.as_secs_f64() / f.as_secs_f64()
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    let n = ratios.len();
    [ratios[n / 2], ratios[n / 4], ratios[3 * n / 4]]
}

criterion_group!(benches, whole_process);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // Paired rounds only under `cargo bench` (which passes `--bench`), not with `--list` or
    // when `cargo test --benches` runs the target once as a test.
    let args: Vec<String> = std::env::args().collect();
    if !args.iter().any(|a| a == "--bench") || args.iter().any(|a| a == "--list") {
        return;
    }
    let [median, q1, q3] = paired(41);
    println!(
        "vinsect run (process) / fly(), 41 paired rounds, wall clock: median {median:.3} (quartiles {q1:.3}-{q3:.3})"
    );
}
