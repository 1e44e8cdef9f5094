//! 60 s of simulated drilling on the default string with n_a = n_t = 4 (hook top), at a
//! stick-slip + bit-bounce point (Ω = 8 rad/s, W0 = 60 kN) and a steady one (20 rad/s,
//! 100 kN).

use criterion::{criterion_group, criterion_main, Criterion};
use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use drillstab::sim::{simulate, SimOptions};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut p = Params::default();
    p.model.axial_modes = drillstab::params::ModeCount::Fixed(4);
    p.analysis.route = drillstab::params::Route::Modal;
    p.model.torsional_modes = drillstab::params::ModeCount::Fixed(4);
    let model = DrillingModel::new(&p).unwrap();
    let opts = SimOptions {
        duration: 60.0,
        ..SimOptions::default()
    };
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    g.bench_function("sim_60s_na4_nt4_stick_slip", |b| {
        b.iter(|| simulate(black_box(&model), 8.0, 60e3, black_box(&opts)).unwrap())
    });
    g.bench_function("sim_60s_na4_nt4_steady", |b| {
        b.iter(|| simulate(black_box(&model), 20.0, 100e3, black_box(&opts)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
