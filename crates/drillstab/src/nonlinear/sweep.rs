//! Hysteresis sweeps: the operating point stepped up and then down along one axis, each
//! run continued from the previous run's end state ([`Start::From`]), so a sweep follows an
//! attractor for as long as it exists. Where the two directions end on different
//! attractors at the same point, the model is bistable there and the motion depends on
//! the path.

use super::{linear, run, Linear, NonlinearOptions, Outcome, StartKind, StartSource};
use crate::model::DrillingModel;
use crate::sim::{SimError, Start};

/// The swept quantity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SweepAxis {
    /// W0 at a fixed rotary speed Ω [rad/s].
    Wob {
        /// Ω [rad/s].
        rotary_speed: f64,
    },
    /// Ω at a fixed W0 \[N\].
    Speed {
        /// W0 \[N\].
        wob: f64,
    },
}

impl SweepAxis {
    /// (Ω, W0) at the swept `value`.
    pub fn point(self, value: f64) -> (f64, f64) {
        match self {
            SweepAxis::Wob { rotary_speed } => (rotary_speed, value),
            SweepAxis::Speed { wob } => (value, wob),
        }
    }
}

/// The direction of a sweep.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Ascending values.
    Up,
    /// Descending values.
    Down,
}

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// The swept value (W0 \[N\] or Ω [rad/s]).
    pub value: f64,
    /// Ω [rad/s].
    pub rotary_speed: f64,
    /// W0 \[N\].
    pub wob: f64,
    /// The direction.
    pub direction: Direction,
    /// The linear verdict.
    pub linear: Linear,
    /// What the run ended on.
    pub outcome: Outcome,
}

/// Both directions of a sweep.
#[derive(Debug, Clone)]
pub struct SweepResult {
    /// The swept quantity.
    pub axis: SweepAxis,
    /// The runs up, in ascending value.
    pub up: Vec<SweepPoint>,
    /// The runs down, in ascending value too (computed in descending order).
    pub down: Vec<SweepPoint>,
}

impl SweepResult {
    /// The values where the two directions end on different attractors (one steady, the
    /// other not, or different regimes).
    pub fn differing(&self) -> Vec<f64> {
        self.up
            .iter()
            .zip(&self.down)
            .filter(|(u, d)| {
                u.outcome.attractor != d.outcome.attractor
                    || (u.outcome.other() && u.outcome.summary.regime != d.outcome.summary.regime)
            })
            .map(|(u, _)| u.value)
            .collect()
    }
}

/// The sweep over `values` (ascending): up from the steady state with the small kick at
/// the first value, then down from the end of the last run up; `done` is told the number
/// of runs finished after each, and returns whether to go on (false: the sweep stops
/// there with [`SimError::Stopped`]).
pub fn sweep(
    model: &DrillingModel,
    axis: SweepAxis,
    values: &[f64],
    options: &NonlinearOptions,
    done: &mut dyn FnMut(usize) -> bool,
) -> Result<SweepResult, SimError> {
    let options = &options.following();
    let mut runs = 0;
    let mut leg = |order: &mut dyn Iterator<Item = &f64>,
                   direction: Direction,
                   mut from: Option<(std::sync::Arc<crate::sim::EndState>, StartSource)>|
     -> Result<Vec<SweepPoint>, SimError> {
        let mut points = Vec::new();
        for &value in order {
            let (w, wob) = axis.point(value);
            let lin = linear(model, w, wob)?;
            let (start, source) = match from.take() {
                Some((end, source)) => ((StartKind::Neighbour, Start::From(end)), Some(source)),
                None => ((StartKind::Kick, Start::Kick), None),
            };
            let outcome = run(model, (w, wob), &lin, start, source, options)?;
            let source = StartSource {
                rotary_speed: w,
                wob,
                run: None,
            };
            from = Some((outcome.end.clone(), source));
            points.push(SweepPoint {
                value,
                rotary_speed: w,
                wob,
                direction,
                linear: lin,
                outcome,
            });
            runs += 1;
            if !done(runs) {
                return Err(SimError::Stopped { runs });
            }
        }
        Ok(points)
    };
    let up = leg(&mut values.iter(), Direction::Up, None)?;
    let top = up.last().map(|p| {
        let source = StartSource {
            rotary_speed: p.rotary_speed,
            wob: p.wob,
            run: None,
        };
        (p.outcome.end.clone(), source)
    });
    let mut down = leg(&mut values.iter().rev(), Direction::Down, top)?;
    down.reverse();
    Ok(SweepResult { axis, up, down })
}
