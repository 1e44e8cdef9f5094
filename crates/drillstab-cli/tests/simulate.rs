//! `drillstab simulate`: files written, summary readable, bad input → exit code 2.

use assert_cmd::Command;

fn cmd() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

#[test]
fn simulate_writes_timeseries_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    cmd()
        .args([
            "simulate",
            "--speed",
            "8 rad/s",
            "--wob",
            "60 kN",
            "--duration",
            "20 s",
        ])
        .args(["--top", "lumped", "--rows", "500", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t_s,bit_speed_rad_s,"), "{header}");
    assert!(header.ends_with(",top_torque_N_m"), "{header}");
    let rows = lines.count();
    assert!((400..=600).contains(&rows), "{rows} rows");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    // a chaotic bit bounce (off bottom most of the time) whose slowest moments graze zero
    // speed: whether one of them counts as a stick turns on round-off, the bounce does not
    let regime = s["result"]["regime"].as_str().unwrap();
    assert!(regime.ends_with("bit-bounce"), "{s}");
    assert!(
        s["result"]["off_bottom_fraction"].as_f64().unwrap() > 0.3,
        "{s}"
    );
    assert!(s["result"]["mean_rop_m_h"].as_f64().unwrap() > 0.0);
    assert_eq!(s["inputs"]["top"], "lumped");
}

#[test]
fn simulate_bad_input_names_the_option() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--speed", "8 foo", "--wob", "60 kN"], "--speed"),
        (vec!["--speed", "8 rad/s", "--wob", "10 kN"], "does not cut"),
        (
            vec!["--speed", "8 rad/s", "--wob", "60 kN", "--duration", "0 s"],
            "--duration",
        ),
        (
            vec!["--speed", "8 rad/s", "--wob", "60 kN", "--top", "x"],
            "--top \"x\": accepted: hook, constant-velocity, lumped",
        ),
        (
            vec!["--speed", "8 rad/s", "--wob", "60 kN", "--window", "2"],
            "--window",
        ),
        (
            vec!["--speed", "8 rad/s", "--wob", "60 kN", "--perturb", "1 m"],
            "--perturb",
        ),
    ] {
        let out = cmd()
            .arg("simulate")
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .assert()
            .code(2);
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
