//! The drill string reduced to generalized coordinates (docs/model.md#modes-of-the-stepped-string):
//! diagonal mass and stiffness, damping, and the bit participation vectors.
//!
//! Coordinates q, axial first then torsional:
//! * hook-load top (the seed's model): q = [U, q_1..q_{n_a}, p_1..p_{n_t}], U the
//!   centre-of-mass displacement (rigid-body mode X_0 ≡ 1), q_j on free–free bar modes;
//! * constant top velocity: q = [q_1..q_{n_a}, p_1..p_{n_t}] on fixed–free bar modes;
//! * lumped 2-DOF: q = [u_b, φ_b], pipe as axial and torsional springs, BHA plus a third of
//!   the pipe as mass and inertia (docs/model.md#top-boundary-conditions).
//!
//! Torsional coordinates are on fixed–free (clamped-top) shaft modes ψ_k: with the ideal
//! speed source at the top these are the coordinates themselves.
//!
//! # The top drive (docs/model.md#the-top-drive-in-the-loop)
//!
//! With a top drive ([`TorsionalTop::TopDrive`], impedance Z(λ) = J_td λ² + k_p λ + k_i) the
//! top rotation θ is a coordinate of its own, by a Craig–Bampton reduction
//! φ(x, t) = θ(t) + Σ_k p_k(t) ψ_k(x) on the same clamped-top modes:
//!
//! ```text
//! M_cb = [[J_s + J_td, sᵀ], [s, diag m_k]],   J_s = ∫ρJ dx,  s_k = ∫ρJ ψ_k dx
//! K_cb = [[k_i, 0], [0, diag m_k ω_k²]]
//! C_cb = [[k_p, 0], [0, C_modes]]             (modal damping)
//! C_cb = [[k_p + α J_s, α sᵀ], [α s, diag m_k(α + β ω_k²)]]   (field damping α, β)
//! φ_b = θ + Σ_k ψ_k(L) p_k
//! ```
//!
//! **How damping carries over.** Modal damping (a ratio on the clamped-top modes) is the
//! string's damping of its *deformation relative to the top*: it stays on the p_k exactly
//! as with the ideal top, and the rigid rotation θ carries none (the top drive's k_p is the
//! only damping of θ). Field damping c = α ρJ + β GJ ∂²/∂x² acts in the absolute frame: its
//! mass-proportional part drags the rigid rotation too, so C_cb = α M_string + β K_string in
//! the Craig–Bampton basis (M_string, K_string the string's own mass and stiffness without
//! J_td and k_i), and the static drag load gains e_θ = α J_s. The residual-flexibility
//! coordinate (the static bit flexibility of the modes left out) stays a bit-only
//! coordinate with no coupling to θ: the left-out modes' inertial coupling s_k to the top
//! is dropped with their dynamics (it is O(s_k²/m_k), small for high modes).
//!
//! [`Structure`] keeps M and K diagonal, so the block [θ, p_1..p_n] is diagonalized by the
//! generalized symmetric eigenproblem K_cb v = ω² M_cb v (Rayleigh–Ritz, Vᵀ M_cb V = I), and
//! C_cb, the bit participation and the drag load are carried into that basis (C dense in
//! the torsional block). The residual coordinate follows, unchanged. With k_i = 0 one
//! coordinate has zero frequency (the string turns freely as a whole under the pure
//! dashpot k_p, like the axial rigid body U of the hook model): its stiffness is set to 0
//! exactly. [`TopDriveCoordinates`] keeps the basis, so that θ = γᵀq and the p_k can be
//! read back (the simulation's motor torque and top loads). The ideal top does not take
//! this path: its numbers are bit-identical to those without a top drive.

use crate::boundary::{TopDrive, TorsionalTop};
use crate::modes::{Family, ModeSet, ModesError, SectionProps};
use crate::params::{Damping, ModeCount, Params, TopBoundary};
use crate::receptance::{self, LoopGains, ReceptanceError, StringDamping};
use faer::Mat;

/// The reduced structural model M q̈ + C q̇ + K q = forces.
#[derive(Debug, Clone)]
pub struct Structure {
    /// The boundary condition at the top of the string.
    pub top: TopBoundary,
    /// Number of axial coordinates (including U for the hook model).
    pub n_axial: usize,
    /// Number of torsional coordinates.
    pub n_torsional: usize,
    /// Elastic axial modes used (without U and the residual coordinate).
    pub axial_modes: usize,
    /// Torsional modes used (without the residual coordinate).
    pub torsional_modes: usize,
    /// Whether the axial and the torsional block end with a residual-flexibility
    /// coordinate (the static bit flexibility of the modes left out; `"auto"` counts).
    pub residual: [bool; 2],
    /// diag(M) [kg for axial, kg·m² for torsional coordinates]
    pub mass: Vec<f64>,
    /// diag(K)
    pub stiffness: Vec<f64>,
    /// C (block diagonal, axial then torsional)
    pub damping: Mat<f64>,
    /// β_a: u_b = β_aᵀ q
    pub bit_axial: Vec<f64>,
    /// β_t: φ_b = β_tᵀ q
    pub bit_torsional: Vec<f64>,
    /// X_j(0) on the axial coordinates (hook force participation; 0 on U)
    pub top_axial: Vec<f64>,
    /// e_k = ∫ c_t Θ_k dx on the torsional coordinates: the static load −Ω e from damping
    /// in the absolute frame (zero for modal damping)
    pub torsional_drag_load: Vec<f64>,
    /// C^a_00, the drag on the rigid-body motion [N·s/m] (hook model; 0 otherwise)
    pub rigid_body_drag: f64,
    /// Total string mass m \[kg\]
    pub total_mass: f64,
    /// Highest natural frequency retained [rad/s] (sets the SDM step)
    pub omega_max: f64,
    /// Natural frequency of each coordinate [rad/s] (0 for U)
    pub natural_frequency: Vec<f64>,
    /// The top drive's coordinates (None: the ideal torsional top, clamped for
    /// perturbations).
    pub top_drive: Option<TopDriveCoordinates>,
}

