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

mod gap;
mod hello;
pub use gap::{
    WAIT_GAP_KIND_SHIFT, WAIT_GAP_NS_MAX, WAKE_GAP_KIND_SHIFT, WAKE_GAP_US_MAX, kind_code,
};
pub use hello::{Hello, HelloAck};

/// Capacity of every state-sized array (`x`, `x_ref`).
pub const MAX_STATE: usize = 16;
/// Capacity of every input-sized array (`u`, `u_ad`, `f`, `u_applied`, limits).
pub const MAX_INPUT: usize = 4;
/// Capacity of the named extra signals a plant may send with each state.
pub const MAX_EXTRA: usize = 8;
/// Bytes of one extra signal's name in [`Hello::extra_names`] (UTF-8, NUL padded).
pub const EXTRA_NAME_LEN: usize = 24;
/// Bytes of [`Hello::plant_id`].
pub const PLANT_ID_LEN: usize = 64;
/// Bytes of the `end_text` of [`StateMsg`] and [`ControlMsg`].
pub const END_TEXT_LEN: usize = 96;
/// Version of this protocol; a peer with another version is rejected at the handshake.
pub const PROTOCOL_VERSION: u32 = 2;
/// [`StepHeader::flags`] bit 0: the sender ends the run with this message.
pub const FLAG_END: u32 = 1;
/// [`Hello::clock_mode`] / [`HelloAck::clock_mode`] value of a lockstep run.
pub const CLOCK_LOCKSTEP: u32 = 0;
/// [`Hello::clock_mode`] / [`HelloAck::clock_mode`] value of a real-time run.
pub const CLOCK_REALTIME: u32 = 1;
/// [`Hello::clock_mode`]: the plant runs in whichever mode the controller says.
pub const CLOCK_ANY: u32 = 2;
/// [`Hello::flags`] bit 0: `u_min` / `u_max` are the plant's input limits.
pub const HELLO_HAS_LIMITS: u32 = 1;
/// [`Hello::flags`] bit 1: `u_trim` is the plant's operating-point input.
pub const HELLO_HAS_TRIM: u32 = 2;
/// `StateMsg::prev_status`: no previous tick (the first state).
pub const PREV_NONE: u32 = 0;
/// `StateMsg::prev_status`: the previous tick's control arrived in time.
pub const PREV_ON_TIME: u32 = 1;
/// `StateMsg::prev_status`: the previous tick missed its deadline (the control was held).
pub const PREV_MISSED: u32 = 2;

/// Why a sender ends the run: the `end_code` of an END [`StateMsg`] or [`ControlMsg`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum EndCode {
    /// Not an END message.
    None = 0,
    /// Every tick ran.
    Complete = 1,
    /// Stopped by a signal (Ctrl-C, SIGTERM) or by the user.
    Interrupted = 2,
    /// The closed loop left its envelope (state, input or adaptive term).
    Diverged = 3,
    /// The peer broke the protocol; `end_text` names the field.
    ProtocolViolation = 4,
    /// The sender's simulator or controller failed; `end_text` says how.
    Failed = 5,
    /// The peer stopped answering.
    PeerGone = 6,
}

impl EndCode {
    /// Every code, in wire order.
    pub const ALL: [EndCode; 7] = [
        EndCode::None,
        EndCode::Complete,
        EndCode::Interrupted,
        EndCode::Diverged,
        EndCode::ProtocolViolation,
        EndCode::Failed,
        EndCode::PeerGone,
    ];

    /// The code of wire value `v`, if defined.
    pub fn from_wire(v: u32) -> Option<EndCode> {
        EndCode::ALL.into_iter().find(|c| *c as u32 == v)
    }

    /// Its name in reports and docs.
    pub fn name(self) -> &'static str {
        match self {
            EndCode::None => "none",
            EndCode::Complete => "complete",
            EndCode::Interrupted => "interrupted",
            EndCode::Diverged => "diverged",
            EndCode::ProtocolViolation => "protocol_violation",
            EndCode::Failed => "failed",
            EndCode::PeerGone => "peer_gone",
        }
    }
}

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

