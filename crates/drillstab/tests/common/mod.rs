//! Cases shared by the integration tests.

use drillstab::bit::BitRock;
use drillstab::params::{FrictionLaw, Params, TopBoundary};
use drillstab::steady::{steady_state, SteadyState};
use drillstab::structure::Structure;

/// docs/validation.md#v6-the-state-dependent-delay-linearisation-against-a-nonlinear-simulation: rigid axial mass m = 56 680 kg (hook-like, no axial spring), torsional
/// pendulum I = 100 kg·m², K_t = 938 N·m/rad, C_t = 20 N·m·s/rad, C_a = 0, constant μ = 0.6,
/// the D0 bit, at Ω = 20 rad/s and W0 = 100 kN.
pub fn v6_case() -> (Structure, BitRock, SteadyState) {
    let mut params = Params::d0();
    params.friction.law = FrictionLaw::Constant;
    params.friction.static_coefficient = 0.6;
    params.friction.kinetic_coefficient = 0.6;
    let bit = BitRock::from_params(&params);
    let s = Structure::from_lumped(
        &[(56_680.0, 0.0, 0.0)],
        &[(100.0, 938.0, 20.0)],
        TopBoundary::Hook,
    );
    let steady = steady_state(&bit, 0.0, 20.0, 100e3).unwrap();
    (s, bit, steady)
}
