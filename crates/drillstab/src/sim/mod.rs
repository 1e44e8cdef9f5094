//! Nonlinear time-domain simulation of the reduced model (docs/model.md#reduced-equations-of-motion):
//! the same structure, damping and bit–rock law as the linear analysis, with the
//! state-dependent delay solved at every step, loss of contact and stick.
//!
//! The parts: `options` (the checked options and the step), `history` (the delayed state
//! and the delay search), `stepper` (the right-hand side, RK4 and the stick switch),
//! `summary` (the statistics of the analysis window); the bit–rock law itself is
//! [`BitRock::contact_loads`], [`BitRock::sliding_torque`] and [`BitRock::stick_interval`].
//!
//! # Equations
//!
//! With q_s(t) the steady state of docs/model.md#steady-state (U = U0 + V0 t on the hook model's rigid coordinate,
//! constant elastic offsets q̄, p̄) the motion is written q = q_s(t) + y. Because the
//! structure is linear, the full nonlinear equations M q̈ + C q̇ + K q = F_static − Wβ_a − Tβ_t
//! are exactly
//!
//! ```text
//! M ÿ + C ẏ + K y = −(W(t) − W̄) β_a − (T(t) − T̄) β_t
//! ```
//!
//! where W̄, T̄ are the bit loads of the bit law at the steady state, evaluated by the same
//! code the simulation uses, so y ≡ 0 is an exact equilibrium (to round-off). The hook, the
//! constant-velocity top (fixed–free axial modes relative to a top moving at V0 t) and the
//! lumped 2-DOF model all take this form; the static forces only set q̄, p̄.
//!
//! Bit kinematics (constant offsets dropped): U_b = V0 t + ũ, ũ = β_aᵀy; Φ_b = Ωt + φ̃,
//! φ̃ = β_tᵀy; bit speed Φ̇_b = Ω + β_tᵀẏ.
//!
//! # Bit–rock law with switching (docs/model.md#contact-loss-and-stick)
//!
//! * Delay: the latest t' ≤ t with Φ_b(t') = Φ_b(t) − 2π/N (the last time the bit passed
//!   that angle, so back-spin is handled); τ = t − t'. Found by a bracket from a
//!   suffix-minimum stack of the stored angles (O(log n)) and safeguarded Newton on the
//!   cubic-Hermite interpolant of the history.
//! * Depth of cut d = N[U_b(t) − σ(t)], σ(t) = the rock surface under the blade. With
//!   `rock_memory` (default) σ(t) = S(t − τ), S(t) = max(U_b(t), σ(t)): after the bit has
//!   been off bottom, the next blade meets the rock left by the last blade that cut, not the
//!   height at which the bit flew. While the bit stays in contact this is exactly
//!   d = N[U_b(t) − U_b(t − τ)] (set `rock_memory = false` for that literal form always).
//! * d ≤ 0: off bottom, W = T = 0 (no cutting, no wearflat force). For 0 < d < δ_d the
//!   wearflat force rises linearly from 0 to aσℓ (a documented regularisation of the
//!   set-valued W_f ∈ [0, aσℓ]; δ_d = `contact_smoothing`, default 0.1 mm per revolution,
//!   never more than d0/2 so the steady state is untouched).
//! * W = aζε max(d, 0) + W_f; the cutting face carries the normal load whether or not the
//!   bit turns. T = ½a²ε d (forward rotation only) + ½aγμ(Φ̇_b) N_f sgn(Φ̇_b), N_f = W_f (or W
//!   with `friction.acts_on = total-wob`).
//! * Stick (Karnopp-type switch, exact constraint): when the bit speed reaches or crosses
//!   zero at the end of a step and the torque needed to keep the bit at rest lies in
//!   [−½aγμ_s N_f, T_c + ½aγμ_s N_f], the bit is stuck: its velocity is projected to zero
//!   (an inelastic, mass-weighted projection, ẏ ← ẏ − M⁻¹β_t (Φ̇_b)/(β_tᵀM⁻¹β_t)) and the bit
//!   torque is the constraint torque T = β_tᵀM⁻¹F/(β_tᵀM⁻¹β_t) (F = all other forces), so
//!   Φ̈_b = 0 exactly. It slips again when the needed torque leaves the interval.
//!
//! # Integrator and its accuracy
//!
//! Classical fixed-step RK4, global error O(h⁴) on smooth stretches. The step is
//! h = min(T_min/p, 1/ω_stiff, τ0/10, 1/(4 ν_max)) (p = 80 by default) where
//! T_min = 2π/ω_max, ω_max the largest of the modes' natural frequencies and the
//! bit-referred cutting stiffnesses (√(k Σβ_a,i²/M_i)), ω_stiff that of the
//! residual-flexibility coordinates and the contact regularisation (kept stable, not
//! resolved: `options`), and ν_max the largest damping rate C_ii/M_ii; the step is then
//! shortened so that the duration is a whole number of steps. The history is
//! stored at every step (values and derivatives) and interpolated by cubic Hermite
//! polynomials (O(h⁴)), so delayed values are as accurate as the integration. A stick or a
//! slip inside a step is located (Illinois iteration on the switching instant, to 10⁻³ h:
//! `EVENT_TOLERANCE`) and the step finished from there with the new flag; the
//! kinks of the contact law (d = 0, d = δ_d) are not located (a low-order local error at
//! each crossing; `tests/sim_step.rs` measures what it costs the statistics).
//!
//! # Loads at the top ([`TopLoads`])
//!
//! * Top torque (the torque the rotary table applies). Lumped model: T̄ − K_t φ̃ − C_t φ̃̇ (the
//!   spring and dashpot). Continuous models: −G₁J₁ θ_x(0, t) = T̄ + Ω∫c_t dx
//!   − G₁J₁ Σ_k y_k Θ_k'(0) — the exact static value plus the modal sum of the deviations
//!   (Θ_k'(0) by `ModeSet::slope(k, 0.0)`). The modal sum of a strain at the clamped end
//!   converges slowly (terms ∝ 1/k), so the dynamic part is an approximation; on the default
//!   string a static load at the bit reaches the top to 1.5 % with n_t = 4, 0.4 % with
//!   n_t = 60 (tests/sim_top_loads.rs; the same holds for the hook load).
//! * Hook load. Hook model: the constant H = W_s − W0 (W_s = m g). Constant-velocity top:
//!   H = E₁A₁ u_x(0, t) = W_s − W̄ − C_drag V0 + E₁A₁ Σ_j y_j X_j'(0) (C_drag = α_a m for
//!   mass-proportional damping, 0 for modal). Lumped model: not defined (NaN; the lumped model
//!   has no string weight).

