//! The delay history of the bit (docs/model.md#contact-loss-and-stick): the bit state at
//! every step node, interpolated by cubic Hermite polynomials, and the search for the
//! state-dependent delay τ.
//!
//! # Nodes and interpolation
//!
//! Node i sits at t_i = (i − i0) h and stores (ũ, ũ̇, φ̃, φ̃̇, S̃, S̃̇). Between two nodes a
//! channel is the cubic Hermite interpolant of the two values and derivatives
//! (O(h⁴), the accuracy of RK4); after the last node it interpolates towards the current
//! (unstored) point of the stage.
//!
//! # Delay
//!
//! τ solves Φ_b(t) − Φ_b(t − τ) = 2π/N at the latest such time, with Φ_abs = Ωt + φ̃. A
//! suffix-minimum stack of Φ_abs (node j is on it iff Φ_j < Φ_m for every later m) brackets
//! the root in O(log n); safeguarded Newton on the interpolant refines it.

/// History of the bit at the step nodes t_i = (i − i0) h, with the suffix-minimum stack
/// of the absolute bit angle.
pub(super) struct History {
    h: f64,
    inv_h: f64,
    /// global index of the first stored node
    base: usize,
    /// global index of the node at t = 0
    i0: usize,
    /// per node: ũ, ũ̇, φ̃, φ̃̇, S̃, S̃̇
    nodes: Vec<[f64; 6]>,
    /// (global index, Φ_abs) with Φ_abs strictly increasing: node j is in the stack iff
    /// Φ_j < Φ_m for every later stored m
    stack: Vec<(usize, f64)>,
    /// where the last delay search ended in the stack (a hint for the next)
    hint: std::cell::Cell<usize>,
    omega: f64,
    keep: usize,
}

/// The current (unstored) point of a stage: time and the node values.
#[derive(Clone, Copy)]
pub(super) struct Point {
    pub t: f64,
    pub v: [f64; 6],
}

/// The cubic Hermite basis on [t0, t0 + h] at t: with s = (t − t0)/h,
/// y(s) = (2s³ − 3s² + 1) y0 + (s³ − 2s² + s) h y0' + (−2s³ + 3s²) y1 + (s³ − s²) h y1',
/// the four weights of (y0, h y0', y1, h y1') for y and for dy/dt.
struct Basis {
    h: f64,
    inv_h: f64,
    w: [f64; 4],
    dw: [f64; 4],
}

impl Basis {
    fn new(iv: &Interval, t: f64) -> Self {
        let s = (t - iv.t0) * iv.inv_h;
        let s2 = s * s;
        let s3 = s2 * s;
        Basis {
            h: iv.h,
            inv_h: iv.inv_h,
            w: [
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                -2.0 * s3 + 3.0 * s2,
                s3 - s2,
            ],
            dw: [
                6.0 * s2 - 6.0 * s,
                3.0 * s2 - 4.0 * s + 1.0,
                -6.0 * s2 + 6.0 * s,
                3.0 * s2 - 2.0 * s,
            ],
        }
    }

    /// (y, dy/dt) of channel k (value in `k`, derivative in k + 1) between nodes a and b.
    fn apply(&self, a: &[f64; 6], b: &[f64; 6], k: usize) -> (f64, f64) {
        let (y0, d0, y1, d1) = (a[k], a[k + 1] * self.h, b[k], b[k + 1] * self.h);
        let (w, dw) = (&self.w, &self.dw);
        let v = w[0] * y0 + w[1] * d0 + w[2] * y1 + w[3] * d1;
        let dv = (dw[0] * y0 + dw[1] * d0 + dw[2] * y1 + dw[3] * d1) * self.inv_h;
        (v, dv)
    }
}

/// One interval of the history, [t0, t0 + h] between the nodes a and b (or the last node
/// and the current point), on which a channel is the cubic Hermite interpolant.
#[derive(Clone, Copy)]
pub(super) struct Interval<'a> {
    t0: f64,
    h: f64,
    inv_h: f64,
    a: &'a [f64; 6],
    b: &'a [f64; 6],
}

