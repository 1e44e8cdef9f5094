//! The drill string seen from the bit: its axial and torsional **receptances**
//! R_a(λ) [m/N] and R_t(λ) [rad/(N·m)], the bit displacement (rotation) per unit bit force
//! (torque) acting against the drilling direction, in the Laplace domain.
//!
//! The bit–rock loop sees the string only through these two scalars (see
//! `analysis::wob_limit`), so the stability boundary of the *continuous* string needs no
//! mode count. Three ways to evaluate them:
//!
//! * [`Receptance::Coordinates`]: βᵀ(λ²M + λC + K)⁻¹β of a finite set of generalized
//!   coordinates: the Galerkin model (`--route modal`) and the lumped 2-DOF model, for which
//!   it is exact.
//! * [`Receptance::TransferMatrix`]: the exact receptance of a stepped string whose damping
//!   has a field equation, ρA u_tt + α ρA u_t − ((1 + β∂_t) EA u_x)_x = 0 (mass-proportional
//!   α, Kelvin–Voigt β, or both). In the Laplace domain a uniform section of length ℓ carries
//!   the state [u, N = EA* u_x], EA* = EA(1 + βλ), by
//!
//!   ```text
//!   [u, N]_bottom = [[cosh γℓ, sinh γℓ/(EA*γ)], [EA*γ sinh γℓ, cosh γℓ]] [u, N]_top,
//!   γ² = λ(λ + α) / (c²(1 + βλ)),  c² = E/ρ.
//!   ```
//!
//!   With a free top (hook load constant: N = 0) the dynamic stiffness y = N/u is carried
//!   down, y ← (EA*γ tanh γℓ + y)/(1 + y tanh γℓ/(EA*γ)), and R = 1/y at the bit; with a
//!   fixed top (u = 0: constant top velocity, and torsion always) the flexibility
//!   w = u/N, w ← (w + tanh γℓ/(EA*γ))/(1 + EA*γ tanh γℓ · w), and R = w. A compressive bit
//!   force W gives N = −W at the bit, so R = −u_bit/W = u/N there; statically R → 1/(mλ²)
//!   (free top: the whole string accelerates) or Σ ℓ_i/(E_iA_i) (fixed top). Both updates
//!   use only tanh(x)/x and x·tanh(x) with x = γℓ, which are even in γ (no branch choice)
//!   and bounded for large Re x (no overflow). One uniform free–free section gives
//!   R = coth(γL)/(EAγ), a fixed–free one tanh(γL)/(EAγ) (tests).
//! * [`Receptance::ModalSum`]: for modal-ratio damping, which has no field equation, the sum
//!   over the exact modes of the stepped string with the residual-flexibility correction of
//!   the modes left out,
//!
//!   ```text
//!   R(λ) = [1/(mλ² + c_r λ)] + Σ_{k≤K} φ_k/(λ² + 2ζω_kλ + ω_k²) + (G − Σ_{k≤K} φ_k/ω_k²),
//!   ```
//!
//!   φ_k = X_k(L)²/m_k the normalization-free bit participation, the bracket only with a
//!   free top, and G the static flexibility at the bit without the rigid-body motion:
//!   G = (1/m²)∫_0^L μ(x)²/EA dx for the free–free bar (μ(x) the mass above x: the
//!   inertia-relief flexibility), Σ ℓ_i/(E_iA_i) for a fixed top, Σ ℓ_i/(G_iJ_i) in torsion.
//!   The correction turns the truncation error from O(1/K) into O(ω/ω_K)/K² on the band;
//!   K is doubled until R on the band changes by less than [`MODAL_SUM_TOLERANCE`].
//!
//! Every receptance also lists its resonances (ω_k, half-power bandwidth) up to the top
//! of the band where the bit loops can matter ([`LoopGains`]), for the frequency grids of the
//! root counts.

use crate::boundary::TopImpedance;
use crate::modes::{Family, ModeSet, ModesError, SectionProps};
use crate::params::FieldDamping;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// Relative change of the modal sum on the band below which K stops doubling.
pub const MODAL_SUM_TOLERANCE: f64 = 1e-7;

/// Largest number of modes of one family that the exact route computes.
pub const MAX_EXACT_MODES: usize = 8192;

/// A resonance of a receptance: natural frequency and half-power bandwidth [rad/s], and
/// the normalization-free bit participation φ = X(L)²/m of its mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonance {
    /// Natural frequency ω_k [rad/s].
    pub frequency: f64,
    /// Half-power bandwidth [rad/s].
    pub bandwidth: f64,
    /// Bit participation φ = X(L)²/m of the mode.
    pub participation: f64,
}

/// How strongly the bit loops amplify a receptance, to find the band beyond which they
/// cannot matter: at the resonance of a mode, |loop gain · R| ≈ gain·φ/(bandwidth·ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopGains {
    /// Axial: 2 k_w [N/m] (|1 − e^{−λτ0}| ≤ 2).
    pub axial: f64,
    /// Torsional, frequency independent: 2 r_max k_T [N·m/rad].
    pub torsional: f64,
    /// Torsional, per rad/s: max |c_μ| [N·m·s/rad] (the friction term λ c_μ R_t).
    pub friction: f64,
}

impl LoopGains {
    /// The torsional gain per unit receptance at ω that decides the band: 2 r_max k_T plus
    /// a quarter of the friction term ω max|c_μ|. The friction term does not decay with
    /// frequency under mass-proportional damping (peak ω c_μ φ/(α ω) = c_μ φ/α); while its
    /// resonance circles stay below 1 they cannot wind around the origin, so it extends the
    /// band only where its peak exceeds 4 × [`BAND_GAIN`].
    pub fn torsional_band_gain(&self, omega: f64) -> f64 {
        self.torsional + 0.25 * omega * self.friction
    }
}

/// Peak loop gain of a resonance below which a mode is beyond the band of the exact route
/// (the loops change F by less than this there).
pub const BAND_GAIN: f64 = 0.2;

/// Peak loop gain below which the finite-mode model with `"auto"` mode counts leaves a mode
/// to its residual-flexibility coordinate: (axial, torsional). The torsional gain counts the
/// cutting term at the WOB ceiling, far above most operating points, so it takes a higher
/// threshold (measured on the default set: the SDM threshold within 0.1 % of the exact one,
/// W0_max confirmed within 0.5 % over 10–300 rpm).
pub const AUTO_MODES_GAIN: [f64; 2] = [0.5, 2.0];

/// Generalized coordinates seen from the bit: βᵀ(λ²M + λC + K)⁻¹β.
#[derive(Debug, Clone)]
pub struct Coordinates {
    mass: Vec<f64>,
    stiffness: Vec<f64>,
    /// Some(diagonal) when the damping matrix is diagonal
    damping_diag: Option<Vec<f64>>,
    damping: Mat<f64>,
    beta: Vec<f64>,
}

