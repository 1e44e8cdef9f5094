//! Validated options and the step choice.
//!
//! # Step
//!
//! h = min(T_min/p, 1/ω_stiff, τ0/10, 1/(4 ν_max), h_max) with p = `points_per_period`,
//! T_min = 2π/ω_max, where ω_max, the fastest motion the step resolves, is the largest of
//!
//! * the natural frequencies √(K_ii/M_ii) of the modes,
//! * the bit-referred cutting stiffness √(k_w β_aᵀM⁻¹β_a),
//! * the bit-referred cutting torque stiffness √(k_T |dU/dΦ| β_tᵀM⁻¹β_t),
//!
//! and ω_stiff, the stiff parts that the step keeps stable (h ω_stiff ≤ 1, well inside RK4's
//! limit of 2.8) without resolving them, is the largest of
//!
//! * the frequencies of the residual-flexibility coordinates (quasi-static carriers of the
//!   modes left out: only their static flexibility is physical),
//! * the bit-referred contact-regularisation stiffness √((k_w + N aσℓ/δ_d) β_aᵀM⁻¹β_a),
//!   which acts only while 0 < d < δ_d (the bit crosses that band in about one step at
//!   any step; the crossing is an O(h) event like stick),
//!
//! and ν_max the largest damping rate, max(|C_ii|/M_ii, |c_μ| β_tᵀM⁻¹β_t). The step is then
//! shortened so that the duration is a whole number of steps: h = duration/⌈duration/h⌉.
//! `tests/sim_step.rs` measures what this step costs the statistics against steps two and
//! ten times finer: a smooth oscillation to 10⁻⁵, a stick-slip cycle's mean ROP and severity
//! to 1 %, its stuck fraction to 20 % (a grazing minimum makes that one sensitive)
//! (docs/model.md#the-integrator-and-its-step).

use super::stepper::Rhs;
use super::{Sample, SimError, SimOptions, MAX_STEPS};
use crate::steady::SteadyState;
use std::f64::consts::PI;

/// [`SimOptions`] whose every value has been checked (once, by [`Valid::new`]).
pub(super) struct Valid<'a>(pub &'a SimOptions);

/// The sizes of a run: its step and what follows from it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Plan {
    /// h \[s\]
    pub h: f64,
    pub steps: usize,
    /// history nodes before t = 0 (4τ0/h + 2)
    pub pre: usize,
    /// history nodes kept (max(30 s, 200 τ0)/h + pre)
    pub keep: usize,
    /// a sample is recorded every `stride` steps (⌈steps/rows⌉; 1 for every step)
    pub stride: usize,
    /// start of the summary window: duration·(1 − analysis fraction) \[s\]
    pub window_start: f64,
}

fn invalid(name: &'static str, value: f64, accepted: &'static str) -> SimError {
    SimError::Invalid {
        name,
        value,
        accepted,
    }
}