impl<'a> Interval<'a> {
    fn new(t0: f64, h: f64, inv_h: f64, a: &'a [f64; 6], b: &'a [f64; 6]) -> Self {
        Interval { t0, h, inv_h, a, b }
    }

    /// (value, derivative) of channel k at t.
    fn channel(&self, t: f64, k: usize) -> (f64, f64) {
        Basis::new(self, t).apply(self.a, self.b, k)
    }

    /// [`Interval::channel`] of two channels at the same t (one basis).
    pub fn pair(&self, t: f64, k: [usize; 2]) -> [(f64, f64); 2] {
        let basis = Basis::new(self, t);
        [
            basis.apply(self.a, self.b, k[0]),
            basis.apply(self.a, self.b, k[1]),
        ]
    }
}

/// Cubic Hermite interpolant on [t0, t0 + h] of channel k between nodes a and b, at t
/// ([`Basis`]); returns (y, dy/dt).
fn hermite(t0: f64, h: f64, a: &[f64; 6], b: &[f64; 6], t: f64, k: usize) -> (f64, f64) {
    Interval::new(t0, h, 1.0 / h, a, b).channel(t, k)
}

/// Where a time falls in the history: on a node (no interval to interpolate over), or in
/// an interval.
enum Located<'a> {
    Node(&'a [f64; 6]),
    Between(Interval<'a>),
}

impl Located<'_> {
    fn pair(&self, t: f64, k: [usize; 2]) -> [(f64, f64); 2] {
        match self {
            Located::Node(n) => [(n[k[0]], n[k[0] + 1]), (n[k[1]], n[k[1] + 1])],
            Located::Between(iv) => iv.pair(t, k),
        }
    }
}

/// The delay and the interval of the history it ends in (None: the root is older than
/// the stored history).
pub(super) struct Delay<'a> {
    pub tau: f64,
    pub interval: Option<Interval<'a>>,
}

impl History {
    /// A history of step `h` whose `pre` nodes before t = 0 are the steady state (all
    /// zero), keeping at least `keep` nodes (the buffer is trimmed to `keep` when it
    /// reaches 2·`keep`); room for `steps` more.
    pub fn steady(h: f64, omega: f64, pre: usize, keep: usize, steps: usize) -> Self {
        let mut hist = History {
            h,
            inv_h: 1.0 / h,
            base: 0,
            i0: pre,
            nodes: Vec::with_capacity(keep.min(steps + pre + 1)),
            stack: Vec::new(),
            hint: std::cell::Cell::new(0),
            omega,
            keep,
        };
        for _ in 0..pre {
            hist.push([0.0; 6]);
        }
        hist
    }

    /// A history of step `h` that continues an earlier run (its `nodes`, oldest first, of
    /// step `h_old`, the last at the end of that run, which is t = 0 here): the `pre`
    /// nodes before t = 0 are the old history at t_j = (j − pre) h, by the cubic Hermite
    /// interpolant of the old nodes (the oldest node's values before them), with the
    /// deviations re-referred to this run's steady motion: ũ, S̃ gain ΔV0·t and their
    /// derivatives ΔV0, φ̃ gains ΔΩ·t and φ̃̇ ΔΩ (`drift` = (ΔV0, ΔΩ) = old − new), so
    /// the absolute bit motion U_b, Φ_b is the old one.
    pub fn continued(
        h: f64,
        omega: f64,
        (pre, keep, steps): (usize, usize, usize),
        old: (&[[f64; 6]], f64),
        drift: (f64, f64),
    ) -> Self {
        let (nodes, h_old) = old;
        let mut hist = History::steady(h, omega, 0, keep, steps + pre);
        hist.i0 = pre;
        let m = nodes.len();
        for j in 0..pre {
            let t = (j as f64 - pre as f64) * h;
            // old node k sits at (k − (m − 1)) h_old
            let x = t / h_old + (m - 1) as f64;
            let mut v = if m == 0 {
                [0.0; 6]
            } else if x <= 0.0 {
                let mut v = nodes[0];
                for k in [1, 3, 5] {
                    v[k] = 0.0;
                }
                v
            } else {
                let k = (x.floor() as usize).min(m.saturating_sub(2));
                let t0 = (k as f64 - (m - 1) as f64) * h_old;
                let (a, b) = (&nodes[k], &nodes[(k + 1).min(m - 1)]);
                let mut v = [0.0; 6];
                for c in [0, 2, 4] {
                    (v[c], v[c + 1]) = hermite(t0, h_old, a, b, t, c);
                }
                v
            };
            let (dv, dw) = drift;
            v[0] += dv * t;
            v[1] += dv;
            v[2] += dw * t;
            v[3] += dw;
            v[4] += dv * t;
            v[5] += dv;
            hist.push(v);
        }
        hist
    }

