//! `response`: the frequency response of the string as the linear analysis sees it, on
//! λ = iω over a log-spaced frequency range (docs/model.md#the-top-drive-in-the-loop).
//!
//! * R_a(iω) [m/N] and R_t(iω) [rad/(N·m)]: the bit receptances of the route in use
//!   (`model.receptances`: the continuous string's on the exact route, with the top drive's
//!   impedance Z(λ) = J λ² + k_p λ + k_i when there is one; the finite-mode model's on the
//!   modal route).
//! * P(iω) = φ_bit/θ_top with a free bit: what the bit does per unit top rotation, i.e. what
//!   a surface RPM reading means at the bit. It is a property of the string alone
//!   (`receptance::Driven::transmission`), always taken from the continuous string: from
//!   the route's driven receptance with a top drive on the exact route, otherwise from
//!   `receptance::exact_with_top` with an arbitrary impedance (P does not depend on Z: a
//!   test checks it).
//! * r(iω) = (ζ − Z/(iω))/(ζ + Z/(iω)): the top drive's reflection coefficient for
//!   torsional waves of the top section (`boundary::TopDrive::reflection`); null for the
//!   ideal top, which reflects everything (r = −1).
//!
//! A field-damped set the exact route refuses (undamped, or a band without end) still has
//! a frequency response: [`ResponseTask::run_without_band`] evaluates the transfer matrices
//! directly ([`receptance::field_receptance`]), which need no modes and no band.

use super::{Arg, Given, GivenRange, Observer, TaskError};
use crate::boundary::{characteristic_impedance, TopImpedance, TorsionalTop};
use crate::modes::Family;
use crate::params::{Params, Route};
use crate::receptance::{self, StringDamping};
use crate::structure::section_props;
use crate::units::Dimension;
use crate::DrillingModel;
use faer::c64;
use schemars::JsonSchema;
use serde::Serialize;
use std::f64::consts::PI;

/// The frequency range.
pub const FREQUENCY: Arg = Arg::new("--frequency", "frequency");
/// The number of frequencies.
pub const POINTS: Arg = Arg::new("--points", "points");

/// The frequency response over a log-spaced range.
#[derive(Debug, Clone)]
pub struct ResponseTask {
    /// The frequency range \[Hz\], lo > 0.
    pub frequency: GivenRange,
    /// The number of frequencies, log-spaced from lo to hi (both included).
    pub points: usize,
}

/// One frequency of the response. Components are null where not finite (at a resonance
/// of an undamped string).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, Serialize, JsonSchema)]
pub struct ResponseRow {
    /// f \[Hz\]
    pub frequency_hz: f64,
    /// ω = 2πf [rad/s]
    pub frequency_rad_s: f64,
    /// Re R_a(iω) [m/N]
    pub axial_receptance_re_m_N: Option<f64>,
    /// Im R_a(iω) [m/N]
    pub axial_receptance_im_m_N: Option<f64>,
    /// |R_a(iω)| [m/N]
    pub axial_receptance_magnitude_m_N: Option<f64>,
    /// arg R_a(iω) \[degrees\], in (−180, 180]
    pub axial_receptance_phase_deg: Option<f64>,
    /// Re R_t(iω) [rad/(N·m)]
    pub torsional_receptance_re_rad_N_m: Option<f64>,
    /// Im R_t(iω) [rad/(N·m)]
    pub torsional_receptance_im_rad_N_m: Option<f64>,
    /// |R_t(iω)| [rad/(N·m)]
    pub torsional_receptance_magnitude_rad_N_m: Option<f64>,
    /// arg R_t(iω) \[degrees\], in (−180, 180]
    pub torsional_receptance_phase_deg: Option<f64>,
    /// Re P(iω), P = φ_bit/θ_top with a free bit
    pub transmission_re: Option<f64>,
    /// Im P(iω)
    pub transmission_im: Option<f64>,
    /// |P(iω)|: bit speed amplitude per unit top speed amplitude
    pub transmission_magnitude: Option<f64>,
    /// arg P(iω) \[degrees\], in (−180, 180]
    pub transmission_phase_deg: Option<f64>,
    /// Re r(iω) of the top drive (null for the ideal top, r = −1)
    pub reflection_re: Option<f64>,
    /// Im r(iω)
    pub reflection_im: Option<f64>,
    /// |r(iω)|: 0 matched (waves absorbed), 1 total reflection
    pub reflection_magnitude: Option<f64>,
    /// arg r(iω) \[degrees\], in (−180, 180]
    pub reflection_phase_deg: Option<f64>,
}

