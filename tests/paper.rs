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