impl Coordinates {
    /// From diagonal M, K, a damping matrix and the bit vector β.
    pub fn new(mass: Vec<f64>, stiffness: Vec<f64>, damping: Mat<f64>, beta: Vec<f64>) -> Self {
        let n = mass.len();
        let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || damping[(i, j)] == 0.0));
        Self {
            damping_diag: diagonal.then(|| (0..n).map(|i| damping[(i, i)]).collect()),
            mass,
            stiffness,
            damping,
            beta,
        }
    }

    fn at(&self, lambda: c64) -> c64 {
        let l2 = lambda * lambda;
        if let Some(c) = &self.damping_diag {
            let mut h = c64::new(0.0, 0.0);
            for (((&b, &m), &k), &ci) in
                self.beta.iter().zip(&self.mass).zip(&self.stiffness).zip(c)
            {
                if b != 0.0 {
                    h += c64::new(b * b, 0.0) / (l2 * m + lambda * ci + c64::new(k, 0.0));
                }
            }
            return h;
        }
        let n = self.mass.len();
        let d = Mat::<c64>::from_fn(n, n, |i, j| {
            let mut v = lambda * self.damping[(i, j)];
            if i == j {
                v += l2 * self.mass[i] + c64::new(self.stiffness[i], 0.0);
            }
            v
        });
        let rhs = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(self.beta[i], 0.0));
        let x = d.partial_piv_lu().solve(&rhs);
        (0..n).map(|i| x[(i, 0)] * self.beta[i]).sum()
    }

    /// The eigenvalues of λ²M + λC + K (dense C: a top drive couples the coordinates),
    /// from the companion matrix [[0, I], [−M⁻¹K, −M⁻¹C]]; coordinates of zero mass carry
    /// no pole.
    fn pencil_eigenvalues(&self) -> Vec<c64> {
        let live: Vec<usize> = (0..self.mass.len())
            .filter(|&i| self.mass[i] > 0.0)
            .collect();
        let n = live.len();
        let a = Mat::<f64>::from_fn(2 * n, 2 * n, |r, c| {
            if r < n {
                f64::from(u8::from(c == r + n))
            } else {
                let i = live[r - n];
                let m = self.mass[i];
                if c < n {
                    if live[c] == i {
                        -self.stiffness[i] / m
                    } else {
                        0.0
                    }
                } else {
                    -self.damping[(i, live[c - n])] / m
                }
            }
        });
        a.eigenvalues().unwrap_or_default()
    }

    fn resonances(&self) -> Vec<Resonance> {
        if self.damping_diag.is_none() {
            // the damped modes of the coupled coordinates: |λ| and −2 Re λ per pair
            return self
                .pencil_eigenvalues()
                .into_iter()
                .filter(|l| l.im > 0.0)
                .map(|l| Resonance {
                    frequency: l.norm(),
                    bandwidth: -2.0 * l.re,
                    participation: 0.0,
                })
                .collect();
        }
        (0..self.mass.len())
            .filter(|&i| self.stiffness[i] > 0.0 && self.mass[i] > 0.0 && self.beta[i] != 0.0)
            .map(|i| {
                let w = (self.stiffness[i] / self.mass[i]).sqrt();
                let bw = match &self.damping_diag {
                    Some(c) => c[i] / self.mass[i],
                    None => 0.0,
                };
                Resonance {
                    frequency: w,
                    bandwidth: bw,
                    participation: self.beta[i] * self.beta[i] / self.mass[i],
                }
            })
            .collect()
    }
}

/// One term φ/(λ² + cλ + ω²) of a modal sum.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModalTerm {
    participation: f64,
    /// 2ζω [1/s]
    rate: f64,
    omega: f64,
}

/// Modal sum with the residual-flexibility correction (module documentation).
#[derive(Debug, Clone)]
pub struct ModalSum {
    /// (m, c_r) of the rigid-body term 1/(mλ² + c_rλ), free top only
    rigid: Option<(f64, f64)>,
    terms: Vec<ModalTerm>,
    /// the number of exact modes among `terms` (a tail term may follow them)
    kept: usize,
    /// constant remainder of the residual flexibility not carried by a tail term
    residual: f64,
}

impl ModalSum {
    fn at(&self, lambda: c64) -> c64 {
        if lambda.re == 0.0 {
            return self.on_axis(lambda.im);
        }
        // φ/d = φ d̄/|d|² per term in real arithmetic, d = λ² + cλ + ω² (one division)
        let (lr, li) = (lambda.re, lambda.im);
        let (l2r, l2i) = (lr * lr - li * li, 2.0 * lr * li);
        let (mut re, mut im) = (self.residual, 0.0);
        for t in &self.terms {
            let dr = l2r + lr * t.rate + t.omega * t.omega;
            let di = l2i + li * t.rate;
            let s = t.participation / (dr * dr + di * di);
            re += s * dr;
            im -= s * di;
        }
        let mut h = c64::new(re, im);
        if let Some((m, c)) = self.rigid {
            h += c64::new(1.0, 0.0) / (lambda * lambda * m + lambda * c);
        }
        h
    }

    /// The residual, the rigid-body term and the terms from `from` on (the tail term of
    /// a driven top's sum: the kept modes are summed with the coupling).
    fn rest_at(&self, lambda: c64, from: usize) -> c64 {
        let mut h = c64::new(self.residual, 0.0);
        for t in &self.terms[from.min(self.terms.len())..] {
            h += c64::new(t.participation, 0.0)
                / (lambda * lambda + lambda * t.rate + c64::new(t.omega * t.omega, 0.0));
        }
        if let Some((m, c)) = self.rigid {
            h += c64::new(1.0, 0.0) / (lambda * lambda * m + lambda * c);
        }
        h
    }

    /// R(iω) in real arithmetic: φ(ω_k² − ω² − i c ω)/((ω_k² − ω²)² + c²ω²) per term (the
    /// scans along the imaginary axis are most of the work).
    fn on_axis(&self, omega: f64) -> c64 {
        let w2 = omega * omega;
        let (mut re, mut im) = (self.residual, 0.0);
        for t in &self.terms {
            let a = t.omega * t.omega - w2;
            let b = t.rate * omega;
            let s = t.participation / (a * a + b * b);
            re += s * a;
            im -= s * b;
        }
        let mut h = c64::new(re, im);
        if let Some((m, c)) = self.rigid {
            let l = c64::new(0.0, omega);
            h += c64::new(1.0, 0.0) / (l * l * m + l * c);
        }
        h
    }

    /// Number of modes kept.
    pub fn modes(&self) -> usize {
        self.terms.len()
    }
}

/// One uniform section of a field-equation string.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FieldSection {
    length: f64,
    /// EA or GJ
    stiffness: f64,
    /// c² = E/ρ or G/ρ
    speed_squared: f64,
}

/// The exact receptance of a stepped string with field-equation damping.
#[derive(Debug, Clone)]
pub struct TransferMatrix {
    sections: Vec<FieldSection>,
    top_fixed: bool,
    damping: FieldDamping,
}

/// tanh(x) = (1 − e^{−2x})/(1 + e^{−2x}), with the exponential of −2|Re x| (no overflow).
pub(crate) fn tanh(x: c64) -> c64 {
    let one = c64::new(1.0, 0.0);
    if x.re >= 0.0 {
        let e = (-2.0 * x).exp();
        (one - e) / (one + e)
    } else {
        let e = (2.0 * x).exp();
        -(one - e) / (one + e)
    }
}

/// tanh(x)/x, by its series near 0 and by [`tanh`] elsewhere.
fn tanh_over_x(x: c64) -> c64 {
    if x.norm() < 1e-3 {
        let x2 = x * x;
        return c64::new(1.0, 0.0) - x2 / 3.0 + x2 * x2 * (2.0 / 15.0);
    }
    tanh(x) / x
}

impl TransferMatrix {
    fn at(&self, lambda: c64) -> c64 {
        let one = c64::new(1.0, 0.0);
        let kv = one + lambda * self.damping.stiffness_rate;
        let g2c2 = lambda * (lambda + self.damping.mass_rate) / kv;
        let mut y = c64::new(0.0, 0.0); // free top: stiffness N/u; fixed top: flexibility u/N
        for s in &self.sections {
            let gamma2 = g2c2 / s.speed_squared;
            let x = gamma2.sqrt() * s.length;
            let t = tanh_over_x(x);
            let z = kv * s.stiffness;
            let stiff = z * gamma2 * s.length * t; // EA*γ tanh γℓ
            let flex = t * s.length / z; // tanh γℓ/(EA*γ)
            y = if self.top_fixed {
                (y + flex) / (one + stiff * y)
            } else {
                (stiff + y) / (one + y * flex)
            };
        }
        if self.top_fixed {
            y
        } else {
            one / y
        }
    }
}

