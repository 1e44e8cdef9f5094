//! `drillstab map`, `drillstab sweep` and `drillstab merge` of maps (issue #13) from the
//! command line: bad input gets exit 2 with a message naming the flag, the value and what
//! is accepted (never a panic, never exit 1, no file written); sharded, resumed and
//! unsharded maps are byte-identical whatever the thread count; the sweep's files and JSON;
//! `map --json` is map.json.
//!
//! The maps are tiny (3 x 2 points, at most 20 s simulated per run) so that the file runs
//! in well under a minute on two loaded cores; the unsharded reference map is computed once
//! and shared by the tests.

use assert_cmd::Command;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

/// The small map of the tests: 3 speeds (the units of work) x 2 WOBs.
const MAP: &[&str] = &[
    "map",
    "--grid",
    "3x2",
    "--speed",
    "150 rpm..250 rpm",
    "--wob",
    "60 kN..220 kN",
    "--max-time",
    "20 s",
];

/// The files a map writes (an unsharded run keeps its checkpoint besides them).
const MAP_OUTPUTS: &[&str] = &[
    "map.csv",
    "map.json",
    "map_class.png",
    "map_class.svg",
    "map_severity.png",
    "map_severity.svg",
];

/// A small study (as in tests/sharding.rs): a shard of another command.
const STUDY: &[&str] = &[
    "study",
    "--vary",
    "rock.intrinsic_specific_energy=50 MPa,60 MPa,70 MPa",
    "--points",
    "5",
    "--no-confirm",
];

fn with<S: AsRef<str>>(base: &[S], extra: &[&str]) -> Vec<String> {
    base.iter()
        .map(|s| s.as_ref().to_string())
        .chain(extra.iter().map(|s| s.to_string()))
        .collect()
}

fn path(p: &Path) -> String {
    p.display().to_string()
}

/// Runs drillstab with `args` (and RAYON_NUM_THREADS=`threads` when given).
fn run(args: &[String], threads: Option<usize>) -> Output {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0").args(args);
    if let Some(n) = threads {
        c.env("RAYON_NUM_THREADS", n.to_string());
    }
    c.output().unwrap()
}

/// Runs drillstab, which must succeed; returns (stdout, stderr).
fn ok_with(args: &[String], threads: Option<usize>) -> (Vec<u8>, String) {
    let out = run(args, threads);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "drillstab {args:?} failed: {err}");
    (out.stdout, err)
}

fn ok(args: &[String]) -> Vec<u8> {
    ok_with(args, None).0
}

/// Runs drillstab expecting exit 2 without a panic and with every one of `needles` in
/// stderr; returns stderr.
fn refused(args: &[String], needles: &[&str]) -> String {
    let out = run(args, None);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "drillstab {args:?}: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "drillstab {args:?} panicked: {err}"
    );
    for n in needles {
        assert!(
            err.contains(n),
            "drillstab {args:?}: stderr lacks {n:?}: {err}"
        );
    }
    err
}

/// Every file of `dir` but the lock file (whose content is the writer's process id), not
/// those of its subdirectories.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_name() != ".drillstab.lock" && e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// The map's output files of `got` have the bytes of those of `expected` (both must hold
/// all of them).
fn assert_same_outputs(expected: &Path, got: &Path, what: &str) {
    let (a, b) = (files(expected), files(got));
    for name in MAP_OUTPUTS {
        let (Some(x), Some(y)) = (a.get(*name), b.get(*name)) else {
            panic!(
                "{what}: {name} missing in {} or {}",
                expected.display(),
                got.display()
            );
        };
        assert!(
            x == y,
            "{what}: {name} differs between {} and {}",
            expected.display(),
            got.display()
        );
    }
}

/// The unsharded small map, run once (2 rayon threads, with --json) and shared: its
/// directory and stdout.
struct Reference {
    dir: PathBuf,
    stdout: Vec<u8>,
}

