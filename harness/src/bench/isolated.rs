//! The yardstick of the in-loop step: the same controller's whole step
//! (docs/model.md §2, no clock read between parts) timed in process, as
//! `mannhil bench --scaling` does, within about a second.

use controller::ControllerKind;

use super::scaling::{ScalingGrid, run_scaling};

/// About how long one measurement may take, ns.
const BUDGET_NS: f64 = 1e9;

/// One controller's step timed in process, ns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsolatedStep {
    /// Median over the repetitions.
    pub median_ns: f64,
    /// 10th percentile of the repetitions.
    pub p10_ns: f64,
    /// 90th percentile of the repetitions.
    pub p90_ns: f64,
}

/// The step of a `kind` controller of `n_hidden` neurons and `n_s` memory
/// locations on this machine now: 201 batches of 32 steps, fewer and smaller
/// for a controller so slow that those would take more than about a second.
pub fn isolated_step(kind: ControllerKind, n_hidden: usize, n_s: usize) -> Option<IsolatedStep> {
    let grid = |repetitions, batch| ScalingGrid {
        hidden: vec![n_hidden],
        slots: vec![n_s.max(1)],
        repetitions,
        batch,
    };
    let name = kind.to_string();
    let measure = |g: &ScalingGrid| {
        let points = run_scaling(g, || ()).ok()?;
        let p = points.iter().find(|p| p.controller == name)?;
        Some(IsolatedStep {
            median_ns: p.median_ns,
            p10_ns: p.p10_ns,
            p90_ns: p.p90_ns,
        })
    };
    let estimate = measure(&grid(1, 1))?.median_ns;
    // Warm-up is 10 batches, then `repetitions` batches.
    let steps = (BUDGET_NS / estimate.max(1.0)) as usize;
    let batch = (steps / 211).clamp(1, 32);
    let repetitions = (steps / batch).saturating_sub(10).clamp(3, 201);
    measure(&grid(repetitions, batch))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bigger_memory_takes_longer_to_step() {
        let small = isolated_step(ControllerKind::Mann, 4, 1).expect("measured");
        let big = isolated_step(ControllerKind::Mann, 64, 16).expect("measured");
        assert!(small.p10_ns <= small.median_ns && small.median_ns <= small.p90_ns);
        assert!(big.median_ns > small.median_ns, "{big:?} vs {small:?}");
    }
}
