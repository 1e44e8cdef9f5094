//! Stopping a run once its attractor is identified ([`AttractorTest`]).
//!
//! # Test
//!
//! The run is cut into segments and each segment is summarised as the analysis window is
//! ([`Summary`]). A segment lasts at least L (default: P = 1.5 periods of the lowest
//! natural frequency of the structure, 2π/ω_min, at least 2 s) and ends at the next upward
//! crossing of the section Φ̇_b = Ω (the bit speed rises through Ω, having been below
//! Ω − δ since the last crossing, δ = 5 % of its range since then), or at 3L without one.
//! Any bounded motion of the bit has mean speed Ω, so it crosses the section once per
//! cycle (more often with a ripple that δ does not filter): a segment of a limit cycle
//! holds a whole number of cycles, the same number every time, and its statistics (stuck
//! fraction, mean ROP) do not depend on where it started. After segment k (k ≥ 2) the run
//! stops if
//!
//! * **steady**: the bit speed severity s_k = (max − min)/(2 Ω) < ε_s, the axial severity
//!   < 10 ε_s, no step stuck or off bottom, and the deviation still decays: s_k < s_{k−1}
//!   (s_0 the severity of the start) — so a slowly growing one is not steady, however
//!   small. A mixture of a decaying transient and a slowly growing mode can decay over a
//!   segment or two, so the test takes the linear verdict when it is given
//!   (`linearly_stable`): Some(true) — a small decaying deviation of a locally stable
//!   steady state decays to it: s_k < ε_s and one decaying segment, or s_k < 5ε_s and two
//!   in a row, or — a larger smooth motion (no step stuck or off bottom) — three segments
//!   in a row each decaying by more than ε_t = εP/4 (s_k < (1 − ε_t) s_{k−1}: ε per four
//!   periods of the lowest frequency); Some(false) —
//!   never steady (it is not an attractor); None — s_k < ε_s/10 and three segments
//!   decaying in a row;
//! * **departing** (only with Some(false) and `stop_departing`): the bit speed range grew
//!   over three segments in a row, each by more than ε_t of itself; or — tested at every
//!   step, so the run stops at the step it happens — the segment's severity so far exceeds
//!   3 s_0 (three times the kick's), or the bit sticks or leaves the rock: the deviation
//!   has left the unstable steady state (the run stops there; not an attractor);
//! * **recurrent**: the segment repeats the previous one: the same regime, |Δ min Φ̇_b| and
//!   |Δ max Φ̇_b| ≤ ε (max − min)_k, |Δ stuck fraction| and |Δ off-bottom fraction| ≤ ε,
//!   |Δ mean ROP| ≤ ε |mean ROP| + ε_s V0 — for a motion that sticks or leaves the rock once
//!   (twice in a row at a linearly stable point, where it claims a second attractor), with
//!   2.5ε (such motions are often irregular) and ε_s Ω added to the speed tolerance;
//!   for an oscillation without either, twice in a row (three segments alike) and with the
//!   bit speed range of the three not strictly monotone beyond 1e-3 of itself, so a slowly
//!   decaying or growing oscillation is not taken for a limit cycle — and, at a linearly
//!   stable point, not before its linear e-folding time `decay_time`, before which a small
//!   cycle and a slow decay look alike.
//!
//! * **irregular** (not with Some(true)): none of the above, and the last five segments
//!   each stuck or left the rock — a bounded motion that does not repeat (chaotic
//!   stick-slip or bit bounce). Its summary is taken over those five segments. At a
//!   linearly stable point such a motion would be the claim of a second attractor, which
//!   needs a repeat: there the run goes on.
//!
//! ε = `tolerance` (default 0.02), ε_s = `steady_tolerance` (default 0.01). Otherwise the run
//! goes on to its duration, and the attractor is not identified.

use super::summary::{Window, WindowSample};
use super::{Regime, Summary};
use crate::structure::Structure;
use std::f64::consts::PI;

