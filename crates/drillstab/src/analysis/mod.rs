//! Stability queries on the drilling model ([`crate::model::DrillingModel`]): the verdict
//! at one operating point ([`point`]), stability charts ([`chart`]), W0_max, the threshold
//! speed, comparisons and studies ([`wob_limit`]), steady ROP with its stability ([`rop`]).

pub mod chart;
pub mod exact_point;
pub mod point;
pub mod rop;
pub mod windows;
pub mod wob_limit;

pub use crate::model::{
    DrillingModel, Mechanism, ModelAt, ModelError, Motion, PointVerdict, Receptances,
};
pub use exact_point::ExactVerdict;
pub use point::{axial_energy_share, mode_shape, Stability};

use crate::steady::OperatingPointError;

impl DrillingModel {
    /// One node of a stability chart: the point verdict, or "no drilling" when W0 is at
    /// or below the wearflat load.
    pub fn chart_node(&self, rotary_speed: f64, wob: f64) -> Result<chart::NodeValue, ModelError> {
        use chart::{NodeClass, NodeValue};
        match self.point(rotary_speed, wob) {
            Ok(v) => Ok(NodeValue {
                growth_rate: v.growth_rate,
                frequency: v.frequency,
                class: match (v.stable, v.mechanism, v.dominant) {
                    (true, _, _) => NodeClass::Stable,
                    (false, Some(Mechanism::BitBounce), _) => NodeClass::UnstableAxial,
                    (false, Some(Mechanism::StickSlip), _) => NodeClass::UnstableTorsional,
                    // the continuation lost the root: fall back on the mode's motion
                    (false, None, Motion::Axial) => NodeClass::UnstableAxial,
                    (false, None, Motion::Torsional) => NodeClass::UnstableTorsional,
                },
            }),
            Err(ModelError::OperatingPoint(OperatingPointError::NoCutting { .. })) => {
                Ok(NodeValue {
                    growth_rate: f64::NAN,
                    frequency: f64::NAN,
                    class: NodeClass::NoDrilling,
                })
            }
            Err(e) => Err(e),
        }
    }
}
