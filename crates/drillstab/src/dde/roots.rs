//! Characteristic roots of `x' = A x + Σ_j B_j x(t − τ_j)`:
//! det Δ(λ) = 0 with Δ(λ) = λI − A − Σ_j B_j e^{−λτ_j}.

use super::LinearDde;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// The outcome of Newton's method on det Δ(λ) = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootRefinement {
    /// The last iterate λ [1/s].
    pub root: c64,
    /// |step| fell below the tolerance within the iteration limit.
    pub converged: bool,
    /// Newton steps taken.
    pub iterations: usize,
    /// |last Newton step|.
    pub last_step: f64,
}

impl LinearDde {
    /// Δ(λ) = λI − A − Σ_j b_j F_j e^{−λτ_j}.
    pub fn characteristic_matrix(&self, lambda: c64) -> Mat<c64> {
        let n = self.dim();
        let mut d = Mat::<c64>::from_fn(n, n, |i, j| {
            let diag = if i == j { lambda } else { c64::new(0.0, 0.0) };
            diag - c64::new(self.a()[(i, j)], 0.0)
        });
        for (j, _) in self.terms().iter().enumerate() {
            let e = (-lambda * self.terms()[j].tau).exp();
            let bj = self.delay_matrix(j);
            for c in 0..n {
                for r in 0..n {
                    d[(r, c)] -= e * bj[(r, c)];
                }
            }
        }
        d
    }

    /// Δ'(λ) = I + Σ_j τ_j B_j e^{−λτ_j}.
    pub fn characteristic_derivative(&self, lambda: c64) -> Mat<c64> {
        let n = self.dim();
        let mut d = Mat::<c64>::from_fn(n, n, |i, j| {
            if i == j {
                c64::new(1.0, 0.0)
            } else {
                c64::new(0.0, 0.0)
            }
        });
        for (j, t) in self.terms().iter().enumerate() {
            let e = (-lambda * t.tau).exp() * t.tau;
            let bj = self.delay_matrix(j);
            for c in 0..n {
                for r in 0..n {
                    d[(r, c)] += e * bj[(r, c)];
                }
            }
        }
        d
    }
}

/// Newton's method on det Δ(λ) = 0 from `guess`, in the form
/// λ ← λ − 1 / tr(Δ(λ)⁻¹ Δ'(λ)) (the logarithmic derivative of the determinant).
///
/// Converged when a step is below `tol · max(1, |λ|)`; at most `max_iter` steps.
pub fn refine_root(dde: &LinearDde, guess: c64, tol: f64, max_iter: usize) -> RootRefinement {
    let mut lambda = guess;
    let mut last_step = f64::INFINITY;
    for it in 1..=max_iter {
        let d = dde.characteristic_matrix(lambda);
        let dp = dde.characteristic_derivative(lambda);
        let x = d.partial_piv_lu().solve(&dp);
        let trace: c64 = (0..dde.dim()).map(|i| x[(i, i)]).sum();
        if !(trace.re.is_finite() && trace.im.is_finite()) {
            // Δ(λ) is numerically singular: λ is a root to working precision
            return RootRefinement {
                root: lambda,
                converged: true,
                iterations: it,
                last_step: 0.0,
            };
        }
        let step = c64::new(1.0, 0.0) / trace;
        lambda -= step;
        last_step = step.norm();
        if !(lambda.re.is_finite() && lambda.im.is_finite()) {
            break;
        }
        if last_step < tol * lambda.norm().max(1.0) {
            return RootRefinement {
                root: lambda,
                converged: true,
                iterations: it,
                last_step,
            };
        }
    }
    RootRefinement {
        root: lambda,
        converged: false,
        iterations: max_iter,
        last_step,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hayes_rightmost_root_is_lambert_w() {
        // x' = −x − x(t−1): λ = −1 + W0(−e) = −0.6050209 ± 1.7881880 i (docs/validation.md#v1-hayes-equation)
        let dde = LinearDde::with_delay_matrices(
            Mat::from_fn(1, 1, |_, _| -1.0),
            vec![Mat::from_fn(1, 1, |_, _| -1.0)],
            vec![1.0],
        )
        .unwrap();
        let r = refine_root(&dde, c64::new(-0.5, 1.7), 1e-14, 50);
        assert!(r.converged);
        // independent check: the root satisfies λ + 1 + e^{−λ} = 0
        let res = r.root + 1.0 + (-r.root).exp();
        assert!(res.norm() < 1e-13, "residual {res}");
        assert!((r.root.re + 0.605_020_9).abs() < 1e-7);
        assert!((r.root.im - 1.788_188_0).abs() < 1e-7);
    }
}
