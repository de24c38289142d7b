//! The thread's own scheduler accounting, read off the critical path.
//!
//! `getrusage(RUSAGE_THREAD)` gives the calling thread's CPU time and its
//! voluntary and involuntary context switches in one system call; under this
//! project's hypervisor any system call costs 0.6–2.5 µs, far more than the
//! step it would time. So a loop takes a [`UsageProbe::mark`] in the slack
//! before a tick, and reads again only when a stretch of its own work passed
//! the stall threshold: what is off the CPU in between, and why, is then
//! known without a system call between the receipt of a message and the
//! publication of its answer.

/// One reading of the calling thread's usage, with the wall time it was taken.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ThreadUsage {
    /// `CLOCK_MONOTONIC` when it was read, ns.
    pub wall_ns: u64,
    /// CPU time the thread has run (user + system), ns (µs resolution).
    pub cpu_ns: u64,
    /// Times the thread gave up its CPU by itself (blocked, slept, yielded).
    pub voluntary: u64,
    /// Times the kernel took its CPU for another task.
    pub involuntary: u64,
}

impl ThreadUsage {
    /// Reads the calling thread's usage now (a system call).
    pub fn now() -> ThreadUsage {
        // SAFETY: an all-zero rusage is a valid value to be overwritten.
        let mut r: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: `r` is a valid, writable rusage; RUSAGE_THREAD exists on Linux ≥ 2.6.26.
        unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut r) };
        let us = |t: libc::timeval| t.tv_sec as u64 * 1_000_000 + t.tv_usec as u64;
        ThreadUsage {
            wall_ns: crate::clock::now_ns(),
            cpu_ns: (us(r.ru_utime) + us(r.ru_stime)) * 1_000,
            voluntary: r.ru_nvcsw as u64,
            involuntary: r.ru_nivcsw as u64,
        }
    }
}

/// Why a thread was off its CPU for a stretch of wall time.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    enum_map::Enum,
    strum::VariantArray,
    strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum PauseKind {
    /// No context switch: the hypervisor took the vCPU (steal time).
    Hypervisor,
    /// An involuntary context switch: another task of this machine ran
    /// (perhaps mannhil's own parent).
    Preempted,
    /// A voluntary context switch: the thread blocked or was stopped
    /// (`SIGSTOP`). Inside a plant's own step (I/O, a sleep, a lock) that is
    /// the plant's time, never a stall; in a busy-poll loop, a stop.
    Blocked,
    /// Seen but not told apart: no usage mark was held (an oversleep, a
    /// stretch without slack before it), or a plant that does not tell.
    #[default]
    Untold,
}

impl PauseKind {
    /// Every kind, in report order.
    pub const ALL: &'static [PauseKind] = <PauseKind as strum::VariantArray>::VARIANTS;

    /// The snake_case name used in reports (the same as its serde name).
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// One count per pause kind, serialised as a map keyed by kind name.
pub type PerPause<T> = enum_map::EnumMap<PauseKind, T>;

/// A stretch of wall time a thread did not run, and why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Pause {
    /// Its length, ns.
    pub ns: u64,
    /// Why the thread did not run.
    pub kind: PauseKind,
}

impl Pause {
    /// A pause of `ns` whose kind was not told.
    pub const fn untold(ns: u64) -> Pause {
        Pause {
            ns,
            kind: PauseKind::Untold,
        }
    }

    /// The longer of two pauses, with its kind (the first on a tie).
    #[inline]
    pub fn longer(self, other: Pause) -> Pause {
        if other.ns > self.ns { other } else { self }
    }
}

/// What happened between two readings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OffCpu {
    /// Wall time off the CPU that no earlier observation explained, ns.
    pub ns: u64,
    /// Voluntary context switches in between.
    pub voluntary: u64,
    /// Involuntary context switches in between.
    pub involuntary: u64,
}

impl OffCpu {
    /// Why the thread was off the CPU: a voluntary switch makes it the
    /// thread's own blocking; else an involuntary one another task's; else
    /// the hypervisor's.
    pub fn kind(&self) -> PauseKind {
        if self.voluntary > 0 {
            PauseKind::Blocked
        } else if self.involuntary > 0 {
            PauseKind::Preempted
        } else {
            PauseKind::Hypervisor
        }
    }

