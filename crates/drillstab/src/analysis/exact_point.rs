//! The exact route's verdict at one operating point, every root certified by a count
//! (docs/model.md#certified-roots).
//!
//! The non-trivial characteristic roots at (Ω, W0) are the zeros of the scalar
//! characteristic function F(λ; d0) = A B + d0 N of the continuous string
//! ([`DepthOfCutCharacteristic`]). Two counts make the verdict and the roots certain:
//!
//! * the number Z of zeros in the open right half-plane, by the argument principle along
//!   the imaginary axis ([`rhp_zeros`]): stable exactly when Z = 0;
//! * the zeros in a rectangle Re λ ∈ [−s, σ_top], Im λ ∈ [−ε, ω_top] (the upper half-plane:
//!   roots come in conjugate pairs), by [`crate::numerics::zeros_in_rect`]: counts on
//!   subdivided rectangles (the known poles of F, the damped modes of the string, taken
//!   out), Newton inside each rectangle that holds one zero. σ_top grows until the
//!   rectangle holds all Z unstable zeros; s grows (1, 4, 16, … 1/s) until it holds at
//!   least one zero, so that a stable point's rightmost root is found too.
//!
//! No root is ever a single Newton start: a root is reported only inside a rectangle whose
//! count is one. The same count on the finite-mode model's F (its receptances) is the
//! check of the SDM model at the point: the two counts must agree.

use super::wob_limit::{rhp_zeros, DepthOfCutCharacteristic};
use crate::model::{DrillingModel, Mechanism, ModelAt, ModelError, PointVerdict, Receptances};
use crate::numerics::{zeros_in_rect, Rect, RootSearch};
use crate::params::Route;
use faer::c64;
use std::sync::Arc;

/// The exact route's certified verdict at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactVerdict {
    /// No characteristic root in the closed right half-plane.
    pub stable: bool,
    /// Z: characteristic roots in the right half-plane (conjugates counted).
    pub unstable_roots: usize,
    /// The roots found in `search` (Im λ ≥ 0), rightmost first [1/s].
    pub roots: Vec<c64>,
    /// The rectangle searched (its left edge is how far left the roots are complete).
    pub search: Rect,
    /// The loop the rightmost root comes from (when unstable).
    pub mechanism: Option<Mechanism>,
    /// The same count on the finite-mode model (None: not clean, or no finite-mode model
    /// beside the exact route).
    pub finite_mode_unstable_roots: Option<usize>,
    /// The elastic mode counts [axial, torsional] of the finite-mode model checked
    /// ([`DrillingModel::for_point`]).
    pub finite_mode_modes: [usize; 2],
}

impl ExactVerdict {
    /// The rightmost root, if any was found.
    pub fn rightmost(&self) -> Option<c64> {
        self.roots.first().copied()
    }

    /// The finite-mode model has as many unstable roots as the continuous string.
    pub fn finite_mode_agrees(&self) -> Option<bool> {
        self.finite_mode_unstable_roots
            .map(|n| n == self.unstable_roots)
    }
}

/// Most roots reported (the rightmost ones).
pub const MAX_REPORTED_ROOTS: usize = 8;

/// Most times [`DrillingModel::for_point`] grows the finite-mode model at one point.
pub const MAX_REFINEMENTS: usize = 6;