impl<'a> Valid<'a> {
    /// Checks every option: 0 < duration ≤ 1e6 s, points per period ≥ 8, max step > 0,
    /// analysis fraction in (0, 1], contact smoothing > 0, finite perturbations.
    pub fn new(o: &'a SimOptions) -> Result<Self, SimError> {
        if !(o.duration.is_finite() && o.duration > 0.0 && o.duration <= 1e6) {
            return Err(invalid(
                "duration",
                o.duration,
                "must be a time > 0 and at most 1e6 s (e.g. \"60 s\", \"2 min\")",
            ));
        }
        if !(o.points_per_period.is_finite() && o.points_per_period >= 8.0) {
            return Err(invalid(
                "points per period",
                o.points_per_period,
                "must be at least 8 (default 80)",
            ));
        }
        if let Some(h) = o.max_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(invalid("max step", h, "must be a time > 0 (e.g. \"1 ms\")"));
            }
        }
        if !(o.analysis_fraction > 0.0 && o.analysis_fraction <= 1.0) {
            return Err(invalid(
                "analysis fraction",
                o.analysis_fraction,
                "must be in (0, 1]",
            ));
        }
        if !(o.contact_smoothing.is_finite() && o.contact_smoothing > 0.0) {
            return Err(invalid(
                "contact smoothing",
                o.contact_smoothing,
                "must be a length > 0 (e.g. \"0.1 mm\")",
            ));
        }
        for (name, v) in [
            ("bit speed perturbation", o.perturbation.bit_speed),
            ("axial perturbation", o.perturbation.bit_axial_velocity),
        ] {
            if !v.is_finite() {
                return Err(invalid(name, v, "must be finite"));
            }
        }
        Ok(Self(o))
    }

    /// δ_d = min(contact smoothing, d0/2): never more than half the steady depth of cut,
    /// so the steady state is untouched by the regularisation.
    pub fn contact_smoothing(&self, d0: f64) -> f64 {
        self.0.contact_smoothing.min(0.5 * d0)
    }

    /// The step and the sizes of the run (module documentation), checked against
    /// [`MAX_STEPS`] and the memory budget.
    pub fn plan(&self, rhs: &Rhs, steady: &SteadyState) -> Result<Plan, SimError> {
        let o = self.0;
        let (steps, pre, keep) = run_sizes(o, self.auto_step(rhs, steady), rhs.tau0)?;
        let stride = if o.output_rows == 0 {
            1
        } else {
            steps.div_ceil(o.output_rows).max(1)
        };
        Ok(Plan {
            h: o.duration / steps as f64,
            steps,
            pre,
            keep,
            stride,
            window_start: o.duration * (1.0 - o.analysis_fraction),
        })
    }

    /// h = min(T_min/p, 1/ω_stiff, τ0/10, 1/(4ν_max), h_max) before the whole-number
    /// adjustment (module documentation).
    fn auto_step(&self, rhs: &Rhs, steady: &SteadyState) -> f64 {
        let (s, bit) = (rhs.s, rhs.bit);
        let (mut w_max, mut w_stiff, mut rate): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..s.n_q() {
            let w = (s.stiffness[i] * rhs.inv_m[i]).sqrt();
            if s.is_residual(i) {
                w_stiff = w_stiff.max(w);
            } else {
                w_max = w_max.max(w);
            }
            rate = rate.max(s.damping[(i, i)].abs() * rhs.inv_m[i]);
        }
        let coeffs = bit.linear_coefficients(rhs.omega, rhs.w_bar);
        let k_contact = bit.wearflat_force() * rhs.blades / rhs.delta_d;
        w_max = w_max.max((coeffs.k_w * rhs.ba_mb).sqrt());
        w_max = w_max.max((coeffs.k_t * steady.feed_per_radian.abs() * rhs.bt_mb).sqrt());
        w_stiff = w_stiff.max(((coeffs.k_w + k_contact) * rhs.ba_mb).sqrt());
        rate = rate.max(coeffs.c_mu.abs() * rhs.bt_mb);
        let mut h = (2.0 * PI / w_max.max(1e-9)) / self.0.points_per_period;
        if w_stiff > 0.0 {
            h = h.min(1.0 / w_stiff);
        }
        h = h.min(rhs.tau0 / 10.0);
        if rate > 0.0 {
            h = h.min(0.25 / rate);
        }
        if let Some(m) = self.0.max_step {
            h = h.min(m);
        }
        h
    }
}

/// The sizes of a run with automatic step `h_auto`, checked before anything is allocated:
/// (steps, history nodes before t = 0, history nodes kept). The step is the duration over
/// the steps, so a duration shorter than one automatic step shrinks it and lengthens the
/// delay history (4τ0/h nodes) in proportion; every size is computed in `f64` and must fit
/// [`MAX_STEPS`] and the memory budget.
fn run_sizes(o: &SimOptions, h_auto: f64, tau0: f64) -> Result<(usize, usize, usize), SimError> {
    let steps = (o.duration / h_auto).ceil().max(1.0);
    if steps.is_nan() || steps > MAX_STEPS {
        return Err(invalid(
            "duration",
            o.duration,
            "needs more than 2e8 steps at the step the model requires; shorten it",
        ));
    }
    let h = o.duration / steps;
    let pre = (4.0 * tau0 / h).ceil() + 2.0;
    let keep = (30.0f64.max(200.0 * tau0) / h).ceil() + pre;
    let nodes = (2.0 * keep).min(steps + pre + 1.0);
    let rows = if o.output_rows == 0 {
        steps
    } else {
        (o.output_rows as f64).min(steps)
    } + 2.0;
    // a node is 6 values plus its stack entry, doubled for the reallocation; a row a Sample
    let bytes = nodes * 2.0 * (6.0 * 8.0 + 16.0) + rows * std::mem::size_of::<Sample>() as f64;
    crate::budget::check(
        bytes,
        || {
            format!(
                "a run of {steps:.0} steps of h = {h:.3e} s with a delay history of \
                 {nodes:.3e} nodes"
            )
        },
        || {
            if o.duration < h_auto {
                format!(
                    "the duration {:e} s is shorter than one step of the model ({h_auto:.3e} \
                     s) and shrinks the step with it; give --duration of at least {h_auto:.3e} s",
                    o.duration
                )
            } else {
                "give a larger --max-step, fewer --rows or a shorter --duration".to_string()
            }
        },
    )?;
    Ok((steps as usize, pre as usize, keep as usize))
}
