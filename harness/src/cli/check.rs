//! `mannhil check`: run scenarios in real time and hold each to its `[budget]`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::input::{Use, check_scenario, writable_file};
use super::outdir::{OutDir, protect_inputs};
use crate::config::HostLimits;
use crate::run::OUTPUTS;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::CliError;
use crate::check::Margins;
use crate::check::{
    BudgetVerdict, ScenarioOutcome, consequence_gates, evaluate, markdown_summary, write_junit,
};
use crate::config::ScenarioConfig;
use crate::output::{controller_label, describe_scenario};
use crate::run::{PlantChoice, RunRequest, run_in_dir};

/// The override every checked scenario gets: checks are real-time runs.
const REALTIME: &str = "run.clock=realtime";

/// Arguments of `mannhil check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario configs, each with an optional `[budget]` section (see configs/README.md).
    #[arg(required = true)]
    pub configs: Vec<PathBuf>,
    /// Override a config key in every scenario, e.g. --set run.duration_s=5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Write the verdicts as JUnit XML (one test case per scenario).
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write a Markdown summary (also appended to $GITHUB_STEP_SUMMARY when set).
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Directory holding one run directory per scenario.
    #[arg(long, default_value = "runs/check")]
    pub out: PathBuf,
    /// Do not write report.html.
    #[arg(long)]
    pub no_report: bool,
    /// Run every scenario against this external plant command (as
    /// `mannhil run --plant-cmd`; the same as plant.cmd).
    #[arg(long, value_name = "CMD")]
    pub plant_cmd: Option<String>,
    /// Hold each run's weakly-hard profile to the margins `mannhil margin`
    /// found for its controller (its margin.json; docs/margin.md).
    #[arg(long, value_name = "FILE")]
    pub margins: Option<PathBuf>,
}

/// A scenario ready to run.
struct Planned {
    name: String,
    path: PathBuf,
    config: ScenarioConfig,
}

fn plan(
    args: &CheckArgs,
    overrides: &[String],
    host: &HostLimits,
) -> Result<Vec<Planned>, CliError> {
    let mut planned: Vec<Planned> = Vec::new();
    for path in &args.configs {
        let config = ScenarioConfig::load(path, overrides)
            .with_context(|| format!("in {}", path.display()))
            .map_err(CliError::input)?;
        let external = PlantChoice::of(&config) != PlantChoice::Builtin;
        if external && config.plant.cmd.is_none() {
            return Err(CliError::input(anyhow::anyhow!(
                "in {}: plant.model = \"external\" without plant.cmd: mannhil check starts its plants itself; give the command with --plant-cmd or plant.cmd",
                path.display()
            )));
        }
        check_scenario(&config, Use::Realtime { external }, host)
            .with_context(|| format!("in {}", path.display()))
            .map_err(CliError::input)?;
        let stem = path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
        let name = if planned.iter().any(|p| p.name == stem) {
            format!("{stem}-{}", planned.len() + 1)
        } else {
            stem
        };
        planned.push(Planned {
            name,
            path: path.clone(),
            config,
        });
    }
    Ok(planned)
}

fn check_one(
    p: &Planned,
    margins: Option<&Margins>,
    out: &Path,
    stop: &Arc<AtomicBool>,
) -> ScenarioOutcome {
    let dir = out.join(&p.name);
    let started = Instant::now();
    match run_in_dir(&RunRequest {
        config: &p.config,
        out: &dir,
        plant: PlantChoice::of(&p.config),
        stop: stop.clone(),
        run_id: None,
    }) {
        Ok(report) => {
            let mut gates = evaluate(&p.config.budget, &report);
            gates.extend(consequence_gates(&p.config.budget, &dir));
            if let Some(m) = margins {
                gates.extend(m.gates(&controller_label(&p.config), &report));
            }
            ScenarioOutcome::judge(
                p.name.clone(),
                p.path.clone(),
                dir,
                started.elapsed(),
                report,
                gates,
            )
        }
        Err(e) => ScenarioOutcome {
            name: p.name.clone(),
            config: p.path.clone(),
            out: dir,
            time: started.elapsed(),
            report: None,
            gates: Vec::new(),
            verdict: BudgetVerdict::HarnessFailed(format!("{e:#}")),
        },
    }
}

