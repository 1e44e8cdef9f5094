//! drillstab: stability of coupled axial–torsional rotary drilling with axial rigid-body
//! dynamics, a state-dependent delay and velocity-weakening friction.
//!
//! From a description of the drill string, the bit and the rock ([`Params`]), the library
//! tells at which rotary speeds and weights on bit (WOB) steady drilling is stable, and
//! where it turns into stick-slip or bit bounce. Every quantity is SI inside (rad/s, N, m,
//! s); [`units`] parses quantities with units at the edges. The model, every equation and
//! the validation cases are documented in the repository's `docs/` (start at
//! `docs/model.md`).
//!
//! # From parameters to verdicts
//!
//! ```
//! use drillstab::{simulate, threshold_speed, wob_limit, DrillingModel, Params, SimOptions};
//!
//! // the embedded default set: 1000 m of 5 in pipe, 200 m of collars, PDC bit, soft rock
//! let params = Params::default();
//! let model = DrillingModel::new(&params)?;
//!
//! // one operating point: 20 rad/s, 100 kN
//! let verdict = model.point(20.0, 100e3)?;
//! println!("stable: {}, growth rate {:.4} 1/s", verdict.stable, verdict.growth_rate);
//!
//! // the maximum allowable WOB at 20 rad/s, and the threshold speed below which no WOB
//! // drills smoothly (exact route: no mode count)
//! let limit = wob_limit(&model, 20.0)?;
//! let w0_max = limit.wob().expect("a limit at 20 rad/s");
//! assert!((w0_max / 170_570.0 - 1.0).abs() < 1e-4);
//! let threshold = threshold_speed(&model)?.expect("a threshold");
//! assert!((threshold.rotary_speed - 10.470).abs() < 1e-3);
//!
//! // a short nonlinear simulation just above W0_max: the motion grows
//! let options = SimOptions { duration: 2.0, ..SimOptions::default() };
//! let run = simulate(&model, 20.0, 1.1 * w0_max, &options)?;
//! println!("{}", run.summary.regime.as_str());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Parallelism
//!
//! Sweeps over operating points (W0_max curves, charts, studies) run in parallel with
//! rayon. The library never sets faer's global parallelism: that is the host program's
//! choice. The CLI and the Python module call `faer::set_global_parallelism(faer::Par::Seq)`
//! once at start-up, so that faer runs sequentially inside the workers and every number is
//! the same whatever the thread count; a host that leaves faer's parallel default gets the
//! same answers to rounding.
//!
//! # Layout
//!
//! The modules follow the data: [`params`] → [`structure`] (with [`modes`] and the bit
//! [`receptance`]s) → [`bit`] (the bit–rock law) → [`steady`] → [`linear`] (the DDE) →
//! [`model`] (the drilling model noun) → [`analysis`] (point verdicts, charts, W0_max,
//! threshold, studies, ROP) beside [`sim`] (time simulation) and [`sim_verify`]; [`report`]
//! (figures, records, the HTML report) on top. [`dde`] and [`numerics`] are the numerical
//! core and know nothing about drilling.

#![warn(missing_docs)]

pub mod analysis;
pub mod bit;
pub mod boundary;
pub mod budget;
pub mod dde;
pub mod finite_mode;
pub mod friction_chain;
pub mod limits;
pub mod linear;
pub mod model;
pub mod modes;
pub mod nonlinear;
pub mod numerics;
pub mod params;
pub mod plausibility;
pub mod receptance;
pub mod report;
pub mod sim;
pub mod sim_verify;
pub mod steady;
pub mod structure;
pub mod task;
pub mod units;

pub use analysis::chart::{Chart, ChartSpec};
pub use analysis::wob_limit::{threshold_speed, wob_limit, wob_limits, Threshold, WobLimit};
pub use model::{DrillingModel, Mechanism, ModelError, Motion, PointVerdict};
pub use params::Params;
pub use sim::{simulate, SimOptions, SimResult};
pub use steady::SteadyState;
