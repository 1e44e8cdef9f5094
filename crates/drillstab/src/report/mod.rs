//! Plots and reports.

pub mod figures;
pub mod html;
pub mod paper;
pub mod plot;
