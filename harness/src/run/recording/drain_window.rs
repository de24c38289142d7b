//! When the parent's recording thread may run in a real-time run: in the
//! quiet middle of a period. Both loops busy-poll their cores, so whatever
//! the parent runs takes a core from one of them; between a tick's step and
//! the next tick's state that costs them nothing, while inside the receipt →
//! publish → receipt span it is what the round trip shows. The windows are
//! found from the controller's receipt times, which the records carry (the
//! controller runs on this host: one clock).

/// The part of each period the windows start at, from the state's receipt.
const WINDOW_START: f64 = 0.25;
/// Where they end: what the parent writes must be done by then.
const WINDOW_END: f64 = 0.75;

/// A span the parent may spend, ns of `CLOCK_MONOTONIC`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Sleep until then.
    pub start_ns: u64,
    /// Stop writing then.
    pub end_ns: u64,
}

/// The windows of a run, anchored on the last receipt seen.
#[derive(Debug, Clone, Copy)]
pub struct DrainWindows {
    period_ns: u64,
    /// `None` in lockstep (no period to keep out of) and before any step.
    anchor_ns: Option<u64>,
    paced: bool,
}

impl DrainWindows {
    /// Windows of a run of period `period_ns`; `paced` false (lockstep) makes
    /// every window open at once and never close.
    pub fn new(period_ns: u64, paced: bool) -> DrainWindows {
        DrainWindows {
            period_ns: period_ns.max(1),
            anchor_ns: None,
            paced,
        }
    }

    /// The controller received a state at `received_ns`.
    pub fn anchor(&mut self, received_ns: u64) {
        if self.paced && received_ns > 0 {
            self.anchor_ns = Some(received_ns);
        }
    }

    /// The first window that starts at or after `earliest_ns`; until a
    /// receipt is known (or in lockstep), one that starts then and never ends.
    pub fn first_after(&self, earliest_ns: u64) -> Window {
        let Some(anchor) = self.anchor_ns else {
            return Window {
                start_ns: earliest_ns,
                end_ns: u64::MAX,
            };
        };
        let p = self.period_ns;
        let offset = |fraction: f64| (p as f64 * fraction) as u64;
        let first_start = anchor + offset(WINDOW_START);
        let periods = earliest_ns.saturating_sub(first_start).div_ceil(p);
        let start_ns = first_start + periods * p;
        Window {
            start_ns,
            end_ns: start_ns - offset(WINDOW_START) + offset(WINDOW_END),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_sit_in_the_middle_of_the_period_after_the_receipt() {
        let mut w = DrainWindows::new(1_000_000, true);
        assert_eq!(w.first_after(5).end_ns, u64::MAX, "no receipt yet");
        w.anchor(10_000_000);
        let window = w.first_after(10_000_000);
        assert_eq!((window.start_ns, window.end_ns), (10_250_000, 10_750_000));
        // Past a window's start: the next period's.
        let next = w.first_after(10_250_001);
        assert_eq!((next.start_ns, next.end_ns), (11_250_000, 11_750_000));
        // Ten periods on, still in phase with the anchor.
        let later = w.first_after(20_000_000);
        assert_eq!(later.start_ns, 20_250_000);
        // Before the anchor's own window: that window.
        assert_eq!(w.first_after(0).start_ns, 10_250_000);
    }

    #[test]
    fn lockstep_windows_open_at_once_and_never_close() {
        let mut w = DrainWindows::new(1_000_000, false);
        w.anchor(10_000_000);
        let window = w.first_after(12_345);
        assert_eq!((window.start_ns, window.end_ns), (12_345, u64::MAX));
    }
}
