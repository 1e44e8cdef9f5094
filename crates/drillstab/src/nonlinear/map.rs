//! The map: every operating point of a (speed, WOB) grid from two starts (module
//! documentation of [`crate::nonlinear`]).
//!
//! A speed is one unit of work: its points are run in descending WOB, each large
//! disturbance warm-started from the previous point's attractor, so the points of one
//! speed depend on each other and the speeds do not — the callers run them in parallel
//! ([`crate::report::records::MapResult::column`] per speed: the CLI's `map`, its shards,
//! Python and the paper), and the map is the same whatever the thread count or the order
//! in which the speeds are computed.

use super::{
    linear, run, Class, Linear, MapRun, NonlinearOptions, Outcome, StartKind, StartSource,
};
use crate::model::DrillingModel;
use crate::sim::{Regime, SimError, Start};

/// One point of the map.
#[derive(Debug, Clone)]
pub struct MapNode {
    /// Ω [rad/s].
    pub rotary_speed: f64,
    /// W0 \[N\].
    pub wob: f64,
    /// The linear verdict.
    pub linear: Linear,
    /// Run (a): the small kick.
    pub small: Outcome,
    /// Run (b): the large disturbance.
    pub large: Outcome,
    /// The class.
    pub class: Class,
}

/// The points of one speed Ω at `wobs` (ascending), computed from the highest WOB down
/// (module documentation of [`crate::nonlinear`]); returned in the order of `wobs`.
pub fn map_speed(
    model: &DrillingModel,
    rotary_speed: f64,
    wobs: &[f64],
    options: &NonlinearOptions,
) -> Result<Vec<MapNode>, SimError> {
    let mut nodes: Vec<MapNode> = Vec::with_capacity(wobs.len());
    // the large disturbance is followed to its attractor
    let follow = options.following();
    for &wob in wobs.iter().rev() {
        let lin = linear(model, rotary_speed, wob)?;
        let at = (rotary_speed, wob);
        let small = run(
            model,
            at,
            &lin,
            (StartKind::Kick, Start::Kick),
            None,
            options,
        )?;
        let (large_start, from) = match nodes.last().and_then(neighbour_attractor) {
            Some((end, from)) => ((StartKind::Neighbour, Start::From(end)), Some(from)),
            None => ((StartKind::StuckBit, Start::StuckBit), None),
        };
        let large = run(model, at, &lin, large_start, from, &follow)?;
        nodes.push(MapNode {
            rotary_speed,
            wob,
            class: Class::of(&lin, &small, &large),
            linear: lin,
            small,
            large,
        });
    }
    nodes.reverse();
    Ok(nodes)
}

/// The end state of the point's attractor away from steady (the large run's, else the
/// small run's), if it found one; else that of its large run if it was still off steady
/// when it stopped unidentified (a slow cycle near the boundary: following it keeps the
/// chain of warm starts unbroken, so that one undecided point does not restart every
/// point below it from a stuck bit).
/// Returned with the run it is the end of.
fn neighbour_attractor(
    node: &MapNode,
) -> Option<(std::sync::Arc<crate::sim::EndState>, StartSource)> {
    let off_steady = |o: &Outcome| o.attractor.is_none() && o.summary.regime != Regime::Steady;
    [(&node.large, MapRun::Large), (&node.small, MapRun::Kick)]
        .into_iter()
        .find(|(o, _)| o.other())
        .or_else(|| off_steady(&node.large).then_some((&node.large, MapRun::Large)))
        .map(|(o, run)| {
            let from = StartSource {
                rotary_speed: node.rotary_speed,
                wob: node.wob,
                run: Some(run),
            };
            (o.end.clone(), from)
        })
}
