//! `drillstab.Params`: the parameter set (library `drillstab::params::Params`).

use crate::convert::{json_to_py, runtime_error, value_error, warn};
use drillstab::params::Params;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};
use std::path::PathBuf;

/// A drillstab parameter set: drill string, bit, rock, friction, damping, model options
/// and analysis settings, validated, in SI units.
///
/// ``Params()`` and ``Params.default()`` are the embedded default set (the one
/// ``drillstab params`` prints); ``Params.from_file(path)`` reads a ``.toml`` or
/// ``.json`` file; ``params.set(key, value)`` changes one key as the CLI's
/// ``--set KEY=VALUE`` does. Every key is documented in docs/parameters.md.
#[pyclass(name = "Params", module = "drillstab", from_py_object)]
#[derive(Clone)]
pub struct PyParams {
    pub inner: Params,
}

/// A value for `set`: a string as on the command line, a number (SI) or a bool.
fn value_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(s.to_str()?.to_string());
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.to_string());
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = value.extract::<f64>() {
        if !f.is_finite() {
            return Err(value_error(format!("{key} = {f}: not a finite number")));
        }
        // Rust's shortest round-trip form, e.g. 0.002 or 1e-7
        return Ok(format!("{f:?}"));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: expected a string (e.g. \"2 mm\", \"hook\"), a number in SI units or a bool"
    )))
}

#[pymethods]
impl PyParams {
    /// The embedded default parameter set (same as ``Params.default()``).
    #[new]
    fn py_new() -> Self {
        Self {
            inner: Params::default(),
        }
    }

    /// The embedded default parameter set (``drillstab params`` prints it, every key
    /// commented).
    #[staticmethod]
    fn default() -> Self {
        Self::py_new()
    }

    /// Reads and validates a parameter file (``.toml`` or ``.json``), as
    /// ``drillstab --params FILE`` does. Validation warnings become ``UserWarning``.
    ///
    /// Raises ``ValueError`` (message naming the file and the key) for a file that cannot
    /// be read or used.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (inner, warnings) = Params::from_path(&path).map_err(|e| value_error(e.to_string()))?;
        for w in warnings {
            warn(py, &format!("{}: {w}", path.display()))?;
        }
        Ok(Self { inner })
    }

    /// Parses and validates a parameter set from TOML text (the file format).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        let (inner, warnings) =
            Params::from_toml_str(text).map_err(|e| value_error(e.to_string()))?;
        for w in warnings {
            warn(py, &w)?;
        }
        Ok(Self { inner })
    }

    /// Changes one key in place, as ``--set KEY=VALUE`` does, e.g.
    /// ``params.set("rock.wearflat_length", "2 mm")``, ``params.set("model.top",
    /// "constant-velocity")``, ``params.set("string.section.BHA.length", "150 m")``.
    ///
    /// ``value`` is a string with a unit (as on the command line), a number (SI units) or
    /// a bool. The whole set is validated again; on error (``ValueError``, the CLI's
    /// message) the set is unchanged.
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let text = value_text(key, value)?;
        let (inner, warnings) = self
            .inner
            .with_overrides(&[(key, text.as_str())])
            .map_err(|e| value_error(e.to_string()))?;
        for w in warnings {
            warn(py, &w)?;
        }
        self.inner = inner;
        Ok(())
    }

    /// A copy of this set.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// TOML text in SI units that parses back to exactly this set
    /// (``Params.from_toml(p.to_toml()) == p``).
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// JSON text (same structure as the TOML file).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.inner).map_err(|e| runtime_error(e.to_string()))
    }

    /// The set as nested dicts and lists (SI numbers, the file's structure).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // the library's serde serialization of the set
        let value = serde_json::to_value(&self.inner).map_err(|e| runtime_error(e.to_string()))?;
        json_to_py(py, &value)
    }

    /// Pickling (e.g. for multiprocessing): through the TOML text, which parses back to
    /// exactly this set.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = py.get_type::<PyParams>().getattr("from_toml")?;
        Ok((from_toml, (self.inner.to_toml_string(),)))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyParams>()
            .map(|o| o.borrow().inner == self.inner)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "Params(<{} sections, L = {:.1} m, top {}, route {}>)",
            p.string.sections.len(),
            p.string.total_length(),
            p.model.top.as_str(),
            p.analysis.route.as_str()
        )
    }
}