/// The torsional bit receptance of a string whose top is held by an impedance Z(λ)
/// (`crate::boundary`): with the top rotation θ as a coordinate beside the clamped-top
/// modes ψ_k (a Craig–Bampton split φ(x) = θ + Σ q_k ψ_k(x)),
///
/// ```text
/// R(λ) = A(λ) + P(λ)²/Q(λ),   Q(λ) = Z(λ) + K_top(λ)
/// ```
///
/// A the bit receptance on a clamped top, P = φ_bit/θ the top-to-bit transmission with a
/// free bit, K_top the torque needed to turn the top of the string (bit free) per unit
/// angle. Z → ∞ gives A back. Q has the poles of the clamped string and its zeros are the
/// poles of R, so F·Q (F the characteristic function) has the zeros of F and only the
/// known poles of the clamped string: the counted root search uses it.
///
/// * Field damping: R by the flexibility recursion of [`TransferMatrix`] started at
///   w = u/N = 1/Z at the top (homogeneous coordinates, so that Z = 0 is fine); K_top by the
///   stiffness recursion from the free bit up, y ← (y − EA*γ tanh γℓ)/(1 − y tanh γℓ/(EA*γ)),
///   K_top = −y; P = Π 1/(cosh γℓ (1 − y tanh γℓ/(EA*γ))) over the sections, bit to top.
/// * Modal damping (ratios on the clamped-top modes, the top's rigid rotation undamped by
///   the string): with s_k = ∫ρJψ_k dx = GJ ψ_k'(0)/ω_k², c_k = s_kψ_k(L)/m_k,
///   j_k = s_k²/m_k and D_k = λ² + 2ζω_kλ + ω_k²,
///   P = 1 − λ²Σ c_k/D_k and K_top = λ²J_s − λ⁴Σ j_k/D_k. Since Σ_all c_k = 1 and
///   Σ_all j_k = J_s (the expansion of 1 in the modes), the modes left out enter through
///   static remainders: P = [1 − Σ_{k≤K} c_k] + Σ_{k≤K} c_k (2ζω_kλ + ω_k²)/D_k
///   − λ²(p_s − Σ_{k≤K} c_k/ω_k²), p_s = ∫ I(x)/GJ dx (I(x) the inertia below x), and
///   K_top = λ²(J_s − Σ_{k≤K} j_k) + λ²Σ_{k≤K} j_k (2ζω_kλ + ω_k²)/D_k.
#[derive(Debug, Clone)]
pub struct Driven {
    top: TopImpedance,
    /// The bit receptance on a clamped top (a [`ModalSum`] or a [`TransferMatrix`]).
    clamped: Receptance,
    /// Its resonances (the poles of Q).
    clamped_resonances: Vec<Resonance>,
    /// The modal coupling (modal damping only).
    coupling: Option<ModalCoupling>,
}

/// The sums of [`Driven`] for modal damping.
#[derive(Debug, Clone)]
struct ModalCoupling {
    /// (c_k, j_k, 2ζω_k, ω_k) of the kept modes.
    terms: Vec<[f64; 4]>,
    /// 1 − Σ c_k
    transmission_rest: f64,
    /// p_s − Σ c_k/ω_k²
    transmission_flexibility: f64,
    /// J_s − Σ j_k
    inertia_rest: f64,
    /// k_s − Σ j_k/ω_k², k_s = Σ_all j_k/ω_k² = ∫ I(x)²/GJ dx
    inertia_flexibility: f64,
}

impl ModalCoupling {
    /// (P, K_top) at λ.
    fn at(&self, lambda: c64) -> (c64, c64) {
        let (p, k, _) = self.sums(lambda, None);
        (p, k)
    }

    /// (P, K_top, Σ φ_k/D_k over the kept modes of `clamped`) at λ, in real arithmetic with
    /// one division per mode: x_k = (2ζω_kλ + ω_k²)/D_k = s_k/D_k is shared by the sums.
    fn sums(&self, lambda: c64, clamped: Option<&ModalSum>) -> (c64, c64, c64) {
        let (lr, li) = (lambda.re, lambda.im);
        let (l2r, l2i) = (lr * lr - li * li, 2.0 * lr * li);
        let l2 = c64::new(l2r, l2i);
        let (mut pr, mut pi, mut kr, mut ki, mut ar, mut ai) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let phi = |i: usize| clamped.map_or(0.0, |a| a.terms[i].participation);
        for (i, &[c, j, rate, w]) in self.terms.iter().enumerate() {
            let (sr, si) = (w * w + lr * rate, li * rate);
            let (dr, di) = (l2r + sr, l2i + si);
            let n = 1.0 / (dr * dr + di * di);
            let (ir, ii) = (dr * n, -di * n); // 1/D_k
            let (xr, xi) = (sr * ir - si * ii, sr * ii + si * ir);
            pr += c * xr;
            pi += c * xi;
            kr += j * xr;
            ki += j * xi;
            let f = phi(i);
            ar += f * ir;
            ai += f * ii;
        }
        let p = c64::new(self.transmission_rest + pr, pi) - l2 * self.transmission_flexibility;
        let k = l2 * (self.inertia_rest + c64::new(kr, ki)) - l2 * l2 * self.inertia_flexibility;
        (p, k, c64::new(ar, ai))
    }
}

impl Driven {
    /// R(λ).
    fn at(&self, lambda: c64) -> c64 {
        let z = self.top.at(lambda);
        match (&self.clamped, &self.coupling) {
            (Receptance::TransferMatrix(tm), _) => tm.with_top(lambda, z),
            (Receptance::ModalSum(a), Some(m)) => {
                let (p, k, kept) = m.sums(lambda, Some(a));
                a.rest_at(lambda, m.terms.len()) + kept + p * p / (z + k)
            }
            (a, Some(m)) => {
                let (p, k) = m.at(lambda);
                a.at(lambda) + p * p / (z + k)
            }
            (a, None) => a.at(lambda),
        }
    }

    /// Q(λ) = Z(λ) + K_top(λ).
    pub fn top_factor(&self, lambda: c64) -> c64 {
        let z = self.top.at(lambda);
        match (&self.clamped, &self.coupling) {
            (Receptance::TransferMatrix(tm), _) => z + tm.top_stiffness(lambda),
            (_, Some(m)) => z + m.at(lambda).1,
            _ => z,
        }
    }

    /// P(λ) = φ_bit/θ_top with a free bit: what the bit does per unit top rotation.
    pub fn transmission(&self, lambda: c64) -> c64 {
        match (&self.clamped, &self.coupling) {
            (Receptance::TransferMatrix(tm), _) => tm.transmission(lambda),
            (_, Some(m)) => m.at(lambda).0,
            _ => c64::new(1.0, 0.0),
        }
    }
}

impl TransferMatrix {
    /// (EA*γ tanh γℓ, tanh γℓ/(EA*γ), γℓ) of each section at λ, top to bit.
    fn section_terms(&self, lambda: c64) -> impl Iterator<Item = (c64, c64, c64)> + '_ {
        let one = c64::new(1.0, 0.0);
        let kv = one + lambda * self.damping.stiffness_rate;
        let g2c2 = lambda * (lambda + self.damping.mass_rate) / kv;
        self.sections.iter().map(move |s| {
            let gamma2 = g2c2 / s.speed_squared;
            let x = gamma2.sqrt() * s.length;
            let t = tanh_over_x(x);
            let z = kv * s.stiffness;
            (z * gamma2 * s.length * t, t * s.length / z, x)
        })
    }

    /// The bit flexibility with the top held by an impedance z: w = 1/z at the top, in
    /// homogeneous coordinates w = num/den (normalized per section).
    fn with_top(&self, lambda: c64, z: c64) -> c64 {
        let (mut num, mut den) = (c64::new(1.0, 0.0), z);
        for (stiff, flex, _) in self.section_terms(lambda) {
            let (n, d) = (num + flex * den, den + stiff * num);
            let scale = n.norm().max(d.norm());
            (num, den) = if scale > 0.0 && scale.is_finite() {
                (n / scale, d / scale)
            } else {
                (n, d)
            };
        }
        num / den
    }

    /// K_top = −y at the top, y = N/u carried up from the free bit (y = 0).
    fn top_stiffness(&self, lambda: c64) -> c64 {
        let one = c64::new(1.0, 0.0);
        let terms: Vec<(c64, c64, c64)> = self.section_terms(lambda).collect();
        let mut y = c64::new(0.0, 0.0);
        for &(stiff, flex, _) in terms.iter().rev() {
            y = (y - stiff) / (one - y * flex);
        }
        -y
    }

    /// P = u_bit/u_top with a free bit: Π over the sections of u_bottom/u_top =
    /// 1/(cosh γℓ (1 − y_bottom tanh γℓ/(EA*γ))).
    fn transmission(&self, lambda: c64) -> c64 {
        let one = c64::new(1.0, 0.0);
        let terms: Vec<(c64, c64, c64)> = self.section_terms(lambda).collect();
        let (mut y, mut p) = (c64::new(0.0, 0.0), one);
        for &(stiff, flex, x) in terms.iter().rev() {
            p /= x.cosh() * (one - y * flex);
            y = (y - stiff) / (one - y * flex);
        }
        p
    }
}

