//! The `[budget]` gates of a scenario evaluated against its `report.json`.

use crate::config::{BudgetSection, cause_key, latency_key, window_key};
use crate::run::{DeadlineSummary, LatencySummary, MissCause, PerRow, Row, RunReport, WINDOWS};

/// How a gate's value reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A number of ticks or steps.
    Count,
    /// A fraction of the ticks.
    Rate,
    /// Nanoseconds.
    Ns,
    /// Percent.
    Percent,
    /// Seconds.
    Seconds,
}

/// One metric of a run beside its budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Gate {
    /// The `[budget]` key, e.g. `unexplained_misses`.
    pub key: String,
    /// The run's value; NaN when the row had no samples (nothing was measured).
    pub actual: f64,
    /// The budget, when the config gates this metric.
    pub limit: Option<f64>,
    /// How the value reads.
    pub unit: Unit,
    /// What the report says about why the value is what it is.
    pub why: String,
}

impl Gate {
    /// Whether the value is over its budget; a gated value that was never
    /// measured is over it too (nothing measured cannot meet a bound).
    pub fn exceeded(&self) -> bool {
        self.limit
            .is_some_and(|limit| !self.measured() || self.actual > limit)
    }

    /// Whether the run measured this value at all.
    pub fn measured(&self) -> bool {
        !self.actual.is_nan()
    }

    fn show(&self, value: f64) -> String {
        if value.is_nan() {
            return "– (no samples)".into();
        }
        match self.unit {
            Unit::Count => format!("{value:.0}"),
            Unit::Rate => format!("{:.3} %", 100.0 * value),
            Unit::Ns => format!("{value:.0} ns"),
            Unit::Percent => format!("{value:+.2} %"),
            Unit::Seconds => format!("{value:+.3} s"),
        }
    }

    /// One line: the value, the budget, by how much it is over, and why.
    pub fn describe(&self) -> String {
        let actual = self.show(self.actual);
        match self.limit {
            None => format!("{}: {actual} (reported, not gated)", self.key),
            Some(limit) if self.actual <= limit => {
                format!("{}: {actual} <= {} ok", self.key, self.show(limit))
            }
            Some(limit) if !self.measured() => format!(
                "{}: {actual}, budget {}: nothing was measured, so the budget is not met; {}",
                self.key,
                self.show(limit),
                self.why
            ),
            Some(limit) => {
                let by = match self.unit {
                    Unit::Count => format!("over by {:.0}", self.actual - limit),
                    Unit::Percent | Unit::Seconds => {
                        format!("over by {}", self.show(self.actual - limit))
                    }
                    Unit::Rate | Unit::Ns => format!("{:.2}x the budget", self.actual / limit),
                };
                format!(
                    "{}: {actual} > {} allowed ({by}); {}",
                    self.key,
                    self.show(limit),
                    self.why
                )
            }
        }
    }
}

/// Why there were the misses there were: causes, stalls, the worst one.
fn miss_why(d: &DeadlineSummary) -> String {
    let mut why = format!(
        "by cause: {}; stalls explain {} of {} misses ({})",
        d.causes_text(),
        d.explained_by_stall,
        d.misses,
        d.stall_text()
    );
    if let Some(w) = d.worst.first() {
        why.push_str(&format!(
            "; worst: tick {} {} {} µs late (state {} ns, compute {} ns, largest scheduling gap {} ns{})",
            w.tick,
            w.cause.name(),
            w.late_ns / 1000,
            w.state_ns,
            w.compute_ns,
            w.max_gap_ns,
            w.stall_note()
        ));
    }
    why
}

fn latency_why(name: &str, q: &str, value: u64, s: &LatencySummary, d: &DeadlineSummary) -> String {
    format!(
        "{name} p50 {} ns, {q} {value} ns ({:.1}x the median), max {} ns over {} samples; stalls explain {} of {} misses",
        s.p50,
        value as f64 / s.p50.max(1) as f64,
        s.max,
        s.count,
        d.explained_by_stall,
        d.misses
    )
}