/// When a run may stop before its duration (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttractorTest {
    /// The shortest segment L \[s\] (0: 1.5 periods of the lowest natural frequency, ≥ 2 s;
    /// module documentation).
    pub segment: f64,
    /// ε: relative agreement of two segments (default 0.02).
    pub tolerance: f64,
    /// ε_s: the bit speed severity below which a decaying motion is steady (default 0.01).
    pub steady_tolerance: f64,
    /// The linear verdict of the operating point, if known (module documentation).
    pub linearly_stable: Option<bool>,
    /// Stop a run that departs from a linearly unstable steady state (default true; a
    /// sweep, which follows the motion to its attractor, sets false).
    pub stop_departing: bool,
    /// The linear e-folding time 1/|σ| \[s\] of a linearly stable point (0: none): before
    /// it a smooth oscillation that repeats cannot be told from a slow decay, so it is not
    /// taken for a cycle and the run goes on (default 0).
    pub decay_time: f64,
}

impl AttractorTest {
    /// L: as given, or [`crate::sim::SEGMENT_PERIODS`] · 2π/ω_min (ω_min the lowest natural
    /// frequency √(K_ii/M_ii) > 0 of the coordinates), at least 2 s.
    pub fn segment_length(&self, structure: &Structure) -> f64 {
        if self.segment > 0.0 {
            return self.segment;
        }
        let w_min = structure
            .stiffness
            .iter()
            .zip(&structure.mass)
            .map(|(k, m)| (k / m).sqrt())
            .filter(|w| *w > 0.0)
            .fold(f64::INFINITY, f64::min);
        (crate::sim::SEGMENT_PERIODS * 2.0 * PI / w_min).max(2.0)
    }

    /// ε_t = εP/4: the relative change of a segment's bit speed range that counts in the
    /// steady and departure trends (module documentation).
    pub fn trend_threshold(&self) -> f64 {
        TREND_FRACTION * self.tolerance
    }
}

impl Default for AttractorTest {
    fn default() -> Self {
        Self {
            segment: 0.0,
            tolerance: 0.02,
            steady_tolerance: 0.01,
            linearly_stable: None,
            stop_departing: true,
            decay_time: 0.0,
        }
    }
}

/// Rough segments in a row (each sticks or leaves the rock, none repeating the last) that
/// make a bounded irregular motion ([`AttractorKind::Irregular`]).
pub const IRREGULAR_SEGMENTS: usize = 5;

/// A segment that has not met the section by this many nominal lengths ends anyway (a
/// motion that does not oscillate about Ω, or a cycle longer than that).
pub const SEGMENT_CAP: usize = 3;

/// δ of the section crossing, as a fraction of the bit speed range since the last crossing.
pub const SECTION_HYSTERESIS: f64 = 0.05;

/// The fraction of ε by which a segment must shrink or grow to count in the steady and
/// departure trends, ε_t = εP/4 with P = [`crate::sim::SEGMENT_PERIODS`]: segments of P
/// lowest-mode periods each changing by ε_t change by about ε over four periods, whatever P.
const TREND_FRACTION: f64 = crate::sim::SEGMENT_PERIODS / 4.0;

/// A kick has departed once a segment's bit speed severity exceeds this many times the
/// kick's own (s_0).
pub const DEPARTED_GROWTH: f64 = 3.0;

/// What a run identified.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum AttractorKind {
    /// The steady state: the deviation decayed below the steady tolerance.
    Steady,
    /// A recurrent motion: consecutive segments alike (a limit cycle or a bounded
    /// recurrent motion).
    Recurrent,
    /// Not an attractor: the deviation from a linearly unstable steady state grew over
    /// three segments in a row, or to three times the kick (the run stops there).
    Departing,
    /// A bounded irregular motion away from a steady state not known to be stable: five
    /// segments in a row stick or leave the rock without repeating (a chaotic stick-slip
    /// or bit bounce; its statistics, over those segments, fluctuate from segment to
    /// segment by far more than the recurrence tolerance).
    Irregular,
}

/// The segment test of a run: [`Detector::push`] every step.
pub(super) struct Detector {
    test: AttractorTest,
    /// Ω, V0 of the run
    omega: f64,
    v0: f64,
    h: f64,
    /// nominal steps per segment
    steps: usize,
    taken: usize,
    /// the section crossing of the segment: armed once the bit speed is below Ω − δ
    armed: bool,
    /// the bit speed range of the segment so far
    seg_min: f64,
    seg_max: f64,
    /// the bit speed range since the last section crossing (for δ)
    cycle_min: f64,
    cycle_max: f64,
    window: Window,
    prev: Option<Summary>,
    /// consecutive segments alike
    alike: usize,
    /// the bit speed ranges of the last three segments (oldest first)
    ranges: [f64; 3],
    /// s_0, the severity at the start
    initial: f64,
    /// consecutive rough segments, and the window over them
    rough: usize,
    rough_window: Window,
    /// s_{k−1}, how many segments in a row decayed, and by more than ε
    severity: f64,
    decaying: usize,
    decaying_fast: usize,
    /// the last finished segment
    pub last: Option<Summary>,
}

