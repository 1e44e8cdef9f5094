//! The right-hand side of the equations of motion, the RK4 step and the stick switch
//! (module documentation of [`crate::sim`]).
//!
//! # Right-hand side
//!
//! ```text
//! ÿ = M⁻¹ [F − T β_t],   F = −C ẏ − K y − (W − W̄) β_a + T̄ β_t
//! ```
//!
//! with W, T the bit loads of [`BitRock::contact_loads`] at the depth of cut
//! d = N(ũ − σ̃), σ̃ = S̃(t − τ) − V0 τ. Sliding, T is [`BitRock::sliding_torque`]; stuck (or
//! at exactly zero speed), T is the needed torque T* = β_tᵀM⁻¹F / β_tᵀM⁻¹β_t (the one that
//! keeps Φ̈_b = 0) clamped to [`BitRock::stick_interval`].

use super::history::{History, Point};
use super::options::Valid;
use super::{Perturbation, SimError};
use crate::bit::{BitRock, ContactLoads};
use crate::linear::Variants;
use crate::steady::SteadyState;
use crate::structure::Structure;
use std::f64::consts::PI;

/// aᵀb.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, z)| x * z).sum::<f64>()
}

/// The bit state at one evaluation.
#[derive(Debug, Clone, Copy)]
pub(super) struct BitEval {
    pub tau: f64,
    /// τ̇ = 1 − ρ (0 for a constant delay): predicts τ a little later
    pub tau_rate: f64,
    pub depth: f64,
    pub sigma: f64,
    pub sigma_dot: f64,
    pub wob: f64,
    pub torque: f64,
    /// the torque that keeps Φ̈_b = 0
    pub needed: f64,
    pub lo: f64,
    pub hi: f64,
}

/// The rock surface under the blade: the delay τ and σ̃(t), σ̃̇(t).
struct Surface {
    tau: f64,
    tau_rate: f64,
    sigma: f64,
    sigma_dot: f64,
}

/// The right-hand side: the structure, the bit and the constants of the run.
pub(super) struct Rhs<'a> {
    pub s: &'a Structure,
    pub bit: &'a BitRock,
    variants: Variants,
    /// Ω [rad/s]
    pub omega: f64,
    /// V0 [m/s]
    pub v0: f64,
    /// τ0 = 2π/(NΩ) \[s\]
    pub tau0: f64,
    /// 2π/N
    sector: f64,
    /// N
    pub blades: f64,
    /// δ_d \[m\]
    pub delta_d: f64,
    rock_memory: bool,
    /// W̄, T̄: the bit loads of this law at the steady state
    pub w_bar: f64,
    pub t_bar: f64,
    pub inv_m: Vec<f64>,
    /// β_tᵀM⁻¹β_t
    pub bt_mb: f64,
    /// β_aᵀM⁻¹β_a
    pub ba_mb: f64,
    mu_steady: f64,
    /// the non-zero entries of C, row by row: (j, C_ij) (C is diagonal or block
    /// diagonal; skipping its zeros leaves every sum bit-identical)
    damping_rows: Vec<Vec<(usize, f64)>>,
    /// the diagonal of C, when C is diagonal and β_a, β_t reach disjoint spans of the
    /// coordinates (a modal structure): the fast path of [`Rhs::other_forces`]
    damping_diagonal: Option<Vec<f64>>,
    /// the coordinates β_a and β_t reach (outside, their entries are exact zeros, so
    /// sums over these spans are bit-identical to sums over all coordinates)
    axial: std::ops::Range<usize>,
    torsional: std::ops::Range<usize>,
    /// the top drive's motor (None: the ideal top)
    pub motor: Option<Motor>,
}

