//! `mannhil fmu linearize` by each of its methods, against the nominal
//! models the FMUs are built from: start values (the plain test FMUs), get/set
//! FMU state and identification (the B747 built with LOCKED_STATES, whose
//! states refuse being set, described with tests/fmu/b747_locked*_fmi*.xml).

use std::path::{Path, PathBuf};
use std::time::Duration;

use mannhil_e2e::fmu::build;
use mannhil_e2e::{config, read_json, run, text};

const LIMIT: Duration = Duration::from_secs(120);

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// What `mannhil fmu linearize` printed: the method, its error estimate and the matrices.
struct Printed {
    method: String,
    error: f64,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    b_r: Vec<f64>,
}

fn rows(table: &toml::Table, key: &str) -> Vec<Vec<f64>> {
    let num = |v: &toml::Value| v.as_float().unwrap();
    let value = &table[key];
    match value.as_array().unwrap().first() {
        Some(toml::Value::Array(_)) => (value.as_array().unwrap().iter())
            .map(|r| r.as_array().unwrap().iter().map(num).collect())
            .collect(),
        _ => vec![value.as_array().unwrap().iter().map(num).collect()],
    }
}

/// Runs `mannhil fmu linearize FMU --config CFG EXTRA…` and parses a success.
fn linearize(fmu: &Path, cfg: &Path, extra: &[&str]) -> Printed {
    let mut args = vec!["fmu", "linearize", s(fmu), "--config", s(cfg)];
    args.extend_from_slice(extra);
    let output = run(&args, LIMIT);
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{stderr}");
    let table: toml::Table = stdout.parse().unwrap_or_else(|e| panic!("{e}: {stdout}"));
    let comment = |prefix: &str| -> &str {
        (stdout.lines())
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} line: {stdout}"))
    };
    let method = comment("# method: ").split(',').next().unwrap().to_string();
    let error = (comment("# error estimate: max |delta - delta/2| over a, b, b_r = "))
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    println!("{}:\n{stdout}", fmu.display());
    Printed {
        method,
        error,
        a: rows(&table, "a"),
        b: rows(&table, "b"),
        b_r: rows(&table, "b_r").remove(0),
    }
}

/// Asserts every entry within `tol` and prints the largest error.
fn assert_close(got: &[Vec<f64>], want: &[Vec<f64>], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    let mut worst = 0.0f64;
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{what}: {got:?} vs {want:?}");
        for (x, y) in g.iter().zip(w) {
            worst = worst.max((x - y).abs());
        }
    }
    println!("{what}: max error {worst:.2e}");
    assert!(worst <= tol, "{what}: {got:?} vs {want:?}");
}

/// The B747 config's `a`, `b`, `b_r` (the model tests/fmu/c/b747.c integrates).
fn b747_nominal() -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let written: toml::Table = (std::fs::read_to_string(config("fmu_b747_mann.toml")).unwrap())
        .parse()
        .unwrap();
    let plant = written["plant"].as_table().unwrap();
    (
        rows(plant, "a"),
        rows(plant, "b"),
        rows(plant, "b_r").remove(0),
    )
}

/// Linearizes `fmu` with the B747 config; checks the method and the matrices.
fn check_b747(fmu: &Path, method: &str, tol: f64) {
    let got = linearize(fmu, &config("fmu_b747_mann.toml"), &[]);
    assert_eq!(got.method, method, "{}", fmu.display());
    let (a, b, b_r) = b747_nominal();
    assert_close(&got.a, &a, tol, "a");
    assert_close(&got.b, &b, tol, "b");
    assert_close(&[got.b_r], &[b_r], tol, "b_r");
    assert!(got.error < tol, "error estimate {}", got.error);
}

/// The B747 built with LOCKED_STATES and described by `description`.
fn locked(dir: &Path, version: u32, description: &str) -> PathBuf {
    let out = dir.join(format!("{description}_{version}.fmu"));
    let options = ["--define", "LOCKED_STATES", "--description", description];
    build("b747", version, &out, &options)
}

#[test]
fn linearize_reproduces_the_b747_configs_nominal_model() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("b747", 2, &dir.path().join("b747.fmu"), &[]);
    check_b747(&fmu, "start-values", 1e-6);
}

#[test]
fn states_that_refuse_being_set_linearize_by_fmu_state_when_declared() {
    let dir = tempfile::tempdir().unwrap();
    check_b747(
        &locked(dir.path(), 2, "b747_locked_state"),
        "fmu-state",
        1e-6,
    );
}

