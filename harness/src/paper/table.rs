//! The results table: Markdown for people, the same numbers as JSON for scripts.

use std::fmt::Write as _;

use serde::Serialize;

use super::reference::lookup;
use super::{PAPER, REFERENCE, Role, ScenarioResult, Summary};

/// How much better a MANN variant is than the parameter-matched NN (II).
#[derive(Debug, Clone, Serialize)]
pub struct Reduction {
    /// The example.
    pub example: u32,
    /// The challenger.
    pub role: Role,
    /// `1 − median(challenger) / median(NN II)` of the peak deviation, percent.
    pub peak_reduction_pct: f64,
    /// The same for the first settling time, percent.
    pub settling_reduction_pct: f64,
    /// Seeds on which the challenger's peak deviation is below NN (II)'s, same seed.
    pub wins: usize,
    /// Seeds compared.
    pub seeds: usize,
}

/// Every MANN variant against NN (II), example by example.
pub fn reductions(results: &[ScenarioResult]) -> Vec<Reduction> {
    let mut out = Vec::new();
    for base in results.iter().filter(|r| r.role == Role::NnII) {
        for challenger in results
            .iter()
            .filter(|r| r.example == base.example && !matches!(r.role, Role::NnI | Role::NnII))
        {
            let pct = |a: &Summary, b: &Summary| 100.0 * (1.0 - a.median / b.median);
            let wins = challenger
                .seeds
                .iter()
                .zip(&base.seeds)
                .filter(
                    |(c, b)| match (c.peak_deviation_deg, b.peak_deviation_deg) {
                        (Some(c), Some(b)) => c < b,
                        _ => false,
                    },
                )
                .count();
            out.push(Reduction {
                example: base.example,
                role: challenger.role,
                peak_reduction_pct: pct(&challenger.peak_deviation_deg, &base.peak_deviation_deg),
                settling_reduction_pct: pct(&challenger.settling_time_s, &base.settling_time_s),
                wins,
                seeds: base.seeds.len().min(challenger.seeds.len()),
            });
        }
    }
    out
}

/// A reduction as a signed change: `−11.2 %` (better) or `+6.2 %` (worse).
fn change(reduction_pct: f64) -> String {
    if reduction_pct >= 0.0 {
        format!("−{reduction_pct:.1} %")
    } else {
        format!("+{:.1} %", -reduction_pct)
    }
}

fn cell(s: &Summary, digits: usize) -> String {
    if s.count == 0 {
        return "never settles".into();
    }
    let mut text = format!(
        "{:.digits$} [{:.digits$}–{:.digits$}]",
        s.median, s.q25, s.q75
    );
    if s.missing > 0 {
        write!(text, " ({} unsettled)", s.missing).expect("String write");
    }
    text
}

fn published(example: u32, role: Role, pick: fn(&super::Reference) -> f64) -> String {
    let paper = lookup(PAPER, example, role).map_or("–".into(), |r| format!("{}", pick(r)));
    let reference =
        lookup(REFERENCE, example, role).map_or("–".into(), |r| format!("{}", pick(r)));
    format!("{paper} | {reference}")
}

/// The whole report as Markdown: one table per example and the reductions.
pub fn markdown(results: &[ScenarioResult], reductions: &[Reduction], seeds: u64) -> String {
    let mut md = String::new();
    let w = &mut md;
    writeln!(w, "# mannhil paper: {seeds} seeds, 1 kHz, 50 s, 3° step\n").unwrap();
    writeln!(
        w,
        "Median [IQR] over seeds 0..{seeds}. *paper*: the paper's Tables 1–2; *independent*: an independent implementation of docs/model.md, median over 40 seeds (docs/model.md §3).\n"
    )
    .unwrap();
    let mut examples: Vec<u32> = results.iter().map(|r| r.example).collect();
    examples.dedup();
    for example in examples {
        writeln!(w, "## Example {example}\n").unwrap();
        writeln!(
            w,
            "| controller | N | peak ° | paper | independent | settling s (5 s change) | paper | independent | settling s (25 s change) |"
        )
        .unwrap();
        writeln!(w, "|---|---|---|---|---|---|---|---|---|").unwrap();
        for r in results.iter().filter(|r| r.example == example) {
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.role.label(),
                r.n_hidden,
                cell(&r.peak_deviation_deg, 3),
                published(example, r.role, |p| p.peak_deviation_deg),
                cell(&r.settling_time_s, 2),
                published(example, r.role, |p| p.settling_time_s),
                cell(&r.settling_time_2_s, 2),
            )
            .unwrap();
        }
        writeln!(w).unwrap();
        for red in reductions.iter().filter(|d| d.example == example) {
            writeln!(
                w,
                "- {} vs NN (II): peak {}, settling {}, lower peak on {}/{} seeds",
                red.role.label(),
                change(red.peak_reduction_pct),
                change(red.settling_reduction_pct),
                red.wins,
                red.seeds
            )
            .unwrap();
        }
        writeln!(w).unwrap();
    }
    md
}
