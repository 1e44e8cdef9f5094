//! Plots and reports.

pub mod figures;
pub mod html;
pub mod limit_figures;
pub mod paper;
pub mod plot;
pub mod sim_figures;
