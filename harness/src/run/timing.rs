//! The run's timing, resolved once from `[run]` into integer nanoseconds and
//! handed to both loops and the handshake: no loop converts seconds itself.

use std::time::Duration;

use crate::config::{ClockMode, OnStall, RunSection, WaitMode};

/// A span of `CLOCK_MONOTONIC` time in whole nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, serde::Serialize)]
pub struct Nanos(pub u64);

impl Nanos {
    /// Zero.
    pub const ZERO: Nanos = Nanos(0);

    /// `seconds` rounded to whole nanoseconds; `None` when negative, not
    /// finite or past `u64::MAX` ns (~584 years).
    pub fn from_secs_f64(seconds: f64) -> Option<Nanos> {
        let ns = (seconds * 1e9).round();
        (ns.is_finite() && (0.0..=u64::MAX as f64).contains(&ns)).then_some(Nanos(ns as u64))
    }

    /// As a [`Duration`].
    pub fn duration(self) -> Duration {
        Duration::from_nanos(self.0)
    }

    /// In milliseconds, for messages.
    pub fn ms(self) -> f64 {
        self.0 as f64 / 1e6
    }
}

/// A `[run]` key whose value does not fit a timing in nanoseconds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("run.{key} = {value:?} does not fit a time in nanoseconds ({what})")]
pub struct TimingError {
    /// The `[run]` key.
    pub key: &'static str,
    /// Its value.
    pub value: f64,
    /// What the value gives.
    pub what: &'static str,
}

/// Everything both loops need to know about time, in nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunTiming {
    /// The control period `h`.
    pub period: Nanos,
    /// How long after its tick a control must be at the plant.
    pub deadline: Nanos,
    /// The controller's step-total budget (longer steps are overruns).
    pub budget: Nanos,
    /// How long before a tick a waiting process stops sleeping and spins.
    pub spin: Nanos,
    /// Whether the controller warms its step up in each wait's slack.
    pub warm_step: bool,
    /// A gap in a busy-poll loop at least this long is time the process did not run.
    pub stall: Nanos,
    /// Silence after which the peer counts as gone.
    pub peer_timeout: Nanos,
    /// How long each side waits for the other at start.
    pub startup_timeout: Nanos,
    /// The number of ticks in the run.
    pub steps: u64,
    /// The loop rate as configured, Hz (what the handshake compares).
    pub rate_hz: f64,
    /// Realtime or lockstep.
    pub clock: ClockMode,
    /// Poll or event.
    pub wait: WaitMode,
    /// What the plant does after a stall.
    pub on_stall: OnStall,
    /// Consecutive misses after which the plant aborts (0 = never).
    pub abort_after_misses: u64,
}

/// How long before a tick a SCHED_FIFO process starts to spin when
/// `run.spin_us` is absent: a SCHED_FIFO task that never sleeps is throttled.
const FIFO_SPIN: Nanos = Nanos(400_000);

impl RunTiming {
    /// Resolves `[run]`; every value that cannot be a time in ns is an error
    /// naming its key.
    pub fn resolve(run: &RunSection) -> Result<RunTiming, TimingError> {
        let ns = |key, value: f64, seconds: f64| {
            Nanos::from_secs_f64(seconds).ok_or(TimingError {
                key,
                value,
                what: "negative, not finite or too large",
            })
        };
        let period = ns("rate_hz", run.rate_hz, 1.0 / run.rate_hz)?;
        if period == Nanos::ZERO {
            return Err(TimingError {
                key: "rate_hz",
                value: run.rate_hz,
                what: "a period below 1 ns",
            });
        }
        let h = period.0 as f64 / 1e9;
        let spin = match (run.spin_us, run.realtime_priority) {
            (Some(us), _) => ns("spin_us", us, us * 1e-6)?,
            (None, true) => FIFO_SPIN,
            (None, false) => period,
        };
        let steps = (run.duration_s * run.rate_hz).round();
        if !(steps.is_finite() && (0.0..=u64::MAX as f64).contains(&steps)) {
            return Err(TimingError {
                key: "duration_s",
                value: run.duration_s,
                what: "a tick count past u64",
            });
        }
        Ok(RunTiming {
            period,
            deadline: ns(
                "deadline_periods",
                run.deadline_periods,
                run.deadline_periods * h,
            )?,
            budget: ns("budget_periods", run.budget_periods, run.budget_periods * h)?,
            spin,
            warm_step: run.warm_step,
            stall: ns("stall_us", run.stall_us, run.stall_us * 1e-6)?,
            peer_timeout: ns(
                "peer_timeout_ms",
                run.peer_timeout_ms,
                run.peer_timeout_ms * 1e-3,
            )?,
            startup_timeout: ns(
                "startup_timeout_s",
                run.startup_timeout_s,
                run.startup_timeout_s,
            )?,
            steps: steps as u64,
            rate_hz: run.rate_hz,
            clock: run.clock,
            wait: run.wait,
            on_stall: run.on_stall,
            abort_after_misses: run.abort_after_misses,
        })
    }

    /// Whether the plant wakes on absolute ticks.
    pub fn realtime(&self) -> bool {
        self.clock == ClockMode::Realtime
    }

    /// The scheduled time of `tick` after a first tick at `start`.
    pub fn tick_time(&self, start: Nanos, tick: u64) -> Nanos {
        Nanos(start.0 + tick * self.period.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_run_is_one_millisecond_ticks_for_fifty_seconds() {
        let t = RunTiming::resolve(&RunSection::default()).unwrap();
        assert_eq!(t.period, Nanos(1_000_000));
        assert_eq!(t.deadline, Nanos(1_000_000));
        assert_eq!(t.budget, Nanos(1_000_000));
        assert_eq!(t.spin, t.period, "spin through the whole period by default");
        assert_eq!(t.stall, Nanos(50_000));
        assert_eq!(t.peer_timeout, Nanos(200_000_000));
        assert_eq!(t.steps, 50_000);
    }

    #[test]
    fn values_past_the_nanosecond_range_name_their_key() {
        let run = RunSection {
            deadline_periods: 1e300,
            ..RunSection::default()
        };
        let e = RunTiming::resolve(&run).unwrap_err();
        assert_eq!(e.key, "deadline_periods");
        assert!(
            e.to_string().contains("run.deadline_periods = 1e300"),
            "{e}"
        );
        let run = RunSection {
            duration_s: 1e300,
            ..RunSection::default()
        };
        assert_eq!(RunTiming::resolve(&run).unwrap_err().key, "duration_s");
        let run = RunSection {
            realtime_priority: true,
            ..RunSection::default()
        };
        assert_eq!(RunTiming::resolve(&run).unwrap().spin, FIFO_SPIN);
    }
}
