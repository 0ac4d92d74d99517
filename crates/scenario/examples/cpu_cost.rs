//! On-CPU time per operation, for a loaded machine where criterion's wall-clock medians
//! include the time the thread waits for a core: reads the thread's on-CPU clock
//! (`CLOCK_THREAD_CPUTIME_ID`) around a repeated operation.
//!
//! Run: `cargo run --release --example cpu_cost -p vinsect-scenario` (docs/performance.md).

use std::hint::black_box;
use std::sync::Arc;

use nalgebra::Vector2;
use vinsect_bem::{AeroParams, Beat, BladeElement, Elliptic, Kernel};
use vinsect_kinematics::Sinusoidal;
use vinsect_scenario::config::SimMode;
use vinsect_scenario::output::{Provenance, summary_json, trajectory_csv};
use vinsect_scenario::{Simulation, presets};

/// The thread's on-CPU time (ns), from `CLOCK_THREAD_CPUTIME_ID` (exact to the
/// nanosecond: the kernel accounts the running slice when it is read).
#[cfg(unix)]
fn on_cpu_ns() -> u64 {
    use nix::time::{ClockId, clock_gettime};
    clock_gettime(ClockId::CLOCK_THREAD_CPUTIME_ID).map_or(0, |t| {
        u64::try_from(t.tv_sec()).unwrap_or(0) * 1_000_000_000
            + u64::try_from(t.tv_nsec()).unwrap_or(0)
    })
}

/// No thread clock here: 0, and the on-CPU figures are meaningless.
#[cfg(not(unix))]
fn on_cpu_ns() -> u64 {
    0
}

