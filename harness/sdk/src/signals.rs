//! SIGINT, SIGTERM and SIGHUP as a stop request that remembers which signal
//! it was, so a run stopped by `kill` or a closed terminal is not reported
//! as "Ctrl-C".

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicPtr, Ordering};

/// The signals that ask a mannhil process to stop and still write its results.
pub const STOP_SIGNALS: [i32; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

/// The first stop signal received, 0 while none.
static RECEIVED: AtomicI32 = AtomicI32::new(0);
/// The flag the handler sets; leaked from an `Arc` so it lives forever.
static FLAG: AtomicPtr<AtomicBool> = AtomicPtr::new(std::ptr::null_mut());

extern "C" fn on_signal(sig: libc::c_int) {
    // Only atomic stores: async-signal-safe.
    let _ = RECEIVED.compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst);
    let flag = FLAG.load(Ordering::SeqCst);
    if !flag.is_null() {
        // SAFETY: FLAG only ever holds a pointer leaked from an Arc, never freed.
        unsafe { (*flag).store(true, Ordering::SeqCst) };
    }
}

/// A stop flag set by any of [`STOP_SIGNALS`]; call once per process.
pub fn stop_flag() -> io::Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let leaked = Arc::into_raw(flag.clone()).cast_mut();
    // A previous flag stays leaked: a handler may be reading it right now.
    FLAG.store(leaked, Ordering::SeqCst);
    for sig in STOP_SIGNALS {
        // SAFETY: a zeroed sigaction is valid; we fill the handler and mask.
        let mut action: libc::sigaction = unsafe { std::mem::zeroed() };
        action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        // SAFETY: `action.sa_mask` is a valid sigset_t to initialise.
        unsafe { libc::sigemptyset(&mut action.sa_mask) };
        // SAFETY: installing a handler that only does atomic stores.
        if unsafe { libc::sigaction(sig, &action, std::ptr::null_mut()) } != 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(flag)
}

/// The stop signal received so far, if any.
pub fn received() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        sig => Some(sig),
    }
}

/// How a stop signal is reported, e.g. `SIGINT (Ctrl-C)` or `SIGTERM`.
pub fn describe(sig: i32) -> String {
    match sig {
        libc::SIGINT => "SIGINT (Ctrl-C)".into(),
        libc::SIGTERM => "SIGTERM".into(),
        libc::SIGHUP => "SIGHUP (the terminal closed)".into(),
        other => format!("signal {other}"),
    }
}

/// `interrupted by <signal>`, naming the signal received (or "a stop request"
/// when the flag was set some other way).
pub fn interrupted() -> String {
    match received() {
        Some(sig) => format!("interrupted by {}", describe(sig)),
        None => "interrupted by a stop request".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_signal_is_named_for_what_it_is() {
        assert_eq!(describe(libc::SIGINT), "SIGINT (Ctrl-C)");
        assert_eq!(describe(libc::SIGTERM), "SIGTERM");
        assert!(describe(libc::SIGHUP).starts_with("SIGHUP"));
        assert!(!describe(libc::SIGTERM).contains("Ctrl-C"));
        assert!(!describe(libc::SIGHUP).contains("Ctrl-C"));
    }
}
