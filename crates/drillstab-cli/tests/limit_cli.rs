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
    let a = v["result"]["curves"][0]["limits"].as_array().unwrap();
    assert_eq!(a.len(), 4);
    assert!(a[0]["wob_max_N"].is_null());
    assert_eq!(a[0]["status"], "unstable-at-every-wob");
    assert_eq!(a[0]["mechanism"], "bit-bounce");
    assert_eq!(a[0]["motion"], "axial");
    for o in &a[1..] {
        let w = o["wob_max_N"].as_f64().unwrap();
        assert!((100e3..200e3).contains(&w), "{o}");
        assert_eq!(o["mechanism"], "stick-slip");
        assert_eq!(o["motion"], "torsional");
        // the exact route's default confirmation: the root count, no SDM
        assert_eq!(o["method"], "certified");
        assert!(o["frequency_rad_s"].as_f64().unwrap() > 0.0);
    }
    // printed without noise: 200 rpm, and rad/s to 10 significant digits
    assert_eq!(a[2]["speed_rpm"], 200.0);
    let rad_s = a[2]["speed_rad_s"].as_f64().unwrap();
    assert!((rad_s / (200.0 * std::f64::consts::PI / 30.0) - 1.0).abs() < 1e-9);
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
    let doc = json(&["threshold", "--json"]);
    let v = &doc["result"];
    let w = v["speed_rad_s"].as_f64().unwrap();
    // the continuous string (exact route): 10.470 rad/s
    assert!((w - 10.470).abs() < 1e-3, "{w}");
    assert_eq!(v["mechanism"], "bit-bounce");
    assert_eq!(doc["inputs"]["route"], "exact");
    // the first round's finite-mode model (8, 4) on --route modal: 12.14 rad/s
    let m = json(&[
        "threshold",
        "--json",
        "--route",
        "modal",
        "--set",
        "model.axial_modes=8",
        "--set",
        "model.torsional_modes=4",
    ]);
    let w_modal = m["result"]["speed_rad_s"].as_f64().unwrap();
    assert!((w_modal - 12.140).abs() < 1e-3, "{w_modal}");
    assert_eq!(m["result"]["mechanism"], "bit-bounce");
    assert_eq!(m["inputs"]["sdm_modes"]["axial"], 8);
    let rpm = v["speed_rpm"].as_f64().unwrap();
    assert!((rpm / (w * 30.0 / std::f64::consts::PI) - 1.0).abs() < 1e-9);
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
    let row = &v["result"]["curves"][0]["limits"][0];
    assert_eq!(row["status"], "no-limit-below-ceiling");
    assert!(row["wob_max_N"].is_null());
    assert!(row["wob_ceiling_N"].as_f64().unwrap() > 500e3);
    assert!(v["inputs"]["parameters"]
        .as_str()
        .unwrap()
        .ends_with("p.toml"));
}

fn stderr_of_failure(args: &[&str]) -> String {
    let out = drillstab()
        .args(args)
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    String::from_utf8(out).unwrap()
}

#[test]
fn wob_limit_out_writes_csv_json_and_figure_with_comparisons() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    drillstab()
        .args([
            "wob-limit",
            "--speed",
            "10 rad/s..40 rad/s",
            "--points",
            "7",
            "--compare",
            "top=constant-velocity",
            "--compare",
            "damping.axial_ratio=0.2",
            "--compare",
            "damping=x2",
            "--check-convergence",
            "--out",
            d,
        ])
        .assert()
        .success();
    for f in [
        "wob_limit.csv",
        "wob_limit.json",
        "wob_limit.png",
        "wob_limit.svg",
        "convergence.csv",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.path().join("wob_limit.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "curve,speed_rad_s,speed_rpm,status,wob_max_N,depth_of_cut_m,frequency_rad_s,\
         mechanism,motion,method,sdm_wob_max_N,wob_ceiling_N"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 4 * 7);
    // 10 rad/s: unstable at every WOB, the W0_max field is empty
    assert!(
        rows[0].starts_with("baseline (hook load),10.0,95.49296586,unstable-at-every-wob,,"),
        "{}",
        rows[0]
    );
    assert!(csv.contains("same steady state"));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("wob_limit.json")).unwrap())
            .unwrap();
    let curves = &v["result"]["curves"];
    assert_eq!(curves.as_array().unwrap().len(), 4);
    assert_eq!(curves[2]["curve"], "damping.axial_ratio = 0.2");
    // the exact route: 10.470 rad/s
    assert!((curves[0]["threshold"]["speed_rad_s"].as_f64().unwrap() - 10.470).abs() < 1e-3);
    let svg = std::fs::read_to_string(dir.path().join("wob_limit.svg")).unwrap();
    assert!(svg.contains("threshold"));
}

#[test]
fn threshold_out_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    drillstab()
        .args(["threshold", "--out", dir.path().to_str().unwrap()])
        .assert()
        .success();
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("threshold.json")).unwrap())
            .unwrap();
    assert_eq!(v["result"]["mechanism"], "bit-bounce");
    assert_eq!(v["schema"], "drillstab.threshold.v1");
}

