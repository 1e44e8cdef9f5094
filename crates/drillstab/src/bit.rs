//! Bit–rock interaction: cutting and wearflat forces, velocity-weakening friction
//! (docs/model.md#bit-rock-law; Detournay & Defourny 1992, Richard, Germay & Detournay 2007).

use crate::params::{Friction, FrictionActsOn, FrictionLaw, Params};

/// The friction law μ(ω) and its slope belong to the bit: the parameter layer only reads
/// the law's name and constants (docs/model.md#velocity-weakening-friction). A new law is a
/// name in `params::FrictionLaw` and an arm of each function here.
impl Friction {
    /// μ(ω) for the bit speed magnitude ω = |ω_b| [rad/s] (docs/model.md#velocity-weakening-friction).
    pub fn coefficient(&self, omega: f64) -> f64 {
        let w = omega.abs();
        let dmu = self.static_coefficient - self.kinetic_coefficient;
        match self.law {
            FrictionLaw::Exponential => self.kinetic_coefficient + dmu * (-self.decay * w).exp(),
            FrictionLaw::Gaussian => {
                self.kinetic_coefficient + dmu * (-(w / self.decay).powi(2)).exp()
            }
            FrictionLaw::Constant => self.kinetic_coefficient,
        }
    }

    /// dμ/dω at ω > 0 [s/rad] (docs/model.md#velocity-weakening-friction); negative under velocity weakening.
    pub fn slope(&self, omega: f64) -> f64 {
        let dmu = self.static_coefficient - self.kinetic_coefficient;
        match self.law {
            FrictionLaw::Exponential => -self.decay * dmu * (-self.decay * omega).exp(),
            FrictionLaw::Gaussian => {
                let x = omega / self.decay;
                -2.0 * x / self.decay * dmu * (-x * x).exp()
            }
            FrictionLaw::Constant => 0.0,
        }
    }
}

/// The bit–rock law of one bit in one rock, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct BitRock {
    /// a \[m\]
    pub radius: f64,
    /// N
    pub blades: u32,
    /// ε \[Pa\]
    pub intrinsic_specific_energy: f64,
    /// ζ [-]
    pub cutting_force_ratio: f64,
    /// σ \[Pa\]
    pub contact_strength: f64,
    /// ℓ \[m\], total over the blades
    pub wearflat_length: f64,
    /// γ [-]
    pub bit_constant: f64,
    /// μ(ω_b) and what it acts on (docs/model.md#velocity-weakening-friction)
    pub friction: Friction,
}

impl BitRock {
    /// The bit–rock constants of a parameter set (SI).
    pub fn from_params(p: &Params) -> Self {
        Self {
            radius: p.bit.radius,
            blades: p.bit.blades,
            intrinsic_specific_energy: p.rock.intrinsic_specific_energy,
            cutting_force_ratio: p.rock.cutting_force_ratio,
            contact_strength: p.rock.contact_strength,
            wearflat_length: p.rock.wearflat_length,
            bit_constant: p.rock.bit_constant,
            friction: p.friction.clone(),
        }
    }

    /// W_f = a σ ℓ \[N\], the wearflat force while in contact: the WOB below which the bit
    /// does not cut.
    pub fn wearflat_force(&self) -> f64 {
        self.radius * self.contact_strength * self.wearflat_length
    }

    /// a ζ ε [N/m]: cutting WOB per unit depth of cut per revolution, W_c = aζε d.
    pub fn cutting_wob_per_depth(&self) -> f64 {
        self.radius * self.cutting_force_ratio * self.intrinsic_specific_energy
    }

    /// ½ a² ε [N·m/m]: cutting torque per unit depth, T_c = ½a²ε d.
    pub fn cutting_torque_per_depth(&self) -> f64 {
        0.5 * self.radius * self.radius * self.intrinsic_specific_energy
    }

    /// k_w = N a ζ ε [N/m] (docs/model.md#linearisation).
    pub fn axial_cutting_stiffness(&self) -> f64 {
        self.blades as f64 * self.cutting_wob_per_depth()
    }

    /// Bit forces for depth of cut d ≥ 0 per revolution and bit speed ω_b, in contact:
    /// (W, T) with W = aζεd + aσℓ and T = ½a²εd + ½aγμ(ω_b)·(W_f or W)·sgn(ω_b).
    pub fn loads(&self, depth_of_cut: f64, bit_speed: f64) -> (f64, f64) {
        let d = depth_of_cut.max(0.0);
        let w_f = self.wearflat_force();
        let wob = self.cutting_wob_per_depth() * d + w_f;
        let normal = self.friction_normal(w_f, wob);
        let friction =
            self.friction_torque(self.friction.coefficient(bit_speed), normal, bit_speed);
        (wob, self.cutting_torque_per_depth() * d + friction)
    }

    /// ½aγ \[m\]: the friction torque per unit friction coefficient and normal force,
    /// T_f = ½aγ μ N_f.
    pub fn friction_arm(&self) -> f64 {
        0.5 * self.radius * self.bit_constant
    }