/// A receptance at the bit.
#[derive(Debug, Clone)]
pub enum Receptance {
    /// βᵀ(λ²M + λC + K)⁻¹β of a finite set of generalized coordinates.
    Coordinates(Coordinates),
    /// Modal sum with the residual-flexibility correction.
    ModalSum(ModalSum),
    /// The exact receptance of a stepped string with field-equation damping.
    TransferMatrix(TransferMatrix),
    /// The exact torsional receptance of a string whose top is held by an impedance.
    Driven(Box<Driven>),
}

impl Receptance {
    /// R(λ).
    pub fn at(&self, lambda: c64) -> c64 {
        match self {
            Receptance::Coordinates(c) => c.at(lambda),
            Receptance::ModalSum(m) => m.at(lambda),
            Receptance::TransferMatrix(t) => t.at(lambda),
            Receptance::Driven(d) => d.at(lambda),
        }
    }

    /// P(λ) of a driven top ([`Driven::transmission`]), None for the other kinds.
    pub fn transmission(&self, lambda: c64) -> Option<c64> {
        match self {
            Receptance::Driven(d) => Some(d.transmission(lambda)),
            _ => None,
        }
    }
}

/// A receptance with the resonances of its band.
#[derive(Debug, Clone)]
pub struct BitReceptance {
    /// The receptance.
    pub receptance: Receptance,
    /// Resonances below the band's top, by increasing frequency.
    pub resonances: Vec<Resonance>,
    /// Top of the band where the loops can matter [rad/s].
    pub band_top: f64,
}

impl BitReceptance {
    /// R(λ).
    pub fn at(&self, lambda: c64) -> c64 {
        self.receptance.at(lambda)
    }

    /// The receptance of generalized coordinates (band top: 3 × the highest resonance).
    pub fn of_coordinates(c: Coordinates) -> Self {
        let mut resonances = c.resonances();
        resonances.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
        let band_top = 3.0 * resonances.last().map_or(0.0, |r| r.frequency);
        Self {
            receptance: Receptance::Coordinates(c),
            resonances,
            band_top,
        }
    }

    /// The poles of R(λ) (with multiplicity): for coordinates and modal sums every term's;
    /// for transfer matrices those of the band's resonances, λ² + bλ + ω_k² = 0 with b the
    /// bandwidth (exact for mass- and stiffness-proportional damping), and the rigid-body
    /// poles of a free top.
    pub fn poles(&self) -> Vec<c64> {
        let mut out = Vec::new();
        let mut quadratic = |m: f64, c: f64, k: f64| {
            let disc = c64::new(c * c - 4.0 * m * k, 0.0).sqrt();
            out.push((c64::new(-c, 0.0) + disc) / (2.0 * m));
            out.push((c64::new(-c, 0.0) - disc) / (2.0 * m));
        };
        // with a driven top, the poles of R·Q (see `Driven`): the clamped string's
        let (receptance, resonances) = match &self.receptance {
            Receptance::Driven(d) => (&d.clamped, &d.clamped_resonances[..]),
            r => (r, &self.resonances[..]),
        };
        match receptance {
            Receptance::Coordinates(co) if co.damping_diag.is_none() => {
                return co.pencil_eigenvalues();
            }
            Receptance::Coordinates(co) => {
                for i in 0..co.mass.len() {
                    if co.beta[i] != 0.0 && co.mass[i] > 0.0 {
                        let c = co.damping_diag.as_ref().map_or(0.0, |d| d[i]);
                        quadratic(co.mass[i], c, co.stiffness[i]);
                    }
                }
            }
            Receptance::ModalSum(ms) => {
                if let Some((m, c)) = ms.rigid {
                    quadratic(m, c, 0.0);
                }
                for t in &ms.terms {
                    quadratic(1.0, t.rate, t.omega * t.omega);
                }
            }
            Receptance::TransferMatrix(tm) => {
                if !tm.top_fixed {
                    quadratic(1.0, tm.damping.mass_rate, 0.0);
                }
                for r in resonances {
                    quadratic(1.0, r.bandwidth, r.frequency * r.frequency);
                }
            }
            Receptance::Driven(_) => {}
        }
        out
    }

    /// P(λ) = φ_bit/θ_top with a free bit ([`Driven::transmission`]) of a driven top, None
    /// for the other kinds (a clamped top does not move).
    pub fn transmission(&self, lambda: c64) -> Option<c64> {
        match &self.receptance {
            Receptance::Driven(d) => Some(d.transmission(lambda)),
            _ => None,
        }
    }

    /// Q(λ) = Z(λ) + K_top(λ) of a driven top ([`Driven::top_factor`]), None otherwise:
    /// F·Q has the poles of [`BitReceptance::poles`] and the zeros of F.
    pub fn top_factor(&self, lambda: c64) -> Option<c64> {
        match &self.receptance {
            Receptance::Driven(d) => Some(d.top_factor(lambda)),
            _ => None,
        }
    }

    /// Number of modes a modal sum keeps (None for the other kinds).
    pub fn modal_sum_modes(&self) -> Option<usize> {
        match &self.receptance {
            Receptance::ModalSum(m) => Some(m.modes()),
            _ => None,
        }
    }
}

/// Which receptance: family, and what damps it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StringDamping {
    /// Modal damping ratio ζ of every elastic mode, and the rigid-body drag c_r.
    ModalRatio {
        /// ζ [-]
        ratio: f64,
        /// c_r [N·s/m]
        rigid_body_drag: f64,
    },
    /// A field equation.
    Field(FieldDamping),
}

impl StringDamping {
    /// The damping of the axial (`axial`) or torsional family under a parameter set's law.
    pub fn of(d: &crate::params::Damping, axial: bool) -> Self {
        use crate::params::Damping;
        match (d.field(), d) {
            (Some((a, t)), _) => StringDamping::Field(if axial { a } else { t }),
            (
                None,
                &Damping::Modal {
                    axial_ratio,
                    torsional_ratio,
                    rigid_body_drag,
                },
            ) => StringDamping::ModalRatio {
                ratio: if axial { axial_ratio } else { torsional_ratio },
                rigid_body_drag,
            },
            (None, _) => unreachable!("field() covers every model but the modal one"),
        }
    }
}

/// Static flexibility at the bit without the rigid-body motion: (1/m²)∫μ²/EA dx for the
/// free–free bar (μ(x) the mass above x), Σ ℓ/(EA) or Σ ℓ/(GJ) with a fixed top.
pub fn static_flexibility(sections: &[SectionProps], family: Family) -> f64 {
    match family {
        Family::AxialFreeFree => {
            let m: f64 = sections.iter().map(|s| s.density * s.area * s.length).sum();
            let mut above = 0.0;
            let mut integral = 0.0;
            for s in sections {
                let (rho_a, l) = (s.density * s.area, s.length);
                // ∫_0^ℓ (M + ρA s)² ds = M²ℓ + MρAℓ² + (ρA)²ℓ³/3
                integral +=
                    (above * above * l + above * rho_a * l * l + rho_a * rho_a * l * l * l / 3.0)
                        / (s.youngs_modulus * s.area);
                above += rho_a * l;
            }
            integral / (m * m)
        }
        Family::AxialFixedFree => sections
            .iter()
            .map(|s| s.length / (s.youngs_modulus * s.area))
            .sum(),
        Family::TorsionalFixedFree => sections
            .iter()
            .map(|s| s.length / (s.shear_modulus * s.polar_moment))
            .sum(),
    }
}

/// Errors of the exact receptances.
#[derive(Debug, thiserror::Error)]
pub enum ReceptanceError {
    #[error(transparent)]
    /// The modes the receptance needs could not be computed.
    Modes(#[from] ModesError),
    /// Undamped modes: resonance peaks on the imaginary axis, no band end.
    #[error(
        "route \"exact\" cannot be combined with undamped {family} modes (damping {damping}): \
         the bit receptance has poles on the imaginary axis and the band of the bit loops has no \
         end; accepted: a damping ratio or rate > 0 for every family, or --route modal with fixed \
         mode counts (model.axial_modes, model.torsional_modes)"
    )]
    Undamped {
        /// The family (`axial` or `torsional`).
        family: &'static str,
        /// The damping setting, as text.
        damping: String,
    },
    /// The quasi-static depth of cut with the continuous string.
    #[error(
        "route \"exact\" cannot be combined with model.regenerative = false: with the \
         quasi-static depth of cut the loop gain grows with frequency (E = λτ0), and the cut's \
         negative torsional damping −r τ0 k_T meets every high mode of the continuous string with \
         the same strength, so the band of the bit loops has no end; accepted: \
         model.regenerative = true, or --route modal (the finite-mode model, whose answer then \
         depends on its mode count)"
    )]
    QuasiStatic,
    /// The band where the loops matter does not end within [`MAX_EXACT_MODES`] modes.
    #[error(
        "route \"exact\": the {family} modes stay within reach of the bit loops up to \
         {frequency:.0} rad/s ({modes} modes computed) — {why}; accepted: {accepted}"
    )]
    BandTooWide {
        /// The family (`axial` or `torsional`).
        family: &'static str,
        /// Why the band does not end, for this damping.
        why: &'static str,
        /// What would make it end.
        accepted: &'static str,
        /// The highest frequency reached [rad/s].
        frequency: f64,
        /// The number of modes computed.
        modes: usize,
    },
}

