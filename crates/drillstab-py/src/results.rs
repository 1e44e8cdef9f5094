//! The result objects: small, immutable, attributes named in SI with unit suffixes, each
//! with `.to_dict()` (`crate::json`).

use crate::convert::{f64_array, i64_array, json_to_py, points_array};
use crate::json;
use drillstab::analysis::chart::Chart;
use drillstab::analysis::wob_limit::{Threshold, WobLimit, WobMax};
use drillstab::analysis::PointVerdict;
use drillstab::report::limit_figures;
use drillstab::steady::SteadyState;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyList};

/// Steady drilling at one operating point (rotary speed, WOB): the trivial solution
/// whose stability the other results describe (docs/model.md#steady-state).
#[pyclass(name = "SteadyState", module = "drillstab", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySteady {
    pub inner: SteadyState,
}

#[pymethods]
impl PySteady {
    /// Rotary (top) speed Ω [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.inner.rotary_speed
    }
    /// Nominal weight on bit W0 = string weight − hook load [N].
    #[getter]
    #[allow(non_snake_case)]
    fn wob_N(&self) -> f64 {
        self.inner.wob
    }
    /// Rate of penetration V0 [m/s] (× 3600 for m/h).
    #[getter]
    fn rop_m_s(&self) -> f64 {
        self.inner.v0
    }
    /// Depth of cut d0 = 2πV0/Ω [m per revolution].
    #[getter]
    fn depth_of_cut_m(&self) -> f64 {
        self.inner.depth_of_cut
    }
    /// Delay τ0 = 2π/(NΩ) between successive blades [s].
    #[getter]
    fn delay_s(&self) -> f64 {
        self.inner.tau0
    }
    /// Torque on bit T̄ [N·m].
    #[getter]
    #[allow(non_snake_case)]
    fn torque_N_m(&self) -> f64 {
        self.inner.torque
    }
    /// Force on the bit W̄ = W0 − C00·V0 [N] (the rigid-body drag takes the rest).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_bit_N(&self) -> f64 {
        self.inner.wob_bit
    }
    /// Feed per radian r = V0/Ω [m/rad] (the state-dependent-delay coefficient).
    #[getter]
    fn feed_per_radian_m_rad(&self) -> f64 {
        self.inner.feed_per_radian
    }
    /// The result as a dict (keys as the attributes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &json::steady(&self.inner))
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "SteadyState(speed_rad_s={}, wob_N={}, rop_m_s={:.6e}, depth_of_cut_m={:.6e}, \
             torque_N_m={:.2})",
            s.rotary_speed, s.wob, s.v0, s.depth_of_cut, s.torque
        )
    }
}

/// The stability verdict at one operating point (rotary speed, WOB) from the linear
/// model (docs/model.md#stability-at-an-operating-point).
#[pyclass(name = "PointVerdict", module = "drillstab", frozen)]
pub struct PyPoint {
    pub inner: PointVerdict,
    /// The route of the model ("exact" or "modal").
    #[pyo3(get)]
    pub route: String,
    /// The result as the model describes it (for `to_dict`).
    pub dict: serde_json::Value,
}

