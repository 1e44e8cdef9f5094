//! Nonlinear time-domain simulation of the reduced model (docs/model.md#reduced-equations-of-motion):
//! the same structure, damping and bit–rock law as the linear analysis, with the
//! state-dependent delay solved at every step, loss of contact and stick.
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
//! h = min(T_min/40, τ0/10, 1/(4 ν_max)) where T_min = 2π/ω_max and ω_max is the largest of
//! the retained natural frequencies, of the bit-referred cutting and contact-regularisation
//! stiffnesses (√(k Σβ_a,i²/M_i)), and ν_max the largest damping rate C_ii/M_ii; the
//! step is then shortened so that the duration is a whole number of steps. The history is
//! stored at every step (values and derivatives) and interpolated by cubic Hermite
//! polynomials (O(h⁴)), so delayed values are as accurate as the integration. At switching
//! instants (contact, stick) the local error drops to O(h) (events are not located).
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

use crate::analysis::{DrillingModel, ModelError};
use crate::bit::BitRock;
use crate::linear::Variants;
use crate::modes::{Family, ModeSet, ModesError};
use crate::params::{FrictionActsOn, TopBoundary};
use crate::steady::SteadyState;
use crate::structure::{section_props, Structure};
use std::f64::consts::PI;

/// Errors of the simulation.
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
}

/// Most steps of one run (about ten minutes of work).
pub const MAX_STEPS: f64 = 2e8;

/// The sizes of a run with automatic step `h_auto`, checked before anything is allocated:
/// (steps, history nodes before t = 0, history nodes kept). The step is the duration over
/// the steps, so a duration shorter than one automatic step shrinks it and lengthens the
/// delay history (4τ0/h nodes) in proportion; every size is computed in `f64` and must fit
/// [`MAX_STEPS`] and the memory budget.
fn run_sizes(o: &SimOptions, h_auto: f64, tau0: f64) -> Result<(usize, usize, usize), SimError> {
    let steps = (o.duration / h_auto).ceil().max(1.0);
    if steps.is_nan() || steps > MAX_STEPS {
        return Err(SimError::Invalid {
            name: "duration",
            value: o.duration,
            accepted: "needs more than 2e8 steps at the step the model requires; shorten it",
        });
    }
    let h = o.duration / steps;
    let pre = (4.0 * tau0 / h).ceil() + 2.0;
    let keep = (30.0f64.max(200.0 * tau0) / h).ceil() + pre;
    let nodes = (2.0 * keep).min(steps + pre + 1.0);
    let rows = if o.output_rows == 0 {
        steps
    } else {
        (o.output_rows as f64).min(steps)
    } + 2.0;
    // a node is 6 values plus its stack entry, doubled for the reallocation; a row a Sample
    let bytes = nodes * 2.0 * (6.0 * 8.0 + 16.0) + rows * std::mem::size_of::<Sample>() as f64;
    crate::budget::check(
        bytes,
        || {
            format!(
                "a run of {steps:.0} steps of h = {h:.3e} s with a delay history of \
                 {nodes:.3e} nodes"
            )
        },
        || {
            if o.duration < h_auto {
                format!(
                    "the duration {:e} s is shorter than one step of the model ({h_auto:.3e} \
                     s) and shrinks the step with it; give --duration of at least {h_auto:.3e} s",
                    o.duration
                )
            } else {
                "give a larger --max-step, fewer --rows or a shorter --duration".to_string()
            }
        },
    )?;
    Ok((steps as usize, pre as usize, keep as usize))
}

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
    pub perturbation: Perturbation,
    /// Steps per shortest period (≥ 8; default 40).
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
            points_per_period: 40.0,
            max_step: None,
            output_rows: 6000,
            analysis_fraction: 0.5,
            contact_smoothing: 1e-4,
            rock_memory: true,
            progress: Progress::default(),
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
    pub stuck: bool,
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
    StickSlipAndBitBounce,
    /// A sustained oscillation with neither stick nor loss of contact.
    Oscillation,
}

