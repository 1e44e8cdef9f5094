//! The maximum allowable WOB W0_max(Ω) and the threshold speed Ω_th (docs/model.md#characteristic-equation,
//! docs/model.md#why-the-defaults-are-what-they-are), by the D-subdivision in the depth of cut, confirmed by the SDM.
//!
//! # The characteristic equation in the depth of cut
//!
//! At fixed Ω the steady depth of cut d0 = 2πV0/Ω enters the linear model through
//! r = d0/(2π) in f = β_a − rβ_t and, when friction acts on the total WOB, through
//! c_μ = c_μ0 + c_μ1 d0. Both d0 terms end in β_tᵀ, so
//!
//! ```text
//! Δ(λ; d0) = Δ0(λ) + d0 u(λ) β_tᵀ,
//! Δ0 = λ²M + λ(C + c_μ0 β_tβ_tᵀ) + K + E(λ) g β_aᵀ,   u = λ c_μ1 β_t − s E(λ) g/(2π),
//! ```
//!
//! E = 1 − e^{−λτ0} (E = λτ0 without regeneration), s = 1 (s = 0 for a constant delay).
//! With M, K diagonal and C = blkdiag(C_a, C_t), Δ0 is block lower-triangular (axial
//! rows see no torsional column), and two Sherman–Morrison steps give, with the bit
//! compliances H_a = β_aᵀ(λ²M_a + λC_a + K_a)⁻¹β_a and H_t = β_tᵀ(λ²M_t + λC_t + K_t)⁻¹β_t,
//!
//! ```text
//! det Δ(λ; d0) = det D(λ) · [A(λ) B(λ) + d0 N(λ)],
//! A = 1 + E k_w H_a              (bit bounce: the axial block with r = 0)
//! B = 1 + λ c_μ0 H_t             (stick-slip: the torsional block with d0 = 0)
//! N = H_t [λ c_μ1 A − s E k_T/(2π)]
//! ```
//!
//! so h(λ) = β_tᵀΔ0⁻¹u = N/(AB), and a root on λ = iω needs h(iω) real, with d0 = −1/h > 0.
//! This is docs/model.md#why-the-defaults-are-what-they-are in closed form; the test `depth_of_cut_factorization_matches_the_
//! full_determinant` checks it against the determinant of the full characteristic matrix
//! for every variant. At d0 → 0⁺ the non-trivial roots are the zeros of A and of B, whose
//! right-half-plane counts follow from the argument principle along the imaginary axis.

pub mod convergence;
pub mod study;

use super::{
    axial_energy_share, DrillingModel, Mechanism, ModelError, Motion, PointVerdict, Receptances,
};
use crate::numerics::{arg_change_along, ArgStep};
use crate::params::Route;
use crate::receptance::Resonance;
use crate::steady::OperatingPointError;
use faer::c64;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;

/// Relative margin (in the excess WOB W0 − W_f) of the SDM confirmation on each side of
/// the characteristic W0_max.
pub const CONFIRM_MARGIN: f64 = 0.005;

/// What limits the WOB at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WobMax {
    /// Stable for W_f < W0 < `wob`, unstable just above.
    Limit {
        /// W0_max \[N\]
        wob: f64,
        /// steady depth of cut at W0_max [m per revolution]
        depth_of_cut: f64,
    },
    /// Unstable as W0 → W_f⁺ (below the threshold speed, outside its stability windows): no
    /// WOB drills smoothly.
    UnstableAtEveryWob,
    /// Stable for every W0 in (W_f, `ceiling`]: no limit found up to the search ceiling.
    NoLimitBelow {
        /// the search ceiling \[N\]
        ceiling: f64,
    },
}

/// How a [`WobLimit`] was obtained (JSON values `characteristic`, `certified`,
/// `sdm-confirmed`, `sdm-bisection`, `sdm-disagrees`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LimitMethod {
    /// D-subdivision in d0 only (no SDM check asked for).
    Characteristic,
    /// Exact route: D-subdivision, and the argument-principle count of F(·; d0) agrees
    /// ([`certified_crossing`]): no root in the right half-plane at d0(1 − [`CONFIRM_MARGIN`]),
    /// at least one at d0(1 + [`CONFIRM_MARGIN`]) (or none at the ceiling); as d0 → 0⁺ the
    /// counts of A and B.
    Certified,
    /// D-subdivision, and the SDM agrees: stable as d0 → 0⁺, stable just below and
    /// unstable just above W0_max (or stable at the ceiling).
    #[serde(rename = "sdm-confirmed")]
    Confirmed,
    /// The SDM disagreed with the D-subdivision; the result is bisection on the SDM
    /// growth rate (modal route: both describe the same finite-mode model).
    SdmBisection,
    /// Exact route: the D-subdivision of the continuous string, and the SDM of the
    /// finite-mode model disagrees beyond [`CONFIRM_MARGIN`]; its own boundary is in
    /// [`WobLimit::sdm_wob_max`].
    SdmDisagrees,
}

impl LimitMethod {
    /// A human-readable name of the method, for tables.
    pub fn as_str(self) -> &'static str {
        match self {
            LimitMethod::Characteristic => "characteristic",
            LimitMethod::Certified => "characteristic, certified by the root count",
            LimitMethod::Confirmed => "characteristic, SDM-confirmed",
            LimitMethod::SdmBisection => "SDM bisection (characteristic route disagreed)",
            LimitMethod::SdmDisagrees => {
                "characteristic; the SDM of the finite-mode model disagrees"
            }
        }
    }
}

/// W0_max at one rotary speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WobLimit {
    /// Ω [rad/s]
    pub rotary_speed: f64,
    /// What limits the WOB at this speed.
    pub wob_max: WobMax,
    /// |Im λ| of the critical root at the crossing (or of the unstable root as d0 → 0⁺)
    /// [rad/s]; None when there is no limit.
    pub frequency: Option<f64>,
    /// Dominant motion of the critical mode: at a crossing, by the energy share of its mode
    /// ([`axial_energy_share`]); when unstable at every WOB, the block the unstable root
    /// belongs to (axial factor A: bit bounce; torsional factor B: stick-slip).
    pub dominant: Option<Motion>,
    /// The loop the critical root comes from ([`Mechanism`]); None when there is no limit.
    pub mechanism: Option<Mechanism>,
    /// How the limit was found.
    pub method: LimitMethod,
    /// With [`LimitMethod::SdmDisagrees`]: the SDM's own W0_max (bisection).
    pub sdm_wob_max: Option<WobMax>,
}

impl WobLimit {
    /// W0_max \[N\] when a limit was found.
    pub fn wob(&self) -> Option<f64> {
        match self.wob_max {
            WobMax::Limit { wob, .. } => Some(wob),
            _ => None,
        }
    }
}

/// Options of [`wob_limit_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WobLimitOptions {
    /// Check the D-subdivision: on the exact route by the argument-principle count of the
    /// continuous string ([`LimitMethod::Certified`]) unless `sdm_confirmation`; on the modal
    /// route with the SDM (docs/model.md#the-modal-route-and-semi-discretization), falling back
    /// to SDM bisection on disagreement.
    pub confirm: bool,
    /// With `confirm` on the exact route: the SDM confirmation of the finite-mode model
    /// instead of the count (dense eigenvalues at two WOBs per speed: about 15× the cost).
    pub sdm_confirmation: bool,
    /// Largest W0 searched \[N\]; None: the string weight W_s = m g (the hook load cannot
    /// be negative), at least 2 W_f + 100 kN.
    pub wob_ceiling: Option<f64>,
}

impl Default for WobLimitOptions {
    fn default() -> Self {
        Self {
            confirm: true,
            sdm_confirmation: false,
            wob_ceiling: None,
        }
    }
}

