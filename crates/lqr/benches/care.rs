//! Criterion benchmarks of `solve_care`: the hover-like 4×4/4×2 problem (target ≤ 20 µs)
//! and random stabilisable systems up to n = 64.
//!
//! Run: `cargo bench -p vinsect-lqr --bench care`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vinsect_lqr::{CareOptions, solve_care, solve_care_with};

#[path = "common/problems.rs"]
mod problems;

fn bench(c: &mut Criterion) {
    let p = problems::hover4();
    c.bench_function("care hover4 (n=4, m=2)", |bch| {
        bch.iter(|| {
            solve_care(
                black_box(p.a.as_ref()),
                black_box(p.b.as_ref()),
                black_box(p.q.as_ref()),
                black_box(p.r.as_ref()),
            )
            .unwrap()
        })
    });
    let fast = CareOptions {
        estimate_error: false,
        ..CareOptions::default()
    };
    c.bench_function("care hover4 (n=4, m=2) no error estimate", |bch| {
        bch.iter(|| {
            solve_care_with(
                black_box(p.a.as_ref()),
                black_box(p.b.as_ref()),
                black_box(p.q.as_ref()),
                black_box(p.r.as_ref()),
                &fast,
            )
            .unwrap()
        })
    });
    let mut group = c.benchmark_group("care random");
    group.sample_size(20);
    for (n, m) in [(16, 4), (64, 16)] {
        let p = problems::random(n, m, 1);
        group.bench_function(format!("n={n}, m={m}"), |bch| {
            bch.iter(|| {
                solve_care(
                    black_box(p.a.as_ref()),
                    black_box(p.b.as_ref()),
                    black_box(p.q.as_ref()),
                    black_box(p.r.as_ref()),
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
