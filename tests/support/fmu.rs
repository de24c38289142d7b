//! Test FMUs, built by the tests from `tests/fmu/` (never downloaded):
//! `scripts/build-test-fmu.sh` compiles the C model with `cc` against the FMI
//! headers of the fmpy package in the test venv (`scripts/fmu-test-env.sh`,
//! from `tests/fmu/requirements.txt`) and zips it; fmpy then checks each one.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::repo;

/// The venv's python (the venv is created on first use, once per test process).
pub fn python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        let out = Command::new(repo().join("scripts/fmu-test-env.sh"))
            .output()
            .expect("scripts/fmu-test-env.sh must run");
        assert!(
            out.status.success(),
            "creating the FMU test venv failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        PathBuf::from(String::from_utf8(out.stdout).unwrap().trim())
    })
}

/// Builds `model` (`b747` or `pendulum`) as an FMI `version` (2 or 3) FMU at
/// `out`, with extra `scripts/build-test-fmu.sh` options (`--interface`, `--platform`).
pub fn build(model: &str, version: u32, out: &Path, options: &[&str]) -> PathBuf {
    python();
    let status = Command::new(repo().join("scripts/build-test-fmu.sh"))
        .arg(model)
        .arg(version.to_string())
        .arg(out)
        .args(options)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("scripts/build-test-fmu.sh must run");
    assert!(status.success(), "building {model} FMI {version} failed");
    assert!(out.is_file());
    out.to_path_buf()
}

/// Checks `fmu` with fmpy (`tests/fmu/check_with_fmpy.py`); returns its report line.
pub fn check_with_fmpy(fmu: &Path, model: &str) -> Result<String, String> {
    let out = Command::new(python())
        .arg(repo().join("tests/fmu/check_with_fmpy.py"))
        .arg(fmu)
        .arg(model)
        .output()
        .expect("the venv's python must run");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text)
    } else {
        Err(text)
    }
}

/// Copies the FMU `fmu` to `out` with one fault made by `tests/fmu/repack.py`
/// (`--drop NAME`, `--elf-machine N`, `--nest DIR`).
pub fn repack(fmu: &Path, out: &Path, options: &[&str]) -> PathBuf {
    let out_text = Command::new(python())
        .arg(repo().join("tests/fmu/repack.py"))
        .arg(fmu)
        .arg(out)
        .args(options)
        .output()
        .expect("the venv's python must run");
    assert!(
        out_text.status.success(),
        "repacking {} with {options:?} failed: {}",
        fmu.display(),
        String::from_utf8_lossy(&out_text.stderr)
    );
    out.to_path_buf()
}