/// The torsional coordinates of a structure with a top drive (module documentation): the
/// drive, and how the Craig–Bampton coordinates [θ, p_1..p_n] follow from the coordinates.
#[derive(Debug, Clone)]
pub struct TopDriveCoordinates {
    /// The top drive.
    pub drive: TopDrive,
    /// γ: the top rotation θ = γᵀq (length n_q; zero outside the torsional block).
    pub top_rotation: Vec<f64>,
    /// V (1 + n) × n_v: column i holds [θ, p_1..p_n] of the i-th coordinate of the
    /// diagonalized block (the first n_v torsional coordinates; the residual coordinate,
    /// if any, is not in it).
    pub basis: Mat<f64>,
    /// J_s = ∫ρJ dx [kg·m²], the string's polar inertia.
    pub string_inertia: f64,
}

impl Structure {
    /// Total number of generalized coordinates n_q.
    pub fn n_q(&self) -> usize {
        self.n_axial + self.n_torsional
    }

    /// A structure of lumped coordinates, each a (mass or inertia, stiffness, damping)
    /// triple with unit bit participation: axial coordinates first, then torsional (the
    /// lumped models of docs/validation.md#v4-axial-rigid-body-alone and V6).
    pub fn from_lumped(
        axial: &[(f64, f64, f64)],
        torsional: &[(f64, f64, f64)],
        top: TopBoundary,
    ) -> Self {
        let all: Vec<(f64, f64, f64)> = axial.iter().chain(torsional).copied().collect();
        let (nq, na) = (all.len(), axial.len());
        let freq: Vec<f64> = all.iter().map(|x| (x.1 / x.0).sqrt()).collect();
        Self {
            top,
            n_axial: na,
            n_torsional: torsional.len(),
            axial_modes: na,
            torsional_modes: torsional.len(),
            residual: [false, false],
            mass: all.iter().map(|x| x.0).collect(),
            stiffness: all.iter().map(|x| x.1).collect(),
            damping: Mat::from_fn(nq, nq, |i, j| if i == j { all[i].2 } else { 0.0 }),
            bit_axial: (0..nq).map(|i| if i < na { 1.0 } else { 0.0 }).collect(),
            bit_torsional: (0..nq).map(|i| if i >= na { 1.0 } else { 0.0 }).collect(),
            top_axial: vec![0.0; na],
            torsional_drag_load: vec![0.0; torsional.len()],
            rigid_body_drag: 0.0,
            total_mass: axial.iter().map(|x| x.0).sum(),
            omega_max: freq.iter().copied().fold(0.0, f64::max),
            natural_frequency: freq,
            top_drive: None,
        }
    }

    /// Whether coordinate i is axial.
    pub fn is_axial(&self, i: usize) -> bool {
        i < self.n_axial
    }

    /// Whether coordinate i is a residual-flexibility coordinate (the last of its block
    /// when [`Structure::residual`] says the block has one): a quasi-static carrier of
    /// the modes left out, whose own frequency is not a vibration of the string.
    pub fn is_residual(&self, i: usize) -> bool {
        (self.residual[0] && i + 1 == self.n_axial) || (self.residual[1] && i + 1 == self.n_q())
    }
}