#[pymethods]
impl PyPoint {
    /// True when steady drilling is stable (all non-trivial roots in the left half-plane).
    #[getter]
    fn stable(&self) -> bool {
        self.inner.stable
    }
    /// Growth rate σ* = ln|μ*|/h of the critical mode [1/s] (> 0: unstable).
    #[getter]
    fn growth_rate_1_s(&self) -> f64 {
        self.inner.growth_rate
    }
    /// Frequency |Im λ| of the critical mode [rad/s].
    #[getter]
    fn frequency_rad_s(&self) -> f64 {
        self.inner.frequency
    }
    /// The loop the critical root comes from when unstable: "bit-bounce" or
    /// "stick-slip"; None when stable.
    #[getter]
    fn mechanism(&self) -> Option<&'static str> {
        self.inner.mechanism.map(|m| m.as_str())
    }
    /// Which motion carries most of the critical mode's energy: "axial" or "torsional".
    #[getter]
    fn motion(&self) -> &'static str {
        self.inner.dominant.as_str()
    }
    /// Share of the critical mode's energy that is axial, in [0, 1].
    #[getter]
    fn axial_energy_share(&self) -> f64 {
        self.inner.axial_energy_share
    }
    /// Rightmost non-trivial characteristic root λ [1/s] (SDM, Newton-refined when it
    /// agrees), as a complex number.
    #[getter]
    fn rightmost_root_1_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyComplex> {
        let z = self.inner.rightmost_root;
        PyComplex::from_doubles(py, z.re, z.im)
    }
    /// The rightmost root by Newton on the characteristic function of the model's route
    /// [1/s]; None when Newton failed.
    #[getter]
    fn characteristic_root_1_s<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyComplex>> {
        self.inner
            .characteristic_root
            .map(|z| PyComplex::from_doubles(py, z.re, z.im))
    }
    /// Whether the Newton refinement of the SDM root converged.
    #[getter]
    fn newton_converged(&self) -> bool {
        self.inner.newton_converged
    }
    /// SDM steps per delay k.
    #[getter]
    fn steps_per_delay(&self) -> usize {
        self.inner.steps_per_delay
    }
    /// SDM step h [s].
    #[getter]
    fn step_s(&self) -> f64 {
        self.inner.step
    }
    /// The steady state at this point.
    #[getter]
    fn steady(&self) -> PySteady {
        PySteady {
            inner: self.inner.steady,
        }
    }
    /// The result as a dict (keys as the attributes; roots as {"re", "im"}; plus the
    /// route and the SDM mode counts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.dict)
    }
    fn __repr__(&self) -> String {
        let v = &self.inner;
        format!(
            "PointVerdict(stable={}, growth_rate_1_s={:.6e}, frequency_rad_s={:.4}, \
             mechanism={}, motion={:?})",
            if v.stable { "True" } else { "False" },
            v.growth_rate,
            v.frequency,
            v.mechanism
                .map_or("None".to_string(), |m| format!("{:?}", m.as_str())),
            v.dominant.as_str()
        )
    }
}

/// W0_max at one rotary speed: the largest nominal WOB at which drilling is stable
/// (docs/model.md#w0_max-and-the-threshold-speed).
#[allow(non_snake_case)]
#[pyclass(name = "WobLimit", module = "drillstab", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyWobLimit {
    pub inner: WobLimit,
    /// The largest WOB searched [N].
    #[pyo3(get)]
    #[allow(non_snake_case)]
    pub wob_ceiling_N: f64,
}

fn wob_of(w: &WobMax) -> Option<f64> {
    match w {
        WobMax::Limit { wob, .. } => Some(*wob),
        _ => None,
    }
}

