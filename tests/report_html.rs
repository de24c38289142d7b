//! `report.html` end to end: written by run and simulate (not with
//! --no-report), structurally whole, self-contained, every miss on the
//! timeline, rendered by a real headless Chromium, and `mannhil report`'s
//! comparison and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use mannhil_e2e::{config, read_json, repo, run, text};

const LIMIT: Duration = Duration::from_secs(180);

fn html(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("report.html")).expect("report.html written")
}

/// Every `<svg class="plot" … data-points="N">`'s N.
fn plot_points(page: &str) -> Vec<usize> {
    page.match_indices(r#"<svg class="plot""#)
        .map(|(i, _)| {
            let rest = &page[i..];
            let at = rest.find(r#"data-points=""#).expect("data-points") + 13;
            let end = rest[at..].find('"').unwrap();
            rest[at..at + end].parse().unwrap()
        })
        .collect()
}

fn assert_self_contained(page: &str) {
    assert!(page.starts_with("<!DOCTYPE html>"));
    for external in ["http://", "https://", "<script", "<link", "src=\""] {
        assert!(!page.contains(external), "the page holds `{external}`");
    }
}

fn assert_sections(page: &str, ids: &[&str]) {
    for id in ids {
        assert!(
            page.contains(&format!(r#"<section id="{id}">"#)),
            "section {id} missing"
        );
    }
}

fn simulate(cfg: &str, dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "simulate",
        cfg,
        "--set",
        "run.duration_s=12",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = run(&args, LIMIT);
    assert!(out.status.success(), "{:?}", text(&out));
}

/// Renders `page` with Chromium to a PNG; returns (width, height, distinct
/// colours, share of non-white pixels).
fn render(page: &Path, png_out: &Path) -> (u32, u32, usize, f64) {
    let script = repo().join("scripts/install-test-deps.sh");
    let status = Command::new(&script)
        .status()
        .expect("run install-test-deps.sh");
    assert!(status.success(), "{} failed", script.display());
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new("/usr/bin/chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &format!("--user-data-dir={}", profile.path().display()),
            &format!("--screenshot={}", png_out.display()),
            "--window-size=1400,4000",
            &format!("file://{}", page.display()),
        ])
        .output()
        .expect("run chromium");
    assert!(out.status.success(), "chromium: {:?}", out);
    let decoder = png::Decoder::new(std::fs::File::open(png_out).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bpp = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks_exact(bpp).collect();
    let colours: std::collections::HashSet<&[u8]> = pixels.iter().copied().collect();
    let busy = pixels
        .iter()
        .filter(|p| p[..3].iter().any(|c| *c < 235))
        .count();
    (
        info.width,
        info.height,
        colours.len(),
        busy as f64 / pixels.len() as f64,
    )
}

#[test]
#[serial_test::file_serial(rt)]
fn a_run_with_misses_marks_every_one_on_the_timeline_and_renders_in_chromium() {
    let dir = tempfile::tempdir().unwrap();
    // A deadline of 1 µs after each tick: practically every control misses it.
    let out = run(
        &[
            "run",
            config("ex1_mann_n4.toml").to_str().unwrap(),
            "--set",
            "run.duration_s=2",
            "--set",
            "run.deadline_periods=0.001",
            "--out",
            dir.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    let (stdout, _) = text(&out);
    let page_path = dir.path().join("report.html");
    assert!(
        stdout
            .trim_end()
            .ends_with(&format!("report {}", page_path.display())),
        "the summary ends with the report's path: {stdout}"
    );
    let page = html(dir.path());
    assert_self_contained(&page);
    assert_sections(
        &page,
        &[
            "verdict",
            "config",
            "latency",
            "timeline",
            "probe",
            "trajectory",
            "adaptive",
        ],
    );
    let points = plot_points(&page);
    assert!(points.len() >= 12, "{} plots", points.len());
    assert!(points.iter().all(|n| *n > 0), "an empty plot: {points:?}");
    let report = read_json(&dir.path().join("report.json"));
    let misses = report["deadline"]["misses"].as_u64().unwrap();
    assert!(misses > 100, "a 1 µs deadline misses: {misses}");
    let marks = page.matches(r#"class="miss cause-"#).count() as u64;
    assert_eq!(marks, misses, "one timeline mark per miss");
    for cause in [
        "state_late",
        "compute_overrun",
        "control_late",
        "plant_woke_late",
        "no_control",
    ] {
        let n = report["deadline"]["by_cause"][cause].as_u64().unwrap() as usize;
        let marked = page
            .matches(&format!(r#"class="miss cause-{cause}""#))
            .count();
        assert_eq!(marked, n, "{cause}");
    }
    let png = dir.path().join("run.png");
    let (w, h, colours, busy) = render(&page_path, &png);
    assert_eq!((w, h), (1400, 4000));
    assert!(std::fs::metadata(&png).unwrap().len() > 50_000);
    assert!(colours > 200, "{colours} distinct colours: blank page?");
    assert!(busy > 0.05, "{busy} of the pixels are not white");
}

#[test]
fn simulate_writes_a_page_unless_told_not_to_and_report_compares_two_runs() {
    let (mann, nn, quiet) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    simulate(
        config("ex1_mann_n4.toml").to_str().unwrap(),
        mann.path(),
        &[],
    );
    simulate(config("ex1_nn_n5.toml").to_str().unwrap(), nn.path(), &[]);
    simulate(
        config("ex1_mann_n4.toml").to_str().unwrap(),
        quiet.path(),
        &["--no-report"],
    );
    assert!(!quiet.path().join("report.html").exists());
    let page = html(mann.path());
    assert_self_contained(&page);
    assert_sections(&page, &["verdict", "config", "trajectory", "adaptive"]);
    assert!(plot_points(&page).iter().all(|n| *n > 0));
    let cmp: PathBuf = mann.path().join("cmp.html");
    let out = run(
        &[
            "report",
            mann.path().to_str().unwrap(),
            nn.path().to_str().unwrap(),
            "--out",
            cmp.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(out.status.success(), "{:?}", text(&out));
    let page = std::fs::read_to_string(&cmp).unwrap();
    assert_self_contained(&page);
    assert_sections(&page, &["verdict", "differences", "trajectory"]);
    let overlay = plot_points(&page);
    assert!(!overlay.is_empty() && overlay.iter().all(|n| *n > 0));
    assert!(page.contains("max_tracking_error"));
}

#[test]
fn report_names_a_bad_directory_and_exits_2() {
    let empty = tempfile::tempdir().unwrap();
    for dir in ["/nonexistent", empty.path().to_str().unwrap()] {
        let out = run(&["report", dir], LIMIT);
        let (_, stderr) = text(&out);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(&format!("DIR `{dir}`")), "{stderr}");
    }
}