/// The threshold speed: the largest Ω at which the system is unstable as W0 → W_f⁺.
#[derive(Debug, Clone, PartialEq)]
pub struct Threshold {
    /// Ω_th [rad/s] (SDM bisection when `sdm_confirmed`, else the characteristic value)
    pub rotary_speed: f64,
    /// Bit bounce (Ω_a ≥ Ω_f) or stick-slip (Ω_f > Ω_a).
    pub mechanism: Mechanism,
    /// The SDM's threshold (bisection of its growth rate at W0 → W_f⁺), the independent
    /// check of the exact route; None when the SDM does not change sign near Ω_th.
    pub sdm_rotary_speed: Option<f64>,
    /// Frequency of the critical root at the threshold [rad/s]: on the exact route the
    /// frequency of the loop's crossing (`windows`), else the SDM's just below Ω_th.
    pub frequency: f64,
    /// Ω_a, the bit-bounce threshold from the axial factor A [rad/s] (None: none found).
    pub bit_bounce: Option<f64>,
    /// Ω_f, the stick-slip threshold from the torsional factor B [rad/s].
    pub stick_slip: Option<f64>,
    /// The SDM growth rate changes sign at the characteristic threshold (and was bisected).
    pub sdm_confirmed: bool,
    /// The speeds stable at small WOB, per loop and together, over the search range (None:
    /// coupled damping, or the walk was not confirmed: [`crate::analysis::windows`]).
    pub windows: Option<crate::analysis::windows::SpeedWindows>,
}

/// The characteristic functions A, B, N of the module documentation at one rotary speed.
#[derive(Debug, Clone)]
pub struct DepthOfCutCharacteristic {
    /// Ω [rad/s]
    pub rotary_speed: f64,
    /// τ0 = 2π/(NΩ) \[s\]
    pub tau0: f64,
    /// k_w [N/m]
    pub k_w: f64,
    /// k_T \[N\]
    pub k_t: f64,
    /// c_μ at d0 = 0 [N·m·s/rad]
    pub c_mu0: f64,
    /// dc_μ/dd0 [N·s/rad] (non-zero only with friction on the total WOB)
    pub c_mu1: f64,
    /// W_f \[N\]
    pub wearflat_force: f64,
    /// dW0/dd0 = aζε + C00 Ω/(2π) [N/m]
    pub wob_per_depth: f64,
    /// Regenerative (delayed) depth of cut kept (docs/model.md#model-variants).
    pub regenerative: bool,
    state_dependent_delay: bool,
    blades: f64,
    receptances: Arc<Receptances>,
    /// R_a(iω), R_t(iω) at the nodes of a frequency grid ([`Self::tabulated`]).
    axis: Option<Arc<AxisTable>>,
}

/// The receptances at the nodes ω_j of one frequency grid (increasing), so that the scans of
/// one speed (the D-subdivision and every argument-principle count on the same grid) evaluate
/// the string once per node: R(iω_j) is looked up where λ = iω_j exactly, the very value
/// `BitReceptance::at` returns there (no interpolation, no error).
#[derive(Debug)]
struct AxisTable {
    nodes: Vec<f64>,
    axial: Vec<c64>,
    torsional: Vec<c64>,
}

impl DepthOfCutCharacteristic {
    /// Sets up A, B, N at rotary speed Ω. Fails for Ω not finite and > 0, or when the
    /// damping couples axial and torsional coordinates (the factorization needs
    /// C = blkdiag(C_a, C_t)).
    pub fn new(model: &DrillingModel, rotary_speed: f64) -> Result<Self, ModelError> {
        Self::with_receptances(model, rotary_speed, model.receptances.clone())
    }

    /// [`DepthOfCutCharacteristic::new`] with other receptances of the same string (the
    /// finite-mode model's, for the check of `crate::analysis::exact_point`).
    pub fn with_receptances(
        model: &DrillingModel,
        rotary_speed: f64,
        receptances: Arc<Receptances>,
    ) -> Result<Self, ModelError> {
        if !(rotary_speed.is_finite() && rotary_speed > 0.0) {
            return Err(OperatingPointError::Invalid {
                name: "rotary speed",
                value: rotary_speed,
                accepted: "must be finite and > 0 (e.g. \"60 rpm\", \"6.28 rad/s\")",
            }
            .into());
        }
        let s = &model.structure;
        let bit = &model.bit;
        let w_f = bit.wearflat_force();
        let per_depth = bit.cutting_wob_per_depth();
        // c_μ(W̄) is affine in the bit WOB W̄ = W_f + aζε d0 (constant for friction on W_f)
        let at_zero = bit.linear_coefficients(rotary_speed, w_f);
        let at_one_metre = bit.linear_coefficients(rotary_speed, w_f + per_depth);
        let (c_mu0, c_mu1) = if model.variants.velocity_weakening {
            (at_zero.c_mu, at_one_metre.c_mu - at_zero.c_mu)
        } else {
            (0.0, 0.0)
        };
        Ok(Self {
            rotary_speed,
            tau0: 2.0 * PI / (bit.blades as f64 * rotary_speed),
            k_w: at_zero.k_w,
            k_t: at_zero.k_t,
            c_mu0,
            c_mu1,
            wearflat_force: w_f,
            wob_per_depth: per_depth + s.rigid_body_drag * rotary_speed / (2.0 * PI),
            regenerative: model.variants.regenerative,
            state_dependent_delay: model.variants.state_dependent_delay,
            blades: bit.blades as f64,
            receptances,
            axis: None,
        })
    }

    /// The same characteristic with R_a and R_t tabulated at the nodes of `grid` (increasing):
    /// identical values, each node's receptances computed once for all the scans on `grid`.
    pub fn tabulated(mut self, grid: &[f64]) -> Self {
        let at = |r: &crate::receptance::BitReceptance| -> Vec<c64> {
            grid.iter().map(|&w| r.at(c64::new(0.0, w))).collect()
        };
        self.axis = Some(Arc::new(AxisTable {
            nodes: grid.to_vec(),
            axial: at(&self.receptances.axial),
            torsional: at(&self.receptances.torsional),
        }));
        self
    }

    /// The node index of λ = iω_j in the table, if λ is one.
    fn node(&self, lambda: c64) -> Option<(&AxisTable, usize)> {
        let t = self.axis.as_deref()?;
        if lambda.re != 0.0 {
            return None;
        }
        let j = t.nodes.binary_search_by(|w| w.total_cmp(&lambda.im)).ok()?;
        Some((t, j))
    }

    /// R_a(λ) (the table's value at a grid node).
    fn r_a(&self, lambda: c64) -> c64 {
        match self.node(lambda) {
            Some((t, j)) => t.axial[j],
            None => self.receptances.axial.at(lambda),
        }
    }

    /// R_t(λ) (the table's value at a grid node).
    fn r_t(&self, lambda: c64) -> c64 {
        match self.node(lambda) {
            Some((t, j)) => t.torsional[j],
            None => self.receptances.torsional.at(lambda),
        }
    }

    /// The poles of F(·; d0) (with multiplicity): those of R_a but one at λ = 0, which
    /// E(0) = 0 cancels, and those of R_t where the torsional terms are present (c_μ ≠ 0 or
    /// d0 > 0).
    pub fn poles(&self, depth_of_cut: f64) -> Vec<c64> {
        let mut poles = self.receptances.axial.poles();
        if let Some(i) = poles.iter().position(|p| p.norm() == 0.0) {
            poles.swap_remove(i);
        }
        if self.has_torsional_poles(depth_of_cut) {
            poles.extend(self.receptances.torsional.poles());
        }
        poles
    }

