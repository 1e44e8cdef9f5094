//! One first-order SDM verdict for a system of the drilling model's shape: n = 18
//! (9 coupled damped oscillators), one delay, a scalar delayed signal, k = 100.

use criterion::{criterion_group, criterion_main, Criterion};
use drillstab::analysis::DrillingModel;
use drillstab::dde::case::DdeCase;
use drillstab::dde::{
    analyse, DelayTerm, LinearDde, Mapping, Method, Order, StepChoice, TRIVIAL_TOLERANCE,
};
use drillstab::params::Params;
use faer::Mat;
use std::hint::black_box;
use std::time::Instant;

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

/// The 16-dimensional synthetic drill-like case of issue #12: 4 axial and 4 torsional
/// oscillators (ω_j = 2j rad/s, ζ = 3 %), a regenerative bit term b fᵀ x(t − τ) with
/// τ = π s (one bit revolution at Ω = 2 rad/s), the instantaneous part −b fᵀ x in A as
/// in the drilling model, the delay term given as a full 16×16 matrix B = b fᵀ.
pub fn synthetic_drill16() -> (Mat<f64>, Mat<f64>) {
    let dofs = 8;
    let n = 2 * dofs;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut f = Mat::<f64>::zeros(1, n);
    for j in 0..dofs {
        let w = 2.0 * (j + 1) as f64;
        a[(j, dofs + j)] = 1.0;
        a[(dofs + j, j)] = -w * w;
        a[(dofs + j, dofs + j)] = -2.0 * 0.03 * w;
        // bit participation: axial modes in the first half, torsional (scaled) in the second
        let part = if j < 4 { 1.0 } else { -0.3 } / (1.0 + j as f64);
        b[(dofs + j, 0)] = 0.8 * part;
        f[(0, j)] = part;
    }
    for j in 0..dofs {
        for i in 0..dofs {
            a[(dofs + j, i)] -= b[(dofs + j, 0)] * f[(0, i)];
        }
    }
    (a, &b * &f)
}

/// `drillstab dde` on the case of `linearize --json` vs `drillstab point`, same point,
/// same k, measured in the same run (issue #12, item 6).
fn bench_lowrank(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let model = DrillingModel::new(&Params::default()).unwrap();
    let lin = model.linearize(0.5, 60e3).unwrap();
    let text = serde_json::to_string(&DdeCase::of(&lin.dde, None, lin.has_trivial_root)).unwrap();
    let k = model.point(0.5, 60e3).unwrap().steps_per_delay;
    let method = Method {
        order: Order::First,
        steps: StepChoice::StepsPerDelay(k),
    };
    let mut group = c.benchmark_group("dde_vs_point_0.5rad_s_60kN");
    group.sample_size(10);
    group.bench_function("dde_case_file", |bch| {
        bch.iter(|| {
            let case: DdeCase = serde_json::from_str(black_box(&text)).unwrap();
            let dde = case.to_dde().unwrap();
            analyse(&dde, &method, Some(TRIVIAL_TOLERANCE)).unwrap()
        })
    });
    group.bench_function("point", |bch| {
        bch.iter(|| model.point(black_box(0.5), black_box(60e3)).unwrap())
    });
    group.finish();

    let (a, full_b) = synthetic_drill16();
    let tau = std::f64::consts::PI;
    let mut group = c.benchmark_group("synthetic_drill16");
    group.sample_size(10);
    group.bench_function("factored_default_method", |bch| {
        bch.iter(|| {
            let dde =
                LinearDde::with_delay_matrices(a.clone(), vec![full_b.clone()], vec![tau]).unwrap();
            analyse(&dde, &Method::default(), None).unwrap()
        })
    });
    group.finish();
    // the full route (b = B, F = I) once: too slow for repeated samples
    let full = LinearDde::with_full_delay_matrices(a, vec![full_b], vec![tau]).unwrap();
    let t = Instant::now();
    match analyse(&full, &Method::default(), None) {
        Ok(v) => eprintln!(
            "synthetic_drill16 full route (one run): {:.3} s, k = {}, growth rate {:+.9e}",
            t.elapsed().as_secs_f64(),
            v.steps_per_delay,
            v.spectrum.growth_rate
        ),
        Err(e) => eprintln!("synthetic_drill16 full route: {e}"),
    }
}

criterion_group!(benches, bench, bench_lowrank);
criterion_main!(benches);
