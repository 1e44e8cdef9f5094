//! The finite-mode model held against the continuous string (docs/model.md#the-finite-mode-model-converged).
//!
//! The SDM verdicts, the simulation, maps and sweeps run on a finite set of coordinates
//! ([`Structure`]); the exact route sees the continuous string through its bit receptances.
//! Both enter the bit loops only through R_a(λ) and R_t(λ), so the finite-mode model is
//! right exactly when its receptances R̂ are close to the exact R *where the loops can see
//! the difference*. On λ = iω the axial loop is A = 1 + E k_w R_a with |E| ≤ 2, so
//!
//! ```text
//! |Â − A| ≤ g_a |R̂_a − R_a|,          g_a = 2 k_w,
//! |A|     ≥ 1 − g_a |R_a|,
//! ```
//!
//! and likewise in torsion with g_t(ω) = 2 r k_T + ω max|c_μ| (the cutting term at the WOB
//! the model is converged to, and the friction term: [`torsional_fit_gain`]). By Rouché's theorem on the right half-plane, Â and A
//! have the same number of unstable zeros for **every** delay τ0 wherever the receptance
//! error stays below the exact loop's distance from its critical point. Where the exact loop
//! gain reaches 1 (inside the band, where boundaries are) no bound can hold for every τ0; there
//! the error must be small in absolute terms, so that a boundary moves by little. The misfit
//! of one family is therefore
//!
//! ```text
//! m = max_ω  g(ω) |R̂(iω) − R(iω)| / max(δ, 1 − g(ω) |R(iω)|),      δ = FIT_TOLERANCE,
//! ```
//!
//! sampled at every resonance of both models (±½ bandwidth), between them and on a uniform
//! grid to twice the higher band top. `"auto"` mode counts grow by half until m ≤ 1 for both
//! families (at most [`MAX_AUTO_MODES`] modes each). This is what catches a
//! residual-flexibility coordinate that resonates into the bit loop: a single lightly damped
//! lump carrying the compliance the real string spreads over many modes has a peak
//! G_res/(2ζ) that the continuous string does not have.
//!
//! The axial fit is a property of the parameter set; the torsional one also of the WOB, through
//! the cutting term: [`crate::model::DrillingModel::for_wob`] holds the model to the WOB of
//! an operating point (in steps of 1/[`FIT_WOB_STEPS`] of the string's weight above the
//! wearflat load, so that the points of one sweep share a few models). The count of unstable
//! roots at one operating point is checked as well ([`crate::analysis::exact_point`], `point`).

use crate::params::{ModeCount, Params};
use crate::receptance::{BitReceptance, LoopGains};
use crate::structure::Structure;
use faer::c64;

/// Absolute loop error δ allowed where the exact loop gain is not small.
pub const FIT_TOLERANCE: f64 = 0.05;

/// The WOBs a finite-mode model is converged to: W_f + b (W_s − W_f)/FIT_WOB_STEPS, b = 0…,
/// with W_f the wearflat load and W_s the string's weight.
pub const FIT_WOB_STEPS: u32 = 20;

/// Largest number of modes of one family that `"auto"` counts reach while converging.
pub const MAX_AUTO_MODES: usize = 512;

/// How well the finite-mode model's receptances match the exact ones (misfit ≤ 1: within
/// the bound of the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteModeFit {
    /// The axial misfit m_a (None: not checked).
    pub axial: Option<f64>,
    /// The torsional misfit m_t (None: not checked).
    pub torsional: Option<f64>,
    /// Why the fit was not checked, if it was not.
    pub unchecked: Option<&'static str>,
}

impl FiniteModeFit {
    /// Both misfits checked and ≤ 1.
    pub fn converged(&self) -> bool {
        matches!((self.axial, self.torsional), (Some(a), Some(t)) if a <= 1.0 && t <= 1.0)
    }

    /// A fit that was not checked, and why.
    pub fn unchecked(why: &'static str) -> Self {
        Self {
            axial: None,
            torsional: None,
            unchecked: Some(why),
        }
    }
}

/// The torsional loop gain per unit receptance at ω that the fit holds the torsional
/// receptance to, with `fit` the loop gains at the WOB W_fit the model is converged to
/// ([`crate::bit::BitRock::loop_gains`]): the cutting term 2 r(W_fit) k_T plus the friction
/// term ω max|c_μ|. The cutting term grows with the WOB; the finite-mode model of
/// [`crate::model::DrillingModel::new`] is converged at W_fit = the wearflat load (friction
/// alone), and [`crate::model::DrillingModel::for_wob`] converges it again for the WOB of
/// an operating point. Where the bit-bounce roots lie inside the torsional band (a long
/// string, hard rock) the torsional modes near them change the coupled roots; a residual
/// coordinate standing in for them would move those roots across the axis.
pub fn torsional_fit_gain(fit: &LoopGains, omega: f64) -> f64 {
    fit.torsional + omega * fit.friction
}