    /// Whether F(·; d0) has the torsional receptance's poles (c_μ ≠ 0 or d0 > 0).
    pub fn has_torsional_poles(&self, depth_of_cut: f64) -> bool {
        self.c_mu0 != 0.0 || depth_of_cut > 0.0
    }

    /// Q(λ) of a driven torsional top (`receptance::Driven`), None for a clamped one: F·Q
    /// has the zeros of F and, with the torsional terms, the poles of [`Self::poles`].
    pub fn top_factor(&self, lambda: c64) -> Option<c64> {
        self.receptances.torsional.top_factor(lambda)
    }

    /// Whether C couples axial and torsional coordinates (then the factorization fails).
    pub(crate) fn coupled_damping(model: &DrillingModel) -> bool {
        let s = &model.structure;
        let na = s.n_axial;
        (0..s.n_q()).any(|i| (0..s.n_q()).any(|j| (i < na) != (j < na) && s.damping[(i, j)] != 0.0))
    }

    /// NΩ [rad/s]: the period of E(iω) in ω.
    pub fn blades_times_speed(&self) -> f64 {
        self.blades * self.rotary_speed
    }

    /// W0 = W_f + (aζε + C00Ω/2π) d0.
    pub fn wob(&self, depth_of_cut: f64) -> f64 {
        self.wearflat_force + self.wob_per_depth * depth_of_cut
    }

    /// d0 of a WOB.
    pub fn depth_of_cut(&self, wob: f64) -> f64 {
        (wob - self.wearflat_force) / self.wob_per_depth
    }

    /// E(λ) = 1 − e^{−λτ0} (λτ0 without regeneration).
    pub fn regeneration(&self, lambda: c64) -> c64 {
        if self.regenerative {
            c64::new(1.0, 0.0) - (-lambda * self.tau0).exp()
        } else {
            lambda * self.tau0
        }
    }

    /// A(λ) = 1 + E k_w H_a: zero at the roots of the axial block at r = 0.
    pub fn axial_factor(&self, lambda: c64) -> c64 {
        c64::new(1.0, 0.0) + self.regeneration(lambda) * self.k_w * self.r_a(lambda)
    }

    /// B(λ) = 1 + λ c_μ0 H_t: zero at the roots of the torsional block at d0 = 0.
    pub fn torsional_factor(&self, lambda: c64) -> c64 {
        c64::new(1.0, 0.0) + lambda * self.c_mu0 * self.r_t(lambda)
    }

    /// (A, B, N) at λ: det Δ(λ; d0) ∝ A B + d0 N.
    pub fn factors(&self, lambda: c64) -> (c64, c64, c64) {
        let e = self.regeneration(lambda);
        let h_a = self.r_a(lambda);
        let h_t = self.r_t(lambda);
        let a = c64::new(1.0, 0.0) + e * self.k_w * h_a;
        let b = c64::new(1.0, 0.0) + lambda * self.c_mu0 * h_t;
        let s = if self.state_dependent_delay { 1.0 } else { 0.0 };
        let n = h_t * (lambda * self.c_mu1 * a - e * (s * self.k_t / (2.0 * PI)));
        (a, b, n)
    }

    /// The scalar characteristic function F(λ; d0) = A(λ)B(λ) + d0 N(λ), zero exactly at
    /// the non-trivial characteristic roots (det Δ = det D · F; the structural poles and
    /// the hook model's trivial root are divided out).
    pub fn characteristic(&self, lambda: c64, depth_of_cut: f64) -> c64 {
        let (a, b, n) = self.factors(lambda);
        a * b + n * depth_of_cut
    }

    /// Newton's method on F(·; d0) from λ0 (central-difference derivative), at most 40
    /// steps; the root when a step falls below 1e-11 |λ|, else None.
    pub fn root_near(&self, lambda0: c64, depth_of_cut: f64) -> Option<c64> {
        newton(&|l| self.characteristic(l, depth_of_cut), lambda0)
    }

    /// F/R_t = A(1/R_t + λc_μ0) + d0[λc_μ1 A − sEk_T/(2π)]: the same roots as F, but no pole
    /// at the torsional modes (where the roots of F go as d0 → 0 when c_μ = 0).
    fn torsion_regularized(&self, lambda: c64, depth_of_cut: f64) -> c64 {
        self.characteristic(lambda, depth_of_cut) / self.r_t(lambda)
    }

    /// The mechanism of a root λ of F(·; d0): the root is followed by Newton continuation
    /// on F/R_t (no pole at the torsional modes) as d0 goes to 0 (32 even steps down to
    /// d0/32, then 24 halvings to ≈ 2·10⁻⁹ d0). Near d0 = 0, F = A·B + d0 N, so the root
    /// tends either to a zero of the axial loop A (bit bounce) or to the torsional side: a
    /// zero of the friction loop B, which is a torsional mode of the string when c_μ = 0
    /// (stick-slip). It is bit bounce when it is a zero of A there: |A(λ)| below 10⁻³ of
    /// |A| a relative distance 10⁻³ away. None when the continuation loses the root.
    pub fn mechanism_of_root(&self, lambda: c64, depth_of_cut: f64) -> Option<Mechanism> {
        let steps = 32;
        let mut l = lambda;
        let even = (1..steps).map(|k| depth_of_cut * (1.0 - k as f64 / steps as f64));
        let halvings = (0..24).map(|j| depth_of_cut / steps as f64 * 0.5f64.powi(j));
        for d in even.chain(halvings) {
            l = newton(&|x| self.torsion_regularized(x, d), l)?;
        }
        let a = self.axial_factor(l).norm();
        let nearby = self.axial_factor(l * c64::new(1.0, 1e-3)).norm();
        Some(if a < 1e-3 * nearby {
            Mechanism::BitBounce
        } else {
            Mechanism::StickSlip
        })
    }

    /// h(λ) = β_tᵀΔ0⁻¹u = N/(AB): det Δ(λ; d0) = det Δ0(λ)·(1 + d0 h(λ)).
    pub fn h(&self, lambda: c64) -> c64 {
        let (a, b, n) = self.factors(lambda);
        n / (a * b)
    }

    /// The scan grid on (0, Ω_band + 2NΩ], Ω_band the top of the receptances' band
    /// (3ω_max of the finite-mode model, or where the loops stop mattering on the exact
    /// route): steps ≤ NΩ/48 (E has period NΩ in ω), ≤ ω/4 near 0, and
    /// ≤ max(bandwidth, distance)/4 to the nearest structural resonance.
    pub fn frequency_grid(&self) -> Vec<f64> {
        let period = self.blades * self.rotary_speed;
        let (ra, rt) = (&self.receptances.axial, &self.receptances.torsional);
        let mut res: Vec<Resonance> = ra
            .resonances
            .iter()
            .chain(&rt.resonances)
            .copied()
            .collect();
        res.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
        let w_min = res.iter().map(|r| r.frequency).fold(period, f64::min);
        let hi = ra.band_top.max(rt.band_top) + 2.0 * period;
        resolving_grid(&res, 1e-3 * w_min, hi, period / 48.0, 4.0)
    }

    /// All crossings (ω, d0 > 0) of the imaginary axis, by increasing d0.
    pub fn crossings(&self, grid: &[f64]) -> Vec<Crossing> {
        let mut c: Vec<Crossing> = d_subdivision(|w| self.h(c64::new(0.0, w)), grid)
            .into_iter()
            .filter(|c| c.parameter > 0.0 && c.parameter.is_finite())
            .collect();
        c.sort_by(|a, b| a.parameter.total_cmp(&b.parameter));
        c
    }