/// What a set with modal damping ratios can change when its band has no end.
const MODAL_BAND_ACCEPTED: &str = "larger modal damping ratios (damping.axial_ratio, \
     damping.torsional_ratio), or --route modal with fixed mode counts";

/// Why the band of the bit loops has no end under `damping`, and what would end it.
fn band_refusal(damping: StringDamping, family: Family) -> (&'static str, &'static str) {
    match damping {
        StringDamping::Field(f)
            if f.stiffness_rate == 0.0 && matches!(family, Family::TorsionalFixedFree) =>
        {
            (
                "with mass-proportional torsional damping (damping.torsional_rate, modal ratio \
                 α/(2ω)) the friction loop tends at high frequency to the bit's dashpot against \
                 the undamped string, and its roots form an infinite chain; the chain's real part \
                 has a closed form for one and two sections \
                 (docs/model.md#mass-proportional-damping-the-high-frequency-chain, \
                 drillstab::friction_chain), which the exact route does not use yet",
                "damping.model = \"rayleigh\" with a stiffness rate > 0, modal damping ratios \
                 (damping.model = \"modal\"), or --route modal with fixed mode counts",
            )
        }
        StringDamping::ModalRatio { .. } => (
            "the cutting and velocity-weakening gains are large against the modal damping \
             (a stiff rock contact: every mode's resonance peak stays above the band's gain)",
            MODAL_BAND_ACCEPTED,
        ),
        StringDamping::Field(_) => (
            "with damping that falls off with frequency (mass-proportional: ratio α/(2ω)) the \
             velocity-weakening and cutting gains keep every high mode near instability, so the \
             continuous string has no band limit",
            "add stiffness-proportional damping (damping.model = \"rayleigh\" with a stiffness \
             rate > 0), modal damping ratios, or --route modal with fixed mode counts",
        ),
    }
}

fn family_name(family: Family) -> &'static str {
    match family {
        Family::AxialFreeFree => "free-free axial",
        Family::AxialFixedFree => "fixed-free axial",
        Family::TorsionalFixedFree => "torsional",
    }
}

/// Bandwidth 2ζω of mode ω under the damping.
pub fn bandwidth(damping: StringDamping, omega: f64) -> f64 {
    match damping {
        StringDamping::ModalRatio { ratio, .. } => 2.0 * ratio * omega,
        StringDamping::Field(f) => f.mass_rate + f.stiffness_rate * omega * omega,
    }
}

/// The modes of `family` up to the top of the band: computed in doubling batches until a
/// whole octave of modes has peak loop gain gain(ω)·φ/(bandwidth·ω) below `threshold`.
/// Returns the modes and the band top (the start of that octave): 1.5 × the last mode whose
/// peak gain reaches the threshold, at least 2 × the first mode.
pub fn band_modes(
    sections: &[SectionProps],
    family: Family,
    damping: StringDamping,
    gain: &dyn Fn(f64) -> f64,
    threshold: f64,
) -> Result<(ModeSet, f64), ReceptanceError> {
    if bandwidth(damping, 1.0) <= 0.0 && bandwidth(damping, 1e3) <= 0.0 {
        return Err(ReceptanceError::Undamped {
            family: family_name(family),
            damping: match damping {
                StringDamping::ModalRatio { ratio, .. } => {
                    format!("model \"modal\", ratio {ratio}")
                }
                StringDamping::Field(f) => format!(
                    "mass rate {} 1/s, stiffness rate {} s",
                    f.mass_rate, f.stiffness_rate
                ),
            },
        });
    }
    let mut count = 16;
    loop {
        let set = ModeSet::compute(sections, family, count)?;
        let peak = |m: &crate::modes::Mode| {
            let bw = bandwidth(damping, m.omega).max(1e-6 * m.omega);
            gain(m.omega) * m.bit * m.bit / m.modal_mass / (bw * m.omega)
        };
        // the last mode whose peak gain is not small
        let last_loud = set.modes.iter().rposition(|m| peak(m) >= threshold);
        let top = match last_loud {
            Some(i) => set.modes[i].omega,
            None => 0.0,
        };
        let highest = set.modes.last().map_or(0.0, |m| m.omega);
        let first = set.modes.first().map_or(0.0, |m| m.omega);
        let band_top = (1.5 * top).max(2.0 * first);
        if highest >= 2.0 * band_top {
            return Ok((set, band_top));
        }
        if count >= MAX_EXACT_MODES {
            let (why, accepted) = band_refusal(damping, family);
            return Err(ReceptanceError::BandTooWide {
                family: family_name(family),
                why,
                accepted,
                frequency: highest,
                modes: count,
            });
        }
        count = (count * 2).min(MAX_EXACT_MODES);
    }
}

fn resonances_of(set: &ModeSet, damping: StringDamping, band_top: f64) -> Vec<Resonance> {
    set.modes
        .iter()
        .filter(|m| m.omega <= band_top)
        .map(|m| Resonance {
            frequency: m.omega,
            bandwidth: bandwidth(damping, m.omega),
            participation: m.bit * m.bit / m.modal_mass,
        })
        .collect()
}

/// The modal sum of the first `k` modes of `set` and one tail term for the rest,
/// φ_r/(λ² + c_rλ + ω_r²), matched to the tail's Taylor series at λ = 0:
/// φ_r/ω_r² = G − Σ_{j≤k} φ_j/ω_j² (the residual flexibility), φ_r/ω_r⁴ = Σ_{j>k} φ_j/ω_j⁴
/// and φ_r c_r/ω_r⁴ = Σ_{j>k} φ_j c_j/ω_j⁴ (the tail sums over the modes of `set` beyond k,
/// whose terms fall like j⁻⁴). The constant-only correction leaves an O(λ) error from the
/// tail's damping; matching it and the λ² term leaves O(λ³/ω_k³).
fn modal_sum(
    set: &ModeSet,
    k: usize,
    damping: StringDamping,
    g: f64,
    rigid: Option<(f64, f64)>,
) -> ModalSum {
    let term = |m: &crate::modes::Mode| ModalTerm {
        participation: m.bit * m.bit / m.modal_mass,
        rate: bandwidth(damping, m.omega),
        omega: m.omega,
    };
    let mut terms: Vec<ModalTerm> = set.modes[..k].iter().map(term).collect();
    let kept: f64 = terms
        .iter()
        .map(|t| t.participation / (t.omega * t.omega))
        .sum();
    let g_res = g - kept;
    let (mut s4, mut sc) = (0.0, 0.0);
    for t in set.modes[k..].iter().map(term) {
        let w4 = t.omega.powi(4);
        s4 += t.participation / w4;
        sc += t.participation * t.rate / w4;
    }
    let mut residual = g_res;
    if g_res > 0.0 && s4 > 0.0 {
        let w2 = g_res / s4;
        terms.push(ModalTerm {
            participation: g_res * w2,
            rate: sc * w2 / g_res,
            omega: w2.sqrt(),
        });
        residual = 0.0;
    }
    ModalSum {
        rigid,
        terms,
        kept: k,
        residual,
    }
}