#[pymethods]
impl PyWobLimit {
    /// Rotary speed Ω [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.inner.rotary_speed
    }
    /// W0_max [N]; None when there is no limit (see ``status``).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_max_N(&self) -> Option<f64> {
        self.inner.wob()
    }
    /// Steady depth of cut at W0_max [m per revolution]; None when there is no limit.
    #[getter]
    fn depth_of_cut_m(&self) -> Option<f64> {
        match self.inner.wob_max {
            WobMax::Limit { depth_of_cut, .. } => Some(depth_of_cut),
            _ => None,
        }
    }
    /// "limit", "unstable-at-every-wob" (below the threshold speed) or
    /// "no-limit-below-ceiling".
    #[getter]
    fn status(&self) -> &'static str {
        limit_figures::status(&self.inner.wob_max)
    }
    /// Frequency of the critical root at the limit [rad/s]; None when there is no limit.
    #[getter]
    fn frequency_rad_s(&self) -> Option<f64> {
        self.inner.frequency
    }
    /// "bit-bounce" or "stick-slip": the loop the critical root comes from.
    #[getter]
    fn mechanism(&self) -> Option<&'static str> {
        self.inner.mechanism.map(|m| m.as_str())
    }
    /// "axial" or "torsional": the motion carrying most of the critical mode's energy.
    #[getter]
    fn motion(&self) -> Option<&'static str> {
        self.inner.dominant.map(|m| m.as_str())
    }
    /// How the limit was found, as the CLI's ``method``.
    #[getter]
    fn method(&self) -> &'static str {
        limit_figures::method_name(self.inner.method)
    }
    /// Exact route, when the finite-mode SDM disagrees: its own W0_max [N].
    #[getter]
    #[allow(non_snake_case)]
    fn sdm_wob_max_N(&self) -> Option<f64> {
        self.inner.sdm_wob_max.as_ref().and_then(wob_of)
    }
    /// Status of ``sdm_wob_max_N`` when the SDM disagrees, else None.
    #[getter]
    fn sdm_status(&self) -> Option<&'static str> {
        self.inner.sdm_wob_max.as_ref().map(limit_figures::status)
    }
    /// The result as a dict (keys as the attributes; the SDM keys only when it disagrees).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &json::wob_limit(&self.inner, self.wob_ceiling_N))
    }
    fn __repr__(&self) -> String {
        format!(
            "WobLimit(speed_rad_s={}, wob_max_N={}, status={:?})",
            self.inner.rotary_speed,
            self.inner
                .wob()
                .map_or("None".to_string(), |w| w.to_string()),
            limit_figures::status(&self.inner.wob_max)
        )
    }
}

/// W0_max at several rotary speeds (``Model.wob_limit``): columns as NumPy arrays
/// (``float64``, NaN where a value does not exist) or lists of strings, and one
/// ``WobLimit`` per speed by index (``curve[i]``, ``len(curve)``, iteration).
#[allow(non_snake_case)]
#[pyclass(name = "WobLimits", module = "drillstab", frozen)]
pub struct PyWobLimits {
    pub limits: Vec<WobLimit>,
    /// The largest WOB searched [N].
    #[pyo3(get)]
    #[allow(non_snake_case)]
    pub wob_ceiling_N: f64,
    /// For a non-hook top, the rigid-body drag c_r [N·s/m] of the hook model at whose
    /// steady state the WOB is expressed (docs/model.md#top-boundary-conditions); None
    /// for the hook top.
    #[pyo3(get)]
    #[allow(non_snake_case)]
    pub same_steady_state_drag_N_s_m: Option<f64>,
}

