//! `--shard i/N` and `drillstab merge` (docs/sharding.md): the merged files are
//! byte-identical to an unsharded run's, bad shards and mixed runs are refused with exit 2,
//! and the recipes of examples/sharding/ work (GNU parallel here and in CI, SLURM where a
//! real one is installed).

use assert_cmd::Command;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn drillstab() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A small study (3 values x 5 speeds, no SDM confirmation: well under a second).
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

/// Runs drillstab and returns stdout; panics with stderr on failure.
fn ok(args: &[String]) -> Vec<u8> {
    let out = drillstab().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "drillstab {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Runs drillstab expecting exit 2; returns stderr.
fn refused(args: &[String]) -> String {
    let out = drillstab().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "drillstab {args:?}: {err}");
    err
}

fn path(p: &Path) -> String {
    p.display().to_string()
}

/// Every file of `dir` (the lock file aside, whose content is the writer's process id).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_name() != ".drillstab.lock")
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// The same file names with the same bytes.
fn assert_same_files(expected: &Path, got: &Path) {
    let (a, b) = (files(expected), files(got));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "file names differ"
    );
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{name} differs between {} and {}",
            expected.display(),
            got.display()
        );
    }
}

/// Runs `args` as shards 1..=n into `dir/s1..sn`; returns the directories.
fn shards(args: &[&str], n: usize, dir: &Path) -> Vec<PathBuf> {
    (1..=n)
        .map(|i| {
            let d = dir.join(format!("s{i}"));
            ok(&with(
                args,
                &["--shard", &format!("{i}/{n}"), "--out", &path(&d)],
            ));
            d
        })
        .collect()
}

fn merge(out: &Path, dirs: &[&PathBuf]) -> Vec<String> {
    let mut v = vec!["merge".to_string(), path(out)];
    v.extend(dirs.iter().map(|d| path(d)));
    v
}

#[test]
fn merged_study_is_byte_identical_to_the_unsharded_run() {
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    let stdout = ok(&with(STUDY, &["--out", &path(&whole)]));
    let s = shards(STUDY, 3, t.path());
    for d in &s {
        let names: Vec<String> = files(d).into_keys().collect();
        assert_eq!(
            names,
            ["rows.jsonl", "shard.json"],
            "a shard holds rows only"
        );
    }
    let merged = t.path().join("merged");
    // the directories in any order
    let merged_stdout = ok(&merge(&merged, &[&s[2], &s[0], &s[1]]));
    assert_same_files(&whole, &merged);
    let names: Vec<String> = files(&merged).into_keys().collect();
    for f in [
        "study.csv",
        "wob_limit.csv",
        "wob_limit.json",
        "wob_limit.png",
        "wob_limit.svg",
    ] {
        assert!(names.iter().any(|n| n == f), "{f} missing: {names:?}");
    }
    assert_eq!(
        String::from_utf8_lossy(&stdout),
        String::from_utf8_lossy(&merged_stdout),
        "merge prints the run's summary"
    );
}

#[test]
fn field_units_and_more_shards_than_some_need() {
    // the figures' unit system is part of the spec; 7 shards of 2 x (3 + 1) = 8 units
    let args = [
        "--units",
        "field",
        "study",
        "--vary",
        "string.section.BHA.length=150 m,250 m",
        "--points",
        "3",
        "--no-confirm",
    ];
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    ok(&with(&args, &["--out", &path(&whole)]));
    let s = shards(&args, 7, t.path());
    let merged = t.path().join("merged");
    ok(&merge(&merged, &s.iter().collect::<Vec<_>>()));
    assert_same_files(&whole, &merged);
    // SI figures are another run
    let si = t.path().join("si");
    ok(&with(&args[2..], &["--shard", "1/7", "--out", &path(&si)]));
    let err = refused(&merge(&t.path().join("m2"), &[&si, &s[1]]));
    assert!(err.contains("spec.units: \"si\" vs \"field\""), "{err}");
}

#[test]
fn resume_continues_a_cut_short_shard() {
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    ok(&with(STUDY, &["--out", &path(&whole)]));
    let s = shards(STUDY, 2, t.path());
    // an interruption: the manifest not yet complete, the last row cut in the middle
    let rows = s[0].join("rows.jsonl");
    let text = std::fs::read_to_string(&rows).unwrap();
    let cut = text.len() - text.lines().last().unwrap().len() / 2 - 1;
    std::fs::write(&rows, &text[..cut]).unwrap();
    let manifest = s[0].join("shard.json");
    let m = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(
        &manifest,
        m.replace("\"complete\": true", "\"complete\": false"),
    )
    .unwrap();
    let err = refused(&merge(&t.path().join("m0"), &[&s[0], &s[1]]));
    assert!(err.contains("incomplete"), "{err}");
    ok(&with(
        STUDY,
        &["--shard", "1/2", "--out", &path(&s[0]), "--resume"],
    ));
    let merged = t.path().join("merged");
    ok(&merge(&merged, &[&s[0], &s[1]]));
    assert_same_files(&whole, &merged);
    // --resume in a shard of another run is refused
    let other = with(
        &STUDY[..2],
        &[
            "rock.intrinsic_specific_energy=50 MPa,60 MPa",
            "--points",
            "5",
            "--no-confirm",
        ],
    );
    let err = refused(&with(
        &other,
        &["--shard", "1/2", "--out", &path(&s[0]), "--resume"],
    ));
    assert!(
        err.contains("--resume") && err.contains("spec.values"),
        "{err}"
    );
}

