use drillstab::analysis::wob_limit::{loop_thresholds, wob_limit_with, WobLimitOptions};
use drillstab::analysis::DrillingModel;
use drillstab::params::{ModeCount, Params, Route};
fn main() {
    for spec in ["mass-proportional", "rayleigh"] {
        for n in [0usize, 8, 16, 32, 64] {
            let mut p = Params::default();
            if spec == "mass-proportional" {
                p = p
                    .with_overrides(&[
                        ("damping.model", spec),
                        ("damping.axial_rate", "0.5"),
                        ("damping.torsional_rate", "0.5"),
                    ])
                    .unwrap()
                    .0;
            } else {
                p = p
                    .with_overrides(&[
                        ("damping.model", spec),
                        ("damping.axial_mass_rate", "0.5"),
                        ("damping.torsional_mass_rate", "0.05"),
                        ("damping.axial_stiffness_rate", "2e-3"),
                        ("damping.torsional_stiffness_rate", "1e-3"),
                    ])
                    .unwrap()
                    .0;
            }
            if n > 0 {
                p.analysis.route = Route::Modal;
                p.model.axial_modes = ModeCount::Fixed(n);
                p.model.torsional_modes = ModeCount::Fixed(n / 2);
            }
            let t = std::time::Instant::now();
            let m = match DrillingModel::new(&p) {
                Ok(m) => m,
                Err(e) => {
                    println!("{spec} n={n}: {e}");
                    continue;
                }
            };
            let th = loop_thresholds(&m, 0.2, 200.0).unwrap();
            let o = WobLimitOptions {
                confirm: false,
                wob_ceiling: None,
            };
            let w: Vec<_> = [20.0, 30.0, 60.0]
                .iter()
                .map(|&w| {
                    wob_limit_with(&m, w, &o)
                        .unwrap()
                        .wob()
                        .map(|x| (x / 1e3 * 10.0).round() / 10.0)
                })
                .collect();
            println!(
                "{spec} n={n}: th {:?} w0max {:?} {:?} band {} {}",
                th,
                w,
                t.elapsed(),
                m.receptances.axial.band_top,
                m.receptances.torsional.band_top
            );
        }
    }
}
