//! A closed output (`mannhil … | head`) ends any command quietly, with exit 0.
//!
//! Rust ignores SIGPIPE, so a write to a pipe whose reader is gone fails with
//! EPIPE, and `print!` / `eprint!` panic on it. The panic hook recognises that
//! panic and prints nothing; `main` catches it after the unwinding (which still
//! removes temporary directories, e.g. an unpacked FMU) and exits 0.
//!
//! SIGPIPE is not reset to its default: a parent killed by it would end
//! without its report, also when a write to a child's pipe fails.

use std::any::Any;
use std::panic::PanicHookInfo;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a print failed because its reader was gone.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Installs the panic hook: a failed print to a closed stdout or stderr is
/// noted and kept quiet; every other panic is reported as before.
pub fn install() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info: &PanicHookInfo<'_>| {
        if is_closed_output(info.payload()) {
            CLOSED.store(true, Ordering::SeqCst);
        } else {
            default(info);
        }
    }));
}

/// Whether a print failed because its reader was gone: a panic after that
/// ends the command with exit 0 (README, exit codes).
pub fn closed() -> bool {
    CLOSED.load(Ordering::SeqCst)
}

/// Whether `payload` is the standard library's print panic for a stream
/// whose reader is gone (checked on the stream itself, not by the message alone).
fn is_closed_output(payload: &(dyn Any + Send)) -> bool {
    let message = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("");
    let fd = if message.starts_with("failed printing to stdout") {
        libc::STDOUT_FILENO
    } else if message.starts_with("failed printing to stderr") {
        libc::STDERR_FILENO
    } else {
        return false;
    };
    reader_gone(fd)
}

/// Whether `fd` is a pipe or socket whose other end is closed (POLLERR or POLLHUP).
fn reader_gone(fd: libc::c_int) -> bool {
    let mut poll = libc::pollfd {
        fd,
        events: libc::POLLOUT,
        revents: 0,
    };
    // SAFETY: one valid pollfd, no timeout.
    let ready = unsafe { libc::poll(&mut poll, 1, 0) };
    ready == 1 && poll.revents & (libc::POLLERR | libc::POLLHUP) != 0
}
