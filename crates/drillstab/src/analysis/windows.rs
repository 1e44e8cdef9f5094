//! Stability windows in the rotary speed at small WOB (docs/model.md#stability-windows).
//!
//! As W0 → W_f⁺ (d0 → 0⁺) the characteristic function factors, F → A(λ; Ω) B(λ; Ω), into the
//! axial loop A = 1 + E k_w R_a (bit bounce) and the friction loop B = 1 + λ c_μ0 R_t
//! (stick-slip). Each loop's count of right-half-plane zeros Z(Ω) is a step function of Ω: it
//! changes only at the speeds where a pair of roots crosses the imaginary axis, which are the
//! candidates of [`super::wob_limit::loop_crossing_speeds`] (every crossing frequency ω of the loop, every delay
//! τ0 = (θ + 2πj)/ω that puts a root there). At a crossing λ = iω of f(λ; Ω) = 0 the root moves
//! with the speed as
//!
//! ```text
//! dλ/dΩ = −(∂f/∂Ω)/(∂f/∂λ),
//! ```
//!
//! so Z just below the crossing speed is Z just above it plus 2 when Re dλ/dΩ < 0 (the pair
//! enters the right half-plane as Ω falls) and minus 2 otherwise. Starting from the
//! argument-principle count at the top of the range and walking down through the crossings
//! gives Z(Ω) on the whole range; every interval where Z_A + Z_B = 0 is a window of steady
//! drilling at small WOB. Each window and each unstable interval is then checked by one
//! argument-principle count inside it; a walk that goes negative or disagrees with a check is
//! not reported (None).
//!
//! The walk covers [Ω_floor, hi] with Ω_floor = max(lo, hi/200): below, the crossings
//! of high modes crowd together (their number grows like 1/Ω). The threshold
//! ([`crate::analysis::wob_limit::threshold_speed`]) walks [Ω_th/20, 2 Ω_th]: above Ω_th every
//! speed is stable at small WOB by the threshold's definition.

use super::wob_limit::{loop_crossings, rhp_zeros, DepthOfCutCharacteristic, LoopCrossing};
use super::{DrillingModel, Mechanism, ModelError};
use faer::c64;

/// The speeds of one loop at small WOB: where it is unstable, as intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopWindows {
    /// The loop.
    pub mechanism: Mechanism,
    /// The intervals [a, b] of Ω [rad/s] where the loop has a zero in the right half-plane
    /// (ascending, disjoint).
    pub unstable: Vec<(f64, f64)>,
    /// The loop's onset: its highest crossing into the right half-plane, the top of its
    /// highest unstable interval (None: stable on the whole range).
    pub onset: Option<LoopCrossing>,
}

/// Stability at small WOB over a range of rotary speeds (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedWindows {
    /// The range walked [Ω_floor, hi] [rad/s].
    pub range: (f64, f64),
    /// The intervals of Ω [rad/s] stable as W0 → W_f⁺ (both loops), ascending.
    pub stable: Vec<(f64, f64)>,
    /// The axial loop (bit bounce).
    pub bit_bounce: LoopWindows,
    /// The friction loop (stick-slip).
    pub stick_slip: LoopWindows,
}

/// The lowest speed the walk covers, as a fraction of the top of the range.
pub const FLOOR_FRACTION: f64 = 1.0 / 200.0;

/// The windows of `model` over [lo, hi] (module documentation); None on the modal route's
/// coupled damping, or where the walk is not confirmed by the counts.
pub fn speed_windows(
    model: &DrillingModel,
    lo: f64,
    hi: f64,
) -> Result<Option<SpeedWindows>, ModelError> {
    if DepthOfCutCharacteristic::coupled_damping(model) {
        return Ok(None);
    }
    let floor = lo.max(hi * FLOOR_FRACTION);
    let Some(bit_bounce) = loop_windows(model, true, floor, hi)? else {
        return Ok(None);
    };
    let Some(stick_slip) = loop_windows(model, false, floor, hi)? else {
        return Ok(None);
    };
    let unstable = merge(
        bit_bounce
            .unstable
            .iter()
            .chain(&stick_slip.unstable)
            .copied()
            .collect(),
    );
    Ok(Some(SpeedWindows {
        range: (floor, hi),
        stable: complement(&unstable, floor, hi),
        bit_bounce,
        stick_slip,
    }))
}

/// f(λ; Ω) of one loop.
fn factor(ch: &DepthOfCutCharacteristic, axial: bool, lambda: c64) -> c64 {
    if axial {
        ch.axial_factor(lambda)
    } else {
        ch.torsional_factor(lambda)
    }
}