mod attractor;
mod history;
mod options;
mod stepper;
mod summary;

use crate::analysis::{DrillingModel, ModelError};
use crate::bit::BitRock;
use crate::linear::Variants;
use crate::modes::{Family, ModeSet, ModesError};
use crate::params::TopBoundary;
use crate::steady::SteadyState;
use crate::structure::{section_props, Structure};
use history::History;
use options::Valid;
use std::f64::consts::PI;
use stepper::{dot, Rhs, Rk4, State};
use summary::{Window, WindowSample};

use attractor::Detector;
pub use attractor::{AttractorKind, AttractorTest};

/// Periods of the lowest natural frequency in the shortest segment of the attractor test
/// ([`AttractorTest`]; a segment runs on from there to the next section crossing).
pub const SEGMENT_PERIODS: f64 = 1.5;

/// Errors of the simulation.
// the variants and their fields are described by their #[error] messages
#[allow(missing_docs)]
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("{name} = {value}: {accepted}")]
    Invalid {
        name: &'static str,
        value: f64,
        accepted: &'static str,
    },
    #[error("{0}")]
    Unsupported(&'static str),
    #[error("the simulation diverged at t = {time} s (non-finite state)")]
    Diverged { time: f64 },
    /// Refused before any work: the run does not fit the memory budget.
    #[error("{0}")]
    OverBudget(#[from] crate::budget::OverBudget),
    /// A sweep stopped by its caller ([`crate::nonlinear::sweep`]'s `done`).
    #[error("stopped by the caller after {runs} runs")]
    Stopped { runs: usize },
}

/// Most steps of one run (about ten minutes of work).
pub const MAX_STEPS: f64 = 2e8;

/// The initial disturbance of the steady state at t = 0 (the history for t < 0 is steady).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Perturbation {
    /// Kick of the bit speed Φ̇_b [rad/s], distributed over the torsional coordinates as
    /// the response to a torque impulse at the bit (ẏ ∝ M⁻¹β_t).
    pub bit_speed: f64,
    /// Kick of the axial bit velocity U̇_b [m/s] (ẏ ∝ M⁻¹β_a).
    pub bit_axial_velocity: f64,
}