/// The top drive's motor in the simulation (module documentation of [`crate::sim`]): the
/// structure carries the linear speed loop (J_td, k_p, k_i on θ); the motor adds the
/// difference between the saturated torque and the linear one,
///
/// ```text
/// T_lin = T̄_m − k_p θ̃̇ − k_i θ̃,   T_m = clamp(T_lin + k_i w, ±T_max),   ΔF = γ (T_m − T_lin)
/// ```
///
/// with T̄_m = T̄ + Ω∫c_t dx the steady motor torque, θ̃ = γᵀy and w the windup offset of
/// the integral (∫(Ω − θ̇)dt = −θ̃ + w): anti-windup stops the integral while the motor is
/// saturated, so w grows by the change of θ̃ over every step that starts saturated
/// (resolved to the step, like the kinks of the contact law). Unsaturated with w = 0,
/// ΔF = 0 exactly.
pub(super) struct Motor {
    /// γ: θ̃ = γᵀy
    pub gamma: Vec<f64>,
    span: std::ops::Range<usize>,
    k_p: f64,
    k_i: f64,
    /// T̄_m [N·m]
    pub steady_torque: f64,
    /// T_max [N·m]
    pub max_torque: f64,
    /// w \[rad\]
    pub windup: std::cell::Cell<f64>,
}

impl Motor {
    /// (θ̃, θ̃̇).
    pub fn top(&self, y: &[f64], yd: &[f64]) -> (f64, f64) {
        dot2(&self.gamma, (y, yd), self.span.clone())
    }

    /// (T_lin, T_m) at (y, ẏ).
    pub fn torques(&self, y: &[f64], yd: &[f64]) -> (f64, f64) {
        let (th, thd) = self.top(y, yd);
        let lin = self.steady_torque - self.k_p * thd - self.k_i * th;
        let demand = lin + self.k_i * self.windup.get();
        (lin, demand.clamp(-self.max_torque, self.max_torque))
    }

    /// The unsaturated demand is beyond the limit.
    pub fn saturated(&self, y: &[f64], yd: &[f64]) -> bool {
        let (th, thd) = self.top(y, yd);
        let lin = self.steady_torque - self.k_p * thd - self.k_i * th;
        (lin + self.k_i * self.windup.get()).abs() > self.max_torque
    }
}

/// (bᵀx, bᵀv) over the coordinates `span`.
#[inline]
fn dot2(b: &[f64], (x, v): (&[f64], &[f64]), span: std::ops::Range<usize>) -> (f64, f64) {
    let b = &b[span.clone()];
    let (x, v) = (&x[span.clone()][..b.len()], &v[span][..b.len()]);
    let (mut bx, mut bv) = (0.0, 0.0);
    for i in 0..b.len() {
        bx += b[i] * x[i];
        bv += b[i] * v[i];
    }
    (bx, bv)
}

/// The span first..=last of the non-zero entries of `b` (empty if none).
fn span(b: &[f64]) -> std::ops::Range<usize> {
    match (
        b.iter().position(|x| *x != 0.0),
        b.iter().rposition(|x| *x != 0.0),
    ) {
        (Some(first), Some(last)) => first..last + 1,
        _ => 0..0,
    }
}

