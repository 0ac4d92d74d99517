//! Criterion benchmarks of one cycle-averaged force evaluation (`AeroModel::wing_force`)
//! for each kernel: at the defaults (elliptic c̄ = 0.8 mm, R = 2.5 mm, f = 202 Hz,
//! α₀ = 55°, ρ = 1.184, N_r = 20, N_τ = 64) in hover (v = 0, θ = 0, φ = 96.84°) and in
//! forward flight, and a cost model over N_r ∈ {10, 20, 40, 80} × N_τ ∈ {32, 64, 128, 256}.
//!
//! Run: `cargo bench -p vinsect-bem --bench force` (`-- cost` for the cost model only).
//! Divide the time by N_r·N_τ for the time per strip sample (the group throughput
//! shows strip samples per second).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector2;
use vinsect_bem::{AeroModel, AeroParams, Elliptic, FastBladeElement, Kernel};
use vinsect_kinematics::Sinusoidal;

fn model(kernel: Kernel, n_span: usize, n_tau: usize) -> Box<dyn AeroModel> {
    let kin = Sinusoidal::new(202.0, 55f64.to_radians()).unwrap();
    let wing = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    let params = AeroParams {
        n_span,
        ..AeroParams::default()
    };
    kernel.build(&kin, &wing, params, n_tau).unwrap()
}

/// (name, body velocity (m/s), θ (rad), φ (rad)).
fn conditions() -> [(&'static str, Vector2<f64>, f64, f64); 2] {
    [
        ("hover", Vector2::zeros(), 0.0, 96.84f64.to_radians()),
        (
            "forward",
            Vector2::new(0.8, 0.1),
            20f64.to_radians(),
            110f64.to_radians(),
        ),
    ]
}

fn defaults(c: &mut Criterion) {
    let mut group = c.benchmark_group("wing_force 20x64");
    group.throughput(Throughput::Elements(20 * 64));
    for kernel in Kernel::ALL {
        let m = model(kernel, 20, 64);
        for (name, v, theta, phi) in conditions() {
            group.bench_function(format!("{} {name}", kernel.name()), |b| {
                b.iter(|| m.wing_force(black_box(v), black_box(theta), black_box(phi)))
            });
        }
    }
    // The fast kernel's portable path (what a CPU without AVX2 + FMA runs; same bits).
    let kin = Sinusoidal::new(202.0, 55f64.to_radians()).unwrap();
    let wing = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    let portable = FastBladeElement::new(&kin, &wing, AeroParams::default(), 64).unwrap();
    let (_, v, theta, phi) = conditions()[0];
    group.bench_function("fast-portable hover", |b| {
        b.iter(|| portable.wing_force_portable(black_box(v), black_box(theta), black_box(phi)))
    });
    group.finish();
}

fn cost(c: &mut Criterion) {
    let (_, v, theta, phi) = conditions()[1];
    for kernel in Kernel::ALL {
        let mut group = c.benchmark_group(format!("cost {}", kernel.name()));
        group
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(2));
        if kernel == Kernel::Scalar {
            group.sample_size(20);
        }
        for n_span in [10, 20, 40, 80] {
            for n_tau in [32, 64, 128, 256] {
                let m = model(kernel, n_span, n_tau);
                group.throughput(Throughput::Elements((n_span * n_tau) as u64));
                group.bench_with_input(
                    BenchmarkId::from_parameter(format!("{n_span}x{n_tau}")),
                    &(),
                    |b, _| b.iter(|| m.wing_force(black_box(v), black_box(theta), black_box(phi))),
                );
            }
        }
        group.finish();
    }
}

criterion_group!(benches, defaults, cost);
criterion_main!(benches);