#[test]
fn merge_refuses_shards_that_do_not_make_one_run() {
    let t = tempfile::tempdir().unwrap();
    let s = shards(STUDY, 3, t.path());
    let out = t.path().join("out");
    // mixed specs: a shard of another value list
    let other_dir = t.path().join("other");
    let other = with(
        &STUDY[..2],
        &[
            "rock.intrinsic_specific_energy=50 MPa,65 MPa,70 MPa",
            "--points",
            "5",
            "--no-confirm",
        ],
    );
    ok(&with(
        &other,
        &["--shard", "2/3", "--out", &path(&other_dir)],
    ));
    let err = refused(&merge(&out, &[&s[0], &other_dir, &s[2]]));
    assert!(
        err.contains("different runs") && err.contains("spec.values[1]: \"60 MPa\" vs \"65 MPa\""),
        "{err}"
    );
    // missing index
    let err = refused(&merge(&out, &[&s[0], &s[2]]));
    assert!(err.contains("shard 2/3 missing"), "{err}");
    // repeated index
    let err = refused(&merge(&out, &[&s[0], &s[1], &s[1], &s[2]]));
    assert!(err.contains("shard 2/3 given twice"), "{err}");
    // another split of the same run
    let two = t.path().join("two");
    ok(&with(STUDY, &["--shard", "1/2", "--out", &path(&two)]));
    let err = refused(&merge(&out, &[&s[0], &two]));
    assert!(err.contains("split the run differently"), "{err}");
    // not a shard directory
    let empty = t.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = refused(&merge(&out, &[&s[0], &empty]));
    assert!(err.contains("has no shard.json"), "{err}");
    // another command
    let forged = t.path().join("forged");
    std::fs::create_dir(&forged).unwrap();
    for f in ["rows.jsonl", "shard.json"] {
        let text = std::fs::read_to_string(s[1].join(f)).unwrap();
        std::fs::write(
            forged.join(f),
            text.replace("\"command\": \"study\"", "\"command\": \"map\""),
        )
        .unwrap();
    }
    let err = refused(&merge(&out, &[&s[0], &forged, &s[2]]));
    assert!(err.contains("different commands (study vs map)"), "{err}");
    // a command this drillstab cannot merge; a study's spec under the name of a command
    // it can merge (map) is not that command's spec
    for (command, needle) in [
        ("nosuch", "cannot merge (accepted: study, map)"),
        ("map", "not a `map` spec"),
    ] {
        let mut all = Vec::new();
        for (i, d) in s.iter().enumerate() {
            let f = t.path().join(format!("forged_{command}{i}"));
            std::fs::create_dir(&f).unwrap();
            for name in ["rows.jsonl", "shard.json"] {
                let text = std::fs::read_to_string(d.join(name)).unwrap();
                std::fs::write(
                    f.join(name),
                    text.replace(
                        "\"command\": \"study\"",
                        &format!("\"command\": \"{command}\""),
                    ),
                )
                .unwrap();
            }
            all.push(f);
        }
        let err = refused(&merge(&out, &all.iter().collect::<Vec<_>>()));
        assert!(err.contains(needle), "{err}");
    }
    // an incomplete shard: the manifest says so
    let m = std::fs::read_to_string(s[1].join("shard.json")).unwrap();
    std::fs::write(
        s[1].join("shard.json"),
        m.replace("\"complete\": true", "\"complete\": false"),
    )
    .unwrap();
    let err = refused(&merge(&out, &[&s[0], &s[1], &s[2]]));
    assert!(
        err.contains("shard 2/3") && err.contains("incomplete"),
        "{err}"
    );
    // ... or a row is missing
    std::fs::write(s[1].join("shard.json"), &m).unwrap();
    let rows = std::fs::read_to_string(s[1].join("rows.jsonl")).unwrap();
    let first = rows.lines().next().unwrap().len() + 1;
    std::fs::write(s[1].join("rows.jsonl"), &rows[first..]).unwrap();
    let err = refused(&merge(&out, &[&s[0], &s[1], &s[2]]));
    assert!(err.contains("incomplete"), "{err}");
    assert!(!out.join("wob_limit.json").exists(), "nothing merged");
}

