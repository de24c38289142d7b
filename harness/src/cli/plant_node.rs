//! `mannhil plant-node`: the built-in plant of a config on this host, for a
//! controller on another one (`mannhil run … --plant remote --run-id …`),
//! over Zenoh with this host's own endpoints; with `--serve`, one run after
//! another as a bench on the other host asks for them ([`super::plant_serve`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::CliError;
use super::outdir::OutDir;
use crate::config::{ScenarioConfig, TransportKind};
use crate::output::write_json;
use crate::run::run_plant;
use crate::transport::{RunId, Transport};

/// Arguments of `mannhil plant-node`.
#[derive(Debug, Args)]
pub struct PlantNodeArgs {
    /// The scenario config (the same one the controller runs).
    pub config: PathBuf,
    /// Override a config key, e.g. --set run.plant_core=1 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// The run id (hex) the controller was started with (`mannhil run --run-id`).
    #[arg(long, value_name = "HEX", required_unless_present = "serve")]
    pub run_id: Option<RunId>,
    /// Serve run after run for `mannhil bench --plant-peer` on the other
    /// host: each asks for its run id, rate, length and wait (nothing else
    /// of this config), then runs; until Ctrl-C or --runs.
    #[arg(long, conflicts_with = "run_id")]
    pub serve: bool,
    /// With --serve: end after this many runs.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: Option<u64>,
    /// Listen on this Zenoh endpoint for the controller, e.g. tcp/10.0.0.1:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Connect to the controller's Zenoh endpoint, e.g. tcp/10.0.0.2:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Where plant.json goes [default: `runs/plant-node-<run id>`; with
    /// --serve, `<run id>/plant.json` under `runs/plant-node-serve`].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs the plant until the controller ends the run.
pub fn run(args: PlantNodeArgs) -> Result<ExitCode, CliError> {
    // A bool flag is always "present" to clap's `requires`: check by hand.
    if let (Some(runs), false) = (args.runs, args.serve) {
        return Err(CliError::input(anyhow::anyhow!(
            "--runs {runs} needs --serve (a node for one run ends with it)"
        )));
    }
    // The iceoryx2 notice that no config file was found says nothing here.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let config = ScenarioConfig::load(&args.config, &args.overrides).map_err(CliError::input)?;
    let transport = node_transport(&config, &args).map_err(CliError::input)?;
    let Some(run_id) = args.run_id else {
        return super::plant_serve::serve(&args, transport);
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("plant-node-{run_id}")));
    let claimed = OutDir::claim(&out)?;
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    eprintln!(
        "mannhil plant-node  run {} over {} on core {}",
        run_id,
        transport.name(),
        config.run.plant_core
    );
    let result = run_plant(&config, run_id, transport, stop);
    let path = claimed.path().join("plant.json");
    write_json(&path, &result).map_err(CliError::harness)?;
    eprintln!(
        "  {} after {} ticks; wrote {}",
        <&str>::from(result.ending),
        result.ticks,
        path.display()
    );
    Ok(ExitCode::from(result.ending.verdict().code()))
}

/// The node's transport: the config's, with `--listen` / `--connect` as its
/// own endpoints (over Zenoh, one of them is needed).
fn node_transport(config: &ScenarioConfig, args: &PlantNodeArgs) -> anyhow::Result<Transport> {
    match config.run.transport {
        TransportKind::Iceoryx2 => {
            if !(args.listen.is_empty() && args.connect.is_empty()) {
                anyhow::bail!(
                    "--listen / --connect need run.transport = \"zenoh\" (the config says \"iceoryx2\", one host only)"
                );
            }
            Ok(Transport::Iceoryx2)
        }
        TransportKind::Zenoh => {
            if args.listen.is_empty() && args.connect.is_empty() {
                anyhow::bail!(
                    "run.transport = \"zenoh\": give the node --listen ENDPOINT or --connect ENDPOINT"
                );
            }
            let mut settings = config.run.zenoh.clone();
            settings.listen = args.listen.clone();
            settings.connect = args.connect.clone();
            Ok(Transport::Zenoh(settings))
        }
    }
}
