//! Steady drilling, the trivial solution (docs/model.md#steady-state).

use crate::bit::BitRock;

/// Why an operating point cannot be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OperatingPointError {
    #[error(
        "wob = {:.3} kN is at or below the wearflat load a·σ·ℓ = {:.3} kN: the bit does not \
         cut (no penetration, no regenerative dynamics); choose a WOB above {:.3} kN",
        .wob / 1e3,
        .wearflat_force / 1e3,
        .wearflat_force / 1e3
    )]
    /// W0 at or below the wearflat load W_f: the bit does not cut.
    NoCutting {
        /// W0 \[N\]
        wob: f64,
        /// W_f = a·σ·ℓ \[N\]
        wearflat_force: f64,
    },
    #[error(
        "wob = {:.3} kN is above the string weight m·g = {:.3} kN: the hook load would be \
         negative (the top would push the string down); choose a WOB up to {:.3} kN",
        .wob / 1e3,
        .weight / 1e3,
        .weight / 1e3
    )]
    /// W0 above the string weight m·g: the hook load would be negative.
    AboveWeight {
        /// W0 \[N\]
        wob: f64,
        /// m·g \[N\]
        weight: f64,
    },
    #[error(
        "top_drive.max_torque = {max_torque:.1} N·m is below the steady torque the top drive \
         must deliver at {rotary_speed:.4} rad/s and wob = {wob_kn:.3} kN: {needed:.1} N·m \
         (torque on bit {bit_torque:.1} N·m + the string's drag {drag_torque:.1} N·m); a \
         stalled top drive has no steady drilling state; accepted: top_drive.max_torque above \
         {needed:.1} N·m, or a lower WOB or speed",
        wob_kn = .wob / 1e3
    )]
    /// The top drive cannot deliver the steady torque: it stalls.
    TopDriveStall {
        /// T_max [N·m]
        max_torque: f64,
        /// T̄ + drag [N·m]
        needed: f64,
        /// T̄ [N·m]
        bit_torque: f64,
        /// Ω∫c_t dx [N·m]
        drag_torque: f64,
        /// Ω [rad/s]
        rotary_speed: f64,
        /// W0 \[N\]
        wob: f64,
    },
    #[error("{name} = {value}: {accepted}")]
    /// An invalid input to the steady state.
    Invalid {
        /// The name of the input.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The accepted values.
        accepted: &'static str,
    },
}

/// The steady state at rotary speed Ω and nominal WOB W0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// Ω [rad/s]
    pub rotary_speed: f64,
    /// W0 \[N\], weight minus hook load
    pub wob: f64,
    /// V0 [m/s], the rate of penetration
    pub v0: f64,
    /// d0 = 2πV0/Ω [m per revolution]
    pub depth_of_cut: f64,
    /// τ0 = 2π/(NΩ) \[s\]
    pub tau0: f64,
    /// T̄ [N·m], torque on bit
    pub torque: f64,
    /// W̄ = W0 − C^a_00 V0 \[N\], the actual force on the bit
    pub wob_bit: f64,
    /// r = V0/Ω [m/rad], the feed per radian (the state-dependent-delay coefficient)
    pub feed_per_radian: f64,
}

