//! The result objects: small, immutable, attributes named as the fields of the library's
//! output records (`drillstab::report::records`: SI with unit suffixes), each with
//! `.to_dict()`, the record serialized (`crate::json`), i.e. the `result` of the CLI's
//! `--json` document.

use crate::convert::{bool_array, f64_array, i64_array, points_array};
use crate::json::{to_py, word};
use drillstab::analysis::chart::Chart;
use drillstab::analysis::wob_limit::{Threshold, WobLimit, WobMax};
use drillstab::analysis::PointVerdict;
use drillstab::nonlinear::Class;
use drillstab::report::records::{
    ChartResult, LimitStatus, MapResult, MapRow, OperatingPoint, PointRecord, Root, SteadyRecord,
    SweepRecord, SweepRow, ThresholdRecord, WobLimitRecord,
};
use drillstab::steady::SteadyState;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyDict, PyList};

fn complex(py: Python<'_>, z: Root) -> Bound<'_, PyComplex> {
    PyComplex::from_doubles(py, z.re_1_s, z.im_rad_s)
}

/// Steady drilling at one operating point (rotary speed, WOB): the trivial solution
/// whose stability the other results describe (docs/model.md#steady-state).
#[pyclass(name = "SteadyState", module = "drillstab", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySteady {
    pub inner: SteadyState,
    pub record: SteadyRecord,
}

impl PySteady {
    /// The steady state `inner` with its plausibility flags.
    pub fn new(inner: SteadyState, plausibility: Vec<drillstab::plausibility::Flag>) -> Self {
        Self {
            record: SteadyRecord {
                plausibility: Some(plausibility),
                ..SteadyRecord::from(&inner)
            },
            inner,
        }
    }
}

#[pymethods]
impl PySteady {
    /// Rotary (top) speed Ω [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.record.speed_rad_s
    }
    /// Rotary speed Ω [rpm].
    #[getter]
    fn speed_rpm(&self) -> f64 {
        self.record.speed_rpm
    }
    /// Nominal weight on bit W0 = string weight − hook load [N].
    #[getter]
    #[allow(non_snake_case)]
    fn wob_N(&self) -> f64 {
        self.record.wob_N
    }
    /// Rate of penetration V0 [m/s].
    #[getter]
    fn rop_m_s(&self) -> f64 {
        self.record.rop_m_s
    }
    /// Rate of penetration V0 [m/h].
    #[getter]
    fn rop_m_h(&self) -> f64 {
        self.record.rop_m_h
    }
    /// Depth of cut d0 = 2πV0/Ω [m per revolution].
    #[getter]
    fn depth_of_cut_m(&self) -> f64 {
        self.record.depth_of_cut_m
    }
    /// Delay τ0 = 2π/(NΩ) between successive blades [s].
    #[getter]
    fn delay_s(&self) -> f64 {
        self.record.delay_s
    }
    /// Torque on bit T̄ [N·m].
    #[getter]
    #[allow(non_snake_case)]
    fn torque_N_m(&self) -> f64 {
        self.record.torque_N_m
    }
    /// Force on the bit W̄ = W0 − C00·V0 [N] (the rigid-body drag takes the rest).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_bit_N(&self) -> f64 {
        self.record.wob_bit_N
    }
    /// Feed per radian r = V0/Ω [m/rad] (the state-dependent-delay coefficient; not in
    /// ``to_dict()``, which is the CLI's record).
    #[getter]
    fn feed_per_radian_m_rad(&self) -> f64 {
        self.inner.feed_per_radian
    }
    /// Where this steady state lies outside usual field practice for the bit: a list of
    /// dicts, each with ``kind``, the value and the usual limit (SI, the unit in the key)
    /// and a one-line ``message``; empty when inside it (docs/outputs.md#plausibility-flags).
    #[getter]
    fn plausibility<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record.plausibility.clone().unwrap_or_default())
    }
    /// The result as ``drillstab steady --json`` gives it (its ``"result"``); keys as the
    /// attributes.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        let s = &self.record;
        format!(
            "SteadyState(speed_rad_s={}, wob_N={}, rop_m_s={:.6e}, depth_of_cut_m={:.6e}, \
             torque_N_m={:.2})",
            s.speed_rad_s, s.wob_N, s.rop_m_s, s.depth_of_cut_m, s.torque_N_m
        )
    }
}

