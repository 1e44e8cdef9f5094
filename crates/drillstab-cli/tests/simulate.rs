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

/// A bistable point of the default set (162.86 rpm, 135 kN, below W0_max): the small kick
/// decays to steady drilling, while the state a stuck-bit run reaches at 300 kN, continued at
/// 135 kN with `--from`, stays in large torsional oscillation (measured: severity 0.60 against
/// 0.0004), so each attractor of a `map` cell is reproduced by a run; a file that is not an end
/// state is refused (exit 2, the flag and file named).
#[test]
fn a_run_continues_from_the_end_state_of_another() {
    let dir = tempfile::tempdir().unwrap();
    let run = |wob: &str, extra: &[&str], out: &str| -> serde_json::Value {
        cmd()
            .args([
                "simulate",
                "-q",
                "--no-plots",
                "--speed",
                "162.86 rpm",
                "--wob",
                wob,
            ])
            .args(["--duration", "40 s", "--rows", "100"])
            .args(extra)
            .arg("--out")
            .arg(dir.path().join(out))
            .assert()
            .success();
        let text = std::fs::read_to_string(dir.path().join(out).join("summary.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["result"].clone()
    };
    let first = run("300 kN", &["--start", "stuck-bit"], "first");
    assert_eq!(first["integration"]["start"], "stuck-bit");
    let end = dir.path().join("first").join("end_state.json");
    let from = run("135 kN", &["--from", end.to_str().unwrap()], "from");
    assert_eq!(from["integration"]["start"], "from-state");
    let kicked = run("135 kN", &[], "kick");
    let severity = |r: &serde_json::Value| r["stick_slip_severity"].as_f64().unwrap();
    assert!(severity(&from) > 0.3, "{from}");
    assert!(severity(&kicked) < 0.01, "{kicked}");
    assert_eq!(kicked["regime"], "steady");
    // not an end state
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"rotary_speed": 1}"#).unwrap();
    let out = cmd()
        .args([
            "simulate", "-q", "--speed", "150 rpm", "--wob", "100 kN", "--from",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--from") && err.contains("not an end state"),
        "{err}"
    );
}