impl Structure {
    /// The structure with the top rotation θ as a coordinate (module documentation): the
    /// torsional coordinates of `self` are taken as the clamped-top modes (the first
    /// `coupling.len()`, then the residual coordinate if the block has one), J_s =
    /// `string_inertia` and s_k = `coupling`; `mass_rate` α of field damping adds α J_s and
    /// α s_k (0 for modal damping). The block [θ, p_1..p_n] is diagonalized; see
    /// [`TopDriveCoordinates`].
    pub fn attach_top_drive(
        &mut self,
        drive: TopDrive,
        string_inertia: f64,
        coupling: &[f64],
        mass_rate: f64,
    ) -> Result<(), ModesError> {
        let z = drive.impedance;
        let (na, n) = (self.n_axial, coupling.len());
        let nb = n + 1;
        let has_residual = self.n_torsional > n;
        let t0 = na; // first torsional coordinate
                     // Craig–Bampton matrices, order [θ, p_1..p_n]
        let mut m = Mat::<f64>::zeros(nb, nb);
        let mut k = Mat::<f64>::zeros(nb, nb);
        let mut c = Mat::<f64>::zeros(nb, nb);
        m[(0, 0)] = string_inertia + z.inertia;
        k[(0, 0)] = z.stiffness;
        c[(0, 0)] = z.damping + mass_rate * string_inertia;
        let mut beta = vec![1.0; nb];
        let mut drag = vec![mass_rate * string_inertia; nb];
        for a in 0..n {
            m[(0, a + 1)] = coupling[a];
            m[(a + 1, 0)] = coupling[a];
            m[(a + 1, a + 1)] = self.mass[t0 + a];
            k[(a + 1, a + 1)] = self.stiffness[t0 + a];
            c[(0, a + 1)] = mass_rate * coupling[a];
            c[(a + 1, 0)] = mass_rate * coupling[a];
            for b in 0..n {
                c[(a + 1, b + 1)] = self.damping[(t0 + a, t0 + b)];
            }
            beta[a + 1] = self.bit_torsional[t0 + a];
            drag[a + 1] = self.torsional_drag_load[a];
        }
        let (omega2, v) = arrow_eigen(&m, &k, z.stiffness == 0.0).ok_or(ModesError::Overflow {
            index: 0,
            quantity: "top-drive coordinates (no inertia at the top: J_td = 0 above a string whose retained modes carry all of its inertia)",
        })?;
        // into the new basis: β' = Vᵀβ, e' = Vᵀe, C' = Vᵀ C V; signs with β'_i ≥ 0
        let mut v = v;
        for i in 0..nb {
            let b: f64 = (0..nb).map(|r| v[(r, i)] * beta[r]).sum();
            let flip = if b != 0.0 {
                b < 0.0
            } else {
                let big = (0..nb)
                    .max_by(|&x, &y| v[(x, i)].abs().total_cmp(&v[(y, i)].abs()))
                    .unwrap_or(0);
                v[(big, i)] < 0.0
            };
            if flip {
                for r in 0..nb {
                    v[(r, i)] = -v[(r, i)];
                }
            }
        }
        let proj = |x: &[f64], i: usize| (0..nb).map(|r| v[(r, i)] * x[r]).sum::<f64>();
        let cv = &c * &v;
        let c_new = v.transpose() * &cv;
        let nt = nb + usize::from(has_residual);
        let nq = na + nt;
        let old_res = t0 + n; // the residual coordinate in the old numbering
        let mut damping = Mat::<f64>::zeros(nq, nq);
        for i in 0..na {
            for j in 0..na {
                damping[(i, j)] = self.damping[(i, j)];
            }
        }
        for i in 0..nb {
            for j in 0..nb {
                // symmetric to round-off: the mean of the two halves
                damping[(t0 + i, t0 + j)] = 0.5 * (c_new[(i, j)] + c_new[(j, i)]);
            }
        }
        let mut mass = self.mass[..na].to_vec();
        let mut stiffness = self.stiffness[..na].to_vec();
        let mut freq = self.natural_frequency[..na].to_vec();
        let mut bit_t = vec![0.0; na];
        let mut top_rotation = vec![0.0; nq];
        let mut drag_new = Vec::with_capacity(nt);
        for (i, w2) in omega2.iter().enumerate() {
            mass.push(1.0);
            stiffness.push(*w2);
            freq.push(w2.sqrt());
            bit_t.push(proj(&beta, i));
            drag_new.push(proj(&drag, i));
            top_rotation[t0 + i] = v[(0, i)];
        }
        if has_residual {
            damping[(nq - 1, nq - 1)] = self.damping[(old_res, old_res)];
            mass.push(self.mass[old_res]);
            stiffness.push(self.stiffness[old_res]);
            freq.push(self.natural_frequency[old_res]);
            bit_t.push(self.bit_torsional[old_res]);
            drag_new.push(0.0);
        }
        let mut bit_a = self.bit_axial[..na].to_vec();
        bit_a.resize(nq, 0.0);
        self.n_torsional = nt;
        self.mass = mass;
        self.stiffness = stiffness;
        self.damping = damping;
        self.bit_axial = bit_a;
        self.bit_torsional = bit_t;
        self.torsional_drag_load = drag_new;
        self.omega_max = freq.iter().copied().fold(0.0, f64::max);
        self.natural_frequency = freq;
        self.top_drive = Some(TopDriveCoordinates {
            drive,
            top_rotation,
            basis: v,
            string_inertia,
        });
        Ok(())
    }
}

