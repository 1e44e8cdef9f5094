//! `drillstab response` and `drillstab tune` on the command line: the matched-termination
//! case through the whole front end, and bad input (exit 2, naming the flag, the value and
//! what is accepted).

use assert_cmd::Command;
use serde_json::Value;

fn drillstab() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

fn uniform_rod() -> String {
    format!(
        "{}/../../examples/field/uniform_rod.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// examples/field/uniform_rod.toml (one 1500 m section of 5 in × 4.276 in steel pipe)
/// undamped, under a matched top (J = 0, k_i = 0, k_p = ζ = J_p √(Gρ) computed here from
/// the file's numbers): `response --json` shows R_t(iω) = 1/(iωζ) at every frequency to
/// 1e-9, and |r| = 0. The exact route refuses the undamped set (no band), so the command
/// says so and evaluates the transfer matrices alone.
#[test]
fn response_shows_the_matched_termination() {
    let inch = 0.0254f64;
    let (od, id) = (5.0 * inch, 4.276 * inch);
    let polar = std::f64::consts::PI / 32.0 * (od.powi(4) - id.powi(4));
    let zeta = polar * (79e9f64 * 7850.0).sqrt();
    let kp = format!("top_drive.proportional_gain={zeta} N*m*s/rad");
    let out = drillstab()
        .args(["response", "--params", &uniform_rod(), "--points", "50"])
        .args(["--frequency", "0.02 Hz..40 Hz", "--json"])
        .args(["--set", "damping.model=rayleigh"])
        .args(["--set", "damping.axial_mass_rate=0"])
        .args(["--set", "damping.torsional_mass_rate=0"])
        .args(["--set", "damping.axial_stiffness_rate=0"])
        .args(["--set", "damping.torsional_stiffness_rate=0"])
        .args(["--set", "top_drive.controller=pi"])
        .args(["--set", "top_drive.inertia=0"])
        .args(["--set", &kp])
        .args(["--set", "top_drive.integral_gain=0"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("refuses"), "{stderr}");
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = doc["result"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 50);
    for row in rows {
        let w = row["frequency_rad_s"].as_f64().unwrap();
        let re = row["torsional_receptance_re_rad_N_m"].as_f64().unwrap();
        let im = row["torsional_receptance_im_rad_N_m"].as_f64().unwrap();
        // 1/(iωζ) = −i/(ωζ)
        let expected = 1.0 / (w * zeta);
        assert!(re.abs() <= 1e-9 * expected, "{w}: re {re}");
        assert!(
            (im + expected).abs() <= 1e-9 * expected,
            "{w}: im {im} vs {}",
            -expected
        );
        assert!(row["reflection_magnitude"].as_f64().unwrap() < 1e-9);
    }
}

fn refused(args: &[&str]) -> String {
    let out = drillstab().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {:?}", out);
    String::from_utf8_lossy(&out.stderr).to_string()
}

#[test]
fn bad_input_exits_2_naming_the_flag_the_value_and_what_is_accepted() {
    let e = refused(&["tune", "--speed", "120 rpm", "--kp", "-5..100"]);
    assert!(e.contains("--kp \"-5..100\"") && e.contains("> 0"), "{e}");
    let e = refused(&["tune", "--speed", "120 rpm", "--ki", "-1..100"]);
    assert!(e.contains("--ki \"-1..100\"") && e.contains("> 0"), "{e}");
    let e = refused(&["tune", "--speed", "120 rpm", "--kp", "1e5..10"]);
    assert!(
        e.contains("--kp \"1e5..10\"") && e.contains("upper end must exceed"),
        "{e}"
    );
    let e = refused(&["tune", "--speed", "5000 rpm"]);
    assert!(
        e.contains("--speed \"5000 rpm\"") && e.contains("1000 rpm"),
        "{e}"
    );
    let e = refused(&["tune", "--speed", "200 rpm..60 rpm"]);
    assert!(e.contains("--speed \"200 rpm..60 rpm\""), "{e}");
    let e = refused(&["tune", "--speed", "120 rpm", "--controller", "fuzzy"]);
    assert!(
        e.contains("--controller \"fuzzy\"") && e.contains("pi, soft-speed"),
        "{e}"
    );
    let e = refused(&["tune", "--speed", "120 rpm", "--grid", "1"]);
    assert!(e.contains("--grid 1") && e.contains("2 to 25"), "{e}");
    let e = refused(&["response", "--frequency", "10 Hz..1 Hz"]);
    assert!(
        e.contains("--frequency \"10 Hz..1 Hz\"") && e.contains("upper end"),
        "{e}"
    );
    let e = refused(&["response", "--frequency", "0 Hz..1 Hz"]);
    assert!(
        e.contains("--frequency \"0 Hz..1 Hz\"") && e.contains("above 0"),
        "{e}"
    );
    let e = refused(&["response", "--points", "1"]);
    assert!(e.contains("--points 1") && e.contains("2 to 20000"), "{e}");
}
