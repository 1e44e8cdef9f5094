//! A self-contained HTML report: inline SVG figures, tables, no external resources.

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One numbered section of the report.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// HTML id, e.g. "fig-chart"
    pub id: String,
    /// The figure title.
    pub title: String,
    /// Paragraph(s) before the figures (HTML).
    pub intro: String,
    /// Inline SVG documents.
    pub figures: Vec<String>,
    /// A table (HTML) after the figures.
    pub table: String,
    /// Files written for this section.
    pub files: Vec<String>,
    /// Whether the section has content or says why it does not.
    pub missing: Option<String>,
}

/// A table from a header and rows of cells (text, escaped here).
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut t = String::from("<table>\n<thead><tr>");
    for h in header {
        t.push_str(&format!("<th>{}</th>", escape(h)));
    }
    t.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        t.push_str("<tr>");
        for c in r {
            t.push_str(&format!("<td>{}</td>", escape(c)));
        }
        t.push_str("</tr>\n");
    }
    t.push_str("</tbody></table>\n");
    t
}

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1000px;\
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}h1{font-size:1.6em}\
h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}td,th{border:1px solid #ccc;\
padding:.25em .6em;text-align:left}th{background:#f2f2f2}.figure svg{max-width:100%;height:auto;\
display:block;margin:.8em 0}.files{color:#666;font-size:.85em}.findings li{margin:.3em 0}\
.missing{background:#fff4e5;padding:.6em;border-left:4px solid #e69f00}";

/// The whole document.
pub fn document(title: &str, preamble: &str, sections: &[Section]) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n{preamble}\n",
        escape(title),
        escape(title)
    );
    h.push_str("<h2>Figures and tables</h2>\n<nav><ol>\n");
    for s in sections {
        h.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            s.id,
            escape(&s.title)
        ));
    }
    h.push_str("</ol></nav>\n");
    for s in sections {
        h.push_str(&format!(
            "<section class=\"figure\" id=\"{}\">\n<h2>{}</h2>\n{}\n",
            s.id,
            escape(&s.title),
            s.intro
        ));
        if let Some(why) = &s.missing {
            h.push_str(&format!("<p class=\"missing\">{}</p>\n", escape(why)));
        }
        for f in &s.figures {
            // drop the XML prolog, keep the <svg> element
            let svg = f.find("<svg").map_or(f.as_str(), |i| &f[i..]);
            h.push_str(svg);
            h.push('\n');
        }
        h.push_str(&s.table);
        if !s.files.is_empty() {
            h.push_str(&format!(
                "<p class=\"files\">Files: {}</p>\n",
                escape(&s.files.join(", "))
            ));
        }
        h.push_str("</section>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn document_holds_sections_and_escapes_text() {
        let s = Section {
            id: "fig-a".into(),
            title: "W0 < W_f & more".into(),
            figures: vec!["<?xml version=\"1.0\"?><svg width=\"1\"></svg>".into()],
            table: table(&["a"], &[vec!["<1>".into()]]),
            ..Default::default()
        };
        let d = document("t", "<p>x</p>", &[s]);
        assert!(d.contains("<section class=\"figure\" id=\"fig-a\">"));
        assert!(d.contains("W0 &lt; W_f &amp; more"));
        assert!(d.contains("<td>&lt;1&gt;</td>"));
        assert!(d.contains("<svg width=\"1\"></svg>") && !d.contains("<?xml"));
    }
}