/// [`exact`] with the torsional top held by an impedance (`top`, None = clamped): the
/// [`Driven`] receptance, whose resonances for the grids are the clamped string's, the free
/// string's and the top drive's on the rigid string, J λ² + (c + ...)λ + k with J the top's
/// plus the string's inertia.
pub fn exact_with_top(
    sections: &[SectionProps],
    family: Family,
    damping: StringDamping,
    gain: &dyn Fn(f64) -> f64,
    top: Option<TopImpedance>,
) -> Result<BitReceptance, ReceptanceError> {
    let Some(top) = top.filter(|_| family == Family::TorsionalFixedFree) else {
        return exact(sections, family, damping, gain);
    };
    let (mut set, band_top) = band_modes(sections, family, damping, gain, BAND_GAIN)?;
    let mut clamped = clamped_receptance(sections, family, damping, &mut set, band_top)?;
    let clamped_resonances = resonances_of(&set, damping, band_top);
    let coupling = match &mut clamped {
        Receptance::ModalSum(ms) => {
            let (sum, coupling) =
                converged_coupling(sections, damping, &mut set, band_top, ms, top)?;
            *ms = sum;
            Some(coupling)
        }
        _ => None,
    };
    let mut resonances = clamped_resonances.clone();
    // the string with a free top: the axial free-free problem with (G, J) for (E, A)
    let swapped: Vec<SectionProps> = sections
        .iter()
        .map(|s| SectionProps {
            youngs_modulus: s.shear_modulus,
            area: s.polar_moment,
            ..*s
        })
        .collect();
    let in_band = set.modes.iter().filter(|m| m.omega <= band_top).count();
    let free = ModeSet::compute(&swapped, Family::AxialFreeFree, in_band + 2)?;
    resonances.extend(resonances_of(&free, damping, band_top));
    let inertia: f64 = sections
        .iter()
        .map(|s| s.density * s.polar_moment * s.length)
        .sum();
    let (m, c, k) = (top.inertia + inertia, top.damping, top.stiffness);
    if k > 0.0 {
        resonances.push(Resonance {
            frequency: (k / m).sqrt(),
            bandwidth: c / m,
            participation: 1.0 / m,
        });
    }
    resonances.retain(|r| r.frequency.is_finite() && r.frequency > 0.0);
    resonances.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(BitReceptance {
        receptance: Receptance::Driven(Box::new(Driven {
            top,
            clamped,
            clamped_resonances,
            coupling,
        })),
        resonances,
        band_top,
    })
}

/// The modal sum and the coupling sums of [`Driven`], K doubled from the clamped sum's
/// until P and K_top on the band change by less than [`MODAL_SUM_TOLERANCE`] (relative to
/// their largest value there).
fn converged_coupling(
    sections: &[SectionProps],
    damping: StringDamping,
    set: &mut ModeSet,
    band_top: f64,
    clamped: &ModalSum,
    top: TopImpedance,
) -> Result<(ModalSum, ModalCoupling), ReceptanceError> {
    let family = Family::TorsionalFixedFree;
    let samples = band_samples(set, band_top);
    let g = static_flexibility(sections, family);
    let mut k = clamped.kept.max(8);
    let mut coarse = (clamped.clone(), modal_coupling(sections, set, k, damping));
    loop {
        if set.modes.len() < 16 * k {
            *set = ModeSet::compute(sections, family, 16 * k)?;
        }
        let fine = (
            modal_sum(set, 2 * k, damping, g, None),
            modal_coupling(sections, set, 2 * k, damping),
        );
        let r = |(a, m): &(ModalSum, ModalCoupling), l: c64| {
            let (p, q) = m.at(l);
            a.at(l) + p * p / (top.at(l) + q)
        };
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for &l in &samples {
            let f = r(&fine, l);
            diff = diff.max((f - r(&coarse, l)).norm());
            size = size.max(f.norm());
        }
        if diff <= MODAL_SUM_TOLERANCE * size {
            return Ok(coarse);
        }
        if 16 * k >= MAX_EXACT_MODES {
            return Err(ReceptanceError::BandTooWide {
                family: family_name(family),
                why: "the receptance with the top drive does not converge within that many modes",
                accepted: MODAL_BAND_ACCEPTED,
                frequency: set.modes.last().map_or(0.0, |m| m.omega),
                modes: 2 * k,
            });
        }
        k *= 2;
        coarse = fine;
    }
}

/// The sums of [`Driven`] over the first `kept` modes of `set` (clamped-top torsion).
fn modal_coupling(
    sections: &[SectionProps],
    set: &ModeSet,
    kept: usize,
    damping: StringDamping,
) -> ModalCoupling {
    let gj_top = sections
        .first()
        .map_or(0.0, |s| s.shear_modulus * s.polar_moment);
    let (mut rest_c, mut flex_c, mut rest_j, mut flex_j) = (1.0, 0.0, 0.0, 0.0);
    // p_s = ∫ I/GJ and k_s = ∫ I²/GJ, I(x) the inertia below x, section by section up
    let (mut below, mut p_s, mut k_s) = (0.0, 0.0, 0.0);
    for s in sections.iter().rev() {
        let (rho_j, l, gj) = (
            s.density * s.polar_moment,
            s.length,
            s.shear_modulus * s.polar_moment,
        );
        p_s += (below * l + rho_j * l * l / 2.0) / gj;
        k_s += (below * below * l + below * rho_j * l * l + rho_j * rho_j * l * l * l / 3.0) / gj;
        below += rho_j * l;
    }
    let mut terms = Vec::with_capacity(kept);
    for (i, m) in set.modes[..kept.min(set.modes.len())].iter().enumerate() {
        let w2 = m.omega * m.omega;
        let s_k = gj_top * set.slope(i, 0.0) / w2;
        let (c, j) = (s_k * m.bit / m.modal_mass, s_k * s_k / m.modal_mass);
        rest_c -= c;
        flex_c += c / w2;
        rest_j += j;
        flex_j += j / w2;
        terms.push([c, j, bandwidth(damping, m.omega), m.omega]);
    }
    ModalCoupling {
        terms,
        transmission_rest: rest_c,
        transmission_flexibility: p_s - flex_c,
        inertia_rest: below - rest_j,
        inertia_flexibility: k_s - flex_j,
    }
}

/// The exact bit receptance of one family of the stepped string `sections` (top to bit).
///
/// `gain(ω)` is the loop gain per unit receptance at frequency ω ([`LoopGains`]); the band
/// ends where every mode's resonance peak times the gain is below [`BAND_GAIN`].
pub fn exact(
    sections: &[SectionProps],
    family: Family,
    damping: StringDamping,
    gain: &dyn Fn(f64) -> f64,
) -> Result<BitReceptance, ReceptanceError> {
    let (mut set, band_top) = band_modes(sections, family, damping, gain, BAND_GAIN)?;
    let resonances = resonances_of(&set, damping, band_top);
    let receptance = clamped_receptance(sections, family, damping, &mut set, band_top)?;
    Ok(BitReceptance {
        receptance,
        resonances,
        band_top,
    })
}

/// The transfer-matrix receptance of `family` under field damping (no modes needed).
fn transfer_matrix(
    sections: &[SectionProps],
    family: Family,
    field: FieldDamping,
) -> TransferMatrix {
    let axial = !matches!(family, Family::TorsionalFixedFree);
    TransferMatrix {
        sections: sections
            .iter()
            .map(|s| {
                let (stiff, modulus) = if axial {
                    (s.youngs_modulus * s.area, s.youngs_modulus)
                } else {
                    (s.shear_modulus * s.polar_moment, s.shear_modulus)
                };
                FieldSection {
                    length: s.length,
                    stiffness: stiff,
                    speed_squared: modulus / s.density,
                }
            })
            .collect(),
        top_fixed: !matches!(family, Family::AxialFreeFree),
        damping: field,
    }
}

/// The receptance of `family` of a field-damped string by transfer matrices alone, with
/// the torsional top held by `top` (None: the family's own top): no modes and no band, so
/// an undamped string is accepted (its values on λ = iω are finite between resonances).
/// For evaluation only (`drillstab response`): it lists no resonances, so the root counts
/// cannot use it; [`exact_with_top`] is the route's receptance.
pub fn field_receptance(
    sections: &[SectionProps],
    family: Family,
    field: FieldDamping,
    top: Option<TopImpedance>,
) -> Receptance {
    let tm = Receptance::TransferMatrix(transfer_matrix(sections, family, field));
    match top.filter(|_| family == Family::TorsionalFixedFree) {
        None => tm,
        Some(top) => Receptance::Driven(Box::new(Driven {
            top,
            clamped: tm,
            clamped_resonances: Vec::new(),
            coupling: None,
        })),
    }
}