fn reference() -> &'static Reference {
    static REFERENCE: OnceLock<Reference> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        // a fixed place, replaced by every run (a static is never dropped: a temporary
        // directory would stay behind)
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nonlinear_cli_reference");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
        let (stdout, _) = ok_with(&with(MAP, &["--out", &path(&dir), "--json"]), Some(2));
        Reference { dir, stdout }
    })
}

/// Every bad `map` option is refused before any work: exit 2, a message naming the flag,
/// the value and what is accepted, and no output directory created.
#[test]
fn bad_map_input_is_refused_with_exit_2() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("never");
    let base: Vec<&str> = vec!["map", "--out", out.to_str().unwrap()];
    let cases: &[(&[&str], &[&str])] = &[
        // the grid: empty, half given, too large, too many points, three numbers
        (
            &["--grid", "0x4"],
            &["--grid \"0x4\"", "1..=256", "e.g. \"16x12\""],
        ),
        (&["--grid", "4x"], &["--grid \"4x\"", "SPEEDSxWOBS"]),
        (&["--grid", "x"], &["--grid \"x\"", "SPEEDSxWOBS"]),
        (&["--grid", ""], &["--grid \"\"", "SPEEDSxWOBS"]),
        (&["--grid", "300x2"], &["--grid \"300x2\"", "1..=256"]),
        (
            &["--grid", "200x200"],
            &["--grid \"200x200\"", "16384 points"],
        ),
        (&["--grid", "4x4x4"], &["--grid \"4x4x4\"", "SPEEDSxWOBS"]),
        (&["--grid", "-1x4"], &["--grid \"-1x4\"", "SPEEDSxWOBS"]),
        // the shard
        (
            &["--shard", "3/2"],
            &[
                "--shard \"3/2\"",
                "i = 3",
                "from 1 to N = 2",
                "accepted: i/N",
            ],
        ),
        (
            &["--shard", "0/2"],
            &["--shard \"0/2\"", "i = 0", "accepted: i/N"],
        ),
        (
            &["--shard", "a/b"],
            &["--shard \"a/b\"", "not i/N", "accepted: i/N"],
        ),
        (
            &["--shard", "1/0"],
            &["--shard \"1/0\"", "N = 0", "accepted: i/N"],
        ),
        (
            &["--shard", "1/2", "--json"],
            &["--json with --shard", "merge"],
        ),
        // the WOB range: from at or below the wearflat load, above the string weight
        (
            &["--wob", "10 kN..100 kN"],
            &["--wob \"10 kN..100 kN\"", "wearflat load", "22.680 kN"],
        ),
        (
            &["--wob", "60 kN..600 kN"],
            &["--wob \"60 kN..600 kN\"", "string weight", "556.034 kN"],
        ),
        (
            &["--wob", "60 kN"],
            &["--wob \"60 kN\"", "not a range", "FROM..TO"],
        ),
        (
            &["--wob", "220 kN..60 kN"],
            &[
                "--wob \"220 kN..60 kN\"",
                "upper end must exceed the lower end",
            ],
        ),
        // the speed range
        (
            &["--speed", "0 rpm..100 rpm"],
            &["--speed \"0 rpm..100 rpm\"", "must be > 0", "1000 rpm"],
        ),
        (
            &["--speed", "250 rpm..150 rpm"],
            &[
                "--speed \"250 rpm..150 rpm\"",
                "upper end must exceed the lower end",
            ],
        ),
        (
            &["--speed", "100 rpm..100 rpm"],
            &[
                "--speed \"100 rpm..100 rpm\"",
                "upper end must exceed the lower end",
            ],
        ),
        (
            &["--speed", "100 rpm..5000 rpm"],
            &["--speed \"100 rpm..5000 rpm\"", "1000 rpm"],
        ),
        (
            &["--speed", "100 kN..200 kN"],
            &["--speed \"100 kN\"", "unknown unit \"kN\"", "rpm"],
        ),
        // the run options
        (&["--kick", "0"], &["--kick 0", "(0, 0.5]"]),
        (&["--kick", "0.9"], &["--kick 0.9", "(0, 0.5]"]),
        (&["--kick", "-0.1"], &["--kick -0.1", "(0, 0.5]"]),
        (&["--kick", "nan"], &["--kick NaN", "(0, 0.5]"]),
        (
            &["--max-time", "0 s"],
            &["--max-time \"0 s\"", "> 0", "at most 10000 s"],
        ),
        (
            &["--max-time", "-5 s"],
            &["--max-time \"-5 s\"", "> 0", "at most 10000 s"],
        ),
        (
            &["--max-time", "1e9 s"],
            &["--max-time \"1e9 s\"", "at most 10000 s"],
        ),
        (
            &["--max-time", "nan s"],
            &["--max-time \"nan s\"", "not a finite number"],
        ),
        (
            &["--max-time", "5 kN"],
            &["--max-time \"5 kN\"", "unknown unit \"kN\"", "accepted: s"],
        ),
        (
            &["--points-per-period", "2"],
            &["--points-per-period 2", "8..=200"],
        ),
        (
            &["--points-per-period", "1e9"],
            &["--points-per-period 1000000000", "8..=200"],
        ),
    ];
    for (extra, needles) in cases {
        refused(&with(&base, extra), needles);
        assert!(!out.exists(), "map {extra:?} was refused but wrote {out:?}");
    }
    // a bad WOB range is shown a force as the example, never a speed
    for bad in ["60 kN", "220 kN..60 kN", "60 kN...100 kN", "100 kN..100 kN"] {
        let err = refused(
            &with(&base, &["--wob", bad]),
            &[&format!("--wob {bad:?}"), "e.g. \"25 kN..300 kN\"", "kN"],
        );
        assert!(!err.contains("rpm"), "map --wob {bad:?}: {err}");
    }
    // and a bad speed range a speed
    for bad in ["60 rpm", "300 rpm..60 rpm"] {
        let err = refused(
            &with(&base, &["--speed", bad]),
            &[&format!("--speed {bad:?}"), "e.g. \"10 rpm..300 rpm\""],
        );
        assert!(!err.contains("kN"), "map --speed {bad:?}: {err}");
    }
}

