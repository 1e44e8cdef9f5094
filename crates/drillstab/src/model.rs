//! The drilling model: one parameter set made ready for any operating point — the
//! structure (modes or coordinates of the string), the bit–rock law, the bit receptances of
//! the chosen route — and the nouns of its answers ([`PointVerdict`], [`Mechanism`],
//! [`Motion`], [`ModelError`]). The stability queries on it ([`DrillingModel::point`],
//! W0_max, the threshold, charts) live in [`crate::analysis`]; the time simulation in
//! [`crate::sim`]. This module sits below both.

use crate::bit::BitRock;
use crate::boundary::TorsionalTop;
use crate::dde::{DdeError, Method, StepChoice};
use crate::linear::{linearize, Linearization, Variants};
use crate::modes::ModesError;
use crate::params::Params;
use crate::params::{Route, TopBoundary};
use crate::receptance::{self, BitReceptance, Coordinates, ReceptanceError};
use crate::steady::{steady_state, OperatingPointError, SteadyState};
use crate::structure::{section_props, Structure};
use faer::{c64, Mat};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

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
            torsional: receptance::exact_with_top(
                &sections,
                Family::TorsionalFixedFree,
                damping(false),
                &|w| gains.torsional_band_gain(w),
                TorsionalTop::of(&p.top_drive, &sections)?.impedance(),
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
    #[error("{0}")]
    /// A model this analysis does not handle (the message says what to change).
    Unsupported(String),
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
    /// How well the finite-mode model matches the continuous string at `fit_wob`
    /// ([`crate::finite_mode`]).
    pub fit: crate::finite_mode::FiniteModeFit,
    /// The WOB \[N\] whose cutting term the torsional fit holds (the wearflat load for
    /// [`DrillingModel::new`]; see [`DrillingModel::for_wob`]).
    pub fit_wob: f64,
    /// The exact receptances the finite-mode model is held against (None: the exact route
    /// refuses the set, or the model is quasi-static).
    exact: Option<Arc<Receptances>>,
    /// The step b of `fit_wob` ([`crate::finite_mode::FIT_WOB_STEPS`]).
    fit_step: u32,
    /// The models converged at higher WOB steps, built on first use (None: this one fits).
    refined: Arc<Mutex<BTreeMap<u32, Option<Arc<DrillingModel>>>>>,
    /// The models of [`DrillingModel::with_key`], built on first use.
    by_key: Arc<Mutex<BTreeMap<ModelKey, Arc<DrillingModel>>>>,
    /// [`DrillingModel::with_more_modes`], built on first use (outer None: not yet).
    more_modes: Arc<Mutex<Option<Option<Arc<DrillingModel>>>>>,
}

/// The loop gains that decide the band of the exact route and of the finite-mode model: the
/// cutting term at the WOB ceiling max(W_s, 2 W_f + 100 kN) (the string's weight W_s).
pub fn band_gains(p: &Params, bit: &BitRock) -> receptance::LoopGains {
    let weight = p.string.total_mass() * p.string.gravity;
    bit.loop_gains(weight.max(2.0 * bit.wearflat_force() + 1e5))
}

/// Which finite-mode model of a parameter set a model is: its WOB step and elastic mode
/// counts [axial, torsional] (what a state of a simulation belongs to).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(deny_unknown_fields)]
pub struct ModelKey {
    /// The step b of the WOB its torsional fit holds ([`crate::finite_mode::FIT_WOB_STEPS`]).
    pub fit_step: u32,
    /// Elastic modes [axial, torsional].
    pub modes: [usize; 2],
}

/// A drilling model for one WOB: the model itself or one converged at a higher WOB
/// ([`DrillingModel::for_wob`]).
#[derive(Debug, Clone)]
pub enum ModelAt<'a> {
    /// The model asked: its finite-mode model holds at the WOB.
    Same(&'a DrillingModel),
    /// A model with more torsional modes.
    Refined(Arc<DrillingModel>),
}

impl std::ops::Deref for ModelAt<'_> {
    type Target = DrillingModel;
    fn deref(&self) -> &DrillingModel {
        match self {
            ModelAt::Same(m) => m,
            ModelAt::Refined(m) => m,
        }
    }
}

impl DrillingModel {
    /// Builds the model of a parameter set: modes, bit law and receptances.
    pub fn new(params: &Params) -> Result<Self, ModelError> {
        let bit = BitRock::from_params(params);
        let gains = band_gains(params, &bit);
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
        let fit_gains = receptance::LoopGains {
            torsional: 0.0,
            ..gains
        };
        let exact = exact.map(Arc::new);
        let (structure, fit) = crate::finite_mode::converged_structure(
            params,
            &gains,
            &fit_gains,
            exact.as_deref(),
            [1, 1],
        )?;
        let receptances = match (params.analysis.route, &exact) {
            (Route::Exact, Some(r)) => r.clone(),
            _ => Arc::new(Receptances::of_structure(&structure, Route::Modal)),
        };
        Ok(Self {
            params: params.clone(),
            structure,
            variants: Variants {
                state_dependent_delay: params.model.state_dependent_delay,
                velocity_weakening: params.model.velocity_weakening,
                regenerative: params.model.regenerative,
            },
            receptances,
            fit,
            fit_wob: bit.wearflat_force(),
            bit,
            exact,
            fit_step: 0,
            refined: Arc::default(),
            by_key: Arc::default(),
            more_modes: Arc::default(),
        })
    }

