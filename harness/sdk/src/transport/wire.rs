//! The mannhil wire protocol: the fixed-layout messages the plant and the
//! controller exchange through iceoryx2 shared memory.
//!
//! Every type is `#[repr(C)]`, contains only integers, floats and fixed arrays,
//! has no implicit padding and carries an explicit iceoryx2 type name, so a C or
//! Python peer can declare the same structs and open the same services. All
//! times are `CLOCK_MONOTONIC` nanoseconds; all integers are native-endian (the
//! peers share one host).
//!
//! | service        | user header    | payload      | direction             |
//! |----------------|----------------|--------------|-----------------------|
//! | `state`        | [`StepHeader`] | [`StateMsg`]   | plant → controller  |
//! | `control`      | [`StepHeader`] | [`ControlMsg`] | controller → plant  |
//! | `hello`        | none           | [`Hello`]      | plant → controller  |
//! | `hello_ack`    | none           | [`HelloAck`]   | controller → plant  |

use iceoryx2::prelude::ZeroCopySend;

/// Capacity of every state-sized array (`x`, `x_ref`).
pub const MAX_STATE: usize = 16;
/// Capacity of every input-sized array (`u`, `u_ad`, `f`).
pub const MAX_INPUT: usize = 4;
/// Version of this protocol; a peer with another version is rejected at the handshake.
pub const PROTOCOL_VERSION: u32 = 1;
/// [`StepHeader::flags`] bit 0: the sender ends the run with this message.
pub const FLAG_END: u32 = 1;
/// [`Hello::clock_mode`] value of a lockstep run.
pub const CLOCK_LOCKSTEP: u32 = 0;
/// [`Hello::clock_mode`] value of a real-time run.
pub const CLOCK_REALTIME: u32 = 1;
/// `StateMsg::prev_status`: no previous tick (the first state).
pub const PREV_NONE: u32 = 0;
/// `StateMsg::prev_status`: the previous tick's control arrived in time.
pub const PREV_ON_TIME: u32 = 1;
/// `StateMsg::prev_status`: the previous tick missed its deadline (the control was held).
pub const PREV_MISSED: u32 = 2;

/// User header of every `state` and `control` sample (48 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("mannhil::StepHeader")]
#[repr(C)]
pub struct StepHeader {
    /// Always [`PROTOCOL_VERSION`].
    pub protocol_version: u32,
    /// Bit set; see [`FLAG_END`].
    pub flags: u32,
    /// The run this message belongs to.
    pub run_id: u64,
    /// Per-publisher sequence number, starting at 0, +1 per message.
    pub seq: u64,
    /// Index of the plant tick the message belongs to.
    pub tick: u64,
    /// Scheduled `CLOCK_MONOTONIC` time of that tick.
    pub tick_time_ns: u64,
    /// `CLOCK_MONOTONIC` time just before the sample was sent.
    pub publish_ns: u64,
}

impl StepHeader {
    /// Whether the sender ends the run with this message.
    pub fn is_end(&self) -> bool {
        self.flags & FLAG_END != 0
    }
}

/// The plant's state at the start of a tick (232 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("mannhil::StateMsg")]
#[repr(C)]
pub struct StateMsg {
    /// Simulation time in seconds.
    pub t: f64,
    /// The command signal.
    pub s: f64,
    /// Number of valid entries of `x`.
    pub n: u32,
    /// Number of valid entries of `f`.
    pub m: u32,
    /// Plant state; the first `n` entries are valid.
    pub x: [f64; MAX_STATE],
    /// True matched uncertainty, for logging only; the first `m` entries are valid.
    pub f: [f64; MAX_INPUT],
    /// When the plant actually woke up for this tick (`CLOCK_MONOTONIC` ns);
    /// `wake_ns − tick_time_ns` is the wake jitter.
    pub wake_ns: u64,
    /// When the plant received the control of the previous tick (0 if it
    /// missed): the controller derives the previous round trip from it.
    pub prev_control_receive_ns: u64,
    /// The longest pause the plant saw in its wait loop during the previous
    /// tick, or during all the waits since the last control came, ns (a host
    /// stall shows up here).
    pub max_gap_ns: u64,
    /// Deadline misses so far (cumulative, including the previous tick).
    pub misses: u64,
    /// Late controls discarded so far (cumulative).
    pub late_discarded: u64,
    /// The previous tick's outcome: 0 none (first tick), 1 on time, 2 missed.
    pub prev_status: u32,
    /// The longest time the plant did not run while waking for this tick
    /// (an oversleep or a pause in its spin), µs, saturating; 0 when it does
    /// not measure it.
    pub wake_gap_us: u32,
}

