//! A stability chart at 256×256-equivalent boundary resolution (16 coarse cells, 4 levels),
//! n_a = n_t = 4, every node an SDM verdict, over 10–300 rpm and 1–300 kN.

use criterion::{criterion_group, criterion_main, Criterion};
use drillstab::analysis::chart::{trace_chart, ChartSpec};
use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use std::collections::BTreeMap;

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let params = Params::default()
        .with_override("model.axial_modes", "4")
        .and_then(|p| p.with_override("model.torsional_modes", "4"))
        .and_then(|p| p.with_override("analysis.route", "modal"))
        .unwrap();
    let model = DrillingModel::new(&params).unwrap();
    let rpm = 2.0 * std::f64::consts::PI / 60.0;
    let spec = ChartSpec {
        speed: (10.0 * rpm, 300.0 * rpm),
        wob: (1e3, 300e3),
        coarse_cells: 16,
        levels: 4,
    };
    let run = || {
        trace_chart(
            &spec,
            &BTreeMap::new(),
            |s, w| model.chart_node(s, w),
            |_| Ok(()),
        )
        .unwrap()
    };
    let chart = run();
    eprintln!(
        "chart: {} SDM evaluations (brute force: {}), {} boundary polylines",
        chart.evaluations,
        (spec.finest_cells() + 1).pow(2),
        chart.boundary.len()
    );
    let mut group = c.benchmark_group("chart");
    group.sample_size(10);
    group.bench_function("chart_256_na4_nt4", |b| b.iter(run));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