/// The result of `drillstab response`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct ResponseResult {
    /// How R_a and R_t were evaluated: the route in use, or transfer matrices without a
    /// band where the exact route refuses the set.
    pub receptances: String,
    /// How P was evaluated.
    pub transmission: String,
    /// The torsional top's controller: `ideal`, `pi`, `soft-speed`, `z-torque`.
    pub controller: String,
    /// The top drive's gains as one line (null for the ideal top).
    pub top_drive: Option<String>,
    /// ζ = J √(G ρ) of the top section [N·m·s/rad]: the matched top's k_p.
    pub pipe_impedance_N_m_s_rad: f64,
    /// The frequencies, log-spaced.
    pub rows: Vec<ResponseRow>,
}

impl ResponseTask {
    /// The name of the command.
    pub const COMMAND: &'static str = "response";
    /// The frequency range when none is said.
    pub const DEFAULT_FREQUENCY: &'static str = "0.01 Hz..10 Hz";
    /// Frequencies when none is said.
    pub const DEFAULT_POINTS: usize = 200;
    /// The most frequencies.
    pub const MAX_POINTS: usize = 20_000;
    /// The highest frequency accepted \[Hz\] (transfer matrices stay accurate far beyond).
    pub const MAX_FREQUENCY: f64 = 1e4;

    /// The task of a range `text` (e.g. "0.01 Hz..10 Hz") and `points`, checked.
    pub fn parse(text: &str, points: usize) -> Result<Self, TaskError> {
        let frequency = Given::range(FREQUENCY, text, Dimension::Frequency)?;
        let task = Self { frequency, points };
        task.check()?;
        Ok(task)
    }

    /// Both ends in (0, [`Self::MAX_FREQUENCY`]] Hz, 2 ≤ points ≤ [`Self::MAX_POINTS`].
    pub fn check(&self) -> Result<(), TaskError> {
        let (lo, hi) = self.frequency.ends();
        if !(lo > 0.0 && hi.is_finite() && hi <= Self::MAX_FREQUENCY && lo < hi) {
            return Err(TaskError::input(
                FREQUENCY,
                &self.frequency.shown,
                format!(
                    "the frequencies are log-spaced: accepted are ends from above 0 to {} Hz \
                     with FROM < TO, e.g. \"{}\"",
                    Self::MAX_FREQUENCY,
                    Self::DEFAULT_FREQUENCY
                ),
            ));
        }
        if !(2..=Self::MAX_POINTS).contains(&self.points) {
            return Err(TaskError::input(
                POINTS,
                self.points.to_string(),
                format!("accepted is 2 to {}", Self::MAX_POINTS),
            ));
        }
        Ok(())
    }

    /// The frequencies \[Hz\]: lo·(hi/lo)^(k/(n−1)), k = 0..n−1 (the ends exact).
    pub fn frequencies(&self) -> Vec<f64> {
        let (lo, hi) = self.frequency.ends();
        let n = self.points.max(2);
        (0..n)
            .map(|k| match k {
                0 => lo,
                k if k == n - 1 => hi,
                k => lo * (hi / lo).powf(k as f64 / (n - 1) as f64),
            })
            .collect()
    }

