//! From a parameter set to stability verdicts: the drilling model at an operating point
//! ([`DrillingModel`]), stability charts ([`chart`]), W0_max and the threshold speed,
//! comparisons and studies ([`wob_limit`]).

pub mod chart;
pub mod rop;
pub mod wob_limit;

use crate::bit::BitRock;
use crate::dde::{self, DdeError, Method, Order, StepChoice, TRIVIAL_TOLERANCE};
use crate::linear::{linearize, Linearization, Variants};
use crate::modes::ModesError;
use crate::params::{Params, SdmOrder};
use crate::params::{Route, TopBoundary};
use crate::receptance::{self, BitReceptance, Coordinates, ReceptanceError};
use crate::steady::{steady_state, OperatingPointError, SteadyState};
use crate::structure::{section_props, Structure};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::sync::Arc;

/// The string seen from the bit on one route: the axial receptance R_a(λ) [m/N] and the
/// torsional R_t(λ) [rad/(N·m)] (`receptance`).
#[derive(Debug, Clone)]
pub struct Receptances {
    pub route: Route,
    pub axial: BitReceptance,
    pub torsional: BitReceptance,
}

impl Receptances {
    /// The finite-mode model's receptances βᵀ(λ²M + λC + K)⁻¹β, per block.
    pub fn of_structure(s: &Structure, route: Route) -> Self {
        let block = |range: std::ops::Range<usize>, beta: &[f64]| {
            let (lo, n) = (range.start, range.len());
            BitReceptance::of_coordinates(Coordinates::new(
                s.mass[range.clone()].to_vec(),
                s.stiffness[range.clone()].to_vec(),
                Mat::from_fn(n, n, |i, j| s.damping[(lo + i, lo + j)]),
                beta[range].to_vec(),
            ))
        };
        Self {
            route,
            axial: block(0..s.n_axial, &s.bit_axial),
            torsional: block(s.n_axial..s.n_q(), &s.bit_torsional),
        }
    }

    /// The receptances of the continuous string (the lumped model is its own exact
    /// receptance).
    pub fn exact(
        p: &Params,
        s: &Structure,
        gains: &receptance::LoopGains,
    ) -> Result<Self, ReceptanceError> {
        use crate::modes::Family;
        if p.model.top == TopBoundary::Lumped {
            return Ok(Self::of_structure(s, Route::Exact));
        }
        let sections = section_props(p);
        let axial_family = crate::structure::axial_family(p.model.top);
        let damping = |axial: bool| receptance::StringDamping::of(&p.damping, axial);
        Ok(Self {
            route: Route::Exact,
            axial: receptance::exact(&sections, axial_family, damping(true), &|_| gains.axial)?,
            torsional: receptance::exact(
                &sections,
                Family::TorsionalFixedFree,
                damping(false),
                &|w| gains.torsional_band_gain(w),
            )?,
        })
    }
}

/// Everything that can go wrong between a valid parameter set and a verdict.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    OperatingPoint(#[from] OperatingPointError),
    #[error("drill-string modes: {0}")]
    Modes(#[from] ModesError),
    #[error("bit receptances: {0}")]
    Receptance(#[from] ReceptanceError),
    #[error("stability analysis: {0}")]
    Dde(#[from] DdeError),
}

/// Which motion carries most of the energy of the critical mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// Axial: bit-bounce type.
    Axial,
    /// Torsional: stick-slip type.
    Torsional,
}

impl Motion {
    pub fn as_str(self) -> &'static str {
        match self {
            Motion::Axial => "axial",
            Motion::Torsional => "torsional",
        }
    }
}

/// What drives an instability: the loop of the bit that its critical root comes from.
///
/// At d0 → 0⁺ (r → 0⁺) the characteristic function factors into the axial loop
/// 1 + E k_w R_a (regenerative axial cutting against the string: **bit bounce**) and the
/// friction loop 1 + λ c_μ R_t (velocity-weakening torque against the torsional string:
/// **stick-slip**); the mechanism of a root at d0 > 0 is the factor it comes from when it is
/// followed continuously to d0 → 0⁺. The energy split of its mode is reported beside it as
/// the [`Motion`], which is not the same thing (a bit-bounce root drives a torsional motion
/// through k_T that can carry most of its energy).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Mechanism {
    /// The axial loop: regenerative cutting against the axial string.
    BitBounce,
    /// The friction loop: velocity-weakening torque against the torsional string.
    StickSlip,
}

