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
use crate::model::{DrillingModel, Mechanism, ModelError, Receptances};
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

impl DrillingModel {
    /// The exact route's certified verdict at (Ω, W0) (module documentation); None on the
    /// modal route, with damping that couples axial and torsional coordinates, or where a
    /// count is not clean (a root on the imaginary axis).
    pub fn exact_point(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<Option<ExactVerdict>, ModelError> {
        if self.route() != Route::Exact || DepthOfCutCharacteristic::coupled_damping(self) {
            return Ok(None);
        }
        let d0 = self.steady(rotary_speed, wob)?.depth_of_cut;
        let ch = DepthOfCutCharacteristic::new(self, rotary_speed)?;
        let grid = ch.frequency_grid();
        let f = |l: c64| ch.characteristic(l, d0);
        let Some(unstable) = rhp_zeros(f, &grid) else {
            return Ok(None);
        };
        let fm = DepthOfCutCharacteristic::with_receptances(
            self,
            rotary_speed,
            Arc::new(Receptances::of_structure(&self.structure, Route::Modal)),
        )?;
        let fm_count = rhp_zeros(|l| fm.characteristic(l, d0), &fm.frequency_grid());
        let Some((roots, search)) = certified_roots(&ch, d0, &grid, unstable) else {
            return Ok(None);
        };
        let mechanism = match roots.first() {
            Some(&r) if unstable > 0 => ch.mechanism_of_root(r, d0),
            _ => None,
        };
        Ok(Some(ExactVerdict {
            stable: unstable == 0,
            unstable_roots: unstable,
            roots,
            search,
            mechanism,
            finite_mode_unstable_roots: fm_count,
        }))
    }
}

/// The rightmost roots of F(·; d0) by the counted search of the module documentation.
fn certified_roots(
    ch: &DepthOfCutCharacteristic,
    d0: f64,
    grid: &[f64],
    unstable: usize,
) -> Option<(Vec<c64>, Rect)> {
    let f = |l: c64| ch.characteristic(l, d0);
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
