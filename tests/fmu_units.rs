//! FMUs described as modelling tools export them: the B747 binary of
//! tests/fmu.rs with tests/fmu/b747_units_fmi{2,3}.xml (units, display units,
//! nominal values, type definitions, aliases, an enumeration, integer, string
//! and binary parameters, arrays, vendor annotations). fmpy checks them first;
//! then inspect, the mapping and runs against the same FMUs without units.

use std::path::{Path, PathBuf};
use std::time::Duration;

use mannhil_e2e::fmu::{build, check_with_fmpy};
use mannhil_e2e::{compare_trajectories, config, read_json, run, text};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The B747 FMU of FMI `version` in `dir`, described with units when `units`.
fn b747(version: u32, dir: &Path, units: bool) -> PathBuf {
    let name = format!("b747{}_{version}.fmu", if units { "_units" } else { "" });
    let options: &[&str] = if units {
        &["--description", "b747_units"]
    } else {
        &[]
    };
    build("b747", version, &dir.join(name), options)
}

/// Runs `mannhil ARGS`, bounded.
fn mannhil(args: &[&str]) -> std::process::Output {
    run(args, LIMIT)
}

/// `simulate` of the B747 FMU config with `fmu` and `--set` items; returns trajectory.csv.
fn simulate(fmu: &Path, out: &Path, sets: &[&str]) -> String {
    let fmu_set = format!("plant.fmu={}", fmu.display());
    let cfg = config("fmu_b747_mann.toml");
    let mut args = vec!["simulate", s(&cfg)];
    args.extend([
        "--out",
        s(out),
        "--set",
        &fmu_set,
        "--set",
        "run.duration_s=3",
    ]);
    args.extend(sets.iter().flat_map(|i| ["--set", *i]));
    let output = mannhil(&args);
    assert!(output.status.success(), "{:?}", text(&output));
    std::fs::read_to_string(out.join("trajectory.csv")).unwrap()
}

#[test]
fn the_units_fmus_pass_fmpy() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        let fmu = b747(version, dir.path(), true);
        match check_with_fmpy(&fmu, "b747") {
            Ok(report) => eprintln!("{report}"),
            Err(report) => panic!("fmpy rejects b747_units FMI {version}: {report}"),
        }
    }
}

/// The cells of table row `line`, split at the columns of `header`; asserts
/// that each cell starts at its column (`vr` ends at its column's end).
fn cells(header: &str, line: &str) -> Vec<String> {
    let labels = [
        "causality",
        "variability",
        "initial",
        "type",
        "unit",
        "dimensions",
    ];
    let mut starts: Vec<usize> = labels.iter().map(|l| header.find(l).unwrap()).collect();
    starts.extend(["alias of", "start"].map(|l| header.find(l).unwrap()));
    let vr_end = header.find(" vr ").unwrap() + 3;
    assert!(line.len() > starts[7], "{line}");
    let (name, vr) = line[..vr_end].trim().split_once(' ').unwrap();
    assert!(
        line.as_bytes()[vr_end] == b' ',
        "vr ends at its column: {line}"
    );
    let mut out = vec![name.to_string(), vr.trim().to_string()];
    for (i, &start) in starts.iter().enumerate() {
        let end = starts.get(i + 1).copied().unwrap_or(line.len());
        assert!(
            line.as_bytes()[start - 1] == b' ' && line.as_bytes()[start] != b' ',
            "column {} starts at {start}: {line}",
            i + 2
        );
        out.push(line[start..end].trim().to_string());
    }
    out
}

