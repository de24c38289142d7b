//! Fuzzing config loading on stable Rust (proptest): arbitrary TOML text and
//! arbitrary `--set` values give either a `ConfigError` (exit 2) or a valid
//! scenario that fits this machine and builds, never a panic. Each property
//! runs a fixed budget of [`CASES`] cases and prints its count.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use harness::config::{HostLimits, ScenarioConfig};
use harness::scenario::{Scenario, nominal_model};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Cases per property: the fixed budget CI runs.
const CASES: u32 = 2000;

/// Every key of docs/files.md, plus a few that do not exist.
const KEYS: &[&str] = &[
    "plant.model",
    "plant.example",
    "plant.substeps",
    "plant.a",
    "plant.b",
    "plant.b_r",
    "plant.x0",
    "plant.output_index",
    "command.kind",
    "command.amplitude_deg",
    "command.start_s",
    "command.period_s",
    "command.frequency_hz",
    "command.file",
    "controller.kind",
    "controller.N",
    "controller.n_s",
    "controller.c_w",
    "controller.w_q",
    "controller.w_regressor",
    "controller.gamma_w",
    "controller.gamma_v",
    "controller.kappa",
    "controller.k_z",
    "controller.Z_m",
    "controller.K_v",
    "controller.K_r",
    "controller.u_min",
    "controller.u_max",
    "controller.seed",
    "controller.init_weights",
    "run.rate_hz",
    "run.duration_s",
    "run.clock",
    "run.wait",
    "run.plant_core",
    "run.controller_core",
    "run.realtime_priority",
    "run.fifo_priority",
    "run.deadline_periods",
    "run.budget_periods",
    "run.on_stall",
    "run.abort_after_misses",
    "run.spin_us",
    "run.stall_us",
    "run.startup_timeout_s",
    "run.peer_timeout_ms",
    "budget.misses",
    "budget.max_miss_rate",
    "budget.compute_p99_ns",
    "nonsense.key",
    "run",
    "controller.N.deeper",
];

/// Values as a user types them after `=`: numbers of every size and sign,
/// non-finite floats, words, booleans, arrays, broken syntax.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        (0u64..100).prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        prop_oneof![
            Just("nan"),
            Just("inf"),
            Just("-inf"),
            Just("1e300"),
            Just("-1"),
            Just("0"),
            Just("1e6"),
            Just("1000000"),
            Just("true"),
            Just("\"\""),
            Just("[1, 2]"),
            Just("[[0.0, 1.0], [2.0]]"),
            Just("linear"),
            Just("external"),
            Just("csv"),
            Just("lockstep"),
            Just("event"),
            Just("nn"),
            Just("[ ="),
            Just("{a = 1}")
        ]
        .prop_map(str::to_string),
        "[ -~]{0,12}",
    ]
}

fn overrides() -> impl Strategy<Value = Vec<String>> {
    proptest::collection::vec(
        (proptest::sample::select(KEYS), value()).prop_map(|(k, v)| format!("{k}={v}")),
        0..6,
    )
}

/// A host small enough that no accepted scenario allocates much while fuzzing.
fn host() -> HostLimits {
    HostLimits {
        mem_available_bytes: 64 << 20,
        cores: vec![0, 1],
    }
}

/// Loads `text` with `sets`; an accepted config must pass every later check
/// or fail it with an error (never a panic).
fn load(text: &str, sets: &[String], accepted: &AtomicU32) -> Result<(), TestCaseError> {
    let base: PathBuf = std::env::temp_dir();
    let Ok(config) = ScenarioConfig::from_toml_str(text, sets, Path::new("fuzz.toml"), &base)
    else {
        return Ok(());
    };
    accepted.fetch_add(1, Ordering::Relaxed);
    prop_assert!(config.validate().is_ok());
    prop_assert!(config.steps() >= 1);
    let _ = config.to_toml_string();
    let Ok(model) = nominal_model(&config) else {
        return Ok(());
    };
    let (n, m) = (model.n(), model.m());
    if config.check_memory(n, m, &host()).is_err() {
        return Ok(());
    }
    let _ = config.check_realtime(n, m, false, &host());
    let _ = Scenario::build(&config);
    Ok(())
}

/// Runs `test` for [`CASES`] cases, printing how many configs were accepted;
/// both outcomes must occur, or the property tested nothing.
fn fuzz<S: Strategy>(
    name: &str,
    strategy: S,
    test: impl Fn(S::Value, &AtomicU32) -> Result<(), TestCaseError>,
) {
    let accepted = AtomicU32::new(0);
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&strategy, |v| test(v, &accepted))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let accepted = accepted.into_inner();
    println!(
        "fuzz {name}: {CASES} cases passed ({accepted} configs accepted, the rest rejected with an error)"
    );
    assert!(
        accepted > 0 && accepted < CASES,
        "{name}: {accepted} of {CASES} accepted"
    );
}

#[test]
fn arbitrary_set_values_are_an_error_or_a_valid_scenario() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/ex1_mann_n4.toml"
    ))
    .unwrap();
    fuzz("--set", overrides(), |sets, n| load(&base, &sets, n));
}

#[test]
fn arbitrary_toml_text_is_an_error_or_a_valid_scenario() {
    let line = (proptest::sample::select(KEYS), value()).prop_map(|(key, v)| {
        let (section, k) = key.split_once('.').unwrap_or(("run", key));
        format!("[{section}]\n{k} = {v}\n")
    });
    let text = prop_oneof![
        proptest::collection::vec(line, 0..8).prop_map(|lines| lines.concat()),
        "\\PC{0,200}",
        proptest::collection::vec(any::<u8>(), 0..200)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ];
    fuzz("toml", text, |text, n| load(&text, &[], n));
}
