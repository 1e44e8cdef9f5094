//! The summary of the analysis window ([`Summary`]), accumulated step by step.
//!
//! # Statistics
//!
//! Over the steps with t ≥ t_w − h/2 (t_w the window start):
//!
//! * bit speed: min, max, mean; severity (max − min)/(2|mean|) (∞ for a zero mean); the
//!   same severity for the axial bit velocity;
//! * mean ROP = V0 + (ũ(t_last) − ũ(t_first))/(t_last − t_first) (the mean axial velocity
//!   if the window has one step);
//! * stuck and off-bottom fractions: counted steps over all steps of the window;
//! * dominant frequency ω = 2π (n − 1)/(h (c_n − c_1)) from the n ≥ 2 upward crossings of
//!   the mean speed c_i (in steps, linearly interpolated), each counted only after the speed
//!   has been below the mean by 10 % of the range since the last (a higher mode's ripple
//!   about the mean is not a cycle); 0 with fewer crossings or a flat speed (max − min ≤
//!   1e-9 max(|mean|, 1));
//! * regime: sticks if any step is stuck or min speed ≤ 1e-3|mean|; bounces if any step is
//!   off bottom; else steady if severity < 0.02 and axial severity < 0.1, else oscillation.

use super::{Regime, Summary};
use std::f64::consts::PI;

/// What the summary needs of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WindowSample {
    /// t \[s\]
    pub time: f64,
    /// Φ̇_b [rad/s]
    pub bit_speed: f64,
    /// U̇_b [m/s]
    pub bit_axial_velocity: f64,
    /// ũ \[m\]
    pub bit_axial_deviation: f64,
    pub stuck: bool,
    pub off_bottom: bool,
}

/// The accumulator of the analysis window: [`Window::push`] every step, then
/// [`Window::finish`].
pub(super) struct Window {
    start: f64,
    h: f64,
    speed: Vec<f64>,
    axial: Vec<f64>,
    stuck: usize,
    off: usize,
    /// (t, ũ) at the first and the last step of the window
    first: Option<(f64, f64)>,
    last: (f64, f64),
}

impl Window {
    /// The window from `start` \[s\] of a run with step `h` \[s\].
    pub fn new(start: f64, h: f64) -> Self {
        Self {
            start,
            h,
            speed: Vec::new(),
            axial: Vec::new(),
            stuck: 0,
            off: 0,
            first: None,
            last: (0.0, 0.0),
        }
    }

    /// Takes the step if it is in the window (t ≥ t_w − h/2).
    pub fn push(&mut self, s: &WindowSample) {
        if s.time < self.start - 0.5 * self.h {
            return;
        }
        self.speed.push(s.bit_speed);
        self.axial.push(s.bit_axial_velocity);
        self.stuck += s.stuck as usize;
        self.off += s.off_bottom as usize;
        let u = (s.time, s.bit_axial_deviation);
        if self.first.is_none() {
            self.first = Some(u);
        }
        self.last = u;
    }

    /// The statistics of the module documentation; V0 [m/s] is the steady ROP.
    pub fn finish(&self, v0: f64) -> Summary {
        let (lo, hi, mean) = min_max_mean(&self.speed);
        let (alo, ahi, amean) = min_max_mean(&self.axial);
        let speed_severity = severity(lo, hi, mean);
        let axial_severity = severity(alo, ahi, amean);
        let nf = self.speed.len().max(1) as f64;
        let stuck_fraction = self.stuck as f64 / nf;
        let off_bottom_fraction = self.off as f64 / nf;
        let mean_rop = match self.first {
            Some((t0, x0)) if self.last.0 > t0 => v0 + (self.last.1 - x0) / (self.last.0 - t0),
            _ => amean,
        };
        // touching zero speed counts as sticking (within 0.1 % of the mean speed)
        let sticks = stuck_fraction > 0.0 || lo <= 1e-3 * mean.abs();
        let bounces = off_bottom_fraction > 0.0;
        let regime = match (sticks, bounces) {
            (true, true) => Regime::StickSlipAndBitBounce,
            (true, false) => Regime::StickSlip,
            (false, true) => Regime::BitBounce,
            (false, false) if speed_severity < 0.02 && axial_severity < 0.1 => Regime::Steady,
            (false, false) => Regime::Oscillation,
        };
        Summary {
            window_start: self.start,
            mean_rop,
            stick_slip_severity: speed_severity,
            axial_severity,
            min_bit_speed: lo,
            max_bit_speed: hi,
            mean_bit_speed: mean,
            stuck_fraction,
            off_bottom_fraction,
            dominant_frequency: dominant_frequency(&self.speed, lo, hi, mean, self.h),
            regime,
        }
    }
}

