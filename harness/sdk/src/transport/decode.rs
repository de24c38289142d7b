//! Decoding and checking wire messages from untrusted bytes: a peer (the
//! Python plant, a C simulator) may send anything. Every rejection names the
//! message, the field, its value and what it must be.

use super::wire::{
    CLOCK_ANY, CLOCK_LOCKSTEP, CLOCK_REALTIME, ControlMsg, EndCode, FLAG_END, HELLO_HAS_LIMITS,
    HELLO_HAS_TRIM, Hello, HelloAck, MAX_EXTRA, MAX_INPUT, MAX_STATE, PROTOCOL_VERSION, StateMsg,
    StepHeader,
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

fn end_code(message: &'static str, code: u32, text: &[u8]) -> Result<(), WireError> {
    if EndCode::from_wire(code).is_none() {
        return Err(reject(
            message,
            "end_code",
            code,
            format!("must be < {} (docs/protocol.md §2)", EndCode::ALL.len()),
        ));
    }
    utf8(message, "end_text", text)
}

fn dims(message: &'static str, n: u32, m: u32) -> Result<(usize, usize), WireError> {
    if n as usize > MAX_STATE || m as usize > MAX_INPUT {
        return Err(reject(
            message,
            "n",
            n,
            format!("must be <= {MAX_STATE} (and m <= {MAX_INPUT})"),
        ));
    }
    Ok((n as usize, m as usize))
}

impl StateMsg {
    /// Checks a state of a plant with `n` outputs, `m` inputs and `n_extra`
    /// extra signals.
    pub fn check(&self, n: u32, m: u32, n_extra: u32) -> Result<(), WireError> {
        const M: &str = "StateMsg";
        equal(M, "n", self.n.into(), n.into())?;
        equal(M, "m", self.m.into(), m.into())?;
        let (n, m) = dims(M, self.n, self.m)?;
        finite(M, "t", &[self.t])?;
        finite(M, "x", &self.x[..n])?;
        finite(M, "f", &self.f[..m])?;
        finite(M, "u_applied", &self.u_applied[..m])?;
        finite(M, "extra", &self.extra[..(n_extra as usize).min(MAX_EXTRA)])?;
        if self.prev_status > 2 {
            return Err(reject(
                M,
                "prev_status",
                self.prev_status,
                "must be 0 (none), 1 (on time) or 2 (missed)",
            ));
        }
        end_code(M, self.end_code, &self.end_text)
    }
}

impl ControlMsg {
    /// Checks a control for a plant with `n` states and `m` inputs.
    pub fn check(&self, n: u32, m: u32) -> Result<(), WireError> {
        const M: &str = "ControlMsg";
        equal(M, "n", self.n.into(), n.into())?;
        equal(M, "m", self.m.into(), m.into())?;
        let (n, m) = dims(M, self.n, self.m)?;
        finite(M, "s", &[self.s])?;
        finite(M, "u", &self.u[..m])?;
        finite(M, "u_ad", &self.u_ad[..m])?;
        finite(M, "x_ref", &self.x_ref[..n])?;
        end_code(M, self.end_code, &self.end_text)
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
        if ![CLOCK_LOCKSTEP, CLOCK_REALTIME, CLOCK_ANY].contains(&self.clock_mode) {
            return Err(reject(
                M,
                "clock_mode",
                self.clock_mode,
                format!(
                    "must be {CLOCK_LOCKSTEP} (lockstep), {CLOCK_REALTIME} (realtime) or {CLOCK_ANY} (any)"
                ),
            ));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz >= 0.0) {
            return Err(reject(
                M,
                "rate_hz",
                self.rate_hz,
                "must be finite and >= 0 (0 = any)",
            ));
        }
        utf8(M, "iceoryx2_version", &self.iceoryx2_version)?;
        self.check_operating_point()?;
        utf8(M, "plant_id", &self.plant_id)?;
        self.check_extras()
    }

    fn check_operating_point(&self) -> Result<(), WireError> {
        const M: &str = "Hello";
        if self.flags & !(HELLO_HAS_LIMITS | HELLO_HAS_TRIM) != 0 {
            return Err(reject(
                M,
                "flags",
                self.flags,
                "only bits 0 (limits) and 1 (trim) are defined",
            ));
        }
        let m = self.m as usize;
        finite(M, "u_trim", &self.u_trim[..m])?;
        if self.flags & HELLO_HAS_LIMITS == 0 {
            return Ok(());
        }
        finite(M, "u_min", &self.u_min[..m])?;
        finite(M, "u_max", &self.u_max[..m])?;
        match (0..m).find(|&i| self.u_min[i] >= self.u_max[i]) {
            None => Ok(()),
            Some(i) => Err(reject(
                M,
                "u_min",
                format!("[{i}] {} (u_max[{i}] = {})", self.u_min[i], self.u_max[i]),
                "must be below u_max",
            )),
        }
    }

    fn check_extras(&self) -> Result<(), WireError> {
        const M: &str = "Hello";
        if self.n_extra as usize > MAX_EXTRA {
            return Err(reject(
                M,
                "n_extra",
                self.n_extra,
                format!("must be <= {MAX_EXTRA}"),
            ));
        }
        for i in 0..self.n_extra as usize {
            utf8(M, "extra_names", &self.extra_names[i])?;
            if self.extra_name(i).is_empty() {
                return Err(reject(
                    M,
                    "extra_names",
                    format!("[{i}] \"\""),
                    "must not be empty",
                ));
            }
        }
        Ok(())
    }
}

impl HelloAck {
    /// Checks the controller's answer.
    pub fn check(&self) -> Result<(), WireError> {
        const M: &str = "HelloAck";
        if self.accepted > 1 {
            return Err(reject(M, "accepted", self.accepted, "must be 0 or 1"));
        }
        utf8(M, "reason", &self.reason)?;
        if self.accepted == 0 {
            return Ok(());
        }
        if self.clock_mode != CLOCK_LOCKSTEP && self.clock_mode != CLOCK_REALTIME {
            return Err(reject(M, "clock_mode", self.clock_mode, "must be 0 or 1"));
        }
        if self.period_ns == 0 || self.deadline_ns == 0 {
            return Err(reject(
                M,
                "period_ns",
                self.period_ns,
                "must be > 0 (and deadline_ns too)",
            ));
        }
        let (n, m) = dims(M, self.n, self.m)?;
        if n == 0 || m == 0 {
            return Err(reject(M, "n", n, "must be >= 1 (and m too)"));
        }
        Ok(())
    }
}
