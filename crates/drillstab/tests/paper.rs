//! Issue #6: `drillstab paper` writes a self-contained report with every figure, and the
//! paper's claim C6 (steady axial speed) from computed numbers.

use drillstab::analysis::DrillingModel;
use drillstab::params::Params;
use drillstab::report::paper::{write_paper, PaperOptions};
use drillstab::report::units::UnitSystem;

#[test]
fn report_has_every_section_with_content() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    let dir = std::env::temp_dir().join(format!("drillstab-paper-{}", std::process::id()));
    let summary = write_paper(
        &Params::truncated(8, 4),
        &dir,
        &PaperOptions::quick(),
        &drillstab::task::Silent,
    )
    .unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // self-contained: no external scripts, styles or images
    for external in ["<script", "<link", "src=\"http", "<img"] {
        assert!(!html.contains(external), "report refers to {external}");
    }
    let sections = [
        "fig-chart",
        "fig-damping",
        "fig-top",
        "fig-variants",
        "fig-top-drive",
        "fig-parameters",
        "fig-rop",
        "tab-convergence",
        "fig-time",
        "fig-nonlinear",
    ];
    for id in sections {
        let start = html
            .find(&format!("id=\"{id}\""))
            .unwrap_or_else(|| panic!("no section {id}"));
        let end = html[start..].find("</section>").unwrap() + start;
        let body = &html[start..end];
        let has_figure = body.contains("<svg") && body.contains("<polyline");
        let has_table = body.contains("<table") && body.contains("<td>");
        assert!(has_figure || has_table, "section {id} is empty");
        assert!(
            !body.contains("class=\"missing\""),
            "section {id} says it is missing"
        );
    }
    // 7 parameter studies, 2 time-domain runs
    let params = &html[html.find("id=\"fig-parameters\"").unwrap()..];
    let params = &params[..params.find("</section>").unwrap()];
    assert_eq!(params.matches("<svg").count(), 7);
    assert!(summary.findings.len() >= 9, "{:?}", summary.findings);
    assert!(summary.findings[0].contains("threshold speed"));
    // a comparison never reads "x instead of x": equal values are said to be the same
    for f in &summary.findings {
        let words: Vec<&str> = f.split(' ').collect();
        for (i, w) in words.iter().enumerate().filter(|(_, w)| **w == "instead") {
            let before = words[..i]
                .iter()
                .rev()
                .take(2)
                .rev()
                .copied()
                .collect::<Vec<_>>();
            let after = words[i + 2..].iter().take(2).copied().collect::<Vec<_>>();
            let trim = |v: Vec<&str>| v.join(" ").trim_end_matches(['.', ';', ',']).to_string();
            assert_ne!(trim(before), trim(after), "{f} (word {w} at {i})");
        }
    }
    for f in &summary.files {
        let len = std::fs::metadata(f).unwrap().len();
        assert!(len > 100, "{}: {len} bytes", f.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--units field`: every sentence of every section (the findings, the intros, the tables)
/// gives forces in klbf, ROP in ft/h and depths of cut in inches; none says kN, kN·m, m/h or
/// mm per revolution.
#[test]
fn field_report_has_no_si_units_in_its_text() {
    faer::set_global_parallelism(faer::Par::Seq);
    let dir = std::env::temp_dir().join(format!("drillstab-paper-field-{}", std::process::id()));
    let options = PaperOptions {
        units: UnitSystem::Field,
        ..PaperOptions::quick()
    };
    let summary = write_paper(
        &Params::truncated(8, 4),
        &dir,
        &options,
        &drillstab::task::Silent,
    )
    .unwrap();
    let findings = summary.findings.join("\n");
    for si in [" kN", "kN·m", " m/h", " mm per"] {
        assert!(!findings.contains(si), "findings say {si:?}:\n{findings}");
    }
    for field in ["klbf", "ft/h", "in per revolution"] {
        assert!(
            findings.contains(field),
            "findings lack {field:?}:\n{findings}"
        );
    }
    // the document's text outside the figures (whose axes have their own test)
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let mut text = String::new();
    let mut rest = html.as_str();
    while let Some(a) = rest.find("<svg") {
        text.push_str(&rest[..a]);
        rest = rest[a..].find("</svg>").map_or("", |b| &rest[a + b..]);
    }
    text.push_str(rest);
    for si in [" kN", "kN·m", "[kN", " m/h", " mm per"] {
        let line = text.lines().find(|l| l.contains(si));
        assert!(line.is_none(), "the report's text says {si:?}: {line:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn c6_steady_axial_speed() {
    // faer's parallelism is the host's choice: sequential, as in the CLI
    faer::set_global_parallelism(faer::Par::Seq);
    // V0 = Ω(W0 − W_f)/(2πaζε + c_rΩ): zero for W0 ≤ W_f, ∝ Ω and affine in W0 when c_r = 0
    let model = DrillingModel::new(&Params::truncated(8, 4)).unwrap();
    let w_f = model.bit.wearflat_force();
    assert!(model.steady(10.0, w_f).is_err() && model.steady(10.0, 0.5 * w_f).is_err());
    let v = |s: f64, w: f64| model.steady(s, w).unwrap().v0;
    for &w in &[40e3, 100e3, 200e3] {
        // proportional to Ω
        assert!((v(20.0, w) / v(10.0, w) - 2.0).abs() < 1e-12);
    }
    // affine in W0: equal increments, and zero extrapolated at W_f
    let (a, b, c) = (v(15.0, 50e3), v(15.0, 100e3), v(15.0, 150e3));
    assert!(((c - b) - (b - a)).abs() < 1e-12 * c);
    assert!((a - (b - a) * (50e3 - w_f) / 50e3).abs() < 1e-12 * b);
    // with rigid-body drag it saturates in Ω at (W0 − W_f)/c_r
    let p = Params::truncated(8, 4)
        .with_override("damping.rigid_body_drag", "2e4 N*s/m")
        .unwrap();
    let dragged = DrillingModel::new(&p).unwrap();
    let limit = (100e3 - w_f) / 2e4;
    let pi2_azeta_eps = 2.0 * std::f64::consts::PI * model.bit.cutting_wob_per_depth();
    let exact = |s: f64| limit * 2e4 * s / (pi2_azeta_eps + 2e4 * s);
    let v_fast = dragged.steady(1e4, 100e3).unwrap().v0;
    let v_slow = dragged.steady(10.0, 100e3).unwrap().v0;
    assert!(
        (v_fast - exact(1e4)).abs() < 1e-12 * limit && (v_slow - exact(10.0)).abs() < 1e-12 * limit
    );
    assert!(
        v_slow < v_fast && v_fast < limit && dragged.steady(1e7, 100e3).unwrap().v0 > 0.999 * limit
    );
}
