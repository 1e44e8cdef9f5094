//! Plots and reports.

pub mod figures;
pub mod plot;
pub mod sim_figures;
