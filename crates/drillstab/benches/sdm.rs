//! One first-order SDM verdict for a system of the drilling model's shape: n = 18
//! (9 coupled damped oscillators), one delay, a scalar delayed signal, k = 100.

use criterion::{criterion_group, criterion_main, Criterion};
use drillstab::analysis::DrillingModel;
use drillstab::dde::{analyse, DelayTerm, LinearDde, Mapping, Method, Order, TRIVIAL_TOLERANCE};
use drillstab::params::Params;
use faer::Mat;
use std::hint::black_box;

/// 9 oscillators (ω_j = 2j rad/s, ζ = 5 %) coupled through a scalar regenerative
/// feedback s = Σ x_j (positions), delayed by τ = 0.3 s.
pub fn oscillator_chain() -> LinearDde {
    let dofs = 9;
    let n = 2 * dofs;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut f = Mat::<f64>::zeros(1, n);
    for j in 0..dofs {
        let w = 2.0 * (j + 1) as f64;
        a[(j, dofs + j)] = 1.0;
        a[(dofs + j, j)] = -w * w;
        a[(dofs + j, dofs + j)] = -2.0 * 0.05 * w;
        for i in 0..dofs {
            a[(dofs + j, i)] -= 0.5;
        }
        b[(dofs + j, 0)] = 0.5;
        f[(0, j)] = 1.0;
    }
    LinearDde::new(a, vec![DelayTerm { tau: 0.3, b, f }]).unwrap()
}

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let dde = oscillator_chain();
    let method = Method::new(Order::First, 100);
    c.bench_function("fo_sdm_verdict_n18_k100", |bch| {
        bch.iter(|| analyse(black_box(&dde), black_box(&method), None).unwrap())
    });
    c.bench_function("fo_sdm_map_only_n18_k100", |bch| {
        bch.iter(|| Mapping::new(black_box(&dde), black_box(&method)).unwrap())
    });
    let map = Mapping::new(&dde, &method).unwrap();
    c.bench_function("dense_eigenvalues_118", |bch| {
        bch.iter(|| black_box(&map).multipliers().unwrap())
    });

    // a large map: the default drilling model at Ω = 0.5 rad/s (τ0 = π s, k ≈ 1064)
    let model = DrillingModel::new(&Params::default()).unwrap();
    let lin = model.linearize(0.5, 60e3).unwrap();
    let big = Mapping::new(&lin.dde, &model.method()).unwrap();
    eprintln!("large map: N = {}", big.dim());
    let mut group = c.benchmark_group("large_map");
    group.sample_size(10);
    group.bench_function("structured_certified", |bch| {
        bch.iter(|| {
            black_box(&big)
                .structured_spectrum(Some(TRIVIAL_TOLERANCE))
                .unwrap()
                .unwrap()
        })
    });
    group.bench_function("dense", |bch| {
        bch.iter(|| {
            black_box(&big)
                .dense_spectrum(Some(TRIVIAL_TOLERANCE))
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