/// The stability verdict at one operating point (rotary speed, WOB) from the linear
/// model (docs/model.md#stability-at-an-operating-point).
#[pyclass(name = "PointVerdict", module = "drillstab", frozen)]
pub struct PyPoint {
    pub inner: PointVerdict,
    pub record: PointRecord,
    /// The route of the model ("exact" or "modal"; in the CLI's ``inputs``, not in
    /// ``to_dict()``).
    #[pyo3(get)]
    pub route: String,
}

impl PyPoint {
    pub fn new(
        inner: PointVerdict,
        exact: Option<&drillstab::analysis::ExactVerdict>,
        route: &str,
        plausibility: Vec<drillstab::plausibility::Flag>,
    ) -> Self {
        let mut record = PointRecord::new(&inner, exact);
        record.plausibility = Some(plausibility);
        Self {
            record,
            inner,
            route: route.to_string(),
        }
    }
}

#[pymethods]
impl PyPoint {
    /// Rotary speed Ω [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.record.speed_rad_s
    }
    /// Rotary speed Ω [rpm].
    #[getter]
    fn speed_rpm(&self) -> f64 {
        self.record.speed_rpm
    }
    /// Nominal weight on bit W0 [N].
    #[getter]
    #[allow(non_snake_case)]
    fn wob_N(&self) -> f64 {
        self.record.wob_N
    }
    /// True when steady drilling is stable (all non-trivial roots in the left half-plane).
    #[getter]
    fn stable(&self) -> bool {
        self.record.stable
    }
    /// The exact route's certified verdict as a dict (``unstable_roots``,
    /// ``rightmost_roots``, ``finite_mode_agrees``, …), None on the modal route.
    #[getter]
    fn exact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record.exact)
    }
    /// Growth rate σ* = ln|μ*|/h of the critical mode [1/s] (> 0: unstable).
    #[getter]
    fn growth_rate_1_s(&self) -> f64 {
        self.record.growth_rate_1_s
    }
    /// Frequency |Im λ| of the critical mode [rad/s].
    #[getter]
    fn frequency_rad_s(&self) -> f64 {
        self.record.frequency_rad_s
    }
    /// The loop the critical root comes from when unstable: "bit-bounce" or
    /// "stick-slip"; None when stable.
    #[getter]
    fn mechanism(&self) -> Option<&'static str> {
        self.record.mechanism.map(|m| m.as_str())
    }
    /// Which motion carries most of the critical mode's energy: "axial" or "torsional".
    #[getter]
    fn motion(&self) -> &'static str {
        self.record.motion.as_str()
    }
    /// Share of the critical mode's energy that is axial, in [0, 1].
    #[getter]
    fn axial_energy_share(&self) -> f64 {
        self.record.axial_energy_share
    }
    /// Rightmost non-trivial characteristic root λ = σ + iω (SDM, Newton-refined when it
    /// converges) as a complex number: real part [1/s], imaginary part [rad/s]
    /// (``to_dict()``: ``{"re_1_s", "im_rad_s"}``).
    #[getter]
    fn rightmost_root<'py>(&self, py: Python<'py>) -> Bound<'py, PyComplex> {
        complex(py, self.record.rightmost_root)
    }
    /// The rightmost root by Newton on the characteristic function of the model's route,
    /// as ``rightmost_root``; None when Newton failed.
    #[getter]
    fn characteristic_root<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyComplex>> {
        self.record.characteristic_root.map(|z| complex(py, z))
    }
    /// Whether the Newton refinement of the SDM root converged.
    #[getter]
    fn newton_converged(&self) -> bool {
        self.record.newton_converged
    }
    /// SDM steps per delay k.
    #[getter]
    fn steps_per_delay(&self) -> usize {
        self.record.steps_per_delay
    }
    /// SDM step h [s].
    #[getter]
    fn step_s(&self) -> f64 {
        self.record.step_s
    }
    /// The steady state at this point.
    #[getter]
    fn steady(&self) -> PySteady {
        PySteady::new(
            self.inner.steady,
            self.record.plausibility.clone().unwrap_or_default(),
        )
    }
    /// Where the point's steady state lies outside usual field practice for the bit: a
    /// list of dicts (``kind``, value, usual limit, ``message``), empty when inside it
    /// (docs/outputs.md#plausibility-flags).
    #[getter]
    fn plausibility<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record.plausibility.clone().unwrap_or_default())
    }
    /// The result as ``drillstab point --json`` gives it (its ``"result"``); keys as the
    /// attributes, roots as ``{"re_1_s", "im_rad_s"}``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        let v = &self.record;
        format!(
            "PointVerdict(stable={}, growth_rate_1_s={:.6e}, frequency_rad_s={:.4}, \
             mechanism={}, motion={:?})",
            if v.stable { "True" } else { "False" },
            v.growth_rate_1_s,
            v.frequency_rad_s,
            v.mechanism
                .map_or("None".to_string(), |m| format!("{:?}", m.as_str())),
            v.motion.as_str()
        )
    }
}

