//! `mannhil conform` passes the project's own SDK plants (Rust and Python)
//! and fails a plant that breaks the protocol, naming the clauses it breaks.

use std::time::Duration;

use mannhil_e2e::{plant_python, repo, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(180);

fn conform(cmd: &str) -> (Option<i32>, String) {
    let out = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "conform",
            "--plant-cmd",
            cmd,
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    (output.status.code(), text(&output).0)
}

#[test]
#[file_serial(rt)]
fn the_python_sdk_example_passes_every_clause() {
    let cmd = format!(
        "{} {}",
        plant_python().display(),
        repo()
            .join("examples/python/mass_spring_damper.py")
            .display()
    );
    let (code, stdout) = conform(&cmd);
    eprintln!("{stdout}");
    assert_eq!(code, Some(0), "{stdout}");
    assert_eq!(stdout.matches("PASS ").count(), 11, "{stdout}");
}

#[test]
#[file_serial(rt)]
fn a_plant_that_repeats_a_sequence_number_fails_the_clauses_it_breaks() {
    let cmd = format!(
        "cd {} && {} -m mannhil_plant --fault wrong-seq@3",
        repo().join("plant/python").display(),
        plant_python().display()
    );
    let (code, stdout) = conform(&cmd);
    eprintln!("{stdout}");
    assert_eq!(code, Some(1), "{stdout}");
    for clause in ["lockstep.run", "lockstep.determinism"] {
        let line = stdout.lines().find(|l| l.contains(clause)).unwrap();
        assert!(line.starts_with("FAIL"), "{line}");
    }
    assert!(stdout.contains("PASS  handshake.offer"), "{stdout}");
}