/// The controller's answer to one [`StateMsg`] (272 bytes).
///
/// The MANN updates run after the control is published, so the part timings
/// carried here are those of the previous step.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("mannhil::ControlMsg")]
#[repr(C)]
pub struct ControlMsg {
    /// `seq` of the state this control answers.
    pub state_seq: u64,
    /// `publish_ns` of that state, echoed.
    pub state_publish_ns: u64,
    /// When the controller received that state.
    pub state_receive_ns: u64,
    /// When this control was published (equal to the header's `publish_ns`).
    pub control_publish_ns: u64,
    /// Step total of the previous step.
    pub prev_step_total_ns: u64,
    /// Memory-read time of the previous step.
    pub prev_mem_read_ns: u64,
    /// Forward-pass time of the previous step.
    pub prev_forward_ns: u64,
    /// Memory-write time of the previous step.
    pub prev_mem_write_ns: u64,
    /// Weight-update time of the previous step.
    pub prev_nn_grad_ns: u64,
    /// Number of valid entries of `u` and `u_ad`.
    pub m: u32,
    /// Number of valid entries of `x_ref`.
    pub n: u32,
    /// Total control input; the first `m` entries are valid.
    pub u: [f64; MAX_INPUT],
    /// Adaptive part of the control; the first `m` entries are valid.
    pub u_ad: [f64; MAX_INPUT],
    /// Reference-model state at the start of the tick; the first `n` entries are valid.
    pub x_ref: [f64; MAX_STATE],
}

/// Handshake offer, plant → controller (48 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("mannhil::Hello")]
#[repr(C)]
pub struct Hello {
    /// The plant's [`PROTOCOL_VERSION`].
    pub protocol_version: u32,
    /// Plant state dimension.
    pub n: u32,
    /// Plant input dimension.
    pub m: u32,
    /// [`CLOCK_LOCKSTEP`] or [`CLOCK_REALTIME`].
    pub clock_mode: u32,
    /// Tick rate in Hz.
    pub rate_hz: f64,
    /// The run id.
    pub run_id: u64,
    /// The plant's iceoryx2 version, e.g. `"0.10.0"`, NUL padded.
    pub iceoryx2_version: [u8; 16],
}

/// Handshake answer, controller → plant (124 bytes).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("mannhil::HelloAck")]
#[repr(C)]
pub struct HelloAck {
    /// 1 if the controller accepts the run, 0 otherwise.
    pub accepted: u32,
    /// Why the run was rejected, UTF-8, NUL padded.
    pub reason: [u8; 120],
}

impl Default for HelloAck {
    fn default() -> Self {
        Self {
            accepted: 0,
            reason: [0; 120],
        }
    }
}

impl HelloAck {
    /// An acceptance.
    pub fn accept() -> Self {
        Self {
            accepted: 1,
            ..Self::default()
        }
    }

    /// A rejection; `reason` is truncated to 120 bytes at a char boundary.
    pub fn reject(reason: &str) -> Self {
        let mut ack = Self::default();
        put_str(&mut ack.reason, reason);
        ack
    }

    /// The rejection reason as text.
    pub fn reason_str(&self) -> &str {
        get_str(&self.reason)
    }
}

/// The iceoryx2 version this crate is built against, as put into [`Hello`].
pub const ICEORYX2_VERSION: &str = "0.10.0";

impl Hello {
    /// The iceoryx2 version field as text.
    pub fn iceoryx2_version_str(&self) -> &str {
        get_str(&self.iceoryx2_version)
    }

    /// Sets the iceoryx2 version field to [`ICEORYX2_VERSION`].
    pub fn set_iceoryx2_version(&mut self) {
        put_str(&mut self.iceoryx2_version, ICEORYX2_VERSION);
    }
}

fn put_str(dst: &mut [u8], src: &str) {
    let mut len = src.len().min(dst.len());
    while !src.is_char_boundary(len) {
        len -= 1;
    }
    dst.fill(0);
    dst[..len].copy_from_slice(&src.as_bytes()[..len]);
}