impl<'a> Rhs<'a> {
    /// The constants of the run: τ0 = 2π/(NΩ), d0 = N V0 τ0, δ_d, M⁻¹, β_tᵀM⁻¹β_t,
    /// β_aᵀM⁻¹β_a (both must be > 0), and W̄ = W(d0), T̄ = T_c(d0) + ½aγμ(Ω)N_f(d0); with
    /// a top drive its [`Motor`], whose steady torque is T̄ + `drag_torque`.
    pub fn new(
        structure: &'a Structure,
        bit: &'a BitRock,
        variants: Variants,
        steady: &SteadyState,
        o: &Valid,
        drag_torque: f64,
    ) -> Result<Self, SimError> {
        let nq = structure.n_q();
        let omega = steady.rotary_speed;
        let blades = bit.blades as f64;
        let sector = 2.0 * PI / blades;
        let tau0 = sector / omega;
        let v0 = steady.v0;
        let d0 = blades * v0 * tau0;
        let inv_m: Vec<f64> = structure.mass.iter().map(|m| 1.0 / m).collect();
        let (ba, bt) = (&structure.bit_axial, &structure.bit_torsional);
        let bt_mb: f64 = (0..nq).map(|i| bt[i] * bt[i] * inv_m[i]).sum();
        let ba_mb: f64 = (0..nq).map(|i| ba[i] * ba[i] * inv_m[i]).sum();
        if !(bt_mb > 0.0 && ba_mb > 0.0) {
            return Err(SimError::Unsupported(
                "the structure needs a non-zero axial and torsional bit participation",
            ));
        }
        let mut rhs = Rhs {
            s: structure,
            bit,
            variants,
            omega,
            v0,
            tau0,
            sector,
            blades,
            delta_d: o.contact_smoothing(d0),
            rock_memory: o.0.rock_memory,
            w_bar: 0.0,
            t_bar: 0.0,
            inv_m,
            bt_mb,
            ba_mb,
            mu_steady: bit.friction.coefficient(omega),
            damping_rows: (0..nq)
                .map(|i| {
                    (0..nq)
                        .map(|j| (j, structure.damping[(i, j)]))
                        .filter(|&(_, c)| c != 0.0)
                        .collect()
                })
                .collect(),
            damping_diagonal: None,
            axial: span(&structure.bit_axial),
            torsional: span(&structure.bit_torsional),
            motor: None,
        };
        let diagonal = (0..nq).all(|i| (0..nq).all(|j| i == j || structure.damping[(i, j)] == 0.0));
        let (a, r) = (&rhs.axial, &rhs.torsional);
        let disjoint = a.end <= r.start || r.end <= a.start;
        rhs.damping_diagonal = (diagonal && disjoint && structure.top_drive.is_none())
            .then(|| (0..nq).map(|i| structure.damping[(i, i)]).collect());
        let c = bit.contact_loads(d0, rhs.delta_d);
        rhs.w_bar = c.wob;
        rhs.t_bar = c.cutting_torque + bit.friction_arm() * rhs.mu(omega) * c.friction_normal;
        rhs.motor = structure.top_drive.as_ref().map(|td| {
            let z = td.drive.impedance;
            Motor {
                span: span(&td.top_rotation),
                gamma: td.top_rotation.clone(),
                k_p: z.damping,
                k_i: z.stiffness,
                steady_torque: rhs.t_bar + drag_torque,
                max_torque: td.drive.max_torque,
                windup: std::cell::Cell::new(0.0),
            }
        });
        Ok(rhs)
    }

    /// μ(Φ̇_b), or μ(Ω) throughout without velocity weakening.
    fn mu(&self, speed: f64) -> f64 {
        if self.variants.velocity_weakening {
            self.bit.friction.coefficient(speed)
        } else {
            self.mu_steady
        }
    }

    /// ẏ(0) = M⁻¹(β_t ΔΦ̇_b/β_tᵀM⁻¹β_t + β_a ΔU̇_b/β_aᵀM⁻¹β_a): the kick as the response to
    /// impulses at the bit.
    pub fn kick(&self, p: &Perturbation) -> Vec<f64> {
        let (ba, bt) = (&self.s.bit_axial, &self.s.bit_torsional);
        (0..self.s.n_q())
            .map(|i| {
                self.inv_m[i]
                    * (bt[i] * p.bit_speed / self.bt_mb + ba[i] * p.bit_axial_velocity / self.ba_mb)
            })
            .collect()
    }

    /// Φ̇_b = Ω + β_tᵀẏ.
    pub fn bit_speed(&self, yd: &[f64]) -> f64 {
        let r = self.torsional.clone();
        let bt = &self.s.bit_torsional[r.clone()];
        self.omega + bt.iter().zip(&yd[r]).fold(0.0, |sum, (b, v)| sum + b * v)
    }

    /// The history node of a state: (ũ, ũ̇, φ̃, φ̃̇, S̃, S̃̇) with the rock surface
    /// S̃ = max(ũ, σ̃) (its derivative from the same branch).
    pub fn node(&self, y: &[f64], yd: &[f64], e: &BitEval) -> [f64; 6] {
        let [u, ud, p, pd] = self.bit_state(y, yd);
        let (s, sd) = if u >= e.sigma {
            (u, ud)
        } else {
            (e.sigma, e.sigma_dot)
        };
        [u, ud, p, pd, s, sd]
    }

