//! The FMU's log messages: the `fmi` crate forwards every FMU log callback to
//! the `log` facade; this logger keeps the last message and prints nothing.
//! A failed call's error carries the message; a call that returns `Warning`
//! prints it (`instance::report_warning`), so each is printed once.

use std::sync::Mutex;

/// The `log` targets/modules the `fmi` crate uses for FMU callbacks.
const FMU_MODULES: [&str; 2] = ["fmu", "logger"];

static LAST: Mutex<String> = Mutex::new(String::new());

struct Capture;

static CAPTURE: Capture = Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }

    fn log(&self, record: &log::Record<'_>) {
        if !record
            .module_path()
            .is_some_and(|m| FMU_MODULES.contains(&m))
        {
            return;
        }
        if let Ok(mut last) = LAST.lock() {
            *last = format!("{}", record.args());
        }
    }

    fn flush(&self) {}
}

/// Installs the capturing logger (once per process; a no-op when another
/// logger was installed first, in which case messages go there).
pub fn install() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// Takes the FMU's last log message (empty when it logged nothing since).
pub fn take_last() -> String {
    LAST.lock()
        .map(|mut l| std::mem::take(&mut *l))
        .unwrap_or_default()
}
