//! One behaviour for every command: results on stdout, "wrote …" on stderr (silent with
//! `--quiet`), negative quantities reach the validation instead of being taken for options.

use assert_cmd::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::cargo_bin("drillstab")
        .unwrap()
        .env("RUST_BACKTRACE", "0")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn negative_quantities_reach_the_validation() {
    for args in [
        &["point", "--speed", "20 rad/s", "--wob", "-80 kN"][..],
        &["steady", "--speed", "-120 rpm", "--wob", "80 kN"],
        &["steady", "--speed", "120 rpm", "--wob", "-8"],
        &[
            "simulate",
            "--speed",
            "20 rad/s",
            "--wob",
            "100 kN",
            "--duration",
            "-1 s",
            "--out",
            "unused",
        ],
        &[
            "verify",
            "--speed",
            "20 rad/s",
            "--wob",
            "100 kN",
            "--tolerance",
            "-0.1",
        ],
        &["chart", "--speed", "-10 rpm..300 rpm", "--out", "unused"],
    ] {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            !err.contains("unexpected argument") && !err.contains("Usage:"),
            "{args:?}: clap took the value for an option: {err}"
        );
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn files_written_are_reported_on_stderr_and_quiet_silences_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rop");
    let out = out.to_str().unwrap();
    let (code, stdout, stderr) = run(&["rop", "--points", "3", "--out", out]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stdout.contains("wrote"), "{stdout}");
    assert!(
        stdout.contains("wearflat load"),
        "the result stays on stdout: {stdout}"
    );
    assert!(
        stderr.contains("wrote ") && stderr.contains("rop_vs_speed"),
        "{stderr}"
    );

    let (code, stdout_q, stderr_q) = run(&["--quiet", "rop", "--points", "3", "--out", out]);
    assert_eq!(code, 0, "{stderr_q}");
    assert_eq!(stdout_q, stdout, "--quiet changes only stderr");
    assert!(stderr_q.is_empty(), "{stderr_q}");
    // the flag is global: after the subcommand too
    let (code, _, stderr_q) = run(&["rop", "-q", "--points", "3", "--out", out]);
    assert_eq!(code, 0);
    assert!(stderr_q.is_empty(), "{stderr_q}");
}

#[test]
fn dde_names_the_discretization_in_words() {
    let case = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/hayes.json");
    let (code, stdout, err) = run(&["dde", case, "--order", "0"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("zeroth order (updated)"), "{stdout}");
    assert!(!stdout.contains("ZerothUpdated"), "{stdout}");
}

#[test]
fn route_and_top_are_shorthands_for_their_keys_on_every_drilling_command() {
    let point = ["point", "--speed", "20 rad/s", "--wob", "100 kN", "--json"];
    let (_, default, _) = run(&point);
    for (flag, value, key, bad, message) in [
        (
            "--route",
            "modal",
            "analysis.route",
            "galerkin",
            "accepted: exact, modal",
        ),
        (
            "--top",
            "lumped",
            "model.top",
            "rigid",
            "accepted: hook, constant-velocity, lumped",
        ),
    ] {
        let (code, by_flag, err) = run(&[&point[..], &[flag, value]].concat());
        assert_eq!(code, 0, "{flag}: {err}");
        let set = format!("{key}={value}");
        let (_, by_key, _) = run(&[&point[..], &["--set", &set]].concat());
        assert_eq!(by_flag, by_key, "{flag}");
        assert_ne!(by_flag, default, "{flag}");
        let (code, _, err) = run(&[&point[..], &[flag, bad]].concat());
        assert_eq!(code, 2, "{flag} {bad}");
        assert!(
            err.contains(&format!("{flag} \"{bad}\": {message}")),
            "{err}"
        );
    }
}
