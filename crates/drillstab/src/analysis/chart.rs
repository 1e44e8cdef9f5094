//! Stability charts in the (rotary speed, WOB) plane, traced adaptively (docs/model.md#w0_max-and-the-threshold-speed).
//!
//! A coarse grid of nodes is evaluated first; every cell whose corners disagree on
//! stability is split in four, together with its eight neighbours (so a piece of boundary
//! that enters and leaves a cell between two same-signed corners is still caught when it
//! shows in any neighbour), down to the finest level. Nodes live on the finest index grid,
//! so a node shared by cells of different levels is computed once. The boundary is the
//! zero contour of the growth rate on the finest refined cells (marching squares with
//! linear interpolation), joined into polylines.
//!
//! The evaluator is a closure, so the tracer is independent of the drilling model and can
//! be tested on functions with a known zero contour.

use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};

/// The class of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum NodeClass {
    /// Stable steady drilling.
    Stable,
    /// Unstable by bit bounce (the critical root comes from the axial loop).
    UnstableAxial,
    /// Unstable by stick-slip (the critical root comes from the friction loop).
    UnstableTorsional,
    /// W0 at or below the wearflat load: the bit does not cut.
    NoDrilling,
}

impl NodeClass {
    /// The kebab-case name used in tables and records (e.g. `no-drilling`).
    pub fn as_str(self) -> &'static str {
        match self {
            NodeClass::Stable => "stable",
            NodeClass::UnstableAxial => "unstable-axial",
            NodeClass::UnstableTorsional => "unstable-torsional",
            NodeClass::NoDrilling => "no-drilling",
        }
    }

    /// Unstable by either mechanism (axial or torsional).
    pub fn is_unstable(self) -> bool {
        matches!(
            self,
            NodeClass::UnstableAxial | NodeClass::UnstableTorsional
        )
    }
}

/// What the evaluator returns for one (speed, wob).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeValue {
    /// σ* [1/s]; NaN for no drilling
    pub growth_rate: f64,
    /// [rad/s]
    pub frequency: f64,
    /// The class of the node.
    pub class: NodeClass,
}

/// One evaluated node of the chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartNode {
    /// Index on the finest grid, 0..=cells_per_axis
    pub i: u32,
    /// Index on the finest grid in WOB, 0..=cells_per_axis
    pub j: u32,
    /// [rad/s]
    pub speed: f64,
    /// \[N\]
    pub wob: f64,
    /// The verdict at the node.
    pub value: NodeValue,
}

/// The chart's extent and resolution. Both axes are linear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartSpec {
    /// [rad/s], min < max
    pub speed: (f64, f64),
    /// \[N\], min < max
    pub wob: (f64, f64),
    /// Cells per axis of the coarse grid (≥ 2).
    pub coarse_cells: u32,
    /// Halvings of the coarse cells: the finest grid has coarse_cells·2^levels cells per axis.
    pub levels: u32,
}

impl ChartSpec {
    /// Cells per axis at the finest level.
    pub fn finest_cells(&self) -> u32 {
        self.coarse_cells << self.levels
    }

    /// Ω [rad/s] at speed index `i` of the finest grid.
    pub fn speed_at(&self, i: u32) -> f64 {
        let t = i as f64 / self.finest_cells() as f64;
        self.speed.0 + t * (self.speed.1 - self.speed.0)
    }

    /// W0 \[N\] at WOB index `j` of the finest grid.
    pub fn wob_at(&self, j: u32) -> f64 {
        let t = j as f64 / self.finest_cells() as f64;
        self.wob.0 + t * (self.wob.1 - self.wob.0)
    }

    /// The node belongs to this chart: its indices on the finest grid and its speed and
    /// WOB exactly those of the grid point (a row read back from another chart fails).
    pub fn holds(&self, n: &ChartNode) -> bool {
        let fine = self.finest_cells();
        n.i <= fine
            && n.j <= fine
            && n.speed == self.speed_at(n.i)
            && (n.wob - self.wob_at(n.j)).abs() <= 1e-12 * self.wob_at(n.j).abs().max(1.0)
    }
}