    /// (ũ, ũ̇, φ̃, φ̃̇) = (β_aᵀy, β_aᵀẏ, β_tᵀy, β_tᵀẏ), summed over the coordinates β_a and
    /// β_t reach.
    pub fn bit_state(&self, y: &[f64], yd: &[f64]) -> [f64; 4] {
        let (u, ud) = dot2(&self.s.bit_axial, (y, yd), self.axial.clone());
        let (p, pd) = dot2(&self.s.bit_torsional, (y, yd), self.torsional.clone());
        [u, ud, p, pd]
    }

    /// The current point (t; ũ = β_aᵀy, ũ̇, φ̃ = β_tᵀy, φ̃̇; S̃ unknown yet).
    fn point(&self, t: f64, y: &[f64], yd: &[f64]) -> Point {
        let [u, ud, p, pd] = self.bit_state(y, yd);
        Point {
            t,
            v: [u, ud, p, pd, 0.0, 0.0],
        }
    }

    /// τ (state-dependent, or τ0) and σ̃ = S̃(t − τ) − V0τ, σ̃̇ = S̃̇(t − τ)ρ − V0(1 − ρ) with
    /// ρ = 1 − τ̇ = max(Φ̇_b(t)/Φ̇_b(t − τ), 0) (0 if the delayed speed is ≤ 1e-12; 1 for a
    /// constant delay). S̃ is the stored surface with rock memory, ũ without.
    fn surface(&self, hist: &History, cur: &Point, tau_guess: f64) -> Surface {
        let t = cur.t;
        let channel = if self.rock_memory { 4 } else { 0 };
        let (tau, interval) = if self.variants.state_dependent_delay {
            let d = hist.delay(cur, self.sector, tau_guess);
            (d.tau, d.interval)
        } else {
            (self.tau0, None)
        };
        // the delayed values from the interval the delay was found in, if any
        let [(s_del, s_del_dot), (_, pd_del)] = match interval {
            Some(iv) => iv.pair(t - tau, [channel, 2]),
            None => hist.eval_pair(cur, t - tau, [channel, 2]),
        };
        let sigma = s_del - self.v0 * tau;
        let speed = self.omega + cur.v[3];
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
        Surface {
            tau,
            tau_rate: 1.0 - rho,
            sigma,
            sigma_dot,
        }
    }

    /// F = −Cẏ − Ky − (W − W̄)β_a + T̄β_t into `acc`; returns the needed torque
    /// T* = β_tᵀM⁻¹F / β_tᵀM⁻¹β_t.
    fn other_forces(&self, y: &[f64], yd: &[f64], wob: f64, acc: &mut [f64]) -> f64 {
        let (ba, bt) = (&self.s.bit_axial, &self.s.bit_torsional);
        let nq = y.len();
        let mut num = 0.0;
        let dw = -(wob - self.w_bar);
        if let Some(c) = &self.damping_diagonal {
            // the same sums as below: a zero C_ii is skipped, as in the row lists, and
            // dW β_a,i + T̄ β_t,i is the one non-zero term (or 0) where the spans are apart
            let (k, c, yd) = (&self.s.stiffness[..nq], &c[..nq], &yd[..nq]);
            let acc = &mut acc[..nq];
            for i in 0..nq {
                let mut f = -k[i] * y[i];
                if c[i] != 0.0 {
                    f -= c[i] * yd[i];
                }
                acc[i] = f;
            }
            let (a, r) = (self.axial.clone(), self.torsional.clone());
            for (f, b) in acc[a.clone()].iter_mut().zip(&ba[a]) {
                *f += dw * b;
            }
            let inv_m = &self.inv_m[r.clone()];
            for ((f, b), m) in acc[r.clone()].iter_mut().zip(&bt[r]).zip(inv_m) {
                *f += self.t_bar * b;
                num += b * m * *f;
            }
            return num / self.bt_mb;
        }
        let motor = self.motor.as_ref().map(|m| {
            let (lin, sat) = m.torques(y, yd);
            (&m.gamma, sat - lin)
        });
        for i in 0..nq {
            let mut f = -self.s.stiffness[i] * y[i];
            for &(j, c) in &self.damping_rows[i] {
                f -= c * yd[j];
            }
            f += dw * ba[i] + self.t_bar * bt[i];
            if let Some((gamma, corr)) = motor {
                f += gamma[i] * corr;
            }
            acc[i] = f;
            num += bt[i] * self.inv_m[i] * f;
        }
        num / self.bt_mb
    }