    /// N_f, the normal force friction acts on: the wearflat force W_f, or the whole WOB
    /// W with `friction.acts_on = total-wob`.
    pub fn friction_normal(&self, wearflat: f64, wob: f64) -> f64 {
        match self.friction.acts_on {
            FrictionActsOn::Wearflat => wearflat,
            FrictionActsOn::TotalWob => wob,
        }
    }

    /// T_f = ½aγ μ N_f sgn(ω_b): the friction torque at coefficient μ, normal force N_f
    /// and bit speed ω_b.
    pub fn friction_torque(&self, mu: f64, normal: f64, bit_speed: f64) -> f64 {
        self.friction_arm() * mu * normal * bit_speed.signum()
    }

    /// The loads of the simulation's contact law at depth of cut d (docs/model.md#contact-loss-and-stick):
    /// off bottom (d ≤ 0) everything is 0; in contact the wearflat force rises linearly over
    /// the regularisation length δ_d, W_f = aσℓ min(d/δ_d, 1), and
    /// W = aζε d + W_f, T_c = ½a²ε d, N_f = W_f (or W, total-WOB friction).
    /// For d ≥ δ_d this is [`BitRock::loads`].
    pub fn contact_loads(&self, depth_of_cut: f64, smoothing: f64) -> ContactLoads {
        let d = depth_of_cut;
        if d <= 0.0 {
            return ContactLoads::default();
        }
        let w_f = self.wearflat_force() * (d / smoothing).min(1.0);
        let wob = self.cutting_wob_per_depth() * d + w_f;
        ContactLoads {
            wob,
            cutting_torque: self.cutting_torque_per_depth() * d,
            friction_normal: self.friction_normal(w_f, wob),
        }
    }

    /// Torque on a sliding bit (ω_b ≠ 0) at friction coefficient μ:
    /// T = T_c ·𝟙(ω_b > 0) + ½aγ μ N_f sgn(ω_b) (the cutters cut only turning forward).
    pub fn sliding_torque(&self, c: &ContactLoads, mu: f64, bit_speed: f64) -> f64 {
        let cutting = if bit_speed > 0.0 {
            c.cutting_torque
        } else {
            0.0
        };
        cutting + self.friction_torque(mu, c.friction_normal, bit_speed)
    }

    /// The torques that can hold a bit at rest (Karnopp stick interval):
    /// [−½aγμ_s N_f, T_c + ½aγμ_s N_f] with μ_s = μ(0).
    pub fn stick_interval(&self, c: &ContactLoads) -> (f64, f64) {
        let static_friction =
            self.friction_arm() * self.friction.coefficient(0.0) * c.friction_normal;
        (-static_friction, c.cutting_torque + static_friction)
    }

    /// Coefficients of the linearized bit loads about a steady state with bit speed Ω
    /// and bit WOB W̄ (docs/model.md#linearisation for the total-WOB variant):
    /// δW = k_w s̃, δT = k_T s̃ + c_μ φ̇_b.
    pub fn linear_coefficients(&self, speed: f64, wob_bit: f64) -> LinearBitCoefficients {
        let n = self.blades as f64;
        let k_w = self.axial_cutting_stiffness();
        let k_cut = n * self.cutting_torque_per_depth();
        let half_a_gamma = 0.5 * self.radius * self.bit_constant;
        match self.friction.acts_on {
            FrictionActsOn::Wearflat => LinearBitCoefficients {
                k_w,
                k_t: k_cut,
                c_mu: half_a_gamma * self.wearflat_force() * self.friction.slope(speed),
            },
            FrictionActsOn::TotalWob => LinearBitCoefficients {
                k_w,
                k_t: k_cut + half_a_gamma * self.friction.coefficient(speed) * k_w,
                c_mu: half_a_gamma * wob_bit * self.friction.slope(speed),
            },
        }
    }
}

impl BitRock {
    /// How strongly the bit loops amplify the string's receptances, for every steady state
    /// with a bit WOB up to `wob_ceiling` (the band of the exact route, `receptance`):
    /// axial 2k_w (|1 − e^{−λτ0}| ≤ 2), torsional 2 r_max k_T with r_max = d0/(2π) at the
    /// ceiling, friction max |c_μ| over the speeds 10⁻³…10³ rad/s.
    pub fn loop_gains(&self, wob_ceiling: f64) -> crate::receptance::LoopGains {
        let d_max = ((wob_ceiling - self.wearflat_force()) / self.cutting_wob_per_depth()).max(0.0);
        let r_max = d_max / (2.0 * std::f64::consts::PI);
        let at = |w: f64| self.linear_coefficients(w, wob_ceiling.max(self.wearflat_force()));
        let friction = (0..=120)
            .map(|i| at(10f64.powf(-3.0 + 0.05 * i as f64)).c_mu.abs())
            .fold(0.0, f64::max);
        let c = at(1.0);
        crate::receptance::LoopGains {
            axial: 2.0 * c.k_w,
            torsional: 2.0 * r_max * c.k_t,
            friction,
        }
    }
}

/// The bit loads of the simulation's contact law at one depth of cut
/// ([`BitRock::contact_loads`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactLoads {
    /// W \[N\]
    pub wob: f64,
    /// T_c = ½a²ε d [N·m], the cutting torque when turning forward
    pub cutting_torque: f64,
    /// N_f \[N\], the normal force of the friction torque
    pub friction_normal: f64,
}

