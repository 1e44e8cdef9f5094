//! The drilling model: one parameter set made ready for any operating point — the
//! structure (modes or coordinates of the string), the bit–rock law, the bit receptances of
//! the chosen route — and the nouns of its answers ([`PointVerdict`], [`Mechanism`],
//! [`Motion`], [`ModelError`]). The stability queries on it ([`DrillingModel::point`],
//! W0_max, the threshold, charts) live in [`crate::analysis`]; the time simulation in
//! [`crate::sim`]. This module sits below both.

use crate::bit::BitRock;
use crate::dde::{DdeError, Method, StepChoice};
use crate::linear::{linearize, Linearization, Variants};
use crate::modes::ModesError;
use crate::params::Params;
use crate::params::{Route, TopBoundary};
use crate::receptance::{self, BitReceptance, Coordinates, ReceptanceError};
use crate::steady::{steady_state, OperatingPointError, SteadyState};
use crate::structure::{section_props, Structure};
use faer::{c64, Mat};
use std::sync::Arc;

/// The string seen from the bit on one route: the axial receptance R_a(λ) [m/N] and the
/// torsional R_t(λ) [rad/(N·m)] (`receptance`).
#[derive(Debug, Clone)]
pub struct Receptances {
    /// The route the receptances were computed on.
    pub route: Route,
    /// The axial receptance R_a(λ) [m/N] at the bit.
    pub axial: BitReceptance,
    /// The torsional receptance R_t(λ) [rad/(N·m)] at the bit.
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
    /// The operating point has no steady drilling state.
    OperatingPoint(#[from] OperatingPointError),
    #[error("drill-string modes: {0}")]
    /// The drill-string modes could not be computed.
    Modes(#[from] ModesError),
    #[error("bit receptances: {0}")]
    /// The bit receptances could not be computed.
    Receptance(#[from] ReceptanceError),
    #[error("stability analysis: {0}")]
    /// The stability analysis of the linear DDE failed.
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
    /// The lower-case name (`axial`, `torsional`) used in tables and records.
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
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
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
    /// The steady drilling state of the point.
    pub steady: SteadyState,
    /// The steady state is stable in the linear model.
    pub stable: bool,
    /// σ* = ln|μ*|/h [1/s]
    pub growth_rate: f64,
    /// |Im λ| of the critical mode [rad/s]
    pub frequency: f64,
    /// Rightmost non-trivial characteristic root (Newton-refined when it agrees) [1/s]
    pub rightmost_root: c64,
    /// The Newton refinement of the rightmost root converged.
    pub newton_converged: bool,
    /// Share of the critical mode's energy that is axial, in [0, 1].
    pub axial_energy_share: f64,
    /// The motion that dominates the critical mode (by `axial_energy_share`).
    pub dominant: Motion,
    /// The rightmost root by Newton on the scalar characteristic function F of the model's
    /// route, started from the SDM estimate (None when Newton fails); on the exact route it
    /// carries no mode count.
    pub characteristic_root: Option<c64>,
    /// The mechanism of the critical root when the point is unstable ([`Mechanism`]).
    pub mechanism: Option<Mechanism>,
    /// SDM steps per nominal delay k (0 for the delay-free quasi-static model, which runs no SDM).
    pub steps_per_delay: usize,
    /// SDM step h = τ0/k \[s\].
    pub step: f64,
}

/// The drilling model of one parameter set: structure and bit, ready for any operating
/// point.
#[derive(Debug, Clone)]
pub struct DrillingModel {
    /// The parameters the model was built from.
    pub params: Params,
    /// The finite-mode model: SDM verdicts, the simulation, and the modal route.
    pub structure: Structure,
    /// The bit–rock law of the bit in the rock.
    pub bit: BitRock,
    /// The model switches (docs/model.md#model-variants).
    pub variants: Variants,
    /// The bit receptances of the route of `params.analysis.route`.
    pub receptances: Arc<Receptances>,
    /// How well the finite-mode model matches the continuous string
    /// ([`crate::finite_mode`]).
    pub fit: crate::finite_mode::FiniteModeFit,
}

impl DrillingModel {
    /// Builds the model of a parameter set: modes, bit law and receptances.
    pub fn new(params: &Params) -> Result<Self, ModelError> {
        let bit = BitRock::from_params(params);
        let weight = params.string.total_mass() * params.string.gravity;
        let gains = bit.loop_gains(weight.max(2.0 * bit.wearflat_force() + 1e5));
        if params.analysis.route == Route::Exact && !params.model.regenerative {
            return Err(ReceptanceError::QuasiStatic.into());
        }
        // the exact receptances: the route's boundary, and what the finite-mode model is
        // held against (a set the exact route refuses is an error only on that route)
        let exact = if params.model.regenerative {
            let lumped = Structure::from_params(params, &gains)?;
            match Receptances::exact(params, &lumped, &gains) {
                Ok(r) => Some(r),
                Err(e) if params.analysis.route == Route::Exact => return Err(e.into()),
                Err(_) => None,
            }
        } else {
            None
        };
        let (structure, fit) =
            crate::finite_mode::converged_structure(params, &gains, exact.as_ref())?;
        let receptances = match (params.analysis.route, exact) {
            (Route::Exact, Some(r)) => r,
            _ => Receptances::of_structure(&structure, Route::Modal),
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
            fit,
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
        let order = self.params.analysis.sdm_order;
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
}