/// Nodes evaluated between two calls of `on_batch` at most (with [`trace_chart`]): an
/// interruption loses at most this many.
pub const BATCH_NODES: usize = 16;

/// A leaf cell of the refinement with the class of most of its drilling corners, for
/// shading (a cell that straddles the wearflat load is shaded by its drilling part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeafCell {
    /// Speed range (from, to) of the cell [rad/s].
    pub speed: (f64, f64),
    /// WOB range (from, to) of the cell \[N\].
    pub wob: (f64, f64),
    /// The class that shades the cell.
    pub class: NodeClass,
}

/// The traced chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// The spec the chart was traced with.
    pub spec: ChartSpec,
    /// Every evaluated node, in (i, j) order.
    pub nodes: Vec<ChartNode>,
    /// Polylines of the stability boundary in (speed [rad/s], wob \[N\]).
    pub boundary: Vec<Vec<(f64, f64)>>,
    /// The leaf cells of the refinement, for shading.
    pub leaves: Vec<LeafCell>,
    /// Nodes evaluated in this run (not taken from `known`).
    pub evaluations: usize,
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Cell {
    i: u32,
    j: u32,
    size: u32,
}

impl Cell {
    fn corners(&self) -> [(u32, u32); 4] {
        let (i, j, s) = (self.i, self.j, self.size);
        [(i, j), (i + s, j), (i + s, j + s), (i, j + s)]
    }

    fn children(&self) -> [Cell; 4] {
        let h = self.size / 2;
        [
            Cell {
                i: self.i,
                j: self.j,
                size: h,
            },
            Cell {
                i: self.i + h,
                j: self.j,
                size: h,
            },
            Cell {
                i: self.i,
                j: self.j + h,
                size: h,
            },
            Cell {
                i: self.i + h,
                j: self.j + h,
                size: h,
            },
        ]
    }
}

fn side(v: &NodeValue) -> Option<bool> {
    match v.class {
        NodeClass::NoDrilling => None,
        c => Some(c.is_unstable()),
    }
}