/// Every variable of the FMI 3.0 description, as `mannhil fmu inspect` must list it.
const FMI3_ROWS: &[&str] = &[
    "time|0|independent|continuous|-|Float64|s|-|-|-",
    "e_I|1|output|continuous|exact|Float64|rad.s|-|-|0",
    "alpha|2|output|continuous|exact|Float64|rad (deg)|-|-|0",
    "angle_of_attack|2|output|continuous|exact|Float64|rad (deg)|-|alpha|-",
    "q|3|output|continuous|exact|Float64|rad/s (deg/s)|-|-|0",
    "u|10|input|continuous|-|Float64|rad (deg)|-|-|0",
    "s|19|input|continuous|-|Float64|rad (deg)|-|-|0",
    "f|20|output|continuous|calculated|Float64|rad/s|-|-|-",
    "C_f0|30|parameter|fixed|-|Float64|1|-|-|0.1",
    "substeps|40|parameter|fixed|-|Int32|-|-|-|10",
    "fail_at_step|41|parameter|fixed|-|Int32|-|-|-|-1",
    "warn_at_step|42|parameter|fixed|-|Int32|-|-|-|-1",
    "flight_phase|50|parameter|fixed|-|Enumeration|-|-|-|2 (Climb)",
    "trim_notch|51|parameter|fixed|-|Int8|-|-|-|-3",
    "airframe_serial_number_of_this_aircraft|52|parameter|fixed|-|UInt64|-|-|-|18446744073709551615",
    "tail|53|parameter|fixed|-|String|-|-|-|\"N747MA\"",
    "calibration|54|parameter|fixed|-|Binary|-|-|-|0a1b2c",
    "gains|55|parameter|fixed|-|Float64|1|[3]|-|1 2 3",
    "n_table|56|structuralParameter|fixed|-|UInt64|-|-|-|2",
    "table|57|parameter|tunable|-|Float64|-|[n_table]|-|0.5 0.25",
];

/// Every variable of the FMI 2.0 description (the alias is an FMI 2 variable sharing vr 2).
const FMI2_ROWS: &[&str] = &[
    "time|0|independent|continuous|-|Real|s|-|-|-",
    "e_I|1|output|continuous|exact|Real|-|-|-|0",
    "alpha|2|output|continuous|exact|Real|rad (deg)|-|-|0",
    "q|3|output|continuous|exact|Real|rad/s (deg/s)|-|-|0",
    "u|10|input|continuous|-|Real|rad (deg)|-|-|0",
    "s|19|input|continuous|-|Real|rad (deg)|-|-|0",
    "f|20|output|continuous|calculated|Real|rad/s|-|-|-",
    "C_f0|30|parameter|fixed|exact|Real|-|-|-|0.1",
    "substeps|40|parameter|fixed|exact|Integer|-|-|-|10",
    "fail_at_step|41|parameter|fixed|exact|Integer|-|-|-|-1",
    "warn_at_step|42|parameter|fixed|exact|Integer|-|-|-|-1",
    "flight_phase|50|parameter|fixed|exact|Enumeration|-|-|-|2 (Climb)",
    "tail|53|parameter|fixed|exact|String|-|-|-|\"N747MA\"",
    "angle_of_attack|2|local|continuous|-|Real|rad (deg)|-|alpha|-",
];

#[test]
fn inspect_lists_every_variable_with_type_unit_dimensions_alias_and_start_aligned() {
    let dir = tempfile::tempdir().unwrap();
    for (version, rows) in [(3, FMI3_ROWS), (2, FMI2_ROWS)] {
        let fmu = b747(version, dir.path(), true);
        let output = mannhil(&["fmu", "inspect", s(&fmu)]);
        let (stdout, stderr) = text(&output);
        assert!(output.status.success(), "FMI {version}: {stderr}");
        assert!(
            stdout.contains(&format!("  {} variables:", rows.len())),
            "{stdout}"
        );
        let mut lines = stdout.lines().skip_while(|l| !l.ends_with("variables:"));
        let header = lines.nth(1).unwrap();
        assert!(header.trim_start().starts_with("name "), "{stdout}");
        let got: Vec<String> = lines.map(|l| cells(header, l).join("|")).collect();
        assert_eq!(got, rows, "FMI {version}:\n{stdout}");
    }
}

