//! The case file of a linear DDE: what `drillstab dde` reads and `drillstab linearize`
//! writes (JSON, row-major matrices, SI time).
//!
//! ```text
//! x'(t) = A x(t) + Σ_j B_j x(t − τ_j)          ("B": full delay matrices), or
//! x'(t) = A x(t) + Σ_j b_j F_j x(t − τ_j)      ("b" and "F": factors, b_j n×m_j, F_j m_j×n)
//! ```
//!
//! A full B_j of numerical rank below n is factored by the engine
//! ([`super::LinearDde::with_delay_matrices`]); the factors may also be given directly.

use super::{DdeError, DelayTerm, LinearDde};
use faer::Mat;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A linear DDE with full delay matrices ("B") or factored ones ("b" and "F").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DdeCase {
    /// Free text naming the case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A, n×n, as a list of rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// One n×n delay matrix B_j per delay, each a list of rows. Empty (or absent) when the
    /// delay terms are given as factors "b" and "F".
    #[serde(rename = "B", default, skip_serializing_if = "Vec::is_empty")]
    pub b: Vec<Vec<Vec<f64>>>,
    /// Instead of "B": the input matrix b_j (n×m_j, list of rows) of each delay term.
    #[serde(rename = "b", default, skip_serializing_if = "Option::is_none")]
    pub b_factors: Option<Vec<Vec<Vec<f64>>>>,
    /// Instead of "B": the output matrix F_j (m_j×n, list of rows) of each delay term,
    /// so that B_j = b_j F_j.
    #[serde(rename = "F", default, skip_serializing_if = "Option::is_none")]
    pub f_factors: Option<Vec<Vec<Vec<f64>>>>,
    /// The delays τ_j \[s\], one per B_j (or per pair b_j, F_j).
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

/// What is wrong with a case file, before the engine sees it.
// the variants and their fields are described by their #[error] messages
#[allow(missing_docs)]
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CaseError {
    #[error("{what}: row {row} has {len} entries, row 0 has {first}; a matrix needs rows of equal length")]
    Ragged {
        what: String,
        row: usize,
        len: usize,
        first: usize,
    },
    #[error("{0}")]
    Layout(String),
    #[error(transparent)]
    Dde(#[from] DdeError),
}

fn matrix(what: &str, rows: &[Vec<f64>]) -> Result<Mat<f64>, CaseError> {
    let ncols = rows.first().map_or(0, Vec::len);
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != ncols) {
        return Err(CaseError::Ragged {
            what: what.to_string(),
            row: i,
            len: r.len(),
            first: ncols,
        });
    }
    Ok(Mat::from_fn(rows.len(), ncols, |i, j| rows[i][j]))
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
            b_factors: None,
            f_factors: None,
            tau: dde.terms().iter().map(|t| t.tau).collect(),
            exclude_trivial,
        }
    }

    /// The DDE of the case: full matrices through [`LinearDde::with_delay_matrices`] (rank
    /// detection), factors as given.
    pub fn to_dde(&self) -> Result<LinearDde, CaseError> {
        let a = matrix("A", &self.a)?;
        match (&self.b_factors, &self.f_factors) {
            (None, None) => {
                if self.b.len() != self.tau.len() {
                    return Err(CaseError::Layout(format!(
                        "{} matrices B but {} delays tau; give one tau per B",
                        self.b.len(),
                        self.tau.len()
                    )));
                }
                let b = self
                    .b
                    .iter()
                    .enumerate()
                    .map(|(j, m)| matrix(&format!("B[{j}]"), m))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(LinearDde::with_delay_matrices(a, b, self.tau.clone())?)
            }
            (Some(bf), Some(ff)) => {
                if !self.b.is_empty() {
                    return Err(CaseError::Layout(
                        "both \"B\" and the factors \"b\", \"F\" are given; give one of them"
                            .to_string(),
                    ));
                }
                if bf.len() != self.tau.len() || ff.len() != self.tau.len() {
                    return Err(CaseError::Layout(format!(
                        "{} matrices b, {} matrices F but {} delays tau; give one b, one F \
                         and one tau per delay term",
                        bf.len(),
                        ff.len(),
                        self.tau.len()
                    )));
                }
                let terms = (0..self.tau.len())
                    .map(|j| {
                        Ok(DelayTerm {
                            tau: self.tau[j],
                            b: matrix(&format!("b[{j}]"), &bf[j])?,
                            f: matrix(&format!("F[{j}]"), &ff[j])?,
                        })
                    })
                    .collect::<Result<Vec<_>, CaseError>>()?;
                Ok(LinearDde::new(a, terms)?)
            }
            _ => Err(CaseError::Layout(
                "the factors \"b\" and \"F\" come together; give both (or \"B\" alone)".to_string(),
            )),
        }
    }
}