/// K v = ω² M v for the Craig–Bampton block (order [θ, p_1..p_n]): M an arrow matrix
/// (diagonal but for the θ row and column), K diagonal. Cholesky with θ last is explicit,
/// M = L Lᵀ, L = [[D^½, 0], [wᵀ, σ]], w = D^{-½}s, σ² = M_θθ − wᵀw; then
/// A = L⁻¹ K L⁻ᵀ is an arrow matrix too, its eigenvectors U give V = L⁻ᵀU with
/// VᵀMV = I, VᵀKV = diag ω² (ascending). `rigid`: K_θθ = 0, the lowest ω² is set to 0
/// exactly. Returns (ω², V) with V in the order [θ, p_1..p_n]; None if M is not positive
/// definite.
fn arrow_eigen(m: &Mat<f64>, k: &Mat<f64>, rigid: bool) -> Option<(Vec<f64>, Mat<f64>)> {
    let nb = m.nrows();
    let n = nb - 1;
    let p: Vec<f64> = (0..n).map(|a| 1.0 / m[(a + 1, a + 1)].sqrt()).collect();
    let w: Vec<f64> = (0..n).map(|a| p[a] * m[(0, a + 1)]).collect();
    let sigma2 = m[(0, 0)] - w.iter().map(|x| x * x).sum::<f64>();
    // σ² is the inertia at the top that no retained mode carries (J_td plus the left-out
    // modes' share of J_s): zero only for a massless top node (J_td = 0 above a lumped
    // string), which has no second-order model
    if !(sigma2 > 1e-12 * m[(0, 0)] && p.iter().all(|x| x.is_finite() && *x > 0.0)) {
        return None;
    }
    let sigma = sigma2.sqrt();
    // L⁻¹ = [[P, 0], [uᵀ, 1/σ]], u = −P w/σ
    let u: Vec<f64> = (0..n).map(|a| -p[a] * w[a] / sigma).collect();
    // A in the order [p_1..p_n, θ]
    let mut a = Mat::<f64>::zeros(nb, nb);
    let mut last = k[(0, 0)] / sigma2;
    for i in 0..n {
        let kp = k[(i + 1, i + 1)];
        a[(i, i)] = p[i] * kp * p[i];
        a[(i, n)] = p[i] * kp * u[i];
        a[(n, i)] = a[(i, n)];
        last += u[i] * kp * u[i];
    }
    a[(n, n)] = last;
    let eig = a.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let (us, s) = (eig.U(), eig.S());
    let mut omega2: Vec<f64> = (0..nb).map(|i| s[i].max(0.0)).collect();
    if rigid {
        omega2[0] = 0.0;
    }
    // V = L⁻ᵀ U, L⁻ᵀ = [[P, u], [0, 1/σ]], back in the order [θ, p]
    let v = Mat::from_fn(nb, nb, |r, i| {
        if r == 0 {
            us[(n, i)] / sigma
        } else {
            let a = r - 1;
            p[a] * us[(a, i)] + u[a] * us[(n, i)]
        }
    });
    let finite = omega2.iter().all(|x| x.is_finite())
        && (0..nb).all(|r| (0..nb).all(|i| v[(r, i)].is_finite()));
    finite.then_some((omega2, v))
}

/// The section properties of the parameter set, top down.
pub fn section_props(p: &Params) -> Vec<SectionProps> {
    p.string
        .sections
        .iter()
        .map(|s| SectionProps {
            length: s.length,
            area: s.area(),
            polar_moment: s.polar_moment(),
            youngs_modulus: s.youngs_modulus,
            shear_modulus: s.shear_modulus,
            density: s.density,
        })
        .collect()
}

fn block_diag(a: &[Vec<f64>], t: &[Vec<f64>]) -> Mat<f64> {
    let (na, nt) = (a.len(), t.len());
    let mut c = Mat::<f64>::zeros(na + nt, na + nt);
    for i in 0..na {
        for j in 0..na {
            c[(i, j)] = a[i][j];
        }
    }
    for i in 0..nt {
        for j in 0..nt {
            c[(na + i, na + j)] = t[i][j];
        }
    }
    c
}

fn diag(v: &[f64]) -> Vec<Vec<f64>> {
    (0..v.len())
        .map(|i| {
            (0..v.len())
                .map(|j| if i == j { v[i] } else { 0.0 })
                .collect()
        })
        .collect()
}

/// One family of coordinates (axial or torsional): its elastic modes, and the
/// residual-flexibility coordinate of the modes left out (with `"auto"` mode counts).
struct FamilyBlock {
    modes: ModeSet,
    count: usize,
    residual: Option<ResidualCoordinate>,
}

/// A coordinate that carries the static bit flexibility of the modes left out,
/// G_res = G − Σ_{k≤n} φ_k/ω_k² (G: `receptance::static_flexibility`), as a spring 1/G_res
/// with unit bit participation and a mass that puts its frequency at
/// ω_r² = G_res / Σ_{k>n} φ_k/ω_k⁴, so that its receptance G_res(1 + ω²/ω_r² + …) matches
/// the left-out modes' Σ φ_k/(ω_k² − ω²) to second order in ω.
#[derive(Debug, Clone, Copy)]
struct ResidualCoordinate {
    mass: f64,
    stiffness: f64,
    omega: f64,
    /// The smallest damping ratio that keeps its resonance out of the bit loop (see
    /// [`residual_damping_ratio`]).
    min_ratio: f64,
}

/// The damping ratio a residual coordinate needs so that it cannot resonate into the bit
/// loop: its peak |H_r| ≈ G_res/(2ζ_r) times the loop gain g(ω_r) at most ½, so
/// ζ_r ≥ g(ω_r) G_res, capped at 1 (critical damping: no peak at all, |H_r| ≤ G_res). The
/// modes it stands for each have their own small peak; one lump of their summed compliance
/// at the family's damping ratio would have a peak that the continuous string does not have
/// (docs/model.md#the-finite-mode-model-converged).
fn residual_damping_ratio(loop_gain: f64, g_res: f64) -> f64 {
    (loop_gain * g_res).min(1.0)
}

/// The axial family of a (continuous) top: free–free under a hook load, fixed–free with a
/// prescribed top velocity.
pub fn axial_family(top: TopBoundary) -> Family {
    if top == TopBoundary::Hook {
        Family::AxialFreeFree
    } else {
        Family::AxialFixedFree
    }
}