fn nan_or(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

#[pymethods]
impl PyWobLimits {
    /// Rotary speeds Ω [rad/s], float64 array.
    #[getter]
    fn speed_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.limits.iter().map(|l| l.rotary_speed).collect();
        f64_array(py, &v)
    }
    /// W0_max [N], float64 array; NaN where there is no limit (see ``status``).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_max_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.limits.iter().map(|l| nan_or(l.wob())).collect();
        f64_array(py, &v)
    }
    /// Depth of cut at W0_max [m per revolution], float64 array; NaN where no limit.
    #[getter]
    fn depth_of_cut_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self
            .limits
            .iter()
            .map(|l| match l.wob_max {
                WobMax::Limit { depth_of_cut, .. } => depth_of_cut,
                _ => f64::NAN,
            })
            .collect();
        f64_array(py, &v)
    }
    /// Frequency of the critical root [rad/s], float64 array; NaN where none.
    #[getter]
    fn frequency_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.limits.iter().map(|l| nan_or(l.frequency)).collect();
        f64_array(py, &v)
    }
    /// Exact route: the SDM's own W0_max where it disagrees [N]; NaN elsewhere.
    #[getter]
    #[allow(non_snake_case)]
    fn sdm_wob_max_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self
            .limits
            .iter()
            .map(|l| nan_or(l.sdm_wob_max.as_ref().and_then(wob_of)))
            .collect();
        f64_array(py, &v)
    }
    /// Status per speed (list of str), as ``WobLimit.status``.
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.limits
            .iter()
            .map(|l| limit_figures::status(&l.wob_max))
            .collect()
    }
    /// Mechanism per speed (list of str or None), as ``WobLimit.mechanism``.
    #[getter]
    fn mechanism(&self) -> Vec<Option<&'static str>> {
        self.limits
            .iter()
            .map(|l| l.mechanism.map(|m| m.as_str()))
            .collect()
    }
    /// Dominant motion per speed (list of str or None), as ``WobLimit.motion``.
    #[getter]
    fn motion(&self) -> Vec<Option<&'static str>> {
        self.limits
            .iter()
            .map(|l| l.dominant.map(|m| m.as_str()))
            .collect()
    }
    /// Method per speed (list of str), as ``WobLimit.method``.
    #[getter]
    fn method(&self) -> Vec<&'static str> {
        self.limits
            .iter()
            .map(|l| limit_figures::method_name(l.method))
            .collect()
    }
    fn __len__(&self) -> usize {
        self.limits.len()
    }
    fn __getitem__(&self, index: isize) -> PyResult<PyWobLimit> {
        let n = self.limits.len() as isize;
        let k = if index < 0 { index + n } else { index };
        if !(0..n).contains(&k) {
            return Err(PyIndexError::new_err(format!(
                "index {index} out of range for {n} speeds"
            )));
        }
        Ok(PyWobLimit {
            inner: self.limits[k as usize],
            wob_ceiling_N: self.wob_ceiling_N,
        })
    }
    /// ``{"wob_ceiling_N", "same_steady_state_drag_N_s_m", "limits": [one dict per speed]}``
    /// (each as ``WobLimit.to_dict()``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let limits: Vec<serde_json::Value> = self
            .limits
            .iter()
            .map(|l| json::wob_limit(l, self.wob_ceiling_N))
            .collect();
        json_to_py(
            py,
            &serde_json::json!({
                "wob_ceiling_N": self.wob_ceiling_N,
                "same_steady_state_drag_N_s_m": self.same_steady_state_drag_N_s_m,
                "limits": limits,
            }),
        )
    }
    fn __repr__(&self) -> String {
        format!("WobLimits(<{} speeds>)", self.limits.len())
    }
}

/// The threshold speed Ω_th: below it drilling is unstable at every WOB
/// (docs/model.md#w0_max-and-the-threshold-speed).
#[pyclass(name = "Threshold", module = "drillstab", frozen)]
pub struct PyThreshold {
    pub inner: Threshold,
    /// The route of the model ("exact" or "modal").
    #[pyo3(get)]
    pub route: String,
    pub dict: serde_json::Value,
}

#[pymethods]
impl PyThreshold {
    /// Threshold speed Ω_th [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.inner.rotary_speed
    }
    /// "bit-bounce" (Ω_a ≥ Ω_f) or "stick-slip" (Ω_f > Ω_a).
    #[getter]
    fn mechanism(&self) -> &'static str {
        self.inner.mechanism.as_str()
    }
    /// Frequency of the critical root at the threshold [rad/s].
    #[getter]
    fn frequency_rad_s(&self) -> f64 {
        self.inner.frequency
    }
    /// Ω_a, the bit-bounce threshold [rad/s]; None when none was found.
    #[getter]
    fn bit_bounce_rad_s(&self) -> Option<f64> {
        self.inner.bit_bounce
    }
    /// Ω_f, the stick-slip threshold [rad/s]; None when none was found.
    #[getter]
    fn stick_slip_rad_s(&self) -> Option<f64> {
        self.inner.stick_slip
    }
    /// The SDM's own threshold [rad/s] (the check of the exact route); None when the SDM
    /// does not change sign nearby.
    #[getter]
    fn sdm_speed_rad_s(&self) -> Option<f64> {
        self.inner.sdm_rotary_speed
    }
    /// Whether the SDM growth rate changes sign at the characteristic threshold.
    #[getter]
    fn sdm_confirmed(&self) -> bool {
        self.inner.sdm_confirmed
    }
    /// The result as ``drillstab threshold --json`` gives it (the library's threshold
    /// JSON, plus the route and the SDM mode counts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.dict)
    }
    fn __repr__(&self) -> String {
        format!(
            "Threshold(speed_rad_s={}, mechanism={:?})",
            self.inner.rotary_speed,
            self.inner.mechanism.as_str()
        )
    }
}

