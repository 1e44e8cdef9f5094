//! Figures follow `--units` (CSV stays SI); the ROP files carry the stability verdict.

use assert_cmd::Command;

fn cmd() -> Command {
    let mut c = Command::cargo_bin("drillstab").unwrap();
    c.env("RUST_BACKTRACE", "0");
    c
}

fn rop(units: &str, dir: &std::path::Path) {
    cmd()
        .args(["--units", units, "rop", "--points", "7", "--out"])
        .arg(dir)
        .assert()
        .success();
}

#[test]
fn rop_figures_follow_units_and_csv_stays_si() {
    let si = tempfile::tempdir().unwrap();
    let field = tempfile::tempdir().unwrap();
    rop("si", si.path());
    rop("field", field.path());
    let svg = |d: &tempfile::TempDir, f: &str| std::fs::read_to_string(d.path().join(f)).unwrap();
    let wob_si = svg(&si, "rop_vs_wob.svg");
    let wob_field = svg(&field, "rop_vs_wob.svg");
    assert!(wob_si.contains("WOB W0 [kN]") && wob_si.contains("V0 [m/h]"));
    assert!(wob_field.contains("WOB W0 [klbf]") && wob_field.contains("V0 [ft/h]"));
    assert!(!wob_field.contains("[kN]"));
    // the unstable part is drawn and explained
    assert!(wob_field.contains("dashed: steady drilling unstable"));
    assert!(svg(&field, "rop_vs_speed.svg").contains("W0 = 8.99 klbf"));
    // the CSV is the same in both systems, SI, with the verdict columns
    for f in ["rop_vs_speed.csv", "rop_vs_wob.csv"] {
        let a = svg(&si, f);
        assert_eq!(a, svg(&field, f), "{f}");
        assert!(a.starts_with(
            "swept,speed_rad_s,speed_rpm,wob_N,rop_m_s,rop_m_h,depth_of_cut_m,stable,mechanism\n"
        ));
        assert!(a.contains(",true,\n") && a.contains(",false,"), "{f}");
    }
}
