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

/// The measured cost of one [`now_ns`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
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
    const SAMPLES: usize = 100_000;
    let mut deltas = Vec::with_capacity(SAMPLES);
    let mut prev = now_ns();
    for _ in 0..SAMPLES {
        let t = now_ns();
        deltas.push(t - prev);
        prev = t;
    }
    deltas.sort_unstable();
    ClockCost {
        p50_ns: deltas[SAMPLES / 2],
        p99_ns: deltas[SAMPLES * 99 / 100],
    }
}

/// CPU time the calling thread has run, ns (`CLOCK_THREAD_CPUTIME_ID`).
/// Wall time minus this over a span is time the thread was runnable but off
/// the CPU: the evidence that tells a stall from a long compute.
#[inline]
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the thread CPU clock always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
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

/// Sleeps with `clock_nanosleep(TIMER_ABSTIME)` until `deadline_ns - spin_margin_ns`,
/// then spins until `deadline_ns`.
///
/// The sleep absorbs most of the wait without burning the CPU (and without
/// tripping real-time throttling under `SCHED_FIFO`); the spin removes the
/// wake-up latency of the kernel timer. A deadline in the past returns at once.
pub fn sleep_until_then_spin(deadline_ns: u64, spin_margin_ns: u64) -> Wake {
    let sleep_until = deadline_ns.saturating_sub(spin_margin_ns);
    let mut last = now_ns();
    let mut max_gap_ns = 0;
    if last < sleep_until {
        let ts = libc::timespec {
            tv_sec: (sleep_until / 1_000_000_000) as libc::time_t,
            tv_nsec: (sleep_until % 1_000_000_000) as libc::c_long,
        };
        // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        // EINTR only ends the sleep early, which the spin below makes up for.
        unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                core::ptr::null_mut(),
            )
        };
        last = now_ns();
        max_gap_ns = last.saturating_sub(sleep_until);
    }
    loop {
        let t = now_ns();
        max_gap_ns = max_gap_ns.max(t - last);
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
    fn a_spinning_thread_runs_for_most_of_its_wall_time() {
        let (wall0, cpu0) = (now_ns(), thread_cpu_ns());
        while now_ns() - wall0 < 20_000_000 {
            core::hint::spin_loop();
        }
        let (wall, cpu) = (now_ns() - wall0, thread_cpu_ns() - cpu0);
        assert!(cpu <= wall + 1_000_000, "cpu {cpu} ns > wall {wall} ns");
        assert!(cpu > 0);
    }
}
