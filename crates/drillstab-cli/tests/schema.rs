//! One output schema: every command's `--json` document validates against its JSON Schema
//! (generated from the record types), the committed schemas in docs/schema/ are current,
//! and every numeric key names its unit.

use assert_cmd::Command;
use serde_json::Value;
use std::path::PathBuf;

fn drillstab() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

fn stdout(args: &[&str]) -> String {
    let out = drillstab().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "drillstab {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn schema_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/schema")
}

/// The commands with a document, from `drillstab schema`.
fn commands() -> Vec<String> {
    stdout(&["schema"]).lines().map(str::to_string).collect()
}

/// docs/schema/COMMAND.schema.json is what `drillstab schema COMMAND` prints. With
/// DRILLSTAB_BLESS=1 the files are rewritten instead.
#[test]
fn committed_schemas_are_current() {
    let bless = std::env::var("DRILLSTAB_BLESS").is_ok_and(|v| v == "1");
    let mut stale = Vec::new();
    for c in commands() {
        let generated = stdout(&["schema", &c]);
        let path = schema_dir().join(format!("{c}.schema.json"));
        if bless {
            std::fs::create_dir_all(schema_dir()).unwrap();
            std::fs::write(&path, &generated).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed != generated {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "stale schema files (regenerate with DRILLSTAB_BLESS=1 cargo test --release \
         -p drillstab-cli --test schema): {stale:?}"
    );
}

/// Keys of numbers without a unit suffix: dimensionless quantities and counts.
const DIMENSIONLESS: &[&str] = &[
    "axial_energy_share",
    "unstable_roots",
    "finite_mode_unstable_roots",
    "finite_mode_axial_modes",
    "finite_mode_torsional_modes",
    "spectral_radius",
    "stick_slip_severity",
    "axial_severity",
    "stuck_fraction",
    "off_bottom_fraction",
    "growth_relative_error",
    "frequency_relative_error",
    "growth_tolerance",
    "top",
    "bit",
    "index",
    "steps",
    "steps_per_delay",
    "sections",
    "axial",
    "torsional",
    "coarse_cells",
    "levels",
    "finest_nodes_per_axis",
    "nodes",
    "evaluated_now",
    "dimension",
    "delay_ranks",
    "polyline",
    "kick_fraction",
    "points_per_period",
    "stable",
    "bistable",
    "unstable",
    "undecided",
    "transmission_re",
    "transmission_im",
    "transmission_magnitude",
    "reflection_re",
    "reflection_im",
    "reflection_magnitude",
    "grid_points_per_axis",
    "grid_evaluations",
    "refinement_evaluations",
    "failed_evaluations",
    "relative_gain_over_ideal",
    "relative_gain_over_start",
    "uncertified_speeds",
];

/// Unit suffixes of keys (SI, plus rpm and Hz).
const UNITS: &[&str] = &[
    "_rad_s",
    "_rpm",
    "_N",
    "_m",
    "_s",
    "_1_s",
    "_hz",
    "_N_m",
    "_m_s",
    "_m_h",
    "_kg",
    "_kg_m2",
    "_N_s_m",
    "_N_rad_s",
    "_m2",
    "_m4",
    "_N_m_rad",
    "_N_m_s_rad",
    "_m_N",
    "_rad_N_m",
    "_deg",
];

/// Every key whose value is (or holds) a number names its unit, or is dimensionless.
fn check_units(v: &Value, key: &str, bad: &mut Vec<String>) {
    match v {
        Value::Number(_)
            if !DIMENSIONLESS.contains(&key) && !UNITS.iter().any(|u| key.ends_with(u)) =>
        {
            bad.push(key.to_string());
        }
        Value::Array(a) => a.iter().for_each(|x| check_units(x, key, bad)),
        Value::Object(o) => o.iter().for_each(|(k, x)| check_units(x, k, bad)),
        _ => {}
    }
}

/// No floating-point noise: no `-0` and nothing like `59.99999999999999`.
fn check_noise(text: &str, command: &str) {
    assert!(
        !text.contains("-0.0,") && !text.contains("-0.0\n"),
        "{command}: -0.0"
    );
    assert!(
        !text.contains("9999999") && !text.contains("0000001"),
        "{command}: floating-point noise in\n{text}"
    );
}

fn validate(command: &str, text: &str) {
    let schema: Value = serde_json::from_str(&stdout(&["schema", command])).unwrap();
    let doc: Value = serde_json::from_str(text).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let errors: Vec<String> = validator
        .iter_errors(&doc)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{command}: {errors:?}\n{text}");
    if command != "linearize" {
        assert_eq!(doc["schema"], format!("drillstab.{command}.v1"));
        let mut bad = Vec::new();
        check_units(&doc, "", &mut bad);
        bad.sort();
        bad.dedup();
        assert!(bad.is_empty(), "{command}: keys without a unit: {bad:?}");
        check_noise(text, command);
    }
}

/// Every command's document validates, names its units, carries no noise, and echoes
/// its inputs.
#[test]
fn every_json_document_validates_against_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let case = stdout(&[
        "linearize",
        "--speed",
        "20 rad/s",
        "--wob",
        "100 kN",
        "--json",
    ]);
    let case_path = out("case.json");
    std::fs::write(&case_path, &case).unwrap();
    let (chart, sim, paper, rop) = (out("chart"), out("sim"), out("paper"), out("rop"));
    let (map, sweep) = (out("map"), out("sweep"));
    let runs: Vec<(&str, Vec<&str>)> = vec![
        ("dde", vec!["dde", &case_path, "--json"]),
        ("params", vec!["params", "--explain", "--json"]),
        ("modes", vec!["modes", "--json"]),
        (
            "steady",
            vec!["steady", "--speed", "60 rpm", "--wob", "18 klbf", "--json"],
        ),
        (
            "point",
            vec!["point", "--speed", "60 rpm", "--wob", "80 kN", "--json"],
        ),
        (
            "linearize",
            vec![
                "linearize",
                "--speed",
                "20 rad/s",
                "--wob",
                "100 kN",
                "--json",
            ],
        ),
        (
            "chart",
            vec![
                "chart",
                "--speed",
                "10 rad/s..30 rad/s",
                "--wob",
                "30 kN..200 kN",
                "--coarse",
                "2",
                "--levels",
                "0",
                "--out",
                &chart,
                "--json",
            ],
        ),
        ("rop", vec!["rop", "--points", "5", "--out", &rop, "--json"]),
        ("paper", vec!["paper", "--quick", "--out", &paper, "--json"]),
        (
            "simulate",
            vec![
                "simulate",
                "--speed",
                "60 rpm",
                "--wob",
                "80 kN",
                "--duration",
                "1 s",
                "--no-plots",
                "--out",
                &sim,
                "--json",
            ],
        ),
        (
            "verify",
            vec![
                "verify",
                "--speed",
                "20 rad/s",
                "--wob",
                "100 kN",
                "--max-duration",
                "10 s",
                "--json",
            ],
        ),
        (
            "wob-limit",
            vec![
                "wob-limit",
                "--speed",
                "20 rad/s",
                "--speed",
                "5 rad/s",
                "--json",
            ],
        ),
        ("threshold", vec!["threshold", "--json"]),
        (
            "study",
            vec![
                "study",
                "--vary",
                "damping.axial_ratio=0.05,0.1",
                "--points",
                "2",
                "--no-confirm",
                "--json",
            ],
        ),
        (
            "map",
            vec![
                "map",
                "--grid",
                "2x2",
                "--speed",
                "150 rpm..250 rpm",
                "--wob",
                "60 kN..220 kN",
                "--max-time",
                "20 s",
                "--out",
                &map,
                "--json",
            ],
        ),
        (
            "sweep",
            vec![
                "sweep",
                "--speed",
                "200 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "2",
                "--max-time",
                "20 s",
                "--out",
                &sweep,
                "--json",
            ],
        ),
        (
            "response",
            vec!["response", "--points", "5", "--top-drive", "pi", "--json"],
        ),
        (
            "tune",
            vec![
                "tune",
                "--speed",
                "120 rpm",
                "--ki",
                "20000 N*m/rad",
                "--grid",
                "3",
                "--refine",
                "4",
                "--json",
            ],
        ),
    ];
    let listed = commands();
    for (command, _) in &runs {
        assert!(
            listed.contains(&command.to_string()),
            "{command} not listed"
        );
    }
    assert_eq!(
        listed.len(),
        runs.len(),
        "a listed command is not run here: {listed:?}"
    );
    // the commands run concurrently (paper --quick and verify take tens of seconds)
    let outputs: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter()
            .map(|(_, args)| scope.spawn(move || stdout(args)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((command, _), text) in runs.iter().zip(&outputs) {
        validate(command, text);
        let doc: Value = serde_json::from_str(text).unwrap();
        if !matches!(*command, "dde" | "linearize") {
            assert_eq!(doc["inputs"]["parameters"], "default", "{command}");
            assert_eq!(doc["inputs"]["route"], "exact", "{command}");
        }
        if matches!(*command, "steady" | "point" | "simulate") {
            // inside field practice at these points: the list is there, and empty
            let flags = doc["result"]["plausibility"].as_array();
            assert_eq!(
                flags.map(Vec::len),
                Some(0),
                "{command}: result.plausibility"
            );
        }
    }
    // the files hold the same documents as stdout
    let summary = std::fs::read_to_string(format!("{sim}/summary.json")).unwrap();
    validate("simulate", &summary);
    let boundary = std::fs::read_to_string(format!("{chart}/boundary.json")).unwrap();
    validate("chart", &boundary);
}

/// The same quantity has the same key: the operating point is echoed as speed_rad_s,
/// speed_rpm and wob_N, and the values agree across commands.
#[test]
fn the_operating_point_has_one_name_everywhere() {
    let steady: Value = serde_json::from_str(&stdout(&[
        "steady", "--speed", "60 rpm", "--wob", "80 kN", "--json",
    ]))
    .unwrap();
    let point: Value = serde_json::from_str(&stdout(&[
        "point", "--speed", "60 rpm", "--wob", "80 kN", "--json",
    ]))
    .unwrap();
    for key in ["speed_rad_s", "speed_rpm", "wob_N"] {
        assert_eq!(steady["result"][key], point["result"][key], "{key}");
    }
    assert_eq!(steady["result"]["speed_rpm"], 60.0);
    assert_eq!(steady["result"]["wob_N"], 80000.0);
    let limit: Value =
        serde_json::from_str(&stdout(&["wob-limit", "--speed", "20 rad/s", "--json"])).unwrap();
    let row = &limit["result"]["curves"][0]["limits"][0];
    assert_eq!(row["speed_rad_s"], 20.0);
    // the exact-route W0_max at 20 rad/s (docs/validation.md), to 1e-6
    let w = row["wob_max_N"].as_f64().unwrap();
    assert!((w / 170_570.04 - 1.0).abs() < 1e-6, "{w}");
}