/// What the plant measured at the start of a tick (432 bytes).
///
/// The plant sends what a simulator knows: its outputs, the input it actually
/// applied over the last period, and named extra signals. The command `s`
/// and (where the config asks for it) the tracking-error integral are the
/// controller's.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("mannhil::StateMsg")]
#[repr(C)]
pub struct StateMsg {
    /// Simulation time `t_k = k·h`, s.
    pub t: f64,
    /// Number of valid entries of `x` (the handshake's `n`).
    pub n: u32,
    /// Number of valid entries of `f` and `u_applied` (the handshake's `m`).
    pub m: u32,
    /// The plant's outputs `x_k` (the state, or the measured part of it); the
    /// first `n` entries are valid.
    pub x: [f64; MAX_STATE],
    /// True matched uncertainty, for logging only (0 when unknown); the first `m` entries are valid.
    pub f: [f64; MAX_INPUT],
    /// The input the plant actually applied over the previous period (after
    /// its own limits), as a deviation from trim; the first `m` entries are valid.
    pub u_applied: [f64; MAX_INPUT],
    /// Values of the extra signals named in the handshake; the first
    /// `Hello::n_extra` entries are valid.
    pub extra: [f64; MAX_EXTRA],
    /// When the plant actually woke up for this tick (`CLOCK_MONOTONIC` ns);
    /// `wake_ns − tick_time_ns` is the wake jitter.
    pub wake_ns: u64,
    /// When the plant received the control of the previous tick (0 if it
    /// missed): the controller derives the previous round trip from it.
    pub prev_control_receive_ns: u64,
    /// The longest pause the plant saw in its wait loop during the previous
    /// tick, or during all the waits since the last control came (a host
    /// stall shows up here): ns in bits 0–61, its kind in bits 62–63 (see
    /// [`StateMsg::wait_gap`]).
    pub max_gap_ns: u64,
    /// Deadline misses so far (cumulative, including the previous tick).
    pub misses: u64,
    /// Late controls discarded so far (cumulative).
    pub late_discarded: u64,
    /// Controls the plant never saw (gaps in the control `seq`: the ring
    /// overflowed), cumulative.
    pub controls_lost: u64,
    /// The previous tick's outcome: 0 none (first tick), 1 on time, 2 missed.
    pub prev_status: u32,
    /// The longest time the plant did not run while waking for this tick
    /// (an oversleep, a pause in its spin, or its previous step's time off
    /// the CPU): µs in bits 0–29, saturating, its kind in bits 30–31 (see
    /// [`StateMsg::wake_gap`]); 0 when it does not measure it.
    pub wake_gap_us: u32,
    /// On an END state: why the plant ends ([`EndCode`]); otherwise 0.
    pub end_code: u32,
    /// How long the plant's own step (its simulator's advance) took: the
    /// longest since its previous state (so a slow step survives the ticks
    /// skipped after it), ns, saturating; 0 when it does not measure it.
    pub prev_step_ns: u32,
    /// On an END state: the reason in words, UTF-8, NUL padded.
    pub end_text: [u8; END_TEXT_LEN],
}

impl Default for StateMsg {
    fn default() -> Self {
        Self {
            t: 0.0,
            n: 0,
            m: 0,
            x: [0.0; MAX_STATE],
            f: [0.0; MAX_INPUT],
            u_applied: [0.0; MAX_INPUT],
            extra: [0.0; MAX_EXTRA],
            wake_ns: 0,
            prev_control_receive_ns: 0,
            max_gap_ns: 0,
            misses: 0,
            late_discarded: 0,
            controls_lost: 0,
            prev_status: 0,
            wake_gap_us: 0,
            end_code: 0,
            prev_step_ns: 0,
            end_text: [0; END_TEXT_LEN],
        }
    }
}

impl StateMsg {
    /// Marks this state as the plant's END with `code` and `text` (truncated).
    pub fn set_end(&mut self, code: EndCode, text: &str) {
        self.end_code = code as u32;
        put_str(&mut self.end_text, text);
    }

    /// The END reason in words.
    pub fn end_text_str(&self) -> &str {
        get_str(&self.end_text)
    }
}