/// δW = k_w s̃, δT = k_T s̃ + c_μ φ̇_b (docs/model.md#linearisation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearBitCoefficients {
    /// [N/m]
    pub k_w: f64,
    /// \[N\] (torque per metre of s̃)
    pub k_t: f64,
    /// [N·m·s/rad], negative under velocity weakening
    pub c_mu: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FrictionLaw;

    fn default_bit() -> BitRock {
        BitRock::from_params(&Params::default())
    }

    #[test]
    fn default_bit_constants_match_model_section_10() {
        let b = default_bit();
        // aσℓ = 0.108·60e6·3.5e-3 = 22 680 N; k_w = 4·0.108·0.6·60e6 = 1.5552e7 N/m
        assert!((b.wearflat_force() - 22_680.0).abs() < 1e-6);
        assert!((b.axial_cutting_stiffness() - 1.5552e7).abs() < 1e-3);
        assert!((b.cutting_wob_per_depth() - 3.888e6).abs() < 1e-4);
        let c = b.linear_coefficients(10.0, 50e3);
        assert!((c.k_t - 1.39968e6).abs() < 1e-3);
        // K_f = ½a²γσℓ = 1224.72 N·m; c_μ = K_f μ'(Ω), μ' = −γ_v(μ_s − μ_c)e^{−γ_vΩ}
        let mu_prime = -0.15 * 0.4 * (-0.15f64 * 10.0).exp();
        assert!((c.c_mu - 1224.72 * mu_prime).abs() < 1e-9);
    }

    #[test]
    fn friction_slope_is_the_derivative_of_the_law() {
        for law in [
            FrictionLaw::Exponential,
            FrictionLaw::Gaussian,
            FrictionLaw::Constant,
        ] {
            let f = Friction {
                law,
                static_coefficient: 0.9,
                kinetic_coefficient: 0.5,
                decay: 0.7,
                acts_on: FrictionActsOn::Wearflat,
            };
            for &w in &[0.3, 1.0, 4.0] {
                let h = 1e-6;
                let fd = (f.coefficient(w + h) - f.coefficient(w - h)) / (2.0 * h);
                assert!((fd - f.slope(w)).abs() < 1e-8, "{law:?} at {w}");
            }
            assert!(
                (f.coefficient(0.0)
                    - if law == FrictionLaw::Constant {
                        0.5
                    } else {
                        0.9
                    })
                .abs()
                    < 1e-15
            );
        }
    }

    #[test]
    fn contact_law_is_the_steady_law_beyond_the_smoothing_length() {
        for acts_on in [FrictionActsOn::Wearflat, FrictionActsOn::TotalWob] {
            let mut b = default_bit();
            b.friction.acts_on = acts_on;
            let (delta, w) = (1e-4, 7.5);
            for d in [1e-4, 3e-3, 0.02] {
                let c = b.contact_loads(d, delta);
                let (wob, torque) = b.loads(d, w);
                assert_eq!(c.wob, wob);
                assert_eq!(b.sliding_torque(&c, b.friction.coefficient(w), w), torque);
            }
            // half the smoothing length: half the wearflat force; off bottom: nothing
            let c = b.contact_loads(0.5 * delta, delta);
            let w_f = 0.5 * b.wearflat_force();
            assert!((c.wob - (b.cutting_wob_per_depth() * 0.5 * delta + w_f)).abs() < 1e-9);
            assert_eq!(b.contact_loads(-1e-5, delta), ContactLoads::default());
            let (lo, hi) = b.stick_interval(&c);
            let mu_s = b.friction.coefficient(0.0);
            assert!((-lo - b.friction_arm() * mu_s * c.friction_normal).abs() < 1e-12);
            assert!((hi - c.cutting_torque + lo).abs() < 1e-9);
            // backwards: friction only, reversed
            let t_back = b.sliding_torque(&c, 0.6, -1.0);
            assert!((t_back + b.friction_arm() * 0.6 * c.friction_normal).abs() < 1e-12);
        }
    }

    #[test]
    fn total_wob_variant_linearizes_its_own_loads() {
        // finite differences of T(d, ω) = ½a²εd + ½aγμ(ω)(aζεd + aσℓ)
        let mut b = default_bit();
        b.friction.acts_on = FrictionActsOn::TotalWob;
        let (d0, w0) = (0.01, 12.0);
        let (wob, _) = b.loads(d0, w0);
        let c = b.linear_coefficients(w0, wob);
        let h = 1e-7;
        let dt_dd = (b.loads(d0 + h, w0).1 - b.loads(d0 - h, w0).1) / (2.0 * h);
        let dt_dw = (b.loads(d0, w0 + h).1 - b.loads(d0, w0 - h).1) / (2.0 * h);
        // s̃ is per-blade advance: d = N s̃
        assert!((dt_dd * b.blades as f64 - c.k_t).abs() < 1e-3 * c.k_t);
        assert!((dt_dw - c.c_mu).abs() < 1e-6 * c.c_mu.abs());
    }
}
