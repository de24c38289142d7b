//! The `mannhil` command line: argument parsing, exit codes, and one module
//! per subcommand.

mod bench;
mod check;
mod child;
mod closed_output;
mod conform;
mod exit;
mod floor_echo;
mod fmu;
mod input;
mod margin;
mod outdir;
mod paper;
mod plant_node;
mod plant_serve;
mod replay;
mod report;
mod run;
mod simulate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use exit::CliError;

/// mannhil: a hardware-in-the-loop harness for memory-augmented neural-network
/// (MANN) adaptive controllers.
///
/// It runs the MANN model-reference adaptive controller of Muthirayan &
/// Khargonekar and its plain-NN baselines against the paper's Boeing-747 plant,
/// offline (`simulate`, `paper`) or as two pinned processes over iceoryx2 shared
/// memory with every step timed.
///
/// Exit codes: 0 success (or the output's reader went away, as with `| head`),
/// 1 a run failed or a budget was exceeded, 2 bad input (the message names the
/// key or value), 3 the harness itself failed.
#[derive(Debug, Parser)]
#[command(name = "mannhil", version, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scenario's closed loop offline, in one process (no IPC).
    ///
    /// Writes trajectory.csv and metrics.json (docs/files.md) and prints a summary.
    #[command(
        after_help = "Examples:\n  mannhil simulate configs/ex1_mann_n4.toml\n  mannhil simulate configs/ex1_nn_n5.toml --set controller.seed=3 --out runs/nn5-seed3\n  mannhil simulate configs/ex2_mann_n5.toml --set run.rate_hz=500 --set run.duration_s=30"
    )]
    Simulate(simulate::SimulateArgs),
    /// Reproduce the paper's experiments over many seeds, beside the paper's numbers.
    ///
    /// Runs examples 1–4 for NN(N), the parameter-matched NN(N+1), MANN(N), both
    /// ablations and the w_regressor variant, prints the table, writes it as
    /// Markdown and JSON and draws α(t) around each abrupt change as SVG.
    #[command(
        after_help = "Examples:\n  mannhil paper\n  mannhil paper --seeds 40 --out runs/paper40"
    )]
    Paper(paper::PaperArgs),
    /// Run one scenario in real time: plant and controller as two processes
    /// pinned to their own cores, exchanging state and control through iceoryx2.
    ///
    /// Writes report.json (latency percentiles of every docs/timing.md row, deadline
    /// misses by cause, processes, host), latency.hlog (HdrHistogram log),
    /// trajectory.csv and metrics.json. Ctrl-C stops both processes and still
    /// writes everything gathered, marked incomplete.
    #[command(
        after_help = "Examples:\n  # 5 s at 1 kHz, busy-polling on cores 0 and 1\n  mannhil run configs/ex1_mann_n4.toml --set run.duration_s=5\n  # with SCHED_FIFO and mlockall\n  mannhil run configs/ex1_mann_n4.toml --set run.realtime_priority=true\n  # 10 kHz\n  mannhil run configs/ex1_mann_n4.toml --set run.rate_hz=10000\n  # sleep until 300 µs before each tick, then spin (frees the cores)\n  mannhil run configs/ex1_mann_n4.toml --set run.spin_us=300\n  # deterministic: the plant waits for each control (equals simulate)\n  mannhil run configs/ex1_mann_n4.toml --set run.clock=lockstep\n  # your own simulator on the plant SDK, started, pinned and logged by mannhil (docs/protocol.md)\n  mannhil run configs/msd_mann.toml --plant-cmd \"python examples/python/mass_spring_damper.py\"\n  # or started by hand with the run id it prints\n  mannhil run configs/ex1_mann_n4.toml --plant external"
    )]
    Run(run::RunArgs),
    /// Sweep rates, sizes, wait modes and controllers with real runs, beside
    /// the transport's floor measured in the same invocation.
    ///
    /// Prints one table (round trip, compute, MANN parts, misses by cause,
    /// steps/s, overhead over the floor), writes it as JSON and CSV and plots
    /// the round-trip percentiles. --scaling times the step in process over N
    /// and n_s instead and fits its growth. --save-baseline / --baseline
    /// compare with an earlier bench (exit 1 on a regression).
    #[command(
        after_help = "Examples:\n  mannhil bench --quick\n  mannhil bench --rates 1k,5k,10k --sizes 4:1,16:4,64:4 --duration 10\n  mannhil bench --scaling\n  mannhil bench --quick --save-baseline base.json\n  mannhil bench --quick --baseline base.json"
    )]
    Bench(Box<bench::BenchArgs>),
    /// Run scenarios in real time and hold each to the `[budget]` of its config.
    ///
    /// Writes JUnit XML (--junit) and a Markdown summary (--markdown, and
    /// $GITHUB_STEP_SUMMARY). Exit 0 within budget, 1 over budget, 2 bad
    /// input, 3 the harness failed.
    #[command(
        after_help = "Examples:\n  mannhil check configs/check_ex1_mann_1k.toml --junit check.xml --markdown check.md"
    )]
    Check(check::CheckArgs),
    /// Try a new plant against every clause of the wire protocol: handshake
    /// (offer, refusal), lockstep (a run, determinism over two runs, waiting
    /// for a slow control), END from the controller, late and missing
    /// controls in realtime, the controller vanishing in both clock modes, a
    /// NaN control. One line per clause; exit 0 when all pass, 1 otherwise.
    #[command(
        after_help = "Examples:\n  mannhil conform --plant-cmd target/release/examples/rust_plant\n  mannhil conform --plant-cmd \"$(scripts/python-plant-env.sh) examples/python/mass_spring_damper.py\""
    )]
    Conform(conform::ConformArgs),
    /// Write the self-contained HTML page of a run, simulate, bench or check
    /// directory (DIR/report.html), or compare runs side by side.
    ///
    /// run, simulate, bench and check write the page themselves at the end
    /// (unless --no-report); this redraws it, e.g. for an older directory.
    /// A run whose parent was killed before writing report.json gets one
    /// rebuilt from the ticks.csv and misses.csv it streamed, marked
    /// incomplete (endings, probes and transport counts are lost).
    #[command(
        after_help = "Examples:\n  mannhil report runs/run-ex1_mann_n4\n  mannhil report runs/bench\n  # MANN against NN, side by side\n  mannhil report runs/run-ex1_mann_n4 runs/run-ex1_nn_n5 --out mann-vs-nn.html"
    )]
    Report(report::ReportArgs),
    /// Inspect an FMU, or linearize it for the nominal model of `plant.model = "fmu"`.
    #[command(
        after_help = "Examples:\n  mannhil fmu inspect model.fmu\n  mannhil fmu linearize model.fmu --config configs/fmu_b747_mann.toml"
    )]
    Fmu(fmu::FmuArgs),
    /// Run a config's built-in plant on this host for a controller on
    /// another one, over Zenoh (run.transport = "zenoh").
    ///
    /// The controller side is `mannhil run CONFIG --plant remote --run-id HEX`
    /// with `[run.zenoh]` endpoints that meet this node's. Writes plant.json.
    /// With --serve it runs one plant after another for `mannhil bench
    /// --plant-peer ENDPOINT`, each run asking for its id, rate, length and
    /// wait.
    #[command(
        after_help = "Examples:\n  # host A (10.0.0.1): the plant, listening\n  mannhil plant-node configs/ex1_mann_n4.toml --set run.transport=zenoh --run-id 2a --listen tcp/10.0.0.1:7447\n  # host B: the controller, connecting\n  mannhil run configs/ex1_mann_n4.toml --set run.transport=zenoh --set 'run.zenoh.connect=[\"tcp/10.0.0.1:7447\"]' --plant remote --run-id 2a\n  # host A, serving a bench on host B\n  mannhil plant-node configs/ex1_mann_n4.toml --set run.transport=zenoh --serve --listen tcp/10.0.0.1:7447\n  mannhil bench --rates 1k,5k --plant-peer tcp/10.0.0.1:7447"
    )]
    PlantNode(plant_node::PlantNodeArgs),
    /// Answer the network-floor pings of `mannhil bench --floor-peer` from
    /// another host, over Zenoh.
    ///
    /// Start it on the plant's host; the bench on the controller's host then
    /// adds the floor row `zenoh_peer`: the runs' own path across the network
    /// with nothing computed.
    #[command(
        after_help = "Examples:\n  # host A (10.0.0.1)\n  mannhil floor-echo --listen tcp/10.0.0.1:7450 --core 0\n  # host B\n  mannhil bench --rates 1k --zenoh --floor-peer tcp/10.0.0.1:7450"
    )]
    FloorEcho(floor_echo::FloorEchoArgs),
    /// Find the controller's timing margins: how much delay, jitter and how
    /// many missed deadlines the closed loop survives.
    ///
    /// Injects each fault into the offline loop (deterministic, equal to
    /// lockstep) and searches its size for the largest that keeps the loop
    /// stable, judged by the tracking error's envelope, and the largest that
    /// keeps the peak deviation within --peak-pct of the fault-free run. Misses
    /// are swept under each strategy: hold the last control, send it without
    /// the adaptive term, or also skip the late step's updates (docs/margin.md).
    #[command(
        after_help = "Examples:\n  # the MANN and the plain NN side by side\n  mannhil margin configs/ex1_mann_n4.toml configs/ex1_nn_n4.toml\n  # only delays, at 100 Hz\n  mannhil margin configs/ex1_mann_n4.toml --faults delay --set run.rate_hz=100\n  # bursts every 50 ticks, a tighter peak bound\n  mannhil margin configs/ex1_mann_n4.toml --faults bursts --burst-every 50 --peak-pct 5"
    )]
    Margin(margin::MarginArgs),
    /// Re-run a recorded real-time run exactly, then with every control on
    /// time, and say what the run's timing cost the control.
    ///
    /// Feeds the offline loop what each side got at each tick of the run
    /// (which states the controller stepped, which controls the plant took
    /// or held, from ticks.csv and plant.json). Its trajectory must equal the
    /// run's trajectory.csv byte for byte (exit 1 if not). Then the same run
    /// with every control on time ("ideal") and, with --stretch K, with each
    /// run of held ticks K times as long: peak deviation, settling time and
    /// ∫|y − s| per change window, against the ideal run (docs/replay.md).
    /// A run that cannot be replayed (not recorded, records lost, an
    /// external plant, older than replay) is refused with the reason (exit 2).
    #[command(
        after_help = "Examples:\n  mannhil run configs/ex1_mann_n4.toml --set run.duration_s=20\n  mannhil replay runs/run-ex1_mann_n4\n  # and if every miss streak lasted 10 times as long\n  mannhil replay runs/run-ex1_mann_n4 --stretch 10,100"
    )]
    Replay(replay::ReplayArgs),
    /// The plant process of a run (started by `mannhil run`).
    #[command(hide = true)]
    Plant(child::ChildArgs),
    /// The controller process of a run (started by `mannhil run`).
    #[command(hide = true)]
    Controller(child::ChildArgs),
}

/// Parses the arguments, runs the subcommand and maps its outcome to an exit
/// code; a closed stdout or stderr ends it with 0 ([`closed_output`]).
pub fn main() -> ExitCode {
    closed_output::install();
    let cli = Cli::parse();
    let outcome = std::panic::catch_unwind(|| match dispatch(cli.command) {
        Ok(code) => code,
        Err(error) => error.report(),
    });
    match outcome {
        Ok(code) => code,
        Err(_) if closed_output::closed() => ExitCode::SUCCESS,
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

fn dispatch(command: Command) -> Result<ExitCode, CliError> {
    match command {
        Command::Simulate(args) => simulate::run(args),
        Command::Paper(args) => paper::run(args),
        Command::Margin(args) => margin::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Run(args) => run::run(args),
        Command::Bench(args) => bench::run(*args),
        Command::Check(args) => check::run(args),
        Command::Conform(args) => conform::run(args),
        Command::Report(args) => report::run(args),
        Command::Fmu(args) => fmu::run(args),
        Command::PlantNode(args) => plant_node::run(args),
        Command::FloorEcho(args) => floor_echo::run(args),
        Command::Plant(args) => child::plant(args),
        Command::Controller(args) => child::controller(args),
    }
}
