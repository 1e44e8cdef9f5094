//! Operating limits of the model: the rotary speeds and weights on bit it is meant for, the
//! size of a W0_max sweep, the ranges of a chart and of a simulation's options; and which
//! failures of an analysis come from the input. Every front end (the CLI, the Python
//! package) checks its input with these, so both accept and refuse the same values with
//! the same words.
//!
//! A [`LimitError`] names the quantity, the value and what is accepted; its message is
//! what is accepted ("the rotary speed must be > 0, from 0.1 rpm to 1000 rpm …"), and the
//! front end puts the option and the value as the user wrote it in front:
//! `--speed "2000 rpm": the rotary speed must be …`.

use crate::analysis::ModelError;
use crate::params::TopBoundary;
use std::ops::RangeInclusive;

const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// Rotary speeds the model is meant for, 0.1 rpm to 1000 rpm, in rad/s: a drill string
/// turns at tens to hundreds of rpm, and far outside this range the delay (2π/(NΩ)) or the
/// step make the numbers meaningless.
pub const SPEED_RANGE: (f64, f64) = (0.1 / RPM_PER_RAD_S, 1000.0 / RPM_PER_RAD_S);

/// Largest |WOB| accepted anywhere, 100 MN (a hundred times a heavy rig's hook load) \[N\].
pub const WOB_LIMIT: f64 = 1e8;

/// Most speeds of one W0_max sweep (`wob-limit`, `study`; each is a W0_max search).
pub const MAX_SPEEDS: usize = 2000;

/// Cells per axis of a chart's coarse grid.
pub const CHART_COARSE: RangeInclusive<u32> = 2..=256;

/// Refinement levels of a chart.
pub const CHART_LEVELS: RangeInclusive<u32> = 0..=8;

/// Longest simulated time \[s\].
pub const MAX_DURATION: f64 = 1e6;

/// Speeds, and WOBs, of a nonlinear map's grid (each).
pub const MAP_GRID_AXIS: RangeInclusive<usize> = 1..=256;

/// Most points of a nonlinear map's grid.
pub const MAP_GRID_POINTS: usize = 16384;

/// Values of a hysteresis sweep's range.
pub const SWEEP_STEPS: RangeInclusive<usize> = 2..=200;

/// Longest run of a nonlinear map or sweep \[s\].
pub const MAX_NONLINEAR_TIME: f64 = 1e4;

/// The small kick of a nonlinear map or sweep, a fraction of the rotary speed: (0, 0.5].
pub const MAX_KICK: f64 = 0.5;

/// Integration steps per shortest period of a nonlinear map or sweep.
pub const POINTS_PER_PERIOD: RangeInclusive<f64> = 8.0..=200.0;

/// The quantity a [`LimitError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limited {
    /// A rotary speed \[rad/s\]: finite, within [`SPEED_RANGE`].
    Speed,
    /// A rotary speed of a sweep \[rad/s\]: > 0 (then as [`Limited::Speed`]).
    SweepSpeed,
    /// A WOB \[N\]: finite, |W| ≤ [`WOB_LIMIT`].
    Wob,
    /// The upper end of a chart's WOB range \[N\]: at most the string weight (hook or
    /// constant-velocity top).
    ChartWob,
    /// A count (speeds of a sweep, points of a range, rows, cells, levels).
    Count,
    /// A simulated time \[s\]: > 0, ≤ [`MAX_DURATION`].
    Duration,
    /// The analysis window of a simulation, a fraction of the run in (0, 1].
    Window,
    /// The largest integration step of a simulation \[s\]: > 0.
    MaxStep,
    /// The grid of a nonlinear map (speeds x WOBs): each count in [`MAP_GRID_AXIS`], at
    /// most [`MAP_GRID_POINTS`] points (the value is NaN).
    MapGrid,
    /// The longest run of a nonlinear map or sweep \[s\]: > 0, ≤ [`MAX_NONLINEAR_TIME`].
    MaxTime,
    /// The small kick of a nonlinear map or sweep: in (0, [`MAX_KICK`]].
    Kick,
    /// Steps per shortest period of a nonlinear map or sweep: in [`POINTS_PER_PERIOD`].
    PointsPerPeriod,
    /// The lower end of a map's WOB range \[N\]: above the wearflat load (the accepted
    /// lower end).
    MapWobStart,
    /// A WOB of a sweep \[N\]: above the wearflat load (the accepted lower end).
    SweepWob,
    /// A WOB of a map or sweep \[N\]: at most the string weight (the accepted upper end;
    /// hook or constant-velocity top).
    StringWeight,
}

