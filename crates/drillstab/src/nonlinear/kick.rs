//! The small kick of a linearly unstable point along its growing mode.
//!
//! A kick of the bit speed alone (an impulse at the bit) excites every mode of the string.
//! At a linearly unstable point the growing mode, of growth rate σ, is then hidden for
//! several segments under the decaying transient of the others, and the departure test
//! (three segments of growing bit speed range, [`crate::sim::AttractorTest`]) waits for that
//! transient to die. Started on the mode itself, the deviation grows from the first
//! segment on.
//!
//! The start is the linear solution x(t) = Re(c v e^{λt}) of the rightmost root
//! λ = σ + iω of the modal model and its null vector v = (q̂, λq̂) of Δ(λ)
//! ([`crate::analysis::mode_shape`]): the state y(0) = Re(c q̂), ẏ(0) = Re(c λq̂), and the
//! bit's history over t ∈ [−4τ0, 0], ũ(t) = Re(c β_aᵀq̂ e^{λt}), φ̃(t) = Re(c β_tᵀq̂ e^{λt}),
//! with their derivatives and the rock surface S̃ = ũ (a bit that cuts stands on the
//! surface it leaves). The complex amplitude c is set so that the larger of the relative
//! deviations of the bit speed and of the bit's axial velocity,
//! max(|c β_tᵀλq̂|/Ω, |c β_aᵀλq̂|/V0), is κ, with that deviation at its positive peak at
//! t = 0: a torsional (stick-slip) mode starts with Φ̇_b − Ω = κΩ, as the bit-speed kick
//! does, and an axial (bit-bounce) mode does not start off the rock.
//!
//! It is used only where the growth is visible to the departure test: e^{σL} − 1 ≥ 2ε_t
//! over a shortest segment L, ε_t the test's trend threshold. Closer to the boundary the
//! mode grows too slowly to be told within the longest run either way, and the bit-speed
//! kick is kept.

use crate::analysis::mode_shape;
use crate::model::DrillingModel;
use crate::sim::EndState;
use faer::c64;

/// History nodes of the start per unit of |λ|⁻¹ (the history is resampled to the run's
/// step by cubic Hermite interpolation, whose error is O((|λ|h)⁴) of the amplitude).
const NODES_PER_RADIAN: f64 = 50.0;

/// The most history nodes of one start (a bound on the memory it takes).
const MAX_NODES: f64 = 100_000.0;

