//! `drillstab simulate --out` figures and top-load columns; `drillstab verify` (issue #5).

use assert_cmd::Command;

fn cmd() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

const STEMS: [&str; 6] = [
    "sim_bit_speed",
    "sim_wob",
    "sim_torque",
    "sim_depth_of_cut",
    "sim_phase_angle",
    "sim_phase_torque",
];

#[test]
fn simulate_writes_the_figures_and_top_loads() {
    let dir = tempfile::tempdir().unwrap();
    cmd()
        .args(["simulate", "--speed", "8 rad/s", "--wob", "60 kN"])
        .args(["--duration", "10 s", "--rows", "1000", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    for stem in STEMS {
        let png = std::fs::read(dir.path().join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{stem}");
        assert!(png.len() > 20_000, "{stem}.png: {} bytes", png.len());
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.len() > 10_000, "{stem}.svg");
        assert!(
            svg.contains("W0 = 60 kN") && svg.contains("hook top"),
            "{stem}"
        );
        assert!(svg.contains("<polyline"), "{stem}");
    }
    let svg = std::fs::read_to_string(dir.path().join("sim_bit_speed.svg")).unwrap();
    assert!(svg.contains("time t [s]") && svg.contains("rotary speed Ω"));
    // hook model: top torque and the constant hook load H = W_s − W0
    let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(",top_torque_N_m,hook_load_N"), "{header}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let h = s["result"]["top_loads"]["hook_load_N"].as_f64().unwrap();
    assert!((h - (556.0e3 - 60e3)).abs() < 1e3, "{s}");
    // --no-plots
    let dir2 = tempfile::tempdir().unwrap();
    cmd()
        .args(["simulate", "--speed", "20 rad/s", "--wob", "100 kN"])
        .args(["--duration", "2 s", "--no-plots", "--out"])
        .arg(dir2.path())
        .assert()
        .success();
    assert!(!dir2.path().join("sim_bit_speed.png").exists());
}

#[test]
fn verify_agrees_at_a_point_on_the_default_set() {
    let out = cmd()
        .args(["verify", "--speed", "20 rad/s", "--wob", "200 kN", "--json"])
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let v = &doc["result"];
    assert_eq!(v["all_agree"], true, "{v}");
    assert_eq!(v["all_growth_match"], true, "{v}");
    let p = &v["points"][0];
    assert_eq!(p["linear"]["stable"], false, "{v}");
    assert_eq!(p["simulated_stable"], false, "{v}");
    assert!(p["growth_relative_error"].as_f64().unwrap() < 0.05, "{v}");
    // the table form
    let out = cmd()
        .args(["verify", "--speed", "20 rad/s", "--wob", "60 kN"])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(text.contains("verdicts agree"), "{text}");
}

#[test]
fn verify_across_the_chart_boundary_at_several_speeds() {
    let out = cmd()
        .args([
            "verify",
            "--across-boundary",
            "--speed",
            "15 rad/s",
            "--speed",
            "30 rad/s",
            "--json",
        ])
        .assert()
        .success();
    let doc: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let v = &doc["result"];
    assert_eq!(v["boundaries"].as_array().unwrap().len(), 2, "{v}");
    assert_eq!(v["all_agree"], true, "{v}");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    // one stable and one unstable point on each side of every W0_max
    let stable: Vec<bool> = points
        .iter()
        .map(|p| p["simulated_stable"].as_bool().unwrap())
        .collect();
    assert_eq!(stable, vec![true, false, true, false], "{v}");
}

#[test]
fn verify_bad_input_is_exit_code_2() {
    for args in [
        vec!["--speed", "20 rad/s"],
        vec!["--speed", "20 rad/s", "--wob", "100 kN", "--wob", "60 kN"],
        vec!["--across-boundary", "--speed", "20 rad/s", "--wob", "60 kN"],
        vec!["--speed", "20 foo", "--wob", "100 kN"],
        vec!["--speed", "20 rad/s", "--wob", "10 kN"],
    ] {
        cmd().arg("verify").args(&args).assert().code(2);
    }
}
