//! Small scalar numerics shared by the modules: evenly spaced values ([`linspace`]),
//! Brent's root finder and the argument principle.
//!
//! # The argument principle
//!
//! For f meromorphic inside and on a closed contour C traversed once counterclockwise, with
//! no zero or pole on C,
//!
//! ```text
//! N − P = (1/2π) Δ_C arg f,
//! ```
//!
//! N and P the numbers of zeros and poles inside C (with multiplicity): the winding number of
//! the curve f(C) around 0. [`arg_change`] measures the continuous change of arg f(p(t))
//! along a parametrized path p(t) from samples. Between two samples it takes the principal
//! value of arg(f(b)/f(a)), which is the true change exactly when that change lies in (−π, π).
//! Refinement rule: an interval is accepted when its principal step is below
//! [`ArgStep::max_turn`] (δ < π), otherwise it is halved (at most
//! [`ArgStep::max_halvings`] times). A winding is missed only if arg f turns by 2π − δ or
//! more inside an accepted interval; that cannot happen when the partition resolves f, i.e.
//! |d arg f(p(t))/dt| · h < 2π − δ on every accepted interval of length h. Callers supply
//! partitions that resolve their functions (at least 64 samples on a circle; steps of a
//! fraction of the bandwidth near each resonance on the imaginary axis); near a zero on the
//! contour the halving does not end and the count is refused (None) rather than guessed.

use faer::c64;
use std::f64::consts::PI;

/// The refinement rule of [`arg_change`] (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArgStep {
    /// δ: an interval is accepted when the principal value of its phase step is below this
    /// (0 < δ < π) \[rad\].
    pub max_turn: f64,
    /// Halvings of one initial interval, at most; deeper: None (a zero on or grazing the
    /// path).
    pub max_halvings: u32,
    /// |f| at or below this counts as a zero on the path: None.
    pub min_modulus: f64,
}

/// Continuous change of arg g(t) over [a.0, b.0], from the end values a.1 = g(a.0) and
/// b.1 = g(b.0), by the refinement rule `rule`. None when g is not finite, or |g| ≤
/// `rule.min_modulus`, at a sample, or the rule's halvings run out.
pub fn arg_change(
    g: &dyn Fn(f64) -> c64,
    a: (f64, c64),
    b: (f64, c64),
    rule: &ArgStep,
) -> Option<f64> {
    arg_change_at_depth(g, a, b, rule, 0)
}

fn arg_change_at_depth(
    g: &dyn Fn(f64) -> c64,
    (ta, ga): (f64, c64),
    (tb, gb): (f64, c64),
    rule: &ArgStep,
    depth: u32,
) -> Option<f64> {
    let usable = |z: c64| z.norm().is_finite() && z.norm() > rule.min_modulus;
    if !(usable(ga) && usable(gb)) {
        return None;
    }
    let step = (gb * ga.conj()).arg();
    if step.abs() < rule.max_turn {
        return Some(step);
    }
    if depth >= rule.max_halvings {
        return None;
    }
    let tm = 0.5 * (ta + tb);
    let m = (tm, g(tm));
    Some(
        arg_change_at_depth(g, (ta, ga), m, rule, depth + 1)?
            + arg_change_at_depth(g, m, (tb, gb), rule, depth + 1)?,
    )
}

/// Continuous change of arg g along the partition t_0, t_1, …, t_m (each node evaluated
/// once, in order, each interval refined by [`arg_change`]); None as there, or for fewer
/// than two nodes.
pub fn arg_change_along(
    g: &dyn Fn(f64) -> c64,
    nodes: impl IntoIterator<Item = f64>,
    rule: &ArgStep,
) -> Option<f64> {
    let mut nodes = nodes.into_iter();
    let t0 = nodes.next()?;
    let mut prev = (t0, g(t0));
    let mut total = None;
    for t in nodes {
        let next = (t, g(t));
        *total.get_or_insert(0.0) += arg_change(g, prev, next, rule)?;
        prev = next;
    }
    total
}

/// N − P = (1/2π) Δarg f along a closed contour: the winding number of g(t) = f(p(t))
/// around 0, with the partition `nodes` running once around the contour (last node = first
/// point), counterclockwise. None when [`arg_change_along`] fails or the count is not
/// within `tolerance` of an integer.
pub fn winding_number(
    g: &dyn Fn(f64) -> c64,
    nodes: impl IntoIterator<Item = f64>,
    rule: &ArgStep,
    tolerance: f64,
) -> Option<i64> {
    let w = arg_change_along(g, nodes, rule)? / (2.0 * PI);
    ((w - w.round()).abs() < tolerance).then_some(w.round() as i64)
}

