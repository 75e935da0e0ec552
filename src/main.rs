//! `kinema`: ray trace animated glTF scenes over a two-level BVH.
//!
//! The binary owns the loop; every stage lives in a library crate. Errors
//! go to stderr as one line, `error: message: cause: cause` (see [`cli::error_chain`]), with a
//! non-zero exit.

mod cli;
mod panics;
mod view;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    panics::install_quiet_hook();
    let args = cli::Cli::parse();
    match std::panic::catch_unwind(|| cli::run(args)) {
        Ok(Ok(code)) => code,
        Ok(Err(e)) => {
            let internal = e.chain().any(is_internal);
            let note = if internal { panics::location_note() } else { String::new() };
            eprintln!("error: {}{note}", cli::error_chain(&e));
            ExitCode::FAILURE
        }
        Err(payload) => {
            let message = kinema_scene::guard::panic_message(payload.as_ref());
            if panics::is_broken_pipe(&message) {
                // The reader of stdout went away (`| head`): stop as `cat` would, quietly.
                return ExitCode::from(141);
            }
            eprintln!(
                "error: internal error (a bug in Kinema, please report it): {message}{}",
                panics::location_note()
            );
            ExitCode::FAILURE
        }
    }
}

/// Whether an error in the chain reports a panic the libraries caught.
fn is_internal(e: &(dyn std::error::Error + 'static)) -> bool {
    if let Some(i) = e.downcast_ref::<kinema_scene::ImportError>() {
        return matches!(i.problem, kinema_scene::Problem::Internal(_));
    }
    if let Some(t) = e.downcast_ref::<kinema_trace::TraceError>() {
        return matches!(t, kinema_trace::TraceError::Internal(_));
    }
    e.downcast_ref::<kinema_anim::AnimError>().is_some_and(|a| matches!(a, kinema_anim::AnimError::Internal(_)))
}