/// Options of a simulation run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Simulated time \[s\].
    pub duration: f64,
    /// The initial kick away from the steady state.
    pub perturbation: Perturbation,
    /// Steps per shortest resolved period (≥ 8; default 80: `sim::options`).
    pub points_per_period: f64,
    /// An upper bound on the step \[s\] (None: automatic only).
    pub max_step: Option<f64>,
    /// Number of output rows wanted (the samples are every ⌈steps/rows⌉ steps; 0 = every
    /// step).
    pub output_rows: usize,
    /// Fraction of the run, at its end, over which the summary is taken (0 < f ≤ 1).
    pub analysis_fraction: f64,
    /// δ_d \[m\]: regularisation length of the wearflat contact in the depth of cut.
    pub contact_smoothing: f64,
    /// Rock-surface memory (see the module documentation).
    pub rock_memory: bool,
    /// Told the fraction of the run done, about every 1 % of the steps.
    pub progress: Progress,
    /// Where the run starts (default: the steady state with `perturbation`).
    pub start: Start,
    /// Stop once the attractor is identified ([`AttractorTest`]; `duration` is then the
    /// longest run and the summary is the last segment's); None: run for `duration`.
    pub stop: Option<AttractorTest>,
}

/// Where a run starts.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Start {
    /// The steady state with the kick [`SimOptions::perturbation`] (the history is steady).
    #[default]
    Kick,
    /// A large torsional disturbance: the steady string with the bit brought to rest
    /// (Φ̇_b = 0 by the impulse of [`Perturbation`], −Ω) and held if the torque it needs lies
    /// in the static interval (the history is steady).
    StuckBit,
    /// The end of an earlier run ([`SimResult::end`]), perhaps at another operating point:
    /// the deviations y and the stick flag carry over; the velocities change by the bit
    /// impulses that keep Φ̇_b and U̇_b continuous (ΔΩ = Ω_old − Ω, ΔV0 = V0_old − V0), and
    /// the bit's history is re-referred to the new steady motion so that its absolute
    /// motion U_b, Φ_b is the old one (resampled to the new step by cubic Hermite
    /// interpolation). Only the operating point steps: the top speed and the hook load.
    From(std::sync::Arc<EndState>),
}

impl Start {
    /// `kick`, `stuck-bit` or `from-state` (the JSON value of the run's `start`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Start::Kick => "kick",
            Start::StuckBit => "stuck-bit",
            Start::From(_) => "from-state",
        }
    }
}

/// The state at the end of a run, to continue from ([`Start::From`]); `simulate --out`
/// writes it as `end_state.json` and `simulate --from` reads it back.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndState {
    /// Ω [rad/s] and V0 [m/s] of the run.
    pub rotary_speed: f64,
    /// V0 [m/s].
    pub v0: f64,
    /// Step h \[s\] of the history.
    pub step: f64,
    /// y, ẏ.
    pub y: Vec<f64>,
    /// ẏ.
    pub yd: Vec<f64>,
    /// The bit is held.
    pub stuck: bool,
    /// The last delay τ \[s\].
    pub delay: f64,
    /// The bit history (ũ, ũ̇, φ̃, φ̃̇, S̃, S̃̇) at the last nodes, oldest first; the last at
    /// the end time.
    pub history: Vec<[f64; 6]>,
    /// The finite-mode model the state belongs to (None: a hand-built structure).
    pub model: Option<crate::model::ModelKey>,
}

impl EndState {
    /// Why the state cannot start a run, if it cannot: every number finite, the speed, step
    /// and delay positive, y and ẏ of one length, a history of at least one node.
    pub fn check(&self) -> Result<(), &'static str> {
        let finite = self.y.iter().chain(&self.yd).all(|v| v.is_finite())
            && self.history.iter().flatten().all(|v| v.is_finite())
            && self.v0.is_finite();
        if !finite {
            return Err("the state to continue from has a number that is not finite");
        }
        let positive = [self.rotary_speed, self.step, self.delay];
        if !positive.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err("the state to continue from needs a rotary speed, step and delay > 0");
        }
        if self.y.len() != self.yd.len() || self.history.is_empty() {
            return Err("the state to continue from needs y and yd of one length and a history");
        }
        Ok(())
    }
}

/// A callback told the fraction of a run done, in [0, 1] (none by default). It takes no
/// part in comparisons: two options that differ only in it are equal.
#[derive(Clone, Default)]
pub struct Progress(pub Option<std::sync::Arc<dyn Fn(f64) + Send + Sync>>);

impl Progress {
    /// Reports `fraction` done.
    pub fn report(&self, fraction: f64) {
        if let Some(f) = &self.0 {
            f(fraction);
        }
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Progress(..)"
        } else {
            "Progress(None)"
        })
    }
}

