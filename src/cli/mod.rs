//! Command-line interface: one module per subcommand.

mod info;
mod load;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

pub use load::load_scene;

/// Kinema: a ray tracer for animated glTF scenes on a two-level BVH.
#[derive(Parser, Debug)]
#[command(name = "kinema", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Describe a scene: counts, clips, motion classes, bounds, warnings.
    Info(info::InfoArgs),
    /// Open the interactive viewer (not ready yet).
    View { file: Option<PathBuf> },
    /// Render PNGs (not ready yet).
    Render { file: Option<PathBuf> },
    /// Benchmark update policies (not ready yet).
    Bench { file: Option<PathBuf> },
    /// Compare refitted and rebuilt BVH hits (not ready yet).
    Verify { file: Option<PathBuf> },
    /// Write the scene posed at a time as static glTF (not ready yet).
    Bake { file: Option<PathBuf> },
    /// Trace the standard benchmark rays through one mesh (not ready yet).
    Raybench { file: Option<PathBuf> },
}

/// Runs the parsed command line.
///
/// # Errors
/// Any failure, with context naming the file and the problem.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        None | Some(Command::View { .. }) => not_ready("view"),
        Some(Command::Render { .. }) => not_ready("render"),
        Some(Command::Bench { .. }) => not_ready("bench"),
        Some(Command::Verify { .. }) => not_ready("verify"),
        Some(Command::Bake { .. }) => not_ready("bake"),
        Some(Command::Raybench { .. }) => not_ready("raybench"),
    }
}

fn not_ready(what: &str) -> anyhow::Result<ExitCode> {
    eprintln!("kinema {what} is not ready yet; `kinema info` describes a scene");
    Ok(ExitCode::from(2))
}