#[test]
fn study_writes_one_curve_per_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = drillstab()
        .args([
            "study",
            "--vary",
            "string.section.BHA.length=100 m,200 m,300 m",
            "--speed",
            "15 rad/s..35 rad/s",
            "--points",
            "3",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("string.section.BHA.length = 300 m"), "{text}");
    for f in [
        "study.csv",
        "wob_limit.csv",
        "wob_limit.json",
        "wob_limit.png",
        "wob_limit.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let study = std::fs::read_to_string(dir.path().join("study.csv")).unwrap();
    assert_eq!(study.lines().count(), 4, "{study}");
    let csv = std::fs::read_to_string(dir.path().join("wob_limit.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 3);
}

#[test]
fn bad_compare_and_vary_exit_2_naming_the_option_and_what_is_accepted() {
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["wob-limit", "--speed", "20", "--compare", "faster"],
            &[
                "--compare",
                "top=constant-velocity",
                "damping=x2",
                "KEY=VALUE",
            ],
        ),
        (
            &["wob-limit", "--speed", "20", "--compare", "damping=3"],
            &["--compare", "damping=x"],
        ),
        (
            &["wob-limit", "--speed", "20", "--compare", "top=floating"],
            &["--compare", "constant-velocity"],
        ),
        (
            &[
                "wob-limit",
                "--speed",
                "20",
                "--compare",
                "damping.no_such=1",
            ],
            &["--compare", "no_such"],
        ),
        (
            &["study", "--vary", "rock.intrinsic_specific_energy"],
            &["--vary", "KEY=V1,V2"],
        ),
        (
            &[
                "study",
                "--vary",
                "rock.intrinsic_specific_energy=40 MPa,,80 MPa",
            ],
            &["--vary", "empty value"],
        ),
        (
            &[
                "study",
                "--vary",
                "rock.intrinsic_specific_energy=40 furlongs",
            ],
            &["--vary", "rock.intrinsic_specific_energy"],
        ),
    ];
    for (args, needles) in cases {
        let err = stderr_of_failure(args);
        for n in needles {
            assert!(err.contains(n), "{args:?}: missing {n:?} in {err}");
        }
    }
}

/// `--sdm-confirm` brings back the SDM confirmation on the exact route, with the same W0_max
/// as the default count's certificate (to every printed digit); with `--no-confirm` it is
/// refused, naming both flags.
#[test]
fn sdm_confirm_gives_the_certified_limit_by_the_sdm() {
    let limits = |extra: &[&str]| {
        let mut args = vec!["wob-limit", "--speed", "150 rpm..250 rpm", "--points", "3"];
        args.extend_from_slice(extra);
        args.push("--json");
        json(&args)["result"]["curves"][0]["limits"].clone()
    };
    let (counted, sdm) = (limits(&[]), limits(&["--sdm-confirm"]));
    for (c, s) in counted
        .as_array()
        .unwrap()
        .iter()
        .zip(sdm.as_array().unwrap())
    {
        assert_eq!(c["method"], "certified", "{c}");
        assert_eq!(s["method"], "sdm-confirmed", "{s}");
        assert_eq!(c["wob_max_N"], s["wob_max_N"]);
        assert_eq!(c["frequency_rad_s"], s["frequency_rad_s"]);
    }
    let out = drillstab()
        .args([
            "wob-limit",
            "--speed",
            "20 rad/s",
            "--no-confirm",
            "--sdm-confirm",
        ])
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8_lossy(&out);
    assert!(
        err.contains("--no-confirm") && err.contains("--sdm-confirm"),
        "{err}"
    );
}

/// `rop`'s summary says what the threshold's windows say: on the hard-rock PDC string the
/// stability window 126.43–244.67 rpm below the threshold 278.37 rpm (as `threshold` finds
/// it, docs/validation.md#field-cases), never "unstable at every WOB"; on the default set,
/// which has no window, that no window was found, from the bottom of the walked range.
#[test]
fn rop_summary_names_the_stability_windows_below_the_threshold() {
    let field = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/field/hard_rock_pdc.toml"
    );
    let summary = |extra: &[&str]| -> String {
        let dir = tempfile::tempdir().unwrap();
        let out = drillstab()
            .args(["rop", "-q", "--out"])
            .arg(dir.path())
            .args(extra)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let text = String::from_utf8(out).unwrap();
        text.lines()
            .find(|l| l.starts_with("threshold speed"))
            .unwrap_or_else(|| panic!("no threshold line in {text}"))
            .to_string()
    };
    let hard = summary(&["--params", field]);
    assert!(
        hard.starts_with("threshold speed 278.37 rpm: ")
            && hard.contains("except in the stability window 126.43-244.67 rpm")
            && !hard.contains("every"),
        "{hard}"
    );
    let default = summary(&[]);
    assert!(
        default.starts_with("threshold speed 99.98 rpm: no stability window below it")
            && default.contains("at every speed from 5.00 rpm up to it")
            && !default.contains("every WOB"),
        "{default}"
    );
}