#[test]
fn an_array_in_the_mapping_exits_2_naming_the_key_the_variable_and_its_dimensions() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = b747(3, dir.path(), true);
    let fmu_set = format!("plant.fmu={}", fmu.display());
    let cfg = config("fmu_b747_mann.toml");
    let cases = [
        (
            "simulate",
            r#"plant.mapping.states=["e_I", "gains", "q"]"#,
            r#"plant.mapping.states[1] = "gains": is an array (dimensions [3])"#,
        ),
        (
            "simulate",
            "plant.mapping.parameters.table=0.5",
            r#"plant.mapping.parameters.table = "table": is an array (dimensions [n_table])"#,
        ),
        (
            "run",
            r#"plant.mapping.uncertainty="gains""#,
            r#"plant.mapping.uncertainty = "gains": is an array (dimensions [3])"#,
        ),
    ];
    for (command, set, expected) in cases {
        let out = dir.path().join(command);
        let args = [
            command,
            s(&cfg),
            "--out",
            s(&out),
            "--set",
            &fmu_set,
            "--set",
            set,
        ];
        let output = mannhil(&args);
        let (_, stderr) = text(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(stderr.contains("maps scalar variables only"), "{stderr}");
        assert!(
            !out.join("report.json").exists(),
            "no run started: {args:?}"
        );
    }
}

#[test]
#[file_serial(rt)]
fn the_b747_fmus_with_units_simulate_and_lockstep_bit_identical_to_those_without() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        let plain = b747(version, dir.path(), false);
        let units = b747(version, dir.path(), true);
        let d = |what: &str| dir.path().join(format!("{what}{version}"));
        let want = simulate(&plain, &d("plain"), &[]);
        let got = simulate(&units, &d("units"), &[]);
        let (worst, _) = compare_trajectories(&got, &want, 0.0);
        assert_eq!(worst, 0.0);
        let alias = r#"plant.mapping.states=["e_I", "angle_of_attack", "q"]"#;
        let by_alias = simulate(&units, &d("alias"), &[alias]);
        compare_trajectories(&by_alias, &want, 0.0);
        let out = d("lockstep");
        let fmu_set = format!("plant.fmu={}", units.display());
        let cfg = config("fmu_b747_mann.toml");
        let output = mannhil(&[
            "run",
            s(&cfg),
            "--out",
            s(&out),
            "--set",
            &fmu_set,
            "--set",
            "run.duration_s=3",
            "--set",
            "run.clock=lockstep",
        ]);
        assert!(output.status.success(), "{:?}", text(&output));
        let lockstep = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        compare_trajectories(&lockstep, &want, 0.0);
        let report = read_json(&out.join("report.json"));
        assert_eq!(report["complete"], true, "{report}");
        assert_eq!(report["steps"], 3000);
        eprintln!("FMI {version} with units: simulate, alias mapping and lockstep bit-identical");
    }
}

/// `mannhil fmu linearize` of the B747 config with `fmu` and `--set` items; returns stdout.
fn linearize(fmu: &Path, sets: &[&str]) -> String {
    let cfg = config("fmu_b747_mann.toml");
    let mut args = vec!["fmu", "linearize", s(fmu), "--config", s(&cfg)];
    args.extend(sets.iter().flat_map(|i| ["--set", *i]));
    let output = mannhil(&args);
    let (stdout, stderr) = text(&output);
    assert!(output.status.success(), "{args:?}: {stderr}");
    stdout
}

#[test]
fn linearize_through_an_alias_equals_linearize_through_the_variable_it_aliases() {
    let dir = tempfile::tempdir().unwrap();
    for version in [2, 3] {
        let units = b747(version, dir.path(), true);
        let direct = linearize(&units, &[]);
        let alias = linearize(
            &units,
            &[r#"plant.mapping.states=["e_I", "angle_of_attack", "q"]"#],
        );
        assert!(direct.contains("a = "), "{direct}");
        assert_eq!(alias, direct, "FMI {version}");
        let plain = linearize(&b747(version, dir.path(), false), &[]);
        let body = |t: &str| t.lines().skip(1).collect::<Vec<_>>().join("\n");
        assert_eq!(
            body(&direct),
            body(&plain),
            "FMI {version}: units change nothing"
        );
    }
}