/// A value outside the operating limits: the quantity, the value (SI) and the accepted
/// range (inclusive; `f64::INFINITY` where open). The message says what is accepted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}", self.message())]
pub struct LimitError {
    /// The quantity refused.
    pub quantity: Limited,
    /// Its value (SI).
    pub value: f64,
    /// The accepted range (inclusive; `f64::INFINITY` where open).
    pub accepted: (f64, f64),
}

impl LimitError {
    fn message(&self) -> String {
        let (lo, hi) = self.accepted;
        match self.quantity {
            Limited::Speed => format!(
                "the rotary speed must be > 0, from 0.1 rpm to 1000 rpm ({lo:.4} to {hi:.1} \
                 rad/s), the range the model is meant for"
            ),
            Limited::SweepSpeed => {
                "a rotary speed must be > 0 (e.g. \"20 rad/s\", \"120 rpm\")".to_string()
            }
            Limited::Wob => "a WOB must be finite and at most 100 MN in magnitude (typical: \
                             10 kN to 500 kN)"
                .to_string(),
            Limited::ChartWob => format!(
                "the upper end is above the string weight m·g = {:.3} kN (the hook load would \
                 be negative); choose an upper end up to {:.3} kN",
                hi / 1e3,
                hi / 1e3
            ),
            Limited::Count => format!("accepted is {lo} to {hi}"),
            Limited::Duration => "must be a time > 0 and at most 1e6 s (e.g. \"60 s\")".to_string(),
            Limited::Window => "accepted is a fraction in (0, 1], e.g. 0.5".to_string(),
            Limited::MaxStep => "must be a time > 0 (e.g. \"0.5 ms\")".to_string(),
            Limited::MapGrid => format!(
                "expected SPEEDSxWOBS with each count in {}..={} and at most {} points, e.g. \
                 \"16x12\"",
                MAP_GRID_AXIS.start(),
                MAP_GRID_AXIS.end(),
                MAP_GRID_POINTS
            ),
            Limited::MaxTime => {
                "must be a time > 0 and at most 10000 s (e.g. \"200 s\")".to_string()
            }
            Limited::Kick => {
                "must be a fraction of the rotary speed in (0, 0.5] (default 0.01)".to_string()
            }
            Limited::PointsPerPeriod => format!(
                "must be in 8..=200 (default {})",
                crate::nonlinear::POINTS_PER_PERIOD
            ),
            Limited::MapWobStart => format!(
                "starts at or below the wearflat load a·σ·ℓ = {:.3} kN, where the bit does not \
                 cut; start the range above it",
                lo / 1e3
            ),
            Limited::SweepWob => format!(
                "at or below the wearflat load a·σ·ℓ = {:.3} kN, where the bit does not cut; \
                 stay above it",
                lo / 1e3
            ),
            Limited::StringWeight => format!(
                "{:.3} kN is above the string weight m·g = {:.3} kN (the hook load would be \
                 negative); stay at or below {:.3} kN",
                self.value / 1e3,
                hi / 1e3,
                hi / 1e3
            ),
        }
    }
}

fn refuse(quantity: Limited, value: f64, accepted: (f64, f64)) -> LimitError {
    LimitError {
        quantity,
        value,
        accepted,
    }
}

/// A rotary speed \[rad/s\]: finite and within [`SPEED_RANGE`].
pub fn check_speed(speed: f64) -> Result<f64, LimitError> {
    if speed.is_finite() && (SPEED_RANGE.0..=SPEED_RANGE.1).contains(&speed) {
        return Ok(speed);
    }
    Err(refuse(Limited::Speed, speed, SPEED_RANGE))
}