impl Mechanism {
    /// "bit-bounce" or "stick-slip" (the JSON value of `mechanism`).
    pub fn as_str(self) -> &'static str {
        match self {
            Mechanism::BitBounce => "bit-bounce",
            Mechanism::StickSlip => "stick-slip",
        }
    }

    /// "bit bounce" or "stick-slip", for tables and figures.
    pub fn label(self) -> &'static str {
        match self {
            Mechanism::BitBounce => "bit bounce",
            Mechanism::StickSlip => "stick-slip",
        }
    }
}

/// The verdict at one operating point (Ω, W0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointVerdict {
    pub steady: SteadyState,
    pub stable: bool,
    /// σ* = ln|μ*|/h [1/s]
    pub growth_rate: f64,
    /// |Im λ| of the critical mode [rad/s]
    pub frequency: f64,
    /// Rightmost non-trivial characteristic root (Newton-refined when it agrees) [1/s]
    pub rightmost_root: c64,
    pub newton_converged: bool,
    /// Share of the critical mode's energy that is axial, in [0, 1].
    pub axial_energy_share: f64,
    pub dominant: Motion,
    /// The rightmost root by Newton on the scalar characteristic function F of the model's
    /// route, started from the SDM estimate (None when Newton fails); on the exact route it
    /// carries no mode count.
    pub characteristic_root: Option<c64>,
    /// The mechanism of the critical root when the point is unstable ([`Mechanism`]).
    pub mechanism: Option<Mechanism>,
    pub steps_per_delay: usize,
    pub step: f64,
}

/// The drilling model of one parameter set: structure and bit, ready for any operating
/// point.
#[derive(Debug, Clone)]
pub struct DrillingModel {
    pub params: Params,
    /// The finite-mode model: SDM verdicts, the simulation, and the modal route.
    pub structure: Structure,
    pub bit: BitRock,
    pub variants: Variants,
    /// The bit receptances of the route of `params.analysis.route`.
    pub receptances: Arc<Receptances>,
}

impl DrillingModel {
    pub fn new(params: &Params) -> Result<Self, ModelError> {
        let bit = BitRock::from_params(params);
        let weight = params.string.total_mass() * params.string.gravity;
        let gains = bit.loop_gains(weight.max(2.0 * bit.wearflat_force() + 1e5));
        let structure = Structure::from_params(params, &gains)?;
        let receptances = match params.analysis.route {
            Route::Modal => Receptances::of_structure(&structure, Route::Modal),
            Route::Exact if !params.model.regenerative => {
                return Err(ReceptanceError::QuasiStatic.into())
            }
            Route::Exact => Receptances::exact(params, &structure, &gains)?,
        };
        Ok(Self {
            params: params.clone(),
            structure,
            bit,
            variants: Variants {
                state_dependent_delay: params.model.state_dependent_delay,
                velocity_weakening: params.model.velocity_weakening,
                regenerative: params.model.regenerative,
            },
            receptances: Arc::new(receptances),
        })
    }

    /// The route of the stability boundary.
    pub fn route(&self) -> Route {
        self.receptances.route
    }

    /// Steady state at rotary speed Ω [rad/s] and nominal WOB W0 \[N\] (docs/model.md#steady-state).
    /// With a hook or constant-velocity top, W0 above the string weight m·g (a negative
    /// hook load) is refused.
    pub fn steady(&self, rotary_speed: f64, wob: f64) -> Result<SteadyState, ModelError> {
        let weight = self.params.string.gravity * self.structure.total_mass;
        if self.structure.top != crate::params::TopBoundary::Lumped && weight > 0.0 && wob > weight
        {
            return Err(OperatingPointError::AboveWeight { wob, weight }.into());
        }
        Ok(steady_state(
            &self.bit,
            self.structure.rigid_body_drag,
            rotary_speed,
            wob,
        )?)
    }

    /// [`crate::steady::steady_or_idle`]: V0 = 0 below the wearflat load instead of an error.
    pub fn steady_or_idle(&self, rotary_speed: f64, wob: f64) -> Result<SteadyState, ModelError> {
        Ok(crate::steady::steady_or_idle(
            &self.bit,
            self.structure.rigid_body_drag,
            rotary_speed,
            wob,
        )?)
    }

    /// The linear DDE at (Ω, W0) (docs/model.md#linearisation).
    pub fn linearize(&self, rotary_speed: f64, wob: f64) -> Result<Linearization, ModelError> {
        let s = self.steady(rotary_speed, wob)?;
        Ok(linearize(&self.structure, &self.bit, &s, self.variants)?)
    }