fn write_outputs(args: &CheckArgs, outcomes: &[ScenarioOutcome]) -> Result<(), CliError> {
    if let Some(path) = &args.junit {
        create_parent(path)?;
        write_junit(outcomes, path).map_err(CliError::harness)?;
    }
    let md = markdown_summary(outcomes);
    if let Some(path) = &args.markdown {
        create_parent(path)?;
        std::fs::write(path, &md)
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(CliError::harness)?;
    }
    if let Some(summary) = std::env::var_os("GITHUB_STEP_SUMMARY") {
        use std::io::Write;
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&summary)
            .and_then(|mut f| f.write_all(md.as_bytes()))
            .with_context(|| format!("cannot append to $GITHUB_STEP_SUMMARY ({summary:?})"))
            .map_err(CliError::harness)?;
    }
    Ok(())
}

fn create_parent(path: &Path) -> Result<(), CliError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create {}", dir.display()))
            .map_err(CliError::harness),
        _ => Ok(()),
    }
}

/// Runs the subcommand: 0 within budget, 1 over budget, 2 bad input, 3 harness failure.
pub fn run(args: CheckArgs) -> Result<ExitCode, CliError> {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let mut overrides =
        super::run::plant_overrides(&args.overrides, None, args.plant_cmd.as_deref());
    overrides.push(REALTIME.into());
    let planned = plan(&args, &overrides, &HostLimits::read())?;
    let margins = match &args.margins {
        Some(path) => Some(Margins::load(path).map_err(CliError::input)?),
        None => None,
    };
    for (flag, path) in [("--junit", &args.junit), ("--markdown", &args.markdown)] {
        if let Some(path) = path {
            writable_file(flag, path)?;
        }
    }
    let claimed = OutDir::claim(&args.out)?;
    for p in &planned {
        protect_inputs(&claimed.path().join(&p.name), &[&p.path], &OUTPUTS)?;
    }
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    let mut outcomes = Vec::new();
    for p in &planned {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        println!("mannhil check  {} ({})", p.name, p.path.display());
        println!("{}", describe_scenario(&p.config));
        let outcome = check_one(p, margins.as_ref(), &args.out, &stop);
        print!("{}", outcome.summary());
        outcomes.push(outcome);
    }
    write_outputs(&args, &outcomes)?;
    let harness = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, BudgetVerdict::HarnessFailed(_)))
        .count();
    let over = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, BudgetVerdict::OverBudget(_)))
        .count();
    let ended = outcomes
        .iter()
        .filter(|o| matches!(o.verdict, BudgetVerdict::RunFailed(_)))
        .count();
    println!(
        "{} of {} scenarios within budget, {over} over budget, {ended} ended before a budget \
         could be judged, {harness} harness failures",
        outcomes.len() - over - ended - harness,
        planned.len()
    );
    crate::html::finish_check(&args.out, &outcomes, args.no_report);
    if stop.load(Ordering::Relaxed) {
        Err(CliError::failed(anyhow::anyhow!(
            "{}: {} of {} scenarios judged, no budget for the rest",
            crate::signals::interrupted(),
            outcomes.len() - ended,
            planned.len()
        )))
    } else if harness > 0 {
        Err(CliError::harness(anyhow::anyhow!(
            "{harness} scenario(s) could not be run to the end"
        )))
    } else if over + ended > 0 {
        Err(CliError::failed(anyhow::anyhow!(
            "{over} scenario(s) exceeded their budget, {ended} ended early"
        )))
    } else {
        Ok(ExitCode::SUCCESS)
    }
}
