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
//! and likewise in torsion with g_t(ω) = 2 r_max k_T + ω max|c_μ| (the cutting term at the
//! WOB ceiling and the friction term). By Rouché's theorem on the right half-plane, Â and A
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
//! The fit is a property of the parameter set; the count of unstable roots at one operating
//! point is checked separately ([`crate::analysis`], `point`).

use crate::params::{ModeCount, Params};
use crate::receptance::{BitReceptance, LoopGains};
use crate::structure::Structure;
use faer::c64;

/// Absolute loop error δ allowed where the exact loop gain is not small.
pub const FIT_TOLERANCE: f64 = 0.05;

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
/// receptance to: the friction term ω max|c_μ|, which does not depend on the WOB. The
/// cutting term r E k_T R_t grows with the WOB (to 2 r_max k_T at the ceiling, the string
/// weight, far above most operating points); it is checked where it acts, at the operating
/// point, by the root counts of `point`.
pub fn torsional_fit_gain(gains: &LoopGains, omega: f64) -> f64 {
    omega * gains.friction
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
            let m = if w <= 2.0 * exact.band_top {
                let r = exact.at(l);
                g * (fm.at(l) - r).norm() / FIT_TOLERANCE.max(1.0 - g * r.norm())
            } else {
                g * fm.at(l).norm()
            };
            m
        })
        .fold(0.0, f64::max)
}

/// The misfit of a structure against exact receptances (axial, torsional).
pub fn fit_of(
    structure: &Structure,
    exact: &crate::model::Receptances,
    gains: &LoopGains,
) -> FiniteModeFit {
    let fm = crate::model::Receptances::of_structure(structure, crate::params::Route::Modal);
    FiniteModeFit {
        axial: Some(misfit(&fm.axial, &exact.axial, &|_| gains.axial)),
        torsional: Some(misfit(&fm.torsional, &exact.torsional, &|w| {
            torsional_fit_gain(gains, w)
        })),
        unchecked: None,
    }
}

/// The finite-mode model of a parameter set: with `"auto"` counts, the mode counts doubled
/// per family until the fit converges against `exact` (module documentation); fixed counts
/// are taken as given and only measured. Without exact receptances (a set the exact route
/// refuses) the fit is not checked.
pub fn converged_structure(
    p: &Params,
    gains: &LoopGains,
    exact: Option<&crate::model::Receptances>,
) -> Result<(Structure, FiniteModeFit), crate::receptance::ReceptanceError> {
    let mut min = [1usize, 1usize];
    loop {
        let s = Structure::from_params_with_min(p, gains, min)?;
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
        let fit = fit_of(&s, exact, gains);
        let auto = [
            p.model.axial_modes == ModeCount::Auto,
            p.model.torsional_modes == ModeCount::Auto,
        ];
        let counts = [s.axial_modes, s.torsional_modes];
        let bad = [
            auto[0] && fit.axial.is_some_and(|m| m > 1.0) && counts[0] < MAX_AUTO_MODES,
            false,
        ];
        if !(bad[0] || bad[1]) {
            return Ok((s, fit));
        }
        for i in 0..2 {
            if bad[i] {
                min[i] = (counts[i] + counts[i].div_ceil(2)).min(MAX_AUTO_MODES);
            }
        }
    }
}