    /// Numbers of right-half-plane zeros of A and of B (the non-trivial roots as
    /// d0 → 0⁺), by the argument principle; None when the count is not clean.
    pub fn unstable_counts_at_zero(&self, grid: &[f64]) -> (Option<usize>, Option<usize>) {
        (
            rhp_zeros(|l| self.axial_factor(l), grid),
            rhp_zeros(|l| self.torsional_factor(l), grid),
        )
    }
}

/// Newton's method on f from λ0 (central-difference derivative), at most 40 steps; the
/// root when a step falls below 1e-11 |λ|, else None.
fn newton(f: &dyn Fn(c64) -> c64, lambda0: c64) -> Option<c64> {
    let mut l = lambda0;
    for _ in 0..40 {
        let h = 1e-6 * l.norm().max(1e-3);
        let df = (f(l + h) - f(l - h)) / (2.0 * h);
        let step = f(l) / df;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        l -= step;
        if step.norm() <= 1e-11 * l.norm().max(1e-3) {
            return Some(l);
        }
    }
    None
}

/// A point where a parameter p entering Δ(λ) = Δ0(λ) + p·(rank one) puts a root on λ = iω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// ω [rad/s]
    pub frequency: f64,
    /// p = −1/h(iω)
    pub parameter: f64,
}

/// D-subdivision for a parameter entering affinely through a rank-one term,
/// det Δ(iω; p) ∝ 1 + p h(iω) (matrix-determinant lemma): a root sits on λ = iω exactly
/// when h(iω) is real, and then p = −1/h(iω).
///
/// Scans `grid` (increasing ω) for sign changes of sin arg h = Im h/|h|, refines each by
/// Brent, and keeps those where h is real to 1e-7 relative (sign changes at poles or zeros
/// of h are dropped). Returns every crossing, of either sign of p.
pub fn d_subdivision(h: impl Fn(f64) -> c64, grid: &[f64]) -> Vec<Crossing> {
    let indicator = |w: f64| {
        let v = h(w);
        let n = v.norm();
        if n > 0.0 && n.is_finite() {
            v.im / n
        } else {
            f64::NAN
        }
    };
    let values: Vec<f64> = grid.iter().map(|&w| indicator(w)).collect();
    let mut out = Vec::new();
    for i in 0..grid.len().saturating_sub(1) {
        let (sa, sb) = (values[i], values[i + 1]);
        if !(sa.is_finite() && sb.is_finite()) {
            continue;
        }
        let w = if sa == 0.0 {
            grid[i]
        } else if sa * sb < 0.0 {
            match crate::numerics::brent(indicator, grid[i], grid[i + 1], 1e-14 * grid[i + 1], 200)
            {
                Some(w) => w,
                None => continue,
            }
        } else {
            continue;
        };
        let v = h(w);
        if v.norm() > 0.0 && v.im.abs() <= 1e-7 * v.norm() {
            out.push(Crossing {
                frequency: w,
                parameter: -1.0 / v.re,
            });
        }
    }
    out
}

/// The refinement rule of the D-contour counts: every accepted step turns by less than
/// 0.4 rad, at most 30 halvings.
const RHP_RULE: ArgStep = ArgStep {
    max_turn: 0.4,
    max_halvings: 30,
    min_modulus: 0.0,
};

/// Number of zeros of f in the open right half-plane, for f real on the real axis,
/// analytic in Re λ > 0 except perhaps a pole at λ = 0, and f → 1 as |λ| → ∞ there.
///
/// Argument principle ([`crate::numerics`]) on the D-contour indented to the right of 0 by
/// ρ = `grid[0]`: Z = −(Δarg f)/(2π) (the contour runs clockwise; no pole inside), and by conjugate symmetry Δarg f is twice the change along the
/// quarter circle ρe^{iθ} (θ: 0 → π/2), then the imaginary axis from iρ up to where
/// |f − 1| < ½ (beyond the grid, ω doubles), then the last arg f back to 0.
/// None when the count is not within 0.05 of an integer (a root on or very near the axis).
pub fn rhp_zeros(f: impl Fn(c64) -> c64, grid: &[f64]) -> Option<usize> {
    let rho = *grid.first()?;
    let on_arc = |t: f64| f(c64::new(0.0, t).exp() * rho);
    let on_axis = |w: f64| f(c64::new(0.0, w));
    let mut total = arg_change_along(&on_arc, [0.0, 0.5 * PI], &RHP_RULE)?;
    if grid.len() > 1 {
        total += arg_change_along(&on_axis, grid.iter().copied(), &RHP_RULE)?;
    }
    let mut w = *grid.last()?;
    let mut doublings = 0;
    while (on_axis(w) - c64::new(1.0, 0.0)).norm() >= 0.5 {
        if doublings > 20 {
            return None;
        }
        let n = 64;
        let nodes = (0..=n).map(|k| w * (1.0 + k as f64 / n as f64));
        total += arg_change_along(&on_axis, nodes, &RHP_RULE)?;
        w *= 2.0;
        doublings += 1;
    }
    total -= on_axis(w).arg();
    let z = -total / PI;
    let rounded = z.round();
    if (z - rounded).abs() > 0.05 || rounded < -0.5 {
        return None;
    }
    Some(rounded as usize)
}

/// The default WOB ceiling: the string weight m g, at least 2 W_f + 100 kN.
pub fn default_wob_ceiling(model: &DrillingModel) -> f64 {
    let weight = model.structure.total_mass * model.params.string.gravity;
    let w_f = model.bit.wearflat_force();
    weight.max(2.0 * w_f + 1e5)
}

/// A WOB "just above W_f": W_f(1 + 1e-6), or d0 = 1e-9 m for a sharp bit.
pub fn wob_just_above_wearflat(model: &DrillingModel, rotary_speed: f64) -> f64 {
    let w_f = model.bit.wearflat_force();
    if w_f > 0.0 {
        w_f * (1.0 + 1e-6)
    } else {
        let per_depth = model.bit.cutting_wob_per_depth()
            + model.structure.rigid_body_drag * rotary_speed / (2.0 * PI);
        per_depth * 1e-9
    }
}

/// W0_max at Ω with the default options (certified by the root count on the exact route, SDM-confirmed on the modal route), docs/model.md#w0_max-and-the-threshold-speed.
pub fn wob_limit(model: &DrillingModel, rotary_speed: f64) -> Result<WobLimit, ModelError> {
    wob_limit_with(model, rotary_speed, &WobLimitOptions::default())
}

fn dominant_at(
    model: &DrillingModel,
    rotary_speed: f64,
    wob: f64,
    frequency: f64,
) -> Result<Option<Motion>, ModelError> {
    let lin = model.linearize(rotary_speed, wob)?;
    let share = axial_energy_share(&model.structure, &lin, c64::new(0.0, frequency));
    Ok(share.is_finite().then_some(if share >= 0.5 {
        Motion::Axial
    } else {
        Motion::Torsional
    }))
}

/// W0_max at Ω: the D-subdivision in d0 (module documentation). Stability as d0 → 0⁺
/// (else [`WobMax::UnstableAtEveryWob`]) comes from the argument-principle counts of the
/// factors A and B (the SDM when a count is not clean). With `options.confirm`, on the exact
/// route the argument-principle count of F(·; d0) certifies the result
/// ([`certified_limit`]; the SDM confirmation below where the count cannot); on the modal
/// route, or with `options.sdm_confirmation`, the SDM checks stability at
/// d0(1 − [`CONFIRM_MARGIN`]) and instability at d0(1 + [`CONFIRM_MARGIN`]) (or stability at
/// the ceiling). If the SDM disagrees, the result is [`wob_limit_sdm`] (modal route) or the
/// D-subdivision's with the SDM's own W0_max beside it (exact route).
pub fn wob_limit_with(
    model: &DrillingModel,
    rotary_speed: f64,
    options: &WobLimitOptions,
) -> Result<WobLimit, ModelError> {
    let ceiling = options
        .wob_ceiling
        .unwrap_or_else(|| default_wob_ceiling(model));
    if DepthOfCutCharacteristic::coupled_damping(model) {
        return wob_limit_sdm(model, rotary_speed, ceiling);
    }
    let ch = DepthOfCutCharacteristic::new(model, rotary_speed)?;
    let grid = ch.frequency_grid();
    let ch = ch.tabulated(&grid);
    let counts = ch.unstable_counts_at_zero(&grid);
    if options.confirm && !options.sdm_confirmation && model.route() == Route::Exact {
        if let Some(limit) = certified_limit(model, &ch, &grid, counts, ceiling)? {
            return Ok(limit);
        }
        // a count that is not clean, or one against the D-subdivision: the SDM decides
    }
    checked_limit(model, &ch, &grid, counts, ceiling, options.confirm)
}