impl PartialEq for Progress {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            duration: 60.0,
            perturbation: Perturbation {
                bit_speed: 0.1,
                bit_axial_velocity: 0.0,
            },
            points_per_period: 80.0,
            max_step: None,
            output_rows: 6000,
            analysis_fraction: 0.5,
            contact_smoothing: 1e-4,
            rock_memory: true,
            progress: Progress::default(),
            start: Start::Kick,
            stop: None,
        }
    }
}

/// One output row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t \[s\]
    pub time: f64,
    /// Φ̇_b [rad/s]
    pub bit_speed: f64,
    /// U̇_b [m/s]
    pub bit_axial_velocity: f64,
    /// d [m per revolution] (negative: off bottom)
    pub depth_of_cut: f64,
    /// W \[N\]
    pub wob_bit: f64,
    /// T [N·m]
    pub torque_on_bit: f64,
    /// τ \[s\]
    pub delay: f64,
    /// ũ = U_b − V0 t − const \[m\]
    pub bit_axial_deviation: f64,
    /// φ̃ = Φ_b − Ωt − const \[rad\]
    pub bit_angle_deviation: f64,
    /// Torque applied at the top [N·m] (NaN when not known: see [`TopLoads`])
    pub top_torque: f64,
    /// Hook load H \[N\] (NaN when not defined: see [`TopLoads`])
    pub hook_load: f64,
    /// Top speed θ̇ = Ω + γᵀẏ [rad/s] with a top drive (NaN for the ideal top, whose
    /// speed is Ω)
    pub top_speed: f64,
    /// The top drive's motor torque T_m [N·m], saturated at ±max_torque (NaN for the
    /// ideal top)
    pub motor_torque: f64,
    /// The bit is stuck: the stick constraint holds its speed at 0.
    pub stuck: bool,
    /// The bit is off bottom (depth of cut ≤ 0).
    pub off_bottom: bool,
}

/// The regime found over the analysis window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// The motion stays at (or returns to) steady drilling.
    Steady,
    /// The bit sticks or spins backwards.
    StickSlip,
    /// The bit leaves the rock.
    BitBounce,
    /// Both: the bit sticks and leaves the rock.
    StickSlipAndBitBounce,
    /// A sustained oscillation with neither stick nor loss of contact.
    Oscillation,
}

impl Regime {
    /// The JSON value: `steady`, `stick-slip`, `bit-bounce`, `stick-slip+bit-bounce`,
    /// `oscillation`.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Steady => "steady",
            Regime::StickSlip => "stick-slip",
            Regime::BitBounce => "bit-bounce",
            Regime::StickSlipAndBitBounce => "stick-slip+bit-bounce",
            Regime::Oscillation => "oscillation",
        }
    }
}

/// Summary over the analysis window (the last `analysis_fraction` of the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Start of the analysis window \[s\].
    pub window_start: f64,
    /// Mean rate of penetration [m/s] over the window.
    pub mean_rop: f64,
    /// (max − min)/(2 mean) of the bit speed over the window.
    pub stick_slip_severity: f64,
    /// (max − min)/(2 mean) of the axial bit velocity over the window.
    pub axial_severity: f64,
    /// Smallest bit speed over the window [rad/s].
    pub min_bit_speed: f64,
    /// Largest bit speed over the window [rad/s].
    pub max_bit_speed: f64,
    /// Mean bit speed over the window [rad/s].
    pub mean_bit_speed: f64,
    /// Fraction of the window with the bit stuck.
    pub stuck_fraction: f64,
    /// Fraction of the window with the bit off bottom (d ≤ 0).
    pub off_bottom_fraction: f64,
    /// Dominant angular frequency of the bit speed [rad/s], from its mean crossings (0 if
    /// fewer than two).
    pub dominant_frequency: f64,
    /// The motion over the window.
    pub regime: Regime,
}

/// What a simulation returns.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// The steady state the run starts from.
    pub steady: SteadyState,
    /// W̄, T̄ of the simulation's bit law at the steady state.
    pub wob_bar: f64,
    /// T̄ [N·m].
    pub torque_bar: f64,
    /// Step h \[s\] and number of steps.
    pub step: f64,
    /// Number of steps.
    pub steps: usize,
    /// The recorded samples (decimated to about `output_rows`).
    pub samples: Vec<Sample>,
    /// The summary over the analysis window.
    pub summary: Summary,
    /// Largest |y|, |ẏ| over the run (deviation from the steady state; diagnostics).
    pub max_deviation: f64,
    /// Largest |ẏ| over the run.
    pub max_velocity_deviation: f64,
    /// With [`SimOptions::stop`]: the attractor identified (None: not within the duration).
    pub attractor: Option<AttractorKind>,
    /// The simulated time \[s\] (the duration, or less when the attractor was identified).
    pub time: f64,
    /// The state at the end, to continue from.
    pub end: EndState,
    /// The top drive of the run (None: the ideal top).
    pub top_drive: Option<crate::boundary::TopDrive>,
    /// Fraction of the recorded samples with the motor torque at its limit (0 without a
    /// top drive).
    pub saturated_fraction: f64,
}

