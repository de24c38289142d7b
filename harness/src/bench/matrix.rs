//! The sweep matrix: rates × sizes × wait modes × controllers, the parsers
//! of their command-line spellings, and the config overrides of each point.

use controller::ControllerKind;

use crate::config::{ClockMode, WaitMode};

/// `N` hidden neurons and `n_s` memory locations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Size {
    /// Hidden neurons `N`.
    pub n_hidden: usize,
    /// Memory locations `n_s` (ignored by the NN).
    pub n_s: usize,
}

/// Parses a rate in Hz: `500`, `1k`, `2.5k`, `10k`.
pub fn parse_rate(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let (digits, scale) = match t.strip_suffix(['k', 'K']) {
        Some(d) => (d, 1e3),
        None => (t, 1.0),
    };
    let rate = digits
        .parse::<f64>()
        .map(|v| v * scale)
        .map_err(|_| format!("{text:?} is not a rate (write e.g. 500, 1k, 2.5k)"))?;
    if rate.is_finite() && rate > 0.0 && rate <= 1e6 {
        Ok(rate)
    } else {
        Err(format!("{text:?}: a rate must be in (0, 1M] Hz"))
    }
}

/// Parses a size `N:n_s` (or just `N`, meaning `n_s = 1`), both >= 1.
pub fn parse_size(text: &str) -> Result<Size, String> {
    let (n, s) = text.trim().split_once(':').unwrap_or((text.trim(), "1"));
    let parse = |v: &str, what: &str| match v.trim().parse::<usize>() {
        Ok(k) if k >= 1 => Ok(k),
        _ => Err(format!(
            "{text:?}: {what} must be an integer >= 1 (write sizes as N:n_s, e.g. 4:1)"
        )),
    };
    Ok(Size {
        n_hidden: parse(n, "N")?,
        n_s: parse(s, "n_s")?,
    })
}

/// Parses one of `T`'s names as the config spells them; the error names
/// `what` it is not and lists the names.
fn parse_named<T>(text: &str, what: &str) -> Result<T, String>
where
    T: Copy + std::fmt::Display + strum::VariantArray,
{
    let name = text.trim();
    T::VARIANTS
        .iter()
        .copied()
        .find(|v| v.to_string() == name)
        .ok_or_else(|| {
            let names: Vec<String> = T::VARIANTS.iter().map(T::to_string).collect();
            format!("{text:?} is not a {what} ({})", names.join(" or "))
        })
}

/// Parses a wait mode: `poll` or `event`.
pub fn parse_wait(text: &str) -> Result<WaitMode, String> {
    parse_named(text, "wait mode")
}

/// Parses a clock mode: `realtime` or `lockstep`.
pub fn parse_clock(text: &str) -> Result<ClockMode, String> {
    parse_named(text, "clock")
}

/// Parses a controller kind: `mann` or `nn`.
pub fn parse_kind(text: &str) -> Result<ControllerKind, String> {
    parse_named(text, "controller")
}

/// A rate as written on the command line: `500`, `1k`, `2.5k`.
pub fn rate_label(rate_hz: f64) -> String {
    if rate_hz >= 1000.0 {
        format!("{}k", rate_hz / 1000.0)
    } else {
        format!("{rate_hz}")
    }
}

/// One point of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchScenario {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Controller size.
    pub size: Size,
    /// How both sides wait.
    pub wait: WaitMode,
    /// MANN or NN.
    pub kind: ControllerKind,
    /// Paced in real time, or in lockstep (each control awaited: the loop
    /// runs as fast as it can, and its step is never cold).
    pub clock: ClockMode,
}

impl BenchScenario {
    /// The row label, e.g. `mann N=4 n_s=1 @1k poll`; stable, so baselines match rows by it.
    pub fn label(&self) -> String {
        let size = match self.kind {
            ControllerKind::Mann => format!("N={} n_s={}", self.size.n_hidden, self.size.n_s),
            ControllerKind::Nn => format!("N={}", self.size.n_hidden),
        };
        format!(
            "{} {size} @{} {}{}",
            self.kind,
            rate_label(self.rate_hz),
            self.wait,
            self.clock_suffix(" ")
        )
    }

