//! Matrix exponential by scaling and squaring with Padé approximants
//! (Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26 (2005), Algorithm 2.3).

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Scale};

/// θ_m of Higham (2005), Table 2.3: the largest ‖A‖₁ for which the [m/m] Padé
/// approximant has backward error below the unit round-off.
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068),
    (13, 5.371_920_351_148_152),
];

const PADE3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1_512.0,
    56.0,
    1.0,
];
const PADE9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// Operator 1-norm: the largest absolute column sum.
pub fn norm1(a: MatRef<'_, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `e^A` for a square real matrix `A`.
///
/// The degree m ∈ {3, 5, 7, 9, 13} is the smallest whose θ_m bounds ‖A‖₁; above θ₁₃
/// the matrix is scaled by 2^{-s} and the result squared s times. The relative
/// backward error is at the unit round-off (Higham 2005, Thm 2.1).
///
/// `A` must be square and finite; a non-finite entry, or a 1-norm that overflows, gives a
/// NaN result at once.
pub fn expm(a: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "expm: matrix must be square");
    if n == 0 {
        return Mat::zeros(0, 0);
    }
    let norm = norm1(a);
    if !norm.is_finite() {
        // no finite scaling exists (and ⌈log2 ∞⌉ squarings would never end)
        return Mat::from_fn(n, n, |_, _| f64::NAN);
    }
    let eye = Mat::<f64>::identity(n, n);
    let a2 = a * a;
    for &(m, theta) in &THETA[..4] {
        if norm <= theta {
            let coeffs: &[f64] = match m {
                3 => &PADE3,
                5 => &PADE5,
                7 => &PADE7,
                _ => &PADE9,
            };
            let (u, v) = pade_low(a, &a2, &eye, coeffs);
            return pade_solve(u, v);
        }
    }
    let theta13 = THETA[4].1;
    let s = if norm > theta13 {
        (norm / theta13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a = Scale(scale) * a;
    let a2 = Scale(scale * scale) * &a2;
    let a4 = &a2 * &a2;
    let a6 = &a2 * &a4;
    let b = &PADE13;
    let inner_u = Scale(b[13]) * &a6 + Scale(b[11]) * &a4 + Scale(b[9]) * &a2;
    let u_poly = &a6 * &inner_u
        + Scale(b[7]) * &a6
        + Scale(b[5]) * &a4
        + Scale(b[3]) * &a2
        + Scale(b[1]) * &eye;
    let u = &a * &u_poly;
    let inner_v = Scale(b[12]) * &a6 + Scale(b[10]) * &a4 + Scale(b[8]) * &a2;
    let v = &a6 * &inner_v
        + Scale(b[6]) * &a6
        + Scale(b[4]) * &a4
        + Scale(b[2]) * &a2
        + Scale(b[0]) * &eye;
    let mut r = pade_solve(u, v);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

/// U = A Σ b_{2i+1} A^{2i}, V = Σ b_{2i} A^{2i} for the low-degree approximants.
fn pade_low(a: MatRef<'_, f64>, a2: &Mat<f64>, eye: &Mat<f64>, b: &[f64]) -> (Mat<f64>, Mat<f64>) {
    let mut power = eye.clone();
    let mut u_poly = Scale(b[1]) * eye;
    let mut v = Scale(b[0]) * eye;
    for i in 1..b.len() / 2 {
        power = &power * a2;
        u_poly += Scale(b[2 * i + 1]) * &power;
        v += Scale(b[2 * i]) * &power;
    }
    (a * &u_poly, v)
}

/// r_m(A) = (V − U)⁻¹ (V + U).
fn pade_solve(u: Mat<f64>, v: Mat<f64>) -> Mat<f64> {
    let p = &v + &u;
    let q = &v - &u;
    q.partial_piv_lu().solve(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn to_nalgebra(a: &Mat<f64>) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
    }

    fn max_rel_diff(a: &Mat<f64>, b: &nalgebra::DMatrix<f64>) -> f64 {
        let mut num: f64 = 0.0;
        let mut den: f64 = 0.0;
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                num = num.max((a[(i, j)] - b[(i, j)]).abs());
                den = den.max(b[(i, j)].abs());
            }
        }
        num / den
    }

    /// A small deterministic pseudo-random generator (xorshift), so the test
    /// matrices are the same on every run.
    fn lcg(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed as f64 / u64::MAX as f64) * 2.0 - 1.0
    }

    #[test]
    fn rotation_generator_gives_exact_rotation() {
        // exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]], for small and large t
        for &t in &[1e-6, 0.3, 2.0, 17.0, 300.0] {
            let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => -t,
                (1, 0) => t,
                _ => 0.0,
            });
            let e = expm(a.as_ref());
            // squaring a rotation accumulates ~s·ε error; 1e-12 relative to ‖e‖ = 1
            assert!((e[(0, 0)] - t.cos()).abs() < 1e-12, "t = {t}");
            assert!((e[(1, 0)] - t.sin()).abs() < 1e-12, "t = {t}");
            assert!((e[(0, 1)] + t.sin()).abs() < 1e-12, "t = {t}");
        }
    }

    #[test]
    fn jordan_block_gives_exact_polynomial_part() {
        // exp(λI + N) with N nilpotent (3×3 shift) = e^λ (I + N + N²/2)
        let lam = -0.7;
        let a = Mat::from_fn(3, 3, |i, j| {
            if i == j {
                lam
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let e = expm(a.as_ref());
        let el = f64::exp(lam);
        let exact = [[el, el, el / 2.0], [0.0, el, el], [0.0, 0.0, el]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((e[(i, j)] - exact[i][j]).abs() < 1e-15, "({i},{j})");
            }
        }
    }

    #[test]
    fn agrees_with_nalgebra_on_random_matrices() {
        // every branch: norms from 1e-3 (m = 3) to 50 (scaling, s = 4)
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        for &scale in &[1e-3, 0.05, 0.3, 1.0, 3.0, 50.0] {
            for &n in &[1usize, 2, 5, 12, 30] {
                let a = Mat::from_fn(n, n, |_, _| scale * lcg(&mut seed) / (n as f64).sqrt());
                let ours = expm(a.as_ref());
                let oracle = to_nalgebra(&a).exp();
                let d = max_rel_diff(&ours, &oracle);
                assert!(d < 1e-12, "n = {n}, scale = {scale}: rel diff {d:e}");
            }
        }
    }

    #[test]
    fn agrees_with_nalgebra_on_stiff_matrices() {
        // eigenvalues from -1e4 to -1e-2 (a stiff spectrum) with non-normal coupling
        let n = 8;
        let mut seed = 42u64;
        let a = Mat::from_fn(n, n, |i, j| {
            if i == j {
                -(10f64).powf(-2.0 + 6.0 * i as f64 / (n - 1) as f64)
            } else if j > i {
                lcg(&mut seed)
            } else {
                0.0
            }
        });
        let scaled = Scale(1e-3) * &a;
        let ours = expm(scaled.as_ref());
        let oracle = to_nalgebra(&(Scale(1e-3) * &a)).exp();
        let d = max_rel_diff(&ours, &oracle);
        assert!(d < 1e-12, "rel diff {d:e}");
    }

    #[test]
    fn taylor_series_oracle_for_moderate_norm() {
        // exp(A) = Σ A^k/k! summed to convergence in f64 for ‖A‖ ≈ 1
        let n = 6;
        let mut seed = 7u64;
        let a = Mat::from_fn(n, n, |_, _| 0.4 * lcg(&mut seed));
        let mut term = Mat::<f64>::identity(n, n);
        let mut sum = term.clone();
        for k in 1..60 {
            term = Scale(1.0 / k as f64) * (&term * &a);
            sum += &term;
        }
        let e = expm(a.as_ref());
        let mut d: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                d = d.max((e[(i, j)] - sum[(i, j)]).abs());
            }
        }
        assert!(d < 1e-13, "abs diff {d:e}");
    }
}