/// W0_max at one rotary speed: the largest nominal WOB at which drilling is stable
/// (docs/model.md#w0_max-and-the-threshold-speed).
#[pyclass(name = "WobLimit", module = "drillstab", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyWobLimit {
    pub inner: WobLimit,
    pub record: WobLimitRecord,
}

impl PyWobLimit {
    pub fn new(inner: WobLimit, curve: &str) -> Self {
        Self {
            record: WobLimitRecord::of(&inner, curve),
            inner,
        }
    }
}

fn wob_of(w: &WobMax) -> Option<f64> {
    match w {
        WobMax::Limit { wob, .. } => Some(*wob),
        _ => None,
    }
}

#[pymethods]
impl PyWobLimit {
    /// The curve this speed belongs to (as the CLI's baseline: "baseline (hook load)", or
    /// "baseline (top: …)" for another top boundary).
    #[getter]
    fn curve(&self) -> &str {
        &self.record.curve
    }
    /// Rotary speed Ω [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.record.speed_rad_s
    }
    /// Rotary speed Ω [rpm].
    #[getter]
    fn speed_rpm(&self) -> f64 {
        self.record.speed_rpm
    }
    /// "limit", "unstable-at-every-wob" (below the threshold speed, outside its windows) or
    /// "no-limit-below-ceiling".
    #[getter]
    fn status(&self) -> &'static str {
        self.record.status.as_str()
    }
    /// W0_max [N]; None when there is no limit (see ``status``).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_max_N(&self) -> Option<f64> {
        self.record.wob_max_N
    }
    /// Steady depth of cut at W0_max [m per revolution]; None when there is no limit.
    #[getter]
    fn depth_of_cut_m(&self) -> Option<f64> {
        self.record.depth_of_cut_m
    }
    /// Frequency of the critical root at the limit (or as W0 → W_f⁺) [rad/s].
    #[getter]
    fn frequency_rad_s(&self) -> Option<f64> {
        self.record.frequency_rad_s
    }
    /// "bit-bounce" or "stick-slip": the loop the critical root comes from.
    #[getter]
    fn mechanism(&self) -> Option<&'static str> {
        self.record.mechanism.map(|m| m.as_str())
    }
    /// "axial" or "torsional": the motion carrying most of the critical mode's energy.
    #[getter]
    fn motion(&self) -> Option<&'static str> {
        self.record.motion.map(|m| m.as_str())
    }
    /// How the limit was found, as the CLI's ``method``: "characteristic",
    /// "certified", "sdm-confirmed", "sdm-bisection" or "sdm-disagrees".
    #[getter]
    fn method(&self) -> String {
        word(&self.record.method)
    }
    /// Exact route, when the finite-mode SDM disagrees (method "sdm-disagrees"): its own
    /// W0_max [N]; else None.
    #[getter]
    #[allow(non_snake_case)]
    fn sdm_wob_max_N(&self) -> Option<f64> {
        self.record.sdm_wob_max_N
    }
    /// Status "no-limit-below-ceiling": the WOB up to which instability was searched [N];
    /// else None (the search ceiling of a sweep is ``WobLimits.wob_ceiling_N``).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_ceiling_N(&self) -> Option<f64> {
        self.record.wob_ceiling_N
    }
    /// Status of the SDM's own W0_max when it disagrees, else None (not in
    /// ``to_dict()``).
    #[getter]
    fn sdm_status(&self) -> Option<&'static str> {
        self.inner
            .sdm_wob_max
            .as_ref()
            .map(|w| LimitStatus::from(w).as_str())
    }
    /// The row of this speed in ``drillstab wob-limit --json`` (an element of
    /// ``result["curves"][0]["limits"]``); keys as the attributes.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        format!(
            "WobLimit(speed_rad_s={}, wob_max_N={}, status={:?})",
            self.record.speed_rad_s,
            self.record
                .wob_max_N
                .map_or("None".to_string(), |w| w.to_string()),
            self.record.status.as_str()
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
    /// The curve's name, as the CLI's baseline ("baseline (hook load)").
    #[pyo3(get)]
    pub curve: String,
    /// The largest WOB searched [N].
    #[pyo3(get)]
    pub wob_ceiling_N: f64,
    /// Wearflat load W_f [N] below which the bit does not cut.
    #[pyo3(get)]
    pub wearflat_force_N: f64,
    /// For a non-hook top, the rigid-body drag c_r [N·s/m] of the hook model at whose
    /// steady state the WOB is expressed (docs/model.md#top-boundary-conditions); None
    /// for the hook top.
    #[pyo3(get)]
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
            .map(|l| LimitStatus::from(&l.wob_max).as_str())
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
    fn method(&self) -> Vec<String> {
        self.limits.iter().map(|l| word(&l.method)).collect()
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
        Ok(PyWobLimit::new(self.limits[k as usize], &self.curve))
    }
    /// ``{"wob_ceiling_N", "curve", "wearflat_force_N", "same_steady_state_drag_N_s_m",
    /// "limits": [one dict per speed, as WobLimit.to_dict()]}``: the keys of
    /// ``drillstab wob-limit --json`` (``result["wob_ceiling_N"]``, and those of
    /// ``result["curves"][0]``; the curve's threshold, peak and stable area are not
    /// computed here, see ``Model.threshold``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        d.set_item("wob_ceiling_N", self.wob_ceiling_N)?;
        d.set_item("curve", &self.curve)?;
        d.set_item("wearflat_force_N", self.wearflat_force_N)?;
        d.set_item(
            "same_steady_state_drag_N_s_m",
            self.same_steady_state_drag_N_s_m,
        )?;
        let rows: Vec<WobLimitRecord> = self
            .limits
            .iter()
            .map(|l| WobLimitRecord::of(l, &self.curve))
            .collect();
        d.set_item("limits", to_py(py, &rows)?)?;
        Ok(d.into_any())
    }
    fn __repr__(&self) -> String {
        format!("WobLimits(<{} speeds>)", self.limits.len())
    }
}

