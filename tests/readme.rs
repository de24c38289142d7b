//! The README's two commands, read the way `.ci/run` reads them
//! (`scripts/readme-commands`): the main job must run as written (shortened
//! with `--set run.duration_s=2`), and the test command must be the one that
//! runs this suite. `.ci/run` runs both in full on a fresh clone.

use std::process::{Command, Stdio};
use std::time::Duration;

use mannhil_e2e::{read_json, repo, wait_bounded};
use serial_test::file_serial;

/// The README's commands through the same script `.ci/run` uses.
fn readme_commands() -> Vec<String> {
    let output = Command::new(repo().join("scripts/readme-commands"))
        .arg(repo().join("README.md"))
        .output()
        .expect("scripts/readme-commands runs");
    assert!(output.status.success(), "scripts/readme-commands failed");
    String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn the_readme_opens_with_the_main_job_and_the_test_command() {
    let commands = readme_commands();
    assert_eq!(commands.len(), 2, "README's first block: {commands:?}");
    assert!(
        commands[0].starts_with("scripts/install-deps.sh && cargo run --release"),
        "{}",
        commands[0]
    );
    assert_eq!(commands[1], "cargo test --release --workspace");
    for word in commands[0].split_whitespace() {
        if word.ends_with(".toml") {
            assert!(repo().join(word).is_file(), "{word} is not in the repo");
        }
    }
}

#[test]
#[file_serial(rt)]
fn the_readme_main_job_runs_as_written_on_this_checkout() {
    let main_job = readme_commands().remove(0);
    let out = tempfile::tempdir().unwrap();
    let script = format!(
        "{main_job} --set run.duration_s=2 --out {}",
        out.path().display()
    );
    let child = Command::new("bash")
        .args(["-c", &script])
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bash starts");
    let output = wait_bounded(child, Duration::from_secs(600));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "`{script}` failed: {}\n{stdout}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    // 2 s at 1 kHz: the plant runs every tick; on a loaded machine it may
    // skip some after stalls, which the report counts as misses.
    assert_eq!(report["plant"]["ticks"], 2000, "{report}");
    assert!(report["steps"].as_u64().unwrap() > 0, "{report}");
    assert!(stdout.contains("deadline misses"), "{stdout}");
}
