//! Stability from the response's envelope: near the stability boundary a
//! loop grows or decays by a few percent per second, so whether it diverged
//! within the scenario cannot tell. The envelope of the tracking error
//! `‖x − x_ref‖` (its largest value in each window) is fitted by an
//! exponential over the run's second half, or from the last change of
//! the uncertainty if that is later; its rate decides.

/// The envelope's window, s.
const WINDOW_S: f64 = 0.5;

/// An envelope below this fraction of its peak has decayed to rounding.
const FLOOR: f64 = 1e-9;

/// The tracking error's envelope, built tick by tick.
#[derive(Debug, Clone)]
pub struct Envelope {
    ticks_per_window: u64,
    h: f64,
    tick: u64,
    current: f64,
    /// The largest `‖x − x_ref‖` of each finished window.
    windows: Vec<f64>,
}

impl Envelope {
    /// An envelope of a run of `steps` ticks of period `h`, s.
    pub fn new(steps: u64, h: f64) -> Envelope {
        let ticks_per_window = ((WINDOW_S / h).round() as u64).max(1);
        Envelope {
            ticks_per_window,
            h,
            tick: 0,
            current: 0.0,
            windows: Vec::with_capacity((steps / ticks_per_window) as usize + 1),
        }
    }

    /// One tick's state and reference state.
    #[inline]
    pub fn observe(&mut self, x: &[f64], x_ref: &[f64]) {
        let e2: f64 = x.iter().zip(x_ref).map(|(x, r)| (x - r) * (x - r)).sum();
        let e = e2.sqrt();
        self.current = if e.is_finite() {
            self.current.max(e)
        } else {
            f64::INFINITY
        };
        self.tick += 1;
        if self.tick.is_multiple_of(self.ticks_per_window) {
            self.windows.push(self.current);
            self.current = 0.0;
        }
    }

    /// The fitted growth rate over the windows from `from_s` on, 1/s
    /// (negative: decaying); `-inf` when the error decayed to rounding
    /// there, `+inf` when it is not finite, `None` with fewer than four
    /// windows.
    pub fn rate_per_s(&self, from_s: f64) -> Option<f64> {
        let peak = self.windows.iter().copied().fold(0.0, f64::max);
        if !peak.is_finite() || self.windows.iter().any(|w| !w.is_finite()) {
            return Some(f64::INFINITY);
        }
        let window_s = self.ticks_per_window as f64 * self.h;
        let first = ((from_s / window_s).ceil() as usize).min(self.windows.len());
        let half = &self.windows[first..];
        if half.len() < 4 {
            return None;
        }
        let points: Vec<(f64, f64)> = half
            .iter()
            .enumerate()
            .filter(|&(_, &w)| w > FLOOR * peak)
            .map(|(i, &w)| (i as f64 * window_s, w.ln()))
            .collect();
        if points.len() < half.len() / 2 {
            return Some(f64::NEG_INFINITY);
        }
        Some(slope(&points))
    }
}

/// The least-squares slope of `points`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(sxy, sxx), (x, y)| {
        (sxy + (x - mx) * (y - my), sxx + (x - mx) * (x - mx))
    });
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_rate_is_the_exponential_of_an_oscillating_response() {
        let h = 1e-3;
        for rate in [-0.5, -0.02, 0.03, 0.4] {
            let mut env = Envelope::new(50_000, h);
            for k in 0..50_000 {
                let t = k as f64 * h;
                let e = (rate * t).exp() * (2.0 * t).sin();
                env.observe(&[e], &[0.0]);
            }
            let fitted = env.rate_per_s(25.0).expect("50 windows");
            assert!((fitted - rate).abs() < 0.01, "{fitted} for {rate}");
        }
    }

    #[test]
    fn an_error_that_decayed_to_rounding_is_decaying() {
        let mut env = Envelope::new(10_000, 1e-3);
        for k in 0..10_000 {
            let e = if k < 2_000 { 1.0 } else { 1e-14 };
            env.observe(&[e], &[0.0]);
        }
        assert_eq!(env.rate_per_s(5.0), Some(f64::NEG_INFINITY));
        let mut env = Envelope::new(10_000, 1e-3);
        env.observe(&[f64::NAN], &[0.0]);
        for _ in 0..10_000 {
            env.observe(&[1.0], &[0.0]);
        }
        assert_eq!(env.rate_per_s(5.0), Some(f64::INFINITY));
    }
}