/// A rotary speed of a W0_max sweep \[rad/s\]: > 0 (its own message), then
/// [`check_speed`].
pub fn check_sweep_speed(speed: f64) -> Result<f64, LimitError> {
    if speed.is_nan() || speed <= 0.0 {
        return Err(refuse(Limited::SweepSpeed, speed, SPEED_RANGE));
    }
    check_speed(speed)
}

/// A WOB \[N\]: finite and |W| ≤ [`WOB_LIMIT`] (the string weight is checked where the
/// model is known).
pub fn check_wob(wob: f64) -> Result<f64, LimitError> {
    if wob.is_finite() && wob.abs() <= WOB_LIMIT {
        return Ok(wob);
    }
    Err(refuse(Limited::Wob, wob, (-WOB_LIMIT, WOB_LIMIT)))
}

/// A count within `accepted` (inclusive).
pub fn check_count(n: usize, accepted: RangeInclusive<usize>) -> Result<usize, LimitError> {
    if accepted.contains(&n) {
        return Ok(n);
    }
    Err(refuse(
        Limited::Count,
        n as f64,
        (*accepted.start() as f64, *accepted.end() as f64),
    ))
}

/// The number of speeds of one W0_max sweep: 1 to [`MAX_SPEEDS`].
pub fn check_speed_count(n: usize) -> Result<usize, LimitError> {
    check_count(n, 1..=MAX_SPEEDS)
}

/// A chart's ranges (speed, WOB; each (from, to)): every end by [`check_speed`] and
/// [`check_wob`], and with a hook or constant-velocity top the upper WOB at most the
/// string weight `string_weight` \[N\].
pub fn check_chart_ranges(
    speed: (f64, f64),
    wob: (f64, f64),
    top: TopBoundary,
    string_weight: f64,
) -> Result<(), LimitError> {
    check_speed(speed.0)?;
    check_speed(speed.1)?;
    check_wob(wob.0)?;
    check_wob(wob.1)?;
    if top != TopBoundary::Lumped && string_weight > 0.0 && wob.1 > string_weight {
        return Err(refuse(Limited::ChartWob, wob.1, (0.0, string_weight)));
    }
    Ok(())
}

/// A simulated time \[s\]: > 0 and ≤ [`MAX_DURATION`].
pub fn check_duration(duration: f64) -> Result<f64, LimitError> {
    if duration > 0.0 && duration <= MAX_DURATION {
        return Ok(duration);
    }
    Err(refuse(Limited::Duration, duration, (0.0, MAX_DURATION)))
}

/// The analysis window of a simulation: a fraction in (0, 1].
pub fn check_window(fraction: f64) -> Result<f64, LimitError> {
    if fraction > 0.0 && fraction <= 1.0 {
        return Ok(fraction);
    }
    Err(refuse(Limited::Window, fraction, (0.0, 1.0)))
}

/// The largest integration step of a simulation \[s\]: > 0.
pub fn check_max_step(step: f64) -> Result<f64, LimitError> {
    if step > 0.0 {
        return Ok(step);
    }
    Err(refuse(Limited::MaxStep, step, (0.0, f64::INFINITY)))
}

/// The grid of a nonlinear map, `speeds` x `wobs` points: each in [`MAP_GRID_AXIS`], at
/// most [`MAP_GRID_POINTS`] in all.
pub fn check_map_grid(speeds: usize, wobs: usize) -> Result<(usize, usize), LimitError> {
    if MAP_GRID_AXIS.contains(&speeds)
        && MAP_GRID_AXIS.contains(&wobs)
        && speeds.saturating_mul(wobs) <= MAP_GRID_POINTS
    {
        return Ok((speeds, wobs));
    }
    Err(refuse(
        Limited::MapGrid,
        f64::NAN,
        (*MAP_GRID_AXIS.start() as f64, MAP_GRID_POINTS as f64),
    ))
}

