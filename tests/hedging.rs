//! Hedging (`controller.hedge`, docs/model.md §2.9) end to end in
//! `simulate`: against an input limit the adaptive term winds up far less,
//! and where no limit binds the run is the unhedged one, byte for byte.

use std::path::Path;
use std::time::Duration;

use mannhil_e2e::{config, run, text};

const LIMIT: Duration = Duration::from_secs(120);

/// Simulates example 1 with `sets`; the largest finite `|u_ad|` and the trajectory's bytes.
fn simulate(out: &Path, sets: &[String]) -> (f64, Vec<u8>) {
    let base = config("ex1_mann_n4.toml");
    let mut args = vec!["simulate", base.to_str().unwrap()];
    for set in sets {
        args.extend(["--set", set.as_str()]);
    }
    args.extend(["--out", out.to_str().unwrap()]);
    // A saturated run may diverge (exit 1): the trajectory is written either way.
    let output = run(&args, LIMIT);
    assert!(
        matches!(output.status.code(), Some(0 | 1)),
        "{:?}",
        text(&output)
    );
    let bytes = std::fs::read(out.join("trajectory.csv")).unwrap();
    let csv = String::from_utf8(bytes.clone()).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "u_ad_0").unwrap();
    let peak = lines
        .filter_map(|l| l.split(',').nth(col)?.parse::<f64>().ok())
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    (peak, bytes)
}

fn sets(limit: Option<f64>, hedge: bool) -> Vec<String> {
    let mut s = vec![
        format!("controller.hedge={hedge}"),
        "run.duration_s=30".into(),
    ];
    if let Some(l) = limit {
        s.push(format!("controller.u_min=-{l}"));
        s.push(format!("controller.u_max={l}"));
    }
    s
}

#[test]
fn hedging_keeps_the_adaptive_term_from_winding_up_against_a_limit() {
    let dirs: Vec<_> = (0..2).map(|_| tempfile::tempdir().unwrap()).collect();
    let (plain, _) = simulate(dirs[0].path(), &sets(Some(0.2), false));
    let (hedged, _) = simulate(dirs[1].path(), &sets(Some(0.2), true));
    eprintln!("peak |u_ad| at |u| <= 0.2: {plain:.3} unhedged, {hedged:.3} hedged");
    assert!(plain > 10.0, "the unhedged run did not wind up ({plain})");
    assert!(hedged < plain / 3.0, "hedged {hedged} vs unhedged {plain}");
}

#[test]
fn hedging_changes_nothing_where_no_limit_binds() {
    let dirs: Vec<_> = (0..2).map(|_| tempfile::tempdir().unwrap()).collect();
    let (_, plain) = simulate(dirs[0].path(), &sets(None, false));
    let (_, hedged) = simulate(dirs[1].path(), &sets(None, true));
    assert_eq!(plain, hedged, "hedging moved an unsaturated run");
}
