//! The `.to_dict()` of every result: one function per library type, keys in SI with unit
//! suffixes (`speed_rad_s`, `wob_N`, `growth_rate_1_s`, …).
//!
//! The library's result types do not derive `serde::Serialize` yet; when they do, each of
//! these bodies becomes `serde_json::to_value(x)` and the keys follow the library's. Where
//! the library already has a serialization (the parameter set, the threshold), it is used.

use drillstab::analysis::chart::{Chart, ChartNode};
use drillstab::analysis::wob_limit::{Threshold, WobLimit, WobMax};
use drillstab::analysis::{DrillingModel, PointVerdict};
use drillstab::report::limit_figures;
use drillstab::steady::SteadyState;
use faer::c64;
use serde_json::{json, Value};

fn complex(z: c64) -> Value {
    json!({"re": z.re, "im": z.im})
}

/// Which modes the SDM checks use (as the CLI's `sdm_modes`).
pub fn sdm_modes(model: &DrillingModel) -> Value {
    json!({
        "axial": model.structure.axial_modes,
        "torsional": model.structure.torsional_modes,
        "residual_flexibility_coordinates": model.structure.residual,
    })
}

pub fn steady(s: &SteadyState) -> Value {
    json!({
        "speed_rad_s": s.rotary_speed,
        "wob_N": s.wob,
        "rop_m_s": s.v0,
        "depth_of_cut_m": s.depth_of_cut,
        "delay_s": s.tau0,
        "torque_N_m": s.torque,
        "wob_bit_N": s.wob_bit,
        "feed_per_radian_m_rad": s.feed_per_radian,
    })
}

pub fn point(v: &PointVerdict, model: &DrillingModel) -> Value {
    json!({
        "stable": v.stable,
        "growth_rate_1_s": v.growth_rate,
        "frequency_rad_s": v.frequency,
        "mechanism": v.mechanism.map(|m| m.as_str()),
        "motion": v.dominant.as_str(),
        "axial_energy_share": v.axial_energy_share,
        "rightmost_root_1_s": complex(v.rightmost_root),
        "newton_converged": v.newton_converged,
        "characteristic_root_1_s": v.characteristic_root.map(complex),
        "steps_per_delay": v.steps_per_delay,
        "step_s": v.step,
        "steady": steady(&v.steady),
        "route": model.route().as_str(),
        "sdm_modes": sdm_modes(model),
    })
}

pub fn wob_limit(l: &WobLimit, ceiling: f64) -> Value {
    let mut v = json!({
        "speed_rad_s": l.rotary_speed,
        "wob_max_N": l.wob(),
        "depth_of_cut_m": match l.wob_max {
            WobMax::Limit { depth_of_cut, .. } => Some(depth_of_cut),
            _ => None,
        },
        "status": limit_figures::status(&l.wob_max),
        "frequency_rad_s": l.frequency,
        "mechanism": l.mechanism.map(|m| m.as_str()),
        "motion": l.dominant.map(|d| d.as_str()),
        "method": limit_figures::method_name(l.method),
        "wob_ceiling_N": ceiling,
    });
    if let Some(sdm) = &l.sdm_wob_max {
        v["sdm_wob_max_N"] = json!(match sdm {
            WobMax::Limit { wob, .. } => Some(*wob),
            _ => None,
        });
        v["sdm_status"] = json!(limit_figures::status(sdm));
    }
    v
}

/// The library's threshold JSON (`report::limit_figures::threshold_json`, the CLI's
/// `drillstab threshold --json`), with the route and mode counts as the CLI adds them.
pub fn threshold(t: Option<&Threshold>, model: &DrillingModel) -> Value {
    let mut out = limit_figures::threshold_json(t);
    out["route"] = json!(model.route().as_str());
    out["sdm_modes"] = sdm_modes(model);
    out
}

pub fn chart_node(n: &ChartNode) -> Value {
    json!({
        "i": n.i,
        "j": n.j,
        "speed_rad_s": n.speed,
        "wob_N": n.wob,
        "growth_rate_1_s": finite(n.value.growth_rate),
        "frequency_rad_s": finite(n.value.frequency),
        "class": n.value.class.as_str(),
    })
}

pub fn chart(c: &Chart, exact: Option<&[(f64, f64)]>) -> Value {
    let line = |points: &[(f64, f64)]| {
        json!({
            "speed_rad_s": points.iter().map(|p| p.0).collect::<Vec<_>>(),
            "wob_N": points.iter().map(|p| p.1).collect::<Vec<_>>(),
        })
    };
    json!({
        "speed_range_rad_s": [c.spec.speed.0, c.spec.speed.1],
        "wob_range_N": [c.spec.wob.0, c.spec.wob.1],
        "coarse": c.spec.coarse_cells,
        "levels": c.spec.levels,
        "evaluations": c.evaluations,
        "nodes": c.nodes.iter().map(chart_node).collect::<Vec<_>>(),
        "boundary": c.boundary.iter().map(|l| line(l)).collect::<Vec<_>>(),
        "exact_boundary": exact.map(line),
    })
}

/// NaN and infinities as null (JSON has no NaN).
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}