impl Regime {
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
    pub min_bit_speed: f64,
    pub max_bit_speed: f64,
    pub mean_bit_speed: f64,
    /// Fraction of the window with the bit stuck.
    pub stuck_fraction: f64,
    /// Fraction of the window with the bit off bottom (d ≤ 0).
    pub off_bottom_fraction: f64,
    /// Dominant angular frequency of the bit speed [rad/s], from its mean crossings (0 if
    /// fewer than two).
    pub dominant_frequency: f64,
    pub regime: Regime,
}

/// What a simulation returns.
#[derive(Debug, Clone)]
pub struct SimResult {
    pub steady: SteadyState,
    /// W̄, T̄ of the simulation's bit law at the steady state.
    pub wob_bar: f64,
    pub torque_bar: f64,
    /// Step h \[s\] and number of steps.
    pub step: f64,
    pub steps: usize,
    pub samples: Vec<Sample>,
    pub summary: Summary,
    /// Largest |y|, |ẏ| over the run (deviation from the steady state; diagnostics).
    pub max_deviation: f64,
    pub max_velocity_deviation: f64,
}

/// Simulates the drilling model at rotary speed Ω [rad/s] and nominal WOB W0 \[N\], with the
/// top torque and hook load of [`TopLoads::from_model`].
pub fn simulate(
    model: &DrillingModel,
    rotary_speed: f64,
    wob: f64,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    let steady = model.steady(rotary_speed, wob)?;
    let top = TopLoads::from_model(model, &steady).map_err(ModelError::from)?;
    simulate_with_top(
        &model.structure,
        &model.bit,
        model.variants,
        &steady,
        options,
        Some(&top),
    )
}