    /// Nothing for real time (the labels baselines already hold), else
    /// `sep` and `lockstep`.
    fn clock_suffix(&self, sep: &str) -> String {
        match self.clock {
            ClockMode::Realtime => String::new(),
            ClockMode::Lockstep => format!("{sep}lockstep"),
        }
    }

    /// The run directory's name, e.g. `1k_mann_N4_ns1_poll`.
    pub fn slug(&self) -> String {
        format!(
            "{}_{}_N{}_ns{}_{}{}",
            rate_label(self.rate_hz),
            self.kind,
            self.size.n_hidden,
            self.size.n_s,
            self.wait,
            self.clock_suffix("_")
        )
    }

    /// The `--set` overrides that turn the base config into this point.
    pub fn overrides(&self, duration_s: f64) -> Vec<String> {
        vec![
            format!("run.clock={}", self.clock),
            format!("run.rate_hz={}", self.rate_hz),
            format!("run.duration_s={duration_s}"),
            format!("run.wait={}", self.wait),
            format!("controller.kind={}", self.kind),
            format!("controller.N={}", self.size.n_hidden),
            format!("controller.n_s={}", self.size.n_s),
        ]
    }
}

/// The axes of a sweep, each in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Loop rates, Hz.
    pub rates: Vec<f64>,
    /// Controller sizes.
    pub sizes: Vec<Size>,
    /// Wait modes.
    pub waits: Vec<WaitMode>,
    /// MANN, NN.
    pub kinds: Vec<ControllerKind>,
    /// Real time, lockstep.
    pub clocks: Vec<ClockMode>,
}

/// Every point, grouped by rate (in the order given); the NN appears once
/// per `N`; a lockstep point follows its real-time twin.
pub fn matrix(axes: &Axes) -> Vec<BenchScenario> {
    let mut points: Vec<BenchScenario> = Vec::new();
    for &rate_hz in &axes.rates {
        for &size in &axes.sizes {
            for &wait in &axes.waits {
                for &kind in &axes.kinds {
                    for &clock in &axes.clocks {
                        let size = match kind {
                            ControllerKind::Mann => size,
                            ControllerKind::Nn => Size { n_s: 1, ..size },
                        };
                        let point = BenchScenario {
                            rate_hz,
                            size,
                            wait,
                            kind,
                            clock,
                        };
                        if !points.contains(&point) {
                            points.push(point);
                        }
                    }
                }
            }
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_sizes_parse() {
        assert_eq!(parse_rate("1k"), Ok(1000.0));
        assert_eq!(parse_rate("10k"), Ok(10_000.0));
        assert_eq!(parse_rate("2.5k"), Ok(2500.0));
        assert_eq!(parse_rate("500"), Ok(500.0));
        assert!(parse_rate("1x").is_err());
        assert!(parse_rate("0").is_err());
        assert_eq!(
            parse_size("16:4"),
            Ok(Size {
                n_hidden: 16,
                n_s: 4
            })
        );
        assert_eq!(parse_size("8").map(|s| s.n_s), Ok(1));
        assert!(parse_size("0:1").is_err());
        assert!(parse_size("4:x").is_err());
    }

    #[test]
    fn the_nn_runs_once_per_n() {
        let sizes = [parse_size("4:1").unwrap(), parse_size("4:4").unwrap()];
        let points = matrix(&Axes {
            rates: vec![1000.0],
            sizes: sizes.to_vec(),
            waits: vec![WaitMode::Poll],
            kinds: vec![ControllerKind::Mann, ControllerKind::Nn],
            clocks: vec![ClockMode::Realtime, ClockMode::Lockstep],
        });
        assert_eq!(points.len(), 6);
        assert_eq!(points[0].label(), "mann N=4 n_s=1 @1k poll");
        assert_eq!(points[1].label(), "mann N=4 n_s=1 @1k poll lockstep");
        assert_eq!(points[1].slug(), "1k_mann_N4_ns1_poll_lockstep");
        assert_eq!(points[2].label(), "nn N=4 @1k poll");
        assert!(
            points[1]
                .overrides(1.0)
                .contains(&"run.clock=lockstep".to_string())
        );
        assert_eq!(parse_clock("lockstep"), Ok(ClockMode::Lockstep));
    }
}