/// Every bad `sweep` option is refused before any work: exit 2, a message naming the flag
/// and the value and what is accepted, no output directory created.
#[test]
fn bad_sweep_input_is_refused_with_exit_2() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("never");
    let base: Vec<&str> = vec!["sweep", "--out", out.to_str().unwrap()];
    let one_of = "exactly one of them must be a range FROM..TO";
    let cases: &[(&[&str], &[&str])] = &[
        // both or neither a range
        (
            &["--speed", "100 rpm..200 rpm", "--wob", "60 kN..100 kN"],
            &[
                "--speed \"100 rpm..200 rpm\" --wob \"60 kN..100 kN\"",
                one_of,
            ],
        ),
        (
            &["--speed", "100 rpm", "--wob", "60 kN"],
            &["--speed \"100 rpm\" --wob \"60 kN\"", one_of],
        ),
        // the steps
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "1",
            ],
            &["--steps 1", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "100000",
            ],
            &["--steps 100000", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "0",
            ],
            &["--steps 0", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "-1",
            ],
            &["--steps -1", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "-5",
            ],
            &["--steps -5", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "2.5",
            ],
            &["--steps \"2.5\"", "not a whole number", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "abc",
            ],
            &["--steps \"abc\"", "not a whole number", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "1e3",
            ],
            &["--steps \"1e3\"", "not a whole number", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "",
            ],
            &["--steps \"\"", "not a whole number", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "201",
            ],
            &["--steps 201", "2 to 200"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "99999999999999999999999",
            ],
            &["--steps 99999999999999999999999", "2 to 200"],
        ),
        // the WOB: reversed, at or below the wearflat load, above the string weight
        (
            &["--speed", "100 rpm", "--wob", "100 kN..60 kN"],
            &[
                "--wob \"100 kN..60 kN\"",
                "upper end must exceed the lower end",
            ],
        ),
        (
            &["--speed", "100 rpm", "--wob", "10 kN..60 kN"],
            &["--wob \"10 kN..60 kN\"", "wearflat load", "22.680 kN"],
        ),
        (
            &["--speed", "100 rpm..200 rpm", "--wob", "10 kN"],
            &["--wob \"10 kN\"", "wearflat load"],
        ),
        (
            &["--speed", "100 rpm", "--wob", "60 kN..600 kN"],
            &["--wob \"60 kN..600 kN\"", "string weight", "556.034 kN"],
        ),
        (
            &["--speed", "100 rpm..200 rpm", "--wob", "600 kN"],
            &["--wob \"600 kN\"", "string weight", "556.034 kN"],
        ),
        // the speed
        (
            &["--speed", "0 rpm..100 rpm", "--wob", "60 kN"],
            &["--speed \"0 rpm..100 rpm\"", "must be > 0"],
        ),
        (
            &["--speed", "200 rpm..100 rpm", "--wob", "60 kN"],
            &[
                "--speed \"200 rpm..100 rpm\"",
                "upper end must exceed the lower end",
            ],
        ),
        (
            &["--speed", "0 rpm", "--wob", "60 kN..100 kN"],
            &["--speed \"0 rpm\"", "must be > 0"],
        ),
        // the run options, shared with map
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--kick",
                "0",
            ],
            &["--kick 0", "(0, 0.5]"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--max-time",
                "1e9 s",
            ],
            &["--max-time \"1e9 s\"", "at most 10000 s"],
        ),
        (
            &[
                "--speed",
                "100 rpm",
                "--wob",
                "60 kN..100 kN",
                "--points-per-period",
                "2",
            ],
            &["--points-per-period 2", "8..=200"],
        ),
    ];
    for (extra, needles) in cases {
        refused(&with(&base, extra), needles);
        assert!(
            !out.exists(),
            "sweep {extra:?} was refused but wrote {out:?}"
        );
    }
    // the swept WOB range's example is a force
    for bad in ["100 kN..60 kN", "60 kN...100 kN"] {
        let err = refused(
            &with(&base, &["--speed", "100 rpm", "--wob", bad]),
            &[&format!("--wob {bad:?}"), "e.g. \"25 kN..300 kN\""],
        );
        assert!(!err.contains("rpm"), "sweep --wob {bad:?}: {err}");
    }
}