/// Simulates the drilling model at rotary speed Ω [rad/s] and nominal WOB W0 \[N\], with the
/// top torque and hook load of [`TopLoads::from_model`], on the finite-mode model checked at
/// the point ([`DrillingModel::for_point`]); a run continued from the end of another
/// ([`Start::From`]) runs on the model of that run ([`EndState::model`]).
pub fn simulate(
    model: &DrillingModel,
    rotary_speed: f64,
    wob: f64,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    // a run continued from an earlier one runs on the model of its state
    let model = match &options.start {
        Start::From(e) => match e.model {
            Some(key) => model.with_key(key)?,
            None => crate::model::ModelAt::Same(model),
        },
        _ => model.for_point(rotary_speed, wob)?,
    };
    let key = model.key();
    let model = &*model;
    let steady = model.steady(rotary_speed, wob)?;
    let top = TopLoads::from_model(model, &steady).map_err(ModelError::from)?;
    let mut run = simulate_with_top(
        &model.structure,
        &model.bit,
        model.variants,
        &steady,
        options,
        Some(&top),
    )?;
    run.end.model = Some(key);
    Ok(run)
}

/// The hook load of a run (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub enum HookLoad {
    /// Not defined (lumped model, hand-built structures).
    None,
    /// Held constant \[N\] (hook model: H = W_s − W0).
    Constant(f64),
    /// H = base − W̄ + Σ coeff_i y_i (constant-velocity top).
    Modal {
        /// W_s − C_drag V0 \[N\].
        base: f64,
        /// E₁A₁X_i'(0) per coordinate (0 on the torsional ones) [N per unit coordinate].
        coeff: Vec<f64>,
    },
}

/// How the loads at the top follow from the coordinates of a continuous model: top torque
/// = T̄ + `torque_offset` + Σ `torque_coeff`_i y_i; the hook load per [`HookLoad`]. The
/// lumped model's top torque is its spring and dashpot torque whatever this says.
#[derive(Debug, Clone, PartialEq)]
pub struct TopLoads {
    /// Ω∫c_t dx [N·m]: the static drag torque of mass-proportional damping (0 for modal).
    pub torque_offset: f64,
    /// −G₁J₁Θ_k'(0) on the torsional coordinates, 0 on the axial ones (length n_q; empty:
    /// no top torque).
    pub torque_coeff: Vec<f64>,
    /// How the hook load follows.
    pub hook: HookLoad,
}

impl TopLoads {
    /// From the model's parameters: recomputes the mode sets that `Structure` was built on
    /// (the same function, so the same modes in the same order).
    pub fn from_model(model: &DrillingModel, steady: &SteadyState) -> Result<Self, ModesError> {
        let p = &model.params;
        let s = &model.structure;
        let sections = section_props(p);
        let weight = p.string.gravity * s.total_mass;
        if s.top == TopBoundary::Lumped {
            // with a top drive the spring's torque K_t p, p = Σ_i V_{1,i} q_i
            let torque_coeff = match &s.top_drive {
                None => Vec::new(),
                Some(td) => {
                    let k_t = 1.0
                        / sections[..sections.len().saturating_sub(1).max(1)]
                            .iter()
                            .map(|x| x.length / (x.shear_modulus * x.polar_moment))
                            .sum::<f64>();
                    let mut c = vec![0.0; s.n_q()];
                    for i in 0..td.basis.ncols() {
                        c[s.n_axial + i] = -k_t * td.basis[(1, i)];
                    }
                    c
                }
            };
            return Ok(Self {
                torque_offset: 0.0,
                torque_coeff,
                hook: HookLoad::None,
            });
        }
        let first = &sections[0];
        let nq = s.n_q();
        let torsion = ModeSet::compute(&sections, Family::TorsionalFixedFree, s.torsional_modes)?;
        let mut torque_coeff = vec![0.0; nq];
        let gj = first.shear_modulus * first.polar_moment;
        let slopes: Vec<f64> = (0..s.torsional_modes)
            .map(|k| -gj * torsion.slope(k, 0.0))
            .collect();
        match &s.top_drive {
            None => {
                for (k, c) in slopes.iter().enumerate() {
                    torque_coeff[s.n_axial + k] = *c;
                }
            }
            // the string's torque at the top, −GJ Σ ψ_k'(0) p_k, p_k = Σ_i V_{k+1,i} q_i
            Some(td) => {
                for i in 0..td.basis.ncols() {
                    torque_coeff[s.n_axial + i] = (0..slopes.len())
                        .map(|k| slopes[k] * td.basis[(k + 1, i)])
                        .sum();
                }
            }
        }
        let inertia: f64 = sections
            .iter()
            .map(|x| x.density * x.polar_moment * x.length)
            .sum();
        let (torque_offset, axial_drag) = match p.damping.field() {
            None => (0.0, 0.0),
            Some((a, t)) => (
                t.mass_rate * inertia * steady.rotary_speed,
                a.mass_rate * s.total_mass,
            ),
        };
        let hook = match s.top {
            TopBoundary::Hook => HookLoad::Constant(weight - steady.wob),
            _ => {
                let axial = ModeSet::compute(&sections, Family::AxialFixedFree, s.axial_modes)?;
                let ea = first.youngs_modulus * first.area;
                let mut coeff = vec![0.0; nq];
                for (j, c) in coeff.iter_mut().enumerate().take(s.axial_modes) {
                    *c = ea * axial.slope(j, 0.0);
                }
                HookLoad::Modal {
                    base: weight - axial_drag * steady.v0,
                    coeff,
                }
            }
        };
        Ok(Self {
            torque_offset,
            torque_coeff,
            hook,
        })
    }
}

