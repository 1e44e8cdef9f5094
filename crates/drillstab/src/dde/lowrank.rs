//! Numerical rank of a full delay matrix and its exact-enough factorization B = b F.
//!
//! A delay term `B x(t − τ)` with rank r < n only needs the history of the r signals
//! `s = F x`: the semi-discretized map then has size n + D·r instead of n + D·n, and for
//! r = 1 the count-certified structured route ([`super::large`]) applies.
//!
//! Tolerances, relative to the size of B, with `tol = max(rel, max(n, 1)·ε)`
//! (ε = `f64::EPSILON`, `rel` the caller's relative tolerance, [`DEFAULT_TOLERANCE`] for
//! [`super::LinearDde::with_delay_matrices`]):
//!
//! * rank: the number of singular values σ_i > tol·σ_max;
//! * acceptance: a factorization is used only if ‖B − b F‖_F ≤ [`ACCEPT_FACTOR`]·tol·‖B‖_F;
//!   otherwise the term stays full (b = B, F = I).
//!
//! The factors are chosen to stay simple:
//!
//! * rank one: b is the column of B of largest norm, F = fᵀ with f_j = ⟨b, B e_j⟩/⟨b, b⟩
//!   (so f_p = 1 at the pivot column and f_j = 0 exactly on zero columns; a matrix
//!   `b eᵢᵀ` gives F = eᵢᵀ, a selection row);
//! * r equal to the number of nonzero columns: b = those columns, F = selection rows;
//! * otherwise b = U_r Σ_r, F = V_rᵀ from the thin SVD of the nonzero columns.

use faer::Mat;

/// Safety factor of the acceptance test over the rank tolerance (round-off of the
/// product b F itself is a few ε per entry).
pub const ACCEPT_FACTOR: f64 = 4.0;

/// The relative rank tolerance of [`super::LinearDde::with_delay_matrices`].
///
/// Not max(n,1)·ε alone: the case files drillstab writes (`linearize --json`) carry 10
/// significant digits, so a rank-one B read back from one has σ₂/σ₁ of order 1e-11
/// (rounding of 5e-11 per entry). Dropping singular values below 1e-9·σ_max perturbs B by
/// less than that relative amount, which moves the characteristic roots far less than the
/// semi-discretization error at any step the engine accepts (O(h²) for first order).
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// max(rel, max(n, 1)·ε) for a matrix with n rows.
pub fn relative_tolerance(n: usize, rel: f64) -> f64 {
    rel.max(n.max(1) as f64 * f64::EPSILON)
}

fn frobenius(m: &Mat<f64>) -> f64 {
    m.norm_l2()
}

/// Indices of the columns with a nonzero entry.
fn nonzero_columns(b: &Mat<f64>) -> Vec<usize> {
    (0..b.ncols())
        .filter(|&j| (0..b.nrows()).any(|i| b[(i, j)] != 0.0))
        .collect()
}

/// The numerical rank of B: #{σ_i > max(rel, max(n,1)·ε)·σ_max} (0 for B = 0; None when
/// the SVD fails or B has a non-finite entry).
pub fn numerical_rank(b: &Mat<f64>, rel: f64) -> Option<usize> {
    if !(0..b.ncols()).all(|j| (0..b.nrows()).all(|i| b[(i, j)].is_finite())) {
        return None;
    }
    let cols = nonzero_columns(b);
    if cols.is_empty() {
        return Some(0);
    }
    let sub = Mat::from_fn(b.nrows(), cols.len(), |i, c| b[(i, cols[c])]);
    let s = sub.singular_values().ok()?;
    let smax = s.iter().copied().fold(0.0, f64::max);
    let tol = relative_tolerance(b.nrows(), rel) * smax;
    Some(s.iter().filter(|&&x| x > tol).count())
}

/// Accepts (b, F) if ‖B − b F‖_F ≤ ACCEPT_FACTOR·tol·‖B‖_F.
fn accept(full: &Mat<f64>, rel: f64, b: Mat<f64>, f: Mat<f64>) -> Option<(Mat<f64>, Mat<f64>)> {
    let res = frobenius(&(full - &b * &f));
    let bound = ACCEPT_FACTOR * relative_tolerance(full.nrows(), rel) * frobenius(full);
    (res.is_finite() && res <= bound).then_some((b, f))
}

