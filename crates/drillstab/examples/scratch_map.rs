use drillstab::nonlinear::{map, NonlinearOptions};
use drillstab::{DrillingModel, Params};
use std::time::Instant;
fn main() {
    let params = Params::default();
    let model = DrillingModel::new(&params).unwrap();
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, m) = (a[0] as usize, a[1] as usize);
    let speeds: Vec<f64> = (0..n)
        .map(|i| a[2] + (a[3] - a[2]) * i as f64 / (n - 1).max(1) as f64)
        .collect();
    let wobs: Vec<f64> = (0..m)
        .map(|i| 1e3 * (a[4] + (a[5] - a[4]) * i as f64 / (m - 1).max(1) as f64))
        .collect();
    let t0 = Instant::now();
    let r = map(
        &model,
        &speeds,
        &wobs,
        &NonlinearOptions::default(),
        &|_| {},
    )
    .unwrap();
    println!("{:.1} s", t0.elapsed().as_secs_f64());
    for col in &r {
        for nd in col {
            println!("{:5.1} {:6.0} lin {} {:?} | a {:?} {:?} {:.0}s sev {:.2} | b {:?} {:?} {:?} {:.0}s sev {:.2} -> {:?}", nd.rotary_speed, nd.wob/1e3, nd.linear.stable, nd.linear.mechanism,
          nd.small.attractor, nd.small.summary.regime, nd.small.time, nd.small.summary.stick_slip_severity,
          nd.large.start, nd.large.attractor, nd.large.summary.regime, nd.large.time, nd.large.summary.stick_slip_severity, nd.class);
        }
    }
}
