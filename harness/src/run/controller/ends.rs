//! How a run's END messages are read and sent on the controller's side
//! (docs/protocol.md §4): the plant's END decides complete or not and keeps a
//! failure's code and words; the controller tells a plant that still
//! listens why it stops.

use super::receiver::Received;
use crate::run::error::LoopError;
use crate::run::results::Ending;
use crate::transport::ControllerEndpoint;
use crate::transport::wire::{EndCode, FLAG_END};

/// How the run ended by the plant's END state: complete only with every
/// tick run; the plant's own failure keeps its code and words.
pub fn plant_end(r: &Received, steps: u64) -> Result<Ending, LoopError> {
    match EndCode::from_wire(r.msg.end_code) {
        Some(EndCode::Complete | EndCode::None) if r.hdr.tick >= steps => Ok(Ending::Complete),
        Some(EndCode::Complete | EndCode::None | EndCode::Interrupted) => Ok(Ending::Interrupted),
        code => Err(LoopError::PlantEnded {
            code: code.unwrap_or(EndCode::Failed),
            tick: r.hdr.tick,
            text: r.msg.end_text_str().to_owned(),
        }),
    }
}

/// Tells a plant that still listens why the controller stops (best effort:
/// the plant may be gone, which is why the run ends).
pub fn send_end(endpoint: &mut ControllerEndpoint, outcome: &Result<Ending, LoopError>) {
    let (code, text) = match outcome {
        Ok(Ending::Interrupted) => (EndCode::Interrupted, crate::signals::interrupted()),
        Err(e @ (LoopError::Protocol { .. } | LoopError::NonFinite { .. })) => {
            (EndCode::ProtocolViolation, e.to_string())
        }
        _ => return,
    };
    let _ = endpoint.publish_control(|h, c| {
        h.flags = FLAG_END;
        c.set_end(code, &text);
    });
}