/// Brent's root finder on `[a, b]` (`f(a)`, `f(b)` of opposite signs), absolute tolerance `tol`.
pub fn brent(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64, max_iter: usize) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if !(fa.is_finite() && fb.is_finite()) || (fa > 0.0) == (fb > 0.0) {
        return None;
    }
    let (mut c, mut fc) = (b, fb);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..max_iter {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation or secant.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * xm * s, 1.0 - s)
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0)),
                    (qq - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    None
}

/// `n` evenly spaced values from `lo` to `hi`, both included: x_i = lo + (hi − lo)·i/(n − 1)
/// (one value: `lo`; none for n = 0).
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if n == 1 {
                lo
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// A closed rectangle [re.0, re.1] × [im.0, im.1] of the complex plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Real extent (lo, hi).
    pub re: (f64, f64),
    /// Imaginary extent (lo, hi).
    pub im: (f64, f64),
}

impl Rect {
    fn width(&self) -> f64 {
        self.re.1 - self.re.0
    }

    fn height(&self) -> f64 {
        self.im.1 - self.im.0
    }

    fn centre(&self) -> c64 {
        c64::new(0.5 * (self.re.0 + self.re.1), 0.5 * (self.im.0 + self.im.1))
    }

    /// Whether z lies in the rectangle grown by `slack` of its size on every side.
    fn holds(&self, z: c64, slack: f64) -> bool {
        let (dw, dh) = (slack * self.width(), slack * self.height());
        z.re >= self.re.0 - dw
            && z.re <= self.re.1 + dw
            && z.im >= self.im.0 - dh
            && z.im <= self.im.1 + dh
    }

    /// The two halves across the longer side, cut at `at` (a fraction near ½).
    fn split(&self, at: f64) -> [Rect; 2] {
        if self.width() >= self.height() {
            let x = self.re.0 + at * self.width();
            [
                Rect {
                    re: (self.re.0, x),
                    ..*self
                },
                Rect {
                    re: (x, self.re.1),
                    ..*self
                },
            ]
        } else {
            let y = self.im.0 + at * self.height();
            [
                Rect {
                    im: (self.im.0, y),
                    ..*self
                },
                Rect {
                    im: (y, self.im.1),
                    ..*self
                },
            ]
        }
    }

    /// The point at perimeter parameter t ∈ [0, 4] (one unit per edge, counterclockwise
    /// from the lower left corner).
    fn at(&self, t: f64) -> c64 {
        let (k, s) = (
            (t.floor() as i64).clamp(0, 3),
            t - t.floor().clamp(0.0, 3.0),
        );
        match k {
            0 => c64::new(self.re.0 + s * self.width(), self.im.0),
            1 => c64::new(self.re.1, self.im.0 + s * self.height()),
            2 => c64::new(self.re.1 - s * self.width(), self.im.1),
            _ => c64::new(self.re.0, self.im.1 - s * self.height()),
        }
    }
}

/// How [`zeros_in_rect`] resolves its contours and when it stops subdividing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootSearch {
    /// Largest spacing of the contour nodes (before the adaptive halving of
    /// [`arg_change`]); the function must not turn by 2π − δ between two nodes.
    pub max_step: f64,
    /// A rectangle whose longer side is below this and still holds several zeros is
    /// reported as one cluster.
    pub min_size: f64,
    /// Most rectangles counted, in all.
    pub max_rects: usize,
}

/// A zero found by [`zeros_in_rect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoundZero {
    /// Its location (Newton's root, or a cluster's centre).
    pub root: c64,
    /// The zeros the count attributes to it (1 unless a cluster).
    pub multiplicity: usize,
    /// Newton converged inside its rectangle.
    pub refined: bool,
}

/// N − P of f inside `rect` by the argument principle along its edge; nodes at most
/// `max_step` apart and, near a pole p of `poles`, at most a quarter of the distance to it.
fn winding_in(f: &dyn Fn(c64) -> c64, rect: &Rect, poles: &[c64], max_step: f64) -> Option<i64> {
    let mut nodes = vec![0.0];
    for edge in 0..4 {
        let len = if edge % 2 == 0 {
            rect.width()
        } else {
            rect.height()
        };
        let mut s = 0.0;
        while s < len {
            let z = rect.at(edge as f64 + s / len);
            let near = poles
                .iter()
                .map(|p| (*p - z).norm())
                .fold(f64::INFINITY, f64::min);
            let step = max_step.min(0.25 * near).max(1e-9 * len).min(len / 8.0);
            s += step;
            nodes.push(edge as f64 + (s / len).min(1.0));
        }
    }
    let g = |t: f64| f(rect.at(t));
    let rule = ArgStep {
        max_turn: 0.4,
        max_halvings: 30,
        min_modulus: 0.0,
    };
    winding_number(&g, nodes, &rule, 0.05)
}

