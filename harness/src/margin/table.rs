//! The margin table for the terminal and as Markdown: one line per fault
//! and strategy, one pair of columns (stable, within the peak bound) per
//! controller.

use super::FaultKind;
use super::MarginRow;

/// A size as the table shows it: whole periods or misses, a probability to
/// three places; `≥` when the search's upper end held.
fn size(row: &MarginRow, value: f64) -> String {
    let at_top = value >= row.upper;
    let text = match row.kind {
        FaultKind::Misses => format!("{value:.3}"),
        _ => format!("{value:.0}"),
    };
    if at_top { format!("≥ {text}") } else { text }
}

/// The controllers in first-seen order, and the rows' `(kind, strategy)`
/// lines in first-seen order.
pub(super) fn layout(rows: &[MarginRow]) -> (Vec<&str>, Vec<(FaultKind, Option<super::OnMiss>)>) {
    let mut controllers: Vec<&str> = Vec::new();
    let mut lines = Vec::new();
    for r in rows {
        if !controllers.contains(&r.controller.as_str()) {
            controllers.push(&r.controller);
        }
        if !lines.contains(&(r.kind, r.on_miss)) {
            lines.push((r.kind, r.on_miss));
        }
    }
    (controllers, lines)
}

/// The table's cells: a header row, then one row per fault line.
fn cells(rows: &[MarginRow], peak_pct: f64) -> Vec<Vec<String>> {
    let (controllers, lines) = layout(rows);
    let mut head = vec!["fault".to_string(), "on a miss".into(), "size in".into()];
    for c in &controllers {
        head.push(format!("{c}: stable"));
        head.push(format!("{c}: peak +{peak_pct:.0} %"));
    }
    let mut out = vec![head];
    for (kind, on_miss) in lines {
        let name: &str = kind.into();
        let strategy: &str = on_miss.map_or("–", |s| s.into());
        let mut line = vec![
            name.to_string(),
            strategy.to_string(),
            kind.unit().to_string(),
        ];
        for c in &controllers {
            let row = rows
                .iter()
                .find(|r| r.controller == *c && r.kind == kind && r.on_miss == on_miss);
            match row {
                Some(r) => line.extend([size(r, r.stable_max), size(r, r.within_max)]),
                None => line.extend(["–".to_string(), "–".to_string()]),
            }
        }
        out.push(line);
    }
    out
}

/// The table with aligned columns, for the terminal.
pub fn terminal_table(rows: &[MarginRow], peak_pct: f64) -> String {
    let cells = cells(rows, peak_pct);
    let widths: Vec<usize> = (0..cells[0].len())
        .map(|i| {
            cells
                .iter()
                .map(|r| r[i].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut o = String::new();
    for row in &cells {
        let padded: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c}{}", " ".repeat(w - c.chars().count())))
            .collect();
        o += "  ";
        o += padded.join("  ").trim_end();
        o += "\n";
    }
    o
}

/// The table as Markdown.
pub fn markdown_table(rows: &[MarginRow], peak_pct: f64) -> String {
    let cells = cells(rows, peak_pct);
    let mut o = format!("| {} |\n", cells[0].join(" | "));
    o += &format!("|{}\n", "---|".repeat(cells[0].len()));
    for row in &cells[1..] {
        o += &format!("| {} |\n", row.join(" | "));
    }
    o
}