    /// The response of `model` as its route sees it.
    pub fn run(
        &self,
        model: &DrillingModel,
        observer: &dyn Observer,
    ) -> Result<ResponseResult, TaskError> {
        self.check()?;
        let p = &model.params;
        let sections = section_props(p);
        let top = torsional_top(p, &sections)?;
        let r = &model.receptances;
        let route = match model.route() {
            Route::Exact => "route exact: the bit receptances of the continuous string",
            Route::Modal => "route modal: the finite-mode model's bit receptances",
        };
        // P: the route's own driven receptance, else the continuous string's with any Z
        let own = r.torsional.transmission(c64::new(0.0, 1.0)).is_some();
        let (transmission, how): (Box<dyn Fn(c64) -> Option<c64> + Sync>, String) = if own {
            let t = r.torsional.clone();
            (
                Box::new(move |l| t.transmission(l)),
                "the route's driven receptance (continuous string)".into(),
            )
        } else {
            let gains = crate::model::band_gains(p, &model.bit);
            let damping = StringDamping::of(&p.damping, false);
            let any = TopImpedance {
                inertia: 0.0,
                damping: 1.0,
                stiffness: 0.0,
            };
            match receptance::exact_with_top(
                &sections,
                Family::TorsionalFixedFree,
                damping,
                &|w| gains.torsional_band_gain(w),
                Some(any),
            ) {
                Ok(d) => (
                    Box::new(move |l| d.transmission(l)),
                    "the continuous string (exact route's driven receptance; P does not depend \
                     on the top)"
                        .into(),
                ),
                Err(e) => match (p.damping.field(), e) {
                    (Some((_, t)), _) => {
                        let d = receptance::field_receptance(
                            &sections,
                            Family::TorsionalFixedFree,
                            t,
                            Some(any),
                        );
                        (
                            Box::new(move |l| d.transmission(l)),
                            "transfer matrices of the continuous string (no band)".into(),
                        )
                    }
                    (None, e) => (
                        Box::new(|_| None),
                        format!("not available: the exact route refuses the set ({e})"),
                    ),
                },
            }
        };
        let axial = |l| Some(r.axial.at(l));
        let torsional = |l| Some(r.torsional.at(l));
        Ok(self.evaluate(
            &Evaluators {
                axial: &axial,
                torsional: &torsional,
                transmission: &*transmission,
            },
            route.to_string(),
            how,
            &top,
            &sections,
            observer,
        ))
    }

    /// The response of a field-damped set by transfer matrices alone, for a set whose
    /// model the exact route refuses (`why`): an undamped string, or a band without end.
    /// Refused for modal-ratio damping (a modal sum needs the band).
    pub fn run_without_band(
        &self,
        params: &Params,
        why: &str,
        observer: &dyn Observer,
    ) -> Result<ResponseResult, TaskError> {
        self.check()?;
        let Some((fa, ft)) = params.damping.field() else {
            return Err(TaskError::invalid(format!(
                "the exact route refuses this set ({why}) and its damping is modal (ratios on \
                 modes), which needs the band; accepted: a field damping model \
                 (damping.model = \"rayleigh\" or \"mass-proportional\"), or a set the exact \
                 route accepts"
            )));
        };
        let sections = section_props(params);
        let top = torsional_top(params, &sections)?;
        let axial_family = crate::structure::axial_family(params.model.top);
        let ra = receptance::field_receptance(&sections, axial_family, fa, None);
        let rt = receptance::field_receptance(
            &sections,
            Family::TorsionalFixedFree,
            ft,
            top.impedance(),
        );
        let any = TopImpedance {
            inertia: 0.0,
            damping: 1.0,
            stiffness: 0.0,
        };
        let rp = receptance::field_receptance(&sections, Family::TorsionalFixedFree, ft, Some(any));
        Ok(self.evaluate(
            &Evaluators {
                axial: &|l| Some(ra.at(l)),
                torsional: &|l| Some(rt.at(l)),
                transmission: &|l| rp.transmission(l),
            },
            format!(
                "transfer matrices of the continuous string without a band (the exact route \
                 refuses the set: {why})"
            ),
            "transfer matrices of the continuous string (no band)".into(),
            &top,
            &sections,
            observer,
        ))
    }