    /// Bit loads and accelerations ÿ = M⁻¹(F − Tβ_t) at (t, y, ẏ) (module documentation);
    /// `stuck` holds the bit (T = T* clamped to the stick interval).
    #[allow(clippy::too_many_arguments)]
    pub fn eval(
        &self,
        hist: &History,
        t: f64,
        y: &[f64],
        yd: &[f64],
        stuck: bool,
        tau_guess: f64,
        acc: &mut [f64],
    ) -> BitEval {
        let cur = self.point(t, y, yd);
        let sf = self.surface(hist, &cur, tau_guess);
        let speed = self.omega + cur.v[3];
        let depth = self.blades * (cur.v[0] - sf.sigma);
        let loads: ContactLoads = self.bit.contact_loads(depth, self.delta_d);
        let (lo, hi) = self.bit.stick_interval(&loads);
        let needed = self.other_forces(y, yd, loads.wob, acc);
        let torque = if stuck || speed.abs() < 1e-12 {
            needed.clamp(lo, hi)
        } else {
            self.bit.sliding_torque(&loads, self.mu(speed), speed)
        };
        // (a − T·0) m⁻¹ = a m⁻¹ exactly outside the torsional span
        let n = y.len();
        let r = self.torsional.clone();
        for (a, b) in acc[r.clone()].iter_mut().zip(&self.s.bit_torsional[r]) {
            *a -= torque * b;
        }
        for (a, m) in acc[..n].iter_mut().zip(&self.inv_m[..n]) {
            *a *= m;
        }
        BitEval {
            tau: sf.tau,
            tau_rate: sf.tau_rate,
            depth,
            sigma: sf.sigma,
            sigma_dot: sf.sigma_dot,
            wob: loads.wob,
            torque,
            needed,
            lo,
            hi,
        }
    }
}

/// The state of the run: y, ẏ, whether the bit is stuck, the last delay (the guess for
/// the next search) and the bit state at the last node.
pub(super) struct State {
    pub y: Vec<f64>,
    pub yd: Vec<f64>,
    pub stuck: bool,
    pub tau: f64,
    pub e: BitEval,
}

impl Clone for State {
    fn clone(&self) -> Self {
        Self {
            y: self.y.clone(),
            yd: self.yd.clone(),
            stuck: self.stuck,
            tau: self.tau,
            e: self.e,
        }
    }

    /// In place, without allocating (a step keeps its start this way).
    fn clone_from(&mut self, source: &Self) {
        self.y.clone_from(&source.y);
        self.yd.clone_from(&source.yd);
        self.stuck = source.stuck;
        self.tau = source.tau;
        self.e = source.e;
    }
}

impl State {
    /// The start: the steady state (y = 0) with the kick ẏ = [`Rhs::kick`], sliding, the
    /// delay guess τ0, and the bit state at t = 0.
    pub fn kicked(rhs: &Rhs, hist: &History, p: &Perturbation, acc: &mut [f64]) -> Self {
        let y = vec![0.0; rhs.s.n_q()];
        let yd = rhs.kick(p);
        let e = rhs.eval(hist, 0.0, &y, &yd, false, rhs.tau0, acc);
        State {
            y,
            yd,
            stuck: false,
            tau: rhs.tau0,
            e,
        }
    }
}

impl State {
    /// [`super::Start::StuckBit`]: the steady state with the bit brought to rest by the
    /// impulse −Ω ([`Rhs::kick`]), stuck if the torque it needs lies in the stick interval.
    pub fn stuck_bit(rhs: &Rhs, hist: &History, acc: &mut [f64]) -> Self {
        let rest = Perturbation {
            bit_speed: -rhs.omega,
            bit_axial_velocity: 0.0,
        };
        let mut s = Self::kicked(rhs, hist, &rest, acc);
        let e = rhs.eval(hist, 0.0, &s.y, &s.yd, true, s.tau, acc);
        if e.needed >= e.lo && e.needed <= e.hi {
            s.stuck = true;
            s.e = e;
        }
        s
    }