#[test]
fn states_that_refuse_being_set_linearize_by_identification_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        check_b747(
            &locked(dir.path(), version, "b747_locked"),
            "identification",
            1e-6,
        );
    }
    // Start values declared, but the binary refuses them: the same fallback.
    let refusing = dir.path().join("refusing.fmu");
    build("b747", 2, &refusing, &["--define", "LOCKED_STATES"]);
    check_b747(&refusing, "identification", 1e-6);
}

#[test]
fn unsettable_states_exit_2_naming_what_the_fmu_lacks() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = locked(dir.path(), 3, "b747_locked");
    let cfg = config("fmu_b747_mann.toml");
    let reject = |extra: &[&str], expected: &[&str]| {
        let mut args = vec!["fmu", "linearize", s(&fmu), "--config", s(&cfg)];
        args.extend_from_slice(extra);
        let output = run(&args, LIMIT);
        let (_, stderr) = text(&output);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        for e in expected {
            assert!(stderr.contains(e), "{e:?} not in {stderr}");
        }
        println!("{stderr}");
    };
    // A plant.x0 away from where the FMU starts cannot be reached.
    reject(
        &["--set", "plant.x0=[0.1, 0.0, 0.0]"],
        &[
            "plant.x0 = \"[0.1, 0.0, 0.0]\"",
            "no settable start value",
            "x = [0.0, 0.0, 0.0]",
        ],
    );
    // A state mapped twice: the inputs cannot move the copies apart.
    reject(
        &[
            "--set",
            "plant.mapping.states=[\"e_I\", \"alpha\", \"alpha\"]",
        ],
        &[
            "cannot be linearized",
            "no settable start value",
            "only 2 of its 3",
        ],
    );
    let (_, stderr) = text(&run(
        &["fmu", "linearize", s(&fmu), "--config", s(&cfg)],
        LIMIT,
    ));
    assert!(
        !stderr.contains("plant.x0"),
        "no plant.x0 in the config: {stderr}"
    );
}

#[test]
fn the_nonlinear_pendulum_gets_its_nominal_model_from_linearize_and_stays_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("pendulum", 3, &dir.path().join("pendulum.fmu"), &[]);
    let (g_over_l, damping, gain) = (4.0, 0.3, 2.0);
    let base = format!(
        "[plant]\nmodel = \"fmu\"\nfmu = {fmu:?}\n\n[plant.mapping]\nstates = [\"e_I\", \"theta\", \"omega\"]\ninputs = [\"u\"]\ncommand = \"s\"\n\n[plant.mapping.parameters]\ng_over_l = {g_over_l:?}\ndamping = {damping:?}\ngain = {gain:?}\n\n[command]\nkind = \"square\"\namplitude_deg = 30.0\nperiod_s = 10.0\n\n[run]\nduration_s = 20.0\n"
    );
    let lin_cfg = dir.path().join("lin.toml");
    std::fs::write(&lin_cfg, &base).unwrap();
    let Printed { a, b, b_r, .. } = linearize(&fmu, &lin_cfg, &[]);
    // The Jacobian at rest, from the equations in tests/fmu/c/pendulum.c and the parameters set above.
    let want_a = vec![
        vec![0.0, 1.0, 0.0],
        vec![0.0, 0.0, 1.0],
        vec![0.0, -g_over_l, -damping],
    ];
    assert_close(&a, &want_a, 1e-6, "a");
    assert_close(&b, &[vec![0.0], vec![0.0], vec![gain]], 1e-6, "b");
    assert_close(
        std::slice::from_ref(&b_r),
        &[vec![-1.0, 0.0, 0.0]],
        1e-6,
        "b_r",
    );
    let with_model = base.replacen(
        "\n[plant.mapping]",
        &format!("output_index = 1\na = {a:?}\nb = {b:?}\nb_r = {b_r:?}\n\n[plant.mapping]"),
        1,
    );
    let cfg = dir.path().join("pendulum.toml");
    std::fs::write(&cfg, with_model).unwrap();
    let out = dir.path().join("sim");
    let output = run(&["simulate", s(&cfg), "--out", s(&out)], LIMIT);
    assert!(output.status.success(), "{:?}", text(&output));
    let metrics = read_json(&out.join("metrics.json"));
    assert_eq!(metrics["diverged"], false, "{metrics}");
    let max_err = metrics["max_tracking_error"].as_f64().unwrap();
    let amplitude = 30f64.to_radians();
    assert!(
        max_err < 2.0 * amplitude,
        "tracking error {max_err} rad for a ±{amplitude} rad square: {metrics}"
    );
}