/// The threshold speed Ω_th: the highest speed unstable at small WOB, and the stability
/// windows below it (docs/model.md#w0_max-and-the-threshold-speed,
/// docs/model.md#stability-windows).
#[pyclass(name = "Threshold", module = "drillstab", frozen)]
pub struct PyThreshold {
    pub inner: Threshold,
    pub record: ThresholdRecord,
    /// The route of the model ("exact" or "modal"; in the CLI's ``inputs``, not in
    /// ``to_dict()``).
    #[pyo3(get)]
    pub route: String,
}

impl PyThreshold {
    pub fn new(inner: Threshold, route: &str) -> Self {
        Self {
            record: ThresholdRecord::from(Some(&inner)),
            inner,
            route: route.to_string(),
        }
    }
}

#[pymethods]
impl PyThreshold {
    /// Threshold speed Ω_th [rad/s].
    #[getter]
    fn speed_rad_s(&self) -> f64 {
        self.inner.rotary_speed
    }
    /// Threshold speed Ω_th [rpm].
    #[getter]
    fn speed_rpm(&self) -> f64 {
        self.record.speed_rpm.unwrap_or(f64::NAN)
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
    /// Ω_a, where the axial loop alone crosses (bit bounce) [rad/s]; None when none was
    /// found.
    #[getter]
    fn bit_bounce_speed_rad_s(&self) -> Option<f64> {
        self.record.bit_bounce_speed_rad_s
    }
    /// Ω_f, where the friction loop alone crosses (stick-slip) [rad/s]; None when none
    /// was found.
    #[getter]
    fn stick_slip_speed_rad_s(&self) -> Option<f64> {
        self.record.stick_slip_speed_rad_s
    }
    /// The SDM's own threshold [rad/s] (the check of the exact route); None when the SDM
    /// does not change sign nearby.
    #[getter]
    fn sdm_speed_rad_s(&self) -> Option<f64> {
        self.record.sdm_speed_rad_s
    }
    /// Whether the SDM growth rate changes sign at the characteristic threshold.
    #[getter]
    fn sdm_confirmed(&self) -> bool {
        self.record.sdm_confirmed
    }
    /// The intervals (from, to) of rotary speed [rad/s] stable at small WOB, ascending; None
    /// when the windows were not found (``windows`` has them per loop).
    #[getter]
    fn stable_windows_rad_s(&self) -> Option<Vec<(f64, f64)>> {
        self.inner.windows.as_ref().map(|w| w.stable.clone())
    }
    /// The stability windows as ``drillstab threshold --json`` gives them (a dict: ``range``,
    /// ``stable``, ``bit_bounce_unstable``, ``stick_slip_unstable`` as lists of intervals,
    /// the onset frequencies); None when they were not found.
    #[getter]
    fn windows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record.windows)
    }
    /// The result as ``drillstab threshold --json`` gives it (its ``"result"``; ``found``
    /// is always true here: ``Model.threshold()`` returns None when there is none).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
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
    pub record: ChartResult,
}