/// Simulates a given structure and bit about a steady state (the general entry point; the
/// structure may be built by hand, e.g. the lumped V6 case). No loads at the top except the
/// lumped model's top torque.
pub fn simulate_structure(
    structure: &Structure,
    bit: &BitRock,
    variants: Variants,
    steady: &SteadyState,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    simulate_with_top(structure, bit, variants, steady, options, None)
}

/// [`simulate_structure`] with the loads at the top computed as `top` says: checks the
/// options, sets up the right-hand side and the step, starts from the kicked steady state
/// with a steady history, then takes the steps (RK4, stick switch, history node), records
/// every `stride`-th and accumulates the summary window.
pub fn simulate_with_top(
    structure: &Structure,
    bit: &BitRock,
    variants: Variants,
    steady: &SteadyState,
    options: &SimOptions,
    top: Option<&TopLoads>,
) -> Result<SimResult, SimError> {
    let o = Valid::new(options)?;
    if !variants.regenerative {
        return Err(SimError::Unsupported(
            "model.regenerative = false (quasi-static depth of cut) is a linear-analysis \
             variant only; the simulation always uses the regenerative depth of cut",
        ));
    }
    let drag_torque = top.map_or(0.0, |t| t.torque_offset);
    let rhs = Rhs::new(structure, bit, variants, steady, &o, drag_torque)?;
    let plan = o.plan(&rhs, steady)?;
    let mut rk = Rk4::new(structure.n_q());
    let (mut hist, mut s) = start(&rhs, &plan, options, &mut rk.acc)?;
    let mut samples = Vec::with_capacity(plan.steps / plan.stride + 2);
    let mut window = Window::new(plan.window_start, plan.h);
    let mut detector = options.stop.map(|test| {
        let segment = test.segment_length(structure);
        Detector::new(test, segment, plan.h, rhs.omega, rhs.v0)
    });
    let (mut max_dev, mut max_vel): (f64, f64) = (0.0, 0.0);
    samples.push(record(&rhs, top, 0.0, &s));
    // the node at t = 0 (the kick is a velocity jump; positions are continuous)
    hist.push(rhs.node(&s.y, &s.yd, &s.e));
    let report_every = (plan.steps / 100).max(1);
    let (mut attractor, mut steps) = (None, plan.steps);
    for n in 0..plan.steps {
        if n % report_every == 0 {
            options.progress.report(n as f64 / plan.steps as f64);
        }
        let t_new = advance(&rhs, &mut hist, &mut rk, n, plan.h, &mut s)?;
        // (a NaN stops the run in `advance`, so the comparisons see none)
        for (y, yd) in s.y.iter().zip(&s.yd) {
            if y.abs() > max_dev {
                max_dev = y.abs();
            }
            if yd.abs() > max_vel {
                max_vel = yd.abs();
            }
        }
        let sample = window_sample(&rhs, t_new, &s);
        window.push(&sample);
        attractor = detector.as_mut().and_then(|d| d.push(&sample));
        if (n + 1) % plan.stride == 0 || n + 1 == plan.steps || attractor.is_some() {
            samples.push(record(&rhs, top, t_new, &s));
        }
        if attractor.is_some() {
            steps = n + 1;
            break;
        }
    }
    let summary = match detector.and_then(|d| d.last) {
        Some(segment) => segment,
        None => window.finish(rhs.v0),
    };
    let keep = hist.nodes().len().saturating_sub(plan.keep);
    let saturated_fraction = match &rhs.motor {
        Some(m) => {
            let at = samples
                .iter()
                .filter(|x| x.motor_torque.abs() >= m.max_torque)
                .count();
            at as f64 / samples.len().max(1) as f64
        }
        None => 0.0,
    };
    Ok(SimResult {
        top_drive: structure.top_drive.as_ref().map(|t| t.drive),
        saturated_fraction,
        steady: *steady,
        wob_bar: rhs.w_bar,
        torque_bar: rhs.t_bar,
        step: plan.h,
        steps,
        samples,
        summary,
        max_deviation: max_dev,
        max_velocity_deviation: max_vel,
        attractor,
        time: steps as f64 * plan.h,
        end: EndState {
            rotary_speed: rhs.omega,
            v0: rhs.v0,
            step: plan.h,
            stuck: s.stuck,
            delay: s.tau,
            history: hist.nodes()[keep..].to_vec(),
            y: s.y,
            yd: s.yd,
            model: None,
        },
    })
}

