//! The drill string reduced to generalized coordinates (MODEL.md §3.5–3.6, §9):
//! diagonal mass and stiffness, damping, and the bit participation vectors.
//!
//! Coordinates q, axial first then torsional:
//! * hook-load top (the seed's model): q = [U, q_1..q_{n_a}, p_1..p_{n_t}], U the
//!   centre-of-mass displacement (rigid-body mode X_0 ≡ 1), q_j on free–free bar modes;
//! * constant top velocity: q = [q_1..q_{n_a}, p_1..p_{n_t}] on fixed–free bar modes;
//! * lumped 2-DOF: q = [u_b, φ_b], pipe as axial and torsional springs, BHA plus a third of
//!   the pipe as mass and inertia (MODEL.md §9).
//!
//! Torsional coordinates are always on fixed–free shaft modes (ideal speed source at the
//! top).

use crate::modes::{Family, ModeSet, ModesError, SectionProps};
use crate::params::{Damping, Params, TopBoundary};
use faer::Mat;

/// The reduced structural model M q̈ + C q̇ + K q = forces.
#[derive(Debug, Clone)]
pub struct Structure {
    pub top: TopBoundary,
    /// Number of axial coordinates (including U for the hook model).
    pub n_axial: usize,
    /// Number of torsional coordinates.
    pub n_torsional: usize,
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
}

impl Structure {
    /// Total number of generalized coordinates n_q.
    pub fn n_q(&self) -> usize {
        self.n_axial + self.n_torsional
    }

    /// A structure of lumped coordinates, each a (mass or inertia, stiffness, damping)
    /// triple with unit bit participation: axial coordinates first, then torsional (the
    /// lumped models of VALIDATION.md V4 and V6).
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
        }
    }

    /// Whether coordinate i is axial.
    pub fn is_axial(&self, i: usize) -> bool {
        i < self.n_axial
    }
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

impl Structure {
    /// Builds the reduced model of MODEL.md §3.6 (hook), §9 (constant velocity, lumped).
    pub fn from_params(p: &Params) -> Result<Self, ModesError> {
        let sections = section_props(p);
        let total_mass: f64 = sections.iter().map(|s| s.density * s.area * s.length).sum();
        let n_a = p.model.axial_modes;
        let n_t = p.model.torsional_modes;
        if p.model.top == TopBoundary::Lumped {
            return Ok(Self::lumped(p, &sections, total_mass));
        }
        let torsion = ModeSet::compute(&sections, Family::TorsionalFixedFree, n_t)?;
        let axial_family = match p.model.top {
            TopBoundary::Hook => Family::AxialFreeFree,
            _ => Family::AxialFixedFree,
        };
        let axial = ModeSet::compute(&sections, axial_family, n_a)?;
        let hook = p.model.top == TopBoundary::Hook;

        let mut mass = Vec::new();
        let mut stiffness = Vec::new();
        let mut freq = Vec::new();
        let mut bit_axial = Vec::new();
        let mut top_axial = Vec::new();
        if hook {
            mass.push(total_mass);
            stiffness.push(0.0);
            freq.push(0.0);
            bit_axial.push(1.0);
            top_axial.push(0.0);
        }
        for m in &axial.modes {
            mass.push(m.modal_mass);
            stiffness.push(m.modal_mass * m.omega * m.omega);
            freq.push(m.omega);
            bit_axial.push(m.bit);
            top_axial.push(m.top);
        }
        let n_axial = mass.len();
        for m in &torsion.modes {
            mass.push(m.modal_mass);
            stiffness.push(m.modal_mass * m.omega * m.omega);
            freq.push(m.omega);
        }
        let (c_axial, c_torsion, drag_load, rigid_drag) = match p.damping {
            Damping::Modal {
                axial_ratio,
                torsional_ratio,
                rigid_body_drag,
            } => {
                let mut ca: Vec<f64> = Vec::new();
                if hook {
                    ca.push(rigid_body_drag);
                }
                ca.extend(
                    axial
                        .modes
                        .iter()
                        .map(|m| 2.0 * axial_ratio * m.omega * m.modal_mass),
                );
                let ct: Vec<f64> = torsion
                    .modes
                    .iter()
                    .map(|m| 2.0 * torsional_ratio * m.omega * m.modal_mass)
                    .collect();
                (
                    diag(&ca),
                    diag(&ct),
                    vec![0.0; n_t],
                    if hook { rigid_body_drag } else { 0.0 },
                )
            }
            Damping::MassProportional {
                axial_rate,
                torsional_rate,
            } => {
                // c_a = α_a ρA, c_t = α_t ρJ: diagonal by orthogonality (MODEL.md §3.5)
                let ca: Vec<f64> = mass[..n_axial].iter().map(|m| axial_rate * m).collect();
                let ct: Vec<f64> = mass[n_axial..].iter().map(|m| torsional_rate * m).collect();
                let load = torsion.load_vector(|i, _| {
                    torsional_rate * sections[i].density * sections[i].polar_moment
                });
                (
                    diag(&ca),
                    diag(&ct),
                    load,
                    if hook { axial_rate * total_mass } else { 0.0 },
                )
            }
        };
        let n_q = mass.len();
        let mut beta_a = vec![0.0; n_q];
        beta_a[..n_axial].copy_from_slice(&bit_axial);
        let mut beta_t = vec![0.0; n_q];
        for (k, m) in torsion.modes.iter().enumerate() {
            beta_t[n_axial + k] = m.bit;
        }
        let omega_max = freq.iter().copied().fold(0.0, f64::max);
        Ok(Self {
            top: p.model.top,
            n_axial,
            n_torsional: n_t,
            mass,
            stiffness,
            damping: block_diag(&c_axial, &c_torsion),
            bit_axial: beta_a,
            bit_torsional: beta_t,
            top_axial,
            torsional_drag_load: drag_load,
            rigid_body_drag: rigid_drag,
            total_mass,
            omega_max,
            natural_frequency: freq,
        })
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
            Damping::MassProportional {
                axial_rate,
                torsional_rate,
            } => (axial_rate * m, torsional_rate * i),
        };
        let (w_a, w_t) = ((k_a / m).sqrt(), (k_t / i).sqrt());
        Self {
            top: TopBoundary::Lumped,
            n_axial: 1,
            n_torsional: 1,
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
        }
    }
}