impl PyChart {
    pub fn new(inner: Chart, exact: Option<Vec<(f64, f64)>>, wearflat_force: f64) -> Self {
        Self {
            record: ChartResult::of(&inner, wearflat_force, exact.as_deref()),
            inner,
            exact,
        }
    }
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
    /// Number of nodes evaluated.
    #[getter]
    fn nodes(&self) -> usize {
        self.record.nodes
    }
    /// Number of nodes evaluated by this call (all of them: a chart from Python does not
    /// resume an earlier run).
    #[getter]
    fn evaluated_now(&self) -> usize {
        self.record.evaluated_now
    }
    /// The chart's speed range (from, to) [rad/s].
    #[getter]
    fn speed_range_rad_s(&self) -> (f64, f64) {
        let [a, b] = self.record.speed_range_rad_s;
        (a, b)
    }
    /// The chart's WOB range (from, to) [N].
    #[getter]
    #[allow(non_snake_case)]
    fn wob_range_N(&self) -> (f64, f64) {
        let [a, b] = self.record.wob_range_N;
        (a, b)
    }
    /// Cells per axis of the coarse grid.
    #[getter]
    fn coarse_cells(&self) -> u32 {
        self.record.coarse_cells
    }
    /// Refinement levels: the finest grid has coarse_cells·2^levels cells per axis.
    #[getter]
    fn levels(&self) -> u32 {
        self.record.levels
    }
    /// Nodes of the finest grid per axis (coarse_cells·2^levels + 1).
    #[getter]
    fn finest_nodes_per_axis(&self) -> u32 {
        self.record.finest_nodes_per_axis
    }
    /// Wearflat load W_f [N]: below it the bit does not cut.
    #[getter]
    #[allow(non_snake_case)]
    fn wearflat_force_N(&self) -> f64 {
        self.record.wearflat_force_N
    }
    fn __len__(&self) -> usize {
        self.inner.nodes.len()
    }
    /// The result as ``drillstab chart --json`` gives it (its ``"result"``): ranges,
    /// resolution, node counts, the boundary polylines (``{"speed_rad_s": [...],
    /// "wob_N": [...]}``) and the exact boundary (rows ``{"speed_rad_s", "speed_rpm",
    /// "wob_max_N"}``). The nodes themselves are the arrays of this object.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        format!(
            "Chart(<{} nodes, {} boundary polylines>)",
            self.inner.nodes.len(),
            self.inner.boundary.len()
        )
    }
}

/// The classes of a map point, in the order of `Map.class_code`.
const MAP_CLASSES: [Class; 4] = [
    Class::Stable,
    Class::Bistable,
    Class::Unstable,
    Class::Undecided,
];

/// A nonlinear map over a (rotary speed, WOB) grid (``Model.map``, as ``drillstab map``):
/// per point the linear verdict and two simulations (a small kick of the steady state and
/// a large disturbance), classed stable, bistable, unstable or undecided. The per-point
/// arrays are 2-D, (speeds, WOBs): ``a[i, j]`` is at ``speeds_rad_s[i]``, ``wobs_N[j]``.
#[pyclass(name = "Map", module = "drillstab", frozen)]
pub struct PyMap {
    pub record: MapResult,
}

impl PyMap {
    fn grid<'py, T>(
        &self,
        py: Python<'py>,
        f: impl Fn(&MapRow) -> T,
        array: impl Fn(Python<'py>, &[T]) -> PyResult<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<T> = self.record.points.iter().map(f).collect();
        array(py, &v)?.call_method1(
            "reshape",
            (self.record.speeds_rad_s.len(), self.record.wobs_N.len()),
        )
    }
}

