//! Natural modes of a stepped (multi-section) drill string, docs/model.md#modes-of-the-stepped-string.
//!
//! Each section is uniform. Axial motion uses the state `[X, N = EA X']`, wavenumber
//! `β = ω √(ρ/E)` and impedance `Z = EA β`; torsion uses `[Θ, T = GJ Θ']`, `κ = ω √(ρ/G)`,
//! `Z = GJ κ`. Across a section of length ℓ the state is multiplied by the transfer matrix
//! of docs/model.md#modes-of-the-stepped-string,
//!
//! ```text
//! T_i(ω) = [[ cos βℓ ,  sin(βℓ)/Z ], [ −Z sin βℓ , cos βℓ ]]
//! ```
//!
//! Free–free: start `[1, 0]` at the top; the roots are the zeros of the bit force
//! `(T_n ⋯ T_1)_21`. Fixed–free: start `[0, 1]`; the roots are the zeros of `(T_n ⋯ T_1)_22`.
//!
//! Internally the force is carried as `Y = N / Z_i` (`Z_i` of the current section). Then a
//! section is a pure rotation of `(X, Y)` by the angle `βℓ`, and a junction multiplies `Y` by
//! the ω-independent ratio `z_i / z_{i+1}`, with `z = A√(Eρ)` (or `J√(Gρ)`), i.e. `Z = ω z`.

use std::f64::consts::{FRAC_PI_2, PI};

/// One uniform section, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProps {
    /// Length ℓ \[m\].
    pub length: f64,
    /// Cross-section area A \[m²\].
    pub area: f64,
    /// Polar second moment of area J \[m⁴\].
    pub polar_moment: f64,
    /// Young's modulus E \[Pa\].
    pub youngs_modulus: f64,
    /// Shear modulus G \[Pa\].
    pub shear_modulus: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

/// Which boundary-value problem the modes solve (docs/model.md#modes-of-the-stepped-string).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Axial, free top and free bit (the hook-load model); the rigid mode ω = 0 is excluded.
    AxialFreeFree,
    /// Axial, fixed top and free bit (the constant-top-velocity comparison model, docs/model.md#top-boundary-conditions).
    AxialFixedFree,
    /// Torsional, fixed top and free bit (docs/model.md#modes-of-the-stepped-string).
    TorsionalFixedFree,
}

impl Family {
    fn is_axial(self) -> bool {
        !matches!(self, Family::TorsionalFixedFree)
    }

    fn top_fixed(self) -> bool {
        !matches!(self, Family::AxialFreeFree)
    }
}

/// One elastic mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Natural frequency [rad/s].
    pub omega: f64,
    /// `∫ρA X² dx` (axial, kg) or `∫ρJ Θ² dx` (torsion, kg·m²), closed form per section (docs/model.md#modes-of-the-stepped-string).
    pub modal_mass: f64,
    /// Shape value at the top, x = 0.
    pub top: f64,
    /// Shape value at the bit, x = L.
    pub bit: f64,
    /// Per section `[a, b]`: `X(x0 + s) = a cos(k s) + b sin(k s)`, `k = ω / c_i`, `0 ≤ s ≤ ℓ_i`.
    coeffs: Vec<[f64; 2]>,
}

/// Derived per-section data for one family.
#[derive(Debug, Clone)]
struct Segment {
    /// Top coordinate of the section.
    x0: f64,
    len: f64,
    /// Wave speed c = √(E/ρ) or √(G/ρ).
    speed: f64,
    /// EA or GJ.
    stiffness: f64,
    /// ρA or ρJ.
    inertia: f64,
    /// z = stiffness / speed = inertia · speed (so Z = ω z).
    impedance: f64,
}

/// The first modes of one family of a stepped string.
#[derive(Debug, Clone)]
pub struct ModeSet {
    /// The boundary-value problem.
    pub family: Family,
    /// Elastic modes, in increasing frequency.
    pub modes: Vec<Mode>,
    props: Vec<SectionProps>,
    segments: Vec<Segment>,
}