impl DrillingModel {
    /// The exact route's certified verdict at (Ω, W0) (module documentation); None on the
    /// modal route, with damping that couples axial and torsional coordinates, or where a
    /// count is not clean (a root on the imaginary axis). The check counts the roots of the
    /// finite-mode model of [`DrillingModel::for_point`].
    pub fn exact_point(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<Option<ExactVerdict>, ModelError> {
        let Some(at) = self.exact_count(rotary_speed, wob)? else {
            return Ok(None);
        };
        let (fm_model, fm_count) = self.refine_at(rotary_speed, &at)?;
        Ok(exact_verdict(&at, &fm_model, fm_count))
    }

    /// [`DrillingModel::for_point`], [`DrillingModel::point`] on it and
    /// [`DrillingModel::exact_point`] from one exact count and one refinement (`point`
    /// computed the count three times): the finite-mode model checked at (Ω, W0), its
    /// verdict, and the exact route's (None where `exact_point` gives none).
    pub fn point_with_exact(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<(ModelAt<'_>, PointVerdict, Option<ExactVerdict>), ModelError> {
        let Some(at) = self.exact_count(rotary_speed, wob)? else {
            let m = self.for_wob(wob)?;
            let v = m.point_here(rotary_speed, wob)?;
            return Ok((m, v, None));
        };
        let (m, count) = self.refine_at(rotary_speed, &at)?;
        let v = m.point_here(rotary_speed, wob)?;
        let exact = exact_verdict(&at, &m, count);
        Ok((m, v, exact))
    }

    /// The finite-mode model to answer at (Ω, W0): the one of [`DrillingModel::for_wob`]
    /// where its count of unstable roots is the exact route's, else that model with its
    /// `"auto"` families grown by half until the counts agree (at most
    /// [`MAX_REFINEMENTS`] times; then the last, whose disagreement `exact_point` reports).
    /// The model itself off the exact route or where the exact count is not clean.
    pub fn for_point(&self, rotary_speed: f64, wob: f64) -> Result<ModelAt<'_>, ModelError> {
        match self.exact_count(rotary_speed, wob)? {
            Some(at) => Ok(self.refine_at(rotary_speed, &at)?.0),
            None => self.for_wob(wob),
        }
    }

    /// The right-half-plane root count at (Ω, W0) of this model's finite-mode model as it is
    /// (no refinement; None: not clean), by the count of the exact route with its receptances.
    pub fn finite_mode_count(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<Option<usize>, ModelError> {
        let d0 = self.steady(rotary_speed, wob)?.depth_of_cut;
        finite_mode_count(self, rotary_speed, d0)
    }

    /// The exact count at (Ω, W0) (None: off the exact route, coupled damping, or not clean).
    fn exact_count(&self, rotary_speed: f64, wob: f64) -> Result<Option<ExactCount>, ModelError> {
        if self.route() != Route::Exact || DepthOfCutCharacteristic::coupled_damping(self) {
            return Ok(None);
        }
        let d0 = self.steady(rotary_speed, wob)?.depth_of_cut;
        let ch = DepthOfCutCharacteristic::new(self, rotary_speed)?;
        let grid = ch.frequency_grid();
        let ch = ch.tabulated(&grid);
        let Some(unstable) = rhp_zeros(|l| ch.characteristic(l, d0), &grid) else {
            return Ok(None);
        };
        Ok(Some(ExactCount {
            wob,
            d0,
            ch,
            grid,
            unstable,
        }))
    }

    /// The refinement of [`DrillingModel::for_point`] against an exact count, and the
    /// finite-mode count of the model it ends with (None: not clean).
    fn refine_at(
        &self,
        rotary_speed: f64,
        at: &ExactCount,
    ) -> Result<(ModelAt<'_>, Option<usize>), ModelError> {
        let mut m = self.for_wob(at.wob)?;
        for _ in 0..MAX_REFINEMENTS {
            let count = finite_mode_count(&m, rotary_speed, at.d0)?;
            if count.is_none_or(|n| n == at.unstable) {
                return Ok((m, count));
            }
            match m.more_modes()? {
                Some(more) => m = ModelAt::Refined(more),
                None => return Ok((m, count)),
            }
        }
        let count = finite_mode_count(&m, rotary_speed, at.d0)?;
        Ok((m, count))
    }
}

/// The exact verdict from the count `at` and the finite-mode model checked against it (its
/// count `fm_count`); None when the counted root search fails.
fn exact_verdict(
    at: &ExactCount,
    fm_model: &DrillingModel,
    fm_count: Option<usize>,
) -> Option<ExactVerdict> {
    let (roots, search) = certified_roots(&at.ch, at.d0, &at.grid, at.unstable)?;
    let mechanism = match roots.first() {
        Some(&r) if at.unstable > 0 => at.ch.mechanism_of_root(r, at.d0),
        _ => None,
    };
    Some(ExactVerdict {
        stable: at.unstable == 0,
        unstable_roots: at.unstable,
        roots,
        search,
        mechanism,
        finite_mode_unstable_roots: fm_count,
        finite_mode_modes: [
            fm_model.structure.axial_modes,
            fm_model.structure.torsional_modes,
        ],
    })
}

/// The exact route's count at one operating point, with what the root search needs.
struct ExactCount {
    wob: f64,
    d0: f64,
    ch: DepthOfCutCharacteristic,
    grid: Vec<f64>,
    unstable: usize,
}

/// Unstable roots of the finite-mode model of `m` at (Ω, d0) by the same count (its
/// receptances in F).
fn finite_mode_count(
    m: &DrillingModel,
    rotary_speed: f64,
    d0: f64,
) -> Result<Option<usize>, ModelError> {
    let fm = DepthOfCutCharacteristic::with_receptances(
        m,
        rotary_speed,
        Arc::new(Receptances::of_structure(&m.structure, Route::Modal)),
    )?;
    Ok(rhp_zeros(
        |l| fm.characteristic(l, d0),
        &fm.frequency_grid(),
    ))
}

/// The rightmost roots of F(·; d0) by the counted search of the module documentation.
pub(crate) fn certified_roots(
    ch: &DepthOfCutCharacteristic,
    d0: f64,
    grid: &[f64],
    unstable: usize,
) -> Option<(Vec<c64>, Rect)> {
    // with a driven top, F·Q: the zeros of F, the known poles of the clamped string
    let torsion_in = ch.has_torsional_poles(d0);
    let f = |l: c64| match ch.top_factor(l).filter(|_| torsion_in) {
        Some(q) => ch.characteristic(l, d0) * q,
        None => ch.characteristic(l, d0),
    };
    let top = *grid.last()?;
    let eps = 0.5 * grid[0];
    let period = ch.blades_times_speed();
    let opts = RootSearch {
        max_step: (period / 48.0).min(top / 64.0),
        min_size: 1e-9 * top,
        max_rects: 4000,
    };
    let all_poles = ch.poles(d0);
    let (mut left, mut right) = (1.0f64, 1.0f64);
    for _ in 0..12 {
        let rect = Rect {
            re: (-left, right),
            im: (-eps, top),
        };
        let grown = |p: &c64| {
            p.re >= -2.0 * left && p.re <= 2.0 * right && p.im >= -top && p.im <= 2.0 * top
        };
        let poles: Vec<c64> = all_poles.iter().copied().filter(grown).collect();
        let Some(found) = zeros_in_rect(&f, rect, &poles, &opts) else {
            // a root or pole on the rectangle's edge: move the edges
            left *= 1.37;
            right *= 1.29;
            continue;
        };
        let in_rhp: usize = found
            .iter()
            .filter(|z| z.root.re > 0.0)
            .map(|z| z.multiplicity * if z.root.im > eps { 2 } else { 1 })
            .sum();
        if in_rhp < unstable {
            right *= 4.0;
            continue;
        }
        if found.is_empty() && left < 1e4 {
            left *= 4.0;
            continue;
        }
        let mut roots: Vec<c64> = found
            .iter()
            .map(|z| c64::new(z.root.re, z.root.im.abs()))
            .collect();
        roots.truncate(MAX_REPORTED_ROOTS);
        return Some((roots, rect));
    }
    None
}