    /// [`super::Start::From`]: y and the stick flag of `end`, ẏ plus the impulses that keep
    /// Φ̇_b and U̇_b continuous across the change of Ω and V0 (module documentation of
    /// [`crate::sim`]).
    pub fn continued(rhs: &Rhs, hist: &History, end: &super::EndState, acc: &mut [f64]) -> Self {
        let kick = rhs.kick(&Perturbation {
            bit_speed: end.rotary_speed - rhs.omega,
            bit_axial_velocity: end.v0 - rhs.v0,
        });
        let y = end.y.clone();
        let yd: Vec<f64> = end.yd.iter().zip(&kick).map(|(a, b)| a + b).collect();
        let e = rhs.eval(hist, 0.0, &y, &yd, end.stuck, end.delay, acc);
        State {
            y,
            yd,
            stuck: end.stuck,
            tau: e.tau,
            e,
        }
    }
}

/// The state of an RK4 stage: y_s = y + c v, ẏ_s = ẏ + c k (v, k the velocity and the
/// acceleration of the stage before), and v_s = ẏ_s kept for the update.
fn stage(
    c: f64,
    (y, yd): (&[f64], &[f64]),
    (v, k): (&[f64], &[f64]),
    (ys, yds, vs): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let n = y.len();
    let (yd, v, k) = (&yd[..n], &v[..n], &k[..n]);
    let (ys, yds, vs) = (&mut ys[..n], &mut yds[..n], &mut vs[..n]);
    for i in 0..n {
        ys[i] = y[i] + c * v[i];
        yds[i] = yd[i] + c * k[i];
        vs[i] = yds[i];
    }
}

/// Width of the bracket, as a fraction of the step, to which a switching instant is
/// located ([`Rk4::step_located`]).
pub(super) const EVENT_TOLERANCE: f64 = 1e-3;

/// Most trial steps of one event location (the Illinois iteration needs a handful).
const EVENT_ITERATIONS: usize = 40;

/// Classical RK4 on (y, ẏ) with its stage buffers.
pub(super) struct Rk4 {
    /// the state at the start of a located step, and a trial from it
    start: Option<State>,
    trial: Option<State>,
    k: [Vec<f64>; 4],
    v: [Vec<f64>; 3],
    ys: Vec<f64>,
    yds: Vec<f64>,
    /// ÿ of the evaluations outside the stages
    pub acc: Vec<f64>,
    /// `acc` holds ÿ of the current state (the stick switch's last evaluation at the end
    /// of the step): the next step's first stage, which would evaluate the same point.
    acc_current: bool,
}

impl Rk4 {
    pub fn new(nq: usize) -> Self {
        let z = || vec![0.0; nq];
        Self {
            start: None,
            trial: None,
            k: [z(), z(), z(), z()],
            v: [z(), z(), z()],
            ys: z(),
            yds: z(),
            acc: z(),
            acc_current: false,
        }
    }