/// A map's grid written "SPEEDSxWOBS" (e.g. "16x12"), checked by [`check_map_grid`].
pub fn parse_map_grid(text: &str) -> Result<(usize, usize), LimitError> {
    let parsed = text.split_once(['x', 'X']).and_then(|(a, b)| {
        Some((
            a.trim().parse::<usize>().ok()?,
            b.trim().parse::<usize>().ok()?,
        ))
    });
    match parsed {
        Some((n, m)) => check_map_grid(n, m),
        None => check_map_grid(0, 0),
    }
}

/// The options of a nonlinear map or sweep: the longest run `max_time` \[s\], the kick
/// fraction `kick` and `points_per_period`, checked in this order.
pub fn check_nonlinear_options(
    max_time: f64,
    kick: f64,
    points_per_period: f64,
) -> Result<(), LimitError> {
    if !(max_time > 0.0 && max_time <= MAX_NONLINEAR_TIME) {
        return Err(refuse(
            Limited::MaxTime,
            max_time,
            (0.0, MAX_NONLINEAR_TIME),
        ));
    }
    if !(kick > 0.0 && kick <= MAX_KICK) {
        return Err(refuse(Limited::Kick, kick, (0.0, MAX_KICK)));
    }
    if !POINTS_PER_PERIOD.contains(&points_per_period) {
        return Err(refuse(
            Limited::PointsPerPeriod,
            points_per_period,
            (*POINTS_PER_PERIOD.start(), *POINTS_PER_PERIOD.end()),
        ));
    }
    Ok(())
}

/// With a hook or constant-velocity top, a WOB \[N\] of a map or sweep at most the string
/// weight `string_weight` \[N\] (the hook load would be negative).
pub fn check_string_weight(
    wob: f64,
    top: TopBoundary,
    string_weight: f64,
) -> Result<f64, LimitError> {
    if top != TopBoundary::Lumped && string_weight > 0.0 && wob > string_weight {
        return Err(refuse(Limited::StringWeight, wob, (0.0, string_weight)));
    }
    Ok(wob)
}

/// The lower end `wob` \[N\] of a map's WOB range: above the wearflat load `wearflat`.
pub fn check_map_wob_start(wob: f64, wearflat: f64) -> Result<f64, LimitError> {
    if wob <= wearflat {
        return Err(refuse(Limited::MapWobStart, wob, (wearflat, f64::INFINITY)));
    }
    Ok(wob)
}

/// A WOB `wob` \[N\] of a sweep: above the wearflat load `wearflat`.
pub fn check_sweep_wob(wob: f64, wearflat: f64) -> Result<f64, LimitError> {
    if wob <= wearflat {
        return Err(refuse(Limited::SweepWob, wob, (wearflat, f64::INFINITY)));
    }
    Ok(wob)
}

impl ModelError {
    /// Whether the failure comes from the input, not from the computation: the operating
    /// point (e.g. a WOB at or below the wearflat load), a route that cannot be combined
    /// with the damping, or a size beyond the engine or the memory budget. A front end
    /// reports these as the user's error (the CLI's exit code 2, Python's `ValueError`).
    pub fn is_input(&self) -> bool {
        use crate::receptance::ReceptanceError;
        match self {
            ModelError::OperatingPoint(_)
            | ModelError::Receptance(ReceptanceError::Undamped { .. })
            | ModelError::Receptance(ReceptanceError::QuasiStatic)
            | ModelError::Receptance(ReceptanceError::BandTooWide { .. })
            | ModelError::Unsupported(_) => true,
            ModelError::Dde(d) => d.is_input_size(),
            _ => false,
        }
    }
}