#[pymethods]
impl PyMap {
    /// Rotary speeds of the grid [rad/s], float64 array (ascending).
    #[getter]
    fn speeds_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        f64_array(py, &self.record.speeds_rad_s)
    }
    /// WOBs of the grid [N], float64 array (ascending).
    #[getter]
    #[allow(non_snake_case)]
    fn wobs_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        f64_array(py, &self.record.wobs_N)
    }
    /// The linear boundary W0_max at each grid speed [N], float64 array (NaN where none
    /// is found below the ceiling).
    #[getter]
    #[allow(non_snake_case)]
    fn wob_max_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.record.wob_max_N.iter().map(|w| nan_or(*w)).collect();
        f64_array(py, &v)
    }
    /// The longest run [s].
    #[getter]
    fn max_time_s(&self) -> f64 {
        self.record.max_time_s
    }
    /// The small kick as a fraction of the rotary speed.
    #[getter]
    fn kick_fraction(&self) -> f64 {
        self.record.kick_fraction
    }
    /// Integration steps per shortest period.
    #[getter]
    fn points_per_period(&self) -> f64 {
        self.record.points_per_period
    }
    /// Points per class: ``{"stable", "bistable", "unstable", "undecided"}``.
    #[getter]
    fn classes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record.classes)
    }
    /// The class of each point, a (speeds, WOBs) list of lists of str: "stable",
    /// "bistable", "unstable" or "undecided".
    #[getter]
    fn point_class(&self) -> Vec<Vec<String>> {
        let m = self.record.wobs_N.len().max(1);
        self.record
            .points
            .chunks(m)
            .map(|c| c.iter().map(|p| word(&p.class)).collect())
            .collect()
    }
    /// The class of each point as a code, a (speeds, WOBs) int64 array: 0 stable, 1
    /// bistable, 2 unstable, 3 undecided (the index in ``Map.class_names``).
    #[getter]
    fn class_code<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.grid(
            py,
            |p| MAP_CLASSES.iter().position(|c| *c == p.class).unwrap_or(3) as i64,
            i64_array,
        )
    }
    /// The names of the class codes: ("stable", "bistable", "unstable", "undecided").
    #[getter]
    fn class_names(&self) -> (&'static str, &'static str, &'static str, &'static str) {
        ("stable", "bistable", "unstable", "undecided")
    }
    /// The linear verdict of each point, a (speeds, WOBs) bool array.
    #[getter]
    fn linear_stable<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.grid(py, |p| p.linear_stable, bool_array)
    }
    /// Growth rate of the rightmost root at each point [1/s], (speeds, WOBs) float64.
    #[getter]
    fn growth_rate_1_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.grid(py, |p| p.growth_rate_1_s, f64_array)
    }
    /// Stick-slip severity of the small-kick run at each point, (speeds, WOBs) float64
    /// (NaN where the record has null).
    #[getter]
    fn kick_stick_slip_severity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.grid(py, |p| nan_or(p.kick.stick_slip_severity), f64_array)
    }
    /// Stick-slip severity of the large-disturbance run at each point, (speeds, WOBs)
    /// float64 (NaN where the record has null).
    #[getter]
    fn large_stick_slip_severity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.grid(py, |p| nan_or(p.large.stick_slip_severity), f64_array)
    }
    fn __len__(&self) -> usize {
        self.record.points.len()
    }
    /// The result as ``drillstab map --json`` gives it (its ``"result"``, map.json):
    /// the grid, the options, the class counts, W0_max per speed and every point (its
    /// linear verdict, class and the two runs ``kick`` and ``large``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        let c = &self.record.classes;
        format!(
            "Map(<{} speeds x {} WOBs: {} stable, {} bistable, {} unstable, {} undecided>)",
            self.record.speeds_rad_s.len(),
            self.record.wobs_N.len(),
            c.stable,
            c.bistable,
            c.unstable,
            c.undecided
        )
    }
}

/// A hysteresis sweep (``Model.sweep``, as ``drillstab sweep``): the WOB at a fixed speed,
/// or the speed at a fixed WOB, stepped up and then down, each run continued from the end
/// of the previous one. The per-run arrays have one entry per run: up in ascending value,
/// then down in descending value.
#[pyclass(name = "Sweep", module = "drillstab", frozen)]
pub struct PySweep {
    pub record: SweepRecord,
}