/// The hook load of a run (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub enum HookLoad {
    /// Not defined (lumped model, hand-built structures).
    None,
    /// Held constant \[N\] (hook model: H = W_s − W0).
    Constant(f64),
    /// H = base − W̄ + Σ coeff_i y_i (constant-velocity top).
    Modal { base: f64, coeff: Vec<f64> },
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
            return Ok(Self {
                torque_offset: 0.0,
                torque_coeff: Vec::new(),
                hook: HookLoad::None,
            });
        }
        let first = &sections[0];
        let nq = s.n_q();
        let torsion = ModeSet::compute(&sections, Family::TorsionalFixedFree, s.torsional_modes)?;
        let mut torque_coeff = vec![0.0; nq];
        let gj = first.shear_modulus * first.polar_moment;
        for k in 0..s.torsional_modes {
            torque_coeff[s.n_axial + k] = -gj * torsion.slope(k, 0.0);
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

/// History of the bit at the step nodes t_i = (i − i0) h, with the suffix-minimum stack
/// of the absolute bit angle.
struct History {
    h: f64,
    /// global index of the first stored node
    base: usize,
    /// global index of the node at t = 0
    i0: usize,
    /// per node: ũ, ũ̇, φ̃, φ̃̇, S̃, S̃̇
    nodes: Vec<[f64; 6]>,
    /// (global index, Φ_abs) with Φ_abs strictly increasing: node j is in the stack iff
    /// Φ_j < Φ_m for every later stored m
    stack: Vec<(usize, f64)>,
    omega: f64,
    keep: usize,
}

/// The current (unstored) point of a stage: time and the node values.
#[derive(Clone, Copy)]
struct Point {
    t: f64,
    v: [f64; 6],
}

fn hermite(t0: f64, h: f64, a: &[f64; 6], b: &[f64; 6], t: f64, k: usize) -> (f64, f64) {
    // value index k (0: ũ, 2: φ̃, 4: S̃) with derivative in k + 1
    let s = (t - t0) / h;
    let (y0, d0, y1, d1) = (a[k], a[k + 1] * h, b[k], b[k + 1] * h);
    let s2 = s * s;
    let s3 = s2 * s;
    let v = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * d0
        + (-2.0 * s3 + 3.0 * s2) * y1
        + (s3 - s2) * d1;
    let dv = ((6.0 * s2 - 6.0 * s) * y0
        + (3.0 * s2 - 4.0 * s + 1.0) * d0
        + (-6.0 * s2 + 6.0 * s) * y1
        + (3.0 * s2 - 2.0 * s) * d1)
        / h;
    (v, dv)
}

impl History {
    fn time(&self, i: usize) -> f64 {
        (i as f64 - self.i0 as f64) * self.h
    }

    fn last(&self) -> usize {
        self.base + self.nodes.len() - 1
    }

    fn node(&self, i: usize) -> &[f64; 6] {
        &self.nodes[i - self.base]
    }

    fn phi_abs(&self, i: usize) -> f64 {
        self.omega * self.time(i) + self.node(i)[2]
    }

    fn push(&mut self, v: [f64; 6]) {
        self.nodes.push(v);
        let i = self.last();
        let p = self.phi_abs(i);
        while let Some(&(_, q)) = self.stack.last() {
            if q >= p {
                self.stack.pop();
            } else {
                break;
            }
        }
        self.stack.push((i, p));
        if self.nodes.len() > 2 * self.keep {
            let drop = self.nodes.len() - self.keep;
            self.nodes.drain(..drop);
            self.base += drop;
            let cut = self.stack.partition_point(|&(j, _)| j < self.base);
            self.stack.drain(..cut);
        }
    }

    /// Interpolated (value, derivative) of channel k at time t (≤ the current point's).
    fn eval(&self, cur: &Point, t: f64, k: usize) -> (f64, f64) {
        let last = self.last();
        let t_last = self.time(last);
        if t >= t_last {
            let span = cur.t - t_last;
            if span <= 0.0 {
                let n = self.node(last);
                return (n[k], n[k + 1]);
            }
            return hermite(t_last, span, self.node(last), &cur.v, t, k);
        }
        let rel = (t / self.h + self.i0 as f64).floor();
        let j = if rel < self.base as f64 {
            self.base
        } else {
            (rel as usize).min(last - 1)
        };
        if j + 1 > last {
            let n = self.node(last);
            return (n[k], n[k + 1]);
        }
        hermite(self.time(j), self.h, self.node(j), self.node(j + 1), t, k)
    }

    /// τ with Φ_b(t) − Φ_b(t − τ) = 2π/N at the latest such time, given the current point.
    fn delay(&self, cur: &Point, sector: f64, guess: f64) -> f64 {
        let target = self.omega * cur.t + cur.v[2] - sector;
        let last = self.last();
        // bracket [t_lo, t_hi] in time
        let (t_lo, t_hi) = if self.phi_abs(last) <= target {
            (self.time(last), cur.t)
        } else {
            // the latest stack node with Φ ≤ target
            let pos = self.stack.partition_point(|&(_, p)| p <= target);
            if pos == 0 {
                // not in the stored history: the oldest node
                return cur.t - self.time(self.base);
            }
            let j = self.stack[pos - 1].0;
            (self.time(j), self.time(j + 1).min(cur.t))
        };
        let g = |tau: f64| {
            let (p, dp) = self.eval(cur, cur.t - tau, 2);
            (
                self.omega * tau + cur.v[2] - p - sector,
                self.omega + dp.max(0.0),
            )
        };
        let slack = 1e-9 * self.h;
        let (mut lo, mut hi) = (cur.t - t_hi - slack, cur.t - t_lo + slack);
        lo = lo.max(0.0);
        let mut tau = if guess > lo && guess < hi {
            guess
        } else {
            0.5 * (lo + hi)
        };
        for _ in 0..60 {
            let (gv, dg) = g(tau);
            if gv == 0.0 {
                return tau;
            }
            if gv < 0.0 {
                lo = tau;
            } else {
                hi = tau;
            }
            let newton = if dg > 0.0 { tau - gv / dg } else { f64::NAN };
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - tau).abs() <= 4.0 * f64::EPSILON * tau.abs().max(self.h) {
                return next;
            }
            tau = next;
        }
        tau
    }
}

/// The bit state at one evaluation.
#[derive(Debug, Clone, Copy)]
struct BitEval {
    tau: f64,
    depth: f64,
    sigma: f64,
    sigma_dot: f64,
    wob: f64,
    torque: f64,
    /// the torque that keeps Φ̈_b = 0
    needed: f64,
    lo: f64,
    hi: f64,
}

