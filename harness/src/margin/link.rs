//! A timing fault between the controller and the plant, tick by tick: what
//! the plant applies when controls come late, are missed, or arrive out of
//! their tick.

use std::collections::VecDeque;

use super::{Fault, OnMiss};
use crate::closed_loop::ControlLink;
use crate::transport::wire::MAX_INPUT;

/// A uniform draw in `[0, 1)` for tick `k` of seed `seed` (SplitMix64 of
/// their mix): the same tick draws the same number in every trial, so a
/// larger miss probability misses a superset of the ticks.
fn draw(seed: u64, k: u64) -> f64 {
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// One control in flight: when it arrives, and its value.
#[derive(Debug, Clone, Copy)]
struct InFlight {
    arrives: u64,
    u: [f64; MAX_INPUT],
}

/// The plant's side of a [`Fault`]: which control it applies each tick.
#[derive(Debug, Clone)]
pub struct FaultLink {
    fault: Fault,
    on_miss: OnMiss,
    seed: u64,
    /// Controls computed after the one applied last (delays and jitter),
    /// oldest first: an older one arriving late is never applied.
    in_flight: VecDeque<InFlight>,
    /// Ticks whose control missed.
    pub misses: u64,
}

impl FaultLink {
    /// The link of `fault`, missed controls handled as `on_miss`, random
    /// draws from `seed`.
    pub fn new(fault: Fault, on_miss: OnMiss, seed: u64) -> FaultLink {
        let capacity = match fault {
            Fault::Delay { periods } | Fault::Jitter { periods } => periods as usize + 1,
            _ => 0,
        };
        FaultLink {
            fault,
            on_miss,
            seed,
            in_flight: VecDeque::with_capacity(capacity),
            misses: 0,
        }
    }

    /// Whether tick `k`'s control misses its deadline.
    fn missed(&self, k: u64) -> bool {
        match self.fault {
            Fault::Misses { probability } => draw(self.seed, k) < probability,
            Fault::Bursts { length, every } => k % u64::from(every) >= u64::from(every - length),
            Fault::Delay { .. } | Fault::Jitter { .. } => false,
        }
    }

    /// Puts `u` in flight for tick `k`, arriving `extra` ticks late, and
    /// applies the newest control that has arrived by `k`; holds otherwise.
    fn delayed(&mut self, k: u64, extra: u64, u: &[f64], applied: &mut [f64]) {
        let mut c = InFlight {
            arrives: k + extra,
            u: [0.0; MAX_INPUT],
        };
        c.u[..u.len()].copy_from_slice(u);
        self.in_flight.push_back(c);
        // In flight are only controls newer than the applied one, in tick order.
        if let Some(i) = self.in_flight.iter().rposition(|c| c.arrives <= k) {
            applied.copy_from_slice(&self.in_flight[i].u[..applied.len()]);
            // It and every older one are done with.
            self.in_flight.drain(..=i);
        }
    }
}

impl ControlLink for FaultLink {
    fn deliver(&mut self, k: u64, u: &[f64], u_ad: &[f64], applied: &mut [f64]) -> bool {
        match self.fault {
            Fault::Delay { periods } => {
                self.delayed(k, u64::from(periods), u, applied);
                return true;
            }
            Fault::Jitter { periods } => {
                let extra = (draw(self.seed, k) * f64::from(periods + 1)) as u64;
                self.delayed(k, extra.min(u64::from(periods)), u, applied);
                return true;
            }
            Fault::Misses { .. } | Fault::Bursts { .. } => {}
        }
        if !self.missed(k) {
            applied.copy_from_slice(u);
            return true;
        }
        self.misses += 1;
        match self.on_miss {
            OnMiss::Hold => true,
            OnMiss::ZeroAdaptive => {
                for ((a, u), u_ad) in applied.iter_mut().zip(u).zip(u_ad) {
                    *a = u - u_ad;
                }
                true
            }
            OnMiss::SkipUpdate => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn applied_over(fault: Fault, ticks: u64) -> Vec<f64> {
        let mut link = FaultLink::new(fault, OnMiss::Hold, 7);
        let mut applied = [0.0];
        (0..ticks)
            .map(|k| {
                link.deliver(k, &[k as f64 + 1.0], &[0.0], &mut applied);
                applied[0]
            })
            .collect()
    }

    #[test]
    fn a_constant_delay_applies_the_control_of_d_ticks_before() {
        let got = applied_over(Fault::Delay { periods: 2 }, 6);
        assert_eq!(got, [0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            applied_over(Fault::Delay { periods: 0 }, 3),
            [1.0, 2.0, 3.0]
        );
    }

    #[test]
    fn jitter_never_applies_an_older_control_after_a_newer_one() {
        let got = applied_over(Fault::Jitter { periods: 5 }, 2_000);
        assert!(got.windows(2).all(|w| w[1] >= w[0]), "monotone");
        let lag: Vec<f64> = got
            .iter()
            .enumerate()
            .map(|(k, u)| (k + 1) as f64 - u)
            .collect();
        assert!(
            lag.iter().skip(10).all(|&l| (0.0..=5.0).contains(&l)),
            "{lag:?}"
        );
        assert!(lag.iter().any(|&l| l >= 3.0) && lag.contains(&0.0));
    }

    #[test]
    fn a_larger_miss_probability_misses_a_superset_of_the_ticks() {
        let ticks = |p| {
            let link = FaultLink::new(Fault::Misses { probability: p }, OnMiss::Hold, 3);
            (0..10_000)
                .filter(|&k| link.missed(k))
                .collect::<Vec<u64>>()
        };
        let (few, more) = (ticks(0.01), ticks(0.05));
        assert!(few.iter().all(|k| more.contains(k)));
        assert!((80..120).contains(&few.len()) && (430..570).contains(&more.len()));
    }

    #[test]
    fn a_burst_misses_its_length_at_the_end_of_every_interval() {
        let link = FaultLink::new(
            Fault::Bursts {
                length: 3,
                every: 10,
            },
            OnMiss::Hold,
            0,
        );
        let missed: Vec<u64> = (0..20).filter(|&k| link.missed(k)).collect();
        assert_eq!(missed, [7, 8, 9, 17, 18, 19]);
    }

    #[test]
    fn the_strategies_hold_fall_back_or_skip_the_updates() {
        let fault = Fault::Bursts {
            length: 1,
            every: 1,
        };
        let mut applied = [5.0];
        let hold = FaultLink::new(fault, OnMiss::Hold, 0).deliver(0, &[2.0], &[0.5], &mut applied);
        assert!(hold && applied == [5.0]);
        let mut zero = FaultLink::new(fault, OnMiss::ZeroAdaptive, 0);
        assert!(zero.deliver(0, &[2.0], &[0.5], &mut applied) && applied == [1.5]);
        let mut skip = FaultLink::new(fault, OnMiss::SkipUpdate, 0);
        assert!(!skip.deliver(0, &[2.0], &[0.5], &mut applied) && applied == [1.5]);
    }
}
