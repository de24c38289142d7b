//! `cargo bench -p harness --bench recording_writer`: what the parent's
//! recording writer costs per record, printed (docs/files.md
//! `recording.mcap`). Takes `--records N` (default 100 000).

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let records = args
        .iter()
        .position(|a| a == "--records")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(100_000);
    let dir = tempfile::tempdir()?;
    let cost = harness::run::measure_writer_cost(dir.path(), records)?;
    println!("recording writer, {records} step records (n=3, m=1), ns per record:");
    println!(
        "{:<28} {:>8} {:>8} {:>10} {:>10}",
        "writer", "p50", "p99", "max", "cpu mean"
    );
    for (name, c) in [
        ("recording.mcap alone", cost.mcap),
        ("all files (RunFiles::take)", cost.run_files),
    ] {
        println!(
            "{name:<28} {:>8} {:>8} {:>10} {:>10.0}",
            c.p50_ns, c.p99_ns, c.max_ns, c.cpu_mean_ns
        );
    }
    Ok(())
}