/// Z(d0): the number of roots of F(·; d0) in the open right half-plane by the argument
/// principle ([`rhp_zeros`] on the speed's frequency grid); None when not clean.
fn rhp_count(ch: &DepthOfCutCharacteristic, grid: &[f64], depth_of_cut: f64) -> Option<usize> {
    rhp_zeros(|l| ch.characteristic(l, depth_of_cut), grid)
}

/// The certificate of a crossing at d0_c found by the D-subdivision: Z(d0_c(1 − m)) = 0 and
/// Z(d0_c(1 + m)) > 0, m = [`CONFIRM_MARGIN`] (the same bracket as the SDM confirmation,
/// here on the continuous string itself). The counts certify the verdicts on both sides of
/// W0_max; that no pair of roots crossed into the right half-plane and back out below
/// d0_c(1 − m) rests, as with the SDM confirmation, on the D-subdivision's frequency grid.
pub fn certified_crossing(ch: &DepthOfCutCharacteristic, grid: &[f64], depth_of_cut: f64) -> bool {
    rhp_count(ch, grid, depth_of_cut * (1.0 - CONFIRM_MARGIN)) == Some(0)
        && rhp_count(ch, grid, depth_of_cut * (1.0 + CONFIRM_MARGIN)).is_some_and(|z| z > 0)
}

/// The exact route's W0_max certified by argument-principle counts (no SDM): the
/// D-subdivision's answer, accepted when
///
/// * unstable at every WOB: the counts (Z_A, Z_B) of A and B are clean and Z_A + Z_B > 0; the
///   frequency is that of the rightmost root of F(·; d0 → 0⁺) found in a counted rectangle
///   (`exact_point`'s search), its loop the factor with the smaller |A| or |B| there when
///   both counts are positive;
/// * a limit at d0_c: [`certified_crossing`];
/// * no limit below the ceiling: Z(d0(ceiling)) = 0.
///
/// None when a count is not clean or disagrees (the SDM confirmation then decides).
pub fn certified_limit(
    model: &DrillingModel,
    ch: &DepthOfCutCharacteristic,
    grid: &[f64],
    counts: (Option<usize>, Option<usize>),
    ceiling: f64,
) -> Result<Option<WobLimit>, ModelError> {
    let (Some(za), Some(zt)) = counts else {
        return Ok(None);
    };
    let plain = checked_limit(model, ch, grid, counts, ceiling, false)?;
    let certified = WobLimit {
        method: LimitMethod::Certified,
        ..plain
    };
    let holds = match plain.wob_max {
        WobMax::UnstableAtEveryWob => {
            let d0 = ch.depth_of_cut(wob_just_above_wearflat(model, ch.rotary_speed));
            let Some((roots, _)) = super::exact_point::certified_roots(ch, d0, grid, za + zt)
            else {
                return Ok(None);
            };
            let Some(&root) = roots.first() else {
                return Ok(None);
            };
            let dominant = if za > 0 && zt > 0 {
                Some(root_owner(ch, root))
            } else {
                plain.dominant
            };
            return Ok(Some(WobLimit {
                frequency: Some(root.im),
                dominant,
                mechanism: dominant.map(mechanism_of_motion),
                ..certified
            }));
        }
        WobMax::Limit { depth_of_cut, .. } => certified_crossing(ch, grid, depth_of_cut),
        WobMax::NoLimitBelow { ceiling } => {
            rhp_count(ch, grid, ch.depth_of_cut(ceiling)) == Some(0)
        }
    };
    Ok(holds.then_some(certified))
}

/// The block a root at d0 → 0⁺ belongs to: the axial factor A when |A(λ)| ≤ |B(λ)|.
fn root_owner(ch: &DepthOfCutCharacteristic, root: c64) -> Motion {
    if ch.axial_factor(root).norm() <= ch.torsional_factor(root).norm() {
        Motion::Axial
    } else {
        Motion::Torsional
    }
}

/// The loop of an unstable factor's motion: axial A → bit bounce, torsional B → stick-slip.
fn mechanism_of_motion(m: Motion) -> Mechanism {
    match m {
        Motion::Axial => Mechanism::BitBounce,
        Motion::Torsional => Mechanism::StickSlip,
    }
}

/// [`wob_limit_with`] from the counts at d0 → 0⁺, checked by the SDM when `confirm`.
fn checked_limit(
    model: &DrillingModel,
    ch: &DepthOfCutCharacteristic,
    grid: &[f64],
    (za, zt): (Option<usize>, Option<usize>),
    ceiling: f64,
    confirm: bool,
) -> Result<WobLimit, ModelError> {
    let rotary_speed = ch.rotary_speed;
    let zero_wob = wob_just_above_wearflat(model, rotary_speed);
    let mut method = LimitMethod::Characteristic;
    // stability as d0 → 0⁺: the argument-principle counts of A and B are exact; the SDM
    // decides only when a count is not clean (a root on the axis)
    let stable_at_zero = match (za, zt) {
        (Some(a), Some(t)) => a + t == 0,
        _ => model.sdm_spectrum(rotary_speed, zero_wob)?.stable(),
    };
    if confirm {
        method = LimitMethod::Confirmed;
    }
    if !stable_at_zero {
        let zero_verdict = if confirm {
            Some(model.point(rotary_speed, zero_wob)?)
        } else {
            None
        };
        // The unstable root belongs to the axial factor A (bit bounce) or the torsional
        // factor B (stick-slip). The energy share is no guide here: through k_T a bit-bounce
        // mode drives a torsional motion that carries most of its energy.
        let by_count = match (za, zt) {
            (Some(a), Some(0)) if a > 0 => Some(Motion::Axial),
            (Some(0), Some(t)) if t > 0 => Some(Motion::Torsional),
            _ => None,
        };
        let (frequency, dominant) = match zero_verdict {
            Some(v) => (
                Some(v.frequency),
                Some(by_count.unwrap_or(root_owner(ch, v.rightmost_root))),
            ),
            None => (
                None,
                by_count.or(match (za, zt) {
                    (Some(a), _) if a > 0 => Some(Motion::Axial),
                    (_, Some(t)) if t > 0 => Some(Motion::Torsional),
                    _ => None,
                }),
            ),
        };
        return Ok(WobLimit {
            rotary_speed,
            wob_max: WobMax::UnstableAtEveryWob,
            frequency,
            dominant,
            mechanism: dominant.map(mechanism_of_motion),
            method,
            sdm_wob_max: None,
        });
    }
    let first = ch
        .crossings(grid)
        .into_iter()
        .next()
        .filter(|c| ch.wob(c.parameter) <= ceiling);
    let Some(c) = first else {
        if confirm && !model.sdm_spectrum(rotary_speed, ceiling)?.stable() {
            return wob_limit_sdm(model, rotary_speed, ceiling);
        }
        return Ok(WobLimit {
            rotary_speed,
            wob_max: WobMax::NoLimitBelow { ceiling },
            frequency: None,
            dominant: None,
            mechanism: None,
            method,
            sdm_wob_max: None,
        });
    };
    let wob = ch.wob(c.parameter);
    let mut limit = WobLimit {
        rotary_speed,
        wob_max: WobMax::Limit {
            wob,
            depth_of_cut: c.parameter,
        },
        frequency: Some(c.frequency),
        dominant: dominant_at(model, rotary_speed, wob, c.frequency)?,
        mechanism: ch.mechanism_of_root(c64::new(0.0, c.frequency), c.parameter),
        method,
        sdm_wob_max: None,
    };
    if confirm {
        let below =
            model.sdm_spectrum(rotary_speed, ch.wob(c.parameter * (1.0 - CONFIRM_MARGIN)))?;
        let above =
            model.sdm_spectrum(rotary_speed, ch.wob(c.parameter * (1.0 + CONFIRM_MARGIN)))?;
        if !below.stable() || above.stable() {
            if model.route() == Route::Modal {
                return wob_limit_sdm(model, rotary_speed, ceiling);
            }
            limit.method = LimitMethod::SdmDisagrees;
            limit.sdm_wob_max = Some(wob_limit_sdm(model, rotary_speed, ceiling)?.wob_max);
        }
    }
    Ok(limit)
}