#[test]
fn bad_shard_options_get_exit_2() {
    let t = tempfile::tempdir().unwrap();
    let out = path(&t.path().join("s"));
    for bad in ["4/3", "0/3", "a/b", "3", "1/0", "1/10001"] {
        let err = refused(&with(STUDY, &["--shard", bad, "--out", &out]));
        assert!(
            err.contains(&format!("--shard {bad:?}")) && err.contains("accepted: i/N"),
            "{bad}: {err}"
        );
    }
    let err = refused(&with(STUDY, &["--shard", "1/3"]));
    assert!(err.contains("--shard 1/3 needs --out"), "{err}");
    let err = refused(&with(STUDY, &["--shard", "1/3", "--out", &out, "--json"]));
    assert!(err.contains("--json"), "{err}");
    let err = refused(&with(
        STUDY,
        &["--shard", "1/3", "--out", &out, "--check-convergence"],
    ));
    assert!(err.contains("--check-convergence"), "{err}");
    let err = refused(&with(STUDY, &["--resume"]));
    assert!(err.contains("--resume"), "{err}");
}

fn unsharded_reference(dir: &Path) -> PathBuf {
    let whole = dir.join("whole");
    ok(&with(STUDY, &["--out", &path(&whole)]));
    whole
}

fn found(program: &str) -> bool {
    std::process::Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// examples/sharding/gnu_parallel.sh on the small study. CI (.ci/run) installs GNU parallel
/// and sets DRILLSTAB_REQUIRE_PARALLEL=1, so there a missing `parallel` fails the test.
#[test]
fn gnu_parallel_recipe() {
    if !found("parallel") {
        assert!(
            std::env::var("DRILLSTAB_REQUIRE_PARALLEL").as_deref() != Ok("1"),
            "GNU parallel is not installed but DRILLSTAB_REQUIRE_PARALLEL=1"
        );
        eprintln!("skipped: GNU parallel not found (apt-get install parallel)");
        return;
    }
    let t = tempfile::tempdir().unwrap();
    let whole = unsharded_reference(t.path());
    let out = t.path().join("out");
    let run = std::process::Command::new("bash")
        .arg(root().join("examples/sharding/gnu_parallel.sh"))
        .args(["3", &path(&out), "--"])
        .args(STUDY)
        .env("DRILLSTAB", env!("CARGO_BIN_EXE_drillstab"))
        .env("JOBS", "2")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "gnu_parallel.sh failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_same_files(&whole, &out);
    for i in 1..=3 {
        assert!(out
            .with_extension("shards")
            .join(i.to_string())
            .join("shard.json")
            .exists());
    }
}

/// examples/sharding/slurm_array.sbatch against a real (single-node) SLURM: runs only where
/// `sinfo` reaches a controller with a node up and `sbatch` exists.
#[test]
fn slurm_recipe() {
    // `sinfo` asks the controller (`--version` would not): the nodes that can take a job
    let sinfo = std::process::Command::new("sinfo")
        .args(["-h", "-t", "idle,mix,alloc", "-o", "%n"])
        .output();
    match &sinfo {
        Err(_) => {
            eprintln!("skipped: no SLURM on this machine (sinfo not found)");
            return;
        }
        Ok(o) if !o.status.success() => {
            let err = String::from_utf8_lossy(&o.stderr);
            eprintln!(
                "skipped: no working SLURM on this machine (sinfo: {})",
                err.lines().next().unwrap_or("failed")
            );
            return;
        }
        Ok(o) if o.stdout.iter().all(u8::is_ascii_whitespace) => {
            eprintln!("skipped: SLURM has no node up (sinfo -t idle,mix,alloc lists none)");
            return;
        }
        Ok(_) => {}
    }
    if !found("sbatch") {
        eprintln!("skipped: no SLURM on this machine (sinfo found, sbatch not found)");
        return;
    }
    // a directory the compute node sees: this one (single-node SLURM)
    let t = tempfile::tempdir_in(root().join("target")).unwrap();
    let whole = unsharded_reference(t.path());
    let out = t.path().join("out");
    let run = std::process::Command::new("bash")
        .arg(root().join("examples/sharding/slurm_array.sbatch"))
        .args(["3", &path(&out), "--"])
        .args(STUDY)
        .current_dir(t.path())
        .env("DRILLSTAB", env!("CARGO_BIN_EXE_drillstab"))
        .env("DRILLSTAB_SLURM_WAIT", "1")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "slurm_array.sbatch failed: {}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    assert_same_files(&whole, &out);
}