/// Newton's method on f from z0 (central-difference derivative), at most 50 steps.
pub(crate) fn newton_in(f: &dyn Fn(c64) -> c64, z0: c64, scale: f64) -> Option<c64> {
    let mut z = z0;
    for _ in 0..50 {
        let h = 1e-7 * z.norm().max(scale);
        let df = (f(z + h) - f(z - h)) / (2.0 * h);
        let step = f(z) / df;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        z -= step;
        if step.norm() <= 1e-12 * z.norm().max(scale) {
            return Some(z);
        }
    }
    None
}

/// Every zero of f inside `rect`, each certified by a count: the argument principle gives
/// the number N = W + P of zeros in a rectangle (W the winding number of f along its edge,
/// P the number of the known `poles` of f inside it); a rectangle with N = 0 is dropped,
/// one with N = 1 is searched by Newton from its centre (kept when Newton converges inside
/// it), and the others are halved across their longer side, until a rectangle is smaller
/// than `opts.min_size` (a cluster). A cut that passes through a zero or a pole (no clean
/// count) is moved. None when the outer count is not clean or the rectangles run out.
///
/// f must be meromorphic on a neighbourhood of `rect` with no poles other than `poles`
/// (with multiplicity) inside it.
pub fn zeros_in_rect(
    f: &dyn Fn(c64) -> c64,
    rect: Rect,
    poles: &[c64],
    opts: &RootSearch,
) -> Option<Vec<FoundZero>> {
    let inside = |r: &Rect| poles.iter().filter(|p| r.holds(**p, 0.0)).count() as i64;
    let count = |r: &Rect| -> Option<usize> {
        let n = winding_in(f, r, poles, opts.max_step)? + inside(r);
        usize::try_from(n).ok()
    };
    let mut found = Vec::new();
    let mut stack = vec![(rect, count(&rect)?)];
    let mut counted = 1;
    let scale = rect.width().max(rect.height());
    while let Some((r, n)) = stack.pop() {
        if n == 0 {
            continue;
        }
        if n == 1 {
            if let Some(z) = newton_in(f, r.centre(), 1e-6 * scale) {
                if r.holds(z, 1e-9) {
                    found.push(FoundZero {
                        root: z,
                        multiplicity: 1,
                        refined: true,
                    });
                    continue;
                }
            }
        }
        if r.width().max(r.height()) < opts.min_size {
            found.push(FoundZero {
                root: r.centre(),
                multiplicity: n,
                refined: false,
            });
            continue;
        }
        let mut split = None;
        for at in [0.5, 0.4637, 0.5391, 0.4113] {
            counted += 2;
            if counted > opts.max_rects {
                return None;
            }
            let [a, b] = r.split(at);
            if let (Some(na), Some(nb)) = (count(&a), count(&b)) {
                if na + nb == n {
                    split = Some([(a, na), (b, nb)]);
                    break;
                }
            }
        }
        stack.extend(split?);
    }
    found.sort_by(|a, b| b.root.re.total_cmp(&a.root.re));
    Some(found)
}

#[cfg(test)]
mod tests {
    #[test]
    fn zeros_in_rect_finds_every_zero_of_a_polynomial_over_poles() {
        use super::{zeros_in_rect, Rect, RootSearch};
        use faer::c64;
        // (z − 1)(z − 0.5 − 3i)(z − 0.5 + 3i)(z + 2 − i) / ((z + 1)(z − 2i)): four zeros,
        // two poles inside [−3, 3] × [−4, 4]
        let zeros = [
            c64::new(1.0, 0.0),
            c64::new(0.5, 3.0),
            c64::new(0.5, -3.0),
            c64::new(-2.0, 1.0),
        ];
        let poles = [c64::new(-1.0, 0.0), c64::new(0.0, 2.0)];
        let f = |z: c64| {
            let num = zeros.iter().fold(c64::new(1.0, 0.0), |a, r| a * (z - *r));
            let den = poles.iter().fold(c64::new(1.0, 0.0), |a, p| a * (z - *p));
            num / den
        };
        let opts = RootSearch {
            max_step: 0.1,
            min_size: 1e-6,
            max_rects: 400,
        };
        let rect = Rect {
            re: (-3.0, 3.0),
            im: (-4.0, 4.0),
        };
        let found = zeros_in_rect(&f, rect, &poles, &opts).unwrap();
        assert_eq!(found.len(), 4);
        for r in zeros {
            assert!(
                found
                    .iter()
                    .any(|z| (z.root - r).norm() < 1e-10 && z.refined),
                "{r} not found"
            );
        }
        // the rightmost first
        assert!((found[0].root - zeros[0]).norm() < 1e-10);
        // a double zero is one cluster of multiplicity 2
        let g = |z: c64| (z - c64::new(0.3, 0.2)) * (z - c64::new(0.3, 0.2)) * (z + 2.0);
        let found = zeros_in_rect(
            &g,
            Rect {
                re: (-1.0, 1.0),
                im: (-1.0, 1.0),
            },
            &[],
            &opts,
        )
        .unwrap();
        assert_eq!(found.iter().map(|z| z.multiplicity).sum::<usize>(), 2);
    }

