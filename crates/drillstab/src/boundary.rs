//! The torsional top of the string: an ideal speed source, or a top drive under a speed
//! controller (docs/model.md#the-top-drive-in-the-loop).
//!
//! Every route sees the torsional top through one function, its **impedance**
//! Z(λ) [N·m/rad]: the torque the top exerts against a perturbation of the top rotation,
//! T_top = −Z(λ) φ_top in the Laplace domain. The ideal speed source is Z = ∞ (a clamped top
//! for every perturbation, today's model). A top drive of inertia J_td under the speed loop
//!
//! ```text
//! J_td φ̈_top = T_motor − T_string,   T_motor = k_p (Ω − φ̇_top) + k_i ∫(Ω − φ̇_top) dt
//! ```
//!
//! gives, for the perturbation, Z(λ) = J_td λ² + k_p λ + k_i: a mass, a dashpot and a spring
//! to the ground at the top of the string. The integral action holds the mean top speed at
//! the set point Ω, so the steady state is the one of the ideal top.
//!
//! The controllers:
//! * `pi`: the gains as given (defaults [`DEFAULT_PROPORTIONAL_GAIN`],
//!   [`DEFAULT_INTEGRAL_GAIN`]: a stiff field speed loop).
//! * `soft-speed` (Kyllingstad & Nessjøen 2009, SPE 119660, the SoftSpeed principle): the
//!   top's mobility at the tuning frequency ω_s is made real and equal to the pipe's
//!   characteristic impedance ζ = J_p √(G_p ρ_p) (J_p, G_p, ρ_p of the top section):
//!   k_p = ζ, k_i = J_td ω_s², so that Z(iω_s)/(iω_s) = ζ and torsional waves arriving at
//!   ω_s are absorbed, not reflected. ω_s defaults to the first torsional frequency of the
//!   string on a clamped top (the stick-slip frequency).
//! * `z-torque` (the torque-feedback class, Dwars 2015, SPE/IADC 173037, Z-Torque): the
//!   measured string torque, high-pass filtered at ω_c, lowers the speed set point,
//!   ω_ref = Ω − HP(T_string)/ζ. With a stiff inner speed loop the top follows ω_ref, so it
//!   presents Z(λ) = ζ(λ + ω_c): a matched dashpot ζ, and the weak spring ζ ω_c that
//!   holds the mean speed; J_td drops out. We take ω_c = ω_s/10, which keeps the
//!   reflection at ω_s below 5 % (|r| = ω_c/√(4ω_s² + ω_c²)).
//!
//! The reflection coefficient of a top of impedance Z for torsional waves of the pipe is
//! r(iω) = (ζ − Z/(iω))/(ζ + Z/(iω)): −1 for the ideal top, 0 for a matched one.

use crate::modes::{Family, ModeSet, ModesError, SectionProps};
use crate::params::{self, Controller};
use faer::c64;

/// Default J_td [kg·m²]: a top drive with its gearbox referred to the string (our choice;
/// 1 000–3 000 kg·m² is the range quoted for field top drives).
pub const DEFAULT_INERTIA: f64 = 2000.0;
/// Default k_p [N·m·s/rad] of `pi`: a stiff field speed loop, k_p/J_td = 5 1/s.
pub const DEFAULT_PROPORTIONAL_GAIN: f64 = 10_000.0;
/// Default k_i [N·m/rad] of `pi`: √(k_i/J_td) = 3.2 rad/s, loop damping ratio 0.79.
pub const DEFAULT_INTEGRAL_GAIN: f64 = 20_000.0;
/// Default motor torque limit [N·m] (a 60 kN·m top drive).
pub const DEFAULT_MAX_TORQUE: f64 = 60_000.0;
/// ω_c/ω_s of the z-torque law's high-pass corner.
pub const Z_TORQUE_CORNER: f64 = 0.1;

/// Z(λ) = J λ² + c λ + k of a top end [N·m/rad]: mass, dashpot and spring to the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopImpedance {
    /// J [kg·m²]
    pub inertia: f64,
    /// c [N·m·s/rad]
    pub damping: f64,
    /// k [N·m/rad]
    pub stiffness: f64,
}