/// A tiny map (2 speeds x 1 or 2 WOBs, 2 s per run) as shard `shard` into `dir`.
fn tiny_shard(grid: &str, max_time: &str, shard: &str, dir: &Path) {
    ok(&with(
        &[
            "map",
            "--grid",
            grid,
            "--speed",
            "150 rpm..250 rpm",
            "--wob",
            "60 kN..220 kN",
            "--max-time",
            max_time,
            "--shard",
            shard,
            "--out",
        ],
        &[&path(dir)],
    ));
}

fn merge(out: &Path, dirs: &[&Path]) -> Vec<String> {
    let mut v = vec!["merge".to_string(), path(out)];
    v.extend(dirs.iter().map(|d| path(d)));
    v
}

/// `merge` refuses, with exit 2 and the first difference named, map shards of different
/// specs (--grid, --max-time), a map shard with a study shard, an incomplete set and a
/// directory that is no shard; the merge output directory is not created then.
#[test]
fn merge_refuses_map_shards_of_different_runs() {
    let t = tempfile::tempdir().unwrap();
    let d = |name: &str| t.path().join(name);
    tiny_shard("2x1", "2 s", "1/2", &d("a1"));
    tiny_shard("2x1", "2 s", "2/2", &d("a2"));
    tiny_shard("2x2", "2 s", "2/2", &d("grid2"));
    tiny_shard("2x1", "3 s", "2/2", &d("time2"));
    ok(&with(
        STUDY,
        &["--shard", "2/2", "--out", &path(&d("study2"))],
    ));
    let out = d("out");
    // the complete set merges
    ok(&merge(&out, &[&d("a2"), &d("a1")]));
    let _ = std::fs::remove_dir_all(&out);
    let err = refused(
        &merge(&out, &[&d("a1"), &d("grid2")]),
        &["different runs", "spec.wobs_N", "1 entries vs 2 entries"],
    );
    assert!(err.contains(&path(&d("grid2"))), "names the shard: {err}");
    refused(
        &merge(&out, &[&d("a1"), &d("time2")]),
        &["different runs", "spec.max_time_s: 2.0 vs 3.0"],
    );
    refused(
        &merge(&out, &[&d("a1"), &d("study2")]),
        &["different commands (map vs study)"],
    );
    refused(
        &merge(&out, &[&d("a1")]),
        &["shard 2/2 missing", "given: 1/2", "all 2 shards"],
    );
    refused(
        &merge(&out, &[&d("a1"), &d("a1")]),
        &["shard 1/2 given twice"],
    );
    refused(
        &merge(&out, &[&d("a1"), &d("nowhere")]),
        &["nowhere", "has no shard.json"],
    );
    assert!(!out.exists(), "a refused merge created {out:?}");
}