    /// The stored nodes, oldest first (the last is the latest step).
    pub fn nodes(&self) -> &[[f64; 6]] {
        &self.nodes
    }

    fn time(&self, i: usize) -> f64 {
        (i as f64 - self.i0 as f64) * self.h
    }

    fn last(&self) -> usize {
        self.base + self.nodes.len() - 1
    }

    fn node(&self, i: usize) -> &[f64; 6] {
        &self.nodes[i - self.base]
    }

    fn phi_abs(&self, i: usize) -> f64 {
        self.omega * self.time(i) + self.node(i)[2]
    }

    /// Appends the next node and keeps the stack a suffix minimum: pops every entry with
    /// Φ ≥ Φ_new before pushing; trims the oldest nodes beyond `keep`.
    pub fn push(&mut self, v: [f64; 6]) {
        self.nodes.push(v);
        let i = self.last();
        let p = self.phi_abs(i);
        while let Some(&(_, q)) = self.stack.last() {
            if q >= p {
                self.stack.pop();
            } else {
                break;
            }
        }
        self.stack.push((i, p));
        if self.nodes.len() > 2 * self.keep {
            let drop = self.nodes.len() - self.keep;
            self.nodes.drain(..drop);
            self.base += drop;
            let cut = self.stack.partition_point(|&(j, _)| j < self.base);
            self.stack.drain(..cut);
        }
    }

    /// [`History::eval`] of two channels at the same time (one search, one basis).
    pub fn eval_pair(&self, cur: &Point, t: f64, k: [usize; 2]) -> [(f64, f64); 2] {
        self.locate(cur, t).pair(t, k)
    }

    /// The interval after the last node, towards the current point (None if the current
    /// point is at the last node).
    fn towards_current<'a>(&'a self, cur: &'a Point) -> Option<Interval<'a>> {
        let last = self.last();
        let t_last = self.time(last);
        let span = cur.t - t_last;
        (span > 0.0).then(|| Interval::new(t_last, span, 1.0 / span, self.node(last), &cur.v))
    }

