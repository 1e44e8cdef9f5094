//! `drillstab wob-limit` and `drillstab threshold` end to end.

use assert_cmd::Command;
use serde_json::Value;

fn drillstab() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

fn json(args: &[&str]) -> Value {
    let out = drillstab()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn wob_limit_json_has_one_object_per_speed() {
    let v = json(&[
        "wob-limit",
        "--speed",
        "8 rad/s",
        "--speed",
        "150 rpm..250 rpm",
        "--points",
        "3",
        "--json",
    ]);
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 4);
    assert!(a[0]["wob_max"].is_null());
    assert_eq!(a[0]["status"], "unstable-at-every-wob");
    assert_eq!(a[0]["dominant"], "axial");
    for o in &a[1..] {
        let w = o["wob_max"].as_f64().unwrap();
        assert!((100e3..200e3).contains(&w), "{o}");
        assert_eq!(o["dominant"], "torsional");
        assert_eq!(o["method"], "characteristic+sdm");
        assert!(o["frequency"].as_f64().unwrap() > 0.0);
    }
    let rpm = a[2]["speed_rpm"].as_f64().unwrap();
    assert!((rpm - 200.0).abs() < 1e-9);
    let rad_s = a[2]["speed_rad_s"].as_f64().unwrap();
    assert!((rad_s - 200.0 * std::f64::consts::PI / 30.0).abs() < 1e-12);
}

#[test]
fn wob_limit_table_shows_units() {
    let out = drillstab()
        .args(["wob-limit", "--speed", "20 rad/s"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("[kN]") && text.contains("[rpm]"), "{text}");
    assert!(text.contains("170.5"), "{text}");
}

#[test]
fn threshold_json_names_the_mechanism() {
    let v = json(&["threshold", "--json"]);
    let w = v["speed_rad_s"].as_f64().unwrap();
    assert!((11.0..13.0).contains(&w));
    assert_eq!(v["mechanism"], "axial");
    let rpm = v["speed_rpm"].as_f64().unwrap();
    assert!((rpm - w * 30.0 / std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn bad_input_exits_2_naming_the_option() {
    let cases: [(&[&str], &str); 7] = [
        (&["wob-limit", "--speed", "20 furlongs"], "--speed"),
        (&["wob-limit", "--speed=-3 rpm"], "> 0"),
        (&["wob-limit", "--speed", "30 rpm..10 rpm"], "upper end"),
        (
            &["wob-limit", "--speed", "10 rpm..30 rpm", "--points", "1"],
            "--points",
        ),
        (
            &["wob-limit", "--speed", "20", "--ceiling", "5 kN"],
            "--ceiling",
        ),
        (
            &[
                "wob-limit",
                "--speed",
                "20",
                "--params",
                "/nonexistent/p.toml",
            ],
            "--params",
        ),
        (
            &["threshold", "--params", "/nonexistent/p.toml"],
            "--params",
        ),
    ];
    for (args, needle) in cases {
        let out = drillstab()
            .args(args)
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let err = String::from_utf8(out).unwrap();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn params_file_is_used() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    let text = include_str!("../../drillstab/src/default_params.toml").replace(
        "state_dependent_delay = true",
        "state_dependent_delay = false",
    );
    std::fs::write(&path, text).unwrap();
    let v = json(&[
        "wob-limit",
        "--speed",
        "20 rad/s",
        "--json",
        "--params",
        path.to_str().unwrap(),
    ]);
    assert_eq!(v[0]["status"], "no-limit-below-ceiling");
    assert!(v[0]["wob_max"].is_null());
}
