//! What the controller loop leaves behind: what `controller.json` holds and
//! the files it writes into the run directory.

use std::path::Path;
use std::time::Duration;

use anyhow::Context;

use super::ControllerLoop;
use crate::output::write_json;
use crate::run::ProbeCost;
use crate::run::error::LoopError;
use crate::run::recording::stream::TickStream;
use crate::run::results::{ControllerResult, Ending, ProcessInfo};

impl ControllerLoop {
    /// What `controller.json` holds after the loop ended with `outcome`,
    /// with its probes' cost measured now.
    pub(super) fn finish(&mut self, outcome: Result<Ending, LoopError>) -> ControllerResult {
        let probe = &self.receiver.probe;
        let probes = ProbeCost::measure(probe.marks(), probe.reads());
        let clock = probes.clock_read;
        let (ending, error) = match outcome {
            Ok(ending) => (ending, None),
            Err(e) => (e.ending(), Some(e.to_string())),
        };
        ControllerResult {
            process: ProcessInfo::current(0, &Default::default()),
            ending,
            steps: self.steps,
            loop_ns: self.last_ns.saturating_sub(self.first_ns),
            deadline: self.accounts.summary(self.overruns),
            latency_ns: self.recorder.latency.flushed().summaries(),
            state_seq: self.receiver.seq_counts(),
            max_gap_ns: self.receiver.max_gap_ns,
            stalls: self.receiver.stalls,
            clock_read_ns: (clock.p50_ns, clock.p99_ns),
            probes,
            records_sent: self.stream.as_ref().map(TickStream::sent),
            plant_offer: Some(self.offer.clone()),
            controls_lost_at_plant: Some(self.controls_lost),
            clock_offset: self.accounts.offset.summary(),
            transport: Some(self.transport),
            error,
        }
    }

    /// Writes `metrics.json`, `latency.hlog` and (when recorded)
    /// `signals.csv` into `out`.
    pub(super) fn write_files(&mut self, out: &Path) -> anyhow::Result<()> {
        write_json(&out.join("metrics.json"), &self.recorder.metrics.finish())?;
        let mut log =
            std::fs::File::create(out.join("latency.hlog")).context("creating latency.hlog")?;
        let elapsed = Duration::from_nanos(self.last_ns.saturating_sub(self.first_ns));
        self.recorder
            .latency
            .flushed()
            .write_interval_log(&mut log, elapsed)?;
        let create = |name: &str| {
            std::fs::File::create(out.join(name))
                .map(std::io::BufWriter::new)
                .with_context(|| format!("creating {name}"))
        };
        if let Some(rec) = &self.signals {
            rec.write_csv(create("signals.csv")?)?;
        }
        Ok(())
    }
}
