//! One self-contained HTML report of a run (`--report FILE.html`): the parameters, the grid
//! or input, the engine and timings, the characteristic numbers, every picture inline and
//! the first rows of the CSV. No network, no external file, no script: the pictures are
//! inline SVG; readable on a phone (the tables scroll, the pictures scale) and printable
//! (a picture never split across pages).

use crate::render::plot::esc;
use std::fmt::Write;

/// One part of a section.
#[derive(Debug, Clone)]
pub enum Block {
    /// A paragraph of plain text.
    Text(String),
    /// Name–value rows (parameters, timings), with an optional unit each.
    Values(Vec<(String, String, String)>),
    /// A table with a header row (the CSV's first rows).
    Table {
        /// Column names.
        header: Vec<String>,
        /// Rows of cells.
        rows: Vec<Vec<String>>,
        /// Text under the table.
        note: String,
    },
    /// A picture (an SVG document) with its caption.
    Figure {
        /// The SVG document, as the plot functions write it.
        svg: String,
        /// Caption.
        caption: String,
    },
}

/// A titled section of the report.
#[derive(Debug, Clone)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Contents, in order.
    pub blocks: Vec<Block>,
}

/// A report: a title, a one-line summary and its sections.
#[derive(Debug, Clone)]
pub struct Report {
    /// Title (the page's and the first heading).
    pub title: String,
    /// The line under the title (what was run).
    pub summary: String,
    /// Sections, in order.
    pub sections: Vec<Section>,
}

const STYLE: &str = "
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, 'DejaVu Sans', sans-serif;
  margin: 0 auto; padding: 0 16px 48px; max-width: 1000px; color: #1a1a1a; line-height: 1.45; }