/// The history and the state at t = 0 for [`SimOptions::start`]: the steady history with
/// the kick or the stuck bit, or the continued history and state of an earlier run (its
/// history back to max(4τ0, its span), at most the nodes kept).
fn start(
    rhs: &Rhs,
    plan: &options::Plan,
    options: &SimOptions,
    acc: &mut [f64],
) -> Result<(History, State), SimError> {
    let steady = || History::steady(plan.h, rhs.omega, plan.pre, plan.keep, plan.steps);
    Ok(match &options.start {
        Start::Kick => {
            let hist = steady();
            let s = State::kicked(rhs, &hist, &options.perturbation, acc);
            (hist, s)
        }
        Start::StuckBit => {
            let hist = steady();
            let s = State::stuck_bit(rhs, &hist, acc);
            (hist, s)
        }
        Start::From(end) => {
            end.check().map_err(SimError::Unsupported)?;
            if end.y.len() != rhs.s.n_q() || end.yd.len() != rhs.s.n_q() {
                return Err(SimError::Unsupported(
                    "the end state to continue from is of another structure (another mode count)",
                ));
            }
            let span = end.history.len().saturating_sub(1) as f64 * end.step;
            let pre = plan.pre.max((span / plan.h).ceil() as usize).min(plan.keep);
            let hist = History::continued(
                plan.h,
                rhs.omega,
                (pre, plan.keep, plan.steps),
                (&end.history, end.step),
                (end.v0 - rhs.v0, end.rotary_speed - rhs.omega),
            );
            let s = State::continued(rhs, &hist, end, acc);
            (hist, s)
        }
    })
}

/// Step n: t_n = n h → t_{n+1} = (n + 1) h by RK4 with the stick flag held and a switch
/// inside the step located ([`Rk4::step_located`]), then the stick switch at t_{n+1}, the divergence check (a non-finite y, ẏ or τ) and the
/// history node; returns t_{n+1}.
fn advance(
    rhs: &Rhs,
    hist: &mut History,
    rk: &mut Rk4,
    n: usize,
    h: f64,
    s: &mut State,
) -> Result<f64, SimError> {
    let t = n as f64 * h;
    // anti-windup: the integral stops over a step that starts with the motor saturated
    let frozen = rhs
        .motor
        .as_ref()
        .filter(|m| m.saturated(&s.y, &s.yd))
        .map(|m| m.top(&s.y, &s.yd).0);
    let speed_prev = rk.step_located(rhs, hist, t, h, s);
    if let (Some(m), Some(before)) = (&rhs.motor, frozen) {
        m.windup
            .set(m.windup.get() + (m.top(&s.y, &s.yd).0 - before));
    }
    let t_new = (n + 1) as f64 * h;
    rk.switch_stick(rhs, hist, t_new, speed_prev, s);
    if !(s.y.iter().chain(&s.yd).all(|v| v.is_finite()) && s.e.tau.is_finite()) {
        return Err(SimError::Diverged { time: t_new });
    }
    hist.push(rhs.node(&s.y, &s.yd, &s.e));
    Ok(t_new)
}

