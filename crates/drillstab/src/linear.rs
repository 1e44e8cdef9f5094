//! Linearization about the steady state, including the delay perturbation
//! (MODEL.md §6, variants §8): the drilling model as a [`LinearDde`].
//!
//! M q̈ + (C + c_μ β_tβ_tᵀ) q̇ + K q + g fᵀ [q(t) − q(t − τ0)] = 0,
//! g = k_w β_a + k_T β_t, f = β_a − r β_t, r = V0/Ω;
//! in state space x = [q; q̇]: ẋ = A x + b s(t − τ0), s = F x = fᵀq (MODEL.md §6.3).

use crate::bit::{BitRock, LinearBitCoefficients};
use crate::dde::{DdeError, DelayTerm, LinearDde};
use crate::steady::SteadyState;
use crate::structure::Structure;
use faer::Mat;

/// The switches of MODEL.md §8.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variants {
    /// Keep the −r[φ_b − φ_b(t−τ0)] term (false: constant delay, r = 0).
    pub state_dependent_delay: bool,
    /// Keep c_μ (false: μ' = 0).
    pub velocity_weakening: bool,
    /// Delayed difference (false: quasi-static depth of cut, s̃ → τ0 fᵀq̇, an ODE).
    pub regenerative: bool,
}

impl Default for Variants {
    fn default() -> Self {
        Self {
            state_dependent_delay: true,
            velocity_weakening: true,
            regenerative: true,
        }
    }
}

/// The linear DDE of one operating point and what is needed to read it.
#[derive(Debug, Clone)]
pub struct Linearization {
    pub dde: LinearDde,
    /// The hook model has the trivial root λ = 0 (axial translation invariance, §6.4).
    pub has_trivial_root: bool,
    pub coefficients: LinearBitCoefficients,
    /// r used in f [m/rad] (0 with a constant delay)
    pub feed_per_radian: f64,
    pub tau0: f64,
    /// n_q
    pub n_q: usize,
}

/// Builds the linear DDE at a steady state.
pub fn linearize(
    structure: &Structure,
    bit: &BitRock,
    steady: &SteadyState,
    variants: Variants,
) -> Result<Linearization, DdeError> {
    let nq = structure.n_q();
    let n = 2 * nq;
    let mut coeffs = bit.linear_coefficients(steady.rotary_speed, steady.wob_bit);
    if !variants.velocity_weakening {
        coeffs.c_mu = 0.0;
    }
    let r = if variants.state_dependent_delay {
        steady.feed_per_radian
    } else {
        0.0
    };
    let (ba, bt) = (&structure.bit_axial, &structure.bit_torsional);
    let g: Vec<f64> = (0..nq)
        .map(|i| coeffs.k_w * ba[i] + coeffs.k_t * bt[i])
        .collect();
    let f: Vec<f64> = (0..nq).map(|i| ba[i] - r * bt[i]).collect();
    let m = &structure.mass;

    let mut a = Mat::<f64>::zeros(n, n);
    for i in 0..nq {
        a[(i, nq + i)] = 1.0;
        a[(nq + i, i)] -= structure.stiffness[i] / m[i];
        for j in 0..nq {
            let damping = structure.damping[(i, j)] + coeffs.c_mu * bt[i] * bt[j];
            a[(nq + i, nq + j)] -= damping / m[i];
            if variants.regenerative {
                a[(nq + i, j)] -= g[i] * f[j] / m[i];
            } else {
                a[(nq + i, nq + j)] -= steady.tau0 * g[i] * f[j] / m[i];
            }
        }
    }
    let delayed_gain = if variants.regenerative { 1.0 } else { 0.0 };
    let b = Mat::from_fn(n, 1, |i, _| {
        if i >= nq {
            delayed_gain * g[i - nq] / m[i - nq]
        } else {
            0.0
        }
    });
    let fr = Mat::from_fn(1, n, |_, j| if j < nq { f[j] } else { 0.0 });
    let dde = LinearDde::new(
        a,
        vec![DelayTerm {
            tau: steady.tau0,
            b,
            f: fr,
        }],
    )?;
    Ok(Linearization {
        dde,
        has_trivial_root: structure.top == crate::params::TopBoundary::Hook,
        coefficients: coeffs,
        feed_per_radian: r,
        tau0: steady.tau0,
        n_q: nq,
    })
}
