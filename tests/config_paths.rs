//! The path keys of a config resolve against the config file's directory in
//! `run` and `check` as in `simulate`, from any working directory, and reach
//! the processes and the run's `config.toml` absolute (configs/README.md).
//!
//! The runs start the real-time processes: serialised across test binaries
//! (`file_serial(rt)`), short and bounded in time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use mannhil_e2e::fmu::build;
use mannhil_e2e::{config, fixture, mannhil, read_json, text, wait_bounded};
use serial_test::file_serial;

const LIMIT: Duration = Duration::from_secs(120);

/// The config's own directory, its data beside it, and a working directory
/// in which the config's relative paths name nothing.
struct Layout {
    _dir: tempfile::TempDir,
    data: PathBuf,
    cwd: PathBuf,
}

/// `configs/fmu_b747_mann.toml` as `cfg/fmu.toml`, with `plant.fmu`, `command.file`
/// and `controller.init_weights` relative to it (`../data/…`).
fn layout() -> Layout {
    let dir = tempfile::tempdir().unwrap();
    let [cfg, data, cwd] = ["cfg", "data", "elsewhere/deeper"].map(|d| dir.path().join(d));
    for d in [&cfg, &data, &cwd] {
        std::fs::create_dir_all(d).unwrap();
    }
    build("b747", 3, &data.join("b747.fmu"), &[]);
    std::fs::copy(
        fixture("oracle/ex1_mann_N4_init.json"),
        data.join("weights.json"),
    )
    .unwrap();
    std::fs::write(data.join("command.csv"), "t_s,amplitude_deg\n0,0\n0.2,3\n").unwrap();
    let text = std::fs::read_to_string(config("fmu_b747_mann.toml")).unwrap();
    let mut table: toml::Table = text.parse().unwrap();
    let mut set = |section: &str, key: &str, value: &str| {
        let section = table[section].as_table_mut().unwrap();
        section.insert(key.into(), toml::Value::String(value.into()));
    };
    set("plant", "fmu", "../data/b747.fmu");
    set("command", "kind", "csv");
    set("command", "file", "../data/command.csv");
    set("controller", "init_weights", "../data/weights.json");
    std::fs::write(cfg.join("fmu.toml"), toml::to_string(&table).unwrap()).unwrap();
    Layout {
        _dir: dir,
        data,
        cwd,
    }
}

/// Runs `mannhil ARGS` in `cwd`, bounded.
fn mannhil_in(cwd: &Path, args: &[&str]) -> Output {
    let child = Command::new(mannhil())
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mannhil starts");
    wait_bounded(child, LIMIT)
}

/// The `config.toml` a run wrote holds each path key absolute, naming the data files.
fn assert_absolute_paths(written: &Path, data: &Path) {
    let text = std::fs::read_to_string(written).unwrap();
    let table: toml::Table = text.parse().unwrap();
    for (section, key, file) in [
        ("plant", "fmu", "b747.fmu"),
        ("command", "file", "command.csv"),
        ("controller", "init_weights", "weights.json"),
    ] {
        let value = table[section][key].as_str().unwrap();
        let path = Path::new(value);
        assert!(path.is_absolute(), "{section}.{key} = {value:?} in {text}");
        let same = std::fs::canonicalize(path).unwrap();
        assert_eq!(same, std::fs::canonicalize(data.join(file)).unwrap());
    }
}

#[test]
#[file_serial(rt)]
fn run_and_check_find_relative_paths_from_another_working_directory() {
    let l = layout();
    let cfg = "../../cfg/fmu.toml";
    assert!(l.cwd.join(cfg).is_file() && !l.cwd.join("../data").exists());
    let short = ["--set", "run.duration_s=1"];
    let out = l.cwd.join("run");
    let out_s = out.to_str().unwrap();
    let output = mannhil_in(&l.cwd, &["run", cfg, "--out", out_s, short[0], short[1]]);
    assert!(output.status.success(), "run: {:?}", text(&output));
    assert_eq!(read_json(&out.join("report.json"))["complete"], true);
    assert_absolute_paths(&out.join("config.toml"), &l.data);

    let checked = l.cwd.join("check");
    let lenient = ["--set", "budget.max_unexplained_rate=1"];
    let args = [
        "check",
        cfg,
        "--out",
        checked.to_str().unwrap(),
        short[0],
        short[1],
        lenient[0],
        lenient[1],
    ];
    let output = mannhil_in(&l.cwd, &args);
    assert!(output.status.success(), "check: {:?}", text(&output));
    assert_absolute_paths(&checked.join("fmu/config.toml"), &l.data);
}
