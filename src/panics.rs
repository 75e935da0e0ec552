//! How the binary reports a panic: one line, no backtrace unless `RUST_BACKTRACE` asks for one.
//!
//! The libraries turn panics below their entry points into errors (`Problem::Internal` and
//! friends); [`install_quiet_hook`] keeps the default hook from printing a second, multi-line
//! report for those, and remembers where the last panic happened so the one line can say.

use std::panic::PanicHookInfo;
use std::sync::Mutex;

/// Where the most recent panic happened (`file:line:column`), for the error line.
static LAST_LOCATION: Mutex<Option<String>> = Mutex::new(None);

/// Whether the user asked for backtraces (`RUST_BACKTRACE` set and not `0`).
fn backtrace_wanted() -> bool {
    std::env::var_os("RUST_BACKTRACE").is_some_and(|v| v != "0")
}

/// Replaces the panic hook: with `RUST_BACKTRACE` set, the default report (with its backtrace)
/// is printed as usual; otherwise nothing is printed and the location is kept for
/// [`last_location`].
pub fn install_quiet_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info: &PanicHookInfo<'_>| {
        if let Ok(mut last) = LAST_LOCATION.lock() {
            *last = info.location().map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
        }
        if backtrace_wanted() && !is_broken_pipe(&panic_text(info)) {
            default(info);
        }
    }));
}

/// The message of a panic being reported.
fn panic_text(info: &PanicHookInfo<'_>) -> String {
    kinema_scene::guard::panic_message(info.payload())
}

/// Whether a panic is `print!` failing because the reader of stdout went away (`kinema info
/// | head`): not a bug, and reported by exiting quietly.
pub fn is_broken_pipe(message: &str) -> bool {
    message.starts_with("failed printing to stdout") && message.contains("Broken pipe")
}

/// Where the last panic of the process happened, if one did.
pub fn last_location() -> Option<String> {
    LAST_LOCATION.lock().ok().and_then(|l| l.clone())
}

/// The suffix for an error line that reports a caught panic: its location and how to get more.
pub fn location_note() -> String {
    match last_location() {
        Some(at) if !backtrace_wanted() => format!(" (panicked at {at}; RUST_BACKTRACE=1 shows a backtrace)"),
        Some(at) => format!(" (panicked at {at})"),
        None => String::new(),
    }
}
