//! The nonlinear simulation against the linear verdict (issue #5): at an operating point,
//! kick the steady state by a tiny amount, measure the growth rate and frequency of the
//! response from its envelope ([`envelope_growth`]) and compare them with the rightmost
//! characteristic root of the linearization ([`DrillingModel::point`]).
//!
//! * Start: along the linear critical mode ([`crate::nonlinear::kick::along_mode`], its
//!   larger bit deviation ε·Ω or ε·V0, every other mode at rest), so that the envelope grows
//!   at σ* from the first cycle even where several roots are unstable; where the mode is not
//!   found, a bit-speed kick ε·Ω (torsional critical mode) or an axial-velocity kick ε·V0.
//!   The channel follows the mode: Φ̇_b − Ω (torsional) or U̇_b − V0 (axial)
//!   (ε = [`VerifyOptions::relative_kick`], default 1e-7, so the motion stays linear).
//! * Duration: long enough for `periods` periods of the critical mode and for the envelope
//!   to change by e⁴ (|σ*| T ≥ 4), capped at `max_duration`; for a growing mode also
//!   σ* T ≤ 9 (growth by at most e⁹ ≈ 8000, still linear). The envelope is fitted over the
//!   last `fit_fraction` of the run (faster modes have decayed by then).
//! * Agreement: the sign of the measured growth equals the linear verdict; the growth rates
//!   are also compared (relative error |σ_sim − σ*|/|σ*|), and the frequencies.

use crate::analysis::wob_limit::{wob_limit, WobMax};
use crate::analysis::{DrillingModel, ModelError, Motion, PointVerdict};
use crate::sim::{envelope_growth, simulate, Perturbation, SimError, SimOptions, Start};

/// Options of a verification run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyOptions {
    /// Kick relative to the steady speed (Ω, or V0 for an axial critical mode).
    pub relative_kick: f64,
    /// Minimum number of periods of the critical mode simulated.
    pub periods: f64,
    /// Shortest and longest simulated time \[s\].
    pub min_duration: f64,
    /// Longest simulated time \[s\].
    pub max_duration: f64,
    /// Fraction of the run, at its end, over which the envelope is fitted.
    pub fit_fraction: f64,
    /// Relative tolerance on the growth rate for `growth_matches`.
    pub growth_tolerance: f64,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        Self {
            relative_kick: 1e-7,
            periods: 30.0,
            min_duration: 20.0,
            max_duration: 300.0,
            fit_fraction: 2.0 / 3.0,
            growth_tolerance: 0.05,
        }
    }
}

/// The comparison at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verification {
    /// Ω [rad/s], W0 \[N\]
    pub rotary_speed: f64,
    /// W0 \[N\]
    pub wob: f64,
    /// The linear verdict at the point.
    pub linear: PointVerdict,
    /// Simulated time \[s\] and the fit window start \[s\].
    pub duration: f64,
    /// Start of the fit window \[s\].
    pub fit_from: f64,
    /// Measured growth rate [1/s] and angular frequency [rad/s] (None: fewer than four
    /// envelope peaks).
    pub measured_growth: Option<f64>,
    /// Measured frequency ω_sim [rad/s].
    pub measured_frequency: Option<f64>,
    /// The channel measured (the linear critical mode's motion).
    pub channel: Motion,
    /// Stable by the simulation (measured growth < 0).
    pub simulated_stable: Option<bool>,
    /// The verdicts agree.
    pub agree: bool,
    /// |σ_sim − σ*|/|σ*| and |ω_sim − ω*|/ω*.
    pub growth_error: Option<f64>,
    /// |ω_sim − ω*|/ω* [-]
    pub frequency_error: Option<f64>,
    /// growth_error ≤ the tolerance.
    pub growth_matches: bool,
}

