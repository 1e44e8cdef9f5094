//! Issue #4 acceptance: on the default set, the adaptive chart's boundary agrees with
//! W0_max(Ω) from the characteristic route within the chart's resolution.

use drillstab::analysis::chart::{trace_chart, ChartSpec};
use drillstab::analysis::wob_limit::wob_limit;
use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use std::collections::BTreeMap;

/// The WOBs where the boundary polylines cross the vertical line at `speed`.
fn boundary_wobs_at(boundary: &[Vec<(f64, f64)>], speed: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for line in boundary {
        for seg in line.windows(2) {
            let ((s0, w0), (s1, w1)) = (seg[0], seg[1]);
            if (s0 - speed) * (s1 - speed) <= 0.0 && s0 != s1 {
                let t = (speed - s0) / (s1 - s0);
                out.push(w0 + t * (w1 - w0));
            }
        }
    }
    out
}

#[test]
fn chart_boundary_matches_wob_limit_within_the_resolution() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    let spec = ChartSpec {
        speed: (10.0, 40.0),
        wob: (10e3, 250e3),
        coarse_cells: 8,
        levels: 3,
    };
    let chart = trace_chart(
        &spec,
        &BTreeMap::new(),
        |s, w| model.chart_node(s, w),
        |_| Ok(()),
    )
    .unwrap();
    let cell_wob = (spec.wob.1 - spec.wob.0) / spec.finest_cells() as f64;
    for speed in [15.0, 20.0, 30.0, 38.0] {
        let limit = wob_limit(&model, speed)
            .unwrap()
            .wob()
            .expect("a WOB limit above the threshold");
        let crossings = boundary_wobs_at(&chart.boundary, speed);
        let nearest = crossings
            .iter()
            .copied()
            .min_by(|a, b| (a - limit).abs().total_cmp(&(b - limit).abs()))
            .expect("the boundary crosses this speed");
        // linear interpolation of the growth rate between nodes: within one finest cell
        assert!(
            (nearest - limit).abs() < cell_wob,
            "Ω = {speed}: chart {:.2} kN vs W0_max {:.2} kN (cell {:.2} kN)",
            nearest / 1e3,
            limit / 1e3,
            cell_wob / 1e3
        );
    }
    // below the threshold speed (≈ 12.1 rad/s) there is no stable node at all
    assert!(chart
        .nodes
        .iter()
        .filter(|n| n.speed < 11.5)
        .all(|n| n.value.class != drillstab::analysis::chart::NodeClass::Stable));
}