/// The controller's answer to one [`StateMsg`] (392 bytes).
///
/// The MANN updates run after the control is published, so the part timings
/// carried here are those of the previous step.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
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
    /// The command `s(t_k)` of the answered tick, held over the period like
    /// `u`; a plant whose model has a command input (`B_r s`) applies it.
    pub s: f64,
    /// Total control input, a deviation from trim, within the plant's limits;
    /// the first `m` entries are valid.
    pub u: [f64; MAX_INPUT],
    /// Adaptive part of the control; the first `m` entries are valid.
    pub u_ad: [f64; MAX_INPUT],
    /// Reference-model state at the start of the tick; the first `n` entries are valid.
    pub x_ref: [f64; MAX_STATE],
    /// States the controller never saw (gaps in the state `seq`), cumulative.
    pub states_lost: u64,
    /// On an END control: why the controller ends ([`EndCode`]); otherwise 0.
    pub end_code: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// On an END control: the reason in words, UTF-8, NUL padded.
    pub end_text: [u8; END_TEXT_LEN],
}

impl Default for ControlMsg {
    fn default() -> Self {
        Self {
            state_seq: 0,
            state_publish_ns: 0,
            state_receive_ns: 0,
            control_publish_ns: 0,
            prev_step_total_ns: 0,
            prev_mem_read_ns: 0,
            prev_forward_ns: 0,
            prev_mem_write_ns: 0,
            prev_nn_grad_ns: 0,
            m: 0,
            n: 0,
            s: 0.0,
            u: [0.0; MAX_INPUT],
            u_ad: [0.0; MAX_INPUT],
            x_ref: [0.0; MAX_STATE],
            states_lost: 0,
            end_code: 0,
            reserved: 0,
            end_text: [0; END_TEXT_LEN],
        }
    }
}

impl ControlMsg {
    /// Marks this control as the controller's END with `code` and `text` (truncated).
    pub fn set_end(&mut self, code: EndCode, text: &str) {
        self.end_code = code as u32;
        put_str(&mut self.end_text, text);
    }

    /// The END reason in words.
    pub fn end_text_str(&self) -> &str {
        get_str(&self.end_text)
    }
}

/// The iceoryx2 version this crate is built against, as put into [`Hello`].
pub const ICEORYX2_VERSION: &str = "0.10.0";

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
    use core::mem::{align_of, size_of};

    // Every field's offset is checked against docs/mannhil_wire.h by
    // harness/sdk/tests/wire_header.rs; the sizes here are the ones
    // docs/protocol.md states.
    #[test]
    fn sizes_and_alignments() {
        assert_eq!((size_of::<StepHeader>(), align_of::<StepHeader>()), (48, 8));
        assert_eq!((size_of::<StateMsg>(), align_of::<StateMsg>()), (432, 8));
        assert_eq!(
            (size_of::<ControlMsg>(), align_of::<ControlMsg>()),
            (392, 8)
        );
        assert_eq!((size_of::<Hello>(), align_of::<Hello>()), (408, 8));
        assert_eq!((size_of::<HelloAck>(), align_of::<HelloAck>()), (184, 8));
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
        hello.set_extra_names(["airspeed_kt", "altitude_ft"]);
        assert_eq!((hello.n_extra, hello.extra_name(1)), (2, "altitude_ft"));
        assert_eq!(HelloAck::reject("n mismatch").reason_str(), "n mismatch");
        let long = "é".repeat(100);
        let ack = HelloAck::reject(&long);
        assert_eq!(ack.reason_str().len(), 128);
        assert_eq!(ack.accepted, 0);
        let mut end = ControlMsg::default();
        end.set_end(EndCode::Diverged, &long);
        assert_eq!(end.end_text_str().len(), END_TEXT_LEN);
        assert_eq!(EndCode::from_wire(end.end_code), Some(EndCode::Diverged));
    }

    #[test]
    fn end_codes_are_their_wire_values() {
        for (i, code) in EndCode::ALL.into_iter().enumerate() {
            assert_eq!(code as u32 as usize, i, "{}", code.name());
            assert_eq!(EndCode::from_wire(i as u32), Some(code));
        }
        assert_eq!(EndCode::from_wire(EndCode::ALL.len() as u32), None);
    }
}