/// The argument-principle count of one loop at Ω (None: not clean).
fn count_at(model: &DrillingModel, axial: bool, speed: f64) -> Result<Option<usize>, ModelError> {
    let ch = DepthOfCutCharacteristic::new(model, speed)?;
    Ok(rhp_zeros(|l| factor(&ch, axial, l), &ch.frequency_grid()))
}

/// The change of the loop's count as Ω falls through a crossing: +2, −2, or 0 (tangent).
fn crossing_step(model: &DrillingModel, axial: bool, c: &LoopCrossing) -> Result<i64, ModelError> {
    let iw = c64::new(0.0, c.frequency);
    let dw = 1e-6 * c.speed;
    let f_at = |speed: f64| -> Result<c64, ModelError> {
        Ok(factor(
            &DepthOfCutCharacteristic::new(model, speed)?,
            axial,
            iw,
        ))
    };
    let f_speed = (f_at(c.speed + dw)? - f_at(c.speed - dw)?) / (2.0 * dw);
    let ch = DepthOfCutCharacteristic::new(model, c.speed)?;
    let dl = c64::new(1e-6 * c.frequency.max(1e-3), 0.0);
    let f_lambda = (factor(&ch, axial, iw + dl) - factor(&ch, axial, iw - dl)) / (dl * 2.0);
    let drift = -(f_speed / f_lambda).re;
    Ok(if !drift.is_finite() || drift.abs() < 1e-12 {
        0
    } else if drift < 0.0 {
        2
    } else {
        -2
    })
}

/// One loop's unstable intervals over [floor, hi] by the walk of the module documentation.
fn loop_windows(
    model: &DrillingModel,
    axial: bool,
    floor: f64,
    hi: f64,
) -> Result<Option<LoopWindows>, ModelError> {
    let mechanism = if axial {
        Mechanism::BitBounce
    } else {
        Mechanism::StickSlip
    };
    let Some(top) = count_at(model, axial, hi)? else {
        return Ok(None);
    };
    let crossings = loop_crossings(model, axial, floor, hi)?; // descending in speed
    let mut count = top as i64;
    let mut above = hi;
    let mut segments: Vec<(f64, f64, i64)> = Vec::new();
    let mut onset = None;
    for c in &crossings {
        let step = crossing_step(model, axial, c)?;
        if step == 0 {
            continue;
        }
        if c.speed < above {
            segments.push((c.speed, above, count));
            above = c.speed;
        }
        if count == 0 && step > 0 && onset.is_none() {
            onset = Some(*c);
        }
        count += step;
        if count < 0 {
            return Ok(None);
        }
    }
    segments.push((floor, above, count));
    // one count inside every interval between crossings that changes the state
    let mut unstable = Vec::new();
    for run in runs(&segments) {
        let mid = (run.0 * run.1).sqrt();
        let checked = count_at(model, axial, mid)?;
        if checked.is_some_and(|z| (z > 0) != run.2) {
            return Ok(None);
        }
        if run.2 {
            unstable.push((run.0, run.1));
        }
    }
    if top > 0 {
        onset = None; // unstable at the top of the range: no onset inside it
    }
    Ok(Some(LoopWindows {
        mechanism,
        unstable,
        onset,
    }))
}

/// Consecutive segments (descending) merged by stability: (a, b, unstable), ascending.
fn runs(segments: &[(f64, f64, i64)]) -> Vec<(f64, f64, bool)> {
    let mut out: Vec<(f64, f64, bool)> = Vec::new();
    for &(a, b, z) in segments.iter().rev() {
        match out.last_mut() {
            Some(last) if last.2 == (z > 0) => last.1 = b,
            _ => out.push((a, b, z > 0)),
        }
    }
    out
}

/// Union of intervals, ascending and disjoint.
fn merge(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// [lo, hi] without the (ascending, disjoint) intervals `v`.
fn complement(v: &[(f64, f64)], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut from = lo;
    for &(a, b) in v {
        if a > from {
            out.push((from, a));
        }
        from = from.max(b);
    }
    if hi > from {
        out.push((from, hi));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_merge_and_complement() {
        let u = merge(vec![(3.0, 4.0), (1.0, 2.0), (1.5, 2.5)]);
        assert_eq!(u, vec![(1.0, 2.5), (3.0, 4.0)]);
        assert_eq!(
            complement(&u, 0.5, 5.0),
            vec![(0.5, 1.0), (2.5, 3.0), (4.0, 5.0)]
        );
        assert_eq!(complement(&u, 1.0, 4.0), vec![(2.5, 3.0)]);
        let r = runs(&[(3.0, 4.0, 0), (2.0, 3.0, 2), (1.0, 2.0, 4), (0.5, 1.0, 0)]);
        assert_eq!(
            r,
            vec![(0.5, 1.0, false), (1.0, 3.0, true), (3.0, 4.0, false)]
        );
    }
}