impl FamilyBlock {
    /// The modes of `family`: a fixed count, or (auto) every mode whose resonance peak
    /// times the loop gain reaches `receptance::AUTO_MODES_GAIN`, plus the residual
    /// coordinate.
    fn new(
        sections: &[SectionProps],
        family: Family,
        count: ModeCount,
        damping: StringDamping,
        gain: &dyn Fn(f64) -> f64,
        fit_gain: &dyn Fn(f64) -> f64,
        min: usize,
    ) -> Result<Self, ReceptanceError> {
        let n = match count {
            ModeCount::Fixed(n) => {
                return Ok(Self {
                    modes: ModeSet::compute(sections, family, n)?,
                    count: n,
                    residual: None,
                })
            }
            ModeCount::Auto => {
                let (set, top) = receptance::band_modes(
                    sections,
                    family,
                    damping,
                    gain,
                    receptance::AUTO_MODES_GAIN[usize::from(family == Family::TorsionalFixedFree)],
                )?;
                set.modes.iter().filter(|m| m.omega <= top).count().max(min)
            }
        };
        let mut more = ModeSet::compute(sections, family, (8 * n).max(64))?;
        let phi = |m: &crate::modes::Mode| m.bit * m.bit / m.modal_mass;
        let g = receptance::static_flexibility(sections, family);
        let kept: f64 = more.modes[..n]
            .iter()
            .map(|m| phi(m) / (m.omega * m.omega))
            .sum();
        let quartic: f64 = more.modes[n..]
            .iter()
            .map(|m| phi(m) / m.omega.powi(4))
            .sum();
        let g_res = g - kept;
        let residual = (g_res > 1e-9 * g && quartic > 0.0).then(|| {
            let omega = (g_res / quartic).sqrt();
            ResidualCoordinate {
                mass: 1.0 / (g_res * omega * omega),
                stiffness: 1.0 / g_res,
                omega,
                min_ratio: residual_damping_ratio(fit_gain(omega), g_res),
            }
        });
        more.modes.truncate(n);
        Ok(Self {
            modes: more,
            count: n,
            residual,
        })
    }

    /// (mass, stiffness, damping, bit participation, top participation, frequency) of every
    /// coordinate: the modes, then the residual coordinate.
    fn coordinates(&self, damping: StringDamping) -> Vec<[f64; 6]> {
        let mut out: Vec<[f64; 6]> = self.modes.modes[..self.count]
            .iter()
            .map(|m| {
                let (mass, w) = (m.modal_mass, m.omega);
                [
                    mass,
                    mass * w * w,
                    mass * receptance::bandwidth(damping, w),
                    m.bit,
                    m.top,
                    w,
                ]
            })
            .collect();
        if let Some(r) = self.residual {
            let c = match damping {
                StringDamping::ModalRatio { ratio, .. } => 2.0 * ratio * r.omega * r.mass,
                StringDamping::Field(f) => f.mass_rate * r.mass + f.stiffness_rate * r.stiffness,
            }
            .max(2.0 * r.min_ratio * r.omega * r.mass);
            out.push([r.mass, r.stiffness, c, 1.0, 0.0, r.omega]);
        }
        out
    }
}

impl Structure {
    /// Builds the reduced model of docs/model.md#reduced-equations-of-motion (hook), docs/model.md#top-boundary-conditions (constant velocity, lumped).
    /// `gains` (the bit's [`LoopGains`]) choose the `"auto"` mode counts.
    pub fn from_params(p: &Params, gains: &LoopGains) -> Result<Self, ReceptanceError> {
        let friction_only = LoopGains {
            torsional: 0.0,
            ..*gains
        };
        Self::from_params_with_min(p, gains, &friction_only, [1, 1])
    }

