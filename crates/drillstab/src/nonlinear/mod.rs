//! Beyond the linear chart: which attractors the nonlinear model ends on
//! (docs/model.md#nonlinear-maps). A map of operating points ([`map_speed`] per speed) and hysteresis
//! [`sweep`]s, each point simulated ([`crate::sim`]) until its attractor is identified
//! ([`AttractorTest`]) and set beside its linear verdict ([`DrillingModel::point`]).
//!
//! # Starts
//!
//! At every operating point (Ω, W0) of a map two runs start from
//!
//! * (a) **a small kick**: the steady state with the bit speed kicked by κΩ (κ = 1 % by
//!   default, [`NonlinearOptions::kick`]) — or, at a linearly unstable point whose growth a
//!   segment can see, the steady state displaced along its growing mode by that relative
//!   size ([`kick`]), so that the departure test does not wait for the other modes'
//!   transient;
//! * (b) **a large disturbance**: the end state of the attractor the neighbouring point of
//!   the same speed at the next higher WOB ended on, if that was not steady (a warm start
//!   from a neighbour's attractor, [`Start::From`]) — or, if its large run was not
//!   identified, that run's end state when it was still off steady — else the bit brought
//!   to rest and held ([`Start::StuckBit`]). The points of a speed are run from the highest WOB down, so a
//!   stick-slip cycle of the unstable region is followed down into the linearly stable one
//!   for as long as it exists: that is where bistability lives (a subcritical onset).
//!
//! Each run stops once its attractor is identified (steady state, or a recurrent motion),
//! with the point's linear verdict given to the test (a small decaying deviation of a
//! linearly stable point converges to it; a linearly unstable steady state is never an
//! attractor), or at [`NonlinearOptions::max_time`] unidentified.
//!
//! # Classes
//!
//! * **stable**: linearly stable, and both runs end steady;
//! * **bistable**: linearly stable, run (a) ends steady and run (b) on another attractor
//!   (two starts, two attractors: both runs are kept in the output). The other attractor
//!   must stick or leave the rock, or the run must have lasted at least one linear
//!   e-folding time (|σ| t ≥ 1, σ the growth rate of the rightmost root): at a point
//!   so close to the boundary that a small oscillation barely decays over the run
//!   (|σ| t < 1), a slow decay and a limit cycle cannot be told apart, and the point is
//!   undecided;
//! * **unstable**: linearly unstable, and run (a) leaves the steady state (it departs, or
//!   ends on another attractor);
//! * **undecided**: any other outcome — a run not identified within the longest time (a
//!   slow growth or decay near the boundary), or a simulation that contradicts the linear
//!   verdict (a small kick of a stable point that does not decay: the kick left the basin).

pub mod kick;
mod map;
mod sweep;

pub use map::{map_speed, MapNode};
pub use sweep::{sweep, Direction, SweepAxis, SweepPoint, SweepResult};

use crate::model::{DrillingModel, Mechanism};
use crate::sim::{simulate, AttractorKind, AttractorTest, Regime, SimError, SimOptions, Start};
use std::sync::Arc;

/// Options of the nonlinear maps and sweeps.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearOptions {
    /// The simulation options of every run (its `duration`, `start` and `stop` are set
    /// here: use [`NonlinearOptions::max_time`] and [`NonlinearOptions::test`]).
    pub sim: SimOptions,
    /// The attractor test (its `linearly_stable` is set per point).
    pub test: AttractorTest,
    /// The longest run \[s\] (default 200 s).
    pub max_time: f64,
    /// κ: the small kick as a fraction of Ω (default 0.01).
    pub kick: f64,
}

impl NonlinearOptions {
    /// The defaults with the longest run `max_time` \[s\], the kick fraction `kick` and
    /// `points_per_period` steps per shortest period.
    pub fn with(max_time: f64, kick: f64, points_per_period: f64) -> Self {
        let mut o = Self {
            max_time,
            kick,
            ..Self::default()
        };
        o.sim.points_per_period = points_per_period;
        o
    }

    /// The same options for a run followed to its attractor: no stop on departing (the
    /// large disturbance of a map, every run of a sweep).
    pub fn following(&self) -> Self {
        let mut o = self.clone();
        o.test.stop_departing = false;
        o
    }
}

/// The steps per shortest period of the maps' and sweeps' runs (half the simulation's
/// default): their classes are the same as at 80 and 160 on a 4×64 map of the default set,
/// and their statistics agree with 160's to about 1 % (`tests/nonlinear.rs`,
/// docs/model.md#the-integrator-and-its-step).
pub const POINTS_PER_PERIOD: f64 = 40.0;

impl Default for NonlinearOptions {
    fn default() -> Self {
        Self {
            sim: SimOptions {
                output_rows: 1,
                points_per_period: POINTS_PER_PERIOD,
                ..SimOptions::default()
            },
            test: AttractorTest::default(),
            max_time: 200.0,
            kick: 0.01,
        }
    }
}

/// How a run started.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum StartKind {
    /// The steady state with a small kick of the bit speed κΩ (`simulate --perturb`).
    Kick,
    /// At a linearly unstable point whose growth a segment can see: the steady state
    /// displaced along its growing mode by the relative size κ ([`kick`]).
    GrowingMode,
    /// The bit brought to rest and held.
    StuckBit,
    /// The end state of the neighbouring point's attractor (or, in a sweep, of the
    /// previous point).
    Neighbour,
}

/// Which of the two runs of a map point.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum MapRun {
    /// Run (a), the small kick.
    Kick,
    /// Run (b), the large disturbance.
    Large,
}

impl MapRun {
    /// `kick` or `large`.
    pub fn as_str(self) -> &'static str {
        match self {
            MapRun::Kick => "kick",
            MapRun::Large => "large",
        }
    }
}