/// V0(Ω, W0) = Ω(W0 − aσℓ)/(2πaζε + C^a_00 Ω) and the rest of docs/model.md#steady-state;
/// `rigid_body_drag` is C^a_00 [N·s/m].
pub fn steady_state(
    bit: &BitRock,
    rigid_body_drag: f64,
    rotary_speed: f64,
    wob: f64,
) -> Result<SteadyState, OperatingPointError> {
    if !(rotary_speed.is_finite() && rotary_speed > 0.0) {
        return Err(OperatingPointError::Invalid {
            name: "rotary speed",
            value: rotary_speed,
            accepted: "must be finite and > 0 (e.g. \"60 rpm\", \"6.28 rad/s\")",
        });
    }
    if !wob.is_finite() {
        return Err(OperatingPointError::Invalid {
            name: "wob",
            value: wob,
            accepted: "must be a finite force (e.g. \"50 kN\", \"11.2 klbf\")",
        });
    }
    let w_f = bit.wearflat_force();
    if wob <= w_f {
        return Err(OperatingPointError::NoCutting {
            wob,
            wearflat_force: w_f,
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let v0 = rotary_speed * (wob - w_f)
        / (two_pi * bit.cutting_wob_per_depth() + rigid_body_drag * rotary_speed);
    let depth = two_pi * v0 / rotary_speed;
    let (wob_bit, torque) = bit.loads(depth, rotary_speed);
    Ok(SteadyState {
        rotary_speed,
        wob,
        v0,
        depth_of_cut: depth,
        tau0: two_pi / (bit.blades as f64 * rotary_speed),
        torque,
        wob_bit,
        feed_per_radian: v0 / rotary_speed,
    })
}

/// The torque a top drive must deliver in steady drilling, T̄ + Ω∫c_t dx (the torque on
/// bit and the string's steady drag, `drag_torque`), against its limit `max_torque`: the
/// speed loop's integral holds the mean top speed at Ω, so the steady state is the ideal
/// top's as long as the motor can deliver that torque.
pub fn check_top_drive_torque(
    steady: &SteadyState,
    drag_torque: f64,
    max_torque: f64,
) -> Result<(), OperatingPointError> {
    let needed = steady.torque + drag_torque;
    if needed.abs() > max_torque {
        return Err(OperatingPointError::TopDriveStall {
            max_torque,
            needed,
            bit_torque: steady.torque,
            drag_torque,
            rotary_speed: steady.rotary_speed,
            wob: steady.wob,
        });
    }
    Ok(())
}

/// The steady state, or — when the bit does not cut (W0 ≤ aσℓ) — the idle state of
/// docs/model.md#steady-state: V0 = 0, d0 = 0, the wearflats carry the whole WOB W0 and the torque is
/// their friction ½aγμ(Ω)W0. For rate-of-penetration curves that run through W_f.
pub fn steady_or_idle(
    bit: &BitRock,
    rigid_body_drag: f64,
    rotary_speed: f64,
    wob: f64,
) -> Result<SteadyState, OperatingPointError> {
    match steady_state(bit, rigid_body_drag, rotary_speed, wob) {
        Err(OperatingPointError::NoCutting { .. }) => Ok(SteadyState {
            rotary_speed,
            wob,
            v0: 0.0,
            depth_of_cut: 0.0,
            tau0: 2.0 * std::f64::consts::PI / (bit.blades as f64 * rotary_speed),
            torque: 0.5
                * bit.radius
                * bit.bit_constant
                * bit.friction.coefficient(rotary_speed)
                * wob.max(0.0),
            wob_bit: wob,
            feed_per_radian: 0.0,
        }),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    #[test]
    fn worked_numbers_of_model_section_5() {
        // D0 bit (ℓ = 1.2 mm), Ω = 10 rad/s, W0 = 50 kN, C00 = 0:
        // d0 = 10.8601 mm, V0 = 17.2844 mm/s (62.22 m/h), τ0 = 0.157080 s, T̄ = 4010.13 N·m
        let bit = BitRock::from_params(&Params::d0());
        assert!((bit.wearflat_force() - 7776.0).abs() < 1e-6);
        let s = steady_state(&bit, 0.0, 10.0, 50e3).unwrap();
        assert!((s.depth_of_cut * 1e3 - 10.8601).abs() < 5e-5);
        assert!((s.v0 * 1e3 - 17.2844).abs() < 5e-5);
        assert!((s.v0 * 3600.0 - 62.22).abs() < 5e-3);
        assert!((s.tau0 - 0.157_080).abs() < 5e-7);
        assert!((s.torque - 4010.13).abs() < 5e-3);
        assert!((s.wob_bit - 50e3).abs() < 1e-6);
        // with C00 = 28 340 N·s/m: V0 = 17.0861 mm/s, d0 = 10.7355 mm, W̄ = W0 − C00 V0
        let s = steady_state(&bit, 28_340.0, 10.0, 50e3).unwrap();
        assert!((s.v0 * 1e3 - 17.0861).abs() < 5e-5);
        assert!((s.depth_of_cut * 1e3 - 10.7355).abs() < 5e-5);
        assert!((s.wob_bit - (50e3 - 28_340.0 * s.v0)).abs() < 1e-6);
    }

    /// The stalled top drive: refused when T̄ + drag exceeds the limit, with the key, the
    /// limit and the torque needed in the message; allowed at the limit.
    #[test]
    fn a_top_drive_below_the_steady_torque_stalls() {
        let bit = BitRock::from_params(&Params::default());
        let s = steady_state(&bit, 0.0, 10.0, 80e3).unwrap();
        let drag = 0.5 * 120.0 * 10.0;
        let needed = s.torque + drag;
        assert!(check_top_drive_torque(&s, drag, needed).is_ok());
        let e = check_top_drive_torque(&s, drag, 0.5 * needed).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("top_drive.max_torque = "), "{msg}");
        assert!(msg.contains(&format!("{needed:.1} N·m")), "{msg}");
        assert!(msg.contains(&format!("{:.1} N·m", 0.5 * needed)), "{msg}");
        assert!(matches!(e, OperatingPointError::TopDriveStall { .. }));
    }

    #[test]
    fn no_cutting_below_the_wearflat_load() {
        let bit = BitRock::from_params(&Params::default());
        let e = steady_state(&bit, 0.0, 10.0, 20e3).unwrap_err();
        assert!(matches!(e, OperatingPointError::NoCutting { .. }));
        assert!(e.to_string().contains("does not cut"), "{e}");
        assert!(steady_state(&bit, 0.0, -1.0, 50e3).is_err());
        assert!(steady_state(&bit, 0.0, 10.0, f64::NAN).is_err());
        // the idle state below W_f: no penetration, wearflat friction only; continuous at W_f
        let idle = steady_or_idle(&bit, 0.0, 10.0, 20e3).unwrap();
        assert_eq!((idle.v0, idle.depth_of_cut), (0.0, 0.0));
        let just_above =
            steady_state(&bit, 0.0, 10.0, bit.wearflat_force() * (1.0 + 1e-9)).unwrap();
        let at = steady_or_idle(&bit, 0.0, 10.0, bit.wearflat_force()).unwrap();
        assert!((at.torque - just_above.torque).abs() < 1e-6 * at.torque);
        assert!(steady_or_idle(&bit, 0.0, -1.0, 20e3).is_err());
    }
}