/// W0_max at Ω by the SDM alone (docs/model.md#w0_max-and-the-threshold-speed): stability as W0 → W_f⁺, a geometric scan
/// of the excess WOB W0 − W_f (48 points from 1e-4 of the ceiling's), then bisection on the
/// sign of the SDM growth rate to 1e-7 relative.
pub fn wob_limit_sdm(
    model: &DrillingModel,
    rotary_speed: f64,
    ceiling: f64,
) -> Result<WobLimit, ModelError> {
    let w_f = model.bit.wearflat_force();
    let zero = model.point(rotary_speed, wob_just_above_wearflat(model, rotary_speed))?;
    let result = |wob_max, v: Option<&PointVerdict>| WobLimit {
        rotary_speed,
        wob_max,
        frequency: v.map(|v| v.frequency),
        dominant: v.map(|v| v.dominant),
        mechanism: v.and_then(|v| v.mechanism),
        method: LimitMethod::SdmBisection,
        sdm_wob_max: None,
    };
    if !zero.stable {
        return Ok(result(WobMax::UnstableAtEveryWob, Some(&zero)));
    }
    let span = ceiling - w_f;
    if span.is_nan() || span <= 0.0 {
        return Ok(result(WobMax::NoLimitBelow { ceiling }, None));
    }
    let n = 48;
    let mut lo = 0.0;
    let mut bracket = None;
    for i in 0..n {
        let x = span * 1e-4f64.powf(1.0 - i as f64 / (n - 1) as f64);
        let v = model.point(rotary_speed, w_f + x)?;
        if !v.stable {
            bracket = Some((lo, x, v));
            break;
        }
        lo = x;
    }
    let Some((mut lo, mut hi, mut v_hi)) = bracket else {
        return Ok(result(WobMax::NoLimitBelow { ceiling }, None));
    };
    while hi - lo > 1e-7 * hi {
        let mid = 0.5 * (lo + hi);
        let v = model.point(rotary_speed, w_f + mid)?;
        if v.stable {
            lo = mid;
        } else {
            hi = mid;
            v_hi = v;
        }
    }
    let x = 0.5 * (lo + hi);
    let per_depth = model.bit.cutting_wob_per_depth()
        + model.structure.rigid_body_drag * rotary_speed / (2.0 * PI);
    Ok(result(
        WobMax::Limit {
            wob: w_f + x,
            depth_of_cut: x / per_depth,
        },
        Some(&v_hi),
    ))
}

/// [`wob_limit_with`] at every speed, in parallel (rayon); each speed is independent, so
/// the numbers do not depend on the thread count when faer runs sequentially inside the
/// workers (the host's choice, see the crate documentation on parallelism).
pub fn wob_limits(
    model: &DrillingModel,
    speeds: &[f64],
    options: &WobLimitOptions,
) -> Result<Vec<WobLimit>, ModelError> {
    speeds
        .par_iter()
        .map(|&w| wob_limit_with(model, w, options))
        .collect()
}

/// The chart boundary of the exact route: W0_max(Ω) (no SDM confirmation) at `n` evenly
/// spaced speeds of `speeds`, as (Ω [rad/s], W0_max \[N\]) where a limit exists (below the
/// threshold drilling is unstable at every WOB, and no point is given).
pub fn exact_boundary(
    model: &DrillingModel,
    speeds: (f64, f64),
    n: usize,
) -> Result<Vec<(f64, f64)>, ModelError> {
    let grid = crate::numerics::linspace(speeds.0, speeds.1, n.max(2));
    let options = WobLimitOptions {
        confirm: false,
        sdm_confirmation: false,
        wob_ceiling: None,
    };
    Ok(wob_limits(model, &grid, &options)?
        .iter()
        .filter_map(|l| l.wob().map(|w| (l.rotary_speed, w)))
        .collect())
}

/// The speed range searched for the threshold: [0.2 rad/s, max(4ω_max/N, 100 rad/s)].
pub fn threshold_search_range(model: &DrillingModel) -> (f64, f64) {
    let n = model.bit.blades as f64;
    (0.2, (4.0 * model.structure.omega_max / n).max(100.0))
}