    /// [`Structure::from_params`] with at least `min` = [axial, torsional] elastic modes
    /// where the counts are `"auto"`, the torsional residual coordinate damped against the
    /// loop gains `fit` of [`crate::finite_mode::torsional_fit_gain`] (the convergence of
    /// `crate::finite_mode`).
    pub fn from_params_with_min(
        p: &Params,
        gains: &LoopGains,
        fit: &LoopGains,
        min: [usize; 2],
    ) -> Result<Self, ReceptanceError> {
        let sections = section_props(p);
        let total_mass: f64 = sections.iter().map(|s| s.density * s.area * s.length).sum();
        if p.model.top == TopBoundary::Lumped {
            let mut s = Self::lumped(p, &sections, total_mass);
            if let TorsionalTop::TopDrive(drive) = TorsionalTop::of(&p.top_drive, &sections)? {
                // the lumped inertia is the string's; its one "mode" is the twist of the
                // pipe spring with unit bit participation, s = I
                let i = s.mass[1];
                let alpha = p.damping.field().map_or(0.0, |(_, t)| t.mass_rate);
                s.attach_top_drive(drive, i, &[i], alpha)?;
            }
            return Ok(s);
        }
        let hook = p.model.top == TopBoundary::Hook;
        let axial_family = axial_family(p.model.top);
        let (da, dt) = (
            StringDamping::of(&p.damping, true),
            StringDamping::of(&p.damping, false),
        );
        let axial = FamilyBlock::new(
            &sections,
            axial_family,
            p.model.axial_modes,
            da,
            &|_| gains.axial,
            &|_| 0.0,
            min[0],
        )?;
        let torsion = FamilyBlock::new(
            &sections,
            Family::TorsionalFixedFree,
            p.model.torsional_modes,
            dt,
            &|w| gains.torsional_band_gain(w),
            &|w| crate::finite_mode::torsional_fit_gain(fit, w),
            min[1],
        )?;
        let rigid_drag = match (hook, da) {
            (false, _) => 0.0,
            (
                true,
                StringDamping::ModalRatio {
                    rigid_body_drag, ..
                },
            ) => rigid_body_drag,
            (true, StringDamping::Field(f)) => f.mass_rate * total_mass,
        };
        let mut axial_coords = axial.coordinates(da);
        if hook {
            axial_coords.insert(0, [total_mass, 0.0, rigid_drag, 1.0, 0.0, 0.0]);
        }
        let torsion_coords = torsion.coordinates(dt);
        let n_axial = axial_coords.len();
        let n_torsional = torsion_coords.len();
        let all: Vec<[f64; 6]> = axial_coords
            .iter()
            .chain(&torsion_coords)
            .copied()
            .collect();
        let n_q = all.len();
        let col = |j: usize| all.iter().map(|c| c[j]).collect::<Vec<f64>>();
        let mut drag_load = match dt {
            StringDamping::Field(f) if f.mass_rate > 0.0 => torsion
                .modes
                .load_vector(|i, _| f.mass_rate * sections[i].density * sections[i].polar_moment),
            _ => vec![0.0; torsion.count],
        };
        drag_load.resize(n_torsional, 0.0);
        let bit = col(3);
        let beta_a: Vec<f64> = (0..n_q)
            .map(|i| if i < n_axial { bit[i] } else { 0.0 })
            .collect();
        let beta_t: Vec<f64> = (0..n_q)
            .map(|i| if i < n_axial { 0.0 } else { bit[i] })
            .collect();
        let freq = col(5);
        let damping = col(2);
        let mut built = Self {
            top: p.model.top,
            n_axial,
            n_torsional,
            axial_modes: axial.count,
            torsional_modes: torsion.count,
            residual: [axial.residual.is_some(), torsion.residual.is_some()],
            mass: col(0),
            stiffness: col(1),
            damping: Mat::from_fn(n_q, n_q, |i, j| if i == j { damping[i] } else { 0.0 }),
            bit_axial: beta_a,
            bit_torsional: beta_t,
            top_axial: axial_coords.iter().map(|c| c[4]).collect(),
            torsional_drag_load: drag_load,
            rigid_body_drag: rigid_drag,
            total_mass,
            omega_max: freq.iter().copied().fold(0.0, f64::max),
            natural_frequency: freq,
            top_drive: None,
        };
        if let TorsionalTop::TopDrive(drive) = TorsionalTop::of(&p.top_drive, &sections)? {
            let rho_j = |i: usize, _: f64| sections[i].density * sections[i].polar_moment;
            let coupling = torsion.modes.load_vector(rho_j);
            let inertia: f64 = sections
                .iter()
                .map(|x| x.density * x.polar_moment * x.length)
                .sum();
            let alpha = match dt {
                StringDamping::Field(f) => f.mass_rate,
                StringDamping::ModalRatio { .. } => 0.0,
            };
            built.attach_top_drive(drive, inertia, &coupling, alpha)?;
        }
        Ok(built)
    }

