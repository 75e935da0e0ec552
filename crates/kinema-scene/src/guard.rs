//! The last line of defence: a panic below a public entry point (in Kinema or in a library it
//! calls) becomes an error value instead of taking the process down.
//!
//! This is a net, not the fix: every panic it catches is a bug, and the tests check that no
//! input reaches it (an [`crate::Problem::Internal`] error fails them).

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f`; a panic inside it becomes `Err(message)`, the panic's own message.
///
/// `f` is treated as unwind-safe: entry points pass only shared borrows of their inputs in, and
/// whatever `f` built is dropped with the panic, so no half-updated value is visible afterwards.
/// The panic hook still runs (a binary that wants one line per error installs a quiet hook).
///
/// # Errors
/// The panic's message when `f` panics.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| panic_message(payload.as_ref()))
}

/// The text of a panic payload (`panic!("...")` with or without arguments); a fixed text for
/// payloads of other types.
#[must_use]
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic with a non-text payload".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panics_become_their_message() {
        assert_eq!(catch_panic(|| 7), Ok(7));
        let none: Option<u8> = std::hint::black_box(None);
        let err = catch_panic(|| none.expect("a value")).unwrap_err();
        assert_eq!(err, "a value");
        let n = 3;
        assert_eq!(catch_panic(|| -> u8 { panic!("bad {n}") }).unwrap_err(), "bad 3");
        assert_eq!(catch_panic(|| std::panic::panic_any(5u32)).unwrap_err(), "a panic with a non-text payload");
    }
}