impl PySweep {
    fn runs<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&SweepRow) -> f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.record.runs.iter().map(f).collect();
        f64_array(py, &v)
    }
}

fn operating_points<'py>(py: Python<'py>, p: &[OperatingPoint]) -> PyResult<Bound<'py, PyAny>> {
    let v: Vec<(f64, f64)> = p.iter().map(|p| (p.speed_rad_s, p.wob_N)).collect();
    points_array(py, &v)
}

#[pymethods]
impl PySweep {
    /// The swept quantity: "wob" (at a fixed speed) or "speed" (at a fixed WOB).
    #[getter]
    fn swept(&self) -> &str {
        &self.record.swept
    }
    /// The fixed rotary speed [rad/s] of a WOB sweep, else None.
    #[getter]
    fn speed_rad_s(&self) -> Option<f64> {
        self.record.speed_rad_s
    }
    /// The fixed WOB [N] of a speed sweep, else None.
    #[getter]
    #[allow(non_snake_case)]
    fn wob_N(&self) -> Option<f64> {
        self.record.wob_N
    }
    /// The longest run [s].
    #[getter]
    fn max_time_s(&self) -> f64 {
        self.record.max_time_s
    }
    /// A WOB sweep: the linear boundary W0_max at its speed [N]; None when none is found,
    /// and for a speed sweep.
    #[getter]
    #[allow(non_snake_case)]
    fn wob_max_N(&self) -> Option<f64> {
        self.record.wob_max_N
    }
    /// Where up and down end on different attractors (hysteresis): an (n, 2) float64
    /// array of (speed [rad/s], WOB [N]).
    #[getter]
    fn differing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        operating_points(py, &self.record.differing)
    }
    /// Where the linear verdict changes (midpoints of the steps): an (n, 2) float64 array
    /// of (speed [rad/s], WOB [N]).
    #[getter]
    fn linear_changes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        operating_points(py, &self.record.linear_changes)
    }
    /// Direction of each run (list of str): "up" or "down".
    #[getter]
    fn direction(&self) -> Vec<String> {
        self.record
            .runs
            .iter()
            .map(|r| word(&r.direction))
            .collect()
    }
    /// Rotary speed of each run [rad/s], float64 array.
    #[getter]
    fn run_speed_rad_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.runs(py, |r| r.speed_rad_s)
    }
    /// WOB of each run [N], float64 array.
    #[getter]
    #[allow(non_snake_case)]
    fn run_wob_N<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.runs(py, |r| r.wob_N)
    }
    /// The linear verdict at each run, bool array.
    #[getter]
    fn linear_stable<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<bool> = self.record.runs.iter().map(|r| r.linear_stable).collect();
        bool_array(py, &v)
    }
    /// Growth rate of the rightmost root at each run [1/s], float64 array.
    #[getter]
    fn growth_rate_1_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.runs(py, |r| r.growth_rate_1_s)
    }
    /// What each run ended on (list): "steady", "recurrent", "irregular", "departing",
    /// or None (not identified within ``max_time_s``).
    #[getter]
    fn end(&self) -> Vec<Option<String>> {
        self.record
            .runs
            .iter()
            .map(|r| r.run.end.as_ref().map(word))
            .collect()
    }
    /// The motion of each run over its last segment (list of str): "steady",
    /// "stick-slip", "bit-bounce", "stick-slip+bit-bounce" or "oscillation".
    #[getter]
    fn regime(&self) -> Vec<String> {
        self.record
            .runs
            .iter()
            .map(|r| r.run.regime.clone())
            .collect()
    }
    /// Stick-slip severity of each run, float64 array (NaN where the record has null).
    #[getter]
    fn stick_slip_severity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.runs(py, |r| nan_or(r.run.stick_slip_severity))
    }
    /// Mean rate of penetration of each run over its last segment [m/h], float64 array.
    #[getter]
    fn mean_rop_m_h<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.runs(py, |r| r.run.mean_rop_m_h)
    }
    fn __len__(&self) -> usize {
        self.record.runs.len()
    }
    /// The result as ``drillstab sweep --json`` gives it (its ``"result"``, sweep.json).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.record)
    }
    fn __repr__(&self) -> String {
        format!(
            "Sweep(<{} sweep, {} runs, hysteresis at {} values>)",
            self.record.swept,
            self.record.runs.len(),
            self.record.differing.len()
        )
    }
}
