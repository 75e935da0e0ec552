//! Command-line interface: one module per subcommand.

mod bake;
mod bench;
mod chart;
mod crowd;
mod env_args;
mod farm;
mod frame_row;
mod info;
mod load;
mod morph_args;
mod raybench;
mod render;
mod verify;
mod vertex_args;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub use crowd::CrowdArgs;
pub use env_args::EnvArgs;
pub use load::{load_scene, parse_clip_offsets, parse_size, select_clip};
pub use morph_args::MorphArgs;
pub use vertex_args::VertexArgs;

/// Kinema: a ray tracer for animated glTF scenes on a two-level BVH.
#[derive(Parser, Debug)]
#[command(name = "kinema", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// BVH kernel path: portable, sse2, avx2 or avx512 (default: the widest this CPU runs,
    /// or the KINEMA_ISA environment variable). Every path gives bit-identical hits.
    #[arg(long, global = true, value_name = "ISA")]
    pub isa: Option<String>,
}

/// Pins the BVH kernel path named by `--isa` or, without it, by `KINEMA_ISA`.
///
/// # Errors
/// An unknown name, or a path this CPU cannot run, naming the ones it can.
fn choose_isa(flag: Option<&str>) -> anyhow::Result<()> {
    let env = std::env::var("KINEMA_ISA").ok().filter(|v| !v.trim().is_empty());
    let (name, origin) = match (flag, env.as_deref()) {
        (Some(f), _) => (f, "--isa"),
        (None, Some(e)) => (e, "KINEMA_ISA"),
        (None, None) => return Ok(()),
    };
    let names = || kinema_bvh::KernelIsa::ALL.map(kinema_bvh::KernelIsa::name).join(", ");
    let isa = kinema_bvh::KernelIsa::from_name(name)
        .ok_or_else(|| anyhow::anyhow!("{origin} {name:?}: not a kernel path (one of {})", names()))?;
    kinema_bvh::set_kernel_isa(isa).map_err(|e| anyhow::anyhow!("{origin} {name:?}: {e}"))
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Describe a scene: counts, clips, motion classes, bounds, warnings.
    Info(info::InfoArgs),
    /// Open the interactive viewer (the default when no subcommand is given).
    View(view::ViewArgs),
    /// Render PNGs of a scene at a time or over a frame range, with frame-time statistics.
    Render(render::RenderArgs),
    /// Benchmark update policies: stage times, SAH ratio, rays; or every knob with --trade.
    Bench(bench::BenchArgs),
    /// Compare refitted and rebuilt BVH hits bit for bit over a clip.
    Verify(verify::VerifyArgs),
    /// Write the scene posed at a time as static glTF: one mesh per instance, in world space.
    Bake(bake::BakeArgs),
    /// Trace the standard benchmark rays (shared/bench/MANIFEST.md) through one file's triangles.
    Raybench(raybench::RaybenchArgs),
    /// Gather the frame sidecars of sharded renders in DIR: missing frames, slowest, CPU time, plot.
    FarmReport(farm::FarmReportArgs),
}

/// `e` and its causes on one line, `message: cause: cause`, for stderr and the viewer's panel.
///
/// A cause whose text is already part of the line is left out: the library errors' messages
/// are self-contained (an [`kinema_scene::ImportError`] for a missing file says "No such file
/// or directory" and also keeps the `io::Error` as its source), so anyhow's `{:#}` would
/// repeat it.
#[must_use]
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut line = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !text.is_empty() && !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// Runs the parsed command line.
///
/// # Errors
/// Any failure, with context naming the file and the problem.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    // A deliberate panic, for the test of the binary's panic report (docs/robustness.md).
    if std::env::var_os("KINEMA_DEBUG_PANIC").is_some() {
        panic!("deliberate panic (KINEMA_DEBUG_PANIC is set)");
    }
    choose_isa(cli.isa.as_deref())?;
    match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        None => view::run(&view::ViewArgs::default()),
        Some(Command::View(args)) => view::run(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        Some(Command::Verify(args)) => verify::run(&args),
        Some(Command::Bake(args)) => bake::run(&args),
        Some(Command::Raybench(args)) => raybench::run(&args),
        Some(Command::FarmReport(args)) => farm::run(&args),
    }
}

#[cfg(test)]
mod tests {
    use super::error_chain;
    use anyhow::Context;

    #[test]
    fn error_chain_is_one_line_without_repeated_causes() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = Err::<(), _>(io).context("cannot write out.png").unwrap_err();
        assert_eq!(error_chain(&e), "cannot write out.png: gone");
        // An import error's message already holds its io::Error source: said once.
        let missing = std::path::Path::new("/no/such/dir/scene.glb");
        let import = kinema_scene::import_file(missing, &kinema_scene::ImportOptions::default()).unwrap_err();
        let cause = std::error::Error::source(&import).map(ToString::to_string).unwrap_or_default();
        assert!(!cause.is_empty(), "the io::Error is the source");
        let line = error_chain(&anyhow::Error::new(import).context("scene.glb: cannot prepare the scene"));
        assert_eq!(line.matches(&cause).count(), 1, "{line}");
        assert!(line.starts_with("scene.glb: cannot prepare the scene: /no/such/dir/scene.glb: cannot read file: "));
    }

    #[test]
    fn comma_lists_are_split_by_clap_and_bad_items_named() {
        use super::{Cli, Command};
        use clap::Parser;
        use kinema_trace::{Preset, UpdatePolicy};
        let cli =
            Cli::try_parse_from(["kinema", "bench", "--policies", "refit,every:4,auto", "--builders", "fast,high"]);
        let Some(Command::Bench(a)) = cli.expect("parses").command else { panic!("bench") };
        assert_eq!(a.policies, [UpdatePolicy::Refit, UpdatePolicy::RefitRebuildEvery(4), UpdatePolicy::Auto]);
        assert_eq!(a.builders, [Preset::Fast, Preset::High]);
        let Some(Command::Verify(v)) = Cli::try_parse_from(["kinema", "verify"]).expect("parses").command else {
            panic!("verify")
        };
        assert_eq!(v.builders, [Preset::Fast, Preset::Balanced, Preset::High], "the default list");
        for (flag, list, bad) in [
            ("--policies", "refit,nope", "nope"),
            ("--builders", "fast,quick", "quick"),
            ("--policies", "refit,", "''"),
        ] {
            let e = Cli::try_parse_from(["kinema", "bench", flag, list]).expect_err(list).to_string();
            assert!(e.contains(bad) && e.contains(flag), "{e}");
        }
    }
}