    /// The off-CPU time as a pause, with its kind.
    pub fn pause(&self) -> Pause {
        Pause {
            ns: self.ns,
            kind: self.kind(),
        }
    }

    /// The off-CPU time that counts as a pause of the process: none when it
    /// blocked by itself.
    pub fn pause_ns(&self) -> u64 {
        if self.kind() == PauseKind::Blocked {
            0
        } else {
            self.ns
        }
    }
}

/// A mark taken in a loop's slack, and the readings against it.
#[derive(Debug, Clone, Copy, Default)]
pub struct UsageProbe {
    mark: Option<ThreadUsage>,
    explained_ns: u64,
    marks: u64,
    reads: u64,
}

impl UsageProbe {
    /// A probe without a mark.
    pub fn new() -> UsageProbe {
        UsageProbe::default()
    }

    /// Reads the usage now as the mark later readings are compared with.
    pub fn mark(&mut self) {
        self.mark = Some(ThreadUsage::now());
        self.explained_ns = 0;
        self.marks += 1;
    }

    /// Drops the mark: what follows cannot be told until the next mark.
    pub fn forget(&mut self) {
        self.mark = None;
    }

    /// Whether a mark is held.
    pub fn marked(&self) -> bool {
        self.mark.is_some()
    }

    /// Notes `ns` of wall time since the mark that the loop already saw it
    /// did not run (a gap between two polls), so it is not counted twice.
    #[inline]
    pub fn explained(&mut self, ns: u64) {
        self.explained_ns += ns;
    }

    /// The off-CPU time since the mark that nothing explained yet, and the
    /// switches; the reading becomes the new mark. `None` without a mark.
    pub fn read(&mut self) -> Option<OffCpu> {
        let mark = self.mark?;
        let now = ThreadUsage::now();
        self.reads += 1;
        let wall = now.wall_ns.saturating_sub(mark.wall_ns);
        let cpu = now.cpu_ns.saturating_sub(mark.cpu_ns);
        let off = OffCpu {
            ns: wall.saturating_sub(cpu).saturating_sub(self.explained_ns),
            voluntary: now.voluntary - mark.voluntary,
            involuntary: now.involuntary - mark.involuntary,
        };
        self.mark = Some(now);
        self.explained_ns = 0;
        Some(off)
    }

    /// Marks taken so far: each one system call, in a wait's slack.
    pub fn marks(&self) -> u64 {
        self.marks
    }

    /// Reads against a mark so far: each one system call, after slow work.
    pub fn reads(&self) -> u64 {
        self.reads
    }
}

/// Measures the cost of one [`ThreadUsage::now`] (p50, p99, ns) from many
/// back-to-back readings, as [`crate::clock::calibrate_clock_cost`] does.
pub fn calibrate_usage_cost() -> crate::clock::ClockCost {
    crate::clock::cost_of_reads(2_000, || ThreadUsage::now().wall_ns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::now_ns;

    fn spin_for(ns: u64) {
        let start = now_ns();
        while now_ns() - start < ns {
            core::hint::spin_loop();
        }
    }

    #[test]
    fn a_sleep_is_the_threads_own_blocking_never_a_pause() {
        let mut p = UsageProbe::new();
        assert!(p.read().is_none(), "no mark, nothing to tell");
        p.mark();
        std::thread::sleep(std::time::Duration::from_millis(20));
        let off = p.read().expect("marked");
        assert!(off.ns >= 15_000_000, "20 ms asleep is off the CPU: {off:?}");
        assert_eq!(off.kind(), PauseKind::Blocked);
        assert_eq!(off.pause_ns(), 0);
    }

    #[test]
    fn spinning_is_on_the_cpu_and_explained_time_is_not_counted_twice() {
        let mut p = UsageProbe::new();
        p.mark();
        spin_for(20_000_000);
        p.explained(1_000_000_000);
        let off = p.read().expect("marked");
        assert_eq!(off.ns, 0, "explained time is taken off: {off:?}");
        assert_eq!(off.voluntary, 0, "a spin never blocks");
        assert_eq!((p.marks(), p.reads()), (1, 1));
    }
}