/// δ of the dominant frequency's mean crossings, as a fraction of the window's bit speed
/// range.
const CROSSING_HYSTERESIS: f64 = 0.1;

/// (min, max, mean) of x (mean over max(len, 1); ±∞ bounds when empty).
fn min_max_mean(x: &[f64]) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &v in x {
        lo = lo.min(v);
        hi = hi.max(v);
        sum += v;
    }
    (lo, hi, sum / x.len().max(1) as f64)
}

/// (max − min)/(2|mean|), ∞ for a zero mean.
fn severity(lo: f64, hi: f64, mean: f64) -> f64 {
    if mean.abs() > 0.0 {
        (hi - lo) / (2.0 * mean.abs())
    } else {
        f64::INFINITY
    }
}

/// ω = 2π(n − 1)/(h(c_n − c_1)) from the upward crossings c_i of the mean (module
/// documentation), 0 with fewer than two or a flat signal. A crossing counts only once the
/// speed has been below mean − δ since the last one, δ = [`CROSSING_HYSTERESIS`] (max −
/// min), so that a ripple of a higher mode about the mean is not counted as cycles.
fn dominant_frequency(speed: &[f64], lo: f64, hi: f64, mean: f64, h: f64) -> f64 {
    let delta = CROSSING_HYSTERESIS * (hi - lo);
    let mut crossings = Vec::new();
    let mut armed = false;
    for i in 1..speed.len() {
        let (a, b) = (speed[i - 1] - mean, speed[i] - mean);
        armed |= a < -delta;
        if armed && a < 0.0 && b >= 0.0 {
            crossings.push((i - 1) as f64 + a / (a - b));
            armed = false;
        }
    }
    if crossings.len() >= 2 && hi - lo > 1e-9 * mean.abs().max(1.0) {
        let span = (crossings[crossings.len() - 1] - crossings[0]) * h;
        2.0 * PI * (crossings.len() - 1) as f64 / span
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic window: 8 rad/s ± 6 rad/s at 3 Hz, ũ drifting at −1 mm/s, a few steps
    /// stuck and off bottom, starting before the window.
    fn samples(h: f64, n: usize) -> Vec<WindowSample> {
        let w = 2.0 * PI * 3.0;
        (0..n)
            .map(|i| {
                let t = i as f64 * h;
                WindowSample {
                    time: t,
                    bit_speed: 8.0 + 6.0 * (w * t + 0.3).sin(),
                    bit_axial_velocity: 0.01 + 0.004 * (2.0 * w * t).cos(),
                    bit_axial_deviation: -1e-3 * t + 1e-4 * (w * t).sin(),
                    stuck: i % 97 == 5,
                    off_bottom: i % 131 == 7,
                }
            })
            .collect()
    }

    #[test]
    fn window_accumulator_matches_a_direct_computation() {
        let (h, n, start, v0) = (1e-3, 4000, 1.5, 0.01);
        let all = samples(h, n);
        let mut acc = Window::new(start, h);
        for s in &all {
            acc.push(s);
        }
        let got = acc.finish(v0);

        // direct: the samples with t ≥ start − h/2
        let win: Vec<_> = all.iter().filter(|s| s.time >= start - 0.5 * h).collect();
        let m = win.len() as f64;
        let speeds: Vec<f64> = win.iter().map(|s| s.bit_speed).collect();
        let mean = speeds.iter().sum::<f64>() / m;
        let lo = speeds.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = speeds.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let axial: Vec<f64> = win.iter().map(|s| s.bit_axial_velocity).collect();
        let amean = axial.iter().sum::<f64>() / m;
        let alo = axial.iter().cloned().fold(f64::INFINITY, f64::min);
        let ahi = axial.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let (a, b) = (win[0], win[win.len() - 1]);
        let rop = v0 + (b.bit_axial_deviation - a.bit_axial_deviation) / (b.time - a.time);
        let stuck = win.iter().filter(|s| s.stuck).count() as f64 / m;
        let off = win.iter().filter(|s| s.off_bottom).count() as f64 / m;

        assert_eq!(got.window_start, start);
        assert!((win[0].time - start).abs() < h);
        assert_eq!(got.min_bit_speed, lo);
        assert_eq!(got.max_bit_speed, hi);
        assert!((got.mean_bit_speed - mean).abs() < 1e-12 * mean);
        assert!((got.stick_slip_severity - (hi - lo) / (2.0 * mean)).abs() < 1e-12);
        assert!((got.axial_severity - (ahi - alo) / (2.0 * amean)).abs() < 1e-9);
        assert!(
            (got.mean_rop - rop).abs() < 1e-15,
            "{} vs {rop}",
            got.mean_rop
        );
        assert!((got.mean_rop - (v0 - 1e-3)).abs() < 1e-4);
        assert_eq!(got.stuck_fraction, stuck);
        assert_eq!(got.off_bottom_fraction, off);
        assert!(stuck > 0.0 && off > 0.0);
        // 3 Hz to the interpolation accuracy of the crossings
        assert!((got.dominant_frequency - 2.0 * PI * 3.0).abs() < 1e-3 * 2.0 * PI * 3.0);
        assert_eq!(got.regime, Regime::StickSlipAndBitBounce);
    }

    #[test]
    fn a_flat_window_is_steady_with_no_frequency() {
        let mut acc = Window::new(0.0, 0.01);
        for i in 0..100 {
            acc.push(&WindowSample {
                time: i as f64 * 0.01,
                bit_speed: 10.0,
                bit_axial_velocity: 0.005,
                bit_axial_deviation: 0.0,
                stuck: false,
                off_bottom: false,
            });
        }
        let s = acc.finish(0.005);
        assert_eq!(s.regime, Regime::Steady);
        assert_eq!(s.dominant_frequency, 0.0);
        assert_eq!((s.min_bit_speed, s.max_bit_speed), (10.0, 10.0));
        assert_eq!(s.mean_rop, 0.005);
        assert_eq!((s.stuck_fraction, s.off_bottom_fraction), (0.0, 0.0));
    }

    #[test]
    fn a_ripple_about_the_mean_is_not_counted_as_cycles() {
        // a 1 Hz cycle of ±10 rad/s with a 20 Hz ripple of ±1 rad/s: without the
        // hysteresis the ripple crosses the mean several times per cycle
        let h = 1e-3;
        let mut acc = Window::new(0.0, h);
        for i in 0..10_000 {
            let t = i as f64 * h;
            let speed = 20.0 + 10.0 * (2.0 * PI * t).sin() + (2.0 * PI * 20.0 * t).sin();
            acc.push(&WindowSample {
                time: t,
                bit_speed: speed,
                bit_axial_velocity: 0.005,
                bit_axial_deviation: 0.005 * t,
                stuck: false,
                off_bottom: false,
            });
        }
        let f = acc.finish(0.005).dominant_frequency;
        assert!((f - 2.0 * PI).abs() < 0.02 * 2.0 * PI, "{f}");
    }
}
