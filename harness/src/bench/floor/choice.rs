//! The floor a bench row's ratios divide by. The host steals its vCPUs for
//! 1–100 ms a few times a second, so one long floor often holds a stall in
//! its p99, and a ratio over it means nothing. The run's path is therefore
//! floored in [`FLOOR_REPEATS`] short repeats right before the run and as
//! many right after it, and the ratios divide by the quietest repeat of all:
//! the one with the lowest p99 (the lowest p50 among equals), where a repeat
//! with over 1 % of its round trips late has its p99 past the period. A
//! floor bounds the path from below, so the repeat that met the fewest
//! stalls is the tightest bound. A row is flagged when even that repeat's
//! p99 exceeds [`FLOOR_STALL_FACTOR`] × its p50 (or is past the period), or
//! when a ratio falls outside [[`RATIO_LOW`], [`RATIO_HIGH`]].

use serde::{Deserialize, Serialize};
use strum::{Display, VariantArray};

use super::rows::FloorRow;
use crate::run::LatencySummary;

/// Short floors of the run's path measured one after the other, before the
/// run and again after it.
pub const FLOOR_REPEATS: usize = 3;

/// The length of one repeat, s (never longer than the run).
pub const FLOOR_REPEAT_S: f64 = 1.0;

/// A chosen floor whose p99 is above this many times its p50 met a stall
/// (or load) in every repeat: its row is flagged.
pub const FLOOR_STALL_FACTOR: f64 = 3.0;

/// A ratio below this is a run faster than its own path with nothing
/// computed: a bug to explain, not a figure.
pub const RATIO_LOW: f64 = 0.9;

/// A ratio above this is a run that met what its floors did not.
pub const RATIO_HIGH: f64 = 10.0;

/// One path's floor measured [`FLOOR_REPEATS`] times in a row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepeatedFloor {
    /// Each repeat, in the order measured (same path, payload and period).
    pub repeats: Vec<FloorRow>,
}

/// Whether over 1 % of `f`'s round trips came back late: its p99, had
/// they been recorded, is past the period.
fn p99_late(f: &FloorRow) -> bool {
    f.late * 100 > f.iterations as u64
}

/// The order of quietness: p99 past the period last, then by p99, then p50.
fn loudness(f: &FloorRow) -> (bool, u64, u64) {
    (p99_late(f), f.round_trip.p99, f.round_trip.p50)
}

impl RepeatedFloor {
    /// The quietest repeat ([`loudness`]) and its index.
    pub fn quietest(&self) -> (usize, &FloorRow) {
        self.repeats
            .iter()
            .enumerate()
            .min_by_key(|(_, f)| loudness(f))
            .expect("a repeated floor has at least one repeat")
    }

    /// The lowest and highest p50 and p99 over the repeats.
    pub fn spread(&self) -> FloorSpread {
        FloorSpread::of(self.repeats.iter().map(|f| &f.round_trip))
    }
}

/// The lowest and highest p50 and p99 over a floor's repeats, ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FloorSpread {
    /// The lowest p50.
    pub p50_min: u64,
    /// The highest p50.
    pub p50_max: u64,
    /// The lowest p99.
    pub p99_min: u64,
    /// The highest p99.
    pub p99_max: u64,
}

impl FloorSpread {
    fn of<'a>(summaries: impl Iterator<Item = &'a LatencySummary> + Clone) -> FloorSpread {
        let p50 = summaries.clone().map(|s| s.p50);
        let p99 = summaries.map(|s| s.p99);
        FloorSpread {
            p50_min: p50.clone().min().unwrap_or(0),
            p50_max: p50.max().unwrap_or(0),
            p99_min: p99.clone().min().unwrap_or(0),
            p99_max: p99.max().unwrap_or(0),
        }
    }
}

/// Where a floor was measured: before its run or right after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Display)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum FloorWhen {
    /// Right before the run.
    Before,
    /// Right after the run.
    After,
}

/// The floor a row's ratios divide by: the quietest repeat before or after its run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChosenFloor {
    /// Before or after the run.
    pub when: FloorWhen,
    /// Which repeat of that floor, from 0.
    pub repeat: usize,
    /// That repeat.
    pub measured: FloorRow,
    /// The spread of p50 and p99 over every repeat, before and after.
    pub spread: FloorSpread,
    /// How many repeats it was chosen from.
    pub repeats: usize,
}

impl ChosenFloor {
    /// The quietest repeat of `before` and `after` (before among equals).
    pub fn choose(before: &RepeatedFloor, after: &RepeatedFloor) -> ChosenFloor {
        let ((i, b), (j, a)) = (before.quietest(), after.quietest());
        let (when, repeat, floor) = if loudness(a) < loudness(b) {
            (FloorWhen::After, j, a)
        } else {
            (FloorWhen::Before, i, b)
        };
        let all = before.repeats.iter().chain(&after.repeats);
        ChosenFloor {
            when,
            repeat,
            measured: floor.clone(),
            spread: FloorSpread::of(all.clone().map(|f| &f.round_trip)),
            repeats: all.count(),
        }
    }

    /// Whether even this floor met a stall: p99 above [`FLOOR_STALL_FACTOR`]
    /// × p50, or over 1 % of its round trips late.
    pub fn stalled(&self) -> bool {
        let r = &self.measured.round_trip;
        p99_late(&self.measured) || r.p99 as f64 > FLOOR_STALL_FACTOR * r.p50 as f64
    }
}

/// Why a row's figures must not be read as they stand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Display, VariantArray)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum RowFlag {
    /// The run did not complete.
    Incomplete,
    /// Its chosen floor's p99 is above [`FLOOR_STALL_FACTOR`] × its p50.
    StalledFloor,
    /// A ratio is below [`RATIO_LOW`].
    BelowFloor,
    /// A ratio is above [`RATIO_HIGH`].
    FarAboveFloor,
}