/// Sharded and unsharded maps are byte-identical: 2 shards (run with 1 rayon thread,
/// merged in reverse order) and 3 shards (one speed each) merge to the files of the
/// unsharded run (2 threads); a merge of the unsharded run's own checkpoint (shard 1/1)
/// gives them too; a shard holds rows only.
#[test]
fn sharded_maps_merge_to_the_unsharded_bytes() {
    let whole = reference().dir.as_path();
    let names: Vec<String> = files(whole).into_keys().collect();
    let mut expected: Vec<String> = MAP_OUTPUTS.iter().map(|s| s.to_string()).collect();
    expected.extend(["rows.jsonl".to_string(), "shard.json".to_string()]);
    expected.sort();
    assert_eq!(names, expected, "the unsharded run's files");
    let t = tempfile::tempdir().unwrap();
    for n in [2usize, 3] {
        let dirs: Vec<PathBuf> = (1..=n)
            .map(|i| {
                let d = t.path().join(format!("n{n}_s{i}"));
                let threads = if n == 2 { Some(1) } else { None };
                ok_with(
                    &with(MAP, &["--shard", &format!("{i}/{n}"), "--out", &path(&d)]),
                    threads,
                );
                let names: Vec<String> = files(&d).into_keys().collect();
                assert_eq!(
                    names,
                    ["rows.jsonl", "shard.json"],
                    "a shard holds rows only"
                );
                d
            })
            .collect();
        let merged = t.path().join(format!("merged{n}"));
        let mut order: Vec<&Path> = dirs.iter().map(|d| d.as_path()).collect();
        order.reverse();
        ok(&merge(&merged, &order));
        let names: Vec<String> = files(&merged).into_keys().collect();
        assert_eq!(names, MAP_OUTPUTS, "the merge writes the map's files only");
        assert_same_outputs(whole, &merged, &format!("{n} shards merged"));
    }
    let again = t.path().join("merged_checkpoint");
    ok(&merge(&again, &[whole]));
    assert_same_outputs(whole, &again, "the unsharded checkpoint merged");
}

