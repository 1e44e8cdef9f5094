//! The documentation a user is pointed to exists in the repository: no `--help` text cites a
//! file outside it (the old spec, `MODEL.md` / `VALIDATION.md` / `shared/`), every `docs/…`
//! path in the help texts and the README exists (with its `#anchor`, if any, a heading of that
//! file), and the relative links between the Markdown files resolve.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn help(args: &[&str]) -> String {
    let out = Command::cargo_bin("drillstab")
        .unwrap()
        .env("RUST_BACKTRACE", "0")
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success(), "{args:?} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// `drillstab --help` and the long help of every subcommand, with the command as a label.
fn all_help_texts() -> Vec<(String, String)> {
    let top = help(&["--help"]);
    let mut out = vec![("drillstab".to_string(), top.clone())];
    let commands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 10, "subcommands not found in:\n{top}");
    for c in commands {
        let text = help(&[&c, "--help"]);
        out.push((format!("drillstab {c}"), text));
    }
    out
}

/// GitHub's anchor of a Markdown heading: lower case, spaces to hyphens, punctuation dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(markdown: &str) -> Vec<String> {
    let mut in_code = false;
    let mut out = Vec::new();
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if !in_code && line.starts_with('#') {
            out.push(slug(line.trim_start_matches('#')));
        }
    }
    out
}

/// Checks that `target` ("docs/model.md#mechanism", "../README.md", "model.md") exists,
/// resolved against `base`; returns a description of what is wrong.
fn check_target(base: &Path, target: &str) -> Result<(), String> {
    let (path, anchor) = match target.split_once('#') {
        Some((p, a)) => (p, Some(a)),
        None => (target, None),
    };
    let file = if path.is_empty() {
        return Ok(()); // a link within the same page is checked by the page's own anchors
    } else {
        base.join(path)
    };
    if !file.exists() {
        return Err(format!("{target}: {} does not exist", file.display()));
    }
    if let Some(a) = anchor {
        let text = std::fs::read_to_string(&file).map_err(|e| format!("{target}: {e}"))?;
        if !anchors(&text).iter().any(|h| h == a) {
            return Err(format!("{target}: no heading with the anchor #{a}"));
        }
    }
    Ok(())
}

/// Every `docs/…` path written in `text`.
fn docs_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("docs/") {
        // only a path that starts a word ("see docs/x", "(docs/x", "`docs/x")
        let before = rest[..i].chars().next_back();
        let tail = &rest[i..];
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || "/._-#".contains(c)))
            .unwrap_or(tail.len());
        let path = tail[..end].trim_end_matches(['.', ',']).to_string();
        if before.is_none_or(|c| !c.is_alphanumeric() && c != '/' && c != '.') && path != "docs/" {
            out.push(path);
        }
        rest = &tail[end.max(5)..];
    }
    out
}

/// Help texts still citing the old spec, in files being rewritten elsewhere: each entry is
/// (command, the text it still contains). docs/REFERENCE-MAP.md gives the replacement; once it
/// is applied, the entry must go (the test fails on an entry that no longer occurs).
const NOT_YET_REPLACED: &[(&str, &str)] = &[];

#[test]
fn no_help_text_cites_files_outside_the_repository() {
    let mut found = Vec::new();
    for (cmd, text) in all_help_texts() {
        for bad in [
            "MODEL.md",
            "VALIDATION.md",
            "shared/",
            "MODEL §",
            "VALIDATION ",
        ] {
            for (i, _) in text.match_indices(bad) {
                let line_start = text[..i].rfind('\n').map_or(0, |k| k + 1);
                let line_end = text[i..].find('\n').map_or(text.len(), |k| i + k);
                let line = &text[line_start..line_end];
                let known = NOT_YET_REPLACED
                    .iter()
                    .any(|(c, t)| *c == cmd && line.contains(t));
                if !known {
                    found.push(format!(
                        "`{cmd} --help`: {}",
                        text[line_start..line_end].trim()
                    ));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "help texts cite files outside the repository:\n{}",
        found.join("\n")
    );
    let texts = all_help_texts();
    for (cmd, t) in NOT_YET_REPLACED {
        assert!(
            texts.iter().any(|(c, text)| c == cmd && text.contains(t)),
            "`{cmd} --help` no longer contains {t:?}: remove it from NOT_YET_REPLACED"
        );
    }
}

#[test]
fn every_docs_path_in_help_and_readme_exists() {
    let root = root();
    let mut texts = all_help_texts();
    texts.push((
        "README.md".to_string(),
        std::fs::read_to_string(root.join("README.md")).unwrap(),
    ));
    let mut seen = 0;
    let mut errors = Vec::new();
    for (what, text) in &texts {
        for p in docs_paths(text) {
            seen += 1;
            if let Err(e) = check_target(&root, &p) {
                errors.push(format!("{what}: {e}"));
            }
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    assert!(
        seen >= 5,
        "only {seen} docs/ paths found; is the README pointing into docs/?"
    );
}

#[test]
fn links_between_the_markdown_files_resolve() {
    let root = root();
    let mut files = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    assert!(
        files.len() >= 5,
        "docs/ should hold README, model, parameters, outputs, validation"
    );
    let mut errors = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let base = f.parent().unwrap();
        let own = anchors(&text);
        let mut rest = text.as_str();
        while let Some(i) = rest.find("](") {
            let tail = &rest[i + 2..];
            let end = tail.find(')').unwrap_or(tail.len());
            let target = &tail[..end];
            rest = &tail[end..];
            if target.contains("://") {
                continue;
            }
            let r = match target.strip_prefix('#') {
                Some(a) if !own.iter().any(|h| h == a) => {
                    Err(format!("{target}: no heading with that anchor"))
                }
                Some(_) => Ok(()),
                None => check_target(base, target),
            };
            if let Err(e) = r {
                errors.push(format!("{}: {e}", f.display()));
            }
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

#[test]
fn slugs_follow_github() {
    assert_eq!(
        slug(" W0_max and the threshold speed"),
        "w0_max-and-the-threshold-speed"
    );
    assert_eq!(
        slug(" The paper's claims C1 to C6"),
        "the-papers-claims-c1-to-c6"
    );
    assert_eq!(slug(" Bit-rock law"), "bit-rock-law");
    assert_eq!(
        docs_paths("see docs/model.md#mechanism, and (docs/outputs.md). mydocs/x"),
        vec!["docs/model.md#mechanism", "docs/outputs.md"]
    );
}