fn get_str(src: &[u8]) -> &str {
    let len = src.iter().position(|&b| b == 0).unwrap_or(src.len());
    core::str::from_utf8(&src[..len]).unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, offset_of, size_of};

    #[test]
    fn step_header_layout() {
        assert_eq!(size_of::<StepHeader>(), 48);
        assert_eq!(align_of::<StepHeader>(), 8);
        assert_eq!(offset_of!(StepHeader, protocol_version), 0);
        assert_eq!(offset_of!(StepHeader, flags), 4);
        assert_eq!(offset_of!(StepHeader, run_id), 8);
        assert_eq!(offset_of!(StepHeader, seq), 16);
        assert_eq!(offset_of!(StepHeader, tick), 24);
        assert_eq!(offset_of!(StepHeader, tick_time_ns), 32);
        assert_eq!(offset_of!(StepHeader, publish_ns), 40);
    }

    #[test]
    fn state_layout() {
        assert_eq!(size_of::<StateMsg>(), 232);
        assert_eq!(align_of::<StateMsg>(), 8);
        assert_eq!(offset_of!(StateMsg, t), 0);
        assert_eq!(offset_of!(StateMsg, s), 8);
        assert_eq!(offset_of!(StateMsg, n), 16);
        assert_eq!(offset_of!(StateMsg, m), 20);
        assert_eq!(offset_of!(StateMsg, x), 24);
        assert_eq!(offset_of!(StateMsg, f), 152);
        assert_eq!(offset_of!(StateMsg, wake_ns), 184);
        assert_eq!(offset_of!(StateMsg, prev_control_receive_ns), 192);
        assert_eq!(offset_of!(StateMsg, max_gap_ns), 200);
        assert_eq!(offset_of!(StateMsg, misses), 208);
        assert_eq!(offset_of!(StateMsg, late_discarded), 216);
        assert_eq!(offset_of!(StateMsg, prev_status), 224);
        assert_eq!(offset_of!(StateMsg, wake_gap_us), 228);
    }

    #[test]
    fn control_layout() {
        assert_eq!(size_of::<ControlMsg>(), 272);
        assert_eq!(align_of::<ControlMsg>(), 8);
        assert_eq!(offset_of!(ControlMsg, state_seq), 0);
        assert_eq!(offset_of!(ControlMsg, state_publish_ns), 8);
        assert_eq!(offset_of!(ControlMsg, state_receive_ns), 16);
        assert_eq!(offset_of!(ControlMsg, control_publish_ns), 24);
        assert_eq!(offset_of!(ControlMsg, prev_step_total_ns), 32);
        assert_eq!(offset_of!(ControlMsg, prev_mem_read_ns), 40);
        assert_eq!(offset_of!(ControlMsg, prev_forward_ns), 48);
        assert_eq!(offset_of!(ControlMsg, prev_mem_write_ns), 56);
        assert_eq!(offset_of!(ControlMsg, prev_nn_grad_ns), 64);
        assert_eq!(offset_of!(ControlMsg, m), 72);
        assert_eq!(offset_of!(ControlMsg, n), 76);
        assert_eq!(offset_of!(ControlMsg, u), 80);
        assert_eq!(offset_of!(ControlMsg, u_ad), 112);
        assert_eq!(offset_of!(ControlMsg, x_ref), 144);
    }

    #[test]
    fn hello_layout() {
        assert_eq!(size_of::<Hello>(), 48);
        assert_eq!(align_of::<Hello>(), 8);
        assert_eq!(offset_of!(Hello, protocol_version), 0);
        assert_eq!(offset_of!(Hello, n), 4);
        assert_eq!(offset_of!(Hello, m), 8);
        assert_eq!(offset_of!(Hello, clock_mode), 12);
        assert_eq!(offset_of!(Hello, rate_hz), 16);
        assert_eq!(offset_of!(Hello, run_id), 24);
        assert_eq!(offset_of!(Hello, iceoryx2_version), 32);
        assert_eq!(size_of::<HelloAck>(), 124);
        assert_eq!(align_of::<HelloAck>(), 4);
        assert_eq!(offset_of!(HelloAck, accepted), 0);
        assert_eq!(offset_of!(HelloAck, reason), 4);
    }

    #[test]
    fn type_names_are_explicit() {
        // SAFETY: `type_name` is only unsafe to implement, calling it is sound.
        unsafe {
            assert_eq!(StepHeader::type_name(), "mannhil::StepHeader");
            assert_eq!(StateMsg::type_name(), "mannhil::StateMsg");
            assert_eq!(ControlMsg::type_name(), "mannhil::ControlMsg");
            assert_eq!(Hello::type_name(), "mannhil::Hello");
            assert_eq!(HelloAck::type_name(), "mannhil::HelloAck");
        }
    }

    #[test]
    fn strings_round_trip_and_truncate() {
        let mut hello = Hello::default();
        hello.set_iceoryx2_version();
        assert_eq!(hello.iceoryx2_version_str(), "0.10.0");
        assert_eq!(HelloAck::reject("n mismatch").reason_str(), "n mismatch");
        let long = "é".repeat(100);
        let ack = HelloAck::reject(&long);
        assert_eq!(ack.reason_str().len(), 120);
        assert_eq!(ack.accepted, 0);
        assert_eq!(HelloAck::accept().accepted, 1);
    }
}
