//! The page itself: one self-contained HTML document (inline CSS, inline
//! SVG, no script, no external URL), its sections, tables and figures.

use std::fmt::Write as _;

/// The inline style sheet: screen and print.
const STYLE: &str = r#"
:root{--fg:#1d2330;--mut:#667085;--line:#d9dee7;--bg:#f6f7f9;--ok:#1f7a3f;--bad:#b42318;--warn:#b54708}
*{box-sizing:border-box}
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:var(--fg);margin:0;background:var(--bg)}
header{background:#14213d;color:#fff;padding:18px 28px}
header h1{margin:0;font-size:21px;font-weight:600}
header .sub{color:#c7d0e0;font-size:13px;margin-top:3px}
main{padding:10px 28px 30px;max-width:1360px}
section{background:#fff;border:1px solid var(--line);border-radius:8px;margin:14px 0;padding:12px 18px;break-inside:avoid}
h2{font-size:16px;margin:2px 0 8px;font-weight:600}
h3{font-size:14px;margin:8px 0 4px;font-weight:600}
.verdict{font-size:16px;font-weight:600;padding:10px 14px;border-radius:6px;margin:4px 0 8px}
.verdict.ok{background:#e7f6ec;color:var(--ok)}.verdict.bad{background:#fdecea;color:var(--bad)}.verdict.warn{background:#fff4e5;color:var(--warn)}
.note{color:var(--mut);font-size:12.5px;margin:4px 0}
table{border-collapse:collapse;font-size:12.5px;margin:4px 0 8px}
th,td{padding:3px 9px;border-bottom:1px solid var(--line);text-align:right;white-space:nowrap}
th{background:#eef1f6;font-weight:600}
td:first-child,th:first-child{text-align:left}
.figs{display:flex;flex-wrap:wrap;gap:10px 18px}
figure{margin:0;display:flex;flex-direction:column;align-items:flex-start;gap:0}
figure table{margin:2px 0 6px 70px}
svg.plot{background:#fff;font-family:inherit;max-width:100%;height:auto}
svg .area{fill:#fcfcfd;stroke:#c9cfd9}
svg .grid{stroke:#eceff4}
svg .tk{font-size:10px;fill:#667085}
svg .al{font-size:11px;fill:#344054}
svg .ct{font-size:12.5px;font-weight:600;fill:#1d2330}
svg .lg{font-size:10.5px;fill:#344054}
svg .stall{fill:#98a2b3;fill-opacity:.28}
svg .vline{stroke:#8444b0;stroke-dasharray:3 3}
svg .vl{font-size:10px;fill:#8444b0}
.kv{display:grid;grid-template-columns:max-content 1fr;gap:1px 14px;font-size:12.5px}
.kv div:nth-child(odd){color:var(--mut)}
pre{background:#f3f4f6;padding:8px;border-radius:6px;font-size:11.5px;max-height:300px;overflow:auto}
.cols{display:grid;grid-template-columns:1fr 1fr;gap:14px}
.swatch{display:inline-block;width:10px;height:10px;border-radius:2px;margin:0 4px 0 10px;vertical-align:-1px}
a{color:#1f5fbf}
@media print{body{background:#fff}header{background:#fff;color:#000;border-bottom:2px solid #000}header .sub{color:#333}section{border:none;padding:4px 0}pre{max-height:none}}
"#;

/// Escapes text for HTML content and attributes.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// A page under construction.
#[derive(Debug, Default)]
pub struct Page {
    title: String,
    subtitle: String,
    body: String,
}

impl Page {
    /// A page with a title bar.
    pub fn new(title: &str, subtitle: &str) -> Page {
        Page {
            title: title.to_string(),
            subtitle: subtitle.to_string(),
            body: String::new(),
        }
    }

    /// Appends a section `<section id=…>` with a heading and raw HTML content.
    pub fn section(&mut self, id: &str, heading: &str, content: &str) {
        let _ = write!(
            self.body,
            r#"<section id="{id}"><h2>{}</h2>{content}</section>"#,
            escape(heading)
        );
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\"><title>{}</title><style>{STYLE}{}</style></head><body><header><h1>{}</h1><div class=\"sub\">{}</div></header><main>{}</main></body></html>\n",
            escape(&self.title),
            super::timeline::cause_style(),
            escape(&self.title),
            escape(&self.subtitle),
            self.body
        )
    }
}

/// A table of already-escaped cells (`head` cells become `<th>`).
pub fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut o = String::from("<table><tr>");
    for h in head {
        let _ = write!(o, "<th>{}</th>", escape(h));
    }
    o.push_str("</tr>");
    for r in rows {
        o.push_str("<tr>");
        for c in r {
            let _ = write!(o, "<td>{c}</td>");
        }
        o.push_str("</tr>");
    }
    o.push_str("</table>");
    o
}

/// A key/value grid of plain-text pairs.
pub fn key_values(pairs: &[(&str, String)]) -> String {
    let mut o = String::from(r#"<div class="kv">"#);
    for (k, v) in pairs {
        let _ = write!(o, "<div>{}</div><div>{}</div>", escape(k), escape(v));
    }
    o.push_str("</div>");
    o
}

/// A verdict banner: `class` is `ok`, `warn` or `bad`.
pub fn verdict(class: &str, text: &str) -> String {
    format!(r#"<div class="verdict {class}">{}</div>"#, escape(text))
}

/// A muted note.
pub fn note(text: &str) -> String {
    format!(r#"<p class="note">{}</p>"#, escape(text))
}

/// A plot beside its numbers table.
pub fn figure(svg: &str, numbers: &str) -> String {
    format!("<figure>{svg}{numbers}</figure>")
}

/// p50 / p99 / p99.9 / max of `values` (sorted here), as table cells.
pub fn quantile_cells(values: &[f64], fmt: impl Fn(f64) -> String) -> Vec<String> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return vec!["–".into(); 4];
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    vec![
        fmt(q(0.5)),
        fmt(q(0.99)),
        fmt(q(0.999)),
        fmt(v[v.len() - 1]),
    ]
}

/// The numbers table of per-series quantiles: one row per (name, values).
pub fn quantile_table(rows: &[(&str, &[f64])], fmt: impl Fn(f64) -> String + Copy) -> String {
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|(name, values)| {
            let mut r = vec![escape(name)];
            r.extend(quantile_cells(values, fmt));
            r
        })
        .collect();
    table(&["", "p50", "p99", "p99.9", "max"], &body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_page_is_one_document_with_its_sections_and_no_url() {
        let mut p = Page::new("run <x>", "sub");
        p.section("verdict", "Verdict", &verdict("ok", "fine & well"));
        let html = p.finish();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains(r#"<section id="verdict">"#));
        assert!(html.contains("fine &amp; well"));
        assert!(html.contains("run &lt;x&gt;"));
        assert!(!html.contains("http://") && !html.contains("https://"));
    }

    #[test]
    fn quantiles_of_a_hundred_values() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let cells = quantile_cells(&v, |x| format!("{x}"));
        assert_eq!(cells, ["51", "99", "100", "100"]);
    }
}
