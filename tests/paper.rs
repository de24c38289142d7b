//! `mannhil paper` end to end: the table, its files, and the claims it checks.

use std::time::Duration;

use mannhil_e2e::{read_json, run, text};

#[test]
fn paper_reproduces_the_spec_reference_medians_and_mann_wins_every_seed() {
    let out = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "paper",
            "--seeds",
            "4",
            "--out",
            out.path().to_str().unwrap(),
        ],
        Duration::from_secs(300),
    );
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("## Example 1") && stdout.contains("| MANN | 4 |"),
        "{stdout}"
    );
    for file in ["paper.md", "paper.json", "ex1_alpha.svg", "ex4_alpha.svg"] {
        let path = out.path().join(file);
        assert!(
            path.metadata().map(|m| m.len() > 500).unwrap_or(false),
            "{file} missing or empty"
        );
    }
    let report = read_json(&out.path().join("paper.json"));
    let scenarios = report["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 24, "4 examples × 6 controllers");
    let median = |example: u64, role: &str| {
        scenarios
            .iter()
            .find(|s| s["example"] == example && s["role"] == role)
            .map(|s| s["peak_deviation_deg"]["median"].as_f64().unwrap())
            .unwrap()
    };
    // docs/model.md §3: an independent implementation's medians over 40 seeds.
    for (example, role, reference) in [
        (1, "nn_i", 0.431),
        (1, "nn_ii", 0.404),
        (1, "mann", 0.360),
        (2, "nn_i", 0.381),
        (2, "nn_ii", 0.361),
        (2, "mann", 0.319),
    ] {
        let got = median(example, role);
        assert!(
            (got - reference).abs() / reference < 0.05,
            "example {example} {role}: median peak {got} vs docs/model.md §3 {reference}"
        );
    }
    for red in report["reductions"].as_array().unwrap() {
        if red["role"] == "mann" {
            assert_eq!(
                red["wins"], red["seeds"],
                "MANN must beat NN (II) on every seed: {red}"
            );
            assert!(red["peak_reduction_pct"].as_f64().unwrap() > 5.0, "{red}");
        }
        if red["role"] == "mann_no_cw" {
            assert!(
                red["peak_reduction_pct"].as_f64().unwrap() <= 0.0,
                "c_w = 0 is no better than the NN: {red}"
            );
        }
    }
    for example in 1..=4 {
        assert!(median(example, "mann") < median(example, "nn_ii"));
        assert!(median(example, "nn_ii") < median(example, "nn_i"));
    }
}

/// `scripts/jsbsim-compare`'s linear half: the paper's configs through
/// `mannhil simulate`, its per-window metrics recomputed from trajectory.csv
/// (the script stops if they disagree with metrics.json), the four
/// controllers of `mannhil paper`, and the memory's lower peak after each change.
#[test]
fn jsbsim_compare_tabulates_the_paper_controllers_on_the_linear_plant() {
    let out = tempfile::tempdir().unwrap();
    let output = std::process::Command::new("python3")
        .arg(mannhil_e2e::repo().join("scripts/jsbsim-compare"))
        .args(["--plants", "linear", "--seeds", "1", "--examples", "1,2"])
        .arg("--mannhil")
        .arg(mannhil_e2e::mannhil())
        .arg("--out")
        .arg(out.path())
        .output()
        .expect("python3 runs");
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    let report = read_json(&out.path().join("compare.json"));
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 8, "2 examples × 4 controllers × 1 seed");
    let peak = |example: u64, controller: &str, window: usize| {
        let r = runs
            .iter()
            .find(|r| r["example"] == example && r["controller"] == controller)
            .unwrap();
        assert_eq!(r["diverged"], false, "{r}");
        r["windows"][window]["peak_deg"].as_f64().unwrap()
    };
    for (example, n) in [(1, 4), (2, 5)] {
        let nn_ii = runs
            .iter()
            .find(|r| r["example"] == example && r["controller"] == "nn_ii")
            .unwrap();
        assert_eq!(nn_ii["N"], n + 1);
        for window in 0..2 {
            assert!(peak(example, "mann", window) < peak(example, "nn_ii", window));
            assert!(peak(example, "mann_spm", window) < peak(example, "mann", window));
        }
    }
    assert!(stdout.contains("| 2 | MANN σ+M_r | 5 |"), "{stdout}");
    assert!(out.path().join("alpha_linear.svg").is_file());
}
