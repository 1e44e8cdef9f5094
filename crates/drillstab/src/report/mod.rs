//! Plots and reports.

pub mod figures;
pub mod plot;
