//! Plots and reports.

pub mod figures;
pub mod limit_figures;
pub mod plot;