/// Factors a square delay matrix B (n×n) as b F with b n×r, F r×n and r its numerical
/// rank at relative tolerance `rel`, when r < n (see the module documentation for the
/// tolerances and the form of the factors). None when B is zero, of full numerical rank,
/// not finite, or when no factor passes the acceptance test: the caller keeps B full.
pub fn factor(full: &Mat<f64>, rel: f64) -> Option<(Mat<f64>, Mat<f64>)> {
    let n = full.nrows();
    if n < 2 || full.ncols() != n {
        return None;
    }
    let cols = nonzero_columns(full);
    if cols.is_empty() || !(0..n).all(|j| (0..n).all(|i| full[(i, j)].is_finite())) {
        return None;
    }
    // rank one, by the pivot column: O(n²), and exact on b eᵢᵀ and b fᵀ
    let norm2 = |j: usize| (0..n).map(|i| full[(i, j)] * full[(i, j)]).sum::<f64>();
    let p = cols
        .iter()
        .copied()
        .fold((cols[0], -1.0), |best, j| {
            let v = norm2(j);
            if v > best.1 {
                (j, v)
            } else {
                best
            }
        })
        .0;
    let bp = Mat::from_fn(n, 1, |i, _| full[(i, p)]);
    let bb = norm2(p);
    let fr = Mat::from_fn(1, n, |_, j| {
        if j == p {
            1.0
        } else {
            (0..n).map(|i| bp[(i, 0)] * full[(i, j)]).sum::<f64>() / bb
        }
    });
    if let Some(ok) = accept(full, rel, bp, fr) {
        return Some(ok);
    }
    let r = numerical_rank(full, rel)?;
    if r >= n || r == 0 {
        return None;
    }
    if r == cols.len() {
        // the nonzero columns are independent: select them
        let b = Mat::from_fn(n, r, |i, c| full[(i, cols[c])]);
        let f = Mat::from_fn(r, n, |c, j| if j == cols[c] { 1.0 } else { 0.0 });
        return accept(full, rel, b, f);
    }
    let sub = Mat::from_fn(n, cols.len(), |i, c| full[(i, cols[c])]);
    let svd = sub.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let b = Mat::from_fn(n, r, |i, k| u[(i, k)] * s[k]);
    let mut f = Mat::<f64>::zeros(r, n);
    for (c, &j) in cols.iter().enumerate() {
        for k in 0..r {
            f[(k, j)] = v[(c, k)];
        }
    }
    accept(full, rel, b, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The strictest tolerance: max(n,1)·ε alone.
    const EPS: f64 = 0.0;

    /// Deterministic pseudo-random numbers in [−1, 1).
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random(rows: usize, cols: usize, seed: &mut u64) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| lcg(seed))
    }

    #[test]
    fn rank_of_random_products_is_found_and_factored() {
        let mut seed = 7;
        for n in [3, 4, 6, 10, 25] {
            for r in 1..n {
                let full = random(n, r, &mut seed) * random(r, n, &mut seed);
                assert_eq!(numerical_rank(&full, EPS), Some(r), "n = {n}, r = {r}");
                let (b, f) = factor(&full, EPS).expect("a rank-deficient product factors");
                assert_eq!((b.nrows(), b.ncols(), f.nrows(), f.ncols()), (n, r, r, n));
                let res = (&full - &b * &f).norm_l2() / full.norm_l2();
                assert!(
                    res <= ACCEPT_FACTOR * relative_tolerance(n, EPS),
                    "{n} {r}: {res:e}"
                );
            }
            // full rank stays full
            let full = random(n, n, &mut seed);
            assert_eq!(numerical_rank(&full, EPS), Some(n));
            assert!(factor(&full, EPS).is_none());
        }
    }

    #[test]
    fn tiny_noise_below_the_tolerance_keeps_the_low_rank_above_it_does_not() {
        let mut seed = 11;
        let n = 6;
        for r in [1, 2, 4] {
            let exact = random(n, r, &mut seed) * random(r, n, &mut seed);
            let scale = exact.norm_l2();
            // noise of 1e-18·‖B‖ per entry: below max(n,1)·ε ≈ 1.3e-15 even at the
            // strictest tolerance
            let noise = random(n, n, &mut seed) * (1e-18 * scale);
            let noisy = &exact + &noise;
            assert_eq!(numerical_rank(&noisy, EPS), Some(r));
            assert!(factor(&noisy, EPS).is_some(), "r = {r}");
            // noise of 1e-12·‖B‖ (10-digit rounding): low rank at the default tolerance,
            // full at the strictest
            let noise = random(n, n, &mut seed) * (1e-12 * scale);
            let noisy = &exact + &noise;
            assert_eq!(numerical_rank(&noisy, DEFAULT_TOLERANCE), Some(r));
            let (b, f) = factor(&noisy, DEFAULT_TOLERANCE).expect("factors");
            assert!((&noisy - &b * &f).norm_l2() <= 4e-9 * noisy.norm_l2());
            assert_eq!(numerical_rank(&noisy, EPS), Some(n));
            assert!(factor(&noisy, EPS).is_none(), "r = {r}");
            // noise of 1e-6·‖B‖: numerically full at the default tolerance
            let noise = random(n, n, &mut seed) * (1e-6 * scale);
            let noisy = &exact + &noise;
            assert_eq!(numerical_rank(&noisy, DEFAULT_TOLERANCE), Some(n));
            assert!(factor(&noisy, DEFAULT_TOLERANCE).is_none(), "r = {r}");
        }
    }

    #[test]
    fn sparse_columns_give_selection_rows() {
        // B = b e₂ᵀ: F = e₂ᵀ, b = B e₂, exactly
        let n = 5;
        let mut full = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            full[(i, 2)] = (i as f64) - 1.5;
        }
        let (b, f) = factor(&full, EPS).unwrap();
        assert_eq!(f.nrows(), 1);
        for j in 0..n {
            assert_eq!(f[(0, j)], if j == 2 { 1.0 } else { 0.0 });
            assert_eq!(b[(j, 0)], full[(j, 2)]);
        }
        // two independent nonzero columns: two selection rows
        for i in 0..n {
            full[(i, 4)] = ((i * i) as f64) + 1.0;
        }
        let (b, f) = factor(&full, EPS).unwrap();
        assert_eq!((b.ncols(), f.nrows()), (2, 2));
        assert_eq!(
            (f[(0, 2)], f[(1, 4)], f[(0, 4)], f[(1, 2)]),
            (1.0, 1.0, 0.0, 0.0)
        );
        assert_eq!(&b * &f, full);
        // zero and non-finite matrices are left alone
        assert!(factor(&Mat::zeros(n, n), EPS).is_none());
        full[(0, 0)] = f64::NAN;
        assert!(factor(&full, EPS).is_none());
        assert_eq!(numerical_rank(&full, EPS), None);
    }
}