/// Simulates a small perturbation at (Ω, W0) and compares with the linear verdict.
pub fn verify_point(
    model: &DrillingModel,
    rotary_speed: f64,
    wob: f64,
    options: &VerifyOptions,
) -> Result<Verification, SimError> {
    let o = options;
    let valid = o.relative_kick.is_finite()
        && o.relative_kick > 0.0
        && o.fit_fraction > 0.0
        && o.fit_fraction <= 1.0
        && o.min_duration > 0.0
        && o.max_duration >= o.min_duration;
    if !valid {
        return Err(SimError::Invalid {
            name: "verify options",
            value: o.relative_kick,
            accepted: "kick > 0, fit fraction in (0, 1], 0 < min duration ≤ max duration",
        });
    }
    let linear = model.point(rotary_speed, wob)?;
    let sigma = linear.growth_rate;
    let omega_c = linear.frequency;
    let mut duration = o.min_duration;
    if omega_c > 0.0 {
        duration = duration.max(o.periods * 2.0 * std::f64::consts::PI / omega_c);
    }
    if sigma.abs() > 0.0 {
        duration = duration.max(4.0 / sigma.abs() / o.fit_fraction);
    }
    duration = duration.min(o.max_duration);
    if sigma > 0.0 {
        duration = duration.min(9.0 / sigma);
    }
    let channel = linear.dominant;
    let st = linear.steady;
    let perturbation = match channel {
        Motion::Torsional => Perturbation {
            bit_speed: o.relative_kick * st.rotary_speed,
            bit_axial_velocity: 0.0,
        },
        Motion::Axial => Perturbation {
            bit_speed: 0.0,
            bit_axial_velocity: o.relative_kick * st.v0,
        },
    };
    // started along the critical mode where it is found (every other mode at rest, so the
    // envelope grows at σ from the first cycle even when several roots are unstable), else
    // from the kick
    let along = crate::nonlinear::kick::along_mode(
        model,
        (rotary_speed, wob),
        linear.rightmost_root,
        o.relative_kick,
    );
    let opts = SimOptions {
        duration,
        perturbation: if along.is_some() {
            Perturbation::default()
        } else {
            perturbation
        },
        output_rows: 0,
        start: along.map_or(Start::Kick, |e| Start::From(std::sync::Arc::new(e))),
        ..SimOptions::default()
    };
    let r = simulate(model, rotary_speed, wob, &opts)?;
    let t: Vec<f64> = r.samples.iter().map(|s| s.time).collect();
    let x: Vec<f64> = r
        .samples
        .iter()
        .map(|s| match channel {
            Motion::Torsional => s.bit_speed - st.rotary_speed,
            Motion::Axial => s.bit_axial_velocity - st.v0,
        })
        .collect();
    let fit_from = duration * (1.0 - o.fit_fraction);
    let measured = envelope_growth(&t, &x, fit_from, duration);
    let (measured_growth, measured_frequency) = match measured {
        Some((g, f)) => (Some(g), Some(f)),
        None => (None, None),
    };
    let simulated_stable = measured_growth.map(|g| g < 0.0);
    let growth_error = measured_growth
        .filter(|_| sigma != 0.0)
        .map(|g| (g - sigma).abs() / sigma.abs());
    let frequency_error = measured_frequency
        .filter(|_| omega_c > 0.0)
        .map(|f| (f - omega_c).abs() / omega_c);
    Ok(Verification {
        rotary_speed,
        wob,
        linear,
        duration,
        fit_from,
        measured_growth,
        measured_frequency,
        channel,
        simulated_stable,
        agree: simulated_stable == Some(linear.stable),
        growth_error,
        frequency_error,
        growth_matches: growth_error.is_some_and(|e| e <= o.growth_tolerance),
    })
}

/// The boundary at one speed and the two verifications on either side of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryVerification {
    /// Ω [rad/s]
    pub rotary_speed: f64,
    /// W0_max \[N\] (`wob_limit`)
    pub wob_max: f64,
    /// W_f = aσℓ \[N\]
    pub wearflat: f64,
    /// At W_f + 0.9 (W0_max − W_f): should be stable.
    pub below: Verification,
    /// At W_f + 1.1 (W0_max − W_f): should be unstable.
    pub above: Verification,
}

impl BoundaryVerification {
    /// Both verdicts agree with the linear ones, and the linear ones are stable below and
    /// unstable above.
    pub fn agree(&self) -> bool {
        self.below.agree
            && self.above.agree
            && self.below.linear.stable
            && !self.above.linear.stable
    }
}

/// Errors of [`verify_across_boundary`].
#[derive(Debug, thiserror::Error)]
pub enum BoundaryError {
    #[error(transparent)]
    /// A simulation failed.
    Sim(#[from] SimError),
    #[error(transparent)]
    /// The model failed.
    Model(#[from] ModelError),
    #[error("no stability boundary in WOB at {rotary_speed} rad/s: {what}")]
    /// No stability boundary in WOB at this speed.
    NoBoundary {
        /// Ω [rad/s]
        rotary_speed: f64,
        /// Why there is none.
        what: String,
    },
}

/// Verifies at W_f + 0.9 (W0_max − W_f) and W_f + 1.1 (W0_max − W_f), W0_max from
/// [`wob_limit`] at Ω.
pub fn verify_across_boundary(
    model: &DrillingModel,
    rotary_speed: f64,
    options: &VerifyOptions,
) -> Result<BoundaryVerification, BoundaryError> {
    verify_across_boundary_with_progress(model, rotary_speed, options, &|_, _| {})
}

/// [`verify_across_boundary`], calling `progress(done, total)` after each of its three
/// stages (W0_max, the simulation below, the simulation above; total = 3).
pub fn verify_across_boundary_with_progress(
    model: &DrillingModel,
    rotary_speed: f64,
    options: &VerifyOptions,
    progress: &dyn Fn(usize, usize),
) -> Result<BoundaryVerification, BoundaryError> {
    let limit = wob_limit(model, rotary_speed)?;
    progress(1, 3);
    let wob_max = match limit.wob_max {
        WobMax::Limit { wob, .. } => wob,
        WobMax::UnstableAtEveryWob => {
            return Err(BoundaryError::NoBoundary {
                rotary_speed,
                what: "unstable at every WOB (a speed outside the stability windows)".into(),
            })
        }
        WobMax::NoLimitBelow { ceiling } => {
            return Err(BoundaryError::NoBoundary {
                rotary_speed,
                what: format!("stable up to the search ceiling {:.0} kN", ceiling / 1e3),
            })
        }
    };
    let wearflat = model.bit.wearflat_force();
    let at = |f: f64| wearflat + f * (wob_max - wearflat);
    let below = verify_point(model, rotary_speed, at(0.9), options)?;
    progress(2, 3);
    let above = verify_point(model, rotary_speed, at(1.1), options)?;
    progress(3, 3);
    Ok(BoundaryVerification {
        rotary_speed,
        wob_max,
        wearflat,
        below,
        above,
    })
}