impl Detector {
    /// The test for a run of step `h` at Ω, V0, with segment length `segment` \[s\].
    pub fn new(test: AttractorTest, segment: f64, h: f64, omega: f64, v0: f64) -> Self {
        let steps = (segment / h).round().max(1.0) as usize;
        Self {
            test,
            omega,
            v0,
            h,
            steps,
            taken: 0,
            armed: false,
            seg_min: f64::INFINITY,
            seg_max: f64::NEG_INFINITY,
            cycle_min: f64::INFINITY,
            cycle_max: f64::NEG_INFINITY,
            window: Window::new(0.0, h),
            prev: None,
            alike: 0,
            ranges: [f64::NAN; 3],
            initial: f64::NAN,
            rough: 0,
            rough_window: Window::new(0.0, h),
            severity: f64::NAN,
            decaying: 0,
            decaying_fast: 0,
            last: None,
        }
    }

    /// Takes one step (the first is the start); at the end of a segment, the attractor if
    /// the test passes.
    pub fn push(&mut self, s: &WindowSample) -> Option<AttractorKind> {
        if self.severity.is_nan() {
            self.severity = (s.bit_speed - self.omega).abs() / self.omega;
            self.initial = self.severity;
        }
        self.window.push(s);
        // only where an irregular motion can be identified: then the window never holds
        // more than the five segments that identify it
        if self.test.linearly_stable != Some(true) {
            self.rough_window.push(s);
        }
        self.taken += 1;
        let crossed = self.section(s.bit_speed);
        if let Some(kind) = self.departed_at(s) {
            self.last = Some(self.window.finish(self.v0));
            return Some(kind);
        }
        if self.taken < self.steps || !(crossed || self.taken >= SEGMENT_CAP * self.steps) {
            return None;
        }
        (self.seg_min, self.seg_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let next = Window::new(s.time + 0.5 * self.h, self.h);
        let cur = std::mem::replace(&mut self.window, next).finish(self.v0);
        self.taken = 0;
        let range = cur.max_bit_speed - cur.min_bit_speed;
        self.ranges = [self.ranges[1], self.ranges[2], range];
        let found = self
            .steady(&cur)
            .or_else(|| {
                let now = s.time;
                self.prev.and_then(|prev| self.recurrent(&prev, &cur, now))
            })
            .or_else(|| self.departing());
        self.prev = Some(cur);
        self.last = Some(cur);
        found.or_else(|| self.irregular(&cur, s.time + 0.5 * self.h))
    }

    /// The bit speed crossed the section Φ̇_b = Ω upwards at this step, after having been
    /// below Ω − δ, δ = [`SECTION_HYSTERESIS`] times the bit speed range since the last
    /// crossing (so that a ripple on the way up does not count twice, and a decaying
    /// oscillation still crosses).
    fn section(&mut self, speed: f64) -> bool {
        self.cycle_min = self.cycle_min.min(speed);
        self.cycle_max = self.cycle_max.max(speed);
        let delta = SECTION_HYSTERESIS * (self.cycle_max - self.cycle_min);
        if speed < self.omega - delta {
            self.armed = true;
            false
        } else if self.armed && speed >= self.omega {
            self.armed = false;
            (self.cycle_min, self.cycle_max) = (speed, speed);
            true
        } else {
            false
        }
    }

    /// The irregular test of the module documentation (`next`: the start of the next
    /// segment); the summary becomes that of the rough segments.
    fn irregular(&mut self, cur: &Summary, next: f64) -> Option<AttractorKind> {
        if is_rough(cur.regime) {
            self.rough += 1;
        } else {
            self.rough = 0;
            self.rough_window = Window::new(next, self.h);
        }
        if self.test.linearly_stable == Some(true) || self.rough < IRREGULAR_SEGMENTS {
            return None;
        }
        self.last = Some(self.rough_window.finish(self.v0));
        Some(AttractorKind::Irregular)
    }

    /// The steady test of the module documentation.
    fn steady(&mut self, cur: &Summary) -> Option<AttractorKind> {
        let eps_s = self.test.steady_tolerance;
        let s = (cur.max_bit_speed - cur.min_bit_speed) / (2.0 * self.omega);
        self.decaying = if s < self.severity {
            self.decaying + 1
        } else {
            0
        };
        self.decaying_fast = if s < (1.0 - self.test.trend_threshold()) * self.severity {
            self.decaying_fast + 1
        } else {
            0
        };
        self.severity = s;
        let smooth = cur.stuck_fraction == 0.0 && cur.off_bottom_fraction == 0.0;
        let small = smooth && cur.axial_severity < 10.0 * eps_s;
        let steady = match self.test.linearly_stable {
            Some(true) => {
                (small && s < eps_s && self.decaying >= 1)
                    || (small && s < 5.0 * eps_s && self.decaying >= 2)
                    || (smooth && self.decaying_fast >= 3)
            }
            Some(false) => false,
            None => small && s < 0.1 * eps_s && self.decaying >= 3,
        };
        steady.then_some(AttractorKind::Steady)
    }

    /// Whether a departing run is stopped (module documentation).
    fn stops_departing(&self) -> bool {
        self.test.linearly_stable == Some(false) && self.test.stop_departing
    }

    /// The departure test of the module documentation at a step: the bit sticks or leaves
    /// the rock, or the segment's bit speed range so far exceeds [`DEPARTED_GROWTH`] times
    /// the kick's (so the run stops at the step the deviation has left, not at the end of
    /// its segment).
    fn departed_at(&mut self, s: &WindowSample) -> Option<AttractorKind> {
        self.seg_min = self.seg_min.min(s.bit_speed);
        self.seg_max = self.seg_max.max(s.bit_speed);
        let severity = (self.seg_max - self.seg_min) / (2.0 * self.omega);
        let grown = self.initial > 0.0 && severity > DEPARTED_GROWTH * self.initial;
        (self.stops_departing() && (s.stuck || s.off_bottom || grown))
            .then_some(AttractorKind::Departing)
    }

    /// The departure test of the module documentation at the end of a segment: the bit
    /// speed range grew over three segments in a row.
    fn departing(&self) -> Option<AttractorKind> {
        let [a, b, c] = self.ranges;
        let eps = self.test.trend_threshold();
        let grows = b > a * (1.0 + eps) && c > b * (1.0 + eps);
        (self.stops_departing() && grows).then_some(AttractorKind::Departing)
    }

    /// The recurrence test of the module documentation.
    fn recurrent(&mut self, prev: &Summary, cur: &Summary, now: f64) -> Option<AttractorKind> {
        let (mut eps, eps_s) = (self.test.tolerance, self.test.steady_tolerance);
        let range = cur.max_bit_speed - cur.min_bit_speed;
        let rough = is_rough(cur.regime);
        let mut speed_tol = eps * range;
        if rough {
            eps *= 2.5;
            speed_tol = eps * range + eps_s * self.omega;
        }
        let alike = cur.regime == prev.regime
            && (cur.min_bit_speed - prev.min_bit_speed).abs() <= speed_tol
            && (cur.max_bit_speed - prev.max_bit_speed).abs() <= speed_tol
            && (cur.stuck_fraction - prev.stuck_fraction).abs() <= eps
            && (cur.off_bottom_fraction - prev.off_bottom_fraction).abs() <= eps
            && (cur.mean_rop - prev.mean_rop).abs() <= eps * cur.mean_rop.abs() + eps_s * self.v0;
        self.alike = if alike { self.alike + 1 } else { 0 };
        // at a linearly stable point a rough motion is the claim of a second attractor:
        // it must repeat twice (a slowly dying stick-slip transient can repeat once)
        let found = if rough {
            let repeats = if self.test.linearly_stable == Some(true) {
                2
            } else {
                1
            };
            self.alike >= repeats
        } else {
            self.alike >= 2 && !self.trending() && now >= self.test.decay_time
        };
        found.then_some(AttractorKind::Recurrent)
    }

    /// The last three ranges strictly decrease or increase, each change beyond 1e-3 of
    /// the range.
    fn trending(&self) -> bool {
        let [a, b, c] = self.ranges;
        let tol = 1e-3 * c;
        (b - a > tol && c - b > tol) || (a - b > tol && b - c > tol)
    }
}

/// The motion sticks or leaves the rock.
fn is_rough(regime: Regime) -> bool {
    matches!(
        regime,
        Regime::StickSlip | Regime::BitBounce | Regime::StickSlipAndBitBounce
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Runs the detector on a synthetic bit speed Ω + a(t) sin(ωt) with a(t) given.
    fn run(
        amplitude: impl Fn(f64) -> f64,
        stuck_below: Option<f64>,
    ) -> Option<(f64, AttractorKind)> {
        run_with(AttractorTest::default(), amplitude, stuck_below)
    }

    fn run_with(
        test: AttractorTest,
        amplitude: impl Fn(f64) -> f64,
        stuck_below: Option<f64>,
    ) -> Option<(f64, AttractorKind)> {
        let (h, omega, v0) = (1e-3, 10.0, 0.01);
        let mut d = Detector::new(test, 4.0, h, omega, v0);
        let w = 2.0 * PI / 1.3;
        for i in 0..200_000 {
            let t = i as f64 * h;
            let speed = omega + amplitude(t) * (w * t).sin();
            let s = WindowSample {
                time: t,
                bit_speed: speed,
                bit_axial_velocity: v0,
                bit_axial_deviation: 0.0,
                stuck: stuck_below.is_some_and(|b| speed < b),
                off_bottom: false,
            };
            if let Some(k) = d.push(&s) {
                return Some((t, k));
            }
        }
        None
    }

    #[test]
    fn a_decaying_deviation_is_steady_once_small() {
        // 0.5 e^{−0.5 t} of period 1.3 s without a linear verdict: segments of a nominal
        // 4 s end at the next upward crossing of Ω, every 5.2 s (four periods); s < ε_s/10 =
        // 1e-3 from the segment [10.4, 15.6) on, and three decaying segments in a row from
        // the start at Ω (s_0 = 0): [5.2, 10.4), [10.4, 15.6), [15.6, 20.8)
        let (t, k) = run(|t| 0.5 * (-0.5 * t).exp(), None).unwrap();
        assert_eq!(k, AttractorKind::Steady);
        assert!((t - 20.8).abs() < 0.01, "{t}");
    }

    #[test]
    fn the_linear_verdict_decides_whether_a_small_decay_is_steady() {
        let decay = |t: f64| 0.05 * (-0.1 * t).exp();
        // locally stable: one decaying segment below ε_s (s = 0.005 e^{−0.1 t}) suffices;
        // the first segment does not decay from the start (the synthetic speed starts at
        // Ω), so the second, [5.2, 10.4), is the first that counts
        let test = AttractorTest {
            linearly_stable: Some(true),
            ..AttractorTest::default()
        };
        let (t, k) = run_with(test, decay, None).unwrap();
        assert_eq!(k, AttractorKind::Steady);
        assert!((t - 10.4).abs() < 0.01, "{t}");
        // locally unstable: never steady
        let test = AttractorTest {
            linearly_stable: Some(false),
            ..AttractorTest::default()
        };
        assert_eq!(run_with(test, decay, None), None);
    }

    #[test]
    fn a_slowly_growing_deviation_is_never_steady() {
        assert_eq!(run(|t| 1e-4 * (0.01 * t).exp(), None), None);
    }

    #[test]
    fn a_rough_motion_that_never_repeats_is_irregular_except_at_a_stable_point() {
        // stick-slip-like (stuck below 0.5) with an amplitude that differs by tens of per
        // cent from one segment (four periods of 1.3 s) to the next
        let amplitude = |t: f64| {
            if ((t / 5.2) as usize).is_multiple_of(2) {
                14.0
            } else {
                11.0
            }
        };
        let (t, k) = run(amplitude, Some(0.5)).unwrap();
        assert_eq!(k, AttractorKind::Irregular);
        // five rough segments: [0, 5.2) … [20.8, 26)
        assert!((t - 26.0).abs() < 0.01, "{t}");
        let stable = AttractorTest {
            linearly_stable: Some(true),
            ..AttractorTest::default()
        };
        assert_ne!(
            run_with(stable, amplitude, Some(0.5)).map(|x| x.1),
            Some(AttractorKind::Irregular)
        );
    }

    #[test]
    fn a_kick_that_grows_threefold_has_departed() {
        // Ω + κΩ e^{σt} cos(ωt), κ = 1 %, σ = 0.2/s, crossing Ω upwards at 0.975 + 1.3 k s:
        // s_0 = κ; the first segment [0, 4.875) ends with a severity of 2.3 κ, and in the
        // second the range so far exceeds 3κ at 5.82 s, where the run stops (three growing
        // segments would take three, to 15.3 s)
        let test = AttractorTest {
            linearly_stable: Some(false),
            ..AttractorTest::default()
        };
        let (h, omega, v0) = (1e-3, 10.0, 0.01);
        let mut d = Detector::new(test, 4.0, h, omega, v0);
        let w = 2.0 * PI / 1.3;
        let found = (0..200_000).find_map(|i| {
            let t = i as f64 * h;
            let s = WindowSample {
                time: t,
                bit_speed: omega * (1.0 + 0.01 * (0.2 * t).exp() * (w * t).cos()),
                bit_axial_velocity: v0,
                bit_axial_deviation: 0.0,
                stuck: false,
                off_bottom: false,
            };
            d.push(&s).map(|k| (t, k))
        });
        let (t, k) = found.unwrap();
        assert_eq!(k, AttractorKind::Departing);
        assert!((t - 5.82).abs() < 0.01, "{t}");
    }

    #[test]
    fn a_limit_cycle_is_recurrent_and_a_slow_decay_is_not() {
        // stick-slip-like: once alike suffices (segments 1 and 2, each four periods)
        let (t, k) = run(|_| 10.0, Some(0.5)).unwrap();
        assert_eq!(k, AttractorKind::Recurrent);
        assert!((t - 10.4).abs() < 0.01, "{t}");
        // a small oscillation of constant amplitude: three segments alike
        let (t, k) = run(|_| 1.0, None).unwrap();
        assert_eq!(k, AttractorKind::Recurrent);
        assert!((t - 15.6).abs() < 0.01, "{t}");
        // decaying by 4 % per segment: neither steady (too large within 200 s) nor
        // recurrent, although two segments agree within ε
        assert_eq!(run(|t| (-0.0076 * t).exp(), None), None);
    }
    #[test]
    fn segments_hold_whole_cycles() {
        // a stick-slip-like cycle of period 1.7 s (stuck below 0.5) and a nominal segment
        // of 4 s: every segment runs on to the next upward crossing of Ω, so each holds
        // three whole cycles (5.1 s) and the stuck fractions of the segments are equal
        // (a fixed 4 s window would hold 2.35 cycles and a stuck fraction that depends on
        // where the window starts)
        let (h, omega, v0) = (1e-3, 10.0, 0.01);
        let mut d = Detector::new(AttractorTest::default(), 4.0, h, omega, v0);
        let w = 2.0 * PI / 1.7;
        let mut segments: Vec<Summary> = Vec::new();
        for i in 0..20_000 {
            let t = i as f64 * h;
            let speed = omega + 10.0 * (w * t).sin();
            let _ = d.push(&WindowSample {
                time: t,
                bit_speed: speed,
                bit_axial_velocity: v0,
                bit_axial_deviation: 0.0,
                stuck: speed < 0.5,
                off_bottom: false,
            });
            if let Some(last) = d.last {
                if segments.last().map(|s| s.window_start) != Some(last.window_start) {
                    segments.push(last);
                }
            }
        }
        assert!(segments.len() >= 3, "{}", segments.len());
        let starts: Vec<f64> = segments.iter().map(|s| s.window_start).collect();
        for pair in starts.windows(2) {
            assert!((pair[1] - pair[0] - 5.1).abs() < 2.0 * h, "{starts:?}");
        }
        let stuck = segments[1].stuck_fraction;
        assert!(stuck > 0.1, "{stuck}");
        for s in &segments[1..] {
            assert!((s.stuck_fraction - stuck).abs() < 2e-3, "{segments:?}");
        }
    }

    #[test]
    fn a_small_cycle_of_a_stable_point_waits_for_its_decay_time() {
        // a smooth oscillation of constant amplitude at a linearly stable point whose
        // e-folding time is 30 s: three segments alike by 15.6 s, but a slow decay would
        // look the same until 30 s, so the cycle is taken at the first segment end after
        // that (31.2 s)
        let test = AttractorTest {
            linearly_stable: Some(true),
            decay_time: 30.0,
            ..AttractorTest::default()
        };
        let (t, k) = run_with(test, |_| 1.0, None).unwrap();
        assert_eq!(k, AttractorKind::Recurrent);
        assert!((t - 31.2).abs() < 0.01, "{t}");
    }
}