    /// One step t → t + h with the stick flag held over the step:
    /// k_1 = f(t, x), k_2 = f(t + h/2, x + h/2 k_1), k_3 = f(t + h/2, x + h/2 k_2),
    /// k_4 = f(t + h, x + h k_3), x ← x + h/6 (k_1 + 2k_2 + 2k_3 + k_4), for x = (y, ẏ).
    /// The delay guesses follow τ with its rate: stage 1 the last τ, stage 2 τ₁ + τ̇₁h/2,
    /// stage 3 τ₂, stage 4 τ₂ + τ̇₂h/2; s.tau becomes the τ of stage 4 (the guess at
    /// t + h). Stage 1 is the stick switch's evaluation of the same
    /// point at the end of the last step when there was one (its delay s.tau): the node
    /// pushed since lies at t itself, so the point's delayed values are the same.
    pub fn step(&mut self, rhs: &Rhs, hist: &History, t: f64, h: f64, s: &mut State) {
        let (y, yd) = (&mut s.y, &mut s.yd);
        let [k1, k2, k3, k4] = &mut self.k;
        let [v1, v2, v3] = &mut self.v;
        let (ys, yds) = (&mut self.ys, &mut self.yds);
        let nq = y.len();
        let (tau1, rate1) = if std::mem::take(&mut self.acc_current) {
            k1.copy_from_slice(&self.acc);
            (s.e.tau, s.e.tau_rate)
        } else {
            let e = rhs.eval(hist, t, y, yd, s.stuck, s.tau, k1);
            (e.tau, e.tau_rate)
        };
        stage(0.5 * h, (y, yd), (yd, k1), (ys, yds, v1));
        let guess2 = tau1 + 0.5 * h * rate1;
        let e2 = rhs.eval(hist, t + 0.5 * h, ys, yds, s.stuck, guess2, k2);
        stage(0.5 * h, (y, yd), (v1, k2), (ys, yds, v2));
        let _ = rhs.eval(hist, t + 0.5 * h, ys, yds, s.stuck, e2.tau, k3);
        stage(h, (y, yd), (v2, k3), (ys, yds, v3));
        let guess4 = e2.tau + 0.5 * h * e2.tau_rate;
        s.tau = rhs.eval(hist, t + h, ys, yds, s.stuck, guess4, k4).tau;
        let (y, yd) = (&mut y[..nq], &mut yd[..nq]);
        let (v1, v2, v3) = (&v1[..nq], &v2[..nq], &v3[..nq]);
        let (k1, k2, k3, k4) = (&k1[..nq], &k2[..nq], &k3[..nq], &k4[..nq]);
        for i in 0..nq {
            y[i] += h / 6.0 * (yd[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
            yd[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    /// A step t → t + h with its first switching event located (module documentation of
    /// [`crate::sim`]): if the bit, sliding at t, has reached or crossed zero speed at t + h,
    /// or, stuck at t, needs at t + h a torque outside the stick interval, the instant
    /// t + θh of the event is found by the Illinois (modified regula falsi) iteration on θ,
    /// each trial a step of θh from t, until the bracket is narrower than
    /// [`EVENT_TOLERANCE`]; the switch is applied just past the event (the bracket's upper
    /// end) and the step finished from there with the new stick flag. Returns the bit
    /// speed at the start of what remains, for the switch at t + h.
    pub fn step_located(
        &mut self,
        rhs: &Rhs,
        hist: &History,
        t: f64,
        h: f64,
        s: &mut State,
    ) -> f64 {
        let mut start = self.start.take().unwrap_or_else(|| s.clone());
        start.clone_from(s);
        let speed0 = rhs.bit_speed(&s.yd);
        self.step(rhs, hist, t, h, s);
        let speed = self.locate(rhs, hist, (t, h), s, &start, speed0);
        self.start = Some(start);
        speed
    }

    /// The rest of [`Rk4::step_located`] once the step from `start` has been taken into
    /// `s`: the event, if the step crossed one, and the step finished from it.
    fn locate(
        &mut self,
        rhs: &Rhs,
        hist: &History,
        (t, h): (f64, f64),
        s: &mut State,
        start: &State,
        speed0: f64,
    ) -> f64 {
        let g_end = self.past_switch(rhs, hist, t + h, s, speed0);
        let g_start = if start.stuck {
            (start.e.needed - start.e.hi).max(start.e.lo - start.e.needed)
        } else {
            -speed0.abs()
        };
        if !(g_end >= 0.0 && g_start < 0.0) {
            return speed0;
        }
        let (mut lo, mut hi) = ((0.0, g_start), (1.0, g_end));
        let mut at_hi = s.clone();
        let mut side = 0i8;
        for _ in 0..EVENT_ITERATIONS {
            if hi.0 - lo.0 <= EVENT_TOLERANCE {
                break;
            }
            let theta = (lo.0 * hi.1 - hi.0 * lo.1) / (hi.1 - lo.1);
            if !(theta > lo.0 && theta < hi.0) {
                break;
            }
            let mut trial = self.trial.take().unwrap_or_else(|| start.clone());
            trial.clone_from(start);
            self.acc_current = false;
            self.step(rhs, hist, t, theta * h, &mut trial);
            let g = self.past_switch(rhs, hist, t + theta * h, &trial, speed0);
            if g >= 0.0 {
                hi = (theta, g);
                self.trial = Some(std::mem::replace(&mut at_hi, trial));
                if side == 1 {
                    lo.1 *= 0.5;
                }
                side = 1;
            } else {
                lo = (theta, g);
                self.trial = Some(trial);
                if side == -1 {
                    hi.1 *= 0.5;
                }
                side = -1;
            }
        }
        self.acc_current = false;
        if hi.0 >= 1.0 {
            return speed0;
        }
        *s = at_hi;
        let t_event = t + hi.0 * h;
        self.switch_stick(rhs, hist, t_event, speed0, s);
        let speed = rhs.bit_speed(&s.yd);
        self.step(rhs, hist, t_event, (1.0 - hi.0) * h, s);
        speed
    }

    /// How far the state s at t is past the switch of a step that started sliding at speed
    /// `speed0` (≥ 0 past: the speed reached or crossed zero, −Φ̇_b sgn(speed0)) or stuck
    /// (> 0 past: the needed torque outside the stick interval, max(T* − T_hi, T_lo − T*)).
    fn past_switch(&mut self, rhs: &Rhs, hist: &History, t: f64, s: &State, speed0: f64) -> f64 {
        if s.stuck {
            let e = rhs.eval(hist, t, &s.y, &s.yd, true, s.tau, &mut self.acc);
            self.acc_current = false;
            let g = (e.needed - e.hi).max(e.lo - e.needed);
            // a margin of exactly 0 is still inside the interval
            if g > 0.0 {
                g
            } else {
                g.min(-f64::MIN_POSITIVE)
            }
        } else {
            -rhs.bit_speed(&s.yd) * speed0.signum()
        }
    }

    /// The Karnopp stick switch at the end of a step (t_new, speed before the step
    /// `speed_prev`), which also sets s.e to the bit state there:
    /// * stuck: slips when the needed torque T* leaves [T_lo, T_hi];
    /// * sliding: when the bit speed crossed or reached zero (or |Φ̇_b| < 1e-12), the
    ///   velocity is projected, ẏ ← ẏ − M⁻¹β_t Φ̇_b/β_tᵀM⁻¹β_t, and the bit sticks if T* of
    ///   the projected state lies in [T_lo, T_hi] (else the projection is dropped).
    pub fn switch_stick(
        &mut self,
        rhs: &Rhs,
        hist: &History,
        t_new: f64,
        speed_prev: f64,
        s: &mut State,
    ) {
        let speed_new = rhs.bit_speed(&s.yd);
        let acc = &mut self.acc;
        let mut e = rhs.eval(hist, t_new, &s.y, &s.yd, s.stuck, s.tau, acc);
        if s.stuck {
            if e.needed > e.hi || e.needed < e.lo {
                s.stuck = false;
                e = rhs.eval(hist, t_new, &s.y, &s.yd, s.stuck, e.tau, acc);
            }
        } else if (speed_prev > 0.0 && speed_new <= 0.0)
            || (speed_prev < 0.0 && speed_new >= 0.0)
            || speed_new.abs() < 1e-12
        {
            let bt = &rhs.s.bit_torsional;
            let mut ydp = s.yd.clone();
            for i in 0..ydp.len() {
                ydp[i] -= rhs.inv_m[i] * bt[i] * speed_new / rhs.bt_mb;
            }
            let ep = rhs.eval(hist, t_new, &s.y, &ydp, true, e.tau, acc);
            if ep.needed >= ep.lo && ep.needed <= ep.hi {
                s.stuck = true;
                s.yd = ydp;
                e = ep;
            } else {
                // the projection dropped: `acc` back to the sliding state's
                e = rhs.eval(hist, t_new, &s.y, &s.yd, s.stuck, e.tau, acc);
            }
        }
        s.tau = e.tau;
        s.e = e;
        self.acc_current = true;
    }
}
