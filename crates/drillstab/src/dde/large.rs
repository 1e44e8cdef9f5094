//! The dominant multiplier of a large semi-discretization map with one scalar delayed
//! signal, certified by a count of the multipliers outside a circle.
//!
//! With x_{i+1} = P' x_i + Σ_{ℓ≥1} c_ℓ s_{i−ℓ}, s = F x, the characteristic polynomial of
//! the map G (size N = n + D) factors as (matrix-determinant lemma)
//!
//! ```text
//! det(μI − G) = μ^D det(μI − P') q(μ),     q(μ) = 1 − F (μI − P')⁻¹ Σ_ℓ c_ℓ μ^{−ℓ},
//! ```
//!
//! so by the argument principle along |μ| = ρ the number of multipliers outside the
//! circle is
//!
//! ```text
//! Z_out(ρ) = #{eig(P') outside ρ} − W(q, ρ),     W = winding number of q around 0.
//! ```
//!
//! With the eigendecomposition P' = V Λ V⁻¹, q(μ) = 1 − Σ_i Σ_ℓ γ_{iℓ} μ^{−ℓ}/(μ − λ_i),
//! γ_{iℓ} = (F v_i)(V⁻¹c_ℓ)_i, costs O(n·L) per point, so the winding number is cheap even
//! for D in the thousands. Candidates for the dominant multipliers come from a coarse map
//! (k/6 steps per delay, at least 20, size at most [`COARSE_SIZE`]; dense eigenvalues) and
//! from the eigenvalues of P', and are refined by Newton's method on q for
//! the fine map. The answer is returned only if Z_out at a radius just below |μ*| equals the
//! number of refined candidates outside it (so no multiplier was missed); otherwise the
//! caller falls back to the dense eigenvalues.

use super::sdm::{dominant, Mapping, Method, Spectrum, StepChoice};
use super::DdeError;
use crate::numerics::{winding_number, ArgStep};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// Size of the coarse map whose multipliers seed the Newton refinement.
pub const COARSE_SIZE: usize = 300;

/// Evaluations of the winding count per initial sample, at most (then uncertified).
const MAX_REFINEMENTS: usize = 16;

/// Number of coarse multipliers refined (the largest by modulus).
const CANDIDATES: usize = 24;

/// q(μ) and its derivative from the eigen form of P'.
struct Characteristic {
    lambda: Vec<c64>,
    /// γ_{iℓ} per lag: (ℓ, γ_{·ℓ})
    gamma: Vec<(usize, Vec<c64>)>,
    /// 1/(μ − λ_i) of the last [`Characteristic::eval`] (a buffer)
    resolvent: std::cell::RefCell<Vec<c64>>,
}