impl RowFlag {
    /// The flags of a row: whether it completed, its chosen floor, its p50 and p99 ratios.
    pub fn of(complete: bool, floor: &ChosenFloor, ratios: [f64; 2]) -> Vec<RowFlag> {
        [
            (!complete, RowFlag::Incomplete),
            (floor.stalled(), RowFlag::StalledFloor),
            (ratios.iter().any(|&r| r < RATIO_LOW), RowFlag::BelowFloor),
            (
                ratios.iter().any(|&r| r > RATIO_HIGH),
                RowFlag::FarAboveFloor,
            ),
        ]
        .into_iter()
        .filter_map(|(set, flag)| set.then_some(flag))
        .collect()
    }

    /// Its marker after the row in the table.
    pub fn marker(self) -> &'static str {
        match self {
            RowFlag::Incomplete => "INCOMPLETE",
            RowFlag::StalledFloor => "STALLED FLOOR*",
            RowFlag::BelowFloor => "BELOW FLOOR*",
            RowFlag::FarAboveFloor => "OVER 10x FLOOR*",
        }
    }

    /// The footnote under the table that says what the marker means, if any.
    pub fn footnote(self) -> Option<String> {
        let text = match self {
            RowFlag::Incomplete => return None,
            RowFlag::StalledFloor => format!(
                "even the quietest floor repeat has p99 > {FLOOR_STALL_FACTOR}x its p50 or over 1 % of its round trips late: every repeat met a stall or another task on the cores"
            ),
            RowFlag::BelowFloor => format!(
                "a ratio below {RATIO_LOW}: the run's legs beat their own path with nothing computed; the floor met a stall or load the run did not, or ran on another path, so it is no lower bound"
            ),
            RowFlag::FarAboveFloor => format!(
                "a ratio above {RATIO_HIGH}: the run's legs were far slower than the quietest floor; the run met stalls or load the floors did not (its recording, another task), not transport cost"
            ),
        };
        Some(format!("{}: {text}", self.marker()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor(p50: u64, p99: u64, late: u64) -> FloorRow {
        FloorRow {
            transport: "run_path".into(),
            payload_bytes: 432,
            period_ns: 1_000_000,
            iterations: 1000,
            late,
            round_trip: LatencySummary {
                p50,
                p99,
                ..LatencySummary::EMPTY
            },
        }
    }

    fn repeated(floors: &[(u64, u64)]) -> RepeatedFloor {
        RepeatedFloor {
            repeats: floors
                .iter()
                .map(|&(p50, p99)| floor(p50, p99, 0))
                .collect(),
        }
    }

    #[test]
    fn the_quietest_repeat_before_or_after_is_chosen_and_the_spread_spans_all() {
        let before = repeated(&[(2500, 8_000_000), (2400, 9000), (2600, 80_000)]);
        let after = repeated(&[(2300, 7000), (2200, 7000), (2550, 7_990_000)]);
        let chosen = ChosenFloor::choose(&before, &after);
        assert_eq!((chosen.when, chosen.repeat), (FloorWhen::After, 1));
        let r = &chosen.measured.round_trip;
        assert_eq!((r.p50, r.p99), (2200, 7000));
        assert_eq!(chosen.repeats, 6);
        let spread = FloorSpread {
            p50_min: 2200,
            p50_max: 2600,
            p99_min: 7000,
            p99_max: 8_000_000,
        };
        assert_eq!(chosen.spread, spread);
        assert!(chosen.stalled(), "7000 > 3 x 2200");
        let tie = ChosenFloor::choose(&after, &after);
        assert_eq!((tie.when, tie.repeat), (FloorWhen::Before, 1));
    }

    #[test]
    fn a_repeat_with_over_one_percent_late_is_the_loudest_and_stalled() {
        let mut late = repeated(&[(900, 1000), (2000, 5000)]);
        late.repeats[0].late = 11;
        assert_eq!(
            late.quietest().0,
            1,
            "11 of 1000 late: its p99 is past the period"
        );
        late.repeats[1].late = 12;
        let chosen = ChosenFloor::choose(&late, &late);
        assert_eq!(chosen.repeat, 0, "both late: the lower p99");
        assert!(chosen.stalled());
        late.repeats[0].late = 10;
        assert!(
            !ChosenFloor::choose(&late, &late).stalled(),
            "1 % exactly is not over"
        );
    }

    #[test]
    fn a_row_is_flagged_for_a_stalled_floor_and_for_ratios_out_of_range() {
        let quiet = ChosenFloor::choose(&repeated(&[(2000, 5000)]), &repeated(&[(2100, 5900)]));
        assert!(!quiet.stalled());
        assert_eq!(RowFlag::of(true, &quiet, [1.2, 3.0]), []);
        assert_eq!(
            RowFlag::of(true, &quiet, [0.89, 102.0]),
            [RowFlag::BelowFloor, RowFlag::FarAboveFloor]
        );
        let stalled = ChosenFloor::choose(&repeated(&[(2000, 6001)]), &repeated(&[(2000, 7000)]));
        assert_eq!(
            RowFlag::of(false, &stalled, [1.0, 1.0]),
            [RowFlag::Incomplete, RowFlag::StalledFloor]
        );
        for flag in RowFlag::VARIANTS {
            let note = flag.footnote();
            assert_eq!(note.is_some(), *flag != RowFlag::Incomplete, "{flag}");
            assert!(note.is_none_or(|n| n.starts_with(flag.marker())), "{flag}");
        }
    }
}