    /// Lumped 2-DOF model: the last section is the BHA, the others the pipe; springs
    /// K_a = 1/Σ L_i/(E_iA_i), K_t = 1/Σ L_i/(G_iJ_i) over the pipe; mass and inertia of the
    /// BHA plus a third of the pipe's (the static-deflection equivalent mass of a spring).
    fn lumped(p: &Params, sections: &[SectionProps], total_mass: f64) -> Self {
        let (pipe, bha): (&[SectionProps], &[SectionProps]) = if sections.len() > 1 {
            sections.split_at(sections.len() - 1)
        } else {
            (sections, &[])
        };
        let flex_a: f64 = pipe
            .iter()
            .map(|s| s.length / (s.youngs_modulus * s.area))
            .sum();
        let flex_t: f64 = pipe
            .iter()
            .map(|s| s.length / (s.shear_modulus * s.polar_moment))
            .sum();
        let mass_of = |ss: &[SectionProps]| {
            ss.iter()
                .map(|s| s.density * s.area * s.length)
                .sum::<f64>()
        };
        let inertia_of = |ss: &[SectionProps]| {
            ss.iter()
                .map(|s| s.density * s.polar_moment * s.length)
                .sum::<f64>()
        };
        let m = mass_of(bha) + mass_of(pipe) / 3.0;
        let i = inertia_of(bha) + inertia_of(pipe) / 3.0;
        let (k_a, k_t) = (1.0 / flex_a, 1.0 / flex_t);
        let (c_a, c_t) = match p.damping {
            Damping::Modal {
                axial_ratio,
                torsional_ratio,
                ..
            } => (
                2.0 * axial_ratio * (k_a * m).sqrt(),
                2.0 * torsional_ratio * (k_t * i).sqrt(),
            ),
            _ => {
                let (a, t) = p.damping.field().expect("not modal");
                (
                    a.mass_rate * m + a.stiffness_rate * k_a,
                    t.mass_rate * i + t.stiffness_rate * k_t,
                )
            }
        };
        let (w_a, w_t) = ((k_a / m).sqrt(), (k_t / i).sqrt());
        Self {
            top: TopBoundary::Lumped,
            n_axial: 1,
            n_torsional: 1,
            axial_modes: 1,
            torsional_modes: 1,
            residual: [false, false],
            mass: vec![m, i],
            stiffness: vec![k_a, k_t],
            damping: block_diag(&diag(&[c_a]), &diag(&[c_t])),
            bit_axial: vec![1.0, 0.0],
            bit_torsional: vec![0.0, 1.0],
            top_axial: vec![1.0],
            torsional_drag_load: vec![0.0],
            rigid_body_drag: 0.0,
            total_mass,
            omega_max: w_a.max(w_t),
            natural_frequency: vec![w_a, w_t],
            top_drive: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::TopImpedance;
    use crate::params::Controller;
    use faer::c64;

    fn pi_drive(inertia: f64, damping: f64, stiffness: f64) -> TopDrive {
        TopDrive {
            controller: Controller::Pi,
            impedance: TopImpedance {
                inertia,
                damping,
                stiffness,
            },
            max_torque: 6e4,
            tuning_frequency: None,
            pipe_impedance: 1.0,
        }
    }

    /// The eigenvalues of the torsional block's friction loop
    /// M q̈ + (C + c_μ β_tβ_tᵀ) q̇ + K q = 0 in state space.
    fn friction_loop_roots(s: &Structure, c_mu: f64) -> Vec<c64> {
        let (t0, nt) = (s.n_axial, s.n_torsional);
        let bt = &s.bit_torsional;
        let a = Mat::<f64>::from_fn(2 * nt, 2 * nt, |r, c| {
            if r < nt {
                f64::from(u8::from(c == r + nt))
            } else {
                let (i, j) = (r - nt, c % nt);
                let m = s.mass[t0 + i];
                if c < nt {
                    if i == j {
                        -s.stiffness[t0 + i] / m
                    } else {
                        0.0
                    }
                } else {
                    -(s.damping[(t0 + i, t0 + j)] + c_mu * bt[t0 + i] * bt[t0 + j]) / m
                }
            }
        });
        a.eigenvalues().unwrap()
    }

    /// The roots of a real polynomial c_0 + c_1 λ + … + c_n λⁿ: companion eigenvalues,
    /// polished by Newton on the polynomial.
    fn poly_roots(c: &[f64]) -> Vec<c64> {
        let n = c.len() - 1;
        let comp = Mat::<f64>::from_fn(n, n, |r, k| {
            if r == 0 {
                -c[n - 1 - k] / c[n]
            } else {
                f64::from(u8::from(k + 1 == r))
            }
        });
        let eval = |l: c64| {
            let (mut p, mut dp) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
            for &ci in c.iter().rev() {
                dp = dp * l + p;
                p = p * l + c64::new(ci, 0.0);
            }
            (p, dp)
        };
        comp.eigenvalues()
            .unwrap()
            .into_iter()
            .map(|mut l| {
                for _ in 0..8 {
                    let (p, dp) = eval(l);
                    if dp.norm() > 0.0 {
                        l -= p / dp;
                    }
                }
                l
            })
            .collect()
    }

    /// Lumped closed form: a rigid BHA inertia J_b on a torsional spring k below a PI top
    /// drive (J_td, k_p, k_i), no string damping, the friction slope c_μ at the bit:
    /// (J_td λ² + k_p λ + k_i + k)(J_b λ² + c_μ λ + k) − k² = 0. The roots of the
    /// diagonalized Craig–Bampton structure agree with the hand-derived quartic to 1e-10.
    #[test]
    fn lumped_top_drive_has_the_hand_derived_friction_polynomial() {
        for &(jb, k, jtd, kp, ki, c_mu) in &[
            (300.0, 1000.0, 2000.0, 1e4, 2e4, -40.0),
            (450.0, 2500.0, 800.0, 3e3, 5e3, 25.0),
            (300.0, 1000.0, 500.0, 500.0, 0.0, -10.0),
        ] {
            let mut s =
                Structure::from_lumped(&[(5e4, 0.0, 0.0)], &[(jb, k, 0.0)], TopBoundary::Hook);
            s.attach_top_drive(pi_drive(jtd, kp, ki), jb, &[jb], 0.0)
                .unwrap();
            assert_eq!((s.n_axial, s.n_torsional, s.n_q()), (1, 2, 3));
            assert_eq!(s.bit_axial, vec![1.0, 0.0, 0.0]);
            // (a λ² + b λ + c)(d λ² + e λ + f) − k²
            let (a, b, c, d, e, f) = (jtd, kp, ki + k, jb, c_mu, k);
            let quartic = [
                c * f - k * k,
                b * f + c * e,
                a * f + b * e + c * d,
                a * e + b * d,
                a * d,
            ];
            let want = poly_roots(&quartic);
            let got = friction_loop_roots(&s, c_mu);
            for w in &want {
                let err = got
                    .iter()
                    .map(|g| (g - w).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    err <= 1e-10 * w.norm().max(1.0),
                    "root {w} of the quartic: nearest eigenvalue off by {err:e} ({got:?})"
                );
            }
            if ki == 0.0 {
                assert_eq!(s.stiffness[1], 0.0, "the free rotation has zero frequency");
                assert_eq!(s.natural_frequency[1], 0.0);
            }
        }
    }

    /// The Craig–Bampton matrices back from the diagonalized block: V⁻¹ = VᵀM_cb gives
    /// M_cb = V⁻ᵀV⁻¹ and C_cb = V⁻ᵀ C' V⁻¹ (C' the structure's torsional block).
    fn craig_bampton(s: &Structure) -> (Mat<f64>, Mat<f64>) {
        let td = s.top_drive.as_ref().unwrap();
        let nb = td.basis.ncols();
        let t0 = s.n_axial;
        let vinv = {
            use faer::linalg::solvers::DenseSolveCore;
            td.basis.partial_piv_lu().inverse()
        };
        let c = Mat::<f64>::from_fn(nb, nb, |i, j| s.damping[(t0 + i, t0 + j)]);
        let m = vinv.transpose() * &vinv;
        let c = vinv.transpose() * &c * &vinv;
        (m, c)
    }

    fn with_pi(mut p: Params, modes: usize) -> Structure {
        p.model.torsional_modes = ModeCount::Fixed(modes);
        p.top_drive.controller = crate::params::Controller::Pi;
        let bit = crate::bit::BitRock::from_params(&p);
        Structure::from_params(&p, &crate::model::band_gains(&p, &bit)).unwrap()
    }

    /// How damping carries over (module documentation): modal damping stays on the
    /// clamped-top modes and leaves the rigid rotation θ undamped but for k_p; field damping
    /// α ρJ drags θ by α J_s and couples it to p_k by α s_k. Read back from the diagonalized
    /// structure and compared with J_s = Σ ρJL and the modes' ∫ρJψ_k computed apart.
    #[test]
    fn damping_carries_over_as_documented() {
        let p = Params::default();
        let sections = section_props(&p);
        let js: f64 = sections
            .iter()
            .map(|x| x.density * x.polar_moment * x.length)
            .sum();
        let n = 6;
        let modes = ModeSet::compute(&sections, Family::TorsionalFixedFree, n).unwrap();
        let coupling = modes.load_vector(|i, _| sections[i].density * sections[i].polar_moment);
        let (kp, jtd) = (
            crate::boundary::DEFAULT_PROPORTIONAL_GAIN,
            crate::boundary::DEFAULT_INERTIA,
        );
        let close = |a: f64, b: f64, scale: f64, what: &str| {
            assert!((a - b).abs() <= 1e-9 * scale, "{what}: {a} vs {b}");
        };
        // modal damping ζ_t
        let s = with_pi(p.clone(), n);
        assert_eq!(s.n_torsional, n + 1);
        let (m, c) = craig_bampton(&s);
        let zeta = match p.damping {
            Damping::Modal {
                torsional_ratio, ..
            } => torsional_ratio,
            _ => unreachable!(),
        };
        close(m[(0, 0)], js + jtd, js + jtd, "M_θθ = J_s + J_td");
        close(c[(0, 0)], kp, kp, "C_θθ = k_p");
        for k in 0..n {
            let md = &modes.modes[k];
            close(m[(0, k + 1)], coupling[k], js, "M_θk = s_k");
            close(m[(k + 1, k + 1)], md.modal_mass, js, "M_kk = m_k");
            close(c[(0, k + 1)], 0.0, kp, "C_θk = 0");
            let ck = 2.0 * zeta * md.omega * md.modal_mass;
            close(c[(k + 1, k + 1)], ck, kp, "C_kk = 2ζω_k m_k");
        }
        // the modes carry less than the string's inertia, and more of it as n grows
        let carried: f64 = (0..n)
            .map(|k| coupling[k] * coupling[k] / modes.modes[k].modal_mass)
            .sum();
        assert!(carried < js && carried > 0.8 * js, "{carried} of {js}");
        // mass-proportional damping α in the absolute frame
        let alpha = 0.5;
        let mut pm = p.clone();
        pm.damping = Damping::MassProportional {
            axial_rate: alpha,
            torsional_rate: alpha,
        };
        let s = with_pi(pm, n);
        let (_, c) = craig_bampton(&s);
        close(c[(0, 0)], kp + alpha * js, kp, "C_θθ = k_p + α J_s");
        for k in 0..n {
            let md = &modes.modes[k];
            close(c[(0, k + 1)], alpha * coupling[k], kp, "C_θk = α s_k");
            close(c[(k + 1, k + 1)], alpha * md.modal_mass, kp, "C_kk = α m_k");
        }
        // and the static drag load of the rigid rotation, e_θ = α J_s, in the new basis
        let td = s.top_drive.as_ref().unwrap();
        for i in 0..=n {
            let mut e_cb = alpha * js * td.basis[(0, i)];
            for (k, sk) in coupling.iter().enumerate() {
                e_cb += alpha * sk * td.basis[(k + 1, i)];
            }
            close(s.torsional_drag_load[i], e_cb, alpha * js, "drag load");
        }
    }

    /// The ideal top leaves the structure as it was; a top drive adds θ: the bit sees
    /// φ_b = θ + Σψ_k(L)p_k and θ = γᵀq.
    #[test]
    fn top_rotation_and_bit_participation_in_the_new_basis() {
        let p = Params::default();
        let s = with_pi(p, 4);
        let td = s.top_drive.as_ref().unwrap();
        let t0 = s.n_axial;
        let sections = section_props(&Params::default());
        let modes = ModeSet::compute(&sections, Family::TorsionalFixedFree, 4).unwrap();
        for i in 0..5 {
            let v = |r: usize| td.basis[(r, i)];
            let beta = v(0) + (0..4).map(|k| modes.modes[k].bit * v(k + 1)).sum::<f64>();
            assert!((s.bit_torsional[t0 + i] - beta).abs() <= 1e-12 * beta.abs().max(1e-3));
            assert!(s.bit_torsional[t0 + i] >= 0.0);
            assert_eq!(td.top_rotation[t0 + i], v(0));
            assert_eq!(s.mass[t0 + i], 1.0);
        }
        assert!(s.natural_frequency[t0..t0 + 5]
            .windows(2)
            .all(|w| w[0] <= w[1]));
    }
}