/// Errors from [`ModeSet::compute`].
#[derive(Debug, thiserror::Error)]
pub enum ModesError {
    /// The section list is empty.
    #[error("no sections given")]
    NoSections,
    /// A section property is not finite and positive.
    #[error("section {index}: {field} must be finite and positive, got {value}")]
    InvalidSection {
        /// Index of the section in the input slice.
        index: usize,
        /// Name of the offending field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A quantity derived from valid properties over- or underflowed.
    #[error("section {index}: derived {quantity} is not finite and positive")]
    Overflow {
        /// Index of the section (or 0 for string totals).
        index: usize,
        /// What overflowed.
        quantity: &'static str,
    },
    /// The root of the frequency equation could not be bracketed or refined.
    #[error("root {index} of the {family:?} frequency equation not found")]
    RootNotFound {
        /// Family being solved.
        family: Family,
        /// Zero-based mode index.
        index: usize,
    },
}

fn validate(sections: &[SectionProps]) -> Result<(), ModesError> {
    if sections.is_empty() {
        return Err(ModesError::NoSections);
    }
    for (index, s) in sections.iter().enumerate() {
        let fields = [
            ("length", s.length),
            ("area", s.area),
            ("polar_moment", s.polar_moment),
            ("youngs_modulus", s.youngs_modulus),
            ("shear_modulus", s.shear_modulus),
            ("density", s.density),
        ];
        for (field, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModesError::InvalidSection {
                    index,
                    field,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn segments(sections: &[SectionProps], family: Family) -> Result<Vec<Segment>, ModesError> {
    validate(sections)?;
    let mut x0 = 0.0;
    let mut out = Vec::with_capacity(sections.len());
    for (index, s) in sections.iter().enumerate() {
        let (modulus, geom) = if family.is_axial() {
            (s.youngs_modulus, s.area)
        } else {
            (s.shear_modulus, s.polar_moment)
        };
        let seg = Segment {
            x0,
            len: s.length,
            speed: modulus.sqrt() / s.density.sqrt(),
            stiffness: modulus * geom,
            inertia: s.density * geom,
            impedance: geom * modulus.sqrt() * s.density.sqrt(),
        };
        let checks = [
            ("wave speed", seg.speed),
            ("stiffness", seg.stiffness),
            ("inertia per length", seg.inertia),
            ("impedance", seg.impedance),
            ("travel time", seg.len / seg.speed),
        ];
        for (quantity, v) in checks {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModesError::Overflow { index, quantity });
            }
        }
        x0 += s.length;
        out.push(seg);
    }
    if !x0.is_finite() {
        return Err(ModesError::Overflow {
            index: 0,
            quantity: "total length",
        });
    }
    Ok(out)
}

/// Junction map of the phase ψ (X = R sin ψ, Y = R cos ψ) when Y is multiplied by `r > 0`.
/// It is increasing in ψ and maps each quarter `[mπ/2, (m+1)π/2]` onto itself.
fn junction_phase(psi: f64, r: f64) -> f64 {
    let q = (psi / FRAC_PI_2).floor();
    let d = psi - q * FRAC_PI_2;
    let (s, c) = d.sin_cos();
    let dn = if q.rem_euclid(2.0) == 0.0 {
        // ψ = 2mπ/2 + d: (X, Y) ∝ ±(sin d, cos d).
        s.atan2(r * c)
    } else {
        // ψ = (2m+1)π/2 + d: (X, Y) ∝ ±(cos d, −sin d).
        (r * s).atan2(c)
    };
    q * FRAC_PI_2 + dn
}

/// Prüfer phase of the state at the bit, starting from `psi0` at the top.
fn end_phase(segs: &[Segment], psi0: f64, omega: f64) -> f64 {
    let mut psi = psi0;
    for (i, s) in segs.iter().enumerate() {
        if i > 0 {
            psi = junction_phase(psi, segs[i - 1].impedance / s.impedance);
        }
        psi += omega * s.len / s.speed;
    }
    psi
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on P_n).
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = nf * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() <= 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// `u − sin u`, accurate also for small `u`.
fn u_minus_sin(u: f64) -> f64 {
    if u.abs() > 0.5 {
        return u - u.sin();
    }
    // u³/3! − u⁵/5! + …
    let u2 = u * u;
    let mut term = u * u2 / 6.0;
    let mut sum: f64 = 0.0;
    let mut k = 3.0;
    while term.abs() > 1e-18 * sum.abs().max(f64::MIN_POSITIVE) {
        sum += term;
        term *= -u2 / ((k + 1.0) * (k + 2.0));
        k += 2.0;
    }
    sum
}

/// `∫_0^ℓ μ (a cos ks + b sin ks)² ds` in closed form (docs/model.md#modes-of-the-stepped-string generalized).
fn section_mass(mu: f64, a: f64, b: f64, k: f64, len: f64) -> f64 {
    let u = 2.0 * k * len;
    let cos_part = (2.0 * u - u_minus_sin(u)) / (4.0 * k); // ℓ/2 + sin(2kℓ)/(4k)
    let sin_part = u_minus_sin(u) / (4.0 * k); // ℓ/2 − sin(2kℓ)/(4k)
    let s = (k * len).sin();
    mu * (a * a * cos_part + b * b * sin_part + a * b * s * s / k)
}

/// `a cos(ks) + b sin(ks)` or, with `deriv`, its derivative.
fn eval_coeffs(c: [f64; 2], k: f64, s: f64, deriv: bool) -> f64 {
    let [a, b] = c;
    let (sn, cs) = (k * s).sin_cos();
    if deriv {
        k * (-a * sn + b * cs)
    } else {
        a * cs + b * sn
    }
}

/// Builds the mode at a root `omega` by propagating `[X, N/Z]` section by section.
fn build_mode(segs: &[Segment], family: Family, omega: f64) -> Option<Mode> {
    let (mut x, mut y): (f64, f64) = if family.top_fixed() {
        (0.0, 1.0)
    } else {
        (1.0, 0.0)
    };
    let mut coeffs: Vec<[f64; 2]> = Vec::with_capacity(segs.len());
    for (i, s) in segs.iter().enumerate() {
        if i > 0 {
            y *= segs[i - 1].impedance / s.impedance;
        }
        let norm = x.hypot(y);
        if !(1e-150..=1e150).contains(&norm) {
            // Rescale everything computed so far (the shape is normalized below anyway).
            for c in coeffs.iter_mut() {
                c[0] /= norm;
                c[1] /= norm;
            }
            x /= norm;
            y /= norm;
        }
        coeffs.push([x, y]);
        let (sn, cs) = (omega * s.len / s.speed).sin_cos();
        let (xn, yn) = (x * cs + y * sn, -x * sn + y * cs);
        x = xn;
        y = yn;
    }
    let bit_raw = x;
    // Exact max |X| per section: X = R sin(φ + ks), φ = atan2(a, b).
    let mut max_abs: f64 = 0.0;
    for (c, s) in coeffs.iter().zip(segs) {
        let [a, b] = *c;
        let r = a.hypot(b);
        let phi = a.atan2(b);
        let th = omega * s.len / s.speed;
        let first_peak = ((phi - FRAC_PI_2) / PI).ceil();
        let last_peak = ((phi + th - FRAC_PI_2) / PI).floor();
        let m = if last_peak >= first_peak {
            r
        } else {
            let (sn, cs) = th.sin_cos();
            a.abs().max((a * cs + b * sn).abs())
        };
        max_abs = max_abs.max(m);
    }
    if !(max_abs.is_finite() && max_abs > 0.0) {
        return None;
    }
    let top_raw = coeffs[0][0];
    let sign = if bit_raw.abs() > 1e-12 * max_abs {
        bit_raw.signum()
    } else if top_raw != 0.0 {
        top_raw.signum()
    } else {
        1.0
    };
    let scale = sign / max_abs;
    for c in coeffs.iter_mut() {
        c[0] *= scale;
        c[1] *= scale;
    }
    let modal_mass: f64 = coeffs
        .iter()
        .zip(segs)
        .map(|(c, s)| section_mass(s.inertia, c[0], c[1], omega / s.speed, s.len))
        .sum();
    if !(modal_mass.is_finite() && modal_mass > 0.0) {
        return None;
    }
    let last = segs.len() - 1;
    let bit = eval_coeffs(
        coeffs[last],
        omega / segs[last].speed,
        segs[last].len,
        false,
    );
    Some(Mode {
        omega,
        modal_mass,
        top: coeffs[0][0],
        bit,
        coeffs,
    })
}

impl ModeSet {
    /// The first `count` elastic modes of `family` for the string `sections` (top to bit).
    ///
    /// Normalization: `max_x |X_j(x)| = 1` (computed exactly per section) and `X_j(L) ≥ 0`
    /// (if `|X_j(L)|` is below `1e-12`, `X_j(0) > 0` instead). The free–free rigid mode ω = 0
    /// is not included.
    ///
    /// Root finding (docs/model.md#modes-of-the-stepped-string). Write the scaled state as `X = R sin ψ`, `N/Z_i = R cos ψ`
    /// (a Prüfer phase). Across section i, ψ grows by exactly `ω ℓ_i / c_i`; at a junction
    /// `N/Z` is multiplied by the constant `z_i/z_{i+1}`, which moves ψ monotonically and
    /// never out of its quarter `[mπ/2, (m+1)π/2]`. Hence the bit phase `ψ_L(ω)` is continuous
    /// and strictly increasing, starts at `ψ_L(0) = ψ_0` (π/2 free top, 0 fixed top), and
    /// the bit force vanishes exactly where `ψ_L = π/2 + nπ`. The j-th elastic root is the
    /// unique solution of `ψ_L(ω) = π/2 + jπ` (free–free, j ≥ 1) or `π/2 + (j−1)π`
    /// (fixed–free), bracketed by `|ψ_L − ψ_0 − ωΣℓ_i/c_i| ≤ (n−1)π/2`. The phase is O(1)
    /// per wavelength whatever the impedance ratios, so no root can be skipped and no scan
    /// step has to be chosen (a sign-change scan of `(T)_21` would need a step below the
    /// smallest root spacing, which has no a-priori lower bound for strongly contrasting
    /// sections). Each root is refined by Brent's method to ≈ 1e-14 relative.
    pub fn compute(
        sections: &[SectionProps],
        family: Family,
        count: usize,
    ) -> Result<ModeSet, ModesError> {
        let segs = segments(sections, family)?;
        let travel: f64 = segs.iter().map(|s| s.len / s.speed).sum();
        if !(travel.is_finite() && travel > 0.0) {
            return Err(ModesError::Overflow {
                index: 0,
                quantity: "total travel time",
            });
        }
        let (psi0, first_target) = if family.top_fixed() {
            (0.0, FRAC_PI_2)
        } else {
            (FRAC_PI_2, FRAC_PI_2 + PI)
        };
        let slack = (segs.len() - 1) as f64 * FRAC_PI_2;
        let mut modes = Vec::with_capacity(count);
        let mut prev = 0.0;
        for index in 0..count {
            let not_found = ModesError::RootNotFound { family, index };
            let target = first_target + index as f64 * PI;
            let f = |w: f64| end_phase(&segs, psi0, w) - target;
            let mut lo = ((target - psi0 - slack) / travel * (1.0 - 1e-9)).max(prev);
            if f(lo) > 0.0 {
                lo = prev;
            }
            let mut hi = (target - psi0 + slack) / travel * (1.0 + 1e-9) + f64::MIN_POSITIVE;
            let mut tries = 0;
            while f(hi) < 0.0 {
                hi *= 2.0;
                tries += 1;
                if tries > 60 || !hi.is_finite() {
                    return Err(not_found);
                }
            }
            let omega = crate::numerics::brent(f, lo, hi, 1e-15 * hi, 200).ok_or(not_found)?;
            let mode = build_mode(&segs, family, omega)
                .ok_or(ModesError::RootNotFound { family, index })?;
            prev = omega;
            modes.push(mode);
        }
        Ok(ModeSet {
            family,
            modes,
            props: sections.to_vec(),
            segments: segs,
        })
    }

    /// Locates global `x` (clamped within 1e-12 L of [0, L]); a junction belongs to the lower section.
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let l = self.total_length();
        if !x.is_finite() || x < -1e-12 * l || x > l * (1.0 + 1e-12) {
            return None;
        }
        let x = x.clamp(0.0, l);
        let last = self.segments.len() - 1;
        self.segments
            .iter()
            .enumerate()
            .find(|(i, s)| x < s.x0 + s.len || *i == last)
            .map(|(i, s)| (i, (x - s.x0).clamp(0.0, s.len)))
    }

    #[cfg(test)]
    /// `X_j(x)` (axial) or `Θ_j(x)` (torsion), `x` measured down from the top, `0 ≤ x ≤ L`.
    /// Returns NaN if `j` is not a mode index or `x` is outside the string.
    pub fn shape(&self, j: usize, x: f64) -> f64 {
        match (j < self.modes.len(), self.locate(x)) {
            (true, Some((i, s))) => self.eval_local(j, i, s, false),
            _ => f64::NAN,
        }
    }

    /// `dX_j/dx` (or `dΘ_j/dx`); at a junction, the slope of the lower section.
    /// Returns NaN if `j` is not a mode index or `x` is outside the string.
    pub fn slope(&self, j: usize, x: f64) -> f64 {
        match (j < self.modes.len(), self.locate(x)) {
            (true, Some((i, s))) => self.eval_local(j, i, s, true),
            _ => f64::NAN,
        }
    }

    /// `L = Σ ℓ_i` \[m\].
    pub fn total_length(&self) -> f64 {
        self.props.iter().map(|s| s.length).sum()
    }

    /// `m = Σ ρ_i A_i ℓ_i` \[kg\] (the axial mass, whatever the family); the rigid-mode modal mass.
    pub fn total_mass(&self) -> f64 {
        self.props
            .iter()
            .map(|s| s.density * s.area * s.length)
            .sum()
    }

    #[cfg(test)]
    /// Generic Gauss–Legendre matrix `∫ w(i, x) f_p f_q dx` over the basis (optionally with
    /// the constant function 1 first); `deriv` uses slopes instead of values.
    fn quad_matrix(
        &self,
        w: impl Fn(usize, f64) -> f64,
        with_rigid: bool,
        deriv: bool,
    ) -> Vec<Vec<f64>> {
        let off = usize::from(with_rigid);
        let n = self.modes.len() + off;
        let mut out = vec![vec![0.0; n]; n];
        let mut vals = vec![0.0; n];
        self.quadrature(|i, x, weight| {
            let s = x - self.segments[i].x0;
            if with_rigid {
                vals[0] = if deriv { 0.0 } else { 1.0 };
            }
            for (j, v) in vals.iter_mut().skip(off).enumerate() {
                *v = self.eval_local(j, i, s, deriv);
            }
            let c = weight * w(i, x);
            for (p, row) in out.iter_mut().enumerate() {
                let cp = c * vals[p];
                for (q, e) in row.iter_mut().enumerate() {
                    *e += cp * vals[q];
                }
            }
        });
        out
    }

    fn eval_local(&self, j: usize, i: usize, s: f64, deriv: bool) -> f64 {
        let m = &self.modes[j];
        eval_coeffs(m.coeffs[i], m.omega / self.segments[i].speed, s, deriv)
    }

    /// Calls `visit(section, x, weight)` for every Gauss–Legendre node. Per section
    /// `n = max(200, ⌈2 k_max ℓ⌉ + 50)` nodes (capped at 20 000), k_max the largest wavenumber.
    /// A product of two modes oscillates at up to `k_max ℓ` rad over the mapped [−1, 1]; an
    /// n-point rule integrates such a cosine to rounding once n ≳ k_max ℓ / 2 + O(10), so
    /// this has a factor ≈ 4 of margin.
    fn quadrature(&self, mut visit: impl FnMut(usize, f64, f64)) {
        let omega_max = self.modes.last().map_or(0.0, |m| m.omega);
        let mut cache: Vec<(usize, Vec<f64>, Vec<f64>)> = Vec::new();
        for (i, s) in self.segments.iter().enumerate() {
            let waves = 2.0 * omega_max / s.speed * s.len;
            let n = if waves.is_finite() {
                ((waves.ceil() as usize).saturating_add(50)).clamp(200, 20_000)
            } else {
                20_000
            };
            let pos = match cache.iter().position(|c| c.0 == n) {
                Some(p) => p,
                None => {
                    let (x, w) = gauss_legendre(n);
                    cache.push((n, x, w));
                    cache.len() - 1
                }
            };
            let (_, nodes, weights) = &cache[pos];
            let half = 0.5 * s.len;
            for (t, w) in nodes.iter().zip(weights) {
                visit(i, s.x0 + half * (1.0 + t), half * w);
            }
        }
    }

    #[cfg(test)]
    /// `C_ij = ∫_0^L c(x) X_i X_j dx` (docs/model.md#modes-of-the-stepped-string), Gauss–Legendre per section; `c(section, x)`
    /// receives the section index and the global `x` (it should be smooth within a section;
    /// jumps belong at section boundaries). With `with_rigid`, index 0 is the
    /// constant function `X_0 ≡ 1` (the free–free rigid mode) and the elastic modes follow.
    pub fn damping_matrix(&self, c: impl Fn(usize, f64) -> f64, with_rigid: bool) -> Vec<Vec<f64>> {
        self.quad_matrix(c, with_rigid, false)
    }

    /// `e_k = ∫_0^L c(x) X_k dx` over the elastic modes (docs/model.md#modes-of-the-stepped-string), Gauss–Legendre per section.
    pub fn load_vector(&self, c: impl Fn(usize, f64) -> f64) -> Vec<f64> {
        let mut out = vec![0.0; self.modes.len()];
        self.quadrature(|i, x, weight| {
            let s = x - self.segments[i].x0;
            let cw = weight * c(i, x);
            for (k, e) in out.iter_mut().enumerate() {
                *e += cw * self.eval_local(k, i, s, false);
            }
        });
        out
    }

    #[cfg(test)]
    /// `∫ ρA X_i X_j dx` (axial) or `∫ ρJ Θ_i Θ_j dx` (torsion) by quadrature (index 0 = the
    /// constant function with `with_rigid`); should equal `diag(m, m_1, …)` (docs/model.md#modes-of-the-stepped-string).
    pub fn mass_matrix_quadrature(&self, with_rigid: bool) -> Vec<Vec<f64>> {
        self.quad_matrix(|i, _| self.segments[i].inertia, with_rigid, false)
    }

    #[cfg(test)]
    /// `∫ EA X_i' X_j' dx` or `∫ GJ Θ_i' Θ_j' dx` by quadrature; should equal
    /// `diag(0, m_1 ω_1², …)` (docs/model.md#modes-of-the-stepped-string).
    pub fn stiffness_matrix_quadrature(&self, with_rigid: bool) -> Vec<Vec<f64>> {
        self.quad_matrix(|i, _| self.segments[i].stiffness, with_rigid, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const E: f64 = 210e9;
    const G: f64 = 79e9;
    const RHO: f64 = 7850.0;

    fn tube(length: f64, od: f64, id: f64) -> SectionProps {
        SectionProps {
            length,
            area: PI / 4.0 * (od * od - id * id),
            polar_moment: PI / 32.0 * (od.powi(4) - id.powi(4)),
            youngs_modulus: E,
            shear_modulus: G,
            density: RHO,
        }
    }

    /// docs/parameters.md#the-default-set-rec: drill pipe 1000 m + BHA 200 m.
    fn default_string() -> Vec<SectionProps> {
        vec![tube(1000.0, 0.1270, 0.1086), tube(200.0, 0.17145, 0.07144)]
    }

    fn uniform(length: f64) -> Vec<SectionProps> {
        vec![tube(length, 0.1270, 0.1086)]
    }

    /// A hard case: 100:1 impedance steps, a 2 m heavy section, a 0.5 m soft section,
    /// and a different material.
    fn strongly_stepped() -> Vec<SectionProps> {
        let pipe = tube(600.0, 0.1270, 0.1086);
        let heavy = SectionProps {
            length: 2.0,
            area: 100.0 * pipe.area,
            polar_moment: 300.0 * pipe.polar_moment,
            ..pipe
        };
        let alu = SectionProps {
            length: 300.0,
            area: 0.2 * pipe.area,
            polar_moment: 0.15 * pipe.polar_moment,
            youngs_modulus: 70e9,
            shear_modulus: 26e9,
            density: 2700.0,
        };
        let soft = SectionProps {
            length: 0.5,
            area: 0.01 * pipe.area,
            polar_moment: 0.01 * pipe.polar_moment,
            ..pipe
        };
        vec![pipe, heavy, alu, soft, tube(150.0, 0.17145, 0.07144)]
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn props_of(s: &SectionProps, family: Family) -> (f64, f64) {
        // (modulus, geometric property)
        if family == Family::TorsionalFixedFree {
            (s.shear_modulus, s.polar_moment)
        } else {
            (s.youngs_modulus, s.area)
        }
    }

    /// Literal docs/model.md#modes-of-the-stepped-string transfer-matrix product applied to the top state;
    /// returns [X(L), N(L)] with the physical force N.
    fn spec_transfer(sections: &[SectionProps], family: Family, omega: f64) -> [f64; 2] {
        let mut s = if family == Family::AxialFreeFree {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        for sec in sections {
            let (m, g) = props_of(sec, family);
            let beta = omega * (sec.density / m).sqrt();
            let z = m * g * beta;
            let (sn, cs) = (beta * sec.length).sin_cos();
            s = [cs * s[0] + sn / z * s[1], -z * sn * s[0] + cs * s[1]];
        }
        s
    }

    /// The literal docs/model.md#modes-of-the-stepped-string bit force changes sign between ω(1 − tol) and ω(1 + tol). (A residual
    /// relative to X(L) is not a fair measure: modes localized away from the bit have a tiny X(L).)
    fn brackets_spec_root(sections: &[SectionProps], family: Family, omega: f64, tol: f64) -> bool {
        let lo = spec_transfer(sections, family, omega * (1.0 - tol))[1];
        let hi = spec_transfer(sections, family, omega * (1.0 + tol))[1];
        (lo > 0.0) != (hi > 0.0)
    }

    /// Linear finite elements with consistent mass; eigenvalues by Sturm-sequence bisection
    /// (Sylvester inertia of the tridiagonal K − λM). Returns ω_j for the elastic modes.
    fn fe_omegas(
        sections: &[SectionProps],
        family: Family,
        elements: &[usize],
        count: usize,
    ) -> Vec<f64> {
        let nn = elements.iter().sum::<usize>() + 1;
        let (mut kd, mut md) = (vec![0.0; nn], vec![0.0; nn]);
        let (mut ko, mut mo) = (vec![0.0; nn - 1], vec![0.0; nn - 1]);
        let mut node = 0;
        for (sec, &ne) in sections.iter().zip(elements) {
            let (m, g) = props_of(sec, family);
            let (stiff, mu) = (m * g, sec.density * g);
            let h = sec.length / ne as f64;
            for _ in 0..ne {
                kd[node] += stiff / h;
                kd[node + 1] += stiff / h;
                ko[node] -= stiff / h;
                md[node] += mu * h / 3.0;
                md[node + 1] += mu * h / 3.0;
                mo[node] += mu * h / 6.0;
                node += 1;
            }
        }
        let start = usize::from(family != Family::AxialFreeFree);
        let below = |lam: f64| {
            let mut neg = 0;
            let mut p = 1.0;
            for i in start..nn {
                let d = kd[i] - lam * md[i];
                let mut q = if i == start {
                    d
                } else {
                    let e = ko[i - 1] - lam * mo[i - 1];
                    d - e * e / p
                };
                if q == 0.0 {
                    q = -1e-300;
                }
                if q < 0.0 {
                    neg += 1;
                }
                p = q;
            }
            neg
        };
        let rigid = usize::from(family == Family::AxialFreeFree);
        (1..=count)
            .map(|j| {
                let target = j + rigid;
                let (mut lo, mut hi) = (0.0, 1.0);
                while below(hi) < target {
                    lo = hi;
                    hi *= 4.0;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if below(mid) >= target {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if hi - lo <= 1e-15 * hi {
                        break;
                    }
                }
                (0.5 * (lo + hi)).sqrt()
            })
            .collect()
    }

    /// Sign changes of the shape, sampling every section at ≤ a quarter of its half-wavelength
    /// and at every junction (so no pair of zeros can hide between samples).
    fn sign_changes(set: &ModeSet, j: usize) -> usize {
        let omega = set.modes[j].omega;
        let mut xs = Vec::new();
        for s in &set.segments {
            let k = omega / s.speed;
            let n = ((s.len * k / (PI / 4.0)).ceil() as usize).max(4) * 4;
            for i in 0..=n {
                xs.push(s.x0 + s.len * i as f64 / n as f64);
            }
        }
        let mut changes = 0;
        let mut last = 0.0;
        for x in xs {
            let v = set.shape(j, x);
            if v.abs() < 1e-14 {
                continue;
            }
            if last != 0.0 && (v > 0.0) != (last > 0.0) {
                changes += 1;
            }
            last = v;
        }
        changes
    }

    #[test]
    fn gauss_legendre_is_exact_for_polynomials_and_accurate_for_cosines() {
        let (x, w) = gauss_legendre(7);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        let m12: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(12)).sum();
        assert!((m12 - 2.0 / 13.0).abs() < 1e-14, "{m12}");
        let (x, w) = gauss_legendre(200);
        let c: f64 = x.iter().zip(&w).map(|(x, w)| w * (40.0 * x).cos()).sum();
        assert!((c - 2.0 * 40f64.sin() / 40.0).abs() < 1e-14, "{c}");
        let (x, w) = gauss_legendre(1);
        assert_eq!((x[0], w[0]), (0.0, 2.0));
    }

    #[test]
    fn u_minus_sin_matches_direct_formula_and_series() {
        for u in [0.6, 1.0, 3.0] {
            assert_eq!(u_minus_sin(u), u - u.sin());
        }
        // near 0.5 both branches agree to rounding of the direct formula
        let u = 0.4999;
        assert!(rel(u_minus_sin(u), u - u.sin()) < 1e-13);
        let u = 1e-4;
        assert!(rel(u_minus_sin(u), u.powi(3) / 6.0 - u.powi(5) / 120.0) < 1e-15);
    }

    #[test]
    fn v5_uniform_free_free_frequencies() {
        let set = ModeSet::compute(&uniform(1200.0), Family::AxialFreeFree, 3).unwrap();
        let c = (E / RHO).sqrt();
        let expected = [13.54077, 27.08155, 40.62232];
        for (j, m) in set.modes.iter().enumerate() {
            let exact = (j + 1) as f64 * PI * c / 1200.0;
            assert!(rel(m.omega, exact) < 1e-12, "{} {}", m.omega, exact);
            assert!((m.omega - expected[j]).abs() < 5e-6, "{}", m.omega);
        }
    }

    #[test]
    fn v5_uniform_torsion_fixed_free_frequencies() {
        let set = ModeSet::compute(&uniform(1200.0), Family::TorsionalFixedFree, 3).unwrap();
        let ct = (G / RHO).sqrt();
        let expected = [4.15257, 12.45772, 20.76287];
        for (j, m) in set.modes.iter().enumerate() {
            let exact = (2 * j + 1) as f64 * PI * ct / 2400.0;
            assert!(rel(m.omega, exact) < 1e-12, "{} {}", m.omega, exact);
            assert!((m.omega - expected[j]).abs() < 5e-6, "{}", m.omega);
        }
    }

    #[test]
    fn v5_uniform_free_free_participation_is_two_over_mass() {
        let set = ModeSet::compute(&uniform(1200.0), Family::AxialFreeFree, 5).unwrap();
        let mt = set.total_mass();
        for m in &set.modes {
            assert!(rel(m.bit * m.bit / m.modal_mass, 2.0 / mt) < 1e-12);
            // normalization: |X(L)| = 1 = max, sign ≥ 0
            assert!((m.bit - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn default_axial_free_free_frequencies_and_participations() {
        let set = ModeSet::compute(&default_string(), Family::AxialFreeFree, 8).unwrap();
        let w = [
            10.2162, 25.0069, 40.6223, 56.2378, 71.0285, 81.2446, 91.4608, 106.2515,
        ];
        for (m, w) in set.modes.iter().zip(w) {
            assert!((m.omega - w).abs() < 1e-4, "{} vs {}", m.omega, w);
        }
        let p = [1.12985e-5, 3.29365e-6, 2.30105e-6, 3.29365e-6];
        for (m, p) in set.modes.iter().zip(p) {
            let got = m.bit * m.bit / m.modal_mass;
            assert!(rel(got, p) < 1e-5, "{got} vs {p}");
        }
        // the BHA mode: participation 3.529e-5 (4 digits), larger than the rigid body's 1/m
        let m6 = &set.modes[5];
        let p6 = m6.bit * m6.bit / m6.modal_mass;
        assert!((p6 - 3.529e-5).abs() < 0.0005e-5, "{p6}");
        assert!(p6 > 1.0 / set.total_mass());
        assert!(
            rel(set.total_mass(), 56_680.3) < 1e-6,
            "{}",
            set.total_mass()
        );
    }

    #[test]
    fn default_torsional_fixed_free_frequencies_and_participations() {
        let set = ModeSet::compute(&default_string(), Family::TorsionalFixedFree, 8).unwrap();
        let w = [
            2.4035, 10.5443, 20.0765, 29.7543, 39.2866, 47.4274, 52.2343, 60.3752,
        ];
        for (m, w) in set.modes.iter().zip(w) {
            assert!((m.omega - w).abs() < 1e-4, "{} vs {}", m.omega, w);
        }
        let p = [6.20718e-3, 1.05908e-3, 4.75573e-4, 4.75573e-4];
        for (m, p) in set.modes.iter().zip(p) {
            let got = m.bit * m.bit / m.modal_mass;
            assert!(rel(got, p) < 1e-5, "{got} vs {p}");
            assert_eq!(m.top, 0.0);
        }
    }

    #[test]
    fn default_axial_fixed_free_frequencies_and_participations() {
        let set = ModeSet::compute(&default_string(), Family::AxialFixedFree, 3).unwrap();
        let w = [4.2511, 17.3894, 32.7861];
        let p = [2.54978e-5, 5.37768e-6, 2.50997e-6];
        for ((m, w), p) in set.modes.iter().zip(w).zip(p) {
            assert!((m.omega - w).abs() < 1e-4, "{} vs {}", m.omega, w);
            let got = m.bit * m.bit / m.modal_mass;
            assert!(rel(got, p) < 1e-5, "{got} vs {p}");
        }
    }

    #[test]
    fn roots_satisfy_the_spec_frequency_equations() {
        let s = default_string();
        let (a1, a2, j1, j2) = (s[0].area, s[1].area, s[0].polar_moment, s[1].polar_moment);
        let (l1, l2) = (1000.0, 200.0);
        let ca = (E / RHO).sqrt();
        let ct = (G / RHO).sqrt();
        for m in ModeSet::compute(&s, Family::AxialFreeFree, 8)
            .unwrap()
            .modes
        {
            let b = m.omega / ca;
            // same-material form of f_a, normalized by its coefficient scale
            let f = a1 * (b * l1).sin() * (b * l2).cos() + a2 * (b * l1).cos() * (b * l2).sin();
            assert!(f.abs() / (a1 + a2) < 1e-12, "{f}");
        }
        for m in ModeSet::compute(&s, Family::TorsionalFixedFree, 8)
            .unwrap()
            .modes
        {
            let k = m.omega / ct;
            let f = j1 * (k * l1).cos() * (k * l2).cos() - j2 * (k * l1).sin() * (k * l2).sin();
            assert!(f.abs() / (j1 + j2) < 1e-12, "{f}");
        }
        for m in ModeSet::compute(&s, Family::AxialFixedFree, 5)
            .unwrap()
            .modes
        {
            let b = m.omega / ca;
            let f = a1 * (b * l1).cos() * (b * l2).cos() - a2 * (b * l1).sin() * (b * l2).sin();
            assert!(f.abs() / (a1 + a2) < 1e-12, "{f}");
        }
    }

    /// Closed-form two-section coefficients (docs/model.md#modes-of-the-stepped-string (A)/(B), docs/model.md#modes-of-the-stepped-string (A)/(B)) → (C1, C2), and
    /// the closed-form shape.
    fn closed_two_section(s: &[SectionProps], family: Family, omega: f64) -> (f64, f64) {
        let (m1, g1) = props_of(&s[0], family);
        let (m2, g2) = props_of(&s[1], family);
        let k1 = omega * (s[0].density / m1).sqrt();
        let k2 = omega * (s[1].density / m2).sqrt();
        let z1 = m1 * g1 * k1;
        let z2 = m2 * g2 * k2;
        let (t1, t2) = (k1 * s[0].length, k2 * s[1].length);
        if family == Family::AxialFreeFree {
            if t2.cos().hypot(t1.cos()) > t2.sin().hypot(t1.sin()) {
                (t2.cos(), t1.cos())
            } else {
                (-z2 * t2.sin(), z1 * t1.sin())
            }
        } else if t2.cos().hypot(t1.sin()) > t2.sin().hypot(t1.cos()) {
            (t2.cos(), t1.sin())
        } else {
            (z2 * t2.sin(), z1 * t1.cos())
        }
    }

    #[test]
    fn two_section_shapes_and_masses_match_closed_forms() {
        let s = default_string();
        let (l1, l) = (s[0].length, 1200.0);
        for family in [
            Family::AxialFreeFree,
            Family::TorsionalFixedFree,
            Family::AxialFixedFree,
        ] {
            let set = ModeSet::compute(&s, family, 8).unwrap();
            let torsion = family == Family::TorsionalFixedFree;
            let c = if torsion {
                (G / RHO).sqrt()
            } else {
                (E / RHO).sqrt()
            };
            for (j, m) in set.modes.iter().enumerate() {
                let (c1, c2) = closed_two_section(&s, family, m.omega);
                let k = m.omega / c;
                let scale = m.bit / c2;
                let (c1, c2) = (c1 * scale, c2 * scale);
                let first = |x: f64| {
                    if family == Family::AxialFreeFree {
                        (k * x).cos()
                    } else {
                        (k * x).sin()
                    }
                };
                for i in 0..=60 {
                    let x = l * i as f64 / 60.0;
                    let closed = if x <= l1 {
                        c1 * first(x)
                    } else {
                        c2 * (k * (l - x)).cos()
                    };
                    let got = set.shape(j, x);
                    assert!(
                        (got - closed).abs() < 1e-10,
                        "{family:?} {j} {x}: {got} {closed}"
                    );
                }
                // docs/model.md#modes-of-the-stepped-string closed-form modal mass
                let (g1, g2) = if torsion {
                    (s[0].polar_moment, s[1].polar_moment)
                } else {
                    (s[0].area, s[1].area)
                };
                let sgn = if family == Family::AxialFreeFree {
                    1.0
                } else {
                    -1.0
                };
                let (la, lb) = (l1, l - l1);
                let mm = RHO * g1 * c1 * c1 * (la / 2.0 + sgn * (2.0 * k * la).sin() / (4.0 * k))
                    + RHO * g2 * c2 * c2 * (lb / 2.0 + (2.0 * k * lb).sin() / (4.0 * k));
                assert!(rel(m.modal_mass, mm) < 1e-11, "{family:?} {j}");
            }
        }
    }

    #[test]
    fn shapes_are_normalized_to_unit_max_with_nonnegative_bit() {
        for sections in [default_string(), strongly_stepped()] {
            for family in [
                Family::AxialFreeFree,
                Family::TorsionalFixedFree,
                Family::AxialFixedFree,
            ] {
                let set = ModeSet::compute(&sections, family, 8).unwrap();
                let l = set.total_length();
                for (j, m) in set.modes.iter().enumerate() {
                    assert!(m.bit >= 0.0);
                    assert_eq!(m.bit, set.shape(j, l));
                    assert_eq!(m.top, set.shape(j, 0.0));
                    let n = 200_000;
                    let max = (0..=n)
                        .map(|i| set.shape(j, l * i as f64 / n as f64).abs())
                        .fold(0.0, f64::max);
                    // sampled max ≤ exact max = 1, and close to it (step 6 mm, k ≤ 0.1 /m)
                    assert!(max <= 1.0 + 1e-12, "{max}");
                    assert!(max > 1.0 - 1e-4, "{family:?} {j}: {max}");
                }
            }
        }
    }

    #[test]
    fn mass_and_stiffness_orthogonality_including_rigid_mode() {
        for sections in [default_string(), strongly_stepped()] {
            let set = ModeSet::compute(&sections, Family::AxialFreeFree, 8).unwrap();
            let mm = set.mass_matrix_quadrature(true);
            let kk = set.stiffness_matrix_quadrature(true);
            let mut masses = vec![set.total_mass()];
            masses.extend(set.modes.iter().map(|m| m.modal_mass));
            let mut stiff = vec![0.0];
            stiff.extend(set.modes.iter().map(|m| m.modal_mass * m.omega * m.omega));
            for i in 0..masses.len() {
                assert!(rel(mm[i][i], masses[i]) < 1e-10, "{i}");
                if i > 0 {
                    assert!(
                        rel(kk[i][i], stiff[i]) < 1e-9,
                        "{i}: {} {}",
                        kk[i][i],
                        stiff[i]
                    );
                }
                for j in 0..masses.len() {
                    if i != j {
                        let o = mm[i][j].abs() / (masses[i] * masses[j]).sqrt();
                        assert!(o < 1e-8, "M {i} {j}: {o}");
                    }
                    if i != j && i > 0 && j > 0 {
                        let o = kk[i][j].abs() / (stiff[i] * stiff[j]).sqrt();
                        assert!(o < 1e-8, "K {i} {j}: {o}");
                    }
                }
            }
            // rigid row of K is zero
            assert!(kk[0].iter().all(|&v| v == 0.0));
        }
        for family in [Family::TorsionalFixedFree, Family::AxialFixedFree] {
            let set = ModeSet::compute(&strongly_stepped(), family, 8).unwrap();
            let mm = set.mass_matrix_quadrature(false);
            let kk = set.stiffness_matrix_quadrature(false);
            for (i, mi) in set.modes.iter().enumerate() {
                assert!(rel(mm[i][i], mi.modal_mass) < 1e-10);
                assert!(rel(kk[i][i], mi.modal_mass * mi.omega * mi.omega) < 1e-9);
                for (j, mj) in set.modes.iter().enumerate() {
                    if i != j {
                        let o = mm[i][j].abs() / (mi.modal_mass * mj.modal_mass).sqrt();
                        assert!(o < 1e-8, "{family:?} {i} {j}: {o}");
                    }
                }
            }
        }
    }

    #[test]
    fn many_modes_keep_adaptive_quadrature_accurate() {
        // 200 modes: products oscillate at up to k_max ℓ ≈ 5e2 rad over the pipe's [−1, 1],
        // more than a fixed 200-node rule integrates (it needs n ≳ k_max ℓ / 2)
        let n = 200;
        let set = ModeSet::compute(&default_string(), Family::AxialFreeFree, n).unwrap();
        assert!(set.modes[n - 1].omega / (E / RHO).sqrt() * 1000.0 > 500.0);
        let mm = set.mass_matrix_quadrature(true);
        let mut masses = vec![set.total_mass()];
        masses.extend(set.modes.iter().map(|m| m.modal_mass));
        for i in 0..=n {
            assert!(rel(mm[i][i], masses[i]) < 1e-10, "{i}");
            for j in 0..i {
                assert!(
                    mm[i][j].abs() < 1e-8 * (masses[i] * masses[j]).sqrt(),
                    "{i} {j}"
                );
            }
        }
    }

    #[test]
    fn two_equal_sections_equal_uniform_formulas() {
        let s = vec![tube(700.0, 0.1270, 0.1086), tube(500.0, 0.1270, 0.1086)];
        let c = (E / RHO).sqrt();
        let ct = (G / RHO).sqrt();
        let ff = ModeSet::compute(&s, Family::AxialFreeFree, 6).unwrap();
        let mt = ff.total_mass();
        for (j, m) in ff.modes.iter().enumerate() {
            let exact = (j + 1) as f64 * PI * c / 1200.0;
            assert!(rel(m.omega, exact) < 1e-12);
            assert!(rel(m.bit * m.bit / m.modal_mass, 2.0 / mt) < 1e-11);
            for x in [0.0, 123.0, 700.0, 1000.0] {
                let closed = (if j % 2 == 0 { -1.0 } else { 1.0 }) * (exact / c * x).cos();
                assert!((ff.shape(j, x) - closed).abs() < 1e-11);
            }
        }
        let tf = ModeSet::compute(&s, Family::TorsionalFixedFree, 6).unwrap();
        let ij = RHO * s[0].polar_moment * 1200.0;
        for (j, m) in tf.modes.iter().enumerate() {
            let exact = (2 * j + 1) as f64 * PI * ct / 2400.0;
            assert!(rel(m.omega, exact) < 1e-12);
            // Θ = ± sin κx, I = ρJL/2, Θ(L)² = 1
            assert!(rel(m.modal_mass, ij / 2.0) < 1e-11);
        }
    }

    #[test]
    fn splitting_a_section_changes_nothing() {
        let s = default_string();
        let mut split = vec![SectionProps {
            length: 400.0,
            ..s[0]
        }];
        split.push(SectionProps {
            length: 600.0,
            ..s[0]
        });
        split.push(SectionProps {
            length: 150.0,
            ..s[1]
        });
        split.push(SectionProps {
            length: 50.0,
            ..s[1]
        });
        for family in [
            Family::AxialFreeFree,
            Family::TorsionalFixedFree,
            Family::AxialFixedFree,
        ] {
            let a = ModeSet::compute(&s, family, 8).unwrap();
            let b = ModeSet::compute(&split, family, 8).unwrap();
            for (j, (ma, mb)) in a.modes.iter().zip(&b.modes).enumerate() {
                assert!(rel(mb.omega, ma.omega) < 1e-10, "{family:?} {j}");
                let pa = ma.bit * ma.bit / ma.modal_mass;
                let pb = mb.bit * mb.bit / mb.modal_mass;
                assert!(rel(pb, pa) < 1e-10);
                for x in [0.0, 250.0, 400.0, 999.0, 1100.0, 1150.0, 1200.0] {
                    assert!((a.shape(j, x) - b.shape(j, x)).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn strongly_stepped_string_matches_fine_finite_elements() {
        // Richardson-extrapolated FE (h ≈ 0.5 m and 0.25 m; λ error O(h²) → O(h⁴)), plus the
        // consistent-mass upper-bound property ω_FE ≥ ω. Any skipped or spurious root would
        // shift the index and fail by far more than the tolerance.
        let s = strongly_stepped();
        let coarse: Vec<usize> = s
            .iter()
            .map(|x| ((x.length / 0.5).ceil() as usize).max(8))
            .collect();
        let fine: Vec<usize> = coarse.iter().map(|n| 2 * n).collect();
        for family in [
            Family::AxialFreeFree,
            Family::TorsionalFixedFree,
            Family::AxialFixedFree,
        ] {
            let n = 12;
            let set = ModeSet::compute(&s, family, n).unwrap();
            let wc = fe_omegas(&s, family, &coarse, n);
            let wf = fe_omegas(&s, family, &fine, n);
            for j in 0..n {
                let w = set.modes[j].omega;
                assert!(
                    wf[j] >= w * (1.0 - 1e-12),
                    "{family:?} {j}: {} < {w}",
                    wf[j]
                );
                let ext = ((4.0 * wf[j] * wf[j] - wc[j] * wc[j]) / 3.0).sqrt();
                assert!(rel(ext, w) < 1e-7, "{family:?} {j}: fe {ext} vs {w}");
            }
        }
    }

    #[test]
    fn fine_scan_of_spec_frequency_function_counts_the_same_roots() {
        // Sign changes of the literal docs/model.md#modes-of-the-stepped-string bit force on a grid Δω = π/(400 Σℓ/c), up to
        // midway between mode n and n+1.
        for sections in [default_string(), strongly_stepped()] {
            for family in [
                Family::AxialFreeFree,
                Family::TorsionalFixedFree,
                Family::AxialFixedFree,
            ] {
                let n = 10;
                let set = ModeSet::compute(&sections, family, n + 1).unwrap();
                let travel: f64 = set.segments.iter().map(|s| s.len / s.speed).sum();
                let dw = PI / (400.0 * travel);
                let stop = 0.5 * (set.modes[n - 1].omega + set.modes[n].omega);
                let mut w = dw;
                let mut last = spec_transfer(&sections, family, w)[1];
                let mut changes = 0;
                let mut roots = Vec::new();
                while w < stop {
                    let wn = w + dw;
                    let v = spec_transfer(&sections, family, wn)[1];
                    if (v > 0.0) != (last > 0.0) {
                        changes += 1;
                        roots.push(w);
                    }
                    last = v;
                    w = wn;
                }
                assert_eq!(changes, n, "{family:?}");
                for (r, m) in roots.iter().zip(&set.modes) {
                    assert!(m.omega >= *r && m.omega <= r + dw * 1.000001);
                    // the spec function changes sign within ±1e-12 relative of the root
                    assert!(
                        brackets_spec_root(&sections, family, m.omega, 1e-12),
                        "{family:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn mode_j_has_the_sturm_number_of_nodes() {
        for sections in [default_string(), strongly_stepped()] {
            for family in [
                Family::AxialFreeFree,
                Family::TorsionalFixedFree,
                Family::AxialFixedFree,
            ] {
                let set = ModeSet::compute(&sections, family, 10).unwrap();
                for j in 0..10 {
                    let expected = if family == Family::AxialFreeFree {
                        j + 1
                    } else {
                        j
                    };
                    assert_eq!(sign_changes(&set, j), expected, "{family:?} {j}");
                }
            }
        }
    }

    #[test]
    fn slope_matches_finite_difference_and_force_is_continuous() {
        let s = default_string();
        let set = ModeSet::compute(&s, Family::AxialFreeFree, 4).unwrap();
        let (ea1, ea2) = (E * s[0].area, E * s[1].area);
        for j in 0..4 {
            for x in [10.0, 500.0, 1100.0] {
                let h = 1e-3;
                let fd = (set.shape(j, x + h) - set.shape(j, x - h)) / (2.0 * h);
                let k = set.modes[j].omega / (E / RHO).sqrt();
                // central-difference error ≤ k³h²/6 ≈ 1e-13 here
                assert!((set.slope(j, x) - fd).abs() < 1e-10 * k, "{j} {x}");
            }
            // junction: slope at L1 is the BHA's; just above is the pipe's
            let n_below = ea2 * set.slope(j, 1000.0);
            let n_above = ea1 * set.slope(j, 1000.0 - 1e-7);
            assert!(
                (n_below - n_above).abs() < 1e-6 * n_below.abs().max(1.0),
                "{j}"
            );
            // free ends: zero force
            assert!(set.slope(j, 0.0).abs() < 1e-15);
            assert!(set.slope(j, 1200.0).abs() < 1e-12);
        }
    }

    #[test]
    fn damping_mass_proportional_is_diagonal() {
        let alpha = 0.5;
        for sections in [default_string(), strongly_stepped()] {
            let set = ModeSet::compute(&sections, Family::AxialFreeFree, 8).unwrap();
            let segs = set.segments.clone();
            let c = set.damping_matrix(|i, _| alpha * segs[i].inertia, true);
            let mut masses = vec![set.total_mass()];
            masses.extend(set.modes.iter().map(|m| m.modal_mass));
            for i in 0..masses.len() {
                for j in 0..masses.len() {
                    let expected = if i == j { alpha * masses[i] } else { 0.0 };
                    let err = (c[i][j] - expected).abs() / (alpha * (masses[i] * masses[j]).sqrt());
                    assert!(err < 1e-10, "{i} {j}: {err}");
                }
            }
            let t = ModeSet::compute(&sections, Family::TorsionalFixedFree, 6).unwrap();
            let tsegs = t.segments.clone();
            let ct = t.damping_matrix(|i, _| alpha * tsegs[i].inertia, false);
            assert_eq!(ct.len(), 6);
            for (i, m) in t.modes.iter().enumerate() {
                assert!(rel(ct[i][i], alpha * m.modal_mass) < 1e-10);
            }
        }
    }

    #[test]
    fn damping_uniform_per_length_couples_rigid_and_elastic_modes() {
        let s = default_string();
        let c = 3.0; // N·s/m²
        let set = ModeSet::compute(&s, Family::AxialFreeFree, 6).unwrap();
        let d = set.damping_matrix(|_, _| c, true);
        assert!(rel(d[0][0], c * 1200.0) < 1e-13);
        let beta_c = (E / RHO).sqrt();
        for (j, m) in set.modes.iter().enumerate() {
            let b = m.omega / beta_c;
            let (c1, c2) = (m.top, m.bit);
            let (t1, t2) = (b * 1000.0, b * 200.0);
            let c0j = c * (c1 * t1.sin() + c2 * t2.sin()) / b;
            // absolute tolerance on the scale c·L: mode 6 (ω = πc/L2, βL1 = 5π, βL2 = π) has
            // ∫X = 0 exactly, a consequence of the 5:1 length ratio
            let scale = c * 1200.0;
            assert!(
                (d[0][j + 1] - c0j).abs() < 1e-12 * scale,
                "{j}: {} {c0j}",
                d[0][j + 1]
            );
            assert!((d[j + 1][0] - c0j).abs() < 1e-12 * scale);
            if j == 5 {
                assert!(d[0][j + 1].abs() < 1e-12 * scale);
            } else {
                assert!(
                    d[0][j + 1].abs() > 1e-3 * scale,
                    "coupling must be non-zero: {j}"
                );
            }
            let cjj = c
                * (c1 * c1 * (500.0 + (2.0 * t1).sin() / (4.0 * b))
                    + c2 * c2 * (100.0 + (2.0 * t2).sin() / (4.0 * b)));
            assert!(rel(d[j + 1][j + 1], cjj) < 1e-10);
        }
        // load vector with the same c equals the rigid row
        let e = set.load_vector(|_, _| c);
        for j in 0..6 {
            assert!((e[j] - d[0][j + 1]).abs() < 1e-14 * c * 1200.0);
        }
    }

    #[test]
    fn load_vector_mass_proportional_torsion_uniform_shaft() {
        let s = uniform(1200.0);
        let set = ModeSet::compute(&s, Family::TorsionalFixedFree, 5).unwrap();
        let alpha = 0.7;
        let rj = RHO * s[0].polar_moment;
        let e = set.load_vector(|_, _| alpha * rj);
        for (k, m) in set.modes.iter().enumerate() {
            let kappa = m.omega / (G / RHO).sqrt();
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 }; // Θ_k = sign·sin κx, Θ_k(L) = 1
            let closed = alpha * rj * sign * (1.0 - (kappa * 1200.0).cos()) / kappa;
            assert!(rel(e[k], closed) < 1e-12, "{k}: {} {closed}", e[k]);
            assert!((m.bit - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_gives_errors_not_panics() {
        assert!(matches!(
            ModeSet::compute(&[], Family::AxialFreeFree, 3),
            Err(ModesError::NoSections)
        ));
        let good = default_string()[0];
        let cases: [(SectionProps, &str); 6] = [
            (
                SectionProps {
                    length: 0.0,
                    ..good
                },
                "length",
            ),
            (SectionProps { area: -1.0, ..good }, "area"),
            (
                SectionProps {
                    polar_moment: f64::NAN,
                    ..good
                },
                "polar_moment",
            ),
            (
                SectionProps {
                    youngs_modulus: f64::INFINITY,
                    ..good
                },
                "youngs_modulus",
            ),
            (
                SectionProps {
                    shear_modulus: 0.0,
                    ..good
                },
                "shear_modulus",
            ),
            (
                SectionProps {
                    density: -0.0,
                    ..good
                },
                "density",
            ),
        ];
        for (bad, name) in cases {
            match ModeSet::compute(&[good, bad], Family::TorsionalFixedFree, 2) {
                Err(ModesError::InvalidSection { index, field, .. }) => {
                    assert_eq!((index, field), (1, name));
                }
                other => panic!("{name}: {other:?}"),
            }
        }
        let huge = SectionProps {
            youngs_modulus: 1e300,
            area: 1e300,
            ..good
        };
        assert!(matches!(
            ModeSet::compute(&[huge], Family::AxialFreeFree, 1),
            Err(ModesError::Overflow { .. })
        ));
        let set = ModeSet::compute(&default_string(), Family::AxialFreeFree, 2).unwrap();
        assert!(set.shape(2, 10.0).is_nan());
        assert!(set.shape(0, -1.0).is_nan());
        assert!(set.slope(0, 1300.0).is_nan());
        assert!(set.shape(0, f64::NAN).is_nan());
        let empty = ModeSet::compute(&default_string(), Family::AxialFreeFree, 0).unwrap();
        assert!(empty.modes.is_empty());
        assert_eq!(empty.damping_matrix(|_, _| 1.0, true).len(), 1);
        assert!(ModesError::NoSections.to_string().contains("no sections"));
    }

    fn arb_section() -> impl Strategy<Value = SectionProps> {
        (
            0.0f64..3.0,   // log10 length 1 m .. 1 km
            -4.0f64..-1.0, // log10 area
            -7.0f64..-3.0, // log10 J
            5e10f64..3e11,
            2e10f64..1e11,
            2000.0f64..16000.0,
        )
            .prop_map(|(l, a, j, e, g, rho)| SectionProps {
                length: 10f64.powf(l),
                area: 10f64.powf(a),
                polar_moment: 10f64.powf(j),
                youngs_modulus: e,
                shear_modulus: g,
                density: rho,
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        #[test]
        fn random_strings_give_consistent_modes(
            sections in proptest::collection::vec(arb_section(), 1..5)
        ) {
            for family in [Family::AxialFreeFree, Family::TorsionalFixedFree, Family::AxialFixedFree] {
                let n = 6;
                let set = ModeSet::compute(&sections, family, n).unwrap();
                let mut prev = 0.0;
                for (j, m) in set.modes.iter().enumerate() {
                    prop_assert!(m.omega > prev);
                    prev = m.omega;
                    prop_assert!(brackets_spec_root(&sections, family, m.omega, 1e-11));
                    let nodes = if family == Family::AxialFreeFree { j + 1 } else { j };
                    prop_assert_eq!(sign_changes(&set, j), nodes);
                    prop_assert!(m.bit >= 0.0);
                }
                let rigid = family == Family::AxialFreeFree;
                let mm = set.mass_matrix_quadrature(rigid);
                let off = usize::from(rigid);
                let mut masses: Vec<f64> = if rigid { vec![mm[0][0]] } else { vec![] };
                masses.extend(set.modes.iter().map(|m| m.modal_mass));
                for i in 0..n + off {
                    prop_assert!((mm[i][i] - masses[i]).abs() < 1e-9 * masses[i]);
                    for j in 0..n + off {
                        if i != j {
                            prop_assert!(mm[i][j].abs() < 1e-8 * (masses[i] * masses[j]).sqrt());
                        }
                    }
                }
            }
        }
    }
}
