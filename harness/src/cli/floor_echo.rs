//! `mannhil floor-echo`: the far end of the network floor. On another host
//! (or network namespace) it answers the run-path pings of
//! `mannhil bench --floor-peer ENDPOINT` over Zenoh, so that the bench
//! table gains the network's own floor beside the loopback ones.

use std::process::ExitCode;

use clap::Args;

use super::CliError;
use crate::bench::floor::run_path::serve_floor_echo;
use crate::transport::zenoh::ZenohSettings;

/// Arguments of `mannhil floor-echo`.
#[derive(Debug, Args)]
pub struct FloorEchoArgs {
    /// The Zenoh endpoint to listen on, e.g. tcp/10.0.0.1:7450 (an address
    /// of this host; nothing listens on 0.0.0.0 unless you write it).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: String,
    /// Pin the echo to this core.
    #[arg(long)]
    pub core: Option<usize>,
    /// End after answering this many floor measurements [default: until Ctrl-C].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub rounds: Option<u64>,
}

/// Answers floor pings until Ctrl-C (or `--rounds`).
pub fn run(args: FloorEchoArgs) -> Result<ExitCode, CliError> {
    let settings = ZenohSettings {
        listen: vec![args.listen.clone()],
        ..ZenohSettings::default()
    };
    if let Err((key, value, why)) = settings.check() {
        return Err(CliError::input(anyhow::anyhow!("--{key} {value}: {why}")));
    }
    if let Some(core) = args.core {
        crate::realtime::pin_to_core(core)
            .map_err(|e| CliError::input(anyhow::anyhow!("--core {core}: {e}")))?;
    }
    let stop = crate::signals::stop_flag().map_err(CliError::harness)?;
    eprintln!(
        "mannhil floor-echo  listening on {} for `mannhil bench --floor-peer {}` (Ctrl-C ends)",
        args.listen, args.listen
    );
    let answered = serve_floor_echo(&args.listen, args.rounds, &stop)
        .map_err(|e| CliError::harness(anyhow::Error::new(e).context("the floor echo")))?;
    eprintln!("  answered {answered} floor measurements");
    Ok(ExitCode::SUCCESS)
}
