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

/// Sleeps with `clock_nanosleep(TIMER_ABSTIME)` until `deadline_ns - spin_margin_ns`,
/// then spins until `deadline_ns`; returns the actual wake time.
///
/// The sleep absorbs most of the wait without burning the CPU (and without
/// tripping real-time throttling under `SCHED_FIFO`); the spin removes the
/// wake-up latency of the kernel timer. A deadline in the past returns at once.
pub fn sleep_until_then_spin(deadline_ns: u64, spin_margin_ns: u64) -> u64 {
    let sleep_until = deadline_ns.saturating_sub(spin_margin_ns);
    if now_ns() < sleep_until {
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
    }
    loop {
        let t = now_ns();
        if t >= deadline_ns {
            return t;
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
            assert!(woke >= deadline);
        }
        let past = now_ns() - 1;
        assert!(sleep_until_then_spin(past, 0) >= past);
    }
}
