//! `mannhil run --plant external` end to end with the bundled Python plant of
//! `plant/python` (on its plant SDK, docs/protocol.md): the test makes its own
//! virtualenv (`scripts/python-plant-env.sh`), starts `mannhil run`,
//! reads the attach line it prints and runs exactly that command (from
//! `plant/python`, so the package needs no install). `--plant-cmd` runs are in
//! `tests/plant_cmd.rs`.
//!
//! Every test spins pinned processes, so they hold the `rt` file lock like all
//! real-time tests, and every wait is bounded. The machine is a noisy 2-vCPU
//! VM: realtime runs are checked for consistent accounting, not for latency.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use mannhil_e2e::{
    compare_trajectories, config, mannhil, plant_python, read_json, repo, run, text,
};
use serial_test::file_serial;

/// Bound of one `mannhil run` / plant pair.
const LIMIT: Duration = Duration::from_secs(120);
/// How long a fault may take from the plant's start to `mannhil run`'s exit:
/// start-up, the fault's tick, the 2 s hang detection, writing the report.
const FAULT_LIMIT: Duration = Duration::from_secs(20);

fn python() -> &'static Path {
    plant_python()
}

/// A child process killed when the test lets go of it (a failed assertion
/// must not leave a spinning process behind).
struct Guard(Option<Child>);

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(child) = &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Waits at most `limit` for `child`; `None` if it is still running then.
fn wait_for(child: &mut Child, limit: Duration) -> Option<ExitStatus> {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("try_wait") {
            return Some(status);
        }
        if started.elapsed() > limit {
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Reads a pipe to the end on a thread, handing out each line as it comes.
fn lines_of(pipe: impl Read + Send + 'static) -> (Receiver<String>, JoinHandle<String>) {
    let (tx, rx) = channel();
    let handle = std::thread::spawn(move || {
        let mut all = String::new();
        for line in BufReader::new(pipe).lines().map_while(Result::ok) {
            all.push_str(&line);
            all.push('\n');
            let _ = tx.send(line);
        }
        all
    });
    (rx, handle)
}

/// A `mannhil run --plant external` waiting for its plant.
struct ExternalRun {
    mannhil: Guard,
    stderr: JoinHandle<String>,
    stdout: JoinHandle<String>,
    /// The plant's arguments, exactly as the attach line prints them.
    plant_args: Vec<String>,
    out: tempfile::TempDir,
}

/// What one run left behind.
struct Finished {
    status: ExitStatus,
    stdout: String,
    stderr: String,
    plant_status: ExitStatus,
    plant_stderr: String,
    report: serde_json::Value,
    out: tempfile::TempDir,
    /// From the plant's start to `mannhil run`'s exit.
    elapsed: Duration,
}

impl ExternalRun {
    /// Starts `mannhil run ex1_mann_n4 --plant external` with `sets` and
    /// waits for its attach line.
    fn start(sets: &[&str]) -> ExternalRun {
        // The venv first: making it can take longer than the controller's
        // start-up time-out, which runs from here.
        python();
        let out = tempfile::tempdir().unwrap();
        let cfg = config("ex1_mann_n4.toml");
        let mut cmd = Command::new(mannhil());
        cmd.args(["run", cfg.to_str().unwrap(), "--plant", "external", "--out"])
            .arg(out.path());
        for set in sets {
            cmd.args(["--set", set]);
        }
        let mut child = cmd
            .current_dir(repo())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("mannhil starts");
        let (_, stdout) = lines_of(child.stdout.take().unwrap());
        let (lines, stderr) = lines_of(child.stderr.take().unwrap());
        let mannhil = Guard(Some(child));
        let attach = loop {
            let line = lines
                .recv_timeout(Duration::from_secs(30))
                .expect("mannhil run prints the attach line within 30 s");
            if let Some((_, rest)) = line.split_once("python -m mannhil_plant ") {
                break rest.to_string();
            }
        };
        ExternalRun {
            mannhil,
            stderr,
            stdout,
            plant_args: attach.split_whitespace().map(str::to_string).collect(),
            out,
        }
    }

    /// Runs the printed plant command (plus `extra`) from `plant/python` and
    /// waits for both processes.
    fn finish(mut self, extra: &[&str]) -> Finished {
        let started = Instant::now();
        let mut plant = Command::new(python())
            .args(["-m", "mannhil_plant"])
            .args(&self.plant_args)
            .args(extra)
            .current_dir(repo().join("plant/python"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the Python plant starts");
        let (_, plant_stderr) = lines_of(plant.stderr.take().unwrap());
        let mut plant = Guard(Some(plant));
        let mannhil = self.mannhil.0.as_mut().unwrap();
        let status = wait_for(mannhil, LIMIT).expect("mannhil run ends within its limit");
        let elapsed = started.elapsed();
        let plant_child = plant.0.as_mut().unwrap();
        let plant_status = wait_for(plant_child, Duration::from_secs(15))
            .expect("the plant ends within 15 s of the controller");
        drop(plant);
        let plant_stderr = plant_stderr.join().unwrap();
        let stderr = self.stderr.join().unwrap();
        let stdout = self.stdout.join().unwrap();
        let report = read_json(&self.out.path().join("report.json"));
        Finished {
            status,
            stdout,
            stderr,
            plant_status,
            plant_stderr,
            report,
            out: self.out,
            elapsed,
        }
    }
}

impl Finished {
    fn describe(&self) -> String {
        format!(
            "mannhil {} after {:?}\nstdout:\n{}\nstderr:\n{}\nplant {}:\n{}\nreport errors: {}",
            self.status,
            self.elapsed,
            self.stdout,
            self.stderr,
            self.plant_status,
            self.plant_stderr,
            self.report["errors"]
        )
    }

    fn assert_complete(&self) {
        assert!(self.status.success(), "{}", self.describe());
        assert!(self.plant_status.success(), "{}", self.describe());
        assert_eq!(self.report["complete"], true, "{}", self.describe());
        assert_eq!(self.report["ending"]["controller"], "complete");
        assert_eq!(self.report["ending"]["plant"], "external");
    }

    /// The plant's closing counter `name` (`misses 3,` in its summary line).
    fn plant_counter(&self, name: &str) -> u64 {
        let line = self
            .plant_stderr
            .lines()
            .find(|l| l.starts_with("mannhil_plant:"))
            .unwrap_or_else(|| panic!("no summary line\n{}", self.describe()));
        let after = line.split_once(&format!("{name} ")).expect(name).1;
        after
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    }
}

/// Simulates the config offline for `duration` s; its trajectory.csv.
fn simulated(duration: &str) -> String {
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let set = format!("run.duration_s={duration}");
    let output = run(
        &[
            "simulate",
            cfg.to_str().unwrap(),
            "--set",
            &set,
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(output.status.success(), "{:?}", text(&output));
    std::fs::read_to_string(out.path().join("trajectory.csv")).unwrap()
}

fn lockstep_run(duration: &str) -> Finished {
    let set = format!("run.duration_s={duration}");
    ExternalRun::start(&["run.clock=lockstep", &set]).finish(&[])
}

#[test]
#[file_serial(rt)]
fn a_lockstep_run_with_the_python_plant_equals_simulate_to_1e9() {
    let expected = simulated("5");
    let run = lockstep_run("5");
    run.assert_complete();
    let ours = std::fs::read_to_string(run.out.path().join("trajectory.csv")).unwrap();
    let (worst, at) = compare_trajectories(&ours, &expected, 1e-9);
    eprintln!("python plant vs simulate, lockstep 5 s: largest difference {worst:e} {at}");
    assert_eq!(run.report["steps"], 5000);
    assert_eq!(run.plant_counter("misses"), 0);
}

#[test]
#[file_serial(rt)]
fn a_realtime_run_at_1khz_completes_and_its_counts_agree_with_the_plant() {
    let run = ExternalRun::start(&["run.clock=realtime", "run.duration_s=3"]).finish(&[]);
    run.assert_complete();
    let r = &run.report;
    let deadline = &r["deadline"];
    let misses = deadline["misses"].as_u64().unwrap();
    let met = deadline["met"].as_u64().unwrap();
    eprintln!(
        "python plant realtime 1 kHz, 3 s: {} steps, {misses} misses ({}), late discarded {}",
        r["steps"], deadline["by_cause"], deadline["late_discarded"]
    );
    assert_eq!(
        met + misses,
        3000,
        "every tick is met or missed: {deadline}"
    );
    assert_eq!(misses, run.plant_counter("misses"), "{}", run.describe());
    assert_eq!(
        deadline["late_discarded"].as_u64().unwrap(),
        run.plant_counter("discarded"),
        "{}",
        run.describe()
    );
    let steps = r["steps"].as_u64().unwrap();
    let seq = &r["transport"]["state_seq"];
    assert_eq!(
        seq["received"].as_u64().unwrap(),
        steps + 1,
        "states + END: {seq}"
    );
    let skipped = run.plant_counter("skipped");
    assert_eq!(
        seq["received"].as_u64().unwrap() + seq["lost"].as_u64().unwrap(),
        3000 - skipped + 1,
        "every state the plant published was received or counted lost: {seq}"
    );
    // How many ticks the Python plant keeps up with depends on the host's
    // load (a busy 2-vCPU VM skips many); the accounting above must hold
    // either way.
    assert!(steps > 0, "some ticks were computed: {steps}");
}

/// Runs one fault of the plant's hidden `--fault` option and checks that the
/// run stops in bounded time with an incomplete report naming it.
fn fault(clock: &str, fault: &str, expected: &str) {
    let clock_set = format!("run.clock={clock}");
    let run = ExternalRun::start(&[&clock_set, "run.duration_s=5"]).finish(&["--fault", fault]);
    let errors = run.report["errors"].to_string();
    eprintln!(
        "--fault {fault} ({clock}): mannhil exited {} after {:?}: {errors}",
        run.status, run.elapsed
    );
    assert!(!run.status.success(), "{}", run.describe());
    assert_eq!(run.status.code(), Some(1), "{}", run.describe());
    assert_eq!(run.report["complete"], false, "{}", run.describe());
    assert!(
        errors.contains(expected),
        "errors lack {expected:?}\n{}",
        run.describe()
    );
    assert!(run.elapsed < FAULT_LIMIT, "{}", run.describe());
    assert!(
        run.out.path().join("trajectory.csv").is_file(),
        "what was gathered is written"
    );
    assert!(!run.plant_status.success(), "{}", run.describe());
}

#[test]
#[file_serial(rt)]
fn every_plant_fault_stops_the_run_with_a_report_naming_it_and_the_next_run_works() {
    fault("realtime", "die@1000", "the plant process is gone");
    fault("lockstep", "die@1000", "the plant process is gone");
    fault("realtime", "hang@1000", "the plant hangs");
    fault("lockstep", "wrong-run-id@1000", "header run_id");
    fault(
        "lockstep",
        "nan-state@1000",
        "non-finite value (NaN) in the state of tick 1000",
    );
    fault(
        "lockstep",
        "wrong-seq@1000",
        "seq 999 where seq 1000 was next: a duplicate",
    );
    fault(
        "lockstep",
        "wrong-version@1000",
        "protocol version 3, expected 2",
    );
    // No manual cleanup: the next runs, external and built-in, just work.
    lockstep_run("1").assert_complete();
    let out = tempfile::tempdir().unwrap();
    let cfg = config("ex1_mann_n4.toml");
    let builtin = run(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--set",
            "run.clock=lockstep",
            "--set",
            "run.duration_s=1",
            "--out",
            out.path().to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(builtin.status.success(), "{:?}", text(&builtin));
}

#[test]
#[file_serial(rt)]
fn a_plant_that_is_not_the_configured_one_is_refused_with_the_field_and_both_values() {
    let run = ExternalRun::start(&[
        "run.clock=lockstep",
        "run.duration_s=1",
        "plant.id=\"mannhil-b747 example=2 substeps=10\"",
    ])
    .finish(&[]);
    assert!(!run.status.success(), "{}", run.describe());
    assert_eq!(run.plant_status.code(), Some(1), "{}", run.describe());
    let why = "plant_id mismatch: plant says \"mannhil-b747 example=1 substeps=10\", controller expects \"mannhil-b747 example=2 substeps=10\"";
    assert!(
        run.plant_stderr
            .contains(&format!("the controller refused the run: {why}")),
        "{}",
        run.describe()
    );
    assert_eq!(run.report["complete"], false);
    assert!(
        run.report["errors"]
            .to_string()
            .contains("plant_id mismatch"),
        "{}",
        run.describe()
    );
}

#[test]
fn the_python_plant_teaches_its_options() {
    let output = Command::new(python())
        .args(["-m", "mannhil_plant", "--help"])
        .current_dir(repo().join("plant/python"))
        .output()
        .expect("python runs");
    let help = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{help}");
    for option in [
        "--run-id",
        "MANNHIL_RUN_ID",
        "--example",
        "--substeps",
        "--startup-timeout-s",
        "lockstep",
        "realtime",
        "docs/protocol.md",
    ] {
        assert!(help.contains(option), "--help lacks {option}:\n{help}");
    }
    assert!(!help.contains("--fault"), "the test option stays hidden");
}