/// Every metric the budget knows, gated where `budget` sets a limit; none
/// when the report has no deadline section or no latency rows (the
/// controller left no result: the run failed, and says why elsewhere).
pub fn evaluate(budget: &BudgetSection, report: &RunReport) -> Vec<Gate> {
    let (Some(d), Some(latency)) = (report.deadline.as_ref(), report.latency_ns.as_ref()) else {
        return Vec::new();
    };
    let mut gates = miss_gates(budget, d);
    gates.extend(window_gates(budget, d));
    gates.push(rss_gate(budget, report));
    gates.push(overrun_gate(
        budget,
        d,
        &latency[Row::StepTotal],
        report.rate_hz,
    ));
    gates.extend(latency_gates(budget, latency, d));
    gates
}

/// A gate on a number of ticks or steps.
fn count_gate(key: &str, actual: u64, limit: Option<u64>, why: &str) -> Gate {
    Gate {
        key: key.to_string(),
        actual: actual as f64,
        limit: limit.map(|l| l as f64),
        unit: Unit::Count,
        why: why.to_string(),
    }
}

/// A gate on a fraction of the ticks.
fn rate_gate(key: &str, actual: f64, limit: Option<f64>, why: &str) -> Gate {
    Gate {
        key: key.to_string(),
        actual,
        limit,
        unit: Unit::Rate,
        why: why.to_string(),
    }
}

/// The gates on the misses: in all, unexplained, by host stalls, by cause,
/// as rates of the ticks, and the longest streak.
fn miss_gates(b: &BudgetSection, d: &DeadlineSummary) -> Vec<Gate> {
    // Every tick ends met or missed, the ticks the controller never saw included.
    let ticks = (d.met + d.misses).max(1) as f64;
    let why = miss_why(d);
    let mut gates = vec![
        count_gate("misses", d.misses, b.misses, &why),
        count_gate(
            "unexplained_misses",
            d.unexplained,
            b.unexplained_misses,
            &why,
        ),
        count_gate("stall_misses", d.explained_by_stall, b.stall_misses, &why),
    ];
    for &cause in MissCause::ALL {
        gates.push(count_gate(
            &cause_key(cause),
            d.by_cause[cause],
            b.by_cause[cause],
            &why,
        ));
    }
    gates.extend([
        rate_gate(
            "max_miss_rate",
            d.misses as f64 / ticks,
            b.max_miss_rate,
            &why,
        ),
        rate_gate(
            "max_unexplained_rate",
            d.unexplained as f64 / ticks,
            b.max_unexplained_rate,
            &why,
        ),
        count_gate("max_streak", d.max_streak, b.max_streak, &why),
    ]);
    gates
}

/// The weakly-hard gates: the most misses and lost states in any window of
/// K ticks, and the longest run of lost states. A report that does not know
/// its lost states (rebuilt from `misses.csv`) measured none of theirs.
fn window_gates(b: &BudgetSection, d: &DeadlineSummary) -> Vec<Gate> {
    let wh = &d.weakly_hard;
    let why = |what: &str, p: Option<&crate::run::WindowProfile>| {
        p.map_or("the report does not say".into(), |p| {
            format!("{what}: {}", p.text())
        })
    };
    let (misses_why, lost_why) = (
        why("most misses in any K ticks", Some(&wh.misses)),
        why("most lost states in any K ticks", wh.lost_states.as_ref()),
    );
    // A count the report does not know is not measured.
    let gate = |key: &str, most: Option<u64>, limit, why: &str| Gate {
        actual: most.map_or(f64::NAN, |m| m as f64),
        ..count_gate(key, 0, limit, why)
    };
    let lost = wh.lost_states.as_ref();
    let mut gates = Vec::new();
    for (i, &k) in WINDOWS.iter().enumerate() {
        let most = wh.misses.most_in(k);
        gates.push(gate(
            &window_key("misses", k),
            most,
            b.misses_in[i],
            &misses_why,
        ));
        let most = lost.and_then(|p| p.most_in(k));
        gates.push(gate(
            &window_key("lost_states", k),
            most,
            b.lost_states_in[i],
            &lost_why,
        ));
    }
    let streak = lost.map(|p| p.longest_streak);
    gates.push(gate(
        "max_lost_streak",
        streak,
        b.max_lost_streak,
        &lost_why,
    ));
    gates
}

/// The gate on the growth of the resident sets after the warm-up; not
/// measured without `resources.csv`.
fn rss_gate(b: &BudgetSection, report: &RunReport) -> Gate {
    let growth = report.resources.as_ref().and_then(|r| r.growth_kb());
    let why = report.resources.as_ref().map_or_else(
        || "no resources.csv".to_string(),
        |r| {
            format!(
                "largest growth of a resident set after the {} s warm-up (parent {} kB, controller {} kB settled)",
                crate::run::RSS_WARM_UP.as_secs(),
                r.parent.settled_kb,
                r.controller.settled_kb
            )
        },
    );
    Gate {
        actual: growth.map_or(f64::NAN, |g| g as f64),
        ..count_gate("rss_growth_kb", 0, b.rss_growth_kb, &why)
    }
}

