//! The paper's aircraft in a real flight-dynamics engine: JSBSim's nonlinear
//! Boeing 747 (`mannhil_plant.jsbsim_747`, on the Python plant SDK) flown by
//! the MANN controller through `mannhil run --plant-cmd`, in lockstep so the
//! outcome is the controller's and the aircraft's, not the host's. The
//! uncertainty is the plant's own: the CG shifts aft at 5 s (`--events`), or
//! the paper's matched uncertainty on the elevator (`--uncertainty N`).

use std::path::Path;
use std::time::Duration;

use mannhil_e2e::{config, last_row, plant_python, read_json, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(300);

/// A lockstep run of `configs/jsbsim_747_mann.toml` with `sets` and the plant's `flags`.
fn fly(sets: &[&str], flags: &str) -> (std::process::Output, tempfile::TempDir) {
    fly_config("mann", &[&["run.clock=lockstep"], sets].concat(), flags)
}

/// A run of `configs/jsbsim_747_<kind>.toml` with `sets` and the plant's `flags`.
fn fly_config(kind: &str, sets: &[&str], flags: &str) -> (std::process::Output, tempfile::TempDir) {
    let out = tempfile::tempdir().unwrap();
    let cfg = config(&format!("jsbsim_747_{kind}.toml"));
    let cmd = format!(
        "{} -m mannhil_plant.jsbsim_747 {flags}",
        plant_python().display()
    );
    let mut args = vec!["run", cfg.to_str().unwrap()];
    for set in sets {
        args.extend(["--set", set]);
    }
    args.extend([
        "--plant-cmd",
        &cmd,
        "--no-report",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    (run(&args, LIMIT), out)
}

#[test]
#[file_serial(rt)]
fn the_mann_controller_holds_a_3_degree_alpha_step_on_jsbsims_747_with_the_autothrottle() {
    let (output, out) = fly(
        &["run.duration_s=15", "command.amplitude_deg=3"],
        "--autothrottle --events",
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    assert_eq!(
        report["plant_offer"]["id"],
        "jsbsim-B747 mach=0.8 h=19685ft autothrottle=1 events=1"
    );
    // The elevator travels to -0.35 rad; trimmed near -0.032 rad, that leaves -0.318.
    let limits = &report["plant_offer"]["limits"];
    assert!(
        (limits[0][0].as_f64().unwrap() - (-0.35 + 0.032)).abs() < 0.01,
        "{limits}"
    );
    let col = last_row(out.path());
    let (alpha, s) = (col("x_1").to_degrees(), col("s").to_degrees());
    eprintln!(
        "JSBSim 747, MANN, 15 s: alpha - trim {alpha:.3} deg for s = {s:.3} deg, {:.0} kt, {:.0} ft, nz {:.3} g, u {:.4} rad, throttle {:.2}",
        col("vc_kt"),
        col("altitude_ft"),
        col("nz_g"),
        col("u_0"),
        col("throttle")
    );
    assert!(
        (alpha - s).abs() < 0.2,
        "alpha {alpha} deg against s {s} deg"
    );
    // 3° above trim at Mach 0.8 is a 1.5 g pull-up: the aircraft climbs and,
    // even at full thrust, slows; the autothrottle opens up and it keeps flying.
    assert!(
        col("throttle") > 0.9,
        "the autothrottle opens: {}",
        col("throttle")
    );
    assert!(col("vc_kt") > 250.0, "still flying: {} kt", col("vc_kt"));
    let metrics = read_json(&out.path().join("metrics.json"));
    assert_eq!(metrics["diverged"], false, "{metrics}");
}

#[test]
#[file_serial(rt)]
fn a_departure_ends_the_run_as_diverged_with_the_reason() {
    // 8 deg above trim at fixed thrust: far past what the aircraft can hold.
    let id = "plant.id=\"jsbsim-B747 mach=0.8 h=19685ft autothrottle=0 events=0\"";
    let (output, out) = fly(&["run.duration_s=50", "command.amplitude_deg=8", id], "");
    assert_eq!(output.status.code(), Some(1), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    let errors = report["errors"].to_string();
    eprintln!("JSBSim 747, 8 deg step, fixed thrust: {errors}");
    assert_eq!(report["ending"]["controller"], "diverged", "{report}");
    let metrics = read_json(&out.path().join("metrics.json"));
    assert_eq!(metrics["diverged"], true, "{metrics}");
    let why = metrics["diverged_reason"].as_str().unwrap();
    assert!(why.starts_with("the plant: "), "{why}");
    assert!(
        errors.contains("airspeed")
            || errors.contains("alpha")
            || errors.contains("load factor")
            || errors.contains("u_ad"),
        "{errors}"
    );
}

/// The trajectory and metrics of a 50 s lockstep run of `configs/jsbsim_747_<kind>.toml`.
fn fifty_seconds(kind: &str) -> (Vec<u8>, serde_json::Value) {
    let (output, out) = fly_config(kind, &["run.clock=lockstep"], "--autothrottle --events");
    assert!(output.status.success(), "{kind}: {:?}", text(&output));
    let metrics = read_json(&out.path().join("metrics.json"));
    let trajectory = std::fs::read(out.path().join("trajectory.csv")).unwrap();
    (trajectory, metrics)
}

#[test]
#[file_serial(rt)]
fn fifty_second_lockstep_runs_of_both_configs_are_stable_and_repeat_bit_for_bit() {
    let (mann, metrics) = fifty_seconds("mann");
    assert_eq!(metrics["diverged"], false, "MANN: {metrics}");
    assert_eq!(metrics["steps"], 50_000, "MANN: {metrics}");
    let (again, _) = fifty_seconds("mann");
    assert!(mann == again, "two lockstep runs of the MANN config differ");
    let (_, nn) = fifty_seconds("nn");
    assert_eq!(nn["diverged"], false, "NN: {nn}");
    eprintln!(
        "JSBSim 747, 50 s, 1 deg step, CG shifts: peak after 5 s MANN {} deg, NN {} deg",
        metrics["peak_deviation_deg"], nn["peak_deviation_deg"]
    );
}

#[test]
#[file_serial(rt)]
fn a_realtime_run_at_1khz_completes() {
    let (output, out) = fly_config("mann", &["run.duration_s=5"], "--autothrottle --events");
    assert!(output.status.success(), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["complete"], true, "{report}");
    let d = &report["deadline"];
    let ticks = d["met"].as_u64().unwrap() + d["misses"].as_u64().unwrap();
    assert_eq!(ticks, 5000, "every tick met or missed: {d}");
    eprintln!(
        "JSBSim 747 realtime 1 kHz 5 s: {} misses, round trip p50 {} ns",
        d["misses"], report["latency_ns"]["round_trip"]["p50"]
    );
}

/// `(t, f / xᵀx)` for every row of `dir/trajectory.csv` with `xᵀx > 0`,
/// `x = [x_1, x_2]` the short-period state the plant sends.
fn f_over_xtx(dir: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, alpha, q, f) = (col("t"), col("x_1"), col("x_2"), col("f"));
    text.lines()
        .skip(1)
        .map(|line| {
            line.split(',')
                .map(|v| v.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .filter(|row| row[alpha] * row[alpha] + row[q] * row[q] > 0.0)
        .map(|row| (row[t], row[f] / (row[alpha] * row[alpha] + row[q] * row[q])))
        .collect()
}

#[test]
#[file_serial(rt)]
fn the_papers_example_1_on_the_elevator_jumps_c_f_at_the_given_times() {
    let id = "jsbsim-B747 mach=0.8 h=19685ft autothrottle=1 ex=1@2,6";
    let (output, out) = fly(
        &[
            "run.duration_s=8",
            &format!("plant.id=\"{id}\""),
            "plant.change_times_s=[2.0, 6.0]",
        ],
        "--autothrottle --uncertainty 1 --uncertainty-times 2,6",
    );
    assert!(output.status.success(), "{:?}", text(&output));
    let report = read_json(&out.path().join("report.json"));
    assert_eq!(report["plant_offer"]["id"], id, "{report}");
    // docs/model.md §1, example 1: f = C_f xᵀx, C_f = 0.1, then ×50, then ×2,
    // each from the first tick t_k >= T - h/2 (h = 1 ms).
    let ratios = f_over_xtx(out.path());
    assert!(ratios.len() > 7_900, "{} rows with x ≠ 0", ratios.len());
    for (t, ratio) in ratios {
        let c_f = if t < 1.9995 {
            0.1
        } else if t < 5.9995 {
            5.0
        } else {
            10.0
        };
        assert!(
            (ratio - c_f).abs() <= 1e-9 * c_f,
            "t = {t} s: f / xᵀx = {ratio}, the model's C_f = {c_f}"
        );
    }
    let metrics = read_json(&out.path().join("metrics.json"));
    assert_eq!(metrics["diverged"], false, "{metrics}");
}

#[test]
#[file_serial(rt)]
fn a_bad_uncertainty_option_makes_the_plant_and_the_run_exit_2_naming_it() {
    let cases = [
        (
            "--uncertainty 7",
            "argument --uncertainty: invalid choice: 7",
        ),
        (
            "--uncertainty 1 --uncertainty-jump -5",
            "argument --uncertainty-jump: must be",
        ),
        // The default changes at 5 s and 25 s: the second is past a 10 s run.
        (
            "--uncertainty 1",
            "--uncertainty-times: the change at 25 s is past the run (10 s)",
        ),
    ];
    // The id the third case offers, so that its run gets past the handshake.
    let id = "plant.id=\"jsbsim-B747 mach=0.8 h=19685ft autothrottle=0 ex=1\"";
    for (flags, expected) in cases {
        let (output, out) = fly(&["run.duration_s=10", id], flags);
        // The plant refused its input: `mannhil run` exits 2 as it does.
        assert_eq!(
            output.status.code(),
            Some(2),
            "{flags}: {:?}",
            text(&output)
        );
        let errors = read_json(&out.path().join("report.json"))["errors"].to_string();
        assert!(errors.contains("exited with status 2"), "{flags}: {errors}");
        assert!(errors.contains(expected), "{flags}: {errors}");
    }
}
