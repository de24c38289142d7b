//! `report.html`: one self-contained page per run, simulate, bench and check
//! directory (inline CSS and SVG, no script, no network at view time,
//! printable), and side-by-side comparisons of runs (`mannhil report A B`).
//!
//! Pages are drawn from the files a directory holds (docs/files.md), so a
//! page can be written at the end of a command, after Ctrl-C or a failure,
//! or later on demand.

mod axis;
mod compare;
mod data;
mod law;
mod memory;
mod page;
mod percentile;
mod probe_section;
mod run_page;
mod svg;
mod sweep_page;
mod thin;
mod timeline;
mod timing_cost;
mod weakly_hard;

use std::path::{Path, PathBuf};

use anyhow::Context;

pub use data::{DirKind, RunDir, dir_kind};
pub use sweep_page::write_check_json;

/// The page's file name inside a directory.
pub const REPORT_FILE: &str = "report.html";

/// The page of `dir` as HTML (run, simulate, bench or check, by its files).
pub fn render_dir(dir: &Path) -> anyhow::Result<String> {
    match dir_kind(dir)? {
        DirKind::Bench => sweep_page::bench_page(dir),
        DirKind::Check => sweep_page::check_page(dir),
        DirKind::Run | DirKind::Simulate => Ok(run_page::run_page(&RunDir::load(dir)?)),
    }
}

/// Writes `dir/report.html` and returns its path.
pub fn write_report(dir: &Path) -> anyhow::Result<PathBuf> {
    let html = render_dir(dir)?;
    let path = dir.join(REPORT_FILE);
    std::fs::write(&path, html).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The comparison page of two or more run or simulate directories.
pub fn render_comparison(dirs: &[PathBuf]) -> anyhow::Result<String> {
    let runs = dirs
        .iter()
        .map(|d| RunDir::load(d))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(compare::compare_page(&runs))
}

/// Writes the comparison page of `dirs` to `out` and returns `out`.
pub fn write_comparison(dirs: &[PathBuf], out: &Path) -> anyhow::Result<PathBuf> {
    let html = render_comparison(dirs)?;
    std::fs::write(out, html).with_context(|| format!("cannot write {}", out.display()))?;
    Ok(out.to_path_buf())
}

/// Writes `dir/report.html` unless `disabled`, printing its path (or why it
/// could not be written, as a warning: a page never fails the command).
pub fn finish_with_report(dir: &Path, disabled: bool) {
    if disabled {
        return;
    }
    match write_report(dir) {
        Ok(path) => println!("  report {}", path.display()),
        Err(e) => eprintln!("warning: no report.html for {}: {e:#}", dir.display()),
    }
}

/// After a check: writes `out/check.json`, each scenario's page and the
/// check's page (printing its path), unless `disabled`.
pub fn finish_check(out: &Path, outcomes: &[crate::check::ScenarioOutcome], disabled: bool) {
    if disabled {
        return;
    }
    if let Err(e) = std::fs::create_dir_all(out)
        .map_err(anyhow::Error::from)
        .and_then(|()| write_check_json(out, outcomes))
    {
        eprintln!("warning: no check.json in {}: {e:#}", out.display());
        return;
    }
    for o in outcomes
        .iter()
        .filter(|o| o.out.join("report.json").is_file())
    {
        if let Err(e) = write_report(&o.out) {
            eprintln!("warning: no report.html for {}: {e:#}", o.out.display());
        }
    }
    finish_with_report(out, false);
}

/// After a bench sweep: writes every row directory's page and the bench's
/// page (printing its path), unless `disabled`.
pub fn finish_bench(out: &Path, rows: &[PathBuf], disabled: bool) {
    if disabled {
        return;
    }
    for dir in rows.iter().filter(|d| d.join("report.json").is_file()) {
        if let Err(e) = write_report(dir) {
            eprintln!("warning: no report.html for {}: {e:#}", dir.display());
        }
    }
    finish_with_report(out, false);
}