/// Traces the chart. `known` holds nodes from an earlier run (resume), which are not
/// evaluated again; `on_batch` receives each batch of newly evaluated nodes, in (i, j)
/// order, as soon as it is complete (write them out there). The result does not depend on
/// the number of threads.
pub fn trace_chart<E, F>(
    spec: &ChartSpec,
    known: &BTreeMap<(u32, u32), NodeValue>,
    evaluate: F,
    mut on_batch: impl FnMut(&[ChartNode]) -> Result<(), E>,
) -> Result<Chart, E>
where
    F: Fn(f64, f64) -> Result<NodeValue, E> + Sync,
    E: Send,
{
    let mut values: BTreeMap<(u32, u32), NodeValue> = known.clone();
    let mut evaluations = 0usize;
    let fine = spec.finest_cells();
    let coarse_size = 1u32 << spec.levels;

    let mut evaluate_missing = |wanted: BTreeSet<(u32, u32)>,
                                values: &mut BTreeMap<(u32, u32), NodeValue>|
     -> Result<(), E> {
        let todo: Vec<(u32, u32)> = wanted
            .into_iter()
            .filter(|k| !values.contains_key(k))
            .collect();
        // in batches, so rows reach `on_batch` as they are computed; a failed node still
        // lets the others of its batch through first
        let batch_size = BATCH_NODES.max(rayon::current_num_threads());
        for chunk in todo.chunks(batch_size) {
            let results: Vec<Result<ChartNode, E>> = chunk
                .par_iter()
                .map(|&(i, j)| {
                    let (speed, wob) = (spec.speed_at(i), spec.wob_at(j));
                    evaluate(speed, wob).map(|value| ChartNode {
                        i,
                        j,
                        speed,
                        wob,
                        value,
                    })
                })
                .collect();
            let mut batch = Vec::with_capacity(results.len());
            let mut failure = None;
            for r in results {
                match r {
                    Ok(n) => batch.push(n),
                    Err(e) => failure = failure.or(Some(e)),
                }
            }
            evaluations += batch.len();
            for n in &batch {
                values.insert((n.i, n.j), n.value);
            }
            on_batch(&batch)?;
            if let Some(e) = failure {
                return Err(e);
            }
        }
        Ok(())
    };

    let mut cells: Vec<Cell> = Vec::new();
    for ci in 0..spec.coarse_cells {
        for cj in 0..spec.coarse_cells {
            cells.push(Cell {
                i: ci * coarse_size,
                j: cj * coarse_size,
                size: coarse_size,
            });
        }
    }
    let wanted: BTreeSet<(u32, u32)> = cells.iter().flat_map(|c| c.corners()).collect();
    evaluate_missing(wanted, &mut values)?;

    let mut leaves: Vec<Cell> = Vec::new();
    let mut finest: Vec<Cell> = Vec::new();
    for level in 0..=spec.levels {
        let mixed: BTreeSet<Cell> = cells
            .iter()
            .copied()
            .filter(|c| {
                let sides: BTreeSet<bool> = c
                    .corners()
                    .iter()
                    .filter_map(|k| side(&values[k]))
                    .collect();
                sides.len() > 1
            })
            .collect();
        if level == spec.levels {
            finest = cells.clone();
            break;
        }
        // mixed cells and their 8 neighbours of the same size
        let size = cells.first().map_or(1, |c| c.size);
        let mut refine: BTreeSet<Cell> = BTreeSet::new();
        for c in &mixed {
            for di in -1i64..=1 {
                for dj in -1i64..=1 {
                    let (ni, nj) = (c.i as i64 + di * size as i64, c.j as i64 + dj * size as i64);
                    if ni >= 0
                        && nj >= 0
                        && ni + size as i64 <= fine as i64
                        && nj + size as i64 <= fine as i64
                    {
                        refine.insert(Cell {
                            i: ni as u32,
                            j: nj as u32,
                            size,
                        });
                    }
                }
            }
        }
        for c in &cells {
            if !refine.contains(c) {
                leaves.push(*c);
            }
        }
        let children: Vec<Cell> = refine.iter().flat_map(|c| c.children()).collect();
        let wanted: BTreeSet<(u32, u32)> = children.iter().flat_map(|c| c.corners()).collect();
        evaluate_missing(wanted, &mut values)?;
        cells = children;
    }
    leaves.extend(finest.iter().copied());

    let boundary = marching_squares(spec, &finest, &values);
    let leaves = leaves
        .iter()
        .map(|c| {
            let [a, b, d, e] = c.corners();
            LeafCell {
                speed: (spec.speed_at(c.i), spec.speed_at(c.i + c.size)),
                wob: (spec.wob_at(c.j), spec.wob_at(c.j + c.size)),
                class: majority([
                    values[&a].class,
                    values[&b].class,
                    values[&d].class,
                    values[&e].class,
                ]),
            }
        })
        .collect();
    let nodes = values
        .iter()
        .map(|(&(i, j), v)| ChartNode {
            i,
            j,
            speed: spec.speed_at(i),
            wob: spec.wob_at(j),
            value: *v,
        })
        .collect();
    Ok(Chart {
        spec: *spec,
        nodes,
        boundary,
        leaves,
        evaluations,
    })
}

/// The class of a leaf from its corners: the most frequent drilling class (ties: unstable
/// before stable); "no drilling" only when no corner drills.
fn majority(classes: [NodeClass; 4]) -> NodeClass {
    let mut counts: BTreeMap<NodeClass, usize> = BTreeMap::new();
    for c in classes {
        if c != NodeClass::NoDrilling {
            *counts.entry(c).or_default() += 1;
        }
    }
    let order = [
        NodeClass::UnstableTorsional,
        NodeClass::UnstableAxial,
        NodeClass::Stable,
    ];
    let best = counts.values().copied().max().unwrap_or(0);
    order
        .into_iter()
        .find(|c| best > 0 && counts.get(c).copied() == Some(best))
        .unwrap_or(NodeClass::NoDrilling)
}