impl TopImpedance {
    /// Z(λ).
    pub fn at(&self, lambda: c64) -> c64 {
        lambda * lambda * self.inertia + lambda * self.damping + c64::new(self.stiffness, 0.0)
    }
}

/// A top drive resolved for one string: its controller, gains and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopDrive {
    /// The controller.
    pub controller: Controller,
    /// Z(λ) of the top.
    pub impedance: TopImpedance,
    /// The motor torque limit [N·m].
    pub max_torque: f64,
    /// ω_s [rad/s] for soft-speed and z-torque (None for `pi`).
    pub tuning_frequency: Option<f64>,
    /// ζ = J_p √(G_p ρ_p) of the top section [N·m·s/rad].
    pub pipe_impedance: f64,
}

/// The torsional top boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TorsionalTop {
    /// The rotary speed imposed exactly (a clamped top for perturbations).
    Ideal,
    /// A top drive under a speed controller.
    TopDrive(TopDrive),
}

/// ζ = J √(G ρ) [N·m·s/rad] of a section: the torque per unit angular velocity of a
/// torsional wave travelling in it.
pub fn characteristic_impedance(s: &SectionProps) -> f64 {
    s.polar_moment * (s.shear_modulus * s.density).sqrt()
}

/// The first torsional natural frequency of the string on a clamped top [rad/s].
pub fn first_torsional_frequency(sections: &[SectionProps]) -> Result<f64, ModesError> {
    let set = ModeSet::compute(sections, Family::TorsionalFixedFree, 1)?;
    Ok(set.modes.first().map_or(0.0, |m| m.omega))
}

impl TorsionalTop {
    /// The top of a parameter set's `[top_drive]` on the string `sections` (top to bit).
    pub fn of(t: &params::TopDrive, sections: &[SectionProps]) -> Result<Self, ModesError> {
        let Some(pipe) = sections.first() else {
            return Ok(TorsionalTop::Ideal);
        };
        let zeta = characteristic_impedance(pipe);
        let inertia = t.inertia.unwrap_or(DEFAULT_INERTIA);
        let tuning = || -> Result<f64, ModesError> {
            match t.tuning_frequency {
                Some(f) => Ok(2.0 * std::f64::consts::PI * f),
                None => first_torsional_frequency(sections),
            }
        };
        let (impedance, tuning_frequency) = match t.controller {
            Controller::Ideal => return Ok(TorsionalTop::Ideal),
            Controller::Pi => (
                TopImpedance {
                    inertia,
                    damping: t.proportional_gain.unwrap_or(DEFAULT_PROPORTIONAL_GAIN),
                    stiffness: t.integral_gain.unwrap_or(DEFAULT_INTEGRAL_GAIN),
                },
                None,
            ),
            Controller::SoftSpeed => {
                let w = tuning()?;
                let z = TopImpedance {
                    inertia,
                    damping: zeta,
                    stiffness: inertia * w * w,
                };
                (z, Some(w))
            }
            Controller::ZTorque => {
                let w = tuning()?;
                let z = TopImpedance {
                    inertia: 0.0,
                    damping: zeta,
                    stiffness: zeta * Z_TORQUE_CORNER * w,
                };
                (z, Some(w))
            }
        };
        Ok(TorsionalTop::TopDrive(TopDrive {
            controller: t.controller,
            impedance,
            max_torque: t.max_torque.unwrap_or(DEFAULT_MAX_TORQUE),
            tuning_frequency,
            pipe_impedance: zeta,
        }))
    }

    /// Z(λ) of the top, None for the ideal (clamped) top.
    pub fn impedance(&self) -> Option<TopImpedance> {
        match self {
            TorsionalTop::Ideal => None,
            TorsionalTop::TopDrive(d) => Some(d.impedance),
        }
    }

    /// The controller's name.
    pub fn controller(&self) -> Controller {
        match self {
            TorsionalTop::Ideal => Controller::Ideal,
            TorsionalTop::TopDrive(d) => d.controller,
        }
    }
}