    use super::*;

    /// Both ends exactly, the spacing, and the degenerate counts.
    #[test]
    fn linspace_includes_both_ends() {
        let x = linspace(1.5, 4.0, 6);
        assert_eq!(x.len(), 6);
        assert_eq!((x[0], x[5]), (1.5, 4.0));
        assert!(x.windows(2).all(|w| (w[1] - w[0] - 0.5).abs() < 1e-15));
        assert_eq!(linspace(2.0, 3.0, 1), vec![2.0]);
        assert!(linspace(2.0, 3.0, 0).is_empty());
    }

    #[test]
    fn brent_finds_dottie_number_and_rejects_non_brackets() {
        let r = brent(|x| x.cos() - x, 0.0, 1.0, 1e-16, 100).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-15, "{r}");
        let r = brent(|x| x * x * x - 2.0, 0.0, 5.0, 1e-16, 100).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-15);
        assert!(brent(|x| x * x + 1.0, -1.0, 1.0, 1e-12, 100).is_none());
    }

    const RULE: ArgStep = ArgStep {
        max_turn: PI / 4.0,
        max_halvings: 40,
        min_modulus: 0.0,
    };

    /// N − P of f inside the circle |z − c| = r, from `m` initial samples.
    fn count_in_circle(f: impl Fn(c64) -> c64, c: c64, r: f64, m: usize) -> Option<i64> {
        let g = |t: f64| f(c + c64::from_polar(r, t));
        let nodes = (0..=m).map(|k| 2.0 * PI * k as f64 / m as f64);
        winding_number(&g, nodes, &RULE, 0.05)
    }

    /// p(z) = (z − 0.5)(z + 0.3i)(z − 2)(z + 3): two roots inside |z| = 1, four inside |z| = 4,
    /// one inside |z − 2| = 0.5, none inside |z + 1| = 0.5.
    #[test]
    fn winding_counts_the_zeros_of_a_polynomial_inside_the_contour() {
        let one = c64::new(1.0, 0.0);
        let p =
            |z: c64| (z - 0.5 * one) * (z + c64::new(0.0, 0.3)) * (z - 2.0 * one) * (z + 3.0 * one);
        let origin = c64::new(0.0, 0.0);
        assert_eq!(count_in_circle(p, origin, 1.0, 8), Some(2));
        assert_eq!(count_in_circle(p, origin, 4.0, 8), Some(4));
        assert_eq!(count_in_circle(p, 2.0 * one, 0.5, 8), Some(1));
        assert_eq!(count_in_circle(p, -one, 0.5, 8), Some(0));
        // z³ from 4 samples (3π/2 per interval): the halving finds every turn
        assert_eq!(count_in_circle(|z| z.powi(3), origin, 1.0, 4), Some(3));
        // z²⁰ needs a partition that resolves it (< 2π − δ per interval): 64 samples count
        // 20; 4 samples see f = 1 at every node and miss all turns (the rule's precondition)
        assert_eq!(count_in_circle(|z| z.powi(20), origin, 1.0, 64), Some(20));
        assert_eq!(count_in_circle(|z| z.powi(20), origin, 1.0, 4), Some(0));
    }

    /// f(z) = (z − 0.5)/(z + 0.2)²: one zero and a double pole inside |z| = 1 (N − P = −1);
    /// only the zero inside |z − 0.5| = 0.3 (1); a zero on the contour is refused.
    #[test]
    fn winding_counts_zeros_minus_poles_and_refuses_a_zero_on_the_contour() {
        let one = c64::new(1.0, 0.0);
        let f = |z: c64| (z - 0.5 * one) / ((z + 0.2 * one) * (z + 0.2 * one));
        assert_eq!(count_in_circle(f, c64::new(0.0, 0.0), 1.0, 16), Some(-1));
        assert_eq!(count_in_circle(f, 0.5 * one, 0.3, 16), Some(1));
        // z − 1 on |z| = 1: the sample at t = 0 is the zero
        assert_eq!(
            count_in_circle(|z| z - one, c64::new(0.0, 0.0), 1.0, 16),
            None
        );
        // a non-closing path: arg z along the upper half circle turns by π
        let half = arg_change_along(&|t| c64::from_polar(1.0, t), [0.0, PI], &RULE).unwrap();
        assert!((half - PI).abs() < 1e-12, "{half}");
    }
}