    /// The SDM method of the parameter set: its order, and k = max(30, ⌈τ0/(T_min/20)⌉)
    /// with T_min = 2π/ω_max of the retained modes unless `steps_per_delay` is given
    /// (docs/parameters.md#the-default-set-rec).
    pub fn method(&self) -> Method {
        let order = match self.params.analysis.sdm_order {
            SdmOrder::First => Order::First,
            SdmOrder::ZerothUpdated => Order::ZerothUpdated,
            SdmOrder::ZerothOriginal => Order::ZerothOriginal,
        };
        let steps = match self.params.analysis.steps_per_delay {
            Some(k) => StepChoice::StepsPerDelay(k),
            None => StepChoice::Auto {
                min_steps: 30,
                points_per_period: 20.0,
                t_min: Some(2.0 * std::f64::consts::PI / self.structure.omega_max.max(1e-12)),
            },
        };
        Method { order, steps }
    }

    /// The SDM spectrum alone at (Ω, W0) — stability, growth rate and frequency without
    /// the Newton refinement and the mode shape of [`DrillingModel::point`] (for bisections
    /// and confirmations).
    pub fn sdm_spectrum(
        &self,
        rotary_speed: f64,
        wob: f64,
    ) -> Result<crate::dde::Spectrum, ModelError> {
        let lin = self.linearize(rotary_speed, wob)?;
        let trivial = lin.has_trivial_root.then_some(TRIVIAL_TOLERANCE);
        if !self.variants.regenerative {
            return Ok(crate::dde::ode::ode_spectrum(lin.dde.a(), trivial)?);
        }
        Ok(crate::dde::Mapping::new(&lin.dde, &self.method())?.spectrum(trivial)?)
    }

    /// The verdict of the linear model: the SDM (with Newton on the DDE), or, for the
    /// delay-free quasi-static model (no regeneration), the eigenvalues of its state matrix.
    fn verdict(&self, lin: &Linearization) -> Result<dde::Verdict, ModelError> {
        let trivial = lin.has_trivial_root.then_some(TRIVIAL_TOLERANCE);
        if !self.variants.regenerative {
            let spectrum = crate::dde::ode::ode_spectrum(lin.dde.a(), trivial)?;
            return Ok(dde::Verdict {
                stable: spectrum.stable(),
                rightmost_root: spectrum.root_estimate(),
                spectrum,
                steps_per_delay: 0,
                newton_converged: true,
                newton_agrees: true,
            });
        }
        Ok(dde::analyse(&lin.dde, &self.method(), trivial)?)
    }

    /// Stability at (Ω, W0): SDM multiplier with the trivial μ = 1 removed for the hook
    /// model, Newton-refined rightmost root, and the dominant motion of that root's mode.
    pub fn point(&self, rotary_speed: f64, wob: f64) -> Result<PointVerdict, ModelError> {
        let lin = self.linearize(rotary_speed, wob)?;
        let steady = self.steady(rotary_speed, wob)?;
        let v = self.verdict(&lin)?;
        let share = axial_energy_share(&self.structure, &lin, v.rightmost_root);
        let ch = wob_limit::DepthOfCutCharacteristic::new(self, rotary_speed)?;
        let characteristic_root = ch.root_near(v.rightmost_root, steady.depth_of_cut);
        let root = characteristic_root.unwrap_or(v.rightmost_root);
        let mechanism = if v.stable {
            None
        } else {
            ch.mechanism_of_root(root, steady.depth_of_cut)
        };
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

impl DrillingModel {
    /// One node of a stability chart: the point verdict, or "no drilling" when W0 is at
    /// or below the wearflat load.
    pub fn chart_node(&self, rotary_speed: f64, wob: f64) -> Result<chart::NodeValue, ModelError> {
        use chart::{NodeClass, NodeValue};
        match self.point(rotary_speed, wob) {
            Ok(v) => Ok(NodeValue {
                growth_rate: v.growth_rate,
                frequency: v.frequency,
                class: match (v.stable, v.mechanism, v.dominant) {
                    (true, _, _) => NodeClass::Stable,
                    (false, Some(Mechanism::BitBounce), _) => NodeClass::UnstableAxial,
                    (false, Some(Mechanism::StickSlip), _) => NodeClass::UnstableTorsional,
                    // the continuation lost the root: fall back on the mode's motion
                    (false, None, Motion::Axial) => NodeClass::UnstableAxial,
                    (false, None, Motion::Torsional) => NodeClass::UnstableTorsional,
                },
            }),
            Err(ModelError::OperatingPoint(OperatingPointError::NoCutting { .. })) => {
                Ok(NodeValue {
                    growth_rate: f64::NAN,
                    frequency: f64::NAN,
                    class: NodeClass::NoDrilling,
                })
            }
            Err(e) => Err(e),
        }
    }
}
