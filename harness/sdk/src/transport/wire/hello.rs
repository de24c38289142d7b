//! The handshake's two messages: the plant's offer and the controller's answer.

use iceoryx2::prelude::ZeroCopySend;

use super::{
    EXTRA_NAME_LEN, ICEORYX2_VERSION, MAX_EXTRA, MAX_INPUT, PLANT_ID_LEN, get_str, put_str,
};

/// Handshake offer, plant → controller (408 bytes): what the plant is and
/// what it needs. The run's parameters come back in the [`HelloAck`].
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("mannhil::Hello")]
#[repr(C)]
pub struct Hello {
    /// The plant's [`PROTOCOL_VERSION`](super::PROTOCOL_VERSION).
    pub protocol_version: u32,
    /// Number of outputs the plant sends in `StateMsg::x`.
    pub n: u32,
    /// Plant input dimension.
    pub m: u32,
    /// [`CLOCK_LOCKSTEP`](super::CLOCK_LOCKSTEP), [`CLOCK_REALTIME`](super::CLOCK_REALTIME) or [`CLOCK_ANY`](super::CLOCK_ANY).
    pub clock_mode: u32,
    /// The tick rate the plant needs, Hz; 0 = any.
    pub rate_hz: f64,
    /// The run id.
    pub run_id: u64,
    /// The plant's iceoryx2 version, e.g. `"0.10.0"`, NUL padded.
    pub iceoryx2_version: [u8; 16],
    /// [`HELLO_HAS_LIMITS`](super::HELLO_HAS_LIMITS) | [`HELLO_HAS_TRIM`](super::HELLO_HAS_TRIM).
    pub flags: u32,
    /// Number of valid `extra_names` (and `StateMsg::extra` values).
    pub n_extra: u32,
    /// The operating-point input the plant adds to every `u` (information).
    pub u_trim: [f64; MAX_INPUT],
    /// Lower input limits, as deviations from trim (with [`HELLO_HAS_LIMITS`](super::HELLO_HAS_LIMITS)).
    pub u_min: [f64; MAX_INPUT],
    /// Upper input limits, as deviations from trim (with [`HELLO_HAS_LIMITS`](super::HELLO_HAS_LIMITS)).
    pub u_max: [f64; MAX_INPUT],
    /// What the plant is, e.g. `"mannhil-b747 example=1 substeps=10"`,
    /// compared with the config's `plant.id` when that is set; NUL padded.
    pub plant_id: [u8; PLANT_ID_LEN],
    /// Names of the extra signals (their columns in `trajectory.csv`), NUL padded.
    pub extra_names: [[u8; EXTRA_NAME_LEN]; MAX_EXTRA],
}

impl Default for Hello {
    fn default() -> Self {
        Self {
            protocol_version: 0,
            n: 0,
            m: 0,
            clock_mode: 0,
            rate_hz: 0.0,
            run_id: 0,
            iceoryx2_version: [0; 16],
            flags: 0,
            n_extra: 0,
            u_trim: [0.0; MAX_INPUT],
            u_min: [0.0; MAX_INPUT],
            u_max: [0.0; MAX_INPUT],
            plant_id: [0; PLANT_ID_LEN],
            extra_names: [[0; EXTRA_NAME_LEN]; MAX_EXTRA],
        }
    }
}

/// Handshake answer, controller → plant (184 bytes): accepted with the
/// run's parameters, or refused with the reason.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("mannhil::HelloAck")]
#[repr(C)]
pub struct HelloAck {
    /// 1 if the controller accepts the run, 0 otherwise.
    pub accepted: u32,
    /// The run's clock: [`CLOCK_LOCKSTEP`](super::CLOCK_LOCKSTEP) or [`CLOCK_REALTIME`](super::CLOCK_REALTIME).
    pub clock_mode: u32,
    /// The tick rate, Hz.
    pub rate_hz: f64,
    /// The control period `h`, ns.
    pub period_ns: u64,
    /// How long after its tick a control must arrive to be on time, ns.
    pub deadline_ns: u64,
    /// The number of ticks of the run.
    pub steps: u64,
    /// The silence after which a peer counts as gone, ns.
    pub peer_timeout_ns: u64,
    /// The outputs the controller expects per state (`n`) and the inputs it sends (`m`).
    pub n: u32,
    /// See `n`.
    pub m: u32,
    /// Why the run was refused, UTF-8, NUL padded (truncated at 128 bytes).
    pub reason: [u8; 128],
}

impl Default for HelloAck {
    fn default() -> Self {
        Self {
            accepted: 0,
            clock_mode: 0,
            rate_hz: 0.0,
            period_ns: 0,
            deadline_ns: 0,
            steps: 0,
            peer_timeout_ns: 0,
            n: 0,
            m: 0,
            reason: [0; 128],
        }
    }
}

impl HelloAck {
    /// A rejection; `reason` is truncated to 128 bytes at a char boundary.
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

impl Hello {
    /// The iceoryx2 version field as text.
    pub fn iceoryx2_version_str(&self) -> &str {
        get_str(&self.iceoryx2_version)
    }

    /// Sets the iceoryx2 version field to [`ICEORYX2_VERSION`].
    pub fn set_iceoryx2_version(&mut self) {
        put_str(&mut self.iceoryx2_version, ICEORYX2_VERSION);
    }

    /// The plant id as text.
    pub fn plant_id_str(&self) -> &str {
        get_str(&self.plant_id)
    }

    /// Sets the plant id (truncated to [`PLANT_ID_LEN`](super::PLANT_ID_LEN) bytes).
    pub fn set_plant_id(&mut self, id: &str) {
        put_str(&mut self.plant_id, id);
    }

    /// Names the extra signals (at most [`MAX_EXTRA`](super::MAX_EXTRA), each truncated to
    /// [`EXTRA_NAME_LEN`](super::EXTRA_NAME_LEN) bytes) and sets `n_extra`.
    pub fn set_extra_names<'a>(&mut self, names: impl IntoIterator<Item = &'a str>) {
        let mut count = 0;
        for (slot, name) in self.extra_names.iter_mut().zip(names) {
            put_str(slot, name);
            count += 1;
        }
        self.n_extra = count;
    }

    /// The name of extra signal `i`.
    pub fn extra_name(&self, i: usize) -> &str {
        get_str(&self.extra_names[i])
    }
}
