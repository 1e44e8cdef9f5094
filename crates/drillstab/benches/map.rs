//! The cost of a map point (crate::nonlinear): one speed of the default set (200 rpm) with
//! three WOBs — a stable point (60 kN), one just below W0_max (135 kN; its large
//! disturbance follows the stick-slip cycle of the point above) and an unstable one (220 kN) — each
//! with its two runs until their attractors are identified; with the maps' default step
//! (40 points per period) and with 80 (the default of `simulate`). The per-point cost is
//! the median over 3.

use criterion::{criterion_group, criterion_main, Criterion};
use drillstab::nonlinear::{map_speed, NonlinearOptions};
use drillstab::{DrillingModel, Params};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let model = DrillingModel::new(&Params::default()).unwrap();
    let w = 200.0 / drillstab::report::units::RPM_PER_RAD_S;
    let wobs = [60e3, 135e3, 220e3];
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    for ppp in [drillstab::nonlinear::POINTS_PER_PERIOD, 80.0] {
        let mut o = NonlinearOptions::default();
        o.sim.points_per_period = ppp;
        g.bench_function(format!("map_speed_3_points_ppp{ppp}"), |b| {
            b.iter(|| map_speed(black_box(&model), w, &wobs, black_box(&o)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
