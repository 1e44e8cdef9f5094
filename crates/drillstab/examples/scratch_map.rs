use drillstab::nonlinear::{map, NonlinearOptions};
use drillstab::{DrillingModel, Params};
use std::time::Instant;
fn main() {
    let params = Params::default();
    let model = DrillingModel::new(&params).unwrap();
    let a: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (n, m) = (a[0] as usize, a[1] as usize);
    let speeds: Vec<f64> = (0..n).map(|i| a[2] + (a[3]-a[2]) * i as f64 / (n-1).max(1) as f64).collect();
    let wobs: Vec<f64> = (0..m).map(|i| 1e3*(a[4] + (a[5]-a[4]) * i as f64 / (m-1).max(1) as f64)).collect();
    let mut o = NonlinearOptions::default();
    o.test.segment = a[6];
    o.sim.points_per_period = a[7];
    let t0 = Instant::now();
    let r = map(&model, &speeds, &wobs, &o, &|_| {}).unwrap();
    let el = t0.elapsed().as_secs_f64();
    let mut cls = String::new(); let mut t = 0.0;
    for col in &r { for nd in col { cls.push_str(&format!("{:?}", nd.class).chars().take(2).collect::<String>()); cls.push(' '); t += nd.small.time + nd.large.time; } cls.push('\n'); }
    println!("{el:.1} s wall, sim time {t:.0} s\n{cls}");
}
