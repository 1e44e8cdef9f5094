//! The memory budget: every size that follows from the input (map dimension, history
//! length, number of nodes) is estimated in bytes before anything is allocated and compared
//! with one process-wide limit, so a request that cannot fit is refused at once instead of
//! exhausting the machine.
//!
//! The estimates are in `f64` (a size derived from input can exceed `usize`), and a
//! conversion to `usize` happens only after the check.

use std::sync::atomic::{AtomicU64, Ordering};

/// The default budget: 2 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 2 << 30;

static MAX_MEMORY: AtomicU64 = AtomicU64::new(DEFAULT_MAX_MEMORY);

/// Sets the process-wide budget in bytes (the CLI's `--max-memory`).
pub fn set_max_memory(bytes: u64) {
    MAX_MEMORY.store(bytes.max(1), Ordering::Relaxed);
}

/// The process-wide budget in bytes.
pub fn max_memory() -> u64 {
    MAX_MEMORY.load(Ordering::Relaxed)
}

/// A request that does not fit the budget: what was asked for, how much it needs and how
/// to make it fit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{what} needs about {} but the memory budget is {} (--max-memory); {hint}",
    show_bytes(*.needed),
    show_bytes(*.limit as f64)
)]
pub struct OverBudget {
    /// What would be allocated, naming the input that sized it.
    pub what: String,
    /// Estimated bytes (may be infinite).
    pub needed: f64,
    /// The budget in bytes.
    pub limit: u64,
    /// What to change, with the largest accepted value where it is known.
    pub hint: String,
}

/// Bytes in a readable unit ("3.2 GiB").
pub fn show_bytes(b: f64) -> String {
    if !b.is_finite() || b > 1e30 {
        return "more bytes than any machine has".to_string();
    }
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Checks `needed` bytes (an estimate, possibly NaN or infinite) against the budget.
pub fn check(
    needed: f64,
    what: impl FnOnce() -> String,
    hint: impl FnOnce() -> String,
) -> Result<(), OverBudget> {
    let limit = max_memory();
    if needed.is_finite() && needed <= limit as f64 {
        return Ok(());
    }
    Err(OverBudget {
        what: what(),
        needed,
        limit,
        hint: hint(),
    })
}

/// The fraction of the budget left for a quantity of `bytes_each` bytes: the largest count
/// that fits.
pub fn largest_count(bytes_each: f64) -> f64 {
    (max_memory() as f64 / bytes_each.max(1.0)).floor()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_and_under_the_budget() {
        assert!(check(1e6, String::new, String::new).is_ok());
        let e = check(
            f64::INFINITY,
            || "a map".into(),
            || "use fewer steps".into(),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("a map needs about more bytes"),
            "{e}"
        );
        assert!(check(f64::NAN, String::new, String::new).is_err());
        assert_eq!(show_bytes(3.0 * 1024.0 * 1024.0 * 1024.0), "3.0 GiB");
    }
}
