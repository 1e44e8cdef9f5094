//! The case file of a linear DDE: what `drillstab dde` reads and `drillstab linearize`
//! writes (JSON, row-major matrices, SI time).
//!
//! ```text
//! x'(t) = A x(t) + Σ_j B_j x(t − τ_j)
//! ```

use super::LinearDde;
use faer::Mat;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A linear DDE with full delay matrices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DdeCase {
    /// Free text naming the case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A, n×n, as a list of rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// One n×n delay matrix B_j per delay, each a list of rows.
    #[serde(rename = "B")]
    pub b: Vec<Vec<Vec<f64>>>,
    /// The delays τ_j \[s\], one per B_j.
    pub tau: Vec<f64>,
    /// The equation has a known characteristic root λ = 0 (multiplier μ = 1), removed
    /// before stability is judged (as for the hook model's rigid-body mode).
    #[serde(default)]
    pub exclude_trivial: bool,
}

fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

impl DdeCase {
    /// The case of `dde` (delay terms expanded to full matrices).
    pub fn of(dde: &LinearDde, name: Option<String>, exclude_trivial: bool) -> Self {
        DdeCase {
            name,
            a: rows(dde.a()),
            b: (0..dde.terms().len())
                .map(|j| rows(&dde.delay_matrix(j)))
                .collect(),
            tau: dde.terms().iter().map(|t| t.tau).collect(),
            exclude_trivial,
        }
    }
}