/// The unsharded map with 1 rayon thread writes the bytes of the reference run with 2, and
/// its checkpoint holds the same rows (in whatever order they finished).
#[test]
fn map_is_the_same_whatever_the_thread_count() {
    let t = tempfile::tempdir().unwrap();
    let one = t.path().join("one");
    ok_with(&with(MAP, &["--out", &path(&one)]), Some(1));
    let whole = reference().dir.as_path();
    assert_same_outputs(whole, &one, "1 thread vs 2");
    let rows = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_to_string(d.join("rows.jsonl"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        v.sort();
        v
    };
    assert_eq!(rows(whole), rows(&one), "rows.jsonl, 1 thread vs 2");
    assert_eq!(
        std::fs::read(whole.join("shard.json")).unwrap(),
        std::fs::read(one.join("shard.json")).unwrap(),
        "shard.json, 1 thread vs 2"
    );
}

/// `--resume` after an interruption: with rows.jsonl cut to its first line, or its last
/// line cut in half, the resumed run writes the reference bytes; --resume with another
/// --grid in the same --out is refused (exit 2, naming the difference) and leaves the
/// checkpoint alone.
#[test]
fn resume_completes_a_cut_short_map_to_the_same_bytes() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("r");
    let args = with(MAP, &["--out", &path(&dir)]);
    let resume = with(&args, &["--resume"]);
    let whole = reference().dir.as_path();
    ok(&args);
    assert_same_outputs(whole, &dir, "the run to interrupt");
    let rows_path = dir.join("rows.jsonl");
    let full = std::fs::read_to_string(&rows_path).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    assert_eq!(lines.len(), 3, "one line per speed");
    // as if killed after the first speed: the outputs go, one row stays
    for f in MAP_OUTPUTS {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    std::fs::write(&rows_path, format!("{}\n", lines[0])).unwrap();
    ok(&resume);
    assert_same_outputs(whole, &dir, "resumed from the first row");
    // as if killed while writing the last line
    let full = std::fs::read_to_string(&rows_path).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let half: String = lines[2]
        .chars()
        .take(lines[2].chars().count() / 2)
        .collect();
    let cut = format!("{}\n{}\n{half}", lines[0], lines[1]);
    for f in MAP_OUTPUTS {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    std::fs::write(&rows_path, &cut).unwrap();
    let (_, err) = ok_with(&resume, None);
    assert!(err.contains("dropped 1 unreadable line"), "{err}");
    assert_same_outputs(whole, &dir, "resumed from a cut last line");
    // another grid in the same directory
    let before = files(&dir);
    let mut other = resume.clone();
    let g = other.iter().position(|a| a == "3x2").unwrap();
    other[g] = "3x3".to_string();
    refused(
        &other,
        &[
            "--resume",
            &path(&dir),
            "another `map` run",
            "spec.wobs_N[1]",
        ],
    );
    assert!(files(&dir) == before, "a refused --resume changed {dir:?}");
}

fn json(bytes: &[u8]) -> serde_json::Value {
    serde_json::from_slice(bytes).unwrap()
}

/// `map --json` prints exactly map.json; its class counts add up to the grid, agree with
/// the points' classes, and the grid is the one asked for.
#[test]
fn map_json_is_map_json_and_the_classes_add_up() {
    let r = reference();
    let file = std::fs::read(r.dir.join("map.json")).unwrap();
    assert!(r.stdout == file, "--json output differs from map.json");
    let doc = json(&file);
    assert_eq!(doc["schema"], "drillstab.map.v1");
    let res = &doc["result"];
    let n = res["speeds_rad_s"].as_array().unwrap().len();
    let m = res["wobs_N"].as_array().unwrap().len();
    assert_eq!((n, m), (3, 2), "--grid 3x2");
    assert_eq!(res["wobs_N"][0], 60000.0);
    assert_eq!(res["wobs_N"][1], 220000.0);
    let rpm = res["speeds_rad_s"][2].as_f64().unwrap() * 60.0 / (2.0 * std::f64::consts::PI);
    assert!((rpm - 250.0).abs() < 1e-6, "{rpm}");
    assert_eq!(res["max_time_s"], 20.0);
    let points = res["points"].as_array().unwrap();
    assert_eq!(points.len(), n * m);
    let classes = res["classes"].as_object().unwrap();
    let total: u64 = classes.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(total as usize, n * m, "class counts {classes:?}");
    for (class, count) in classes {
        let seen = points
            .iter()
            .filter(|p| p["class"] == class.as_str())
            .count();
        assert_eq!(seen as u64, count.as_u64().unwrap(), "class {class}");
    }
    assert_eq!(res["wob_max_N"].as_array().unwrap().len(), n);
    // the CSV has a header and one line per point
    let csv = std::fs::read_to_string(r.dir.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + n * m);
}

/// `sweep --json` over WOB at one speed writes sweep.{json,csv} and the two figures, prints
/// sweep.json, and records 2 x steps runs: up in ascending WOB, then down in descending
/// WOB. `--units field` changes the table and the figures but neither JSON nor CSV.
#[test]
fn sweep_runs_up_then_down_and_units_change_only_the_display() {
    let t = tempfile::tempdir().unwrap();
    let sweep = |units: &str, dir: &Path, json: bool| {
        let mut args = with(
            &[
                "--units",
                units,
                "sweep",
                "--speed",
                "200 rpm",
                "--wob",
                "60 kN..100 kN",
                "--steps",
                "3",
                "--max-time",
                "20 s",
                "--out",
            ],
            &[&path(dir)],
        );
        if json {
            args.push("--json".to_string());
        }
        String::from_utf8(ok(&args)).unwrap()
    };
    let (si, si_table, field) = (
        t.path().join("si"),
        t.path().join("si_table"),
        t.path().join("field"),
    );
    let stdout = sweep("si", &si, true);
    let names: Vec<String> = files(&si).into_keys().collect();
    assert_eq!(
        names,
        [
            "sweep.csv",
            "sweep.json",
            "sweep_rop.png",
            "sweep_rop.svg",
            "sweep_severity.png",
            "sweep_severity.svg"
        ]
    );
    let text = std::fs::read_to_string(si.join("sweep.json")).unwrap();
    assert_eq!(stdout, text, "--json prints sweep.json");
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["schema"], "drillstab.sweep.v1");
    let res = &doc["result"];
    assert_eq!(res["swept"], "wob");
    let runs = res["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2 * 3, "2 x steps runs");
    let leg = |dir: &str| -> Vec<f64> {
        runs.iter()
            .filter(|r| r["direction"] == dir)
            .map(|r| r["wob_N"].as_f64().unwrap())
            .collect()
    };
    let directions: Vec<&str> = runs
        .iter()
        .map(|r| r["direction"].as_str().unwrap())
        .collect();
    assert_eq!(
        directions,
        ["up", "up", "up", "down", "down", "down"],
        "up, then down"
    );
    assert_eq!(leg("up"), [60e3, 80e3, 100e3], "up in ascending WOB");
    assert_eq!(leg("down"), [100e3, 80e3, 60e3], "down in descending WOB");
    for r in runs {
        assert_eq!(r["speed_rpm"], 200.0);
    }
    let csv = std::fs::read_to_string(si.join("sweep.csv")).unwrap();
    assert!(
        csv.starts_with("direction,speed_rad_s,speed_rpm,wob_N,"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 6);

    let table_si = sweep("si", &si_table, false);
    let table_field = sweep("field", &field, false);
    assert!(
        table_si.contains("WOB [kN]") && table_si.contains("60.00"),
        "{table_si}"
    );
    assert!(
        table_field.contains("WOB [klbf]") && table_field.contains("13.49"),
        "{table_field}"
    );
    assert!(!table_field.contains("[kN]"), "{table_field}");
    for f in ["sweep.json", "sweep.csv"] {
        assert!(
            std::fs::read(si.join(f)).unwrap() == std::fs::read(field.join(f)).unwrap(),
            "{f} depends on --units"
        );
    }
    for f in ["sweep_severity.svg", "sweep_rop.svg"] {
        let a = std::fs::read_to_string(si.join(f)).unwrap();
        let b = std::fs::read_to_string(field.join(f)).unwrap();
        assert!(a.contains("kN") && !a.contains("klbf"), "{f} in SI");
        assert!(b.contains("klbf"), "{f} in field units");
    }
}

/// A map whose two points at 162.86 rpm are bistable (135 kN: the kick decays, the
/// stick-slip cycle of 300 kN followed down persists) and unstable (300 kN), with the
/// starts of its neighbour-started runs saved.
const BISTABLE_MAP: &[&str] = &[
    "map",
    "--speed",
    "162.86 rpm..170 rpm",
    "--wob",
    "135 kN..300 kN",
    "--save-states",
];

/// Each run of a map point is reproduced by one `drillstab simulate` from the start its
/// row records: the plain kick by `--perturb <kick_perturbation_rad_s>`, the stuck bit by
/// `--start stuck-bit`, the neighbour's attractor by `--from <large_from_state>` (written
/// by `--save-states`), each over the map's longest time; the simulated regime is the one
/// of the row (a run the map stopped on departing is not a regime to reproduce). The map
/// has a bistable point, whose two classes are both reproduced.
#[test]
fn a_map_cell_is_reproduced_by_one_simulation_from_its_recorded_start() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("m");
    let doc = json(&ok(&with(
        BISTABLE_MAP,
        &[
            "--grid",
            "1x2",
            "--max-time",
            "200 s",
            "--out",
            &path(&dir),
            "--json",
            "-q",
        ],
    )));
    let res = &doc["result"];
    let max_time = res["max_time_s"].as_f64().unwrap();
    let points = res["points"].as_array().unwrap();
    assert_eq!(points[0]["class"], "bistable", "{}", points[0]);
    let mut reproduced = 0;
    for (k, p) in points.iter().enumerate() {
        let speed = format!("{} rpm", p["speed_rpm"].as_f64().unwrap());
        let wob = format!("{} N", p["wob_N"].as_f64().unwrap());
        for run in ["kick", "large"] {
            let r = &p[run];
            if r["end"] == "departing" {
                continue;
            }
            let start: Vec<String> = match r["start"].as_str().unwrap() {
                "kick" => {
                    let kick = r["perturbation_rad_s"].as_f64().unwrap();
                    vec!["--perturb".into(), format!("{kick} rad/s")]
                }
                "stuck-bit" => vec!["--start".into(), "stuck-bit".into()],
                "neighbour" => {
                    let file = dir.join(r["from_state"].as_str().unwrap());
                    assert!(file.is_file(), "{file:?}");
                    // the neighbour is the next higher WOB at the same speed
                    assert_eq!(r["from_speed_rad_s"], p["speed_rad_s"]);
                    assert_eq!(r["from_wob_N"], points[k + 1]["wob_N"]);
                    vec!["--from".into(), path(&file)]
                }
                other => panic!("start {other} of {p}"),
            };
            let out = t.path().join(format!("sim_{k}_{run}"));
            let mut args: Vec<String> = [
                "simulate",
                "-q",
                "--no-plots",
                "--json",
                "--speed",
                &speed,
                "--wob",
                &wob,
                "--rows",
                "10",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            args.extend(["--duration".into(), format!("{max_time} s")]);
            args.extend(start);
            args.extend(["--out".into(), path(&out)]);
            let sim = json(&ok(&args));
            assert_eq!(
                sim["result"]["regime"], r["regime"],
                "point {k} run {run}: drillstab {args:?}"
            );
            reproduced += 1;
        }
    }
    assert!(reproduced >= 3, "{reproduced} runs reproduced");
}

/// `--save-states` in shards: the merge gathers every shard's states/ into the states/ of
/// the unsharded run, byte for byte, and the rows name them alike.
#[test]
fn saved_states_of_shards_merge_to_those_of_the_unsharded_run() {
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    let map = with(BISTABLE_MAP, &["--grid", "2x2", "--max-time", "40 s", "-q"]);
    ok(&with(&map, &["--out", &path(&whole)]));
    let shards: Vec<PathBuf> = (1..=2)
        .map(|i| {
            let d = t.path().join(format!("s{i}"));
            ok(&with(
                &map,
                &["--shard", &format!("{i}/2"), "--out", &path(&d)],
            ));
            d
        })
        .collect();
    let merged = t.path().join("merged");
    ok(&merge(&merged, &[&shards[0], &shards[1]]));
    assert_same_outputs(&whole, &merged, "2 shards with --save-states");
    let states = files(&whole.join("states"));
    assert_eq!(states.len(), 2, "one neighbour start per speed");
    assert!(states == files(&merged.join("states")), "states/ differ");
    let csv = std::fs::read_to_string(whole.join("map.csv")).unwrap();
    for name in states.keys() {
        assert!(
            csv.contains(&format!("states/{name}")),
            "{name} not in {csv}"
        );
    }
}
