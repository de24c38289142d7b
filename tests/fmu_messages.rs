//! What mannhil says about a broken FMU, through the offline commands
//! (`fmu inspect`, `fmu linearize`, `simulate`): exit 2, the FMU file as the
//! user gave it, what is wrong, and each message printed once. The broken FMUs
//! are the tests' own (tests/support/fmu.rs) repacked with one fault each by
//! tests/fmu/repack.py; the host is taken to be x86-64 Linux, as for tests/fmu.rs.

use std::path::Path;
use std::time::Duration;

use mannhil_e2e::fmu::{build, repack};
use mannhil_e2e::{config, run, text};

const LIMIT: Duration = Duration::from_secs(120);

/// The ELF machine of aarch64, a foreign architecture here.
const AARCH64: &str = "183";

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `mannhil ARGS`; asserts exit 2 and a single `error:` line; returns stderr.
fn rejected(args: &[&str]) -> String {
    let output = run(args, LIMIT);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(
        stderr.matches("error:").count(),
        1,
        "{args:?}: one error, once: {stderr}"
    );
    stderr
}

/// Asserts that every one of `expected` appears exactly once in `stderr`.
fn says_once(stderr: &str, expected: &[&str]) {
    for e in expected {
        assert_eq!(
            stderr.matches(e).count(),
            1,
            "expected {e:?} once in: {stderr}"
        );
    }
}

/// `mannhil simulate` of the B747 config with `plant.fmu = fmu`: its stderr (exit 2).
fn simulate_rejected(fmu: &Path, out: &Path) -> String {
    let set = format!("plant.fmu={}", fmu.display());
    let cfg = config("fmu_b747_mann.toml");
    rejected(&["simulate", s(&cfg), "--set", &set, "--out", s(out)])
}

#[test]
fn a_binary_for_another_architecture_is_named_with_its_architecture() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config("fmu_b747_mann.toml");
    for (version, folder) in [(3, "x86_64-linux"), (2, "linux64")] {
        let good = build(
            "b747",
            version,
            &dir.path().join(format!("good{version}.fmu")),
            &[],
        );
        let arm = dir.path().join(format!("arm{version}.fmu"));
        repack(&good, &arm, &["--elf-machine", AARCH64]);
        let lib = format!("binaries/{folder}/b747.so is built for aarch64");
        let holds = format!("(binaries/ holds: {folder}/b747.so (aarch64))");
        let expected = [
            lib.as_str(),
            "not for this x86-64 machine",
            "a library for x86-64 Linux",
            holds.as_str(),
        ];
        let sim = simulate_rejected(&arm, &dir.path().join("sim"));
        says_once(&sim, &expected);
        assert!(
            sim.contains(&format!("plant.fmu {}:", arm.display())),
            "{sim}"
        );
        let lin = rejected(&["fmu", "linearize", s(&arm), "--config", s(&cfg)]);
        says_once(&lin, &expected);
        assert!(lin.contains(&format!("FMU {}:", arm.display())), "{lin}");
        for stderr in [&sim, &lin] {
            assert!(!stderr.contains("cannot open shared object"), "{stderr}");
            assert!(!stderr.contains("fmi-rs"), "a temporary path: {stderr}");
        }
    }
}

#[test]
fn a_missing_platform_folder_lists_the_platforms_the_fmu_carries() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            3,
            "aarch64-linux",
            "binaries/x86_64-linux/b747.so is missing",
        ),
        (2, "win64", "binaries/linux64/b747.so is missing"),
    ];
    for (version, platform, missing) in cases {
        let fmu = dir.path().join(format!("{platform}.fmu"));
        build("b747", version, &fmu, &["--platform", platform]);
        let stderr = simulate_rejected(&fmu, &dir.path().join("sim"));
        let holds = format!("(binaries/ holds: {platform}/b747.so (x86-64))");
        says_once(
            &stderr,
            &[missing, "has no binary for this platform", holds.as_str()],
        );
        assert!(stderr.contains(s(&fmu)), "{stderr}");
    }
}

#[test]
fn a_zip_without_a_model_description_names_the_file_and_the_missing_entry() {
    let dir = tempfile::tempdir().unwrap();
    let good = build("b747", 3, &dir.path().join("good.fmu"), &[]);
    let bare = dir.path().join("bare.fmu");
    repack(&good, &bare, &["--drop", "modelDescription.xml"]);
    let missing = "is not an FMU: modelDescription.xml is missing from the top of the archive";
    let stderr = rejected(&["fmu", "inspect", s(&bare)]);
    says_once(&stderr, &[&format!("FMU {}: {missing}", bare.display())]);
    let stderr = simulate_rejected(&bare, &dir.path().join("sim"));
    says_once(
        &stderr,
        &[&format!("plant.fmu {}: {missing}", bare.display())],
    );
    // An archive of the FMU's folder rather than of its contents.
    let nested = dir.path().join("nested.fmu");
    repack(&good, &nested, &["--nest", "b747"]);
    let stderr = rejected(&["fmu", "inspect", s(&nested)]);
    says_once(
        &stderr,
        &[
            missing,
            "it holds b747/modelDescription.xml: zip the folder's contents, not the folder",
        ],
    );
}

#[test]
fn inspect_and_linearize_name_the_fmu_as_given_not_as_a_config_key() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.fmu");
    let not_zip = dir.path().join("text.fmu");
    std::fs::write(&not_zip, "not an archive").unwrap();
    let stderr = rejected(&["fmu", "inspect", s(&missing)]);
    says_once(
        &stderr,
        &[&format!("error: FMU {}: no such file", missing.display())],
    );
    let stderr = rejected(&["fmu", "inspect", s(&not_zip)]);
    says_once(
        &stderr,
        &[&format!("error: FMU {}: is not an FMU", not_zip.display())],
    );
    assert!(!stderr.contains("plant.fmu"), "{stderr}");
    // linearize names the key only when the FMU comes from the config.
    let cfg = config("fmu_b747_mann.toml");
    let stderr = rejected(&["fmu", "linearize", s(&missing), "--config", s(&cfg)]);
    assert!(!stderr.contains("plant.fmu"), "{stderr}");
    let set = format!("plant.fmu={}", missing.display());
    let stderr = rejected(&["fmu", "linearize", "--config", s(&cfg), "--set", &set]);
    says_once(
        &stderr,
        &[&format!("plant.fmu {}: no such file", missing.display())],
    );
}

#[test]
fn an_fmu_failure_and_a_warning_are_each_printed_once() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("b747", 3, &dir.path().join("b747.fmu"), &[]);
    let cfg = config("fmu_b747_mann.toml");
    let set = format!("plant.fmu={}", fmu.display());
    let out = dir.path().join("sim");
    let args = [
        "simulate",
        s(&cfg),
        "--out",
        s(&out),
        "--set",
        &set,
        "--set",
        "run.duration_s=1",
        "--set",
        "plant.mapping.parameters.fail_at_step=100",
        "--set",
        "plant.mapping.parameters.warn_at_step=10",
    ];
    let output = run(&args, LIMIT);
    let (_, stderr) = text(&output);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    says_once(
        &stderr,
        &[
            "injected failure at step 100",
            "fmu warning: injected warning at step 10",
            "doStep at tick 100",
        ],
    );
}
