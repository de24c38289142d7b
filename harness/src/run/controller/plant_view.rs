//! What the controller makes of a plant's state (docs/protocol.md §4): the
//! command `s(t_k)`, which the controller owns, and the model's full state
//! `x_k` (docs/model.md §1) — the plant's outputs as sent, or, when the
//! controller integrates the tracking error itself
//! (`controller.integrate_error`), the outputs with `e_I = ∫(y − s) dt`
//! prepended.

use plant::Command;

use super::receiver::Received;
use crate::config::ScenarioConfig;
use crate::transport::wire::{MAX_STATE, StateMsg};

/// The controller's own tracking-error integral over the plant's outputs.
#[derive(Debug, Clone, Copy)]
struct ErrorIntegral {
    /// Which plant output tracks the command.
    output: usize,
    /// `e_I` now.
    value: f64,
    /// The previous state's `(t, y, s)`.
    last: Option<(f64, f64, f64)>,
}

/// Turns each received state into the model state and command.
#[derive(Debug, Clone)]
pub struct PlantView {
    command: Command,
    integral: Option<ErrorIntegral>,
    outputs: usize,
}

impl PlantView {
    /// A view for a model of `n` states whose tracked state is
    /// `output_index`; with `integrate_error` state 0 is `e_I`, integrated
    /// here from `e_i0` on, and the plant sends the other `n − 1`.
    pub fn new(
        command: Command,
        n: usize,
        output_index: usize,
        integrate_error: Option<f64>,
    ) -> PlantView {
        let integral = integrate_error.map(|e_i0| ErrorIntegral {
            output: output_index - 1,
            value: e_i0,
            last: None,
        });
        PlantView {
            command,
            outputs: n - usize::from(integral.is_some()),
            integral,
        }
    }

    /// How the controller reads the plant's states under `config`, for a
    /// model of `n` states and `command`.
    pub fn for_config(config: &ScenarioConfig, command: Command, n: usize) -> PlantView {
        let e_i0 = config
            .controller
            .options
            .integrate_error
            .then(|| config.plant.x0.as_ref().map_or(0.0, |x0| x0[0]));
        PlantView::new(command, n, config.plant.output_index, e_i0)
    }

    /// Where the outputs the plant sends start in a simulated plant's state
    /// `state`: 1 when the controller integrates `e_I` and the plant carries
    /// it too (the built-in models), else 0.
    pub fn outputs_from(&self, state: &[f64]) -> usize {
        state.len().saturating_sub(self.outputs)
    }

    /// How many outputs the plant must send per state.
    pub fn plant_outputs(&self) -> usize {
        self.outputs
    }

    /// Reads the state `r` as the controller sees it, in place: its command
    /// into `r.s` and the model state into `r.msg.x`; an END is left as it is.
    #[inline]
    pub fn read(&mut self, r: &mut Received) {
        if !r.hdr.is_end() {
            let mut x = r.msg.x;
            r.s = self.resolve(&r.msg, &mut x);
            r.msg.x = x;
        }
    }

    /// The command at `msg.t`, and the model state in `x` (the first
    /// `n` entries). `e_I` follows the trapezoid rule over the plant's
    /// samples with the command held over each period (zero-order hold):
    /// `e_I += Δt/2 · ((y_prev − s_prev) + (y − s_prev))`.
    pub fn resolve(&mut self, msg: &StateMsg, x: &mut [f64; MAX_STATE]) -> f64 {
        let s = self.command.value(msg.t);
        let k = self.outputs;
        match self.integral.as_mut() {
            None => x[..k].copy_from_slice(&msg.x[..k]),
            Some(i) => {
                let y = msg.x[i.output];
                if let Some((t0, y0, s0)) = i.last {
                    i.value += (msg.t - t0) / 2.0 * ((y0 - s0) + (y - s0));
                }
                i.last = Some((msg.t, y, s));
                x[0] = i.value;
                x[1..=k].copy_from_slice(&msg.x[..k]);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(t: f64, y: f64) -> StateMsg {
        let mut msg = StateMsg {
            t,
            n: 2,
            ..StateMsg::default()
        };
        msg.x[0] = y;
        msg
    }

    #[test]
    fn the_plant_state_passes_through_with_the_command() {
        let mut view = PlantView::new(Command::step_deg(3.0), 3, 1, None);
        assert_eq!(view.plant_outputs(), 3);
        let mut msg = state(0.5, 0.1);
        msg.x[..3].copy_from_slice(&[1.0, 2.0, 3.0]);
        let mut x = [0.0; MAX_STATE];
        let s = view.resolve(&msg, &mut x);
        assert_eq!(s, 3f64.to_radians());
        assert_eq!(&x[..3], &[1.0, 2.0, 3.0]);
    }

    #[test]
    fn the_integral_is_the_trapezoid_of_the_tracking_error() {
        let command = Command::Step {
            amplitude: 1.0,
            start: 0.0,
        };
        let mut view = PlantView::new(command, 3, 1, Some(0.0));
        assert_eq!(view.plant_outputs(), 2);
        let mut x = [0.0; MAX_STATE];
        // y rises linearly 0 → 2 over 2 s: ∫(y − 1) dt = 0 exactly, the
        // trapezoid rule's exact case; after 1 s it is −0.5.
        for k in 0..=20 {
            let t = k as f64 * 0.1;
            view.resolve(&state(t, t), &mut x);
            assert_eq!(x[1], t, "the outputs follow e_I");
            if k == 10 {
                assert!((x[0] + 0.5).abs() < 1e-12, "e_I(1 s) = {}", x[0]);
            }
        }
        assert!(x[0].abs() < 1e-12, "e_I(2 s) = {}", x[0]);
    }

    #[test]
    fn a_lost_state_widens_the_step_not_the_error() {
        let command = Command::Step {
            amplitude: 0.0,
            start: 0.0,
        };
        let mut view = PlantView::new(command, 2, 1, Some(0.0));
        let mut x = [0.0; MAX_STATE];
        view.resolve(&state(0.0, 1.0), &mut x);
        view.resolve(&state(0.3, 1.0), &mut x);
        assert!((x[0] - 0.3).abs() < 1e-12, "{}", x[0]);
    }
}