impl TopDrive {
    /// The reflection coefficient r(iω) = (ζ − Z/(iω))/(ζ + Z/(iω)) of the top for
    /// torsional waves of the top section (ω > 0).
    pub fn reflection(&self, omega: f64) -> c64 {
        let lambda = c64::new(0.0, omega);
        let mobility = self.impedance.at(lambda) / lambda;
        let z = c64::new(self.pipe_impedance, 0.0);
        (z - mobility) / (z + mobility)
    }

    /// One line for outputs: the controller and its gains.
    pub fn describe(&self) -> String {
        let z = self.impedance;
        let tuned = self
            .tuning_frequency
            .map(|w| format!(", tuned at {:.4} Hz", w / (2.0 * std::f64::consts::PI)))
            .unwrap_or_default();
        format!(
            "{}: J_td = {} kg·m², k_p = {:.6e} N·m·s/rad, k_i = {:.6e} N·m/rad{tuned} \
             (pipe impedance ζ = {:.6e} N·m·s/rad)",
            self.controller, z.inertia, z.damping, z.stiffness, self.pipe_impedance
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pipe() -> SectionProps {
        let (od, id) = (0.127f64, 0.1086f64);
        SectionProps {
            length: 1000.0,
            area: std::f64::consts::FRAC_PI_4 * (od * od - id * id),
            polar_moment: std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4)),
            youngs_modulus: 210e9,
            shear_modulus: 79e9,
            density: 7850.0,
        }
    }

    fn given(controller: Controller) -> params::TopDrive {
        params::TopDrive {
            controller,
            ..Default::default()
        }
    }

    /// Soft-speed: the mobility Z(iω)/(iω) at the tuning frequency is ζ, so r(iω_s) = 0;
    /// the ideal top has no impedance; a stiff PI reflects almost everything (r ≈ −1).
    #[test]
    fn soft_speed_absorbs_at_its_tuning_frequency() {
        let s = [pipe()];
        let w1 = first_torsional_frequency(&s).unwrap();
        // one uniform clamped-free shaft: ω_1 = (π/2) c/L
        let c = (79e9f64 / 7850.0).sqrt();
        assert!((w1 - std::f64::consts::FRAC_PI_2 * c / 1000.0).abs() < 1e-9 * w1);
        let TorsionalTop::TopDrive(soft) =
            TorsionalTop::of(&given(Controller::SoftSpeed), &s).unwrap()
        else {
            panic!("not a top drive")
        };
        assert_eq!(soft.tuning_frequency, Some(w1));
        assert!(soft.reflection(w1).norm() < 1e-12);
        assert!(soft.reflection(3.0 * w1).norm() > 0.1);
        assert_eq!(
            TorsionalTop::of(&given(Controller::Ideal), &s).unwrap(),
            TorsionalTop::Ideal
        );
        let TorsionalTop::TopDrive(pi) = TorsionalTop::of(&given(Controller::Pi), &s).unwrap()
        else {
            panic!("not a top drive")
        };
        assert!(
            (pi.reflection(w1) + 1.0).norm() < 0.05,
            "{}",
            pi.reflection(w1)
        );
    }

    /// Z-torque: a matched dashpot with the weak spring of the high-pass corner; the
    /// reflection at the tuning frequency is ω_c/√(4ω_s² + ω_c²) < 5 %.
    #[test]
    fn z_torque_is_a_matched_dashpot() {
        let s = [pipe()];
        let TorsionalTop::TopDrive(z) = TorsionalTop::of(&given(Controller::ZTorque), &s).unwrap()
        else {
            panic!("not a top drive")
        };
        let w = z.tuning_frequency.unwrap();
        let r = z.reflection(w).norm();
        let wc = Z_TORQUE_CORNER * w;
        assert!(
            (r - wc / (4.0 * w * w + wc * wc).sqrt()).abs() < 1e-12,
            "{r}"
        );
        assert!(r < 0.05);
        assert_eq!(z.impedance.inertia, 0.0);
        assert!((z.impedance.damping - characteristic_impedance(&s[0])).abs() < 1e-12);
    }
}