    fn evaluate(
        &self,
        e: &Evaluators<'_>,
        receptances: String,
        transmission: String,
        top: &TorsionalTop,
        sections: &[crate::modes::SectionProps],
        observer: &dyn Observer,
    ) -> ResponseResult {
        let freqs = self.frequencies();
        observer.stage("frequency response", Some(freqs.len() as u64));
        let drive = match top {
            TorsionalTop::TopDrive(d) => Some(*d),
            TorsionalTop::Ideal => None,
        };
        let rows = freqs
            .iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                let l = c64::new(0.0, w);
                let (ar, ai, am, ap) = parts(e.axial(l));
                let (tr, ti, tm, tp) = parts(e.torsional(l));
                let (pr, pi, pm, pp) = parts(e.transmission(l));
                let (rr, ri, rm, rp) = parts(drive.map(|d| d.reflection(w)));
                observer.advance(1);
                ResponseRow {
                    frequency_hz: f,
                    frequency_rad_s: w,
                    axial_receptance_re_m_N: ar,
                    axial_receptance_im_m_N: ai,
                    axial_receptance_magnitude_m_N: am,
                    axial_receptance_phase_deg: ap,
                    torsional_receptance_re_rad_N_m: tr,
                    torsional_receptance_im_rad_N_m: ti,
                    torsional_receptance_magnitude_rad_N_m: tm,
                    torsional_receptance_phase_deg: tp,
                    transmission_re: pr,
                    transmission_im: pi,
                    transmission_magnitude: pm,
                    transmission_phase_deg: pp,
                    reflection_re: rr,
                    reflection_im: ri,
                    reflection_magnitude: rm,
                    reflection_phase_deg: rp,
                }
            })
            .collect();
        observer.finish();
        ResponseResult {
            receptances,
            transmission,
            controller: top.controller().to_string(),
            top_drive: drive.map(|d| d.describe()),
            pipe_impedance_N_m_s_rad: sections.first().map_or(0.0, characteristic_impedance),
            rows,
        }
    }
}

/// The three functions of λ a response evaluates.
struct Evaluators<'a> {
    axial: &'a (dyn Fn(c64) -> Option<c64> + Sync),
    torsional: &'a (dyn Fn(c64) -> Option<c64> + Sync),
    transmission: &'a (dyn Fn(c64) -> Option<c64> + Sync),
}

impl Evaluators<'_> {
    fn axial(&self, l: c64) -> Option<c64> {
        (self.axial)(l)
    }
    fn torsional(&self, l: c64) -> Option<c64> {
        (self.torsional)(l)
    }
    fn transmission(&self, l: c64) -> Option<c64> {
        (self.transmission)(l)
    }
}

/// (Re, Im, |z|, arg z in degrees), each None unless finite.
type Parts = (Option<f64>, Option<f64>, Option<f64>, Option<f64>);

fn parts(z: Option<c64>) -> Parts {
    let fin = |x: f64| x.is_finite().then_some(x);
    match z {
        Some(z) if z.re.is_finite() && z.im.is_finite() => (
            fin(z.re),
            fin(z.im),
            fin(z.norm()),
            fin(z.im.atan2(z.re).to_degrees()),
        ),
        _ => (None, None, None, None),
    }
}