struct Sim<'a> {
    s: &'a Structure,
    bit: &'a BitRock,
    variants: Variants,
    omega: f64,
    v0: f64,
    tau0: f64,
    sector: f64,
    blades: f64,
    delta_d: f64,
    rock_memory: bool,
    w_bar: f64,
    t_bar: f64,
    inv_m: Vec<f64>,
    /// β_tᵀM⁻¹β_t
    bt_mb: f64,
    mu_steady: f64,
}

impl Sim<'_> {
    fn mu(&self, speed: f64) -> f64 {
        if self.variants.velocity_weakening {
            self.bit.friction.coefficient(speed)
        } else {
            self.mu_steady
        }
    }

    /// (W, cutting torque available, friction normal force) at depth d.
    fn normal_loads(&self, d: f64) -> (f64, f64, f64) {
        if d <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let w_f = self.bit.wearflat_force() * (d / self.delta_d).min(1.0);
        let w = self.bit.cutting_wob_per_depth() * d + w_f;
        let normal = match self.bit.friction.acts_on {
            FrictionActsOn::Wearflat => w_f,
            FrictionActsOn::TotalWob => w,
        };
        (w, self.bit.cutting_torque_per_depth() * d, normal)
    }

    fn friction_scale(&self) -> f64 {
        0.5 * self.bit.radius * self.bit.bit_constant
    }

    /// Bit loads and accelerations at (t, y, ẏ).
    #[allow(clippy::too_many_arguments)]
    fn eval(
        &self,
        hist: &History,
        t: f64,
        y: &[f64],
        yd: &[f64],
        stuck: bool,
        tau_guess: f64,
        acc: &mut [f64],
    ) -> BitEval {
        let nq = y.len();
        let (ba, bt) = (&self.s.bit_axial, &self.s.bit_torsional);
        let (mut u, mut ud, mut p, mut pd) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..nq {
            u += ba[i] * y[i];
            ud += ba[i] * yd[i];
            p += bt[i] * y[i];
            pd += bt[i] * yd[i];
        }
        let cur = Point {
            t,
            v: [u, ud, p, pd, 0.0, 0.0],
        };
        let tau = if self.variants.state_dependent_delay {
            hist.delay(&cur, self.sector, tau_guess)
        } else {
            self.tau0
        };
        let channel = if self.rock_memory { 4 } else { 0 };
        let (s_del, s_del_dot) = hist.eval(&cur, t - tau, channel);
        let sigma = s_del - self.v0 * tau;
        let speed = self.omega + pd;
        // d/dt of σ̃ = S̃(t−τ) − V0τ, with 1 − τ̇ = Φ̇_b(t)/Φ̇_b(t−τ)
        let (_, pd_del) = hist.eval(&cur, t - tau, 2);
        let speed_del = self.omega + pd_del;
        let rho = if self.variants.state_dependent_delay {
            if speed_del > 1e-12 {
                (speed / speed_del).max(0.0)
            } else {
                0.0
            }
        } else {
            1.0
        };
        let sigma_dot = s_del_dot * rho - self.v0 * (1.0 - rho);
        let depth = self.blades * (u - sigma);
        let (wob, cut, normal) = self.normal_loads(depth);
        let fs = self.friction_scale();
        let static_friction = fs * self.bit.friction.coefficient(0.0) * normal;
        let (lo, hi) = (-static_friction, cut + static_friction);
        // other forces F = −Cẏ − Ky − (W − W̄)β_a + T̄β_t, the needed torque and ÿ
        let c = &self.s.damping;
        let mut num = 0.0;
        for i in 0..nq {
            let mut f = -self.s.stiffness[i] * y[i];
            for j in 0..nq {
                f -= c[(i, j)] * yd[j];
            }
            f += -(wob - self.w_bar) * ba[i] + self.t_bar * bt[i];
            acc[i] = f;
            num += bt[i] * self.inv_m[i] * f;
        }
        let needed = num / self.bt_mb;
        let torque = if stuck || speed.abs() < 1e-12 {
            needed.clamp(lo, hi)
        } else {
            let cutting = if speed > 0.0 { cut } else { 0.0 };
            cutting + fs * self.mu(speed) * normal * speed.signum()
        };
        for i in 0..nq {
            acc[i] = (acc[i] - torque * bt[i]) * self.inv_m[i];
        }
        BitEval {
            tau,
            depth,
            sigma,
            sigma_dot,
            wob,
            torque,
            needed,
            lo,
            hi,
        }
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

/// [`simulate_structure`] with the loads at the top computed as `top` says.
pub fn simulate_with_top(
    structure: &Structure,
    bit: &BitRock,
    variants: Variants,
    steady: &SteadyState,
    options: &SimOptions,
    top: Option<&TopLoads>,
) -> Result<SimResult, SimError> {
    let o = options;
    if !(o.duration.is_finite() && o.duration > 0.0 && o.duration <= 1e6) {
        return Err(SimError::Invalid {
            name: "duration",
            value: o.duration,
            accepted: "must be a time > 0 and at most 1e6 s (e.g. \"60 s\", \"2 min\")",
        });
    }
    if !(o.points_per_period.is_finite() && o.points_per_period >= 8.0) {
        return Err(SimError::Invalid {
            name: "points per period",
            value: o.points_per_period,
            accepted: "must be at least 8 (default 40)",
        });
    }
    if let Some(h) = o.max_step {
        if !(h.is_finite() && h > 0.0) {
            return Err(SimError::Invalid {
                name: "max step",
                value: h,
                accepted: "must be a time > 0 (e.g. \"1 ms\")",
            });
        }
    }
    if !(o.analysis_fraction > 0.0 && o.analysis_fraction <= 1.0) {
        return Err(SimError::Invalid {
            name: "analysis fraction",
            value: o.analysis_fraction,
            accepted: "must be in (0, 1]",
        });
    }
    if !(o.contact_smoothing.is_finite() && o.contact_smoothing > 0.0) {
        return Err(SimError::Invalid {
            name: "contact smoothing",
            value: o.contact_smoothing,
            accepted: "must be a length > 0 (e.g. \"0.1 mm\")",
        });
    }
    for (name, v) in [
        ("bit speed perturbation", o.perturbation.bit_speed),
        ("axial perturbation", o.perturbation.bit_axial_velocity),
    ] {
        if !v.is_finite() {
            return Err(SimError::Invalid {
                name,
                value: v,
                accepted: "must be finite",
            });
        }
    }
    if !variants.regenerative {
        return Err(SimError::Unsupported(
            "model.regenerative = false (quasi-static depth of cut) is a linear-analysis \
             variant only; the simulation always uses the regenerative depth of cut",
        ));
    }
    let nq = structure.n_q();
    let omega = steady.rotary_speed;
    let blades = bit.blades as f64;
    let sector = 2.0 * PI / blades;
    let tau0 = sector / omega;
    let v0 = steady.v0;
    let d0 = blades * v0 * tau0;
    let delta_d = o.contact_smoothing.min(0.5 * d0);
    let inv_m: Vec<f64> = structure.mass.iter().map(|m| 1.0 / m).collect();
    let (ba, bt) = (&structure.bit_axial, &structure.bit_torsional);
    let bt_mb: f64 = (0..nq).map(|i| bt[i] * bt[i] * inv_m[i]).sum();
    let ba_mb: f64 = (0..nq).map(|i| ba[i] * ba[i] * inv_m[i]).sum();
    if !(bt_mb > 0.0 && ba_mb > 0.0) {
        return Err(SimError::Unsupported(
            "the structure needs a non-zero axial and torsional bit participation",
        ));
    }
    let mut sim = Sim {
        s: structure,
        bit,
        variants,
        omega,
        v0,
        tau0,
        sector,
        blades,
        delta_d,
        rock_memory: o.rock_memory,
        w_bar: 0.0,
        t_bar: 0.0,
        inv_m,
        bt_mb,
        mu_steady: bit.friction.coefficient(omega),
    };
    // W̄, T̄ from the simulation's own law at the steady state (d = N V0 τ0, speed Ω)
    let (w_bar, cut_bar, normal_bar) = sim.normal_loads(d0);
    let t_bar = cut_bar + sim.friction_scale() * sim.mu(omega) * normal_bar;
    sim.w_bar = w_bar;
    sim.t_bar = t_bar;

    // step: highest retained mode, bit-referred cutting + contact stiffness, damping rates
    let mut w_max: f64 = 0.0;
    let mut rate: f64 = 0.0;
    for i in 0..nq {
        w_max = w_max.max((structure.stiffness[i] * sim.inv_m[i]).sqrt());
        rate = rate.max(structure.damping[(i, i)].abs() * sim.inv_m[i]);
    }
    let coeffs = bit.linear_coefficients(omega, w_bar);
    let k_contact = bit.wearflat_force() * blades / delta_d;
    w_max = w_max.max(((coeffs.k_w + k_contact) * ba_mb).sqrt());
    w_max = w_max.max((coeffs.k_t * steady.feed_per_radian.abs() * bt_mb).sqrt());
    rate = rate.max(coeffs.c_mu.abs() * bt_mb);
    let mut h = (2.0 * PI / w_max.max(1e-9)) / o.points_per_period;
    h = h.min(tau0 / 10.0);
    if rate > 0.0 {
        h = h.min(0.25 / rate);
    }
    if let Some(m) = o.max_step {
        h = h.min(m);
    }
    let (steps, pre, keep) = run_sizes(o, h, tau0)?;
    let h = o.duration / steps as f64;
    let mut hist = History {
        h,
        base: 0,
        i0: pre,
        nodes: Vec::with_capacity(keep.min(steps + pre + 1)),
        stack: Vec::new(),
        omega,
        keep,
    };
    for _ in 0..pre {
        hist.push([0.0; 6]);
    }

    // initial state
    let mut y = vec![0.0; nq];
    let mut yd = vec![0.0; nq];
    for i in 0..nq {
        yd[i] = sim.inv_m[i]
            * (bt[i] * o.perturbation.bit_speed / bt_mb
                + ba[i] * o.perturbation.bit_axial_velocity / ba_mb);
    }
    let mut stuck = false;
    let mut tau = tau0;
    let mut acc = vec![0.0; nq];
    let (mut k1, mut k2, mut k3, mut k4) =
        (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let (mut ys, mut yds) = (vec![0.0; nq], vec![0.0; nq]);
    let (mut v1, mut v2, mut v3) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);

    let stride = if o.output_rows == 0 {
        1
    } else {
        steps.div_ceil(o.output_rows).max(1)
    };
    let window_start = o.duration * (1.0 - o.analysis_fraction);
    let mut samples = Vec::with_capacity(steps / stride + 2);
    let mut win_speed: Vec<f64> = Vec::new();
    let mut win_axial: Vec<f64> = Vec::new();
    let (mut win_stuck, mut win_off, mut win_n) = (0usize, 0usize, 0usize);
    let mut win_u0: Option<(f64, f64)> = None;
    let mut win_u1 = (0.0, 0.0);
    let (mut max_dev, mut max_vel): (f64, f64) = (0.0, 0.0);
    let lumped = structure.top == TopBoundary::Lumped;

    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, z)| x * z).sum::<f64>();
    let record =
        |t: f64, y: &[f64], yd: &[f64], e: &BitEval, stuck: bool, samples: &mut Vec<Sample>| {
            let top_torque = if lumped {
                let j = structure.n_axial;
                t_bar - structure.stiffness[j] * y[j] - structure.damping[(j, j)] * yd[j]
            } else {
                match top {
                    Some(tl) if tl.torque_coeff.len() == y.len() => {
                        t_bar + tl.torque_offset + dot(&tl.torque_coeff, y)
                    }
                    _ => f64::NAN,
                }
            };
            let hook_load = match top.map(|tl| &tl.hook) {
                Some(HookLoad::Constant(h)) if !lumped => *h,
                Some(HookLoad::Modal { base, coeff }) if !lumped && coeff.len() == y.len() => {
                    base - w_bar + dot(coeff, y)
                }
                _ => f64::NAN,
            };
            samples.push(Sample {
                time: t,
                bit_speed: omega + dot(bt, yd),
                bit_axial_velocity: v0 + dot(ba, yd),
                depth_of_cut: e.depth,
                wob_bit: e.wob,
                torque_on_bit: e.torque,
                delay: e.tau,
                bit_axial_deviation: dot(ba, y),
                bit_angle_deviation: dot(bt, y),
                top_torque,
                hook_load,
                stuck,
                off_bottom: e.depth <= 0.0,
            });
        };

    let mut e = sim.eval(&hist, 0.0, &y, &yd, stuck, tau, &mut acc);
    record(0.0, &y, &yd, &e, stuck, &mut samples);
    // the node at t = 0 (the kick is a velocity jump; positions are continuous)
    let node_of = |y: &[f64], yd: &[f64], e: &BitEval| {
        let u = dot(ba, y);
        let ud = dot(ba, yd);
        let (s, sd) = if u >= e.sigma {
            (u, ud)
        } else {
            (e.sigma, e.sigma_dot)
        };
        [u, ud, dot(bt, y), dot(bt, yd), s, sd]
    };
    hist.push(node_of(&y, &yd, &e));

    let report_every = (steps / 100).max(1);
    for n in 0..steps {
        if n % report_every == 0 {
            o.progress.report(n as f64 / steps as f64);
        }
        let t = n as f64 * h;
        let speed_prev = omega + dot(bt, &yd);
        // RK4 on (y, ẏ) with the stick flag held over the step
        let ea = sim.eval(&hist, t, &y, &yd, stuck, tau, &mut k1);
        tau = ea.tau;
        for i in 0..nq {
            ys[i] = y[i] + 0.5 * h * yd[i];
            yds[i] = yd[i] + 0.5 * h * k1[i];
            v1[i] = yds[i];
        }
        let eb = sim.eval(&hist, t + 0.5 * h, &ys, &yds, stuck, tau, &mut k2);
        for i in 0..nq {
            ys[i] = y[i] + 0.5 * h * v1[i];
            yds[i] = yd[i] + 0.5 * h * k2[i];
            v2[i] = yds[i];
        }
        let _ = sim.eval(&hist, t + 0.5 * h, &ys, &yds, stuck, eb.tau, &mut k3);
        for i in 0..nq {
            ys[i] = y[i] + h * v2[i];
            yds[i] = yd[i] + h * k3[i];
            v3[i] = yds[i];
        }
        let _ = sim.eval(&hist, t + h, &ys, &yds, stuck, eb.tau, &mut k4);
        for i in 0..nq {
            y[i] += h / 6.0 * (yd[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
            yd[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let t_new = (n + 1) as f64 * h;
        // switching at the end of the step
        let speed_new = omega + dot(bt, &yd);
        e = sim.eval(&hist, t_new, &y, &yd, stuck, tau, &mut acc);
        if stuck {
            if e.needed > e.hi || e.needed < e.lo {
                stuck = false;
                e = sim.eval(&hist, t_new, &y, &yd, stuck, e.tau, &mut acc);
            }
        } else if (speed_prev > 0.0 && speed_new <= 0.0)
            || (speed_prev < 0.0 && speed_new >= 0.0)
            || speed_new.abs() < 1e-12
        {
            // try to stick: project the bit speed to zero and test the needed torque
            let mut ydp = yd.clone();
            for i in 0..nq {
                ydp[i] -= sim.inv_m[i] * bt[i] * speed_new / bt_mb;
            }
            let ep = sim.eval(&hist, t_new, &y, &ydp, true, e.tau, &mut acc);
            if ep.needed >= ep.lo && ep.needed <= ep.hi {
                stuck = true;
                yd = ydp;
                e = ep;
            }
        }
        tau = e.tau;
        if !(y.iter().chain(&yd).all(|v| v.is_finite()) && e.tau.is_finite()) {
            return Err(SimError::Diverged { time: t_new });
        }
        for i in 0..nq {
            max_dev = max_dev.max(y[i].abs());
            max_vel = max_vel.max(yd[i].abs());
        }
        hist.push(node_of(&y, &yd, &e));
        if (n + 1) % stride == 0 || n + 1 == steps {
            record(t_new, &y, &yd, &e, stuck, &mut samples);
        }
        if t_new >= window_start - 0.5 * h {
            let sp = omega + dot(bt, &yd);
            win_speed.push(sp);
            win_axial.push(v0 + dot(ba, &yd));
            win_n += 1;
            win_stuck += stuck as usize;
            win_off += (e.depth <= 0.0) as usize;
            let u = (t_new, dot(ba, &y));
            if win_u0.is_none() {
                win_u0 = Some(u);
            }
            win_u1 = u;
        }
    }

    let summary = summarize(
        &win_speed,
        &win_axial,
        win_stuck,
        win_off,
        win_n,
        win_u0,
        win_u1,
        v0,
        h,
        window_start,
    );
    Ok(SimResult {
        steady: *steady,
        wob_bar: w_bar,
        torque_bar: t_bar,
        step: h,
        steps,
        samples,
        summary,
        max_deviation: max_dev,
        max_velocity_deviation: max_vel,
    })
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    speed: &[f64],
    axial: &[f64],
    stuck: usize,
    off: usize,
    n: usize,
    u0: Option<(f64, f64)>,
    u1: (f64, f64),
    v0: f64,
    h: f64,
    window_start: f64,
) -> Summary {
    let stats = |x: &[f64]| {
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for &v in x {
            lo = lo.min(v);
            hi = hi.max(v);
            sum += v;
        }
        (lo, hi, sum / x.len().max(1) as f64)
    };
    let (lo, hi, mean) = stats(speed);
    let (alo, ahi, amean) = stats(axial);
    let severity = if mean.abs() > 0.0 {
        (hi - lo) / (2.0 * mean.abs())
    } else {
        f64::INFINITY
    };
    let axial_severity = if amean.abs() > 0.0 {
        (ahi - alo) / (2.0 * amean.abs())
    } else {
        f64::INFINITY
    };
    // dominant frequency from upward crossings of the mean
    let mut crossings = Vec::new();
    for i in 1..speed.len() {
        let (a, b) = (speed[i - 1] - mean, speed[i] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push((i - 1) as f64 + a / (a - b));
        }
    }
    let dominant_frequency = if crossings.len() >= 2 && hi - lo > 1e-9 * mean.abs().max(1.0) {
        let span = (crossings[crossings.len() - 1] - crossings[0]) * h;
        2.0 * PI * (crossings.len() - 1) as f64 / span
    } else {
        0.0
    };
    let nf = n.max(1) as f64;
    let stuck_fraction = stuck as f64 / nf;
    let off_bottom_fraction = off as f64 / nf;
    let mean_rop = match u0 {
        Some((t0, x0)) if u1.0 > t0 => v0 + (u1.1 - x0) / (u1.0 - t0),
        _ => amean,
    };
    // touching zero speed counts as sticking (within 0.1 % of the mean speed)
    let sticks = stuck_fraction > 0.0 || lo <= 1e-3 * mean.abs();
    let bounces = off_bottom_fraction > 0.0;
    let regime = match (sticks, bounces) {
        (true, true) => Regime::StickSlipAndBitBounce,
        (true, false) => Regime::StickSlip,
        (false, true) => Regime::BitBounce,
        (false, false) if severity < 0.02 && axial_severity < 0.1 => Regime::Steady,
        (false, false) => Regime::Oscillation,
    };
    Summary {
        window_start,
        mean_rop,
        stick_slip_severity: severity,
        axial_severity,
        min_bit_speed: lo,
        max_bit_speed: hi,
        mean_bit_speed: mean,
        stuck_fraction,
        off_bottom_fraction,
        dominant_frequency,
        regime,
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