impl crate::sim::SimError {
    /// Whether the failure comes from the input (as [`ModelError::is_input`], plus invalid
    /// or unsupported options and a run beyond the memory budget).
    pub fn is_input(&self) -> bool {
        use crate::sim::SimError;
        match self {
            SimError::Model(e) => e.is_input(),
            SimError::Invalid { .. } | SimError::Unsupported(_) | SimError::OverBudget(_) => true,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_limits_are_the_documented_rpm() {
        let rpm = |x: f64| x / RPM_PER_RAD_S;
        assert_eq!(check_speed(rpm(120.0)), Ok(rpm(120.0)));
        assert!(check_speed(SPEED_RANGE.0).is_ok() && check_speed(SPEED_RANGE.1).is_ok());
        for bad in [rpm(0.09), rpm(1001.0), 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = check_speed(bad).unwrap_err();
            assert_eq!(e.quantity, Limited::Speed);
            assert_eq!(e.accepted, SPEED_RANGE);
        }
        assert_eq!(
            check_speed(200.0).unwrap_err().to_string(),
            "the rotary speed must be > 0, from 0.1 rpm to 1000 rpm (0.0105 to 104.7 rad/s), \
             the range the model is meant for"
        );
        assert_eq!(
            check_sweep_speed(-1.0).unwrap_err().quantity,
            Limited::SweepSpeed
        );
        assert_eq!(
            check_sweep_speed(200.0).unwrap_err().quantity,
            Limited::Speed
        );
    }

    #[test]
    fn wob_counts_and_options() {
        assert!(check_wob(-WOB_LIMIT).is_ok() && check_wob(2e8).is_err());
        assert!(check_wob(f64::NAN).is_err());
        let e = check_speed_count(MAX_SPEEDS + 1).unwrap_err();
        assert_eq!(e.to_string(), "accepted is 1 to 2000");
        assert_eq!(e.value, 2001.0);
        assert!(check_duration(0.0).is_err() && check_duration(MAX_DURATION).is_ok());
        assert!(check_window(0.0).is_err() && check_window(1.0).is_ok());
        assert!(check_max_step(0.0).is_err() && check_max_step(1e-4).is_ok());
        let e = check_chart_ranges((1.0, 20.0), (1e3, 9e5), TopBoundary::Hook, 5e5).unwrap_err();
        assert_eq!(e.quantity, Limited::ChartWob);
        assert!(e.to_string().contains("m·g = 500.000 kN"));
        assert!(check_chart_ranges((1.0, 20.0), (1e3, 9e5), TopBoundary::Lumped, 5e5).is_ok());
    }

    #[test]
    fn map_and_sweep_limits() {
        assert_eq!(parse_map_grid("16x12"), Ok((16, 12)));
        assert_eq!(parse_map_grid(" 2 X 3 "), Ok((2, 3)));
        assert_eq!(check_map_grid(256, 64), Ok((256, 64)));
        for bad in ["0x3", "257x1", "200x200", "2x", "x", "-1x2", "16"] {
            let e = parse_map_grid(bad).unwrap_err();
            assert_eq!(e.quantity, Limited::MapGrid, "{bad}");
        }
        assert_eq!(
            check_map_grid(0, 1).unwrap_err().to_string(),
            "expected SPEEDSxWOBS with each count in 1..=256 and at most 16384 points, e.g. \
             \"16x12\""
        );
        assert!(check_nonlinear_options(200.0, 0.01, 80.0).is_ok());
        assert!(check_nonlinear_options(1e4, 0.5, 200.0).is_ok());
        let refused = |t, k, p| check_nonlinear_options(t, k, p).unwrap_err().quantity;
        assert_eq!(refused(0.0, 0.01, 80.0), Limited::MaxTime);
        assert_eq!(refused(f64::NAN, 0.01, 80.0), Limited::MaxTime);
        assert_eq!(refused(200.0, 0.6, 80.0), Limited::Kick);
        assert_eq!(refused(200.0, f64::NAN, 80.0), Limited::Kick);
        assert_eq!(refused(200.0, 0.01, 7.0), Limited::PointsPerPeriod);
        assert_eq!(
            check_map_wob_start(1e3, 2e3).unwrap_err().to_string(),
            "starts at or below the wearflat load a·σ·ℓ = 2.000 kN, where the bit does not \
             cut; start the range above it"
        );
        assert!(check_sweep_wob(3e3, 2e3).is_ok() && check_sweep_wob(2e3, 2e3).is_err());
        assert_eq!(
            check_string_weight(9e5, TopBoundary::Hook, 5e5)
                .unwrap_err()
                .to_string(),
            "900.000 kN is above the string weight m·g = 500.000 kN (the hook load would be \
             negative); stay at or below 500.000 kN"
        );
        assert!(check_string_weight(9e5, TopBoundary::Lumped, 5e5).is_ok());
    }
}