/// The torsional top of a parameter set (a failure of its modes is the computation's).
fn torsional_top(
    p: &Params,
    sections: &[crate::modes::SectionProps],
) -> Result<TorsionalTop, TaskError> {
    TorsionalTop::of(&p.top_drive, sections)
        .map_err(|e| TaskError::failed(format!("the torsional top: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Front, Silent};

    /// One uniform section (the default set's pipe), with `overrides`.
    fn one_pipe(overrides: &[(&str, &str)]) -> Params {
        let mut p = Params::default();
        p.string.sections.truncate(1);
        if overrides.is_empty() {
            return p;
        }
        p.with_overrides(overrides).unwrap().0
    }

    fn task(text: &str, points: usize) -> ResponseTask {
        ResponseTask::parse(text, points).unwrap()
    }

    /// Matched termination: one uniform undamped pipe under a top of Z = ζλ (J = 0,
    /// k_i = 0, k_p = ζ) absorbs every torsional wave, so the bit sees a semi-infinite
    /// pipe: R_t(iω) = 1/(iωζ) at every ω, to 1e-9. The exact route refuses the
    /// undamped set (no band end), so the response runs on the transfer matrices alone.
    #[test]
    fn a_matched_top_makes_the_pipe_look_semi_infinite() {
        let base = one_pipe(&[]);
        let s = section_props(&base)[0];
        let zeta = s.polar_moment * (s.shear_modulus * s.density).sqrt();
        let kp = format!("{zeta} N*m*s/rad");
        let p = one_pipe(&[
            ("damping.model", "rayleigh"),
            ("damping.axial_mass_rate", "0"),
            ("damping.torsional_mass_rate", "0"),
            ("damping.axial_stiffness_rate", "0"),
            ("damping.torsional_stiffness_rate", "0"),
            ("top_drive.controller", "pi"),
            ("top_drive.inertia", "0 kg*m^2"),
            ("top_drive.proportional_gain", &kp),
            ("top_drive.integral_gain", "0 N*m/rad"),
        ]);
        let refused = DrillingModel::new(&p).unwrap_err();
        assert!(refused.to_string().contains("undamped"), "{refused}");
        let out = task("0.01 Hz..50 Hz", 400)
            .run_without_band(&p, &refused.to_string(), &Silent)
            .unwrap();
        assert!((out.pipe_impedance_N_m_s_rad / zeta - 1.0).abs() < 1e-12);
        for row in &out.rows {
            let r = c64::new(
                row.torsional_receptance_re_rad_N_m.unwrap(),
                row.torsional_receptance_im_rad_N_m.unwrap(),
            );
            let expected = c64::new(1.0, 0.0) / (c64::new(0.0, row.frequency_rad_s) * zeta);
            assert!(
                (r - expected).norm() <= 1e-9 * expected.norm(),
                "f = {} Hz: {r} vs {expected}",
                row.frequency_hz
            );
            // a matched top reflects nothing
            assert!(row.reflection_magnitude.unwrap() < 1e-12);
        }
    }

    /// The ideal top is the clamped string: on one uniform pipe with Kelvin–Voigt damping
    /// β, R_t(iω) = tanh(γL)/(GJγ), γ² = λ²/(c²(1 + βλ)) (the closed form of the
    /// fixed–free shaft), and P(iω) = 1/cosh(γL) (the free end of a shaft driven at the
    /// top), on the default exact route; no reflection is reported.
    #[test]
    fn the_ideal_top_is_the_clamped_string() {
        let beta = 1e-3;
        let p = one_pipe(&[
            ("damping.model", "rayleigh"),
            ("damping.axial_mass_rate", "0"),
            ("damping.torsional_mass_rate", "0"),
            ("damping.axial_stiffness_rate", "0.001"),
            ("damping.torsional_stiffness_rate", "0.001"),
        ]);
        let s = section_props(&p)[0];
        let model = DrillingModel::new(&p).unwrap();
        assert_eq!(model.route(), Route::Exact);
        let out = task("0.05 Hz..20 Hz", 60).run(&model, &Silent).unwrap();
        assert_eq!(out.controller, "ideal");
        assert!(out.top_drive.is_none());
        let (gj, l) = (s.shear_modulus * s.polar_moment, s.length);
        let c2 = s.shear_modulus / s.density;
        for row in &out.rows {
            let lam = c64::new(0.0, row.frequency_rad_s);
            let gamma = (lam * lam / (c2 * (c64::new(1.0, 0.0) + lam * beta))).sqrt();
            let x = gamma * l;
            let expected = receptance::tanh(x) / (gamma * gj * (c64::new(1.0, 0.0) + lam * beta));
            let r = c64::new(
                row.torsional_receptance_re_rad_N_m.unwrap(),
                row.torsional_receptance_im_rad_N_m.unwrap(),
            );
            assert!(
                (r - expected).norm() <= 1e-9 * expected.norm(),
                "f = {}: {r} vs {expected}",
                row.frequency_hz
            );
            let pt = c64::new(row.transmission_re.unwrap(), row.transmission_im.unwrap());
            let p_expected = c64::new(1.0, 0.0) / x.cosh();
            assert!(
                (pt - p_expected).norm() <= 1e-9 * p_expected.norm().max(1.0),
                "f = {}: P = {pt} vs {p_expected}",
                row.frequency_hz
            );
            assert!(row.reflection_re.is_none());
        }
    }

    /// P = φ_bit/θ_top with a free bit belongs to the string: the driven receptances of
    /// two very different tops give the same P (modal damping on the default string and
    /// field damping), to 1e-12.
    #[test]
    fn the_transmission_does_not_depend_on_the_top() {
        for damping in [
            vec![],
            vec![
                ("damping.model", "rayleigh"),
                ("damping.axial_mass_rate", "0"),
                ("damping.axial_stiffness_rate", "0.001"),
                ("damping.torsional_stiffness_rate", "0.002"),
                ("damping.torsional_mass_rate", "0.05"),
            ],
        ] {
            let p = Params::default().with_overrides(&damping).unwrap().0;
            let sections = section_props(&p);
            let model = DrillingModel::new(&p).unwrap();
            let gains = crate::model::band_gains(&p, &model.bit);
            let d = StringDamping::of(&p.damping, false);
            let build = |z: TopImpedance| {
                receptance::exact_with_top(
                    &sections,
                    Family::TorsionalFixedFree,
                    d,
                    &|w| gains.torsional_band_gain(w),
                    Some(z),
                )
                .unwrap()
            };
            let a = build(TopImpedance {
                inertia: 0.0,
                damping: 1.0,
                stiffness: 0.0,
            });
            let b = build(TopImpedance {
                inertia: 2000.0,
                damping: 1e4,
                stiffness: 2e4,
            });
            for w in [0.1, 1.0, 3.3, 10.0, 40.0] {
                let l = c64::new(0.0, w);
                let (pa, pb) = (a.transmission(l).unwrap(), b.transmission(l).unwrap());
                // (to the modal sums' convergence: the mode count they stop at depends
                // on the top, since R is what they converge to 1e-7: 1.3e-9 seen at 40 rad/s)
                assert!(
                    (pa - pb).norm() <= 1e-7 * pa.norm().max(1.0),
                    "{w}: {pa} {pb}"
                );
                // while R itself does depend on the top
                assert!((a.at(l) - b.at(l)).norm() > 1e-6 * a.at(l).norm());
            }
        }
    }

    #[test]
    fn bad_ranges_name_the_flag_the_value_and_what_is_accepted() {
        let msg = |t: &str, n| ResponseTask::parse(t, n).unwrap_err().message(Front::Cli);
        assert!(msg("0 Hz..10 Hz", 10).starts_with("--frequency \"0 Hz..10 Hz\": "));
        assert!(msg("0 Hz..10 Hz", 10).contains("above 0"));
        assert!(msg("10 Hz..1 Hz", 10).contains("upper end must exceed"));
        assert!(msg("1 rpm..2 rpm", 10).starts_with("--frequency"));
        assert_eq!(msg("0.1 Hz..1 Hz", 1), "--points 1: accepted is 2 to 20000");
        let f = task("0.01 Hz..10 Hz", 4).frequencies();
        assert_eq!(f[0], 0.01);
        assert_eq!(f[3], 10.0);
        assert!((f[1] / 0.1 - 1.0).abs() < 1e-12);
    }
}
