//! `kinema`: ray trace animated glTF scenes over a two-level BVH.
//!
//! The binary owns the loop; every stage lives in a library crate. Errors
//! go to stderr as one line plus the cause chain, with a non-zero exit.

mod cli;
mod view;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}
