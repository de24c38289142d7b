//! Decoding and checking wire messages from untrusted bytes: a peer (the
//! Python plant, a C simulator) may send anything. Every rejection names the
//! message, the field, its value and what it must be.

use super::wire::{
    CLOCK_LOCKSTEP, CLOCK_REALTIME, ControlMsg, FLAG_END, Hello, HelloAck, MAX_INPUT, MAX_STATE,
    PROTOCOL_VERSION, StateMsg, StepHeader,
};

/// Why a message was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}.{field} = {value}: {requirement}")]
pub struct WireError {
    /// The message type, e.g. `Hello`.
    pub message: &'static str,
    /// The field, e.g. `n`.
    pub field: &'static str,
    /// The value received.
    pub value: String,
    /// What it must be.
    pub requirement: String,
}

fn reject(
    message: &'static str,
    field: &'static str,
    value: impl ToString,
    requirement: impl Into<String>,
) -> WireError {
    WireError {
        message,
        field,
        value: value.to_string(),
        requirement: requirement.into(),
    }
}

/// A wire type every bit pattern of which is a valid value (integers, floats
/// and arrays of them, no padding), so it can be read from any bytes.
///
/// # Safety
/// Implement only for `#[repr(C)]` types of such fields without padding.
pub unsafe trait Plain: Copy + 'static {
    /// The type's name in errors.
    const NAME: &'static str;
}

// SAFETY: each is #[repr(C)] of u32/u64/f64/u8 arrays without padding
// (the layout tests in wire.rs and harness/tests/wire_header.rs check it).
unsafe impl Plain for StepHeader {
    const NAME: &'static str = "StepHeader";
}
// SAFETY: as above.
unsafe impl Plain for StateMsg {
    const NAME: &'static str = "StateMsg";
}
// SAFETY: as above.
unsafe impl Plain for ControlMsg {
    const NAME: &'static str = "ControlMsg";
}
// SAFETY: as above.
unsafe impl Plain for Hello {
    const NAME: &'static str = "Hello";
}
// SAFETY: as above.
unsafe impl Plain for HelloAck {
    const NAME: &'static str = "HelloAck";
}

/// Reads a `T` from exactly `size_of::<T>()` bytes (any alignment).
pub fn from_bytes<T: Plain>(bytes: &[u8]) -> Result<T, WireError> {
    let size = size_of::<T>();
    if bytes.len() != size {
        return Err(reject(
            T::NAME,
            "(length)",
            bytes.len(),
            format!("must be {size} bytes"),
        ));
    }
    // SAFETY: `bytes` holds size_of::<T>() bytes and every bit pattern is a valid T (Plain).
    Ok(unsafe { bytes.as_ptr().cast::<T>().read_unaligned() })
}

fn finite(message: &'static str, field: &'static str, values: &[f64]) -> Result<(), WireError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(reject(
            message,
            field,
            format!("[{i}] {}", values[i]),
            "must be finite",
        )),
    }
}

fn equal(message: &'static str, field: &'static str, got: u64, want: u64) -> Result<(), WireError> {
    if got == want {
        Ok(())
    } else {
        Err(reject(message, field, got, format!("must be {want}")))
    }
}

fn utf8(message: &'static str, field: &'static str, bytes: &[u8]) -> Result<(), WireError> {
    let len = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    if bytes[len..].iter().any(|&b| b != 0) {
        return Err(reject(
            message,
            field,
            format!("{bytes:?}"),
            "must be NUL padded",
        ));
    }
    core::str::from_utf8(&bytes[..len]).map(drop).map_err(|e| {
        reject(
            message,
            field,
            format!("{:?}", &bytes[..len]),
            format!("must be UTF-8 ({e})"),
        )
    })
}

impl StepHeader {
    /// Checks the header of a message of run `run_id`.
    pub fn check(&self, run_id: u64) -> Result<(), WireError> {
        const M: &str = "StepHeader";
        equal(
            M,
            "protocol_version",
            self.protocol_version.into(),
            PROTOCOL_VERSION.into(),
        )?;
        equal(M, "run_id", self.run_id, run_id)?;
        if self.flags & !FLAG_END != 0 {
            return Err(reject(
                M,
                "flags",
                self.flags,
                format!("only bit FLAG_END = {FLAG_END} is defined"),
            ));
        }
        Ok(())
    }
}

impl StateMsg {
    /// Checks a state of a plant with `n` states and `m` inputs.
    pub fn check(&self, n: u32, m: u32) -> Result<(), WireError> {
        const M: &str = "StateMsg";
        equal(M, "n", self.n.into(), n.into())?;
        equal(M, "m", self.m.into(), m.into())?;
        let (n, m) = (self.n as usize, self.m as usize);
        if n > MAX_STATE || m > MAX_INPUT {
            return Err(reject(
                M,
                "n",
                n,
                format!("must be <= {MAX_STATE} (and m <= {MAX_INPUT})"),
            ));
        }
        finite(M, "t", &[self.t])?;
        finite(M, "s", &[self.s])?;
        finite(M, "x", &self.x[..n])?;
        finite(M, "f", &self.f[..m])?;
        if self.prev_status > 2 {
            return Err(reject(
                M,
                "prev_status",
                self.prev_status,
                "must be 0 (none), 1 (on time) or 2 (missed)",
            ));
        }
        Ok(())
    }
}

impl ControlMsg {
    /// Checks a control for a plant with `n` states and `m` inputs.
    pub fn check(&self, n: u32, m: u32) -> Result<(), WireError> {
        const M: &str = "ControlMsg";
        equal(M, "n", self.n.into(), n.into())?;
        equal(M, "m", self.m.into(), m.into())?;
        let (n, m) = (self.n as usize, self.m as usize);
        if n > MAX_STATE || m > MAX_INPUT {
            return Err(reject(
                M,
                "n",
                n,
                format!("must be <= {MAX_STATE} (and m <= {MAX_INPUT})"),
            ));
        }
        finite(M, "u", &self.u[..m])?;
        finite(M, "u_ad", &self.u_ad[..m])?;
        finite(M, "x_ref", &self.x_ref[..n])
    }
}

impl Hello {
    /// Checks the offer on its own (before comparing it with the controller's).
    pub fn check(&self) -> Result<(), WireError> {
        const M: &str = "Hello";
        equal(
            M,
            "protocol_version",
            self.protocol_version.into(),
            PROTOCOL_VERSION.into(),
        )?;
        for (field, value, max) in [("n", self.n, MAX_STATE), ("m", self.m, MAX_INPUT)] {
            if value == 0 || value as usize > max {
                return Err(reject(M, field, value, format!("must be in 1..={max}")));
            }
        }
        if self.clock_mode != CLOCK_LOCKSTEP && self.clock_mode != CLOCK_REALTIME {
            return Err(reject(
                M,
                "clock_mode",
                self.clock_mode,
                format!("must be {CLOCK_LOCKSTEP} (lockstep) or {CLOCK_REALTIME} (realtime)"),
            ));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(reject(M, "rate_hz", self.rate_hz, "must be finite and > 0"));
        }
        utf8(M, "iceoryx2_version", &self.iceoryx2_version)
    }
}

impl HelloAck {
    /// Checks the controller's answer.
    pub fn check(&self) -> Result<(), WireError> {
        const M: &str = "HelloAck";
        if self.accepted > 1 {
            return Err(reject(M, "accepted", self.accepted, "must be 0 or 1"));
        }
        utf8(M, "reason", &self.reason)
    }
}
