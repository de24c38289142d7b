//! Command signals `s(t)`, held constant over each control period.

use crate::PlantError;

/// The reference command `s(t)` the plant's output should track.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// `amplitude` (rad) from `start` (s) on, zero before.
    Step {
        /// Height of the step, rad.
        amplitude: f64,
        /// Time the step is applied, s.
        start: f64,
    },
    /// A square wave between `+amplitude` and `-amplitude`, starting high.
    Square {
        /// Half the peak-to-peak height, rad.
        amplitude: f64,
        /// Full period, s.
        period: f64,
    },
    /// `amplitude · sin(2π frequency t)`.
    Sine {
        /// Peak height, rad.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
    /// A piecewise-constant schedule of `(time s, value rad)` points sorted by
    /// time: the value of the last point at or before `t`, zero before the first.
    Schedule(Vec<(f64, f64)>),
}

impl Command {
    /// The paper's command: a step of `degrees` applied at `t = 0` (docs/model.md §1).
    pub fn step_deg(degrees: f64) -> Command {
        Command::Step {
            amplitude: degrees.to_radians(),
            start: 0.0,
        }
    }

    /// Checks that every number is finite and the shape parameters are in range.
    pub fn validate(&self) -> Result<(), PlantError> {
        let finite = |name: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(PlantError::NonFinite { name, value })
            }
        };
        match self {
            Command::Step { amplitude, start } => {
                finite("command.amplitude", *amplitude)?;
                finite("command.start_s", *start)
            }
            Command::Square { amplitude, period } => {
                finite("command.amplitude", *amplitude)?;
                positive("command.period_s", *period)
            }
            Command::Sine {
                amplitude,
                frequency,
            } => {
                finite("command.amplitude", *amplitude)?;
                positive("command.frequency_hz", *frequency)
            }
            Command::Schedule(points) => {
                if points.is_empty() {
                    return Err(PlantError::OutOfRange {
                        name: "command.schedule",
                        requirement: "must have at least one point",
                        value: "0 points".into(),
                    });
                }
                for window in points.windows(2) {
                    if window[1].0 < window[0].0 {
                        return Err(PlantError::OutOfRange {
                            name: "command.schedule",
                            requirement: "must be sorted by time",
                            value: format!("{} after {}", window[1].0, window[0].0),
                        });
                    }
                }
                for &(t, v) in points {
                    finite("command.schedule time", t)?;
                    finite("command.schedule value", v)?;
                }
                Ok(())
            }
        }
    }

    /// When the command changes abruptly, s (at most the first `limit`): a
    /// step's start, a square's half periods, a schedule's points; none for a sine.
    pub fn change_times(&self, limit: usize) -> Vec<f64> {
        match self {
            Command::Step { start, .. } => vec![*start],
            Command::Square { period, .. } => (0..limit).map(|k| k as f64 * period / 2.0).collect(),
            Command::Sine { .. } => Vec::new(),
            Command::Schedule(points) => points.iter().take(limit).map(|p| p.0).collect(),
        }
    }

    /// The command at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Command::Step { amplitude, start } => {
                if t >= *start {
                    *amplitude
                } else {
                    0.0
                }
            }
            Command::Square { amplitude, period } => {
                if (t / period).fract() < 0.5 {
                    *amplitude
                } else {
                    -*amplitude
                }
            }
            Command::Sine {
                amplitude,
                frequency,
            } => amplitude * (2.0 * std::f64::consts::PI * frequency * t).sin(),
            Command::Schedule(points) => {
                let after = points.partition_point(|&(pt, _)| pt <= t);
                if after == 0 { 0.0 } else { points[after - 1].1 }
            }
        }
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), PlantError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PlantError::OutOfRange {
            name,
            requirement: "must be finite and > 0",
            value: value.to_string(),
        })
    }
}
