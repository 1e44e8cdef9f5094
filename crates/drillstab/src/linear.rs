//! Linearization about the steady state, including the delay perturbation
//! (docs/model.md#linearisation, variants docs/model.md#model-variants): the drilling model as a [`LinearDde`].
//!
//! M q̈ + (C + c_μ β_tβ_tᵀ) q̇ + K q + g fᵀ [q(t) − q(t − τ0)] = 0,
//! g = k_w β_a + k_T β_t, f = β_a − r β_t, r = V0/Ω;
//! in state space x = [q; q̇]: ẋ = A x + b s(t − τ0), s = F x = fᵀq (docs/model.md#linearisation).

use crate::bit::{BitRock, LinearBitCoefficients};
use crate::dde::{DdeError, DelayTerm, LinearDde};
use crate::steady::SteadyState;
use crate::structure::Structure;
use faer::Mat;

/// The switches of docs/model.md#model-variants.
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
    /// The linear DDE of the operating point (docs/model.md#linearisation).
    pub dde: LinearDde,
    /// The hook model has the trivial root λ = 0 (axial translation invariance, docs/model.md#the-trivial-root-of-the-hook-model).
    pub has_trivial_root: bool,
    /// The linearized bit–rock coefficients at the operating point.
    pub coefficients: LinearBitCoefficients,
    /// r used in f [m/rad] (0 with a constant delay)
    pub feed_per_radian: f64,
    /// τ0 = 2π/(NΩ), the nominal delay \[s\].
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Params, TopBoundary};

    /// One axial (rigid, mass m) and one torsional (inertia I, stiffness k, damping c)
    /// coordinate with unit bit participations.
    fn two_dof(m: f64, i: f64, k: f64, c: f64) -> Structure {
        Structure::from_lumped(&[(m, 0.0, 0.0)], &[(i, k, c)], TopBoundary::Hook)
    }

    #[test]
    fn state_space_matrices_match_the_hand_derivation() {
        // x = [u, φ, u̇, φ̇]; m ü = −k_w(s̃), I φ̈ = −kφ − (c + c_μ)φ̇ − k_T s̃,
        // s̃ = (u − rφ) − (u − rφ)(t − τ0)  (docs/model.md#linearisation)
        let bit = BitRock::from_params(&Params::default());
        let (m, i, k, c) = (5e4, 120.0, 900.0, 15.0);
        let s = two_dof(m, i, k, c);
        let steady = crate::steady::steady_state(&bit, 0.0, 15.0, 90e3).unwrap();
        let lin = linearize(&s, &bit, &steady, Variants::default()).unwrap();
        let co = bit.linear_coefficients(15.0, steady.wob_bit);
        let r = steady.feed_per_radian;
        let a = lin.dde.a();
        let want_a = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-co.k_w / m, co.k_w * r / m, 0.0, 0.0],
            [-co.k_t / i, (-k + co.k_t * r) / i, 0.0, -(c + co.c_mu) / i],
        ];
        for (row, want) in want_a.iter().enumerate() {
            for (col, w) in want.iter().enumerate() {
                assert!(
                    (a[(row, col)] - w).abs() <= 1e-12 * w.abs().max(1.0),
                    "A[{row}][{col}] = {} vs {w}",
                    a[(row, col)]
                );
            }
        }
        let b = lin.dde.delay_matrix(0);
        let want_b = [
            [0.0; 4],
            [0.0; 4],
            [co.k_w / m, -co.k_w * r / m, 0.0, 0.0],
            [co.k_t / i, -co.k_t * r / i, 0.0, 0.0],
        ];
        for (row, want) in want_b.iter().enumerate() {
            for (col, w) in want.iter().enumerate() {
                assert!(
                    (b[(row, col)] - w).abs() <= 1e-12 * w.abs().max(1.0),
                    "B[{row}][{col}]"
                );
            }
        }
        assert!((lin.tau0 - 2.0 * std::f64::consts::PI / (4.0 * 15.0)).abs() < 1e-15);
        assert!(lin.has_trivial_root);
    }

    #[test]
    fn variants_switch_the_right_terms() {
        let bit = BitRock::from_params(&Params::default());
        let s = two_dof(5e4, 120.0, 900.0, 15.0);
        let steady = crate::steady::steady_state(&bit, 0.0, 15.0, 90e3).unwrap();
        let full = linearize(&s, &bit, &steady, Variants::default()).unwrap();
        let constant_delay = linearize(
            &s,
            &bit,
            &steady,
            Variants {
                state_dependent_delay: false,
                ..Variants::default()
            },
        )
        .unwrap();
        assert_eq!(constant_delay.feed_per_radian, 0.0);
        assert_eq!(
            constant_delay.dde.a()[(2, 1)],
            0.0,
            "no −r coupling with a constant delay"
        );
        let no_vw = linearize(
            &s,
            &bit,
            &steady,
            Variants {
                velocity_weakening: false,
                ..Variants::default()
            },
        )
        .unwrap();
        assert!((no_vw.dde.a()[(3, 3)] + 15.0 / 120.0).abs() < 1e-15);
        assert!(
            full.dde.a()[(3, 3)] > no_vw.dde.a()[(3, 3)],
            "velocity weakening is negative damping"
        );
        // quasi-static depth of cut: no delayed term, τ0 g fᵀ in the damping
        let qs = linearize(
            &s,
            &bit,
            &steady,
            Variants {
                regenerative: false,
                ..Variants::default()
            },
        )
        .unwrap();
        assert!(qs.dde.delay_matrix(0).norm_l1() == 0.0);
        let co = full.coefficients;
        assert!((qs.dde.a()[(2, 2)] + steady.tau0 * co.k_w / 5e4).abs() < 1e-15);
        assert_eq!(qs.dde.a()[(2, 0)], 0.0);
    }
}