h1 { font-size: 1.6rem; margin: 24px 0 4px; }
h2 { font-size: 1.2rem; margin: 28px 0 8px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
p.summary { color: #444; margin-top: 0; word-break: break-word; }
nav { font-size: 0.95rem; } nav a { margin-right: 12px; white-space: nowrap; }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; font-size: 0.9rem; font-variant-numeric: tabular-nums; }
td, th { padding: 3px 10px; border-bottom: 1px solid #eee; text-align: left; vertical-align: top; }
th { background: #f4f4f4; position: sticky; top: 0; }
table.values td { overflow-wrap: anywhere; }
table.values td:nth-child(3) { white-space: nowrap; overflow-wrap: normal; }
table.values td:nth-child(2) { text-align: right; font-family: ui-monospace, 'DejaVu Sans Mono', monospace; }
table.csv td { text-align: right; font-family: ui-monospace, 'DejaVu Sans Mono', monospace; white-space: nowrap; }
figure { margin: 16px 0 24px; break-inside: avoid; page-break-inside: avoid; }
figure svg { display: block; width: 100%; max-width: 780px; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9rem; color: #444; margin-top: 4px; }
.note { font-size: 0.85rem; color: #555; }
@media print {
  body { max-width: none; padding: 0; }
  nav { display: none; }
  h2 { break-after: avoid; page-break-after: avoid; }
  figure svg { max-width: 17cm; border: none; }
  th { position: static; }
}
";

/// An SVG document made fit to sit inline in HTML: without its XML namespace attribute
/// (implied in HTML, and the report names no network address), with every `id` (and its
/// `url(#…)` and `href="#…"` uses) prefixed by `prefix`, so that two pictures with the
/// same clip-path or gradient id do not see each other's.
pub fn inline_svg(svg: &str, prefix: &str) -> String {
    let mut s = svg.replacen(r#" xmlns="http://www.w3.org/2000/svg""#, "", 1);
    let mut ids: Vec<String> = Vec::new();
    let mut rest = s.as_str();
    while let Some(i) = rest.find(" id=\"") {
        let after = &rest[i + 5..];
        let Some(j) = after.find('"') else { break };
        ids.push(after[..j].to_string());
        rest = &after[j..];
    }
    for id in ids {
        let new = format!("{prefix}-{id}");
        s = s
            .replace(&format!(" id=\"{id}\""), &format!(" id=\"{new}\""))
            .replace(&format!("url(#{id})"), &format!("url(#{new})"))
            .replace(&format!("href=\"#{id}\""), &format!("href=\"#{new}\""));
    }
    s
}

/// A fragment id from a heading ("Characteristic numbers" → "characteristic-numbers").
fn anchor(heading: &str) -> String {
    let mut a = String::new();
    for c in heading.chars() {
        if c.is_ascii_alphanumeric() {
            a.push(c.to_ascii_lowercase());
        } else if !a.ends_with('-') && !a.is_empty() {
            a.push('-');
        }
    }
    a.trim_end_matches('-').to_string()
}

impl Report {
    /// The report as one HTML document.
    pub fn to_html(&self) -> String {
        let mut h = String::new();
        let _ = writeln!(h, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>");
        let _ = writeln!(h, "<meta charset=\"utf-8\">");
        let _ = writeln!(
            h,
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
        );
        let _ = writeln!(h, "<title>{}</title>", esc(&self.title));
        let _ = writeln!(h, "<style>{STYLE}</style>\n</head>\n<body>");
        let _ = writeln!(h, "<h1>{}</h1>", esc(&self.title));
        let _ = writeln!(h, "<p class=\"summary\">{}</p>", esc(&self.summary));
        let _ = write!(h, "<nav>");
        for s in &self.sections {
            let _ = writeln!(
                h,
                "<a href=\"#{}\">{}</a>",
                anchor(&s.heading),
                esc(&s.heading)
            );
        }
        let _ = writeln!(h, "</nav>");
        let mut figures = 0;
        for s in &self.sections {
            let _ = writeln!(
                h,
                "<section id=\"{}\">\n<h2>{}</h2>",
                anchor(&s.heading),
                esc(&s.heading)
            );
            for b in &s.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(h, "<p>{}</p>", esc(t));
                    }
                    Block::Values(rows) => {
                        let _ = writeln!(h, "<div class=\"scroll\"><table class=\"values\">");
                        for (k, v, u) in rows {
                            let _ = writeln!(
                                h,
                                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                                esc(k),
                                esc(v),
                                esc(u)
                            );
                        }
                        let _ = writeln!(h, "</table></div>");
                    }
                    Block::Table { header, rows, note } => {
                        let _ = writeln!(h, "<div class=\"scroll\"><table class=\"csv\">");
                        let _ = write!(h, "<thead><tr>");
                        for c in header {
                            let _ = write!(h, "<th>{}</th>", esc(c));
                        }
                        let _ = writeln!(h, "</tr></thead>\n<tbody>");
                        for r in rows {
                            let _ = write!(h, "<tr>");
                            for c in r {
                                let _ = write!(h, "<td>{}</td>", esc(c));
                            }
                            let _ = writeln!(h, "</tr>");
                        }
                        let _ = writeln!(h, "</tbody></table></div>");
                        if !note.is_empty() {
                            let _ = writeln!(h, "<p class=\"note\">{}</p>", esc(note));
                        }
                    }
                    Block::Figure { svg, caption } => {
                        figures += 1;
                        let _ = writeln!(
                            h,
                            "<figure id=\"figure-{figures}\">\n{}<figcaption>Figure {figures}. {}</figcaption>\n</figure>",
                            inline_svg(svg, &format!("f{figures}")),
                            esc(caption)
                        );
                    }
                }
            }
            let _ = writeln!(h, "</section>");
        }
        let _ = writeln!(h, "</body>\n</html>");
        h
    }
}

/// A JSON value's leaves as name–value rows, nested names joined by dots (the sidecar's
/// objects in the report's tables); numbers in their shortest round-trip text.
pub fn json_rows(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String, String)>) {
    let name = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                json_rows(&name(k), v, out);
            }
        }
        serde_json::Value::Array(a) if a.iter().all(|x| !x.is_object() && !x.is_array()) => {
            let items: Vec<String> = a.iter().map(leaf).collect();
            out.push((prefix.to_string(), items.join(", "), String::new()));
        }
        serde_json::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                json_rows(&name(&i.to_string()), v, out);
            }
        }
        other => out.push((prefix.to_string(), leaf(other), String::new())),
    }
}

fn leaf(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => "—".into(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_pictures_keep_their_own_ids_and_name_no_address() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><defs><clipPath id="area"><rect width="5" height="5"/></clipPath></defs><g clip-path="url(#area)"/></svg>"##;
        let r = Report {
            title: "t <1>".into(),
            summary: "s".into(),
            sections: vec![Section {
                heading: "Plots & more".into(),
                blocks: vec![
                    Block::Figure {
                        svg: svg.into(),
                        caption: "a".into(),
                    },
                    Block::Figure {
                        svg: svg.into(),
                        caption: "b".into(),
                    },
                ],
            }],
        };
        let h = r.to_html();
        assert!(!h.contains("http:") && !h.contains("https:"), "{h}");
        assert!(h.contains(r#"id="f1-area""#) && h.contains("url(#f2-area)"));
        assert!(!h.contains(r#"id="area""#));
        assert!(h.contains("<title>t &lt;1&gt;</title>"));
        assert!(h.contains("href=\"#plots-more\""));
    }

    #[test]
    fn json_leaves_as_rows() {
        let v = serde_json::json!({"a": 1.5, "b": {"c": "x", "d": [1, 2]}, "e": null});
        let mut rows = Vec::new();
        json_rows("", &v, &mut rows);
        let flat: Vec<(String, String)> = rows.into_iter().map(|(k, v, _)| (k, v)).collect();
        assert_eq!(
            flat,
            [
                ("a".to_string(), "1.5".to_string()),
                ("b.c".into(), "x".into()),
                ("b.d".into(), "1, 2".into()),
                ("e".into(), "—".into())
            ]
        );
    }
}