/// The receptance of `family` with its own top condition (free axial, fixed axial, clamped
/// torsional top): transfer matrices for field damping, else the converged modal sum over
/// `set` (which grows as needed).
fn clamped_receptance(
    sections: &[SectionProps],
    family: Family,
    damping: StringDamping,
    set: &mut ModeSet,
    band_top: f64,
) -> Result<Receptance, ReceptanceError> {
    Ok(match damping {
        StringDamping::Field(field) => {
            Receptance::TransferMatrix(transfer_matrix(sections, family, field))
        }
        StringDamping::ModalRatio {
            rigid_body_drag, ..
        } => {
            let g = static_flexibility(sections, family);
            let rigid = matches!(family, Family::AxialFreeFree).then(|| {
                let m: f64 = sections.iter().map(|s| s.density * s.area * s.length).sum();
                (m, rigid_body_drag)
            });
            Receptance::ModalSum(converged_modal_sum(
                sections, family, damping, g, rigid, set, band_top,
            )?)
        }
    })
}

/// Points of the band [0, band_top] where a modal sum is compared: every resonance and the
/// midpoints between them, plus a uniform set.
fn band_samples(set: &ModeSet, band_top: f64) -> Vec<c64> {
    let mut w: Vec<f64> = set
        .modes
        .iter()
        .filter(|m| m.omega <= band_top)
        .map(|m| m.omega)
        .collect();
    let n = w.len();
    for i in 1..n {
        w.push(0.5 * (w[i - 1] + w[i]));
    }
    w.extend((1..=64).map(|i| band_top * i as f64 / 64.0));
    w.into_iter().map(|x| c64::new(0.0, x)).collect()
}