/// The gate on the overruns, explained by the `step_total` row against the
/// period of `rate_hz`.
fn overrun_gate(
    b: &BudgetSection,
    d: &DeadlineSummary,
    step_total: &LatencySummary,
    rate_hz: f64,
) -> Gate {
    let why = format!(
        "step_total p99.9 {} ns, max {} ns against run.budget_periods of the {:.0} ns period",
        step_total.p999,
        step_total.max,
        1e9 / rate_hz
    );
    count_gate("overruns", d.overruns, b.overruns, &why)
}

/// The p99 and p99.9 gates of every latency row; a row without samples is
/// not measured.
fn latency_gates(
    b: &BudgetSection,
    latency: &PerRow<LatencySummary>,
    d: &DeadlineSummary,
) -> Vec<Gate> {
    let mut gates = Vec::new();
    for (row, s) in latency {
        let limits = b.latency[row];
        for (q, shown, value, limit) in [
            ("p99", "p99", s.p99, limits.p99),
            ("p999", "p99.9", s.p999, limits.p999),
        ] {
            gates.push(Gate {
                key: latency_key(row, q),
                actual: if s.count == 0 { f64::NAN } else { value as f64 },
                limit: limit.map(|l| l as f64),
                unit: Unit::Ns,
                why: latency_why(row.name(), shown, value, s, d),
            });
        }
    }
    gates
}

#[cfg(test)]
mod no_sample_tests {
    use super::*;

    fn gate(actual: f64, limit: Option<f64>) -> Gate {
        Gate {
            key: "round_trip_p99_ns".into(),
            actual,
            limit,
            unit: Unit::Ns,
            why: "why".into(),
        }
    }

    #[test]
    fn a_row_without_samples_reads_as_none_and_fails_its_gate() {
        let none = gate(f64::NAN, None);
        assert!(!none.measured() && !none.exceeded());
        assert!(
            none.describe().contains("– (no samples)"),
            "{}",
            none.describe()
        );
        assert!(!none.describe().contains("0 ns"), "{}", none.describe());
        let gated = gate(f64::NAN, Some(1000.0));
        assert!(gated.exceeded());
        assert!(gated.describe().contains("nothing was measured"));
        assert!(!gate(500.0, Some(1000.0)).exceeded());
        assert!(gate(1500.0, Some(1000.0)).exceeded());
    }
}

#[cfg(test)]
mod window_tests {
    use super::*;
    use crate::run::DeadlineMonitor;
    use mannhil_sdk::usage::Pause;

    #[test]
    fn the_window_keys_gate_the_most_misses_in_any_k_ticks() {
        let budget: BudgetSection = toml::from_str(
            "max_misses_in_10 = 2\nmax_lost_states_in_1000 = 5\nmax_lost_streak = 3",
        )
        .expect("window keys parse");
        let mut monitor = DeadlineMonitor::new(1_000_000, 50_000);
        monitor.states_lost(40, 3, MissCause::NoControl, Pause::default());
        let mut d = monitor.summary(0, 0);
        let gates = window_gates(&budget, &d);
        let by_key = |k: &str| gates.iter().find(|g| g.key == k).expect(k).clone();
        assert!(
            by_key("max_misses_in_10").exceeded(),
            "3 misses in 10 ticks > 2"
        );
        assert!(!by_key("max_lost_states_in_1000").exceeded());
        assert!(!by_key("max_lost_streak").exceeded());
        assert_eq!(
            by_key("max_misses_in_100").limit,
            None,
            "reported, not gated"
        );
        d.weakly_hard.lost_states = None;
        let gates = window_gates(&budget, &d);
        let streak = gates.iter().find(|g| g.key == "max_lost_streak").unwrap();
        assert!(
            !streak.measured() && streak.exceeded(),
            "{}",
            streak.describe()
        );
        let bad = toml::from_str::<BudgetSection>("max_misses_in_7 = 1").unwrap_err();
        assert!(bad.to_string().contains("budget.max_misses_in_7"), "{bad}");
    }
}