impl Characteristic {
    /// None when P' is too far from diagonalizable for the eigen form to be trusted.
    fn new(map: &Mapping) -> Option<Self> {
        let n = map.p.nrows();
        let evd = map.p.eigen().ok()?;
        let u = evd.U().to_owned();
        let lambda: Vec<c64> = (0..n).map(|i| evd.S().column_vector()[i]).collect();
        let pc = Mat::<c64>::from_fn(n, n, |i, j| c64::new(map.p[(i, j)], 0.0));
        // residual of P'V = VΛ and the conditioning of V decide whether to trust it
        let res = &pc * &u - Mat::<c64>::from_fn(n, n, |i, j| u[(i, j)] * lambda[j]);
        let scale = map.p.norm_l2().max(1e-300);
        if res.norm_l2() > 1e-9 * scale * u.norm_l2() {
            return None;
        }
        let lu = u.partial_piv_lu();
        let term = &map.terms[0];
        let f = Mat::<c64>::from_fn(1, n, |_, j| c64::new(term.f[(0, j)], 0.0));
        let fv = &f * &u;
        let mut gamma = Vec::new();
        let mut cond_guard = 0.0f64;
        for (lag, c) in &term.lags {
            let cc = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(c[(i, 0)], 0.0));
            let w = lu.solve(&cc);
            // the eigen-expansion must reproduce c (a check of V⁻¹)
            let back = &u * &w - &cc;
            cond_guard = cond_guard.max(back.norm_l2() / cc.norm_l2().max(1e-300));
            gamma.push((*lag, (0..n).map(|i| fv[(0, i)] * w[(i, 0)]).collect()));
        }
        if cond_guard.is_nan() || cond_guard >= 1e-8 {
            return None;
        }
        Some(Self {
            resolvent: std::cell::RefCell::new(Vec::with_capacity(lambda.len())),
            lambda,
            gamma,
        })
    }

    /// (q(μ), q'(μ)): with r_i = 1/(μ − λ_i), S_ℓ = Σ_i γ_{iℓ} r_i and T_ℓ = Σ_i γ_{iℓ} r_i²,
    /// q = 1 − Σ_ℓ μ^{−ℓ} S_ℓ and q' = Σ_ℓ μ^{−ℓ} (ℓ S_ℓ/μ + T_ℓ), since
    /// d/dμ [μ^{−ℓ}/(μ − λ)] = −μ^{−ℓ}[ℓ/μ + 1/(μ − λ)]/(μ − λ) (one division per λ_i).
    fn eval(&self, mu: c64) -> (c64, c64) {
        let (ln_r, th) = (mu.norm().ln(), mu.im.atan2(mu.re));
        let zero = c64::new(0.0, 0.0);
        let mut q = c64::new(1.0, 0.0);
        let mut dq = zero;
        let mut r = self.resolvent.borrow_mut();
        r.clear();
        r.extend(self.lambda.iter().map(|li| c64::new(1.0, 0.0) / (mu - li)));
        for (lag, g) in &self.gamma {
            let l = *lag as f64;
            // μ^{−ℓ} without repeated multiplication
            let pw = c64::from_polar((-l * ln_r).exp(), -l * th);
            let (mut s1, mut s2) = (zero, zero);
            for (gi, ri) in g.iter().zip(r.iter()) {
                let t = gi * ri;
                s1 += t;
                s2 += t * ri;
            }
            q -= pw * s1;
            dq += pw * (s1 * (l / mu) + s2);
        }
        (q, dq)
    }

    /// Newton's method on q from `start`; None if it does not converge.
    fn refine(&self, start: c64) -> Option<c64> {
        let mut mu = start;
        for _ in 0..80 {
            let (q, dq) = self.eval(mu);
            let step = q / dq;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return None;
            }
            mu -= step;
            if step.norm() < 1e-14 * mu.norm().max(1e-3) {
                // a zero of q, not a stall
                return (self.eval(mu).0.norm() < 1e-8).then_some(mu);
            }
        }
        None
    }

    /// Winding number of q around 0 along |μ| = ρ ([`crate::numerics::winding_number`]
    /// from `initial` (at least 64) samples, every accepted step turning the phase by less
    /// than π/4); None if the contour runs (numerically) through a zero or a pole.
    ///
    /// At most [`MAX_REFINEMENTS`] × the initial samples are evaluated (a contour that
    /// grazes a zero would otherwise halve its arcs without end): beyond, None.
    fn winding(&self, rho: f64, initial: usize) -> Option<i64> {
        let m = initial.max(64);
        let left = std::cell::Cell::new(m.saturating_mul(MAX_REFINEMENTS));
        let at = |t: f64| {
            if left.get() == 0 {
                // NaN ends every arc: the count is not certified
                return c64::new(f64::NAN, f64::NAN);
            }
            left.set(left.get() - 1);
            self.eval(c64::from_polar(rho, t)).0
        };
        let rule = ArgStep {
            max_turn: PI / 4.0,
            max_halvings: 49,
            min_modulus: 1e-300,
        };
        let nodes = (0..=m).map(|k| 2.0 * PI * k as f64 / m as f64);
        winding_number(&at, nodes, &rule, 0.05)
    }

    /// Z_out(ρ) = #{λ_i outside ρ} − W(q, ρ).
    fn count_outside(&self, rho: f64, initial: usize) -> Option<i64> {
        let poles = self.lambda.iter().filter(|l| l.norm() > rho).count() as i64;
        Some(poles - self.winding(rho, initial)?)
    }
}

