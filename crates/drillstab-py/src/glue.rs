//! Input checks and error classification that live in the CLI today
//! (`crates/drillstab-cli/src/common.rs`: `SPEED_RANGE`, `WOB_LIMIT`, `check_speed`,
//! `check_wob`, `model_error`; `simulate_cmd.rs`: the simulation's error classes and
//! `summary.json`). Copied here with the same messages, the option name replaced by the
//! Python argument's; to be moved into the library and shared.

use crate::convert::{runtime_error, value_error, Quantity};
use drillstab::analysis::ModelError;
use pyo3::PyErr;

pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// Rotary speeds the model is meant for, 0.1 rpm to 1000 rpm, in rad/s.
pub const SPEED_RANGE: (f64, f64) = (0.1 / RPM_PER_RAD_S, 1000.0 / RPM_PER_RAD_S);

/// Largest |WOB| accepted anywhere, 100 MN.
pub const WOB_LIMIT: f64 = 1e8;

/// Most speeds of one W0_max sweep (the CLI's `MAX_SPEEDS`).
pub const MAX_SPEEDS: usize = 2000;

/// The CLI's `check_speed`.
pub fn check_speed(arg: &str, q: &Quantity) -> Result<f64, PyErr> {
    let speed = q.value;
    if speed.is_finite() && (SPEED_RANGE.0..=SPEED_RANGE.1).contains(&speed) {
        return Ok(speed);
    }
    Err(value_error(format!(
        "{arg} {}: the rotary speed must be > 0, from 0.1 rpm to 1000 rpm ({:.4} to \
         {:.1} rad/s), the range the model is meant for",
        q.shown, SPEED_RANGE.0, SPEED_RANGE.1
    )))
}

/// The CLI's `check_wob`.
pub fn check_wob(arg: &str, q: &Quantity) -> Result<f64, PyErr> {
    let wob = q.value;
    if wob.is_finite() && wob.abs() <= WOB_LIMIT {
        return Ok(wob);
    }
    Err(value_error(format!(
        "{arg} {}: a WOB must be finite and at most 100 MN in magnitude (typical: \
         10 kN to 500 kN)",
        q.shown
    )))
}

/// The CLI's `model_error`: a failure that comes from the operating point, or from a route
/// that cannot be combined with the damping, is the caller's input (`ValueError`); an input
/// too large for the budget or the engine too; the rest is a failed computation
/// (`RuntimeError`, with `context` in front as the CLI puts it).
pub fn model_error(e: ModelError, context: Option<&str>) -> PyErr {
    use drillstab::receptance::ReceptanceError;
    let input = match &e {
        ModelError::OperatingPoint(_)
        | ModelError::Receptance(ReceptanceError::Undamped { .. })
        | ModelError::Receptance(ReceptanceError::QuasiStatic)
        | ModelError::Receptance(ReceptanceError::BandTooWide { .. }) => true,
        ModelError::Dde(d) => d.is_input_size(),
        _ => false,
    };
    if input {
        return value_error(e.to_string());
    }
    runtime_error(match context {
        Some(c) => format!("{c}: {e}"),
        None => e.to_string(),
    })
}

/// `summary.json` of `drillstab simulate` (the CLI's `simulate_cmd::run`), for the
/// simulation's `"summary"`.
pub fn sim_summary(
    model: &drillstab::analysis::DrillingModel,
    r: &drillstab::sim::SimResult,
    speed: f64,
    wob: f64,
    duration: f64,
    kick: f64,
    kick_axial: f64,
) -> serde_json::Value {
    let params = &model.params;
    let sm = &r.summary;
    let st = &r.steady;
    let finite = |x: f64| if x.is_finite() { Some(x) } else { None };
    serde_json::json!({
        "operating_point": {
            "rotary_speed_rad_s": speed,
            "rotary_speed_rpm": speed * 60.0 / (2.0 * std::f64::consts::PI),
            "wob_N": wob,
            "top": params.model.top.as_str(),
            "axial_modes": model.structure.axial_modes,
            "torsional_modes": model.structure.torsional_modes,
            "residual_flexibility_coordinates": model.structure.residual,
        },
        "steady_state": {
            "rop_m_s": st.v0,
            "rop_m_h": st.v0 * 3600.0,
            "depth_of_cut_m": st.depth_of_cut,
            "delay_s": st.tau0,
            "wob_bit_N": r.wob_bar,
            "torque_on_bit_N_m": r.torque_bar,
        },
        "integration": {
            "method": "RK4, fixed step, cubic-Hermite history",
            "step_s": r.step,
            "steps": r.steps,
            "duration_s": duration,
            "perturbation_bit_speed_rad_s": kick,
            "perturbation_axial_velocity_m_s": kick_axial,
        },
        "window_start_s": sm.window_start,
        "mean_rop_m_s": finite(sm.mean_rop),
        "mean_rop_m_h": finite(sm.mean_rop * 3600.0),
        "stick_slip_severity": finite(sm.stick_slip_severity),
        "axial_severity": finite(sm.axial_severity),
        "bit_speed_min_rad_s": finite(sm.min_bit_speed),
        "bit_speed_max_rad_s": finite(sm.max_bit_speed),
        "bit_speed_mean_rad_s": finite(sm.mean_bit_speed),
        "stuck_fraction": sm.stuck_fraction,
        "off_bottom_fraction": sm.off_bottom_fraction,
        "dominant_frequency_rad_s": sm.dominant_frequency,
        "dominant_frequency_hz": sm.dominant_frequency / (2.0 * std::f64::consts::PI),
        "classification": sm.regime.as_str(),
    })
}