/// The run whose end state a run started from ([`StartKind::Neighbour`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartSource {
    /// Ω of that run [rad/s].
    pub rotary_speed: f64,
    /// W0 of that run \[N\].
    pub wob: f64,
    /// Which run of that map point (None in a sweep: its one run).
    pub run: Option<MapRun>,
}

/// What one run ended on.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it started.
    pub start: StartKind,
    /// The bit-speed kick of a [`StartKind::Kick`] start [rad/s] (κΩ).
    pub kick: Option<f64>,
    /// The run a [`StartKind::Neighbour`] start continued from.
    pub from: Option<StartSource>,
    /// The attractor identified (None: not within the longest time).
    pub attractor: Option<AttractorKind>,
    /// The simulated time \[s\].
    pub time: f64,
    /// The statistics of the last segment (the attractor's, when identified).
    pub summary: crate::sim::Summary,
    /// The end state (to continue from).
    pub end: Arc<crate::sim::EndState>,
}

impl Outcome {
    /// Identified as steady.
    pub fn steady(&self) -> bool {
        self.attractor == Some(AttractorKind::Steady)
    }

    /// Identified as a motion away from the steady state: recurrent, or bounded and
    /// irregular.
    pub fn other(&self) -> bool {
        matches!(
            self.attractor,
            Some(AttractorKind::Recurrent | AttractorKind::Irregular)
        )
    }
}

/// The class of an operating point (module documentation).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Class {
    /// One attractor, the steady state.
    Stable,
    /// Linearly stable, and another attractor exists.
    Bistable,
    /// Linearly unstable: the small kick ends on another attractor.
    Unstable,
    /// Not identified, or the simulation contradicts the linear verdict.
    Undecided,
}

impl Class {
    /// The class of a point of linear verdict `linear` whose small-kick run ended `small`
    /// and large-disturbance run `large` (module documentation).
    pub fn of(linear: &Linear, small: &Outcome, large: &Outcome) -> Self {
        let rough = matches!(
            large.summary.regime,
            Regime::StickSlip | Regime::BitBounce | Regime::StickSlipAndBitBounce
        );
        let told_apart = rough || linear.growth_rate.abs() * large.time >= 1.0;
        match (
            linear.stable,
            small.steady(),
            small.other(),
            large.steady(),
            large.other(),
        ) {
            (true, true, _, true, _) => Class::Stable,
            (true, true, _, _, true) if told_apart => Class::Bistable,
            (false, false, _, _, _) if small.attractor.is_some() => Class::Unstable,
            _ => Class::Undecided,
        }
    }
}

/// The linear verdict of a point, as the maps keep it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    /// Locally stable.
    pub stable: bool,
    /// Growth rate of the rightmost root \[1/s\].
    pub growth_rate: f64,
    /// The loop the rightmost root comes from (unstable points).
    pub mechanism: Option<Mechanism>,
    /// λ, the rightmost root of the modal model (the simulated one) \[1/s\].
    pub root: faer::c64,
}

/// One run at (Ω, W0) from `start`, stopped by the test with the linear verdict.
fn run(
    model: &DrillingModel,
    (rotary_speed, wob): (f64, f64),
    linear: &Linear,
    start: (StartKind, Start),
    from: Option<StartSource>,
    options: &NonlinearOptions,
) -> Result<Outcome, SimError> {
    let mut sim = options.sim.clone();
    sim.duration = options.max_time;
    sim.perturbation.bit_speed = options.kick * rotary_speed;
    sim.perturbation.bit_axial_velocity = 0.0;
    let (kind, start) = match start {
        (StartKind::Kick, _) if mode_kick(model, linear, &options.test) => {
            kick::along_mode(model, (rotary_speed, wob), linear.root, options.kick)
                .map_or((StartKind::Kick, Start::Kick), |end| {
                    (StartKind::GrowingMode, Start::From(Arc::new(end)))
                })
        }
        start => start,
    };
    sim.start = start;
    // a smooth cycle of a stable point is told from a slow decay after one e-folding
    // time; if that is beyond the longest run, the point will be undecided either way
    let decay_time = 1.0 / linear.growth_rate.abs();
    sim.stop = Some(AttractorTest {
        linearly_stable: Some(linear.stable),
        decay_time: if linear.stable && decay_time <= options.max_time {
            decay_time
        } else {
            0.0
        },
        ..options.test
    });
    let r = simulate(model, rotary_speed, wob, &sim)?;
    Ok(Outcome {
        start: kind,
        kick: (kind == StartKind::Kick).then_some(sim.perturbation.bit_speed),
        from: (kind == StartKind::Neighbour).then_some(from).flatten(),
        attractor: r.attractor,
        time: r.time,
        summary: r.summary,
        end: Arc::new(r.end),
    })
}

/// The small kick of a linearly unstable point is along its growing mode where the mode
/// grows visibly over a shortest segment L: e^{σL} − 1 ≥ 2ε_t ([`kick`]).
fn mode_kick(model: &DrillingModel, linear: &Linear, test: &AttractorTest) -> bool {
    let growth = (linear.growth_rate * test.segment_length(&model.structure)).exp_m1();
    !linear.stable && growth >= 2.0 * test.trend_threshold()
}

/// The linear verdict at (Ω, W0).
fn linear(model: &DrillingModel, rotary_speed: f64, wob: f64) -> Result<Linear, SimError> {
    let v = model.stability(rotary_speed, wob)?;
    Ok(Linear {
        stable: v.stable,
        growth_rate: v.growth_rate,
        mechanism: v.mechanism,
        root: v.rightmost_root,
    })
}