/// The certified dominant multiplier of a large map with a scalar delayed signal, or None
/// when it cannot be certified (the caller then uses dense eigenvalues).
pub(super) fn structured_spectrum(
    map: &Mapping,
    trivial: Option<f64>,
) -> Result<Option<Spectrum>, DdeError> {
    let Some(ch) = Characteristic::new(map) else {
        return Ok(None);
    };
    let h = map.step();
    let depth = map.terms[0].depth;

    // candidates from a coarse map of the same DDE
    let n = map.state_dim();
    let k = map.steps_per_delay();
    let k_coarse = (k / 6).min(COARSE_SIZE.saturating_sub(n)).max(20).min(k);
    let coarse = Mapping::new(
        &map.dde,
        &Method {
            order: map.order,
            steps: StepChoice::StepsPerDelay(k_coarse),
        },
    )?;
    let mut coarse_mu = coarse.multipliers()?;
    coarse_mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let hc = coarse.step();
    let mut found: Vec<c64> = Vec::new();
    let mut trivial_distance = None;
    if let Some(tol) = trivial {
        match ch.refine(c64::new(1.0, 0.0)) {
            Some(mu) if (mu - c64::new(1.0, 0.0)).norm() < tol => {
                trivial_distance = Some((mu - c64::new(1.0, 0.0)).norm());
            }
            _ => return Ok(None),
        }
    }
    for mc in coarse_mu.iter().take(CANDIDATES) {
        if mc.norm() < 1e-12 {
            continue;
        }
        // the same characteristic root λ = ln μ_c / h_c, seen by the fine step
        let lam = c64::new(mc.norm().ln(), mc.im.atan2(mc.re)) / hc;
        let start = (lam * h).exp();
        if let Some(mu) = ch.refine(start) {
            let is_trivial =
                trivial.is_some() && (mu - c64::new(1.0, 0.0)).norm() < trivial.unwrap_or(0.0);
            let duplicate = found
                .iter()
                .any(|f| (f - mu).norm() < 1e-9 * mu.norm().max(1e-9));
            if !is_trivial && !duplicate {
                found.push(mu);
            }
        }
    }
    // modes of P' that the delayed signal neither sees nor drives (γ_i = 0 for every
    // lag) are multipliers of G themselves; the others seed Newton too
    let gmax = ch
        .gamma
        .iter()
        .flat_map(|(_, g)| g.iter().map(|x| x.norm()))
        .fold(0.0, f64::max);
    for (i, li) in ch.lambda.iter().enumerate() {
        let gi = ch
            .gamma
            .iter()
            .map(|(_, g)| g[i].norm())
            .fold(0.0, f64::max);
        let candidate = if gi <= 1e-13 * gmax {
            Some(*li)
        } else {
            ch.refine(*li * (1.0 + 1e-7))
        };
        if let Some(mu) = candidate {
            let is_trivial =
                trivial.is_some() && (mu - c64::new(1.0, 0.0)).norm() < trivial.unwrap_or(0.0);
            let duplicate = found
                .iter()
                .any(|f| (f - mu).norm() < 1e-9 * mu.norm().max(1e-9));
            if !is_trivial && !duplicate && mu.norm() > 1e-12 {
                found.push(mu);
            }
        }
    }
    if found.is_empty() {
        return Ok(None);
    }
    let mu_star = dominant(&found);
    let rho = mu_star.norm() * (1.0 - 1e-6);
    if trivial.is_some() && (rho - 1.0).abs() < 1e-9 {
        return Ok(None);
    }
    let expected = found.iter().filter(|m| m.norm() > rho).count() as i64
        + i64::from(trivial.is_some() && rho < 1.0);
    let initial = 8 * (depth + n);
    match ch.count_outside(rho, initial) {
        Some(c) if c == expected => Ok(Some(Spectrum::from_dominant(mu_star, h, trivial_distance))),
        _ => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dde::{DelayTerm, LinearDde, Order};

    /// 5 coupled damped oscillators with scalar delayed feedback (n = 10).
    fn chain(gain: f64, tau: f64) -> LinearDde {
        let dofs = 5;
        let n = 2 * dofs;
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, 1);
        let mut f = Mat::<f64>::zeros(1, n);
        for j in 0..dofs {
            let w = 3.0 * (j + 1) as f64;
            a[(j, dofs + j)] = 1.0;
            a[(dofs + j, j)] = -w * w - gain;
            a[(dofs + j, dofs + j)] = -0.04 * w;
            b[(dofs + j, 0)] = gain;
            f[(0, j)] = 1.0;
        }
        LinearDde::new(a, vec![DelayTerm { tau, b, f }]).unwrap()
    }

    #[test]
    fn structured_and_dense_agree_on_large_maps() {
        for (gain, order) in [
            (0.5, Order::First),
            (3.0, Order::First),
            (3.0, Order::ZerothUpdated),
            (12.0, Order::First),
        ] {
            let dde = chain(gain, 2.0);
            let map = Mapping::new(&dde, &Method::new(order, 700)).unwrap();
            let structured = structured_spectrum(&map, None).unwrap().expect("certified");
            let dense = map.dense_spectrum(None).unwrap();
            let d = (structured.dominant - dense.dominant).norm();
            assert!(
                d < 1e-9,
                "gain {gain} {order:?}: {} vs {}",
                structured.dominant,
                dense.dominant
            );
        }
    }

    #[test]
    fn the_count_matches_the_dense_eigenvalues() {
        let dde = chain(3.0, 1.0);
        let map = Mapping::new(&dde, &Method::new(Order::First, 150)).unwrap();
        let ch = Characteristic::new(&map).unwrap();
        let mu = map.multipliers().unwrap();
        for rho in [0.3, 0.9, 0.99, 0.999, 1.0005] {
            let dense = mu.iter().filter(|m| m.norm() > rho).count() as i64;
            assert_eq!(ch.count_outside(rho, 2000), Some(dense), "ρ = {rho}");
        }
    }

    #[test]
    fn the_trivial_multiplier_is_found_and_removed() {
        // x' = −x + x(t − 1) plus a decoupled oscillator: λ = 0 is a root
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => -1.0,
            (1, 2) => 1.0,
            (2, 1) => -4.0,
            (2, 2) => -0.1,
            _ => 0.0,
        });
        let b = Mat::from_fn(3, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let f = Mat::from_fn(1, 3, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let dde = LinearDde::new(a, vec![DelayTerm { tau: 1.0, b, f }]).unwrap();
        let map = Mapping::new(&dde, &Method::new(Order::First, 600)).unwrap();
        let s = structured_spectrum(&map, Some(1e-8))
            .unwrap()
            .expect("certified");
        let d = map.dense_spectrum(Some(1e-8)).unwrap();
        // the decoupled oscillator (not seen by the delayed signal) is the dominant mode
        assert!(
            (s.growth_rate + 0.05).abs() < 1e-3 && (s.frequency - 4f64.sqrt()).abs() < 0.01,
            "{s:?}"
        );
        assert!(
            (s.dominant - d.dominant).norm() < 1e-9,
            "{} vs {}",
            s.dominant,
            d.dominant
        );
        assert!(s.trivial_distance.unwrap() < 1e-10);
    }
}