/// A stability chart in the (rotary speed, WOB) plane, traced adaptively
/// (``Model.chart``, as ``drillstab chart``): the evaluated nodes as arrays, the
/// boundary polylines, and on the exact route its W0_max curve.
#[pyclass(name = "Chart", module = "drillstab", frozen)]
pub struct PyChart {
    pub inner: Chart,
    pub exact: Option<Vec<(f64, f64)>>,
}

#[pymethods]
impl PyChart {
    /// Rotary speed of each node [rad/s], float64 array.
    #[getter]
    fn speed_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.nodes.iter().map(|n| n.speed).collect();
        f64_array(py, &v)
    }
    /// WOB of each node [N], float64 array.
    #[getter]
    #[allow(non_snake_case)]
    fn wob_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.nodes.iter().map(|n| n.wob).collect();
        f64_array(py, &v)
    }
    /// Growth rate of each node [1/s], float64 array (NaN: no drilling).
    #[getter]
    fn growth_rate_1_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self
            .inner
            .nodes
            .iter()
            .map(|n| n.value.growth_rate)
            .collect();
        f64_array(py, &v)
    }
    /// Frequency of the critical mode of each node [rad/s], float64 array (NaN: no
    /// drilling).
    #[getter]
    fn frequency_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.nodes.iter().map(|n| n.value.frequency).collect();
        f64_array(py, &v)
    }
    /// Class of each node (list of str): "stable", "unstable-axial" (bit bounce),
    /// "unstable-torsional" (stick-slip) or "no-drilling" (WOB at or below the wearflat
    /// load).
    #[getter]
    fn node_class(&self) -> Vec<&'static str> {
        self.inner
            .nodes
            .iter()
            .map(|n| n.value.class.as_str())
            .collect()
    }
    /// Grid index of each node along the speed axis (int64 array, 0 to coarse·2^levels).
    #[getter]
    fn i<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<i64> = self.inner.nodes.iter().map(|n| i64::from(n.i)).collect();
        i64_array(py, &v)
    }
    /// Grid index of each node along the WOB axis (int64 array).
    #[getter]
    fn j<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<i64> = self.inner.nodes.iter().map(|n| i64::from(n.j)).collect();
        i64_array(py, &v)
    }
    /// The stability boundary: a list of polylines, each an (n, 2) float64 array of
    /// (speed [rad/s], WOB [N]).
    #[getter]
    fn boundary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for line in &self.inner.boundary {
            list.append(points_array(py, line)?)?;
        }
        Ok(list)
    }
    /// Exact route: W0_max(Ω) at the chart's finest speed resolution, an (n, 2) float64
    /// array of (speed [rad/s], W0_max [N]); None on the modal route.
    #[getter]
    fn exact_boundary<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.exact
            .as_deref()
            .map(|p| points_array(py, p))
            .transpose()
    }
    /// Number of model evaluations (nodes computed).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }
    /// The chart's speed range (from, to) [rad/s].
    #[getter]
    fn speed_range_rad_s(&self) -> (f64, f64) {
        self.inner.spec.speed
    }
    /// The chart's WOB range (from, to) [N].
    #[getter]
    #[allow(non_snake_case)]
    fn wob_range_N(&self) -> (f64, f64) {
        self.inner.spec.wob
    }
    /// Cells per axis of the finest grid (coarse·2^levels).
    #[getter]
    fn finest_cells(&self) -> u32 {
        self.inner.spec.finest_cells()
    }
    fn __len__(&self) -> usize {
        self.inner.nodes.len()
    }
    /// The chart as a dict: ranges, resolution, one dict per node, the boundary
    /// polylines ({"speed_rad_s": [...], "wob_N": [...]}) and the exact boundary.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &json::chart(&self.inner, self.exact.as_deref()))
    }
    fn __repr__(&self) -> String {
        format!(
            "Chart(<{} nodes, {} boundary polylines>)",
            self.inner.nodes.len(),
            self.inner.boundary.len()
        )
    }
}