/// What the summary window takes of the state at t: Φ̇_b = Ω + β_tᵀẏ, U̇_b = V0 + β_aᵀẏ,
/// ũ = β_aᵀy, stuck, off bottom (d ≤ 0).
fn window_sample(rhs: &Rhs, t: f64, s: &State) -> WindowSample {
    let [u, ud, _, pd] = rhs.bit_state(&s.y, &s.yd);
    WindowSample {
        time: t,
        bit_speed: rhs.omega + pd,
        bit_axial_velocity: rhs.v0 + ud,
        bit_axial_deviation: u,
        stuck: s.stuck,
        off_bottom: s.e.depth <= 0.0,
    }
}

/// One output row at t: the bit kinematics (Φ̇_b = Ω + β_tᵀẏ, U̇_b = V0 + β_aᵀẏ, ũ = β_aᵀy,
/// φ̃ = β_tᵀy), the bit loads of the last evaluation, and the loads at the top
/// (module documentation): top torque T̄ − K_t φ̃_t − C_t φ̃̇_t (lumped; coordinate n_a) or
/// T̄ + offset + Σ c_i y_i; hook load H constant or base − W̄ + Σ c_i y_i; NaN where not
/// defined.
fn record(rhs: &Rhs, top: Option<&TopLoads>, t: f64, s: &State) -> Sample {
    let (st, y, yd, e) = (rhs.s, &s.y, &s.yd, &s.e);
    let [u, ud, p, pd] = rhs.bit_state(y, yd);
    let lumped = st.top == TopBoundary::Lumped && st.top_drive.is_none();
    let top_torque = if lumped {
        let j = st.n_axial;
        rhs.t_bar - st.stiffness[j] * y[j] - st.damping[(j, j)] * yd[j]
    } else {
        match top {
            Some(tl) if tl.torque_coeff.len() == y.len() => {
                rhs.t_bar + tl.torque_offset + dot(&tl.torque_coeff, y)
            }
            _ => f64::NAN,
        }
    };
    let hook_load = match top.map(|tl| &tl.hook) {
        Some(HookLoad::Constant(h)) if !lumped => *h,
        Some(HookLoad::Modal { base, coeff }) if !lumped && coeff.len() == y.len() => {
            base - rhs.w_bar + dot(coeff, y)
        }
        _ => f64::NAN,
    };
    let (top_speed, motor_torque) = match &rhs.motor {
        Some(m) => (rhs.omega + m.top(y, yd).1, m.torques(y, yd).1),
        None => (f64::NAN, f64::NAN),
    };
    Sample {
        top_speed,
        motor_torque,
        time: t,
        bit_speed: rhs.omega + pd,
        bit_axial_velocity: rhs.v0 + ud,
        depth_of_cut: e.depth,
        wob_bit: e.wob,
        torque_on_bit: e.torque,
        delay: e.tau,
        bit_axial_deviation: u,
        bit_angle_deviation: p,
        top_torque,
        hook_load,
        stuck: s.stuck,
        off_bottom: e.depth <= 0.0,
    }
}

/// Growth rate and angular frequency of a decaying or growing oscillation x(t), measured
/// from its envelope: the local maxima of |x| (refined by a parabola through the three
/// samples around each) in [t_from, t_to], a least-squares line through ln|peak| vs time
/// (slope = growth rate [1/s]), and the frequency π/(mean spacing of the |x| peaks) (the
/// peaks of |x| come every half period). Needs at least four peaks.
pub fn envelope_growth(times: &[f64], x: &[f64], t_from: f64, t_to: f64) -> Option<(f64, f64)> {
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        let t = times[i];
        if t < t_from || t > t_to {
            continue;
        }
        let (a, b, c) = (x[i - 1].abs(), x[i].abs(), x[i + 1].abs());
        if b > a && b >= c {
            // parabola through the three (uniform spacing assumed locally)
            let dt = 0.5 * (times[i + 1] - times[i - 1]);
            let den = a - 2.0 * b + c;
            let (off, peak) = if den < 0.0 {
                let off = 0.5 * (a - c) / den;
                (off, b - 0.25 * (a - c) * off)
            } else {
                (0.0, b)
            };
            // skip the cusps of |x| at zero crossings (minima, never maxima) and noise
            if peak > 0.0 {
                peaks.push((t + off * dt, peak.ln()));
            }
        }
    }
    if peaks.len() < 4 {
        return None;
    }
    let n = peaks.len() as f64;
    let mt = peaks.iter().map(|p| p.0).sum::<f64>() / n;
    let ml = peaks.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.1 - ml)).sum();
    let sxx: f64 = peaks.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let growth = sxy / sxx;
    let spacing = (peaks[peaks.len() - 1].0 - peaks[0].0) / (n - 1.0);
    Some((growth, PI / spacing))
}
