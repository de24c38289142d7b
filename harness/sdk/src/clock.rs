//! `CLOCK_MONOTONIC` reads, their measured cost, and the sleep-then-spin wait
//! used to hit a tick time without spinning for a whole period.

/// Current `CLOCK_MONOTONIC` time in nanoseconds (a vDSO call, no allocation).
#[inline]
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// The measured cost of one clock read ([`now_ns`]) or usage reading.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ClockCost {
    /// Median cost in nanoseconds.
    pub p50_ns: u64,
    /// 99th-percentile cost in nanoseconds.
    pub p99_ns: u64,
}

/// Measures the cost of a clock read from many back-to-back reads.
///
/// Each sample is the difference of two consecutive reads, so it includes one
/// full read; preemptions show up only in the tail.
pub fn calibrate_clock_cost() -> ClockCost {
    cost_of_reads(100_000, now_ns)
}

/// The cost of `read` (which returns `CLOCK_MONOTONIC` ns as it ends) from
/// `samples` back-to-back calls: each the difference of two consecutive ones.
pub fn cost_of_reads(samples: usize, mut read: impl FnMut() -> u64) -> ClockCost {
    let samples = samples.max(1);
    let mut deltas = Vec::with_capacity(samples);
    let mut prev = read();
    for _ in 0..samples {
        let t = read();
        deltas.push(t - prev);
        prev = t;
    }
    deltas.sort_unstable();
    ClockCost {
        p50_ns: deltas[samples / 2],
        p99_ns: deltas[samples * 99 / 100],
    }
}

/// When a wait ended, and the longest time inside it the process did not run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Wake {
    /// The wake-up time (`CLOCK_MONOTONIC` ns).
    pub at_ns: u64,
    /// The longest pause inside the wait, ns: the oversleep past the planned
    /// end of the sleep, or a gap between two iterations of the spin.
    pub max_gap_ns: u64,
}

/// How much slack before a deadline a loop needs to take a usage mark
/// ([`crate::usage::UsageProbe::mark`], one system call) without being late.
pub const MARK_SLACK_NS: u64 = 20_000;

/// A gap between two iterations of a spin longer than this is time the
/// thread may not have run: it is told to the probe as already seen.
pub const SPIN_GAP_FLOOR_NS: u64 = 2_000;

/// Sleeps with `clock_nanosleep(TIMER_ABSTIME)` until `deadline_ns - spin_margin_ns`,
/// then spins until `deadline_ns`.
///
/// The sleep absorbs most of the wait without burning the CPU (and without
/// tripping real-time throttling under `SCHED_FIFO`); the spin removes the
/// wake-up latency of the kernel timer. A deadline in the past returns at once.
pub fn sleep_until_then_spin(deadline_ns: u64, spin_margin_ns: u64) -> Wake {
    sleep_then_spin(deadline_ns, spin_margin_ns, None)
}

/// [`sleep_until_then_spin`] that also marks `probe` after the sleep when
/// at least [`MARK_SLACK_NS`] are left (else drops its mark), and tells it
/// the spin's gaps, so a step after the wait can be told apart lazily.
pub fn sleep_until_then_spin_marking(
    deadline_ns: u64,
    spin_margin_ns: u64,
    probe: &mut crate::usage::UsageProbe,
) -> Wake {
    sleep_then_spin(deadline_ns, spin_margin_ns, Some(probe))
}

fn sleep_then_spin(
    deadline_ns: u64,
    spin_margin_ns: u64,
    mut probe: Option<&mut crate::usage::UsageProbe>,
) -> Wake {
    let sleep_until = deadline_ns.saturating_sub(spin_margin_ns);
    let mut last = now_ns();
    let mut max_gap_ns = 0;
    if last < sleep_until {
        sleep_until_ns(sleep_until);
        last = now_ns();
        max_gap_ns = last.saturating_sub(sleep_until);
    }
    if let Some(p) = probe.as_deref_mut() {
        if deadline_ns.saturating_sub(last) >= MARK_SLACK_NS {
            p.mark();
            last = now_ns();
        } else {
            p.forget();
        }
    }
    loop {
        let t = now_ns();
        let gap = t - last;
        max_gap_ns = max_gap_ns.max(gap);
        if let Some(p) = probe.as_deref_mut().filter(|_| gap > SPIN_GAP_FLOOR_NS) {
            p.explained(gap);
        }
        last = t;
        if t >= deadline_ns {
            return Wake {
                at_ns: t,
                max_gap_ns,
            };
        }
        core::hint::spin_loop();
    }
}

/// `clock_nanosleep(TIMER_ABSTIME)` until `until_ns`.
fn sleep_until_ns(until_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (until_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (until_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
    // EINTR only ends the sleep early, which the spin after it makes up for.
    unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            core::ptr::null_mut(),
        )
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_is_monotonic_and_cheap() {
        let a = now_ns();
        let b = now_ns();
        assert!(b >= a);
        let cost = calibrate_clock_cost();
        assert!(cost.p50_ns <= cost.p99_ns);
    }

    #[test]
    fn sleep_then_spin_never_wakes_early() {
        for margin in [0, 50_000, 10_000_000] {
            let deadline = now_ns() + 2_000_000;
            let woke = sleep_until_then_spin(deadline, margin);
            assert!(woke.at_ns >= deadline);
            assert!(woke.max_gap_ns <= woke.at_ns - (deadline - 2_000_000));
        }
        let past = now_ns() - 1;
        assert!(sleep_until_then_spin(past, 0).at_ns >= past);
    }

    #[test]
    fn a_wait_with_slack_marks_the_probe_and_one_without_drops_the_mark() {
        // The host may oversleep us past the margin; only a wait whose
        // longest gap left the mark its slack must have marked.
        let margin = 10_000_000;
        let mut judged = 0;
        for _ in 0..10 {
            let mut probe = crate::usage::UsageProbe::new();
            let woke = sleep_until_then_spin_marking(now_ns() + 20_000_000, margin, &mut probe);
            if woke.max_gap_ns + MARK_SLACK_NS >= margin {
                continue;
            }
            judged += 1;
            assert!(probe.marked(), "slack was left: {woke:?}");
            let off = probe.read().expect("marked");
            assert_eq!(off.voluntary, 0, "the spin after the mark never blocks");
            sleep_until_then_spin_marking(now_ns(), 0, &mut probe);
            assert!(!probe.marked(), "no slack: the mark is dropped");
        }
        assert!(judged > 0, "ten waits all overslept by more than 10 ms");
    }
}