    /// Which finite-mode model this is ([`ModelKey`]).
    pub fn key(&self) -> ModelKey {
        ModelKey {
            fit_step: self.fit_step,
            modes: [self.structure.axial_modes, self.structure.torsional_modes],
        }
    }

    /// The model of the same parameter set with key `key`: this one, or the finite-mode model
    /// with those mode counts and that WOB step (a pure function of the key, so that a run
    /// continued from a state runs on the model the state was made on).
    pub fn with_key(&self, key: ModelKey) -> Result<ModelAt<'_>, ModelError> {
        if key == self.key() {
            return Ok(ModelAt::Same(self));
        }
        // a key read from a file: within what `for_point` can build (else this model, whose
        // other coordinates the simulation then refuses)
        let max = crate::finite_mode::MAX_AUTO_MODES;
        if key.fit_step > crate::finite_mode::FIT_WOB_STEPS || key.modes.iter().any(|&n| n > max) {
            return Ok(ModelAt::Same(self));
        }
        let mut cache = self.by_key.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = cache.get(&key) {
            return Ok(ModelAt::Refined(m.clone()));
        }
        let steps = f64::from(crate::finite_mode::FIT_WOB_STEPS);
        let weight = self.params.string.gravity * self.structure.total_mass;
        let wf = self.bit.wearflat_force();
        let fit_wob = wf + f64::from(key.fit_step) / steps * (weight - wf).max(0.0);
        let mut m = self.with_structure(key.modes, &self.fit_gains(fit_wob))?;
        m.fit_wob = fit_wob;
        m.fit_step = key.fit_step;
        let m = Arc::new(m);
        cache.insert(key, m.clone());
        Ok(ModelAt::Refined(m))
    }

    /// The step b of the WOB W0 ([`crate::finite_mode::FIT_WOB_STEPS`]): the smallest with
    /// W_f + b (W_s − W_f)/steps ≥ W0. None where the fit does not depend on the WOB (no exact
    /// receptances, a lumped or weightless string, fixed torsional counts).
    fn fit_step_of(&self, wob: f64) -> Option<(u32, f64)> {
        use crate::finite_mode::FIT_WOB_STEPS;
        let weight = self.params.string.gravity * self.structure.total_mass;
        let wf = self.bit.wearflat_force();
        let fixed = self.params.model.torsional_modes != crate::params::ModeCount::Auto;
        if self.exact.is_none() || self.structure.top == TopBoundary::Lumped || fixed {
            return None;
        }
        if !(weight > wf && wob.is_finite()) {
            return None;
        }
        let steps = f64::from(FIT_WOB_STEPS);
        let b = (steps * (wob - wf) / (weight - wf))
            .ceil()
            .clamp(0.0, steps);
        Some((b as u32, wf + b / steps * (weight - wf)))
    }

    /// The loop gains the fit is held to at WOB W: the band's, with the cutting term of W in
    /// torsion (0 at the wearflat load: [`crate::finite_mode::torsional_fit_gain`]).
    fn fit_gains(&self, wob: f64) -> receptance::LoopGains {
        let torsional = if wob > self.bit.wearflat_force() {
            self.bit.loop_gains(wob).torsional
        } else {
            0.0
        };
        receptance::LoopGains {
            torsional,
            ..band_gains(&self.params, &self.bit)
        }
    }

    /// The model to answer at nominal WOB W0 \[N\]: this one where its torsional fit holds at
    /// the cutting term of W0 (module `finite_mode`), else one whose torsional family is
    /// converged at the next WOB step above W0 (built once per step and kept). Every
    /// verdict of the finite-mode model ([`DrillingModel::point`], `stability`,
    /// `sdm_spectrum`, `exact_point`'s check, the simulation) goes through it.
    pub fn for_wob(&self, wob: f64) -> Result<ModelAt<'_>, ModelError> {
        let Some((step, fit_wob)) = self.fit_step_of(wob) else {
            return Ok(ModelAt::Same(self));
        };
        if step <= self.fit_step {
            return Ok(ModelAt::Same(self));
        }
        let mut cache = self.refined.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(entry) = cache.get(&step) {
            return Ok(entry.clone().map_or(ModelAt::Same(self), ModelAt::Refined));
        }
        let entry = self.refined_at(step, fit_wob)?.map(Arc::new);
        cache.insert(step, entry.clone());
        Ok(entry.map_or(ModelAt::Same(self), ModelAt::Refined))
    }

    /// The model converged at WOB step `step` (None: this one already fits there).
    fn refined_at(&self, step: u32, fit_wob: f64) -> Result<Option<Self>, ModelError> {
        let Some(exact) = self.exact.as_deref() else {
            return Ok(None);
        };
        let fit_gains = self.fit_gains(fit_wob);
        let here = crate::finite_mode::fit_of(&self.structure, exact, &fit_gains);
        if here.torsional.is_some_and(|m| m <= 1.0) {
            return Ok(None);
        }
        let counts = [self.structure.axial_modes, self.structure.torsional_modes];
        let mut m = self.with_structure(counts, &fit_gains)?;
        m.fit_wob = fit_wob;
        m.fit_step = step;
        Ok(Some(m))
    }

    /// This model with its `"auto"` mode counts at least `min` = [axial, torsional], the
    /// fit converged against the loop gains `fit_gains` (None: no exact receptances).
    fn with_structure(
        &self,
        min: [usize; 2],
        fit_gains: &receptance::LoopGains,
    ) -> Result<Self, ModelError> {
        let (structure, fit) = crate::finite_mode::converged_structure(
            &self.params,
            &band_gains(&self.params, &self.bit),
            fit_gains,
            self.exact.as_deref(),
            min,
        )?;
        let receptances = match self.route() {
            Route::Exact => self.receptances.clone(),
            Route::Modal => Arc::new(Receptances::of_structure(&structure, Route::Modal)),
        };
        Ok(Self {
            params: self.params.clone(),
            structure,
            bit: self.bit.clone(),
            variants: self.variants,
            receptances,
            fit,
            fit_wob: self.fit_wob,
            exact: self.exact.clone(),
            fit_step: self.fit_step,
            refined: Arc::default(),
            by_key: Arc::default(),
            more_modes: Arc::default(),
        })
    }

    /// This model with more coordinates: each `"auto"` family grown by half (at most
    /// [`crate::finite_mode::MAX_AUTO_MODES`]), the fit held at `fit_wob`. None when no
    /// family can grow.
    pub fn with_more_modes(&self) -> Result<Option<Self>, ModelError> {
        Ok(self.more_modes()?.map(|m| (*m).clone()))
    }

    /// [`DrillingModel::with_more_modes`], built once per model and shared (the points of a
    /// chart or a paper that grow the same model reuse it).
    pub fn more_modes(&self) -> Result<Option<Arc<Self>>, ModelError> {
        let mut cache = self.more_modes.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(entry) = cache.as_ref() {
            return Ok(entry.clone());
        }
        let entry = self.build_more_modes()?.map(Arc::new);
        *cache = Some(entry.clone());
        Ok(entry)
    }

    /// The model of [`DrillingModel::with_more_modes`], built.
    fn build_more_modes(&self) -> Result<Option<Self>, ModelError> {
        use crate::finite_mode::MAX_AUTO_MODES;
        use crate::params::ModeCount;
        let grow = |n: usize, count: ModeCount| match count {
            ModeCount::Auto => (n + n.div_ceil(2)).min(MAX_AUTO_MODES),
            _ => n,
        };
        let s = &self.structure;
        let min = [
            grow(s.axial_modes, self.params.model.axial_modes),
            grow(s.torsional_modes, self.params.model.torsional_modes),
        ];
        if self.exact.is_none() || min == [s.axial_modes, s.torsional_modes] {
            return Ok(None);
        }
        Ok(Some(
            self.with_structure(min, &self.fit_gains(self.fit_wob))?,
        ))
    }

    /// The route of the stability boundary.
    pub fn route(&self) -> Route {
        self.receptances.route
    }

    /// Steady state at rotary speed Ω [rad/s] and nominal WOB W0 \[N\] (docs/model.md#steady-state).
    /// With a hook or constant-velocity top, W0 above the string weight m·g (a negative
    /// hook load) is refused; with a top drive, a steady torque above its
    /// `top_drive.max_torque` (a stalled top drive: [`crate::steady::check_top_drive_torque`]).
    pub fn steady(&self, rotary_speed: f64, wob: f64) -> Result<SteadyState, ModelError> {
        let weight = self.params.string.gravity * self.structure.total_mass;
        if self.structure.top != crate::params::TopBoundary::Lumped && weight > 0.0 && wob > weight
        {
            return Err(OperatingPointError::AboveWeight { wob, weight }.into());
        }
        let steady = steady_state(&self.bit, self.structure.rigid_body_drag, rotary_speed, wob)?;
        if let Some(td) = &self.structure.top_drive {
            let alpha = self
                .params
                .damping
                .field()
                .map_or(0.0, |(_, t)| t.mass_rate);
            let drag = alpha * td.string_inertia * rotary_speed;
            crate::steady::check_top_drive_torque(&steady, drag, td.drive.max_torque)?;
        }
        Ok(steady)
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
