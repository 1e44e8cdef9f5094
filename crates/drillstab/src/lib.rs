//! drillstab: stability of coupled axial–torsional rotary drilling with axial rigid-body
//! dynamics, state-dependent delay and velocity-weakening friction.
//!
//! The modules follow the data (see `docs/model.md` for every equation):
//! parameters → modes → bit–rock law → steady state → linear DDE → stability.
//! [`dde`] is a self-contained engine for linear delay equations and knows nothing about
//! drilling.

pub mod analysis;
pub mod bit;
pub mod budget;
pub mod dde;
pub mod limits;
pub mod linear;
pub mod modes;
pub mod numerics;
pub mod params;
pub mod receptance;
pub mod report;
pub mod sim;
pub mod sim_verify;
pub mod steady;
pub mod structure;
pub mod units;
