//! `drillstab dde` on a rank-one delay matrix: the case `linearize --json` writes takes the
//! structured route (issue #12, item 6), and factors may be given in the case file.

use assert_cmd::Command;
use std::io::Write;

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

fn file(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".json").tempfile().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

const POINT: [&str; 4] = ["--speed", "0.5 rad/s", "--wob", "60 kN"];

#[test]
fn dde_on_the_slow_linearize_case_answers_with_the_verdict_of_point() {
    let mut args = vec!["linearize"];
    args.extend_from_slice(&POINT);
    args.push("--json");
    let (code, case, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let f = file(&case);
    let path = f.path().to_str().unwrap();

    let mut args = vec!["point"];
    args.extend_from_slice(&POINT);
    args.push("--json");
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let p = json(&out);
    let k = p["result"]["steps_per_delay"].as_u64().unwrap();
    assert!(k > 1000, "a large map (k = {k})");

    // the default discretization: it used to refuse ("above the largest accepted")
    let (code, out, err) = run(&["dde", path, "--json"]);
    assert_eq!(code, 0, "{err}");
    let d = json(&out);
    assert_eq!(d["result"]["stable"], p["result"]["stable"]);
    let n = d["inputs"]["dimension"].as_u64().unwrap();
    assert!(n > 1);
    assert_eq!(d["inputs"]["delay_ranks"], serde_json::json!([1]));

    // the same k as point: the same map up to the scale of the delayed signal, so the
    // same growth rate to round-off (1e-9 1/s)
    let ks = k.to_string();
    let (code, out, err) = run(&["dde", path, "--json", "--steps", &ks]);
    assert_eq!(code, 0, "{err}");
    let d = json(&out);
    assert_eq!(d["result"]["stable"], p["result"]["stable"]);
    let (gd, gp) = (
        d["result"]["growth_rate_1_s"].as_f64().unwrap(),
        p["result"]["growth_rate_1_s"].as_f64().unwrap(),
    );
    assert!((gd - gp).abs() < 1e-9, "{gd} vs {gp}");
}

#[test]
fn factors_in_the_case_file_give_the_full_matrix_verdict() {
    // x'' + 0.1 x' + 4 x = 0.5 x(t − 1), as B (rank one) and as b, F
    let full = r#"{"A": [[0, 1], [-4, -0.1]], "B": [[[0, 0], [0.5, 0]]], "tau": [1]}"#;
    let factored =
        r#"{"A": [[0, 1], [-4, -0.1]], "b": [[[0], [0.5]]], "F": [[[1, 0]]], "tau": [1]}"#;
    let (f1, f2) = (file(full), file(factored));
    let (c1, o1, e1) = run(&[
        "dde",
        f1.path().to_str().unwrap(),
        "--json",
        "--steps",
        "40",
    ]);
    let (c2, o2, e2) = run(&[
        "dde",
        f2.path().to_str().unwrap(),
        "--json",
        "--steps",
        "40",
    ]);
    assert_eq!((c1, c2), (0, 0), "{e1} {e2}");
    let (d1, d2) = (json(&o1), json(&o2));
    assert_eq!(d1["inputs"]["delay_ranks"], serde_json::json!([1]));
    assert_eq!(d2["inputs"]["delay_ranks"], serde_json::json!([1]));
    let (g1, g2) = (
        d1["result"]["growth_rate_1_s"].as_f64().unwrap(),
        d2["result"]["growth_rate_1_s"].as_f64().unwrap(),
    );
    assert!((g1 - g2).abs() < 1e-12, "{g1} vs {g2}");
    assert_eq!(d1["result"]["stable"], d2["result"]["stable"]);
}

#[test]
fn malformed_factors_are_input_errors() {
    for (text, needle) in [
        (
            r#"{"A": [[-1, 0], [0, -1]], "b": [[[1], [0]]], "tau": [1]}"#,
            "come together",
        ),
        (
            r#"{"A": [[-1, 0], [0, -1]], "B": [[[1, 0], [0, 0]]], "b": [[[1], [0]]], "F": [[[1, 0]]], "tau": [1]}"#,
            "give one of them",
        ),
        (
            r#"{"A": [[-1, 0], [0, -1]], "b": [[[1], [0]]], "F": [[[1, 0, 0]]], "tau": [1]}"#,
            "F",
        ),
        (
            r#"{"A": [[-1, 0], [0, -1]], "b": [[[1], [0]]], "F": [[[1, 0]]], "tau": [1, 2]}"#,
            "one tau per delay term",
        ),
    ] {
        let f = file(text);
        let (code, _, err) = run(&["dde", f.path().to_str().unwrap()]);
        assert_eq!(code, 2, "{text}: {err}");
        assert!(err.contains(needle), "{text}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
