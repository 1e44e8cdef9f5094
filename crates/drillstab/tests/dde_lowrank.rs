//! A rank-one delay matrix given in full takes the factored route (issue #12, item 6):
//! x' = A x + b fᵀ x(t − τ), n = 3..6, through the full map (b = B, F = I), the detected
//! factors and the explicit factors give the same dominant multiplier and verdict.

use drillstab::dde::{analyse, DelayTerm, LinearDde, Mapping, Method, Order};
use faer::Mat;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// A = −d I + 0.4·(random), b, f random; d sets the stability margin.
fn system(n: usize, d: f64, seed: &mut u64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = Mat::from_fn(n, n, |i, j| 0.4 * lcg(seed) - if i == j { d } else { 0.0 });
    let b = Mat::from_fn(n, 1, |_, _| lcg(seed));
    let f = Mat::from_fn(1, n, |_, _| lcg(seed));
    (a, b, f)
}

#[test]
fn rank_one_delay_matrix_gives_the_spectrum_of_the_full_and_the_explicit_route() {
    let mut seed = 3;
    let mut verdicts = [0usize; 2];
    for n in 3..=6 {
        for d in [0.2, 1.0, 2.5] {
            let (a, b, f) = system(n, d, &mut seed);
            let full_b = &b * &f;
            let tau = 1.0;
            let full =
                LinearDde::with_full_delay_matrices(a.clone(), vec![full_b.clone()], vec![tau])
                    .unwrap();
            let detected =
                LinearDde::with_delay_matrices(a.clone(), vec![full_b.clone()], vec![tau]).unwrap();
            let explicit = LinearDde::new(a.clone(), vec![DelayTerm { tau, b, f }]).unwrap();
            assert_eq!(full.signal_widths(), vec![n]);
            assert_eq!(detected.signal_widths(), vec![1], "n = {n}");
            // the detected factors reproduce B to the stated tolerance (4·1e-9 relative)
            let res = (&detected.delay_matrix(0) - &full_b).norm_l2() / full_b.norm_l2();
            assert!(res < 4e-9, "{res:e}");
            // k = 20: every map dense; k = 90: the factored maps (n + 90 > 80) take the
            // structured route, the full one (n + 90 n) stays dense
            for k in [20, 90] {
                let m = Method::new(Order::First, k);
                let sf = Mapping::new(&full, &m).unwrap();
                let sd = Mapping::new(&detected, &m).unwrap();
                let se = Mapping::new(&explicit, &m).unwrap();
                assert_eq!(sd.dim(), n + k);
                assert!(sf.dim() >= n * (k + 1));
                let (vf, vd, ve) = (
                    sf.spectrum(None).unwrap(),
                    sd.spectrum(None).unwrap(),
                    se.spectrum(None).unwrap(),
                );
                // tolerance: 1e-10 on |μ*| (round-off of two different maps whose nonzero
                // multipliers coincide in exact arithmetic)
                for (what, v) in [("detected", vd), ("explicit", ve)] {
                    assert!(
                        (v.spectral_radius - vf.spectral_radius).abs() < 1e-10,
                        "n = {n}, d = {d}, k = {k}, {what}: {} vs {}",
                        v.spectral_radius,
                        vf.spectral_radius
                    );
                    assert!((v.frequency - vf.frequency).abs() < 1e-7 * (1.0 + vf.frequency));
                    assert_eq!(v.stable(), vf.stable());
                }
                verdicts[vf.stable() as usize] += 1;
            }
            let (af, ad) = (
                analyse(&full, &Method::new(Order::First, 20), None).unwrap(),
                analyse(&detected, &Method::new(Order::First, 20), None).unwrap(),
            );
            assert_eq!(af.stable, ad.stable);
            assert!((af.rightmost_root - ad.rightmost_root).norm() < 1e-8);
        }
    }
    // both verdicts occur among the cases
    assert!(verdicts[0] > 0 && verdicts[1] > 0, "{verdicts:?}");
}

#[test]
fn a_full_rank_delay_matrix_stays_full() {
    let mut seed = 5;
    for n in 2..=6 {
        let (a, _, _) = system(n, 1.0, &mut seed);
        let b = Mat::from_fn(n, n, |i, j| lcg(&mut seed) + if i == j { 2.0 } else { 0.0 });
        let dde = LinearDde::with_delay_matrices(a, vec![b.clone()], vec![0.7]).unwrap();
        assert_eq!(dde.signal_widths(), vec![n]);
        assert_eq!(dde.delay_matrix(0), b);
    }
}

#[test]
fn rank_two_of_three_delay_matrices_and_a_zero_one() {
    // B of rank 2 with all columns nonzero (SVD factors), and B = 0 (kept as it was)
    let mut seed = 9;
    let n = 5;
    let (a, _, _) = system(n, 1.5, &mut seed);
    let u = Mat::from_fn(n, 2, |_, _| lcg(&mut seed));
    let v = Mat::from_fn(2, n, |_, _| lcg(&mut seed));
    let b2 = &u * &v;
    let dde = LinearDde::with_delay_matrices(
        a.clone(),
        vec![b2.clone(), Mat::zeros(n, n)],
        vec![1.0, 0.5],
    )
    .unwrap();
    assert_eq!(dde.signal_widths(), vec![2, n]);
    let full =
        LinearDde::with_full_delay_matrices(a, vec![b2, Mat::zeros(n, n)], vec![1.0, 0.5]).unwrap();
    let m = Method::new(Order::First, 20);
    let (x, y) = (
        Mapping::new(&dde, &m).unwrap().spectrum(None).unwrap(),
        Mapping::new(&full, &m).unwrap().spectrum(None).unwrap(),
    );
    assert!((x.spectral_radius - y.spectral_radius).abs() < 1e-10);
}