/// Median over `rounds` of the on-CPU time of `reps` calls of `f`, per call (ns).
fn cost(rounds: usize, reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut v: Vec<f64> = (0..rounds)
        .map(|_| {
            let t0 = on_cpu_ns();
            for _ in 0..reps {
                f();
            }
            (on_cpu_ns() - t0) as f64 / reps as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let kin = Sinusoidal::new(202.0, 55f64.to_radians()).unwrap();
    let wing = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    let model = BladeElement::new(&kin, &wing, AeroParams::default(), 64)
        .and_then(|m| m.with_kinematics(Arc::new(kin)))
        .unwrap();
    let v = Vector2::new(0.8, 0.1);
    let (theta, phi) = (20f64.to_radians(), 110f64.to_radians());
    let beat = Beat::new(theta, phi);
    let tau = 37.0 / 202.0 / 128.0;
    for kernel in Kernel::ALL {
        let m = kernel.evaluate(model.clone());
        let avg = cost(21, 2000, || {
            black_box(m.wing_force(black_box(v), theta, phi));
        });
        let inst = m.instantaneous().unwrap();
        let one = cost(21, 20000, || {
            black_box(inst.instant_force(black_box(v), &beat, black_box(tau)));
        });
        println!(
            "{:<6} wing_force 20x64: {:>9.1} ns ({:.2} ns/strip sample); instant_force 20: {:>7.1} ns ({:.2} ns/strip sample)",
            kernel.name(),
            avg,
            avg / 1280.0,
            one,
            one / 20.0
        );
    }
    // The strip sums alone (no added mass, 2 x 2 solve, RK4 or loop), chained as the
    // stages of a flight are: the floor of one resolved stage with this strip kernel.
    let sums_chained = {
        let fast = vinsect_bem::FastBladeElement::from_scalar(model.clone());
        let independent = cost(21, 20000, || {
            black_box(fast.instant_strip_sums(black_box(v), &beat, black_box(tau)));
        });
        let mut u = v;
        let chained = cost(21, 20000, || {
            let [f_s, f_n] = fast.instant_strip_sums(u, &beat, tau).unwrap();
            u += Vector2::new(f_s, f_n) * 1e-30;
        });
        black_box(u);
        println!(
            "instant_strip_sums (fast, 20 strips): independent {independent:.1} ns, chained {chained:.1} ns"
        );
        chained
    };
    let config = presets::load("paper-point-to-point").unwrap();
    let mut resolved = config.clone();
    resolved.sim.mode = SimMode::Resolved;
    // One instant of the resolved flight's chain (forces, 2 x 2 solve) against the same
    // call with independent inputs: latency against throughput.
    {
        let sim = Simulation::new(&resolved).unwrap();
        let plant = sim.plant().instantaneous().unwrap();
        let independent = cost(21, 20000, || {
            black_box(
                plant
                    .instant_forces(black_box(v), &beat, black_box(tau))
                    .unwrap(),
            );
        });
        let mut u = v;
        let chained = cost(21, 20000, || {
            let f = plant.instant_forces(u, &beat, tau).unwrap();
            u += f.acceleration * 1e-30;
        });
        black_box(u);
        println!("instant_forces (fast): independent {independent:.1} ns, chained {chained:.1} ns");
    }
    let setup = cost(11, 5, || {
        black_box(Simulation::new(&config).unwrap());
    });
    println!(
        "setup (trim, linearisation, CARE), fast kernel: {:.3} ms",
        setup / 1e6
    );
    // Paired rounds: one averaged and one resolved flight in each, the order alternating,
    // so that both meet the same CPU speed; the median of the per-round ratios (on-CPU and
    // wall-clock time).
    let (mut avg_sim, mut res_sim) = (
        Simulation::new(&config).unwrap(),
        Simulation::new(&resolved).unwrap(),
    );
    let timed = |sim: &mut Simulation| {
        let (c0, w0) = (on_cpu_ns(), std::time::Instant::now());
        black_box(sim.run());
        ((on_cpu_ns() - c0) as f64, w0.elapsed().as_secs_f64())
    };
    let (mut cpu_ratios, mut wall_ratios, mut averaged_ns) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..31 {
        let (a, r) = if round % 2 == 0 {
            let a = timed(&mut avg_sim);
            (a, timed(&mut res_sim))
        } else {
            let r = timed(&mut res_sim);
            (timed(&mut avg_sim), r)
        };
        averaged_ns.push(a.0);
        cpu_ratios.push(r.0 / a.0);
        wall_ratios.push(r.1 / a.1);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[v.len() / 4], v[3 * v.len() / 4])
    };
    let (c, w) = (median(&mut cpu_ratios), median(&mut wall_ratios));
    println!(
        "resolved / averaged flight, 31 paired rounds: on-CPU median {:.3} (quartiles {:.3}-{:.3}), wall-clock median {:.3} (quartiles {:.3}-{:.3})",
        c.0, c.1, c.2, w.0, w.1, w.2
    );
    // The ratio a resolved flight would have if its stages cost the strip sums alone.
    let (_, substeps, beats) = res_sim.beats().unwrap();
    let stages = 4 * substeps as u64 * beats;
    let averaged = median(&mut averaged_ns).0;
    println!(
        "floor of resolved / averaged: {stages} stages x {sums_chained:.1} ns of strip sums / {:.3} ms averaged = {:.3}",
        averaged / 1e6,
        stages as f64 * sums_chained / averaged
    );
    for (name, c) in [("averaged", &config), ("resolved", &resolved)] {
        let mut sim = Simulation::new(c).unwrap();
        let fly = cost(7, 3, || {
            black_box(sim.run());
        });
        let run = sim.run();
        let provenance = Provenance {
            version: "x".into(),
            git_revision: "x".into(),
        };
        let out = cost(7, 20, || {
            black_box(trajectory_csv(&run.flight.records));
            black_box(
                serde_json::to_string_pretty(&summary_json(&sim, &run, &provenance)).unwrap(),
            );
        });
        println!(
            "fly {name}: {:.3} ms; trajectory.csv + summary.json text: {:.3} ms",
            fly / 1e6,
            out / 1e6
        );
    }
}