/// The modal sum, K doubled from the modes of the band until R on the band changes by less
/// than [`MODAL_SUM_TOLERANCE`] (relative to max |R| there); the K-term sum is kept.
fn converged_modal_sum(
    sections: &[SectionProps],
    family: Family,
    damping: StringDamping,
    g: f64,
    rigid: Option<(f64, f64)>,
    set: &mut ModeSet,
    band_top: f64,
) -> Result<ModalSum, ReceptanceError> {
    let samples = band_samples(set, band_top);
    let mut k = set.modes.len().max(8);
    loop {
        if set.modes.len() < 16 * k {
            *set = ModeSet::compute(sections, family, 16 * k)?;
        }
        // compared without the rigid-body term, which both share exactly
        let coarse = modal_sum(set, k, damping, g, None);
        let fine = modal_sum(set, 2 * k, damping, g, None);
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for &l in &samples {
            let f = fine.at(l);
            diff = diff.max((f - coarse.at(l)).norm());
            size = size.max(f.norm());
        }
        if diff <= MODAL_SUM_TOLERANCE * size {
            // the K-term sum is within the tolerance of the 2K-term one, which is itself
            // within a quarter of that of the limit (the error falls at least like 1/K²)
            return Ok(ModalSum { rigid, ..coarse });
        }
        if 16 * k >= MAX_EXACT_MODES {
            return Err(ReceptanceError::BandTooWide {
                family: family_name(family),
                why: "the modal sum with its tail term does not converge within that many modes",
                accepted: MODAL_BAND_ACCEPTED,
                frequency: set.modes.last().map_or(0.0, |m| m.omega),
                modes: 2 * k,
            });
        }
        k *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pipe(length: f64) -> SectionProps {
        let (od, id) = (0.127f64, 0.1086f64);
        let area = std::f64::consts::PI / 4.0 * (od * od - id * id);
        let polar = std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4));
        SectionProps {
            length,
            area,
            polar_moment: polar,
            youngs_modulus: 210e9,
            shear_modulus: 79e9,
            density: 7850.0,
        }
    }

    fn undamped() -> FieldDamping {
        FieldDamping {
            mass_rate: 0.0,
            stiffness_rate: 0.0,
        }
    }

    fn rel(a: c64, b: c64) -> f64 {
        (a - b).norm() / b.norm()
    }

    fn field(sections: &[SectionProps], top_fixed: bool, d: FieldDamping) -> TransferMatrix {
        let tm = exact(
            sections,
            if top_fixed {
                Family::AxialFixedFree
            } else {
                Family::AxialFreeFree
            },
            StringDamping::Field(FieldDamping {
                mass_rate: 1.0,
                stiffness_rate: 0.0,
            }),
            &|_| 1.0,
        )
        .unwrap();
        match tm.receptance {
            Receptance::TransferMatrix(mut t) => {
                t.damping = d;
                t
            }
            _ => unreachable!(),
        }
    }

    /// docs/validation.md#v7-one-uniform-section-exact-receptances: one uniform section, no damping: coth(γL)/(EAγ) with a free top,
    /// tanh(γL)/(EAγ) with a fixed top, γ = λ/c, to 1e-12 relative.
    #[test]
    fn v7_uniform_section_closed_forms() {
        let s = pipe(1000.0);
        let ea = s.youngs_modulus * s.area;
        let c = (s.youngs_modulus / s.density).sqrt();
        let one = c64::new(1.0, 0.0);
        for lambda in [c64::new(0.3, 2.0), c64::new(0.0, 5.0)] {
            let gl = lambda / c * s.length;
            let tanh = (one - (-2.0 * gl).exp()) / (one + (-2.0 * gl).exp());
            let free = one / tanh / (lambda / c * ea);
            let fixed = tanh / (lambda / c * ea);
            let r_free = field(&[s], false, undamped()).at(lambda);
            let r_fixed = field(&[s], true, undamped()).at(lambda);
            assert!(rel(r_free, free) < 1e-12, "{r_free} vs {free}");
            assert!(rel(r_fixed, fixed) < 1e-12, "{r_fixed} vs {fixed}");
        }
    }

    /// The real-arithmetic path on the imaginary axis equals the complex sum.
    #[test]
    fn modal_sum_on_the_axis_equals_the_complex_sum() {
        let s = [pipe(1000.0)];
        let set = ModeSet::compute(&s, Family::AxialFreeFree, 64).unwrap();
        let d = StringDamping::ModalRatio {
            ratio: 0.1,
            rigid_body_drag: 50.0,
        };
        let g = static_flexibility(&s, Family::AxialFreeFree);
        let sum = modal_sum(&set, 16, d, g, Some((1e4, 50.0)));
        for w in [0.3, 7.0, 55.5, 400.0] {
            let l = c64::new(0.0, w);
            let mut complex =
                c64::new(sum.residual, 0.0) + c64::new(1.0, 0.0) / (l * l * 1e4 + l * 50.0);
            for t in &sum.terms {
                complex += c64::new(t.participation, 0.0)
                    / (l * l + l * t.rate + c64::new(t.omega * t.omega, 0.0));
            }
            assert!(rel(sum.at(l), complex) < 1e-13);
        }
    }

    /// Splitting a section in two changes nothing (the transfer matrices compose).
    #[test]
    fn split_section_is_the_same_string() {
        let d = FieldDamping {
            mass_rate: 0.4,
            stiffness_rate: 1e-3,
        };
        let whole = field(&[pipe(1000.0)], false, d);
        let split = field(&[pipe(300.0), pipe(700.0)], false, d);
        for lambda in [c64::new(0.1, 3.0), c64::new(-0.2, 40.0), c64::new(2.0, 0.5)] {
            assert!(rel(split.at(lambda), whole.at(lambda)) < 1e-12);
        }
    }

    /// The static limits: free top R ≈ 1/(mλ² + αmλ) + G_a as λ → 0, fixed top R → L/EA.
    #[test]
    fn static_limits_match_the_static_flexibility() {
        let s = [pipe(1000.0), {
            let mut b = pipe(200.0);
            b.area = 1.9078e-2;
            b
        }];
        let m: f64 = s.iter().map(|x| x.density * x.area * x.length).sum();
        let g = static_flexibility(&s, Family::AxialFreeFree);
        let lambda = c64::new(1e-4, 0.0);
        let r = field(&s, false, undamped()).at(lambda);
        let elastic = r - c64::new(1.0, 0.0) / (lambda * lambda * m);
        assert!(rel(elastic, c64::new(g, 0.0)) < 1e-6, "{elastic} vs {g}");
        let fixed = field(&s, true, undamped()).at(lambda);
        let gf = static_flexibility(&s, Family::AxialFixedFree);
        assert!(rel(fixed, c64::new(gf, 0.0)) < 1e-6);
    }

    /// The modal sum converges to the transfer-matrix receptance: like 1/K without the
    /// residual correction, much faster with it (undamped string, λ off the poles).
    #[test]
    fn modal_sum_converges_to_the_transfer_matrix() {
        let s = [pipe(1000.0)];
        let exact_r = field(&s, false, undamped());
        let g = static_flexibility(&s, Family::AxialFreeFree);
        let m: f64 = s[0].density * s[0].area * s[0].length;
        let set = ModeSet::compute(&s, Family::AxialFreeFree, 512).unwrap();
        let none = StringDamping::ModalRatio {
            ratio: 0.0,
            rigid_body_drag: 0.0,
        };
        let lambda = c64::new(0.3, 2.0);
        let target = exact_r.at(lambda);
        let err = |k: usize, corrected: bool| {
            let mut sum = modal_sum(&set, k, none, g, Some((m, 0.0)));
            if !corrected {
                sum.terms.truncate(k);
                sum.residual = 0.0;
            }
            rel(sum.at(lambda), target)
        };
        let (e16, e64) = (err(16, false), err(64, false));
        // O(1/K): quadrupling K divides the error by about 4
        assert!((e16 / e64 - 4.0).abs() < 0.5, "{e16} {e64}");
        let (c16, c64_) = (err(16, true), err(64, true));
        assert!(c16 < e16 / 50.0, "{c16} vs {e16}");
        // with the matched tail term: at round-off already from K = 16 here
        assert!(c16 < 1e-9 && c64_ < 1e-9, "{c16} {c64_}");
    }

    fn torsional_tm(sections: &[SectionProps]) -> TransferMatrix {
        let rec = exact(
            sections,
            Family::TorsionalFixedFree,
            StringDamping::Field(FieldDamping {
                mass_rate: 1.0,
                stiffness_rate: 0.0,
            }),
            &|_| 1.0,
        )
        .unwrap();
        match rec.receptance {
            Receptance::TransferMatrix(mut t) => {
                t.damping = undamped();
                t
            }
            _ => unreachable!(),
        }
    }

    fn zeta_of(s: &SectionProps) -> f64 {
        crate::boundary::characteristic_impedance(s)
    }

    /// docs/validation.md: a matched termination absorbs torsional waves. One uniform
    /// undamped pipe, J_td = 0, k_i = 0, k_p = ζ: R_t(iω) = 1/(iωζ) at every ω (to 1e-9).
    #[test]
    fn matched_top_absorbs_torsional_waves() {
        let s = pipe(3000.0);
        let tm = torsional_tm(&[s]);
        let zeta = zeta_of(&s);
        let top = TopImpedance {
            inertia: 0.0,
            damping: zeta,
            stiffness: 0.0,
        };
        for w in [0.05, 1.0, 2.6, 7.3, 40.0, 333.0] {
            let l = c64::new(0.0, w);
            let r = tm.with_top(l, top.at(l));
            let want = c64::new(1.0, 0.0) / (l * zeta);
            assert!(rel(r, want) < 1e-9, "ω = {w}: {r} vs {want}");
        }
        // and the transmission is a pure delay: |P(iω)| = 1 … not with a free bit, where
        // the wave reflects: P = 1/cos(ωL/c) for an undamped uniform shaft
        let c = (s.shear_modulus / s.density).sqrt();
        for w in [0.3, 1.7] {
            let p = tm.transmission(c64::new(0.0, w));
            let want = 1.0 / (w * s.length / c).cos();
            assert!(
                (p - c64::new(want, 0.0)).norm() < 1e-9 * want.abs(),
                "{p} vs {want}"
            );
        }
    }

    /// A lumped bit inertia J_b below a matched pipe: R_t = 1/(J_bλ² + ζλ), so the friction
    /// loop 1 + λ c_μ R_t has its root at λ = −(ζ + c_μ)/J_b: unstable exactly where
    /// K_f|μ'| = −c_μ > ζ (the soft-speed principle). The inertia is a short stiff section.
    #[test]
    fn friction_loop_on_a_matched_pipe_is_unstable_beyond_the_impedance() {
        let s = pipe(3000.0);
        let j_b = 400.0;
        let bit = SectionProps {
            length: 0.01,
            shear_modulus: 79e9 * 1e6,
            density: j_b / (s.polar_moment * 0.01),
            ..s
        };
        let tm = torsional_tm(&[s, bit]);
        let zeta = zeta_of(&s);
        let top = TopImpedance {
            inertia: 0.0,
            damping: zeta,
            stiffness: 0.0,
        };
        for w in [0.2, 3.0, 20.0] {
            let l = c64::new(0.0, w);
            let want = c64::new(1.0, 0.0) / (l * l * j_b + l * zeta);
            assert!(rel(tm.with_top(l, top.at(l)), want) < 1e-6, "ω = {w}");
        }
        for c_mu in [-0.5 * zeta, -1.5 * zeta] {
            let root = c64::new(-(zeta + c_mu) / j_b, 0.0);
            let f = |l: c64| c64::new(1.0, 0.0) + l * c_mu * tm.with_top(l, top.at(l));
            let found =
                crate::numerics::newton_in(&f, root * 0.9 + c64::new(0.0, 1e-3), 1.0).unwrap();
            assert!(
                (found - root).norm() < 1e-6 * root.norm(),
                "{found} vs {root}"
            );
            assert_eq!(found.re > 0.0, -c_mu > zeta);
        }
    }

    /// The modal-damping form R = A + P²/Q over clamped-top modes with its static
    /// remainders equals the transfer matrices on an undamped stepped string (off the axis),
    /// and converges as the mode count grows.
    #[test]
    fn driven_modal_sum_equals_the_transfer_matrix() {
        let s = [pipe(1000.0), {
            let mut b = pipe(200.0);
            b.polar_moment = 8.2273e-5;
            b.area = 1.9078e-2;
            b
        }];
        let tm = torsional_tm(&s);
        let none = StringDamping::ModalRatio {
            ratio: 0.0,
            rigid_body_drag: 0.0,
        };
        let g = static_flexibility(&s, Family::TorsionalFixedFree);
        let set = ModeSet::compute(&s, Family::TorsionalFixedFree, 1024).unwrap();
        let top = TopImpedance {
            inertia: 2000.0,
            damping: 300.0,
            stiffness: 2e4,
        };
        let driven = |k: usize| Driven {
            top,
            clamped: Receptance::ModalSum(modal_sum(&set, k, none, g, None)),
            clamped_resonances: Vec::new(),
            coupling: Some(modal_coupling(&s, &set, k, none)),
        };
        let mut last = f64::INFINITY;
        for k in [16, 64, 256] {
            let d = driven(k);
            let mut err = 0.0f64;
            for l in [
                c64::new(0.3, 2.0),
                c64::new(-0.2, 11.0),
                c64::new(0.5, 40.0),
            ] {
                err = err.max(rel(d.at(l), tm.with_top(l, top.at(l))));
                let q = d.top_factor(l);
                let q_tm = top.at(l) + tm.top_stiffness(l);
                err = err.max(rel(q, q_tm));
                err = err.max(rel(d.transmission(l), tm.transmission(l)));
            }
            eprintln!("K = {k}: {err:e}");
            assert!(err < last, "K = {k}: {err} after {last}");
            last = err;
        }
        assert!(last < 1e-7, "{last}");
    }

    /// Stiff limit: as k_p, k_i → ∞ the driven receptance tends to the clamped one, the
    /// error falling like 1/k.
    #[test]
    fn stiff_top_tends_to_the_clamped_top() {
        let s = [pipe(1000.0)];
        let tm = torsional_tm(&s);
        let l = c64::new(0.1, 3.0);
        let clamped = tm.at(l);
        let err = |k: f64| {
            let top = TopImpedance {
                inertia: 2000.0,
                damping: k,
                stiffness: k,
            };
            rel(tm.with_top(l, top.at(l)), clamped)
        };
        let (e1, e2, e3) = (err(1e6), err(1e8), err(1e10));
        assert!(
            e1 < 1e-2 && e2 < e1 / 50.0 && e3 < e2 / 50.0,
            "{e1} {e2} {e3}"
        );
    }
}