/// Frequencies where two receptances are compared: every resonance of either and ±½ its
/// bandwidth, midpoints between consecutive resonances, and 256 evenly spaced points up to
/// twice the higher band top.
fn samples(fm: &BitReceptance, exact: &BitReceptance) -> Vec<f64> {
    let mut res: Vec<(f64, f64)> = fm
        .resonances
        .iter()
        .chain(&exact.resonances)
        .map(|r| (r.frequency, r.bandwidth))
        .collect();
    res.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut w = Vec::with_capacity(4 * res.len() + 256);
    for (i, &(f, bw)) in res.iter().enumerate() {
        w.extend([f, f - 0.5 * bw, f + 0.5 * bw]);
        if i > 0 {
            w.push(0.5 * (f + res[i - 1].0));
        }
    }
    let top = 2.0 * fm.band_top.max(exact.band_top);
    w.extend((1..=256).map(|i| top * i as f64 / 256.0));
    w.retain(|&x| x > 0.0 && x.is_finite());
    w
}

/// The misfit m of the module documentation between a finite-mode receptance and the
/// exact one, with loop gain `gain(ω)` per unit receptance: up to twice the top of the exact
/// receptance's band the bound of the module documentation; above, where the exact loops
/// are small and the exact receptance is no longer resolved, the finite-mode loop alone must
/// stay below 1 (m = g |R̂|), so that it cannot close on its own.
pub fn misfit(fm: &BitReceptance, exact: &BitReceptance, gain: &dyn Fn(f64) -> f64) -> f64 {
    samples(fm, exact)
        .into_iter()
        .map(|w| {
            let l = c64::new(0.0, w);
            let g = gain(w);
            if w <= 2.0 * exact.band_top {
                let r = exact.at(l);
                g * (fm.at(l) - r).norm() / FIT_TOLERANCE.max(1.0 - g * r.norm())
            } else {
                g * fm.at(l).norm()
            }
        })
        .fold(0.0, f64::max)
}

/// The misfit of a structure against exact receptances (axial, torsional).
pub fn fit_of(
    structure: &Structure,
    exact: &crate::model::Receptances,
    fit: &LoopGains,
) -> FiniteModeFit {
    let fm = crate::model::Receptances::of_structure(structure, crate::params::Route::Modal);
    FiniteModeFit {
        axial: Some(misfit(&fm.axial, &exact.axial, &|_| fit.axial)),
        torsional: Some(misfit(&fm.torsional, &exact.torsional, &|w| {
            torsional_fit_gain(fit, w)
        })),
        unchecked: None,
    }
}

/// The finite-mode model of a parameter set: with `"auto"` counts, the mode counts grown by
/// half per family, from at least `min`, until the fit against `exact` with the loop gains
/// `fit` converges (module documentation); fixed counts are taken as given and only
/// measured. `gains` are the band's ([`Structure::from_params`]). Without exact receptances
/// (a set the exact route refuses) the fit is not checked.
pub fn converged_structure(
    p: &Params,
    gains: &LoopGains,
    fit: &LoopGains,
    exact: Option<&crate::model::Receptances>,
    mut min: [usize; 2],
) -> Result<(Structure, FiniteModeFit), crate::receptance::ReceptanceError> {
    loop {
        let s = Structure::from_params_with_min(p, gains, fit, min)?;
        let Some(exact) = exact else {
            return Ok((
                s,
                FiniteModeFit::unchecked("the exact route refuses this set"),
            ));
        };
        if s.top == crate::params::TopBoundary::Lumped {
            return Ok((
                s,
                FiniteModeFit {
                    axial: Some(0.0),
                    torsional: Some(0.0),
                    unchecked: None,
                },
            ));
        }
        let measured = fit_of(&s, exact, fit);
        let auto = [
            p.model.axial_modes == ModeCount::Auto,
            p.model.torsional_modes == ModeCount::Auto,
        ];
        let counts = [s.axial_modes, s.torsional_modes];
        let bad = [
            auto[0] && measured.axial.is_some_and(|m| m > 1.0) && counts[0] < MAX_AUTO_MODES,
            auto[1] && measured.torsional.is_some_and(|m| m > 1.0) && counts[1] < MAX_AUTO_MODES,
        ];
        if !(bad[0] || bad[1]) {
            return Ok((s, measured));
        }
        for i in 0..2 {
            if bad[i] {
                min[i] = (counts[i] + counts[i].div_ceil(2)).min(MAX_AUTO_MODES);
            }
        }
    }
}
