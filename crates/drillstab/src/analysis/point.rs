//! Stability at one operating point: the SDM verdict of the linear DDE (Newton-refined),
//! the rightmost root of the route's characteristic function, the mechanism of the critical
//! root and the energy split of its mode.

use super::wob_limit;
use crate::dde::{self, TRIVIAL_TOLERANCE};
use crate::linear::Linearization;
use crate::model::{DrillingModel, Mechanism, ModelError, Motion, PointVerdict};
use crate::structure::Structure;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

impl DrillingModel {
    /// The SDM spectrum alone at (Ω, W0) — stability, growth rate and frequency without
    /// the Newton refinement and the mode shape of [`DrillingModel::point`] (for bisections
    /// and confirmations), on the finite-mode model converged at the WOB.
    pub fn sdm_spectrum(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<crate::dde::Spectrum, ModelError> {
        let m = self.for_wob(wob)?;
        Ok(m.spectrum_of(&m.linearize(rotary_speed, wob)?)?.0)
    }

    /// The spectrum of the linear model and the SDM's steps per delay: the SDM, or, for
    /// the delay-free quasi-static model (no regeneration), the eigenvalues of its state
    /// matrix (k = 0).
    fn spectrum_of(&self, lin: &Linearization) -> Result<(dde::Spectrum, usize), ModelError> {
        if let Some(t) = &self.structure.top_drive {
            if t.drive.impedance.stiffness == 0.0 {
                // θ then has a zero root of its own besides the hook model's trivial one
                return Err(ModelError::Unsupported(format!(
                    "the finite-mode model (SDM) of a top drive without integral action \
                     (k_i = 0, {}) has a second zero root that the SDM does not remove; give \
                     top_drive.integral_gain > 0 (controller = \"pi\"), a top_drive.inertia > 0 \
                     (soft-speed), or use the exact route alone (`response`)",
                    t.drive.controller
                )));
            }
        }
        let trivial = lin.has_trivial_root.then_some(TRIVIAL_TOLERANCE);
        if !self.variants.regenerative {
            return Ok((crate::dde::ode::ode_spectrum(lin.dde.a(), trivial)?, 0));
        }
        let map = crate::dde::Mapping::new(&lin.dde, &self.method())?;
        Ok((map.spectrum(trivial)?, map.steps_per_delay()))
    }

    /// The verdict of a spectrum of the linear model: with Newton on the DDE for the SDM
    /// (the quasi-static model's eigenvalues are exact).
    fn verdict(
        &self,
        lin: &Linearization,
        (spectrum, steps): (dde::Spectrum, usize),
    ) -> dde::Verdict {
        if !self.variants.regenerative {
            return dde::Verdict {
                stable: spectrum.stable(),
                rightmost_root: spectrum.root_estimate(),
                spectrum,
                steps_per_delay: 0,
                newton_converged: true,
                newton_agrees: true,
            };
        }
        dde::refine(&lin.dde, spectrum, steps)
    }

    /// The root of the route's characteristic function near the modal root `root` (None if
    /// not found) and, for an unstable point, the loop that root comes from.
    fn mechanism_at(
        &self,
        rotary_speed: f64,
        root: c64,
        depth_of_cut: f64,
        stable: bool,
    ) -> Result<(Option<c64>, Option<Mechanism>), ModelError> {
        let ch = wob_limit::DepthOfCutCharacteristic::new(self, rotary_speed)?;
        let characteristic_root = ch.root_near(root, depth_of_cut);
        let mechanism = if stable {
            None
        } else {
            ch.mechanism_of_root(characteristic_root.unwrap_or(root), depth_of_cut)
        };
        Ok((characteristic_root, mechanism))
    }

    /// What the nonlinear maps need of the verdict at (Ω, W0), at the cost of the SDM
    /// spectrum alone where the point is stable: there the rightmost root is the SDM
    /// estimate and there is no mechanism; where it is unstable, the root and mechanism
    /// are those of [`DrillingModel::point`].
    pub fn stability(&self, rotary_speed: f64, wob: f64) -> Result<Stability, ModelError> {
        self.for_point(rotary_speed, wob)?
            .stability_here(rotary_speed, wob)
    }

    /// [`DrillingModel::stability`] on this model's finite-mode model as it is.
    fn stability_here(&self, rotary_speed: f64, wob: f64) -> Result<Stability, ModelError> {
        let lin = self.linearize(rotary_speed, wob)?;
        let spectrum = self.spectrum_of(&lin)?;
        if spectrum.0.stable() {
            return Ok(Stability {
                stable: true,
                growth_rate: spectrum.0.growth_rate,
                rightmost_root: spectrum.0.root_estimate(),
                mechanism: None,
            });
        }
        let v = self.verdict(&lin, spectrum);
        let depth = self.steady(rotary_speed, wob)?.depth_of_cut;
        let (_, mechanism) = self.mechanism_at(rotary_speed, v.rightmost_root, depth, false)?;
        Ok(Stability {
            stable: false,
            growth_rate: v.spectrum.growth_rate,
            rightmost_root: v.rightmost_root,
            mechanism,
        })
    }

    /// Stability at (Ω, W0): SDM multiplier with the trivial μ = 1 removed for the hook
    /// model, Newton-refined rightmost root, and the dominant motion of that root's mode; on
    /// the finite-mode model checked at the point ([`DrillingModel::for_point`]).
    pub fn point(&self, rotary_speed: f64, wob: f64) -> Result<PointVerdict, ModelError> {
        self.for_point(rotary_speed, wob)?
            .point_here(rotary_speed, wob)
    }

    /// [`DrillingModel::point`] on this model's finite-mode model as it is.
    pub(crate) fn point_here(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<PointVerdict, ModelError> {
        let lin = self.linearize(rotary_speed, wob)?;
        let steady = self.steady(rotary_speed, wob)?;
        let v = self.verdict(&lin, self.spectrum_of(&lin)?);
        let share = axial_energy_share(&self.structure, &lin, v.rightmost_root);
        let (characteristic_root, mechanism) = self.mechanism_at(
            rotary_speed,
            v.rightmost_root,
            steady.depth_of_cut,
            v.stable,
        )?;
        Ok(PointVerdict {
            steady,
            stable: v.stable,
            growth_rate: v.spectrum.growth_rate,
            frequency: v.spectrum.frequency,
            rightmost_root: v.rightmost_root,
            newton_converged: v.newton_converged,
            axial_energy_share: share,
            dominant: if share >= 0.5 {
                Motion::Axial
            } else {
                Motion::Torsional
            },
            characteristic_root,
            mechanism,
            steps_per_delay: v.steps_per_delay,
            step: v.spectrum.step,
        })
    }
}

/// The linear verdict of [`DrillingModel::stability`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Locally stable (the SDM's dominant multiplier inside the unit circle).
    pub stable: bool,
    /// Growth rate of the rightmost root (from the SDM multiplier) \[1/s\].
    pub growth_rate: f64,
    /// The rightmost root of the modal model: Newton-refined where unstable, the SDM
    /// estimate where stable \[1/s\].
    pub rightmost_root: c64,
    /// The loop the rightmost root comes from (unstable points).
    pub mechanism: Option<Mechanism>,
}

/// The mode at root λ: the null vector of Δ(λ) by three steps of inverse iteration,
/// normalized; None if the iteration breaks down.
pub fn mode_shape(lin: &Linearization, lambda: c64) -> Option<Mat<c64>> {
    let n = lin.dde.dim();
    let mut delta = lin.dde.characteristic_matrix(lambda);
    // a relative shift keeps the factorization finite when λ is a root to round-off
    let scale = (0..n).map(|i| delta[(i, i)].norm()).fold(1.0, f64::max);
    for i in 0..n {
        delta[(i, i)] += c64::new(scale * 1e-14, 0.0);
    }
    let lu = delta.partial_piv_lu();
    let mut v = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..3 {
        v = lu.solve(&v);
        let norm = (0..n).map(|i| v[(i, 0)].norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        for i in 0..n {
            v[(i, 0)] /= c64::new(norm, 0.0);
        }
    }
    Some(v)
}

/// Energy split of the mode at root λ: E_i = m_i|q̇_i|² + k_i|q_i|² summed over the axial
/// and the torsional coordinates; the axial share in [0, 1] (NaN if the mode is not found).
pub fn axial_energy_share(structure: &Structure, lin: &Linearization, lambda: c64) -> f64 {
    let Some(v) = mode_shape(lin, lambda) else {
        return f64::NAN;
    };
    let nq = lin.n_q;
    let (mut axial, mut torsional) = (0.0, 0.0);
    for i in 0..nq {
        let e = structure.mass[i] * v[(nq + i, 0)].norm_sqr()
            + structure.stiffness[i] * v[(i, 0)].norm_sqr();
        if structure.is_axial(i) {
            axial += e;
        } else {
            torsional += e;
        }
    }
    axial / (axial + torsional)
}
