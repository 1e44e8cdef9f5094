//! The delay-free limit: stability of ẋ = A x from the eigenvalues of A. A DDE whose
//! delayed terms all vanish (for instance a quasi-static model) needs no semi-discretization,
//! and a stiff A (a large damping on a light coordinate) would only make the map's
//! eigenproblem harder.

use super::{DdeError, Spectrum};
use faer::{c64, Mat};

/// The rightmost eigenvalue λ* of A as a [`Spectrum`] with step h = 1: μ* = e^{λ*},
/// growth rate Re λ*, frequency |Im λ*|.
///
/// With `trivial = Some(tol)`, the eigenvalue nearest to 0 is removed first; it must lie
/// within tol·max(1, ‖A‖_max) of 0, else [`DdeError::TrivialMissing`] (its distance is
/// reported as |e^λ − 1|, as for a multiplier).
pub fn ode_spectrum(a: &Mat<f64>, trivial: Option<f64>) -> Result<Spectrum, DdeError> {
    let n = a.nrows();
    let mut lambda: Vec<c64> = a.eigenvalues().map_err(|_| DdeError::EigenFailed(n))?;
    let mut trivial_distance = None;
    if let Some(tol) = trivial {
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)].abs())
            .fold(1.0, f64::max);
        let nearest =
            (0..lambda.len()).min_by(|&i, &j| lambda[i].norm().total_cmp(&lambda[j].norm()));
        let Some(idx) = nearest.filter(|&i| lambda[i].norm() < tol * scale) else {
            let l = nearest.map_or(c64::new(f64::NAN, f64::NAN), |i| lambda[i]);
            return Err(DdeError::TrivialMissing {
                tol,
                nearest_re: l.re.exp() * l.im.cos(),
                nearest_im: l.re.exp() * l.im.sin(),
                distance: l.norm(),
            });
        };
        trivial_distance = Some(lambda[idx].norm());
        lambda.swap_remove(idx);
    }
    let right = lambda
        .iter()
        .copied()
        .fold(c64::new(f64::NEG_INFINITY, 0.0), |best, l| {
            if l.re > best.re || (l.re == best.re && l.im > best.im) {
                l
            } else {
                best
            }
        });
    let radius = right.re.exp();
    Ok(Spectrum {
        dominant: c64::new(radius * right.im.cos(), radius * right.im.sin()),
        spectral_radius: radius,
        growth_rate: right.re,
        frequency: right.im.abs(),
        step: 1.0,
        trivial_distance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillator λ = −0.1 ± 2i beside a zero eigenvalue (removed) and a stiff
    /// mode λ = −1e6.
    #[test]
    fn rightmost_eigenvalue_and_the_trivial_root() {
        let mut a = Mat::<f64>::zeros(4, 4);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -4.01;
        a[(1, 1)] = -0.2;
        a[(3, 3)] = -1e6;
        let s = ode_spectrum(&a, Some(1e-8)).unwrap();
        assert!((s.growth_rate + 0.1).abs() < 1e-12);
        assert!((s.frequency - 2.0).abs() < 1e-12);
        assert!(s.stable());
        a[(2, 2)] = 0.5; // no zero eigenvalue any more
        assert!(matches!(
            ode_spectrum(&a, Some(1e-8)),
            Err(DdeError::TrivialMissing { .. })
        ));
        let s = ode_spectrum(&a, None).unwrap();
        assert!((s.growth_rate - 0.5).abs() < 1e-12 && !s.stable());
    }
}
