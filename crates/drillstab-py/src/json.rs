//! The `.to_dict()` of every result: the library's output record
//! (`drillstab::report::records`, the `result` of the CLI's `--json` documents) serialized
//! with serde and converted to Python objects, so the keys are exactly the CLI's
//! (`speed_rad_s`, `wob_N`, `growth_rate_1_s`, …). The numbers keep every bit: the CLI
//! rounds them to `records::SIGNIFICANT_DIGITS` significant digits when it prints.

use crate::convert::{json_to_py, runtime_error};
use pyo3::prelude::*;
use serde::Serialize;

/// `record` serialized (`serde_json::to_value`) as plain Python objects.
pub fn to_py<'py, T: Serialize>(py: Python<'py>, record: &T) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(record)
        .map_err(|e| runtime_error(format!("internal error: a result record: {e}")))?;
    json_to_py(py, &value)
}

/// The JSON word of an enum value of a record (e.g. a `LimitMethod`: `"sdm-confirmed"`),
/// so that an attribute reads as its `.to_dict()` value.
pub fn word<T: Serialize>(x: &T) -> String {
    match serde_json::to_value(x) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(e) => format!("<{e}>"),
    }
}