/// Largest Ω in [lo, hi] where `unstable(Ω)` holds, scanning down by 1 % steps, then
/// bisecting to 1e-9 relative. None if it never holds on the scan.
fn largest_unstable(
    unstable: &dyn Fn(f64) -> Result<bool, ModelError>,
    lo: f64,
    hi: f64,
) -> Result<Option<f64>, ModelError> {
    let ratio = 0.99;
    let mut above = hi;
    if unstable(hi)? {
        return Ok(Some(hi));
    }
    let mut w = hi * ratio;
    while w >= lo {
        if unstable(w)? {
            let (mut a, mut b) = (w, above);
            while b - a > 1e-9 * b {
                let m = 0.5 * (a + b);
                if unstable(m)? {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Ok(Some(0.5 * (a + b)));
        }
        above = w;
        w *= ratio;
    }
    Ok(None)
}

/// Rotary speeds in [lo, hi] at which a loop at r → 0⁺ has a root on the imaginary axis
/// (D-subdivision in Ω), by decreasing speed.
///
/// * Axial loop 1 + E(iω) k_w R_a(iω) = 0 with E = 1 − e^{−iωτ0}: with z = −1/(k_w R_a(iω)),
///   e^{−iωτ0} = 1 − z needs |1 − z| = 1, and then ωτ0 = −arg(1 − z) + 2πj (j = 0, 1, …),
///   Ω = 2π/(Nτ0). Without regeneration (E = λτ0): τ0 = −1/(iω k_w R_a) must be real and > 0.
/// * Friction loop 1 + iω c_μ(Ω) R_t(iω) = 0: c* = −1/(iω R_t(iω)) must be real (Re R_t = 0),
///   and then the speeds with c_μ(Ω) = c* (c_μ at d0 = 0, scanned over a geometric grid of Ω).
///
/// The frequency equations do not depend on Ω, so one scan of ω over the receptances' band
/// (resonances resolved) finds every crossing.
pub fn loop_crossing_speeds(
    model: &DrillingModel,
    axial: bool,
    lo: f64,
    hi: f64,
) -> Result<Vec<f64>, ModelError> {
    Ok(loop_crossings(model, axial, lo, hi)?
        .into_iter()
        .map(|c| c.speed)
        .collect())
}

/// A pair of roots of one loop on the imaginary axis at ±i`frequency` when Ω = `speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopCrossing {
    /// Ω [rad/s]
    pub speed: f64,
    /// ω [rad/s]
    pub frequency: f64,
}

/// [`loop_crossing_speeds`] with the frequency of each crossing, by decreasing speed.
pub fn loop_crossings(
    model: &DrillingModel,
    axial: bool,
    lo: f64,
    hi: f64,
) -> Result<Vec<LoopCrossing>, ModelError> {
    let ch = DepthOfCutCharacteristic::new(model, hi)?;
    let rec = if axial {
        &model.receptances.axial
    } else {
        &model.receptances.torsional
    };
    let mut grid = resonance_grid(rec);
    if axial && ch.regenerative {
        extend_to_small_gain(&mut grid, &|w| ch.k_w * rec.at(c64::new(0.0, w)).norm());
    }
    let n = model.bit.blades as f64;
    let mut speeds = Vec::new();
    let indicator: Box<dyn Fn(f64) -> f64> = if axial && ch.regenerative {
        Box::new(|w: f64| {
            let z = -c64::new(1.0, 0.0) / (rec.at(c64::new(0.0, w)) * ch.k_w);
            (c64::new(1.0, 0.0) - z).norm() - 1.0
        })
    } else {
        // −1/(iω R) real: Re R(iω) = 0
        Box::new(|w: f64| rec.at(c64::new(0.0, w)).re)
    };
    for pair in grid.windows(2) {
        let (a, b) = (indicator(pair[0]), indicator(pair[1]));
        if !(a.is_finite() && b.is_finite()) || a * b > 0.0 {
            continue;
        }
        let Some(w) = crate::numerics::brent(&indicator, pair[0], pair[1], 1e-14 * pair[1], 200)
        else {
            continue;
        };
        let r = rec.at(c64::new(0.0, w));
        let iw = c64::new(0.0, w);
        if axial && ch.regenerative {
            let z = -c64::new(1.0, 0.0) / (r * ch.k_w);
            if ((c64::new(1.0, 0.0) - z).norm() - 1.0).abs() > 1e-6 {
                continue; // a pole of the indicator, not a root
            }
            let theta = (-(c64::new(1.0, 0.0) - z).arg()).rem_euclid(2.0 * PI);
            for j in 0..100_000 {
                let tau0 = (theta + 2.0 * PI * j as f64) / w;
                let speed = 2.0 * PI / (n * tau0);
                if speed < lo {
                    break;
                }
                if speed <= hi {
                    speeds.push(LoopCrossing {
                        speed,
                        frequency: w,
                    });
                }
            }
        } else if axial {
            let tau0 = -c64::new(1.0, 0.0) / (iw * ch.k_w * r);
            if tau0.im.abs() <= 1e-6 * tau0.norm() && tau0.re > 0.0 {
                let speed = 2.0 * PI / (n * tau0.re);
                if (lo..=hi).contains(&speed) {
                    speeds.push(LoopCrossing {
                        speed,
                        frequency: w,
                    });
                }
            }
        } else {
            let c = -c64::new(1.0, 0.0) / (iw * r);
            if c.im.abs() <= 1e-6 * c.norm() && c.re < 0.0 {
                speeds.extend(
                    friction_speeds(model, c.re, lo, hi)?
                        .into_iter()
                        .map(|speed| LoopCrossing {
                            speed,
                            frequency: w,
                        }),
                );
            }
        }
    }
    speeds.sort_by(|a, b| b.speed.total_cmp(&a.speed));
    speeds.dedup_by(|a, b| {
        (a.speed - b.speed).abs() <= 1e-12 * b.speed.abs()
            && (a.frequency - b.frequency).abs() <= 1e-9 * b.frequency.abs()
    });
    Ok(speeds)
}

/// Speeds in [lo, hi] where c_μ(Ω) at d0 = 0 equals `target` (400 geometric steps, Brent).
fn friction_speeds(
    model: &DrillingModel,
    target: f64,
    lo: f64,
    hi: f64,
) -> Result<Vec<f64>, ModelError> {
    let c_mu = |w: f64| -> f64 {
        DepthOfCutCharacteristic::new(model, w).map_or(f64::NAN, |c| c.c_mu0) - target
    };
    let steps = 400;
    let at = |i: usize| lo * (hi / lo).powf(i as f64 / steps as f64);
    let mut out = Vec::new();
    for i in 0..steps {
        let (a, b) = (at(i), at(i + 1));
        if c_mu(a) * c_mu(b) <= 0.0 {
            if let Some(w) = crate::numerics::brent(c_mu, a, b, 1e-13 * b, 200) {
                out.push(w);
            }
        }
    }
    Ok(out)
}

/// Extends a frequency grid geometrically (steps of 1/64) until the loop gain `gain(ω)` is
/// below ¼ at twice the last point: the regenerative axial loop can only reach the axis where
/// k_w|R_a| ≥ ½ (|1 − z| = 1 needs |z| ≤ 2), which for a lumped mass lies above its
/// resonance band (a crossing near √(2k_w/m), at most 2²⁰ times the band).
fn extend_to_small_gain(grid: &mut Vec<f64>, gain: &dyn Fn(f64) -> f64) {
    let Some(&start) = grid.last() else {
        return;
    };
    if gain(2.0 * start) < 0.25 {
        return;
    }
    let mut top = start;
    while gain(2.0 * top) >= 0.25 && top < start * 1048576.0 {
        top *= 2.0;
    }
    let mut w = start;
    while w < 2.0 * top {
        w *= 1.0 + 1.0 / 64.0;
        grid.push(w);
    }
}

/// A grid of (0, band top] that resolves every resonance of the receptance: steps
/// ≤ ω/8 near 0 and ≤ max(bandwidth, distance)/8 to the nearest resonance, ≤ band/2000.
fn resonance_grid(rec: &crate::receptance::BitReceptance) -> Vec<f64> {
    let res = &rec.resonances;
    let hi = rec
        .band_top
        .max(res.last().map_or(1.0, |r| 2.0 * r.frequency));
    let lo = 1e-3 * res.first().map_or(1.0, |r| r.frequency);
    resolving_grid(res, lo, hi, hi / 2000.0, 8.0)
}

/// A grid of [lo, hi] with steps ≤ `base`, ≤ ω/`per`, and ≤ max(bandwidth, distance)/`per`
/// to the nearest resonance of `res` (sorted by frequency; bandwidths floored at 1e-4 ω).
fn resolving_grid(res: &[Resonance], lo: f64, hi: f64, base: f64, per: f64) -> Vec<f64> {
    let mut w = lo;
    let mut grid = Vec::new();
    let mut next: usize = 0; // first resonance above w
    while w < hi {
        grid.push(w);
        while next < res.len() && res[next].frequency <= w {
            next += 1;
        }
        let mut step = base.min(w / per);
        for r in &res[next.saturating_sub(1)..(next + 1).min(res.len())] {
            let bw = r.bandwidth.max(1e-4 * r.frequency);
            step = step.min(bw.max((w - r.frequency).abs()) / per);
        }
        w += step;
    }
    grid.push(hi);
    grid
}

/// Ω_loop: the largest candidate crossing speed (decreasing order) just below which the
/// loop is unstable, given that it is stable at `hi`. Some(None): stable at `hi` and below
/// every candidate... no instability; None: the counts could not decide (unstable at `hi`).
fn first_unstable_below(
    unstable: &dyn Fn(f64) -> Result<bool, ModelError>,
    candidates: &[f64],
    hi: f64,
) -> Result<Option<Option<f64>>, ModelError> {
    if unstable(hi)? {
        return Ok(None);
    }
    for &w in candidates {
        if unstable(w * (1.0 - 1e-7))? {
            return Ok(Some(Some(w)));
        }
    }
    Ok(Some(None))
}

/// The loop thresholds (Ω_a, Ω_f) in [lo, hi]: the largest speeds at which the axial loop A
/// (bit bounce), resp. the friction loop B (stick-slip), has a zero in the right half-plane
/// as d0 → 0⁺. Candidates come from [`loop_crossing_speeds`]; each is checked by the
/// argument-principle count just below it (the SDM decides where a count is not clean), and
/// if none is found so, the counts are scanned down from `hi` by 1 % steps.
pub fn loop_thresholds(
    model: &DrillingModel,
    lo: f64,
    hi: f64,
) -> Result<(Option<f64>, Option<f64>), ModelError> {
    let sdm_unstable = |w: f64| sdm_unstable_at_zero(model, w);
    if DepthOfCutCharacteristic::coupled_damping(model) {
        return Ok((None, None));
    }
    {
        let count = |w: f64, axial: bool| -> Result<bool, ModelError> {
            let ch = DepthOfCutCharacteristic::new(model, w)?;
            let grid = ch.frequency_grid();
            let z = if axial {
                rhp_zeros(|l| ch.axial_factor(l), &grid)
            } else {
                rhp_zeros(|l| ch.torsional_factor(l), &grid)
            };
            match z {
                Some(z) => Ok(z > 0),
                None => sdm_unstable(w),
            }
        };
        let loop_threshold = |axial: bool| -> Result<Option<f64>, ModelError> {
            let candidates = loop_crossing_speeds(model, axial, lo, hi)?;
            match first_unstable_below(&|w| count(w, axial), &candidates, hi)? {
                Some(found) => Ok(found),
                // the crossing route could not decide: scan the counts
                None => largest_unstable(&|w| count(w, axial), lo, hi),
            }
        };
        Ok((loop_threshold(true)?, loop_threshold(false)?))
    }
}

/// Whether the SDM calls the system unstable at Ω as W0 → W_f⁺.
fn sdm_unstable_at_zero(model: &DrillingModel, rotary_speed: f64) -> Result<bool, ModelError> {
    Ok(!model
        .sdm_spectrum(rotary_speed, wob_just_above_wearflat(model, rotary_speed))?
        .stable())
}

/// Ω_th over [`threshold_search_range`]; see [`threshold_speed_in`].
pub fn threshold_speed(model: &DrillingModel) -> Result<Option<Threshold>, ModelError> {
    let (lo, hi) = threshold_search_range(model);
    threshold_speed_in(model, lo, hi)
}

/// The threshold speed Ω_th = max(Ω_a, Ω_f) (docs/model.md#w0_max-and-the-threshold-speed): the largest Ω in
/// [lo, hi] at which the system is unstable as W0 → W_f⁺.
///
/// Ω_a (bit bounce) and Ω_f (stick-slip) are the largest speeds where the axial factor A,
/// resp. the torsional factor B, has a zero in the right half-plane (argument principle,
/// scanning down from `hi` by 1 % steps, then bisection). Ω_th is then bisected on the sign
/// of the SDM growth rate at W0 = W_f(1 + 1e-6) in [0.99, 1.01]·max(Ω_a, Ω_f); if the SDM
/// does not change sign there, the SDM itself is scanned down from `hi`.
pub fn threshold_speed_in(
    model: &DrillingModel,
    lo: f64,
    hi: f64,
) -> Result<Option<Threshold>, ModelError> {
    let sdm_unstable = |w: f64| sdm_unstable_at_zero(model, w);
    let (bit_bounce, stick_slip) = loop_thresholds(model, lo, hi)?;
    let characteristic = match (bit_bounce, stick_slip) {
        (Some(a), Some(f)) => Some(a.max(f)),
        (a, f) => a.or(f),
    };
    let mechanism_of = |w: f64| match (bit_bounce, stick_slip) {
        (Some(a), Some(f)) if f > a => Mechanism::StickSlip,
        (None, Some(_)) => Mechanism::StickSlip,
        (Some(_), _) => Mechanism::BitBounce,
        (None, None) => model
            .point(w * 0.999, wob_just_above_wearflat(model, w * 0.999))
            .ok()
            .and_then(|v| v.mechanism)
            .unwrap_or(Mechanism::BitBounce),
    };
    // SDM bisection in a 1 % bracket around the characteristic threshold
    let mut confirmed = false;
    let mut speed = None;
    if let Some(w) = characteristic {
        let (mut a, mut b) = ((w * 0.99).max(lo), (w * 1.01).min(hi));
        if sdm_unstable(a)? && !sdm_unstable(b)? {
            while b - a > 1e-6 * b {
                let m = 0.5 * (a + b);
                if sdm_unstable(m)? {
                    a = m;
                } else {
                    b = m;
                }
            }
            confirmed = true;
            speed = Some(0.5 * (a + b));
        }
    }
    if speed.is_none() {
        speed = largest_unstable(&sdm_unstable, lo, hi)?;
        if speed.is_some() && characteristic.is_none() {
            confirmed = true;
        }
    }
    let sdm_rotary_speed = speed;
    // the exact route's answer is its own; the SDM (finite modes) is the check
    if model.route() == Route::Exact && characteristic.is_some() {
        speed = characteristic;
    }
    let Some(w) = speed else {
        return Ok(None);
    };
    let below = w * (1.0 - 1e-4);
    let v = model.point(below, wob_just_above_wearflat(model, below))?;
    // the windows below the threshold (and the stable speeds just above it): the walk over
    // [Ω_th/20, 2 Ω_th] within the search range
    let windows =
        crate::analysis::windows::speed_windows(model, lo.max(w / 20.0), hi.min(2.0 * w))?;
    let mechanism = mechanism_of(w);
    // the crossing's own frequency where the walk found this onset (the SDM's otherwise)
    let onset = windows.as_ref().and_then(|win| match mechanism {
        Mechanism::BitBounce => win.bit_bounce.onset,
        Mechanism::StickSlip => win.stick_slip.onset,
    });
    let frequency = match onset {
        Some(c) if model.route() == Route::Exact && (c.speed - w).abs() <= 1e-6 * w => c.frequency,
        _ => v.frequency,
    };
    Ok(Some(Threshold {
        rotary_speed: w,
        sdm_rotary_speed,
        mechanism,
        frequency,
        bit_bounce,
        stick_slip,
        sdm_confirmed: confirmed,
        windows,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn argument_principle_counts_right_half_plane_zeros() {
        // f = (λ − 1)(λ − 2)(λ + 3)/((λ + 1)^3): two RHP zeros; real on the real axis, → 1
        let f = |l: c64| {
            let one = c64::new(1.0, 0.0);
            (l - one) * (l - 2.0 * one) * (l + 3.0 * one) / ((l + one) * (l + one) * (l + one))
        };
        let grid: Vec<f64> = (0..2000).map(|i| 1e-3 + i as f64 * 0.01).collect();
        assert_eq!(rhp_zeros(f, &grid), Some(2));
        // a pole at 0 excluded by the indentation: 1 + 1/λ has its zero at −1
        assert_eq!(
            rhp_zeros(|l| c64::new(1.0, 0.0) + c64::new(1.0, 0.0) / l, &grid),
            Some(0)
        );
        // complex pair at 0.1 ± 2i: (λ² − 0.2λ + 4.01)/(λ + 1)²
        let g = |l: c64| (l * l - l * 0.2 + c64::new(4.01, 0.0)) / ((l + 1.0) * (l + 1.0));
        assert_eq!(rhp_zeros(g, &grid), Some(2));
    }
}