    /// The interval of stored nodes j, j + 1.
    fn stored(&self, j: usize) -> Interval<'_> {
        Interval::new(
            self.time(j),
            self.h,
            self.inv_h,
            self.node(j),
            self.node(j + 1),
        )
    }

    /// The interval of time t: after the last node, towards the current point; else
    /// between the stored nodes j, j + 1 with t_j ≤ t (the oldest interval before them).
    fn locate<'a>(&'a self, cur: &'a Point, t: f64) -> Located<'a> {
        let last = self.last();
        if t >= self.time(last) {
            return match self.towards_current(cur) {
                Some(iv) => Located::Between(iv),
                None => Located::Node(self.node(last)),
            };
        }
        // truncation is the floor here: rel ≥ base ≥ 0 where it is used (and `as` avoids
        // a libm call on the baseline x86-64 target)
        let rel = t * self.inv_h + self.i0 as f64;
        let j = if rel < self.base as f64 {
            self.base
        } else {
            (rel as usize).min(last - 1)
        };
        if j + 1 > last {
            return Located::Node(self.node(last));
        }
        Located::Between(self.stored(j))
    }

    /// The position in the stack of the first entry with Φ > `target` (the stack is
    /// increasing in Φ): near the last search's first, else by bisection of the whole.
    fn stack_position(&self, target: f64) -> usize {
        let n = self.stack.len();
        let hint = self.hint.get().min(n);
        let (lo, hi) = (hint.saturating_sub(4), (hint + 4).min(n));
        let pos = if (lo == 0 || self.stack[lo - 1].1 <= target)
            && (hi == n || self.stack[hi].1 > target)
        {
            lo + self.stack[lo..hi].partition_point(|&(_, p)| p <= target)
        } else {
            self.stack.partition_point(|&(_, p)| p <= target)
        };
        self.hint.set(pos);
        pos
    }

    /// The interval holding the latest t' with Φ_abs(t') = `target`: after the last node if
    /// Φ_last ≤ target, else between the latest stack node with Φ ≤ target and its
    /// successor; Err(()) if the target is older than the stored history, Ok(None) if the
    /// current point is at the last node (a zero-length interval).
    fn bracket<'a>(&'a self, cur: &'a Point, target: f64) -> Result<Option<Interval<'a>>, ()> {
        let last = self.last();
        if self.phi_abs(last) <= target {
            return Ok(self.towards_current(cur));
        }
        let pos = self.stack_position(target);
        if pos == 0 {
            return Err(());
        }
        Ok(Some(self.stored(self.stack[pos - 1].0)))
    }

    /// τ with Φ_b(t) − Φ_b(t − τ) = 2π/N (`sector`) at the latest such time, given the
    /// current point: the root of g(τ) = Ωτ + φ̃(t) − φ̃(t − τ) − 2π/N in the interval of
    /// the history that brackets it, by Newton (g' = Ω + φ̃̇(t − τ) = Φ̇_b(t − τ), the
    /// interpolant's own derivative) safeguarded by bisection, from `guess`; a Newton update below 10⁻⁸ h is taken as converged (the
    /// next would change τ by its square). If the root is older than the stored history,
    /// the age of the oldest node (and no interval).
    pub fn delay<'a>(&'a self, cur: &'a Point, sector: f64, guess: f64) -> Delay<'a> {
        let target = self.omega * cur.t + cur.v[2] - sector;
        let iv = match self.bracket(cur, target) {
            Err(()) => {
                return Delay {
                    tau: cur.t - self.time(self.base),
                    interval: None,
                }
            }
            Ok(None) => {
                return Delay {
                    tau: 0.0,
                    interval: None,
                }
            }
            Ok(Some(iv)) => iv,
        };
        let g = |tau: f64| {
            let (p, dp) = iv.channel(cur.t - tau, 2);
            (self.omega * tau + cur.v[2] - p - sector, self.omega + dp)
        };
        let slack = 1e-9 * self.h;
        let (mut lo, mut hi) = (cur.t - (iv.t0 + iv.h) - slack, cur.t - iv.t0 + slack);
        lo = lo.max(0.0);
        let mut tau = if guess > lo && guess < hi {
            guess
        } else {
            0.5 * (lo + hi)
        };
        let done = |tau: f64| Delay {
            tau,
            interval: Some(iv),
        };
        for _ in 0..60 {
            let (gv, dg) = g(tau);
            if gv == 0.0 {
                return done(tau);
            }
            if gv < 0.0 {
                lo = tau;
            } else {
                hi = tau;
            }
            let newton = if dg > 0.0 { tau - gv / dg } else { f64::NAN };
            if newton > lo && newton < hi {
                if (newton - tau).abs() <= 1e-8 * self.h {
                    return done(newton);
                }
                tau = newton;
            } else {
                let next = 0.5 * (lo + hi);
                if (next - tau).abs() <= 4.0 * f64::EPSILON * tau.abs().max(self.h) {
                    return done(next);
                }
                tau = next;
            }
        }
        done(tau)
    }
}