/// The start along the mode of root λ at (Ω, W0), of relative size κ (module
/// documentation); None if the mode is not found or has no bit motion.
pub fn along_mode(
    model: &DrillingModel,
    (rotary_speed, wob): (f64, f64),
    root: c64,
    kick: f64,
) -> Option<EndState> {
    // the model of the point's verdict (the root is one of its roots)
    let model = &*model.for_point(rotary_speed, wob).ok()?;
    let lin = model.linearize(rotary_speed, wob).ok()?;
    let steady = model.steady(rotary_speed, wob).ok()?;
    let v = mode_shape(&lin, root)?;
    let nq = lin.n_q;
    let s = &model.structure;
    let bit = |b: &[f64], offset: usize| -> c64 {
        (0..nq).fold(c64::new(0.0, 0.0), |sum, i| sum + v[(offset + i, 0)] * b[i])
    };
    let (u, ud) = (bit(&s.bit_axial, 0), bit(&s.bit_axial, nq));
    let (p, pd) = (bit(&s.bit_torsional, 0), bit(&s.bit_torsional, nq));
    let (torsional, axial) = (pd.norm() / rotary_speed, ud.norm() / steady.v0);
    let (size, peak) = if torsional >= axial {
        (torsional, pd)
    } else {
        (axial, ud)
    };
    if !(size.is_finite() && size > 0.0) {
        return None;
    }
    // c = κ/size · conj(peak)/|peak|: the larger deviation is real and positive at t = 0
    let c = peak.conj() * (kick / (size * peak.norm()));
    let span = 4.0 * lin.tau0;
    let nodes = (span * root.norm() * NODES_PER_RADIAN).ceil().max(40.0);
    if nodes > MAX_NODES {
        return None;
    }
    let (nodes, step) = (nodes as usize, span / nodes);
    let history = (0..=nodes)
        .map(|j| {
            let t = (j as f64 - nodes as f64) * step;
            let e = c * (root * t).exp();
            let (u, ud) = ((e * u).re, (e * ud).re);
            [u, ud, (e * p).re, (e * pd).re, u, ud]
        })
        .collect();
    Some(EndState {
        rotary_speed,
        v0: steady.v0,
        step,
        y: (0..nq).map(|i| (c * v[(i, 0)]).re).collect(),
        yd: (0..nq).map(|i| (c * v[(nq + i, 0)]).re).collect(),
        stuck: false,
        delay: lin.tau0,
        history,
        model: Some(model.key()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::sim::{simulate, SimOptions, Start};
    use std::sync::Arc;

    /// log of the peaks of Φ̇_b − Ω against their times, from a run of 15 s at (Ω, W0)
    /// started at `start`.
    fn peaks(model: &DrillingModel, (omega, wob): (f64, f64), start: Start) -> Vec<(f64, f64)> {
        let mut options = SimOptions {
            duration: 15.0,
            output_rows: 0,
            start,
            ..SimOptions::default()
        };
        options.perturbation.bit_speed = 1e-4 * omega;
        let r = simulate(model, omega, wob, &options).unwrap();
        let dev: Vec<(f64, f64)> = r
            .samples
            .iter()
            .map(|s| (s.time, s.bit_speed - omega))
            .collect();
        dev.windows(3)
            .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 > 0.0)
            .map(|w| (w[1].0, w[1].1.ln()))
            .collect()
    }

    /// The slope of the least-squares line through (t, y), and the largest residual.
    fn fit(points: &[(f64, f64)]) -> (f64, f64) {
        let n = points.len() as f64;
        let (mt, my) = points
            .iter()
            .fold((0.0, 0.0), |(a, b), (t, y)| (a + t / n, b + y / n));
        let stt: f64 = points.iter().map(|(t, _)| (t - mt).powi(2)).sum();
        let sty: f64 = points.iter().map(|(t, y)| (t - mt) * (y - my)).sum();
        let slope = sty / stt;
        let residual = points
            .iter()
            .map(|(t, y)| (y - my - slope * (t - mt)).abs())
            .fold(0.0, f64::max);
        (slope, residual)
    }

    #[test]
    fn a_start_along_the_mode_grows_at_its_rate_from_the_first_cycle() {
        // 220 rpm, 280 kN of the default set: linearly unstable, a stick-slip mode of
        // σ ≈ 0.08 1/s, ω ≈ 2.5 rad/s; κ = 1e-4 keeps the motion linear over 15 s
        let model = DrillingModel::new(&Params::default()).unwrap();
        let at = (23.04, 280e3);
        let v = model.point(at.0, at.1).unwrap();
        assert!(!v.stable && v.growth_rate > 0.05, "{}", v.growth_rate);
        let end = along_mode(&model, at, v.rightmost_root, 1e-4).unwrap();
        // the bit speed deviation starts at its peak, κΩ
        let of_state = model.with_key(end.model.unwrap()).unwrap();
        let pd: f64 = (0..end.yd.len())
            .map(|i| of_state.structure.bit_torsional[i] * end.yd[i])
            .sum();
        assert!((pd - 1e-4 * at.0).abs() < 1e-12 * at.0, "{pd}");
        let along = peaks(&model, at, Start::From(Arc::new(end)));
        let (slope, residual) = fit(&along);
        // every peak lies on e^{σt}: the log-peaks on a line of slope σ from the first on
        assert!(along.len() >= 5, "{along:?}");
        assert!(
            (slope - v.growth_rate).abs() < 1e-3 * v.growth_rate,
            "{slope} against {}",
            v.growth_rate
        );
        assert!(residual < 1e-3, "{residual}");
        // (measured: σ to 3e-5, residual 2e-5). The bit-speed kick of the same size
        // excites the other modes: its log-peaks are off a line by 2.6 over the same 15 s
        let (_, kicked) = fit(&peaks(&model, at, Start::Kick));
        assert!(kicked > 0.5, "{kicked}");
    }
}