/// A point where the zero contour crosses a grid edge, identified by the edge so that
/// neighbouring cells share it exactly.
type EdgeKey = ((u32, u32), (u32, u32));

fn marching_squares(
    spec: &ChartSpec,
    cells: &[Cell],
    values: &BTreeMap<(u32, u32), NodeValue>,
) -> Vec<Vec<(f64, f64)>> {
    // signed indicator: growth rate where drilling, otherwise skip the cell
    let crossing = |a: (u32, u32), b: (u32, u32)| -> Option<(EdgeKey, (f64, f64))> {
        let (va, vb) = (values[&a], values[&b]);
        let (sa, sb) = (side(&va)?, side(&vb)?);
        if sa == sb {
            return None;
        }
        let (ga, gb) = (va.growth_rate, vb.growth_rate);
        let t = if ga.is_finite() && gb.is_finite() && ga != gb {
            (ga / (ga - gb)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let x = a.0 as f64 + t * (b.0 as f64 - a.0 as f64);
        let y = a.1 as f64 + t * (b.1 as f64 - a.1 as f64);
        let key = if a < b { (a, b) } else { (b, a) };
        Some((key, (x, y)))
    };
    let mut segments: Vec<(EdgeKey, EdgeKey)> = Vec::new();
    let mut points: BTreeMap<EdgeKey, (f64, f64)> = BTreeMap::new();
    for c in cells {
        let k = c.corners();
        let edges = [(k[0], k[1]), (k[1], k[2]), (k[2], k[3]), (k[3], k[0])];
        let hits: Vec<(EdgeKey, (f64, f64))> =
            edges.iter().filter_map(|&(a, b)| crossing(a, b)).collect();
        for (key, p) in &hits {
            points.insert(*key, *p);
        }
        match hits.len() {
            2 => segments.push((hits[0].0, hits[1].0)),
            4 => {
                // saddle: decide by the mean growth rate at the centre
                let mean: f64 = k.iter().map(|n| values[n].growth_rate).sum::<f64>() / 4.0;
                let first_unstable = side(&values[&k[0]]).unwrap_or(false);
                if (mean > 0.0) == first_unstable {
                    segments.push((hits[0].0, hits[1].0));
                    segments.push((hits[2].0, hits[3].0));
                } else {
                    segments.push((hits[0].0, hits[3].0));
                    segments.push((hits[1].0, hits[2].0));
                }
            }
            _ => {}
        }
    }
    // join segments sharing an edge point into polylines
    let mut adjacency: BTreeMap<EdgeKey, Vec<usize>> = BTreeMap::new();
    for (s, (a, b)) in segments.iter().enumerate() {
        adjacency.entry(*a).or_default().push(s);
        adjacency.entry(*b).or_default().push(s);
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    // start at ends (points with one segment) first, then close the loops
    let mut starts: Vec<EdgeKey> = adjacency
        .iter()
        .filter(|(_, v)| v.len() == 1)
        .map(|(k, _)| *k)
        .collect();
    starts.extend(adjacency.keys().copied());
    for start in starts {
        let mut line = vec![start];
        let mut at = start;
        while let Some(&s) = adjacency[&at].iter().find(|&&s| !used[s]) {
            used[s] = true;
            let (a, b) = segments[s];
            at = if a == at { b } else { a };
            line.push(at);
        }
        if line.len() > 1 {
            let to_physical = |key: &EdgeKey| {
                let (x, y) = points[key];
                let f = spec.finest_cells() as f64;
                (
                    spec.speed.0 + x / f * (spec.speed.1 - spec.speed.0),
                    spec.wob.0 + y / f * (spec.wob.1 - spec.wob.0),
                )
            };
            lines.push(line.iter().map(to_physical).collect());
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(cx: f64, cy: f64, r: f64) -> impl Fn(f64, f64) -> Result<NodeValue, ()> + Sync {
        move |x, y| {
            let g = r * r - (x - cx).powi(2) - (y - cy).powi(2);
            Ok(NodeValue {
                growth_rate: g,
                frequency: 1.0,
                class: if g > 0.0 {
                    NodeClass::UnstableAxial
                } else {
                    NodeClass::Stable
                },
            })
        }
    }

    fn spec() -> ChartSpec {
        ChartSpec {
            speed: (0.0, 1.0),
            wob: (0.0, 1.0),
            coarse_cells: 8,
            levels: 4,
        }
    }

    #[test]
    fn boundary_of_a_circle_is_within_the_finest_resolution() {
        let chart = trace_chart(&spec(), &BTreeMap::new(), circle(0.45, 0.55, 0.3), |_| {
            Ok::<(), ()>(())
        })
        .unwrap();
        assert_eq!(chart.boundary.len(), 1, "one closed curve");
        let line = &chart.boundary[0];
        assert!(line.len() > 100);
        assert_eq!(line.first(), line.last(), "closed");
        let h = 1.0 / spec().finest_cells() as f64;
        for &(x, y) in line {
            let d = ((x - 0.45).powi(2) + (y - 0.55).powi(2)).sqrt() - 0.3;
            // linear interpolation of a quadratic: error well below one finest cell
            assert!(d.abs() < 0.1 * h, "point ({x}, {y}) is {d} off the circle");
        }
        // far fewer evaluations than the brute-force 129² grid
        let brute = (spec().finest_cells() + 1).pow(2) as usize;
        assert!(
            chart.evaluations < brute / 4,
            "{} of {brute}",
            chart.evaluations
        );
    }

    #[test]
    fn a_narrow_tongue_into_a_coarse_cell_with_stable_corners_is_traced() {
        // unstable below y = 0.3 + 0.1·exp(−((x − 0.5625)/0.02)²): the tongue reaches
        // y = 0.4 inside the coarse row [0.375, 0.5] whose corners all lie outside it; only
        // the neighbour rule sends the refinement there
        let f = |x: f64, y: f64| {
            let top = 0.3 + 0.1 * (-((x - 0.5625) / 0.02f64).powi(2)).exp();
            let g = top - y;
            Ok::<NodeValue, ()>(NodeValue {
                growth_rate: g,
                frequency: 1.0,
                class: if g > 0.0 {
                    NodeClass::UnstableTorsional
                } else {
                    NodeClass::Stable
                },
            })
        };
        let chart = trace_chart(&spec(), &BTreeMap::new(), f, |_| Ok::<(), ()>(())).unwrap();
        let highest = chart
            .boundary
            .iter()
            .flatten()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(highest > 0.39, "tongue traced only up to y = {highest}");
    }

    #[test]
    fn resume_recomputes_nothing_and_gives_the_same_chart() {
        let f = circle(0.3, 0.7, 0.25);
        let mut written: Vec<ChartNode> = Vec::new();
        let full = trace_chart(&spec(), &BTreeMap::new(), &f, |b| {
            written.extend_from_slice(b);
            Ok::<(), ()>(())
        })
        .unwrap();
        assert_eq!(written.len(), full.evaluations);
        // an interrupted run that wrote only the first half
        let known: BTreeMap<(u32, u32), NodeValue> = written[..written.len() / 2]
            .iter()
            .map(|n| ((n.i, n.j), n.value))
            .collect();
        let resumed = trace_chart(&spec(), &known, &f, |_| Ok::<(), ()>(())).unwrap();
        assert_eq!(resumed.evaluations, full.evaluations - known.len());
        assert_eq!(resumed.boundary, full.boundary);
        assert_eq!(resumed.nodes, full.nodes);
    }

    #[test]
    fn thread_count_does_not_change_the_chart() {
        let f = circle(0.5, 0.5, 0.33);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    trace_chart(&spec(), &BTreeMap::new(), &f, |_| Ok::<(), ()>(())).unwrap()
                })
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.nodes, b.nodes);
        assert_eq!(a.boundary, b.boundary);
    }
}
